"""``insdesign check [DESIGN]``: the normalised design (adapter: design ->
:mod:`insdesign.presentation.design`)."""

from __future__ import annotations

from insdesign.cli.result import CommandResult
from insdesign.presentation import design as pdesign


def check(design, args) -> CommandResult:
    """``insdesign check``: the normalised design, once its route is known to be flyable."""
    from insdesign.models.trajectory import build_trajectory
    build_trajectory(design)  # the route must be flyable (bank, climb, poles)
    from insdesign.design import SCHEMA
    from insdesign.models.imu.allan import imu_allan
    from insdesign.models.imu.spec import ImuSpec
    noise = imu_allan(ImuSpec.from_design(design))      # the sensor noise, Allan terms
    return CommandResult(pdesign.check_json(design, SCHEMA, noise),
                         pdesign.check_text(design, noise))

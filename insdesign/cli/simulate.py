"""``insdesign simulate [DESIGN]``: one nonlinear run (1)-(4) of the mission (adapter:
design -> :mod:`insdesign.analyses.simulation` -> :mod:`insdesign.presentation.simulation`)."""

from __future__ import annotations

from insdesign.cli.result import CommandResult, is_quiet
from insdesign.presentation import simulation as psim


def simulate(design, args) -> CommandResult:
    """``insdesign simulate``: one nonlinear run of the design with its sensor spec."""
    from insdesign.analyses.simulation import simulate as run
    res = run(design, errors="spec", quiet=is_quiet(args, False))
    return CommandResult(psim.simulation_json(res), psim.simulation_text(res, design.name),
                         result=res)

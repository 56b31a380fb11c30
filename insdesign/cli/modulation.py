"""``insdesign modulation [DESIGN]``: what the design's rotation law leaves of each sensor
error (adapter: design -> :mod:`insdesign.analyses.modulation` ->
:mod:`insdesign.presentation.modulation`)."""

from __future__ import annotations

from insdesign.cli.result import CommandResult
from insdesign.presentation import modulation as pmod
from insdesign.presentation.envelope import warning


def modulation(design, args) -> CommandResult:
    """``insdesign modulation``: the modulation analysis of the design's law, with the
    body level at the mission's initial heading."""
    import math

    from insdesign.analyses.modulation import analyze, modulation_metrics
    from insdesign.core.frames import dcm_from_euler
    from insdesign.models.rotation import law_from_design
    from insdesign.models.trajectory import build_trajectory
    heading = design.mission.heading or 0.0
    law = law_from_design(design)
    res = analyze(law, C_nb=dcm_from_euler(heading, 0.0, 0.0),
                  angle_range=design.turntable.angle_range)
    metrics = None
    if math.isfinite(law.period):
        m = design.mission
        metrics = modulation_metrics(law, m.latitude, m.altitude, design,
                                     build_trajectory(design))
    notes = ([warning("resonance", w) for w in pmod.resonance_warnings(metrics)]
             + [warning("schuler_cycle", w) for w in pmod.schuler_cycle_lines(metrics)]
             if metrics else [])
    return CommandResult(pmod.modulation_json(res, design, heading, metrics),
                         pmod.modulation_text(res, design, heading, metrics),
                         warnings=notes)

"""The turntable's load in words, for the terminal and the JSON.

The table of limits and the words of the turntable's errors are the models'
(:mod:`insdesign.models.limits`); the words of an optimiser family's infeasibility are
the optimiser's (:mod:`insdesign.optimization.infeasibility`).
"""

from __future__ import annotations

from typing import Any

from insdesign.models.limits import load_verdict
from insdesign.models.turntable_load import MARGIN_UNITS

__all__ = ["load_summary"]


def load_summary(load: Any) -> dict:
    """JSON-ready peaks and margins (SI) of a
    :class:`~insdesign.models.turntable_load.TurntableLoad`, with units; ``message`` is the
    verdict in words (:func:`~insdesign.models.limits.load_verdict`).

    Parameters
    ----------
    load : TurntableLoad
        The load of a law on a turntable.

    Returns
    -------
    dict
        ``feasible``, ``message``, ``margins`` (name, axis, peak, limit, unit, margin,
        time), ``still_peak_torque`` and ``units``.
    """
    return {"feasible": load.feasible, "message": load_verdict(load.margins),
            "margins": [{"name": m.name, "axis": m.axis, "peak": m.peak,
                         "limit": m.limit, "unit": MARGIN_UNITS[m.name],
                         "margin": m.margin, "time": m.time}
                        for m in load.margins],
            "still_peak_torque": dict(load.still_peak_torque),
            "units": {"peak": "margins[].unit", "limit": "margins[].unit",
                      "margin": "1", "time": "s", "still_peak_torque": "N*m"}}

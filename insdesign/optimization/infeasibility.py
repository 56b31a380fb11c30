"""Why no law of an optimiser family meets the turntable's limits, in words.

:func:`infeasibility_message` words an :class:`insdesign.optimization.Infeasibility`
record (the message of the error :meth:`~insdesign.optimization.Infeasibility.raise_error`
raises, and of the trade table's row); :func:`test_law_text` names the law it was tested
with.
"""

from __future__ import annotations

from typing import Any

from insdesign.core.format import fmt, number
from insdesign.models.limits import LIMITS

__all__ = ["infeasibility_message", "test_law_text"]


def test_law_text(family: str, law: dict) -> str:
    """The least demanding law of a family that the optimiser tried, in words.

    Parameters
    ----------
    family : str
        An optimiser family (``"sinusoidal"``, ``"sinusoidal-dual"``, ``"continuous"``,
        ``"trapezoidal-reversing"``, ``"indexing"``, ``"indexing-dual"``).
    law : dict
        Its parameters, SI: ``amplitude`` and ``period`` (and ``outer_*``); ``rate`` (and
        ``acceleration``); ``scheme`` and ``rotate_time``; optionally the ``axis`` whose
        limit it exceeds.
    """
    axis = f" on axis {law['axis']}" if law.get("axis") else ""
    if family == "sinusoidal":
        return (f"the slowest admissible sinusoid ({fmt(law['amplitude'], 'deg', 5)}, "
                f"period {fmt(law['period'], 's')})")
    if family == "sinusoidal-dual":
        return (f"the slowest admissible dual-axis sinusoid ({fmt(law['amplitude'], 'deg', 5)}"
                f" over {fmt(law['period'], 's')}, outer {fmt(law['outer_amplitude'], 'deg', 5)}"
                f" over {fmt(law['outer_period'], 's')}){axis}")
    if family == "trapezoidal-reversing":
        return (f"the slowest admissible reversing law ({fmt(law['rate'], 'deg/s', 3)}, "
                f"{fmt(law['acceleration'], 'deg/s^2', 3)})")
    if family == "continuous":
        return f"the slowest admissible continuous rotation ({fmt(law['rate'], 'deg/s', 3)})"
    return (f"the slowest admissible {law['scheme']} turn ({fmt(law['rotate_time'], 's')})"
            f"{axis}")


def infeasibility_message(rec: Any) -> str:
    """Why no law of an optimiser family meets the turntable limits.

    Parameters
    ----------
    rec : insdesign.optimization.Infeasibility
        ``kind`` (``"friction"``, ``"limit"``, ``"scheme_swing"``, ``"swing"``,
        ``"no_start"``), ``limit`` (a :data:`LIMITS` name), ``required`` and
        ``available`` [SI], ``family`` and ``law`` (the test law's parameters, SI).
    """
    if rec.kind == "friction":
        return (f"turntable.max_torque {fmt(rec.available, 'N*m', 3)} cannot even overcome "
                f"the Coulomb friction {fmt(rec.required, 'N*m', 3)} (exceeded by "
                f"{fmt(rec.required - rec.available, 'N*m', 3)}); no rotation law can "
                f"move this table")
    if rec.kind == "scheme_swing":
        return (f"turntable.angle_range {fmt(rec.available, 'deg')} is less than the "
                f"{fmt(rec.required, 'deg')} swing of the {rec.law['scheme']} scheme "
                f"(exceeded by {fmt(rec.required - rec.available, 'deg')}); use slip "
                f"rings or a scheme with a smaller swing")
    if rec.kind == "swing":
        return (f"turntable.angle_range {fmt(rec.available, 'deg')} is too small for a "
                f"periodic law that cancels the mean horizontal projection (a swing of "
                f"about {fmt(rec.required, 'deg')} is needed)")
    if rec.kind == "vehicle":
        return (f"turntable.max_torque {fmt(rec.available, 'N*m', 3)} is below the "
                f"{fmt(rec.required, 'N*m', 3)} that the vehicle's own angular motion "
                f"needs on the {rec.law.get('axis', 'z')} axis with the table still "
                f"({fmt(rec.law.get('vehicle', 0.0), 'N*m', 3)} of inertia and coupling "
                f"torque at the worst manoeuvre, plus the Coulomb friction; exceeded by "
                f"{fmt(rec.required - rec.available, 'N*m', 3)}); no {rec.family} law can "
                f"hold the block, whatever its rate")
    if rec.kind == "no_start":
        limits = ", ".join(f"{LIMITS[k].noun} {fmt(v, LIMITS[k].unit, 3)}"
                           for k, v in rec.law.items())
        return (f"no starting point of the {rec.family} family meets the turntable "
                f"limits ({limits})")
    lim = LIMITS[rec.limit]
    return (f"{lim.key} {fmt(rec.available, lim.unit, 3)} is below the "
            f"{fmt(rec.required, lim.unit, 3)} that {test_law_text(rec.family, rec.law)} "
            f"needs (exceeded by {fmt(rec.required - rec.available, lim.unit, 3)}, "
            f"{number(100 * (rec.required / rec.available - 1), '.0f')}%); no "
            f"{rec.family} law within the bounds meets this limit")

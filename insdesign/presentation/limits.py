"""The one table of turntable limits, and the words about them.

A leaf module: it imports nothing from insdesign but :mod:`insdesign.core.units` (through
:mod:`.format`), so that the models (:mod:`insdesign.models.turntable`, :mod:`insdesign.optimization`)
may use it to word their infeasibility errors.

:data:`LIMITS` maps each limit's name (the name of a
:class:`~insdesign.models.turntable.Margin` and of an optimiser constraint) to its turntable
attribute, design key, display unit and the step that "what relaxing buys" quotes.

Wording (from numbers, never stored in a result):

* :func:`margin_text` - one margin, ``"peak torque 1.19 N*m > limit 0.4 N*m at t = 0.3 s
  (axis z)"``;
* :func:`load_verdict` - the verdict on a :class:`~insdesign.models.turntable.TurntableLoad`
  (``TurntableLoad.summary()['message']``);
* :func:`infeasible_law_message` - the error of a design whose own law the turntable
  cannot carry (``check_feasible``);
* :func:`infeasibility_message` - why no law of an optimiser family meets the limits,
  from an :class:`insdesign.optimization.Infeasibility` record.

The functions take any object with the attributes they read (``name``, ``axis``,
``peak``, ``limit``, ``time``, ``ok``, ``margin`` for a margin), so that this module needs
no model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable

from insdesign.core.units import parse_unit
from insdesign.core.format import fmt, number

__all__ = ["Limit", "LIMITS", "margin_text", "load_verdict", "infeasible_law_message",
           "infeasibility_message", "test_law_text"]


@dataclass(frozen=True)
class Limit:
    """One turntable limit.

    Attributes
    ----------
    name : str
        ``"torque"``, ``"rate"``, ``"power"`` or ``"angle_range"``.
    attribute : str
        The :class:`~insdesign.models.turntable.Turntable` attribute (``"max_torque"``), also
        the design key ``turntable.<attribute>``.
    unit : str
        Display unit (``"N*m"``, ``"deg/s"``, ``"W"``, ``"deg"``).
    step : float
        The increment that "what relaxing the limit buys" quotes [display unit].
    noun : str
        What is limited (``"torque"``, ..., ``"swing"``).
    peak : str
        The law's quantity compared with the limit (``"peak torque"``, ..., ``"swing"``).
    """

    name: str
    attribute: str
    unit: str
    step: float
    noun: str
    peak: str

    @property
    def key(self) -> str:
        """Design key, e.g. ``"turntable.max_torque"``."""
        return f"turntable.{self.attribute}"

    @property
    def scale(self) -> float:
        """SI per display unit (``pi/180`` for deg/s)."""
        return parse_unit(self.unit)[0]


#: Limit name -> :class:`Limit`: the one table of turntable limits.
LIMITS: dict[str, Limit] = {
    "torque": Limit("torque", "max_torque", "N*m", 0.1, "torque", "peak torque"),
    "rate": Limit("rate", "max_rate", "deg/s", 1.0, "rate", "peak rate"),
    "power": Limit("power", "max_power", "W", 0.1, "power", "peak power"),
    "angle_range": Limit("angle_range", "angle_range", "deg", 10.0, "swing", "swing"),
}


def margin_text(m: Any) -> str:
    """One margin in words: ``"peak rate 7.21 deg/s <= limit 20 deg/s at t = 0.0 s (axis
    z)"``.

    Parameters
    ----------
    m : insdesign.models.turntable.Margin
        (any object with ``name``, ``axis``, ``peak``, ``limit`` [SI], ``time`` [s],
        ``ok``).
    """
    lim = LIMITS[m.name]
    limit = fmt(m.limit, lim.unit, 3) if math.isfinite(m.limit) else "no limit"
    at = f" at t = {number(m.time, '.1f')} s" if math.isfinite(m.time) else ""
    rel = "<=" if m.ok else ">"
    peak = (fmt(m.peak, lim.unit, 3) if math.isfinite(m.peak)
            else "infinite (an instant rate reversal)")
    return f"{lim.peak} {peak} {rel} limit {limit}{at} (axis {m.axis})"


def load_verdict(margins: Iterable[Any]) -> str:
    """The verdict on a law's turntable load, from its margins: feasible, with the
    smallest margin, or not, with every exceeded limit."""
    margins = list(margins)
    bad = [m for m in margins if not m.ok]
    if not bad:
        worst = min(margins, key=lambda m: m.margin)
        return (f"This law is feasible on this turntable; the smallest margin is "
                f"{number(100 * worst.margin, '.0f')}% ({margin_text(worst)}).")
    return ("This law is not feasible on this turntable: "
            + "; ".join(margin_text(m) for m in bad) + ".")


def infeasible_law_message(margins: Iterable[Any], impulsive: bool = False) -> str:
    """The error for a design whose own rotation law the turntable cannot carry.

    Names each exceeded limit's design key, the peaks, the limits and when in the period
    they are exceeded, and what to do.

    Parameters
    ----------
    margins : list of insdesign.models.turntable.Margin
    impulsive : bool
        The law is an ideal one whose rate jumps (``RotationLaw.impulsive``).
    """
    margins = list(margins)
    keys = ", ".join(dict.fromkeys(LIMITS[m.name].key for m in margins if not m.ok))
    hint = (" An ideal reversing law needs an infinite torque at each reversal; use "
            "'lagged-reversing' or 'trapezoidal-reversing'." if impulsive else
            " Slow the law down (rotation.period, rotation.rate, rotation.rotate_time) "
            "or raise the limit; 'insdesign optimize' finds the best law that fits.")
    return f"{keys}: {load_verdict(margins)}{hint}"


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

"""The turntable's limits: the one table of them, and the words of the errors they raise.

:data:`LIMITS` maps each limit's name (the name of a
:class:`~insdesign.models.turntable_load.Margin` and of an optimiser constraint) to its turntable
attribute, design key, display unit and the step that "what relaxing buys" quotes: the
physics of the constraint set, which the optimiser (:mod:`insdesign.optimization`) and the
turntable model read, and :mod:`insdesign.presentation` renders.

The words of the turntable's errors (from numbers, never stored in a result):

* :func:`margin_text` - one margin, ``"peak torque 1.19 N*m > limit 0.4 N*m at t = 0.3 s
  (axis z)"``;
* :func:`load_verdict` - the verdict on a :class:`~insdesign.models.turntable_load.TurntableLoad`;
* :func:`infeasible_law_message` - the error of a design whose own law the turntable
  cannot carry (``check_feasible``).

The functions take any object with the attributes they read (``name``, ``axis``,
``peak``, ``limit``, ``time``, ``ok``, ``margin`` for a margin).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable

from insdesign.core.format import fmt, number
from insdesign.core.units import parse_unit

__all__ = ["Limit", "LIMITS", "margin_text", "load_verdict", "infeasible_law_message"]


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
    m : insdesign.models.turntable_load.Margin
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
    margins : list of insdesign.models.turntable_load.Margin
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

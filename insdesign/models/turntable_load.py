"""The load of a rotation law on a turntable: the torque, rate, power and swing of each
axis over the law's period and the mission's manoeuvres, and their margins to the
turntable's limits (:class:`Margin`, :class:`TurntableLoad`, :func:`turntable_load`,
:func:`check_feasible`).

The gimbal bodies, Euler's equations of their motors' torques and the vehicle's motion
are :mod:`insdesign.models.turntable`'s; the words about a margin and the verdict on a
load are :mod:`insdesign.models.limits`'.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from insdesign.core.errors import ArgumentError, InfeasibleDesignError
from insdesign.models.limits import infeasible_law_message, load_verdict
from insdesign.models.turntable import (
    Turntable,
    VehicleMotion,
    design_motion,
)

#: SI unit of each :class:`Margin`'s peak and limit, by its name.
MARGIN_UNITS = {"torque": "N*m", "rate": "rad/s", "power": "W", "angle_range": "rad"}


def _swing(law, axis: str, ang: NDArray) -> float:
    """The swing [rad] of one axis: over the sampled period, or over the mission for a
    law that follows the vehicle (``law.follows_vehicle``, e.g. heading isolation)."""
    span = float(np.ptp(ang))
    if getattr(law, "follows_vehicle", False):
        sw = law.swing()[law.axes.index(axis)]
        span = max(span, float(sw[1] - sw[0]))
    return span


@dataclass
class Margin:
    """Margin of one peak to its limit.

    Attributes
    ----------
    name : str
        ``"torque"``, ``"rate"``, ``"power"`` or ``"angle_range"``.
    axis : str
        Turntable axis.
    peak : float
        Peak required by the law [SI].
    limit : float
        The turntable limit [SI] (``inf`` = none).
    time : float
        Time of the peak [s] (NaN for the angle range): in the period for a still
        vehicle, in the mission when a manoeuvre sets the peak.
    """

    name: str
    axis: str
    peak: float
    limit: float
    time: float = math.nan

    @property
    def margin(self) -> float:
        """``1 - peak / limit``: the fraction of the limit left (negative = exceeded)."""
        return 1.0 - self.peak / self.limit if math.isfinite(self.limit) else 1.0

    @property
    def ok(self) -> bool:
        """Within the limit, to 1e-7 relative (an optimiser's constraint tolerance)."""
        return self.peak <= self.limit * (1 + 1e-7)


@dataclass
class TurntableLoad:
    """What a rotation law asks of a turntable: over one period on a still vehicle, and
    at the mission's manoeuvres.

    Attributes
    ----------
    t : ndarray (n,)
        Sample times over one period [s].
    angle, rate, acceleration, torque, power : dict axis -> ndarray (n,)
        Per-axis histories over the period, still vehicle [rad, rad/s, rad/s^2, N*m, W].
    margins : list of Margin
        One per limit and axis, over the period and the manoeuvres.
    law : str
        Description of the law.
    mission_t : ndarray (m,)
        Manoeuvre sample times of the mission [s] (empty without vehicle motion).
    mission_torque, mission_rate : dict axis -> ndarray (m,)
        Torque [N*m] and rate [rad/s] there, with the vehicle's motion.
    still_peak_torque : dict axis -> float
        The peak torque over the period on a still vehicle [N*m].
    """

    t: NDArray
    angle: dict
    rate: dict
    acceleration: dict
    torque: dict
    power: dict
    margins: list
    law: str = ""
    mission_t: NDArray = field(default_factory=lambda: np.zeros(0))
    mission_torque: dict = field(default_factory=dict)
    mission_rate: dict = field(default_factory=dict)
    still_peak_torque: dict = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        """True when every peak is within its limit."""
        return all(m.ok for m in self.margins)

    @property
    def violations(self) -> list[Margin]:
        return [m for m in self.margins if not m.ok]

    def margin(self, name: str, axis: str | None = None) -> Margin:
        """The margin of limit ``name`` (on ``axis``, default the tightest one)."""
        ms = [m for m in self.margins if m.name == name and (axis is None or m.axis == axis)]
        if ms:
            return min(ms, key=lambda m: m.margin)
        have = sorted({(m.name, m.axis) for m in self.margins})
        raise ArgumentError(f"no margin {name!r} for axis {axis!r}; the load has "
                            f"{', '.join(f'{n} ({a})' for n, a in have)}")

    def raise_if_infeasible(self) -> None:
        """Raise :class:`InfeasibleDesignError` naming every exceeded limit (worded by
        :func:`insdesign.models.limits.load_verdict`)."""
        if not self.feasible:
            raise InfeasibleDesignError(load_verdict(self.margins))



def _axis_histories(law, t: NDArray):
    """Inner and outer angle, rate and acceleration of ``law`` at ``t`` (zeros for an
    axis it does not drive)."""
    ang, rate, acc = law.evaluate(t)
    z = np.zeros(t.shape)
    out = []
    for ax in ("z", "x"):
        if ax in law.axes:
            i = law.axes.index(ax)
            out.append((ang[i], rate[i], acc[i]))
        else:
            out.append((z, z, z))
    return out


def turntable_load(law, turntable: Turntable, samples: int = 4000,
                   duration: float | None = None,
                   motion: VehicleMotion | None = None) -> TurntableLoad:
    """Torque, power and margins that ``law`` needs on ``turntable``.

    Parameters
    ----------
    law : insdesign.models.rotation.RotationLaw
        Any rotation law (only ``evaluate``, ``period`` and ``axes`` are used).
    turntable : Turntable
        The turntable.
    samples : int
        Number of samples over the period (or over ``duration``).
    duration : float, optional
        Time span to sample on a still vehicle [s]; default one period of the law (60 s
        when the law's period is infinite, e.g. no rotation).
    motion : VehicleMotion, optional
        The vehicle's rates and accelerations at the mission's manoeuvres
        (:func:`vehicle_motion`); the torques there (Euler's equations of the gimbal
        bodies, :meth:`Turntable.gimbal_torques`) enter the peaks.

    Returns
    -------
    TurntableLoad
        The histories, the peak of each quantity with its time, and the margins to the
        torque, rate, power and angle-range limits.
    """
    if samples < 16:
        raise ArgumentError(f"samples must be at least 16, got {samples}")
    span = duration if duration is not None else (
        law.period if math.isfinite(law.period) else 60.0)
    if not (math.isfinite(span) and span > 0):
        raise ArgumentError(f"duration must be a positive number of seconds, got {span!r}")
    t = np.linspace(0.0, span, int(samples), endpoint=False)
    (a, da, dda), (b, db, ddb) = _axis_histories(law, t)
    tq = dict(zip(("z", "x"), turntable.gimbal_torques(a, da, dda, b, db, ddb)))
    hist = {"z": (a, da, dda), "x": (b, db, ddb)}
    out = {k: {} for k in ("angle", "rate", "acceleration", "torque", "power")}
    m_t = np.zeros(0)
    m_tq, m_rate = {}, {}
    if motion is not None and motion.t.size:
        m_t = motion.t
        (ma, mda, mdda), (mb, mdb, mddb) = _axis_histories(law, m_t)
        m_tq = dict(zip(("z", "x"), turntable.gimbal_torques(
            ma, mda, mdda, mb, mdb, mddb, motion.omega_ib_b, motion.omega_dot_ib_b)))
        m_rate = {"z": mda, "x": mdb}
    margins, still = [], {}
    for ax in law.axes:
        p = turntable.axis(ax)
        ang, rate, acc = hist[ax]
        pw = tq[ax] * rate
        out["angle"][ax], out["rate"][ax], out["acceleration"][ax] = ang, rate, acc
        out["torque"][ax], out["power"][ax] = tq[ax], pw
        k_t, k_r, k_p = np.argmax(np.abs(tq[ax])), np.argmax(np.abs(rate)), np.argmax(pw)
        peak_torque, t_torque = float(abs(tq[ax][k_t])), float(t[k_t])
        peak_rate, t_rate = float(abs(rate[k_r])), float(t[k_r])
        peak_power, t_power = float(max(pw[k_p], 0.0)), float(t[k_p])
        still[ax] = peak_torque
        if ax in m_tq:
            mt, mr = m_tq[ax], m_rate[ax]
            mp = mt * mr
            j_t, j_r, j_p = np.argmax(np.abs(mt)), np.argmax(np.abs(mr)), np.argmax(mp)
            if abs(mt[j_t]) > peak_torque:
                peak_torque, t_torque = float(abs(mt[j_t])), float(m_t[j_t])
            if abs(mr[j_r]) > peak_rate:
                peak_rate, t_rate = float(abs(mr[j_r])), float(m_t[j_r])
            if mp[j_p] > peak_power:
                peak_power, t_power = float(mp[j_p]), float(m_t[j_p])
        if getattr(law, "impulsive", False):
            # an ideal law whose rate jumps needs an infinite torque at each jump
            peak_torque = math.inf
            t_torque = float(law.breakpoints()[1]) if hasattr(law, "breakpoints") else 0.0
        margins += [Margin("torque", ax, peak_torque, p["max_torque"], t_torque),
                    Margin("rate", ax, peak_rate, p["max_rate"], t_rate),
                    Margin("power", ax, peak_power, p["max_power"], t_power),
                    Margin("angle_range", ax, _swing(law, ax, ang), p["angle_range"])]
    return TurntableLoad(t, out["angle"], out["rate"], out["acceleration"], out["torque"],
                         out["power"], margins, law.describe(), m_t, m_tq, m_rate, still)


def check_feasible(design) -> None:
    """Check that the turntable can carry the design's own rotation law on its mission.

    :func:`insdesign.design.load_design` checks the law's parameters and its swing; this
    checks its torque, rate and power against the turntable (:func:`turntable_load`),
    with the vehicle's manoeuvres (:func:`design_motion`). The CLI runs it before every
    command that analyses the design's law (all but ``optimize``, which searches for a
    law that fits).

    Parameters
    ----------
    design : insdesign.design.Design

    Raises
    ------
    InfeasibleDesignError
        Naming each exceeded limit (``turntable.max_torque`` ...), the peak the law needs,
        the limit, and when it is exceeded.
    """
    from insdesign.models.rotation import law_from_design
    law = law_from_design(design)
    load = turntable_load(law, Turntable.from_design(design), motion=design_motion(design))
    if load.feasible:
        return
    raise InfeasibleDesignError(infeasible_law_message(load.margins, law.impulsive))

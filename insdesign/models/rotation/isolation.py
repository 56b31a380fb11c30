"""Heading isolation: the inner axis commanded relative to the navigation frame.

A ship's rotating INS (RINS) often turns its inner (azimuth) axis relative to the
navigation frame rather than to the hull: the table takes out the vehicle's yaw, so that
the block's heading follows the commanded law whatever the vehicle does, and turns do
not break an indexing cycle. With ``C_nb = R_z(-psi) ...`` (heading ``psi`` clockwise
from north) and ``C_bs = R_x(beta) R_z(alpha)`` (eq. 9), a level body gives
``C_ns = R_z(alpha - psi)`` at ``beta = 0`` and ``R_x(pi) R_z(alpha + psi)`` at
``beta = pi``, so the isolated inner angle is

    alpha(t) = alpha_cmd(t) + cos(beta(t)) (psi(t) - psi(0)),

exact at the dwell positions ``beta = 0, pi`` of the outer axis (and for a single-axis
table) and blended while the outer axis turns. Its rate and acceleration follow by the
chain rule with the heading's rate ``psi' = (sin phi w_x - cos phi w_z) / cos theta``
(from ``omega_nb_b`` and the Euler angles) and a central difference of it for ``psi''``.

The isolated law depends on the trajectory: it is built once by
:func:`insdesign.models.rotation.law_from_design` (``rotation.heading_isolation = "on"``) and
its :meth:`~insdesign.models.rotation.RotationLaw.evaluate` is the one place where its angles
are computed, so the covariance engine, the simulation's IMU synthesis, the objective and
the turntable loads all see the same table angles. Its cost is in the loads: the table's
rate and swing grow by the vehicle's yaw, the inertial torque loses the vehicle's yaw
acceleration (the block no longer follows it).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from insdesign.core.errors import DesignError
from insdesign.models.rotation.base import RotationLaw

__all__ = ["HeadingHistory", "HeadingIsolated"]

#: Step of the central difference of the heading rate [s].
_DIFF = 1e-3


class HeadingHistory:
    """The vehicle's unwrapped heading, its rate and acceleration, from a trajectory.

    Parameters
    ----------
    trajectory : insdesign.models.trajectory.Trajectory
        Any object with ``duration`` and ``sample(t)`` giving ``heading``, ``pitch``,
        ``roll`` and ``omega_nb_b``.
    grid : float
        Step [s] of the grid on which the heading is unwrapped (it must change by less
        than half a turn per step).
    """

    def __init__(self, trajectory, grid: float = 1.0):
        self.trajectory = trajectory
        self.duration = float(trajectory.duration)
        n = max(2, int(math.ceil(self.duration / grid)) + 1)
        self._grid = np.linspace(0.0, self.duration, n)
        psi = np.unwrap(np.asarray(trajectory.sample(self._grid).heading, float))
        self.psi0 = float(psi[0])
        self._psi = psi
        self._cache: dict = {}

    def _rate(self, t: NDArray) -> tuple[NDArray, NDArray]:
        s = self.trajectory.sample(t)
        w = np.asarray(s.omega_nb_b, float)
        sf, cf, ct = np.sin(s.roll), np.cos(s.roll), np.cos(s.pitch)
        return np.asarray(s.heading, float), (sf * w[:, 0] - cf * w[:, 2]) / ct

    def __call__(self, t: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """``psi(t) - psi(0)`` [rad], ``psi'`` [rad/s] and ``psi''`` [rad/s^2] at ``t``."""
        t = np.asarray(t, float)
        key = (t.size, float(t.flat[0]) if t.size else 0.0, hash(t.tobytes()))
        if key in self._cache:
            return self._cache[key]
        flat = np.clip(t.ravel(), 0.0, self.duration)
        wrapped, rate = self._rate(flat)
        ref = np.interp(flat, self._grid, self._psi)
        psi = wrapped + 2 * math.pi * np.round((ref - wrapped) / (2 * math.pi))
        hi = np.minimum(flat + _DIFF, self.duration)
        lo = np.maximum(flat - _DIFF, 0.0)
        acc = (self._rate(hi)[1] - self._rate(lo)[1]) / (hi - lo)
        out = tuple(x.reshape(t.shape) for x in (psi - self.psi0, rate, acc))
        if len(self._cache) > 8:
            self._cache.clear()
        self._cache[key] = out
        return out


class HeadingIsolated(RotationLaw):
    """A law whose inner axis is commanded relative to the navigation frame.

    Parameters
    ----------
    law : RotationLaw
        The commanded law; it must drive the inner (z) axis.
    heading : HeadingHistory
        The vehicle's heading over the mission.

    Attributes
    ----------
    base : RotationLaw
        The commanded law.
    follows_vehicle : bool
        True: the angles depend on the trajectory (the swing is taken over the mission).
    """

    follows_vehicle = True

    def __init__(self, law: RotationLaw, heading: HeadingHistory):
        if "z" not in law.axes:
            raise DesignError(f"heading isolation turns the inner (z) axis, but the "
                              f"{law.name} law drives only {', '.join(law.axes)}; set "
                              f"rotation.axis = 'z' or rotation.heading_isolation = 'off'",
                              "rotation.heading_isolation")
        self.base = law
        self.heading = heading
        self.name = law.name
        self.key = law.key
        self.axes = tuple(law.axes)
        self.period = law.period
        self.impulsive = law.impulsive

    @classmethod
    def from_design(cls, design) -> "HeadingIsolated":  # pragma: no cover - not registered
        raise NotImplementedError("built by insdesign.models.rotation.law_from_design")

    def _evaluate(self, t):
        ang, rate, acc = (np.array(x) for x in self.base.evaluate(t))
        d, dd, ddd = self.heading(t)
        i = self.axes.index("z")
        if "x" in self.axes:
            j = self.axes.index("x")
            b, db, ddb = ang[j], rate[j], acc[j]
            c, s = np.cos(b), np.sin(b)
            ang[i] += c * d
            rate[i] += c * dd - s * db * d
            acc[i] += c * ddd - 2 * s * db * dd - (c * db * db + s * ddb) * d
        else:
            ang[i] += d
            rate[i] += dd
            acc[i] += ddd
        return ang, rate, acc

    def breakpoints(self):
        return self.base.breakpoints()

    def swing(self):
        """Minimum and maximum angle per axis over the whole mission [rad]."""
        dur = self.heading.duration
        t = np.union1d(np.linspace(0.0, dur, int(min(200_000, max(2000, dur / 0.5)))),
                       np.clip(self.base.breakpoints(), 0.0, dur))
        a = self.angles(t)
        return np.stack([a.min(axis=1), a.max(axis=1)], axis=1)

    def time_scales(self):
        return self.base.time_scales()

    def describe(self) -> str:
        return f"{self.base.describe()}, heading-isolated (inner axis in the navigation frame)"

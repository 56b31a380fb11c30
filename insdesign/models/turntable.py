"""Turntable model: the gimbal bodies, their motor torques with the vehicle's motion, limits.

The paper names the inertia of the sensor block as the reason why the uniform (reversing)
law cannot reverse instantly, but never sizes the turntable. This module does: for any
:class:`insdesign.models.rotation.RotationLaw`, on a still or a manoeuvring vehicle, it computes
the motor torque of each axis, the mechanical power ``P = tau q'`` [W], and the margin of
the peaks to every limit (torque, rate, power and angle range).

The gimbal bodies and Euler's equations
---------------------------------------
The vehicle body ``b`` turns with ``omega_ib_b(t)`` and ``omega_dot_ib_b(t)`` (inertial
rate and its derivative, body axes; from the trajectory, :func:`vehicle_motion`). The
outer gimbal ``o`` turns about the body x axis by ``beta``, ``C_bo = R_x(beta)``; the inner
assembly ``s`` (sensor block plus inner table) about the outer gimbal's z axis by
``alpha``, ``C_os = R_z(alpha)``; so ``C_bs = R_x(beta) R_z(alpha)`` (eq. 9). A
single-axis table has only the inner axis (``beta = 0``) or only the outer one
(``alpha = 0``). The angular velocities and their derivatives, each in its own frame::

    omega_o     = C_ob omega_ib_b + beta' e1
    omega_s     = C_so omega_o + alpha' e3
    omega_dot_o = C_ob omega_dot_ib_b - beta' e1 x (C_ob omega_ib_b) + beta'' e1
    omega_dot_s = C_so omega_dot_o - alpha' e3 x (C_so omega_o) + alpha'' e3

(``d/dt (C_ob w) = C_ob w' - [beta' e1 x] C_ob w``). The inner assembly has the principal
inertias ``I_s = diag(I_x, I_y, I_z)`` in ``s`` axes (``turntable.block_inertia``) about
the gimbal centre, which is taken as its centre of mass (no torque from the specific
force). Euler's equation of the inner body gives the torque its bearings and motor apply,

    M_s = I_s omega_dot_s + omega_s x (I_s omega_s),

whose component on the inner axis is the inner motor's torque:

    tau_alpha = e3 . M_s + b_alpha alpha' + T_c,alpha sign(alpha')
              = I_z (alpha'' + [omega_dot_o]_z) + (I_y - I_x) w_x w_y + friction,

with ``(w_x, w_y)`` the first components of ``omega_s``: the body's (and the outer
gimbal's) angular acceleration about the inner axis and the gyroscopic coupling of the
body rates. The outer motor turns the outer gimbal (own inertia ``J_o`` about its axis,
taken as isotropic) and carries the inner body, whose reaction is ``C_os M_s``:

    tau_beta = e1 . (J_o omega_dot_o + C_os M_s) + b_beta beta' + T_c,beta sign(beta')
             = (J_o + I_x cos^2 alpha + I_y sin^2 alpha) beta'' + (vehicle and coupling
               terms) + friction:

the inertia the outer axis sees depends on the inner angle. ``turntable.inertia`` gives
the inertia about each axis at ``alpha = beta = 0`` (inner: ``I_z``; outer: ``J_o + I_x``),
so ``J_o = inertia_outer - I_x``. Without ``turntable.block_inertia`` the block is taken
as isotropic (``I_x = I_y = I_z = inertia_inner``): no gyroscopic coupling and an outer
inertia independent of the inner angle.

On a still vehicle and one axis these reduce to ``tau = J q'' + b q' + T_c sign(q')``;
for the sinusoidal law (12), ``phi = phi_m sin(w t)``, the peaks then have closed forms
(:func:`sinusoid_load`, written once for numbers and the optimiser's CasADi expressions;
:func:`sinusoid_peaks`): rate ``phi_m w``, acceleration ``phi_m w^2`` and torque
``phi_m w sqrt(b^2 + J^2 w^2) + T_c``.

The loads of a law (:func:`insdesign.models.turntable_load.turntable_load`) are sampled
over one period on a still vehicle and, given a :class:`VehicleMotion`, at every
manoeuvre of the mission with the body's rates and accelerations.
:func:`vehicle_torque_bounds` bounds the vehicle and coupling terms over the whole
mission and any phase of the law (the optimiser's torque constraint adds them to the
law's own peak).

The loads themselves, their margins to the limits and the feasibility check of a design
are :mod:`insdesign.models.turntable_load`'s; the words about them (a margin, the verdict
on a load, the infeasibility error) are :mod:`insdesign.models.limits`', the one table of
the limits and their units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core.errors import ArgumentError, DesignError

#: Turntable axis name -> index in the per-axis arrays (inner z first, outer x second).
AXIS_INDEX = {"z": 0, "x": 1}
#: Step of the central difference that gives the body's angular acceleration [s].
DIFF_STEP = 1e-3
#: Body rate change [rad/s] over 1 s above which the vehicle is manoeuvring.
MANOEUVRE_THRESHOLD = 1e-6


def _per_axis(name: str, value: ArrayLike, *, allow_inf: bool = False,
              allow_zero: bool = False) -> NDArray:
    arr = np.broadcast_to(np.asarray(value, dtype=float), (2,)).copy()
    for v in arr:
        if math.isnan(v) or (math.isinf(v) and not allow_inf) or v < 0 \
                or (v == 0 and not allow_zero):
            want = "non-negative" if allow_zero else "positive"
            raise DesignError(f"must be {want}{' (or unlimited)' if allow_inf else ''} "
                              f"on both axes, got {arr.tolist()} (SI units)",
                              f"turntable.{name}")
    return arr


@dataclass(frozen=True)
class Turntable:
    """Per-axis turntable parameters, SI units, index 0 = inner (z), 1 = outer (x).

    Attributes
    ----------
    inertia : ndarray (2,)
        Inertia about each axis at zero table angles [kg*m^2]: inner, the inner assembly
        (table plus sensor block) about z; outer, the outer gimbal plus the inner
        assembly about x.
    max_torque : ndarray (2,)
        Motor torque limit [N*m].
    max_rate : ndarray (2,)
        Rate limit [rad/s].
    max_power : ndarray (2,)
        Mechanical power limit [W]; ``inf`` = no limit.
    angle_range : ndarray (2,)
        Total swing allowed by the cable [rad]; ``inf`` = slip rings.
    viscous_friction : ndarray (2,)
        Viscous friction coefficient [N*m*s/rad].
    coulomb_friction : ndarray (2,)
        Coulomb friction torque [N*m].
    block_inertia : ndarray (3,) or None
        Principal inertias of the inner assembly in block axes x, y, z [kg*m^2]
        (``turntable.block_inertia``); None: isotropic, ``inertia[0]`` on every axis.
        When given, ``inertia[0]`` must equal its z value and ``inertia[1]`` be at least
        its x value (the outer axis carries the block).
    """

    inertia: NDArray
    max_torque: NDArray
    max_rate: NDArray
    max_power: NDArray = field(default_factory=lambda: np.full(2, np.inf))
    angle_range: NDArray = field(default_factory=lambda: np.full(2, np.inf))
    viscous_friction: NDArray = field(default_factory=lambda: np.zeros(2))
    coulomb_friction: NDArray = field(default_factory=lambda: np.zeros(2))
    block_inertia: NDArray | None = None

    def __post_init__(self):
        checks = {"inertia": {}, "max_torque": {}, "max_rate": {},
                  "max_power": {"allow_inf": True}, "angle_range": {"allow_inf": True},
                  "viscous_friction": {"allow_zero": True},
                  "coulomb_friction": {"allow_zero": True}}
        for name, kw in checks.items():
            object.__setattr__(self, name, _per_axis(name, getattr(self, name), **kw))
        if self.block_inertia is None:
            return
        I = np.broadcast_to(np.asarray(self.block_inertia, float), (3,)).copy()
        if not np.all(np.isfinite(I)) or np.any(I <= 0):
            raise DesignError(f"must be three positive, finite principal inertias (x, y, "
                              f"z), got {I.tolist()} kg*m^2", "turntable.block_inertia")
        if np.any(2 * I > I.sum() * (1 + 1e-12)):
            raise DesignError(f"principal inertias {I.tolist()} kg*m^2 violate the "
                              f"triangle inequality (each at most the sum of the other "
                              f"two) of a rigid body", "turntable.block_inertia")
        if abs(I[2] - self.inertia[0]) > 1e-9 * I[2]:
            raise DesignError(f"the inner axis' inertia {self.inertia[0]:.6g} kg*m^2 "
                              f"differs from the block's z inertia {I[2]:.6g} kg*m^2 of "
                              f"turntable.block_inertia; the inner axis turns the block "
                              f"about z: make them equal", "turntable.inertia")
        if I[0] > self.inertia[1] * (1 + 1e-12):
            raise DesignError(f"the outer axis' inertia {self.inertia[1]:.6g} kg*m^2 is "
                              f"below the block's x inertia {I[0]:.6g} kg*m^2 of "
                              f"turntable.block_inertia; the outer axis carries the block "
                              f"(outer inertia = outer gimbal + block x)",
                              "turntable.inertia")
        object.__setattr__(self, "block_inertia", I)

    @classmethod
    def from_design(cls, design) -> "Turntable":
        """The turntable of a design's ``[turntable]`` section."""
        t = design.turntable
        return cls(t.inertia, t.max_torque, t.max_rate, t.max_power, t.angle_range,
                   t.viscous_friction, t.coulomb_friction,
                   getattr(t, "block_inertia", None))

    def replace(self, **changes) -> "Turntable":
        """A copy with some parameters changed (scalars apply to both axes).

        A change of ``inertia`` scales a given ``block_inertia`` with the inner axis'
        inertia (the block keeps its shape).
        """
        unknown = sorted(set(changes) - set(self.__dataclass_fields__))
        if unknown:
            raise ArgumentError(f"unknown turntable parameters {unknown}; accepted: "
                                f"{', '.join(self.__dataclass_fields__)}")
        vals = {k: getattr(self, k) for k in self.__dataclass_fields__}
        vals.update(changes)
        if "inertia" in changes and "block_inertia" not in changes \
                and self.block_inertia is not None:
            new = np.broadcast_to(np.asarray(changes["inertia"], float), (2,))
            k = new[0] / self.inertia[0]
            vals["block_inertia"] = self.block_inertia * k
            # the outer gimbal keeps its own inertia unless the outer value changed
            if new[1] == self.inertia[1]:
                vals["inertia"] = np.array([new[0], self.outer_gimbal_inertia
                                            + self.block_inertia[0] * k])
        return Turntable(**vals)

    def axis(self, name: str) -> dict[str, float]:
        """The parameters of one axis (``"z"`` inner or ``"x"`` outer), as floats."""
        if name not in AXIS_INDEX:
            raise DesignError(f"unknown turntable axis {name!r}; use 'z' (inner) or "
                              f"'x' (outer)", "rotation.axis")
        i = AXIS_INDEX[name]
        out = {k: float(getattr(self, k)[i]) for k in self.__dataclass_fields__
               if k != "block_inertia"}
        return out

    # ------------------------------------------------------------------ the bodies
    @property
    def principal_inertia(self) -> NDArray:
        """Principal inertias of the inner assembly ``(I_x, I_y, I_z)`` [kg*m^2]."""
        if self.block_inertia is None:
            return np.full(3, self.inertia[0])
        return self.block_inertia

    @property
    def outer_gimbal_inertia(self) -> float:
        """Own inertia of the outer gimbal about its axis, ``inertia[1] - I_x`` [kg*m^2]
        (it may be negative for an isotropic block without ``block_inertia``; only the
        sums the outer axis sees are physical then)."""
        return float(self.inertia[1] - self.principal_inertia[0])

    def outer_inertia(self, inner_angle: ArrayLike) -> NDArray:
        """Inertia the outer axis sees [kg*m^2]: ``J_o + I_x cos^2 a + I_y sin^2 a``."""
        a = np.asarray(inner_angle, float)
        I = self.principal_inertia
        return self.outer_gimbal_inertia + I[0] * np.cos(a) ** 2 + I[1] * np.sin(a) ** 2

    def torque(self, axis: str, rate: ArrayLike, acceleration: ArrayLike) -> NDArray:
        """Motor torque ``J q'' + b q' + T_c sign(q')`` of one axis on a still vehicle at
        zero angle of the other axis [N*m]."""
        p = self.axis(axis)
        rate = np.asarray(rate, float)
        return (p["inertia"] * np.asarray(acceleration, float)
                + p["viscous_friction"] * rate + p["coulomb_friction"] * np.sign(rate))

    def gimbal_torques(self, alpha, dalpha, ddalpha, beta, dbeta, ddbeta,
                       omega_ib_b: ArrayLike | None = None,
                       omega_dot_ib_b: ArrayLike | None = None) -> tuple[NDArray, NDArray]:
        """Motor torques of the inner and outer axes [N*m] from Euler's equations of the
        gimbal bodies (see the module docstring), friction included.

        Parameters
        ----------
        alpha, dalpha, ddalpha : array_like (n,)
            Inner angle [rad], rate [rad/s], acceleration [rad/s^2].
        beta, dbeta, ddbeta : array_like (n,)
            Outer angle, rate and acceleration (zeros for a single-axis table).
        omega_ib_b, omega_dot_ib_b : array_like (n, 3), optional
            The vehicle's inertial rate [rad/s] and its derivative [rad/s^2] in body
            axes; zero (a vehicle at rest in inertial space) when omitted.

        Returns
        -------
        tau_inner, tau_outer : ndarray (n,)
        """
        a = np.asarray(alpha, float)
        n = a.shape
        z3 = np.zeros(n + (3,))
        w_b = z3 if omega_ib_b is None else np.broadcast_to(np.asarray(omega_ib_b, float),
                                                            n + (3,))
        wd_b = z3 if omega_dot_ib_b is None else np.broadcast_to(
            np.asarray(omega_dot_ib_b, float), n + (3,))
        da, dda = np.asarray(dalpha, float), np.asarray(ddalpha, float)
        b, db, ddb = (np.asarray(v, float) for v in (beta, dbeta, ddbeta))
        cb, sb, ca, sa = np.cos(b), np.sin(b), np.cos(a), np.sin(a)

        def ob(v):          # C_ob v = R_x(beta)^T v
            return np.stack([v[..., 0], cb * v[..., 1] + sb * v[..., 2],
                             -sb * v[..., 1] + cb * v[..., 2]], -1)

        def so(v):          # C_so v = R_z(alpha)^T v
            return np.stack([ca * v[..., 0] + sa * v[..., 1],
                             -sa * v[..., 0] + ca * v[..., 1], v[..., 2]], -1)

        e1 = np.array([1.0, 0.0, 0.0])
        e3 = np.array([0.0, 0.0, 1.0])
        wb_o = ob(w_b)
        w_o = wb_o + db[..., None] * e1
        wd_o = ob(wd_b) - db[..., None] * np.cross(e1, wb_o) + ddb[..., None] * e1
        w_s = so(w_o) + da[..., None] * e3
        wd_s = so(wd_o) - da[..., None] * np.cross(e3, so(w_o)) + dda[..., None] * e3
        I = self.principal_inertia
        M_s = I * wd_s + np.cross(w_s, I * w_s)
        # C_os M_s: first component = cos a M_x - sin a M_y
        M_s_o_x = ca * M_s[..., 0] - sa * M_s[..., 1]
        tau_in = M_s[..., 2]
        tau_out = self.outer_gimbal_inertia * wd_o[..., 0] + M_s_o_x
        fb, fc = self.viscous_friction, self.coulomb_friction
        tau_in = tau_in + fb[0] * da + fc[0] * np.sign(da)
        tau_out = tau_out + fb[1] * db + fc[1] * np.sign(db)
        return tau_in, tau_out


#: Phases ``w t`` at which :func:`sinusoid_load` samples the power: the half period where
#: the rate is positive (the other half mirrors it), 33 points.
POWER_PHASES = np.linspace(-math.pi / 2, math.pi / 2, 33)


def sinusoid_load(amplitude, period, inertia: float, viscous_friction: float = 0.0,
                  coulomb_friction: float = 0.0, sqrt: Callable = np.sqrt) -> dict:
    """The closed-form loads of the sinusoidal law (12) on one turntable axis, for numbers
    and for CasADi expressions alike.

    With ``phi = phi_m sin(w t)``, ``w = 2 pi / T``, on a still vehicle: rate
    ``phi_m w``, acceleration ``phi_m w^2``, torque ``tau = J phi'' + b phi' + T_c``
    peaking at ``phi_m w sqrt(b^2 + J^2 w^2) + T_c``, and the power ``tau phi'``. Written
    with arithmetic and ``sqrt`` alone, so that ``amplitude`` and ``period`` may be
    optimisation variables (the optimiser's sinusoid families pass ``casadi.sqrt``).

    Parameters
    ----------
    amplitude : float or casadi expression
        ``phi_m`` [rad].
    period : float or casadi expression
        ``T`` [s].
    inertia : float
        ``J`` [kg*m^2] about the axis.
    viscous_friction, coulomb_friction : float
        ``b`` [N*m*s/rad] and ``T_c`` [N*m].
    sqrt : callable
        The square root of the arguments' kind (``numpy.sqrt`` for numbers).

    Returns
    -------
    dict
        ``rate`` [rad/s], ``acceleration`` [rad/s^2], ``torque`` [N*m], ``power`` (a list
        of the power [W] at the phases :data:`POWER_PHASES`), ``swing`` (``2 phi_m``
        [rad]) and ``mean_rate`` (mean of ``|phi'|``, ``4 phi_m / T`` [rad/s]).
    """
    A, J, b, Tc = amplitude, inertia, viscous_friction, coulomb_friction
    w = 2 * math.pi / period
    rate = A * w
    return {"rate": rate, "acceleration": rate * w,
            "torque": rate * sqrt(b ** 2 + (J * w) ** 2) + Tc,
            "power": [(-J * A * w ** 2 * math.sin(s) + b * A * w * math.cos(s) + Tc) * A * w
                      * math.cos(s) for s in POWER_PHASES],
            "swing": 2 * A, "mean_rate": 4 * A / period}


def sinusoid_peaks(amplitude: float, period: float, inertia: float,
                   viscous_friction: float = 0.0,
                   coulomb_friction: float = 0.0) -> dict[str, float]:
    """Closed-form peaks of the sinusoidal law (12) on one turntable axis, and when the
    torque peaks (:func:`sinusoid_load`'s formulas on numbers).

    With ``phi = phi_m sin(w t)``, ``w = 2 pi / T``: for ``cos(w t) > 0`` the torque is
    ``phi_m w R cos(w t + d) + T_c`` with ``R = sqrt(b^2 + J^2 w^2)`` and
    ``d = atan2(J w, b)`` in ``(0, pi/2]``, so its peak is reached at ``w t = -d``. A
    table that does not turn (``phi_m = 0``) needs no torque.

    Returns
    -------
    dict
        ``rate`` [rad/s], ``acceleration`` [rad/s^2], ``torque`` [N*m], ``torque_time``
        (time of the torque peak in [0, T) [s]), ``mean_rate`` (mean of ``|phi'|``,
        ``4 phi_m / T`` [rad/s]) and ``swing`` (``2 phi_m`` [rad]).
    """
    load = sinusoid_load(amplitude, period, inertia, viscous_friction,
                         coulomb_friction if amplitude > 0 else 0.0)
    w = 2.0 * math.pi / period
    d = math.atan2(inertia * w, viscous_friction)
    return {"rate": load["rate"], "acceleration": load["acceleration"],
            "torque": load["torque"], "torque_time": ((-d) % (2 * math.pi)) / w,
            "mean_rate": load["mean_rate"], "swing": load["swing"]}




# ===================================================================== vehicle motion

@dataclass
class VehicleMotion:
    """The vehicle's inertial rate and angular acceleration at sample times.

    Attributes
    ----------
    t : ndarray (n,)
        Times [s] (the manoeuvres of the mission, finely sampled).
    omega_ib_b : ndarray (n, 3)
        Inertial body rate in body axes [rad/s].
    omega_dot_ib_b : ndarray (n, 3)
        Its time derivative [rad/s^2] (a central difference of step :data:`DIFF_STEP`).
    duration : float
        Mission length [s].
    peak_rate, peak_acceleration : float
        ``max |omega_ib_b|`` [rad/s] and ``max |omega_dot_ib_b|`` [rad/s^2] over the
        whole mission.
    """

    t: NDArray
    omega_ib_b: NDArray
    omega_dot_ib_b: NDArray
    duration: float
    peak_rate: float
    peak_acceleration: float


#: Samples of the trajectory that :func:`vehicle_motion` scans at once (a day at 1 s).
SCAN_BLOCK = 86_400


def vehicle_motion(trajectory, step: float = 0.05, coarse: float = 1.0,
                   max_samples: int = 200_000) -> VehicleMotion:
    """The vehicle's rates and angular accelerations where it manoeuvres.

    The trajectory (any object with ``duration`` and ``sample(t)`` giving
    ``omega_ib_b``) is scanned every ``coarse`` seconds; every interval where the body
    rate changes by more than :data:`MANOEUVRE_THRESHOLD` per scan step (a turn, a climb,
    sea-state motion), widened by two scan steps, is sampled every ``step`` seconds (or
    more coarsely, so that at most ``max_samples`` samples are taken). The angular
    acceleration is the central difference of ``omega_ib_b`` over :data:`DIFF_STEP`
    (one-sided at the ends of the mission).

    Parameters
    ----------
    trajectory : insdesign.models.trajectory.Trajectory
    step, coarse : float
        Fine and scanning steps [s].
    max_samples : int
        Cap on the fine samples.
    """
    dur = float(trajectory.duration)
    if not (math.isfinite(dur) and dur > 0):
        raise ArgumentError(f"the trajectory needs a positive, finite duration, got {dur!r}")
    tc = np.linspace(0.0, dur, int(math.ceil(dur / coarse)) + 1)
    # the scan in blocks of SCAN_BLOCK samples (a block and the last sample before it),
    # keeping only what the fine sampling needs: the full trajectory state of a 30-day
    # scan at once took 1.3 GB; the values are the same (sample() is pointwise)
    moving = np.zeros(max(tc.size - 1, 0), bool)
    step_peak, w_peak = 0.0, 0.0
    for a in range(0, tc.size, SCAN_BLOCK):
        lo_k = max(a - 1, 0)
        wb = np.asarray(trajectory.sample(tc[lo_k:a + SCAN_BLOCK]).omega_ib_b, float)
        w_peak = max(w_peak, float(np.max(np.linalg.norm(wb, axis=1))))
        if wb.shape[0] > 1:
            dn = np.linalg.norm(np.diff(wb, axis=0), axis=1)
            moving[lo_k:lo_k + dn.size] = dn > MANOEUVRE_THRESHOLD
            step_peak = max(step_peak, float(np.max(dn)))
    mask = np.zeros(tc.size, bool)
    idx = np.nonzero(moving)[0]
    for k in (-2, -1, 0, 1, 2, 3):
        mask[np.clip(idx + k, 0, tc.size - 1)] = True
    wd_peak = step_peak / coarse if tc.size > 1 else 0.0
    if not mask.any():
        t = np.zeros(0)
    else:
        span = float(np.sum(np.diff(tc)[mask[:-1] | mask[1:]]))
        h = max(step, span / max_samples)
        pieces, k = [], 0
        while k < tc.size:
            if not mask[k]:
                k += 1
                continue
            j = k
            while j + 1 < tc.size and mask[j + 1]:
                j += 1
            a, b = tc[k], tc[j]
            pieces.append(np.arange(a, b + 0.5 * h, h))
            k = j + 1
        t = np.unique(np.clip(np.concatenate(pieces), 0.0, dur))
    if t.size:
        w = np.asarray(trajectory.sample(t).omega_ib_b, float)
        hi = np.minimum(t + DIFF_STEP, dur)
        lo = np.maximum(t - DIFF_STEP, 0.0)
        wd = (np.asarray(trajectory.sample(hi).omega_ib_b, float)
              - np.asarray(trajectory.sample(lo).omega_ib_b, float)) / (hi - lo)[:, None]
        wd_peak = max(wd_peak, float(np.max(np.linalg.norm(wd, axis=1))))
    else:
        w = wd = np.zeros((0, 3))
    return VehicleMotion(t, w, wd, dur, w_peak, wd_peak)


def vehicle_torque_bounds(turntable: Turntable, motion: VehicleMotion | None,
                          axes: tuple[str, ...], inner_rate: float = 0.0,
                          outer_rate: float = 0.0, simultaneous: bool = True) -> dict:
    """Bounds [N*m] of the vehicle and coupling terms of each axis' torque, over the
    mission and any phase and angles of the law.

    They are the terms of :meth:`Turntable.gimbal_torques` other than the law's own
    ``J q'' + b q' + T_c`` (the inner ``I_z alpha''``, the outer
    ``(J_o + I_x cos^2 a + I_y sin^2 a) beta''``): for the inner axis
    ``I_z (|[omega_dot_o]_z| + beta'max |w_yz|) + |I_y - I_x| (beta'max + |w|)^2 / 2``,
    and for the outer axis, with ``I_M``, ``I_m`` the largest and smallest principal
    inertia, ``|J_o| wd + I_M (wd + beta'max |w|) + I_M alpha'max (beta'max + |w|) +
    (I_M - I_m) (alpha'max + beta'max + |w|)^2 / 2`` (``|w|``, ``wd`` the peaks of the
    body rate and acceleration; ``|omega x I omega| <= (I_M - I_m) |omega|^2 / 2``). On a
    single-axis inner table they are exact over the inner angle:
    ``max_t (I_z |wd_z| + |I_y - I_x| (w_x^2 + w_y^2) / 2)``.

    Parameters
    ----------
    inner_rate, outer_rate : float or casadi expression
        Peak table rates [rad/s] (the law's; they may be optimisation expressions).
    simultaneous : bool
        Whether both axes turn at the same time (False for indexing, whose turns alternate:
        the cross terms of the two table rates vanish).

    Returns
    -------
    dict
        Axis -> bound (a number or an expression of the rates).
    """
    I = turntable.principal_inertia
    if motion is None or motion.t.size == 0:
        w_pk = wd_pk = 0.0
        w, wd = np.zeros((1, 3)), np.zeros((1, 3))
    else:
        w, wd = motion.omega_ib_b, motion.omega_dot_ib_b
        w_pk, wd_pk = motion.peak_rate, motion.peak_acceleration
    out = {}
    if "z" in axes and "x" not in axes:
        out["z"] = float(np.max(I[2] * np.abs(wd[:, 2])
                                + abs(I[1] - I[0]) * (w[:, 0] ** 2 + w[:, 1] ** 2) / 2))
    elif "z" in axes:
        wd_yz = float(np.max(np.hypot(wd[:, 1], wd[:, 2])))
        w_yz = float(np.max(np.hypot(w[:, 1], w[:, 2])))
        out["z"] = (I[2] * (wd_yz + outer_rate * w_yz)
                    + abs(I[1] - I[0]) * (outer_rate + w_pk) ** 2 / 2)
    if "x" in axes:
        IM, Im = float(I.max()), float(I.min())
        cross = (inner_rate + outer_rate) if simultaneous else _fmax(inner_rate, outer_rate)
        out["x"] = (abs(turntable.outer_gimbal_inertia) * wd_pk
                    + IM * (wd_pk + outer_rate * w_pk)
                    + IM * inner_rate * ((outer_rate if simultaneous else 0.0) + w_pk)
                    + (IM - Im) * (cross + w_pk) ** 2 / 2)
    return out


def _fmax(a, b):
    """The larger of two numbers or CasADi expressions."""
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return max(float(a), float(b))
    import casadi as ca
    return ca.fmax(a, b)


def design_motion(design) -> VehicleMotion:
    """The :func:`vehicle_motion` of a design's mission."""
    from insdesign.models.trajectory import build_trajectory
    return vehicle_motion(build_trajectory(design))

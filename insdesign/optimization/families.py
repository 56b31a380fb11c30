"""The law families the optimiser searches, each on its own terms.

A family maps its decision variables ``x`` (SI) to a :class:`insdesign.models.rotation.RotationLaw`
(:meth:`Family.law`; the objective evaluates the law itself, so the optimiser, the
covariance engine and the simulation see the same table angles), to the peaks that the
turntable limits bound, as closed forms that CasADi can differentiate
(:meth:`Family.peaks`), and gives its search box, its coarse scan (the global stage) and
its dense grid (the certificate). A family with a discrete choice (the indexing sequence)
is one :class:`Family` per option.

=========================  ============================================  ===============
family                     variables                                     axes
=========================  ============================================  ===============
``sinusoidal``             amplitude ``phi_m``, period ``T`` (12)        ``rotation.axis``
``sinusoidal-dual``        amplitude, period, outer_amplitude,           z and x
                           outer_period
``continuous``             rate ``v`` (needs slip rings)                 ``rotation.axis``
``trapezoidal-reversing``  rate ``v``, accel_fraction ``r``, sweep ``S``  ``rotation.axis``
``indexing``               rotate_time, dwell; the scheme among the       z
                           single-axis built-ins (2-, 4-, 8-position)
``indexing-dual``          rotate_time, dwell; the scheme among the       z and x
                           dual-axis built-ins (8-position-dual,
                           16-position)
=========================  ============================================  ===============

The torque of each axis is the law's own (``J q'' + b q' + T_c``, with the outer axis'
inertia at its largest over the inner angles it turns at) plus the bound of the vehicle's
and the coupling terms (:func:`insdesign.models.turntable.vehicle_torque_bounds`), so a law
that meets the constraint meets the limit at every manoeuvre and phase. An indexing turn
is the cycloid ``theta (u - sin(2 pi u) / 2 pi)``, a smooth profile whose rotate time is
bounded below by the torque (``2 pi J theta / t_r^2``) and the rate (``2 theta / t_r``).

With heading isolation (``rotation.heading_isolation = "on"``) the inner axis also takes
out the vehicle's yaw: its rate, swing and friction grow by the yaw's, its inertial
torque loses the yaw acceleration (:mod:`insdesign.models.rotation.isolation`).
"""

from __future__ import annotations

import math
import sys

import numpy as np

from insdesign.analyses.modulation import J0_ZERO  # the paper's amplitude, eq. (13); re-exported
from insdesign.core.errors import AnalysisUnavailableError, DesignError
from insdesign.models.rotation import (
    SCHEME_TIMINGS,
    SCHEMES,
    Continuous,
    Indexing,
    Sinusoidal,
    TrapezoidalReversing,
    scheme_axes,
    scheme_positions,
)
from insdesign.models.rotation.isolation import HeadingHistory, HeadingIsolated
from insdesign.models.turntable import Turntable, VehicleMotion, vehicle_torque_bounds
from insdesign.optimization import registry as _registry
from insdesign.optimization.registry import FREEFORM, family_axes, family_name  # noqa: F401 (re-exported)
from insdesign.optimization.result import Infeasibility


def _casadi():
    import casadi
    return casadi


def _is_symbolic(v) -> bool:
    """Whether ``v`` is a CasADi expression (without importing CasADi for numbers)."""
    ca = sys.modules.get("casadi")
    return ca is not None and isinstance(v, (ca.MX, ca.SX, ca.DM))

#: The families the optimiser knows (the one table, :mod:`.registry`).
FAMILIES = _registry.FAMILIES
#: Smallest amplitude of a sinusoid's search box [rad] (1.15 deg): a slow, small sinusoid
#: fits a table whose rate, power or cable admits no larger one.
MIN_AMPLITUDE = 0.02


def _amplitude_max(angle_range: float) -> float:
    """The largest sinusoid amplitude [rad] a cable of total swing ``angle_range`` [rad]
    carries (half of it), at most one turn."""
    return float(min(2 * math.pi, angle_range / 2))


#: Accepted other names of families.
ALIASES = _registry.ALIASES
#: Axes of each indexing family.
_FAMILY_AXES = {"indexing": ("z",), "indexing-dual": ("z", "x")}
#: Indexing schemes each indexing family chooses among: the package's own sequences (a
#: published scheme with its own timing, :data:`insdesign.models.rotation.SCHEME_TIMINGS`, is
#: tuned only when a design names it).
INDEXING_SCHEMES = {name: tuple(s for s in SCHEMES if scheme_axes(s) == axes
                                and s not in SCHEME_TIMINGS)
                    for name, axes in _FAMILY_AXES.items()}


def num_max(v) -> float:
    """Largest entry of a numeric peak (float, DM, or a list/array of them)."""
    if isinstance(v, (list, tuple)):
        return max(num_max(e) for e in v)
    if isinstance(v, np.ndarray) and v.dtype == object:
        return max(num_max(e) for e in v.ravel())
    if _is_symbolic(v):
        v = _casadi().DM(v)
    return float(np.max(np.asarray(v, float)))


class Family:
    """Parametrisation of one law family: variables, bounds, law, peaks, grids.

    Parameters
    ----------
    design : insdesign.design.Design
    tt : Turntable
    motion : VehicleMotion or None
        The vehicle's manoeuvres (their torques enter the torque constraint).
    bounds : dict, optional
        Variable -> (lo, hi) in SI, or a scalar to fix it.
    heading : HeadingHistory, optional
        The vehicle's heading, for a heading-isolated family.
    option : str, optional
        The discrete choice (indexing scheme).

    Attributes
    ----------
    name : str
        Family name (:data:`FAMILIES`).
    axes : tuple of str
        The turntable axes the family's laws drive.
    variables : tuple of str
        Decision variables (SI units in :attr:`units`).
    isolated : bool
        Heading-isolated (the inner axis in the navigation frame).
    """

    name = ""
    variables: tuple = ()
    units: dict = {}
    simultaneous = True         # both axes turn at once (False: indexing)

    def __init__(self, design, tt: Turntable, motion: VehicleMotion | None = None,
                 bounds: dict | None = None, heading: HeadingHistory | None = None,
                 option: str | None = None, step: float | None = None):
        self.design, self.tt, self.motion = design, tt, motion
        self.option = option
        #: The objective's time step [s] (default ``analysis.covariance_step``): turns and
        #: ramps last at least 8 of them.
        self.step = float(design.analysis.covariance_step if step is None else step)
        self.heading = heading
        self.isolated = heading is not None
        self.axes = self._axes()
        if self.isolated and "z" not in self.axes:
            raise DesignError(f"heading isolation turns the inner (z) axis; the {self.name} "
                              f"family on axis {', '.join(self.axes)} cannot take out the "
                              f"yaw", "rotation.heading_isolation")
        self.user_bounds = bounds or {}
        unknown = sorted(set(self.user_bounds) - set(self.variables))
        if unknown:
            raise DesignError(f"unknown variables {unknown} of the {self.name} family; its "
                              f"variables are {', '.join(self.variables)}", "bounds")
        self._iso = self._isolation_peaks() if self.isolated else None

    # ------------------------------------------------------------------ identity
    @property
    def label(self) -> str:
        """``name``, with the option and isolation: ``"indexing (4-position, heading-
        isolated)"``."""
        extra = [e for e in (self.option, "heading-isolated" if self.isolated else None)
                 if e]
        return self.name + (f" ({', '.join(extra)})" if extra else "")

    def _axes(self) -> tuple[str, ...]:
        return (self.design.rotation.axis,)

    # ------------------------------------------------------------------ box
    def scales(self) -> np.ndarray:
        """Scale of each variable (the NLP works on ``x / scale``)."""
        lo, hi = self.default_bounds()
        return np.maximum(np.abs(hi), 1e-3)

    def default_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the variables (SI), with the user's bounds."""
        lo, hi = self.default_bounds()
        for i, v in enumerate(self.variables):
            if v in self.user_bounds:
                b = self.user_bounds[v]
                b = (b, b) if np.isscalar(b) else b
                lo[i], hi[i] = float(b[0]), float(b[1])
        return lo, hi

    def report(self, x) -> dict:
        """The law's parameters (SI) from the decision variables."""
        out = {k: float(v) for k, v in zip(self.variables, x)}
        if self.option:
            out["scheme"] = self.option
        return out

    # ------------------------------------------------------------------ the law
    def base_law(self, x):
        raise NotImplementedError

    def law_keys(self, x) -> dict:
        """The ``[rotation]`` keys (and values with units) of the law of ``x``."""
        raise NotImplementedError

    def overrides(self, x) -> list[str]:
        """``KEY=VALUE`` overrides that make a design's own law the law of ``x``
        (``design.with_overrides(...)``; ``law_from_design`` then gives :meth:`law`)."""
        keys = dict(self.law_keys(np.asarray(x, float)))
        keys["heading_isolation"] = "on" if self.isolated else "off"
        return [f"rotation.{k}={v}" for k, v in keys.items()]

    def law(self, x):
        """The :class:`~insdesign.models.rotation.RotationLaw` of ``x`` (SI), heading-isolated
        when the family is."""
        law = self.base_law(np.asarray(x, float))
        return HeadingIsolated(law, self.heading) if self.isolated else law

    # ------------------------------------------------------------------ grids
    def coarse(self) -> list[np.ndarray]:
        """The global stage's scan: a coarse grid of the box."""
        return self.grid(self.coarse_shape)

    def dense(self) -> list[np.ndarray]:
        """The certificate's dense grid of the box."""
        return self.grid(self.dense_shape)

    coarse_shape: tuple = ()
    dense_shape: tuple = ()
    log_scale: tuple = ()

    def cells(self) -> list:
        """The cell of each variable for the global stage's zoom and IPOPT's trust box:
        ``("log", ratio)`` or ``("lin", width)``, None for a fixed variable; by default
        one step of the coarse grid."""
        lo, hi = self.bounds()
        out = []
        for i, v in enumerate(self.variables):
            n = self.coarse_shape[i] if i < len(self.coarse_shape) else 2
            if hi[i] <= lo[i] or n <= 1:
                out.append(None)
            elif v in self.log_scale and lo[i] > 0:
                out.append(("log", (hi[i] / lo[i]) ** (1.0 / (n - 1))))
            else:
                out.append(("lin", (hi[i] - lo[i]) / (n - 1)))
        return out

    #: IPOPT's trust cells: ``("log", ratio)`` or ``("lin", width)`` per variable (None:
    #: a quarter of the coarse cell), about the scale on which the objective ripples
    trust: tuple = ()

    def trust_cells(self) -> list:
        """The cell of each variable for IPOPT's trust box (see :attr:`trust`)."""
        lo, hi = self.bounds()
        out = []
        for i, c in enumerate(self.cells()):
            t = self.trust[i] if i < len(self.trust) else None
            if c is None:
                out.append(None)
            elif t is not None:
                out.append(t)
            else:
                out.append((c[0], c[1] ** 0.25 if c[0] == "log" else c[1] / 4))
        return out

    def grid(self, shape) -> list[np.ndarray]:
        """A tensor grid of the box, ``shape[i]`` points on variable ``i`` (log-spaced
        for the variables in :attr:`log_scale`)."""
        lo, hi = self.bounds()
        axes = []
        for i, n in enumerate(shape):
            if hi[i] <= lo[i] or n <= 1:
                axes.append(np.array([0.5 * (lo[i] + hi[i]) if n > 1 else hi[i]
                                      if hi[i] <= lo[i] else lo[i]]))
            elif self.variables[i] in self.log_scale and lo[i] > 0:
                axes.append(np.geomspace(lo[i], hi[i], n))
            else:
                axes.append(np.linspace(lo[i], hi[i], n))
        mesh = np.meshgrid(*axes, indexing="ij")
        return [np.array(p) for p in np.stack([m.ravel() for m in mesh], 1)]

    # ------------------------------------------------------------------ peaks
    def law_peaks(self, x) -> dict:
        """The law's own peaks on a still vehicle: ``(limit, axis) -> expression``
        (torque, rate, power, angle_range), and ``("rate_peak", axis)``."""
        raise NotImplementedError

    def peaks(self, x) -> dict:
        """Peaks that the turntable limits bound, ``(limit, axis) -> expression`` (a
        number, a CasADi expression of ``x``, or a list of them): the law's own, plus the
        bounds of the vehicle's and the coupling terms, and the cost of heading
        isolation."""
        pk = self.law_peaks(x)
        acc_x = pk.pop(("acceleration", "x"), 0.0)
        dual = "x" in self.axes
        rx = pk.get(("rate", "x"), 0.0)
        d = self._iso
        if d is not None:
            # the inner axis also takes out the yaw: alpha = alpha_cmd + cos(beta) dpsi
            pk[("rate", "z")] = pk[("rate", "z")] + d["rate"] + (rx * d["swing"] if dual
                                                                 else 0.0)
            pk[("angle_range", "z")] = pk[("angle_range", "z")] + d["span"]
        rz = pk.get(("rate", "z"), 0.0)
        add = vehicle_torque_bounds(self.tt, self.motion, self.axes, rz, rx,
                                    self.simultaneous)
        if d is not None:
            I = self.tt.principal_inertia
            b = self.tt.axis("z")["viscous_friction"]
            if not dual:
                # I_z (psi'' + omega_dot_z) replaces I_z omega_dot_z: the block no longer
                # follows the yaw; the friction sees the yaw rate
                add["z"] = d["resid"] + b * d["rate"]
            else:
                add["z"] = (I[2] * (d["resid_dual"] + 2 * rx * d["rate"]
                                    + (rx * rx + acc_x) * d["swing"] + rx * d["w_yz"])
                            + abs(I[1] - I[0]) * (rx + d["w"]) ** 2 / 2
                            + b * (d["rate"] + rx * d["swing"]))
        for ax in self.axes:
            tq = pk[("torque", ax)]
            pk[("torque", ax)] = [e + add[ax] for e in tq] if isinstance(tq, list) \
                else tq + add[ax]
            pw = pk.get(("power", ax))
            if pw is not None:
                extra = add[ax] * pk[("rate", ax)]
                pk[("power", ax)] = [e + extra for e in pw] if isinstance(pw, list) \
                    else pw + extra
        return pk

    def _isolation_peaks(self) -> dict:
        """Peaks of the heading terms over the mission (yaw rate [rad/s], the largest
        heading change and its span [rad]) and the inner axis' torque bounds of the
        isolated law [N*m, or rad/s^2 for ``resid_dual``]."""
        dur = self.heading.duration
        t = np.linspace(0.0, dur, int(min(200_000, max(2000, dur / 0.25))))
        d, dd, _ = self.heading(t)
        I = self.tt.principal_inertia
        out = {"rate": float(np.max(np.abs(dd))), "swing": float(np.max(np.abs(d))),
               "span": float(np.ptp(d)), "resid": 0.0, "resid_dual": 0.0, "w_yz": 0.0,
               "w": 0.0}
        m = self.motion
        if m is not None and m.t.size:
            _, dd_m, ddd_m = self.heading(m.t)
            wd, w = m.omega_dot_ib_b, m.omega_ib_b
            out["rate"] = max(out["rate"], float(np.max(np.abs(dd_m))))
            out["resid"] = float(np.max(I[2] * np.abs(ddd_m + wd[:, 2]) + abs(I[1] - I[0])
                                        * (w[:, 0] ** 2 + w[:, 1] ** 2) / 2))
            out["resid_dual"] = float(np.max(np.abs(ddd_m + wd[:, 2]) + np.abs(wd[:, 1])))
            out["w_yz"] = float(np.max(np.hypot(w[:, 1], w[:, 2])))
            out["w"] = m.peak_rate
        return out

    def shape(self, x) -> dict:
        """Constraints of the family's own (``name -> expression <= 1``), beyond its box
        and the turntable's limits; none by default."""
        return {}

    def feasible(self, x, limits: dict) -> bool:
        """Whether ``x`` meets every limit (``(limit, axis) -> value``) and the family's
        shape constraints numerically."""
        x = np.asarray(x, float)
        if any(num_max(e) > 1 + 1e-9 for e in self.shape(x).values()):
            return False
        for key, expr in self.peaks(x).items():
            lim = limits.get(key)
            if lim is None or not math.isfinite(lim):
                continue
            if num_max(expr) > lim * (1 + 1e-9):
                return False
        return True

    def mean_rate(self, x) -> float:
        """Mean table rate [rad/s] (the largest over the axes), for the least-wear pick."""
        raise NotImplementedError

    def least_demanding(self) -> tuple[dict, dict]:
        """The family's least demanding law within the bounds that still cancels the
        mean projection of the horizontal biases (eq. 11): ``(need, law)`` with
        ``need`` ``(limit, axis) -> value`` [SI] and the law's parameters (SI)."""
        raise NotImplementedError


# ===================================================================== sinusoids

def _sin_torque(A, w, J, b, Tc):
    root = _casadi().sqrt if _is_symbolic(A) or _is_symbolic(w) else np.sqrt
    return A * w * root(b ** 2 + (J * w) ** 2) + Tc


def _sin_power(A, w, J, b, Tc):
    th = np.linspace(-math.pi / 2, math.pi / 2, 33)
    return [(-J * A * w ** 2 * math.sin(s) + b * A * w * math.cos(s) + Tc) * A * w
            * math.cos(s) for s in th]


class SinusoidalFamily(Family):
    """The sinusoid (12) on one axis: amplitude ``phi_m`` [rad] and period ``T`` [s]."""

    name = "sinusoidal"
    variables = ("amplitude", "period")
    units = {"amplitude": "rad", "period": "s"}
    coarse_shape = (3, 32)
    dense_shape = (15, 160)
    log_scale = ("period",)
    trust = (("lin", 0.1), ("log", 1.03))

    def scales(self):
        return np.array([1.0, 100.0])

    def default_bounds(self):
        dur = float(self.design.mission.duration)
        hi = _amplitude_max(self.tt.axis(self.axes[0])["angle_range"])
        return np.array([min(MIN_AMPLITUDE, hi), 20.0]), np.array([hi, dur / 4])

    def base_law(self, x):
        return Sinusoidal(float(x[0]), float(x[1]), self.axes[0])

    def law_keys(self, x):
        return {"law": "sinusoidal", "axis": self.axes[0],
                "amplitude": f'"{float(x[0])!r} rad"', "period": f'"{float(x[1])!r} s"',
                "outer_amplitude": '"0 rad"'}

    def law_peaks(self, x):
        ax = self.axes[0]
        p = self.tt.axis(ax)
        A, w = x[0], 2 * math.pi / x[1]
        J, b, Tc = p["inertia"], p["viscous_friction"], p["coulomb_friction"]
        return {("torque", ax): _sin_torque(A, w, J, b, Tc), ("rate", ax): A * w,
                ("power", ax): _sin_power(A, w, J, b, Tc), ("angle_range", ax): 2 * A}

    def coarse(self):
        # the objective is smooth in the amplitude and multimodal in the period (the
        # table's phase at each manoeuvre): a dense scan of the period at the J0-zero
        # amplitude (or the widest swing the cable allows), plus a few other amplitudes
        pts = super().coarse()
        lo, hi = self.bounds()
        A = min(max(J0_ZERO, lo[0]), hi[0])
        n = self.dense_shape[1]
        return pts + [np.array([A, T]) for T in np.geomspace(lo[1], hi[1], n)]

    def cells(self):
        # zoom and trust cells: 0.1 rad of amplitude, one step of the period scan
        lo, hi = self.bounds()
        n = self.dense_shape[1]
        return [("lin", 0.1) if hi[0] > lo[0] else None,
                ("log", (hi[1] / lo[1]) ** (1.0 / (n - 1))) if hi[1] > lo[1] else None]

    def mean_rate(self, x):
        return 4 * x[0] / x[1]

    def least_demanding(self):
        # every peak grows with the amplitude and the rate: the smallest, slowest
        # sinusoid of the box is the least demanding on every limit
        lo, hi = self.bounds()
        A, T = lo[0], hi[1]
        pk = {k: num_max(v) for k, v in self.peaks(np.array([A, T])).items()}
        return pk, {"amplitude": A, "period": T}


class DualSinusoidalFamily(Family):
    """Sinusoids on both axes at once: inner amplitude and period, outer amplitude and
    period (the outer one modulates the vertical sensors' biases)."""

    name = "sinusoidal-dual"
    variables = ("amplitude", "period", "outer_amplitude", "outer_period")
    units = {"amplitude": "rad", "period": "s", "outer_amplitude": "rad",
             "outer_period": "s"}
    coarse_shape = (2, 8, 2, 4)
    dense_shape = (5, 28, 5, 14)
    log_scale = ("period", "outer_period")
    trust = (("lin", 0.1), ("log", 1.05), ("lin", 0.1), ("log", 1.05))

    def _axes(self):
        return ("z", "x")

    def scales(self):
        return np.array([1.0, 100.0, 1.0, 100.0])

    def default_bounds(self):
        dur = float(self.design.mission.duration)
        hz = _amplitude_max(self.tt.axis("z")["angle_range"])
        hx = _amplitude_max(self.tt.axis("x")["angle_range"])
        return (np.array([min(MIN_AMPLITUDE, hz), 20.0, min(MIN_AMPLITUDE, hx), 20.0]),
                np.array([hz, dur / 4, hx, dur / 4]))

    def base_law(self, x):
        return Sinusoidal(float(x[0]), float(x[1]), "z", float(x[2]), float(x[3]))

    def law_keys(self, x):
        return {"law": "sinusoidal", "axis": "z", "amplitude": f'"{float(x[0])!r} rad"',
                "period": f'"{float(x[1])!r} s"', "outer_amplitude": f'"{float(x[2])!r} rad"',
                "outer_period": f'"{float(x[3])!r} s"'}

    def law_peaks(self, x):
        pz, px = self.tt.axis("z"), self.tt.axis("x")
        A, w, B, wx = x[0], 2 * math.pi / x[1], x[2], 2 * math.pi / x[3]
        I = self.tt.principal_inertia
        Jx = self.tt.outer_gimbal_inertia + max(I[0], I[1])
        return {("torque", "z"): _sin_torque(A, w, pz["inertia"], pz["viscous_friction"],
                                             pz["coulomb_friction"]),
                ("rate", "z"): A * w,
                ("power", "z"): _sin_power(A, w, pz["inertia"], pz["viscous_friction"],
                                           pz["coulomb_friction"]),
                ("angle_range", "z"): 2 * A,
                ("torque", "x"): _sin_torque(B, wx, Jx, px["viscous_friction"],
                                             px["coulomb_friction"]),
                ("rate", "x"): B * wx,
                ("power", "x"): _sin_power(B, wx, Jx, px["viscous_friction"],
                                           px["coulomb_friction"]),
                ("angle_range", "x"): 2 * B, ("acceleration", "x"): B * wx * wx}

    def coarse(self):
        pts = super().coarse()
        lo, hi = self.bounds()
        A = min(max(J0_ZERO, lo[0]), hi[0])
        B = min(max(J0_ZERO, lo[2]), hi[2])
        Ts = np.geomspace(lo[1], hi[1], 16)
        return pts + [np.array([A, T, B, Tx]) for T in Ts for Tx in Ts[::3]]

    def mean_rate(self, x):
        return max(4 * x[0] / x[1], 4 * x[2] / x[3])

    def least_demanding(self):
        lo, hi = self.bounds()
        x = np.array([lo[0], hi[1], lo[2], hi[3]])
        pk = {k: num_max(v) for k, v in self.peaks(x).items()}
        return pk, {"amplitude": x[0], "period": x[1], "outer_amplitude": x[2],
                    "outer_period": x[3]}


# ===================================================================== continuous

class ContinuousFamily(Family):
    """Continuous rotation at a rate ``v`` [rad/s] (one turn per ``2 pi / v``); the
    table turns without end, so it needs slip rings (``turntable.angle_range =
    "unlimited"``)."""

    name = "continuous"
    variables = ("rate",)
    units = {"rate": "rad/s"}
    coarse_shape = (40,)
    dense_shape = (400,)
    log_scale = ("rate",)
    trust = (("log", 1.03),)

    def scales(self):
        return np.array([self.tt.axis(self.axes[0])["max_rate"]])

    def default_bounds(self):
        p = self.tt.axis(self.axes[0])
        dur = float(self.design.mission.duration)
        return np.array([max(8 * math.pi / dur, 1e-4 * p["max_rate"])]), \
            np.array([p["max_rate"]])

    def base_law(self, x):
        return Continuous(float(x[0]), self.axes[0])

    def law_keys(self, x):
        return {"law": "continuous", "axis": self.axes[0], "rate": f'"{float(x[0])!r} rad/s"'}

    def law_peaks(self, x):
        ax = self.axes[0]
        p = self.tt.axis(ax)
        v = x[0]
        tq = p["viscous_friction"] * v + p["coulomb_friction"]
        return {("torque", ax): tq, ("rate", ax): v, ("power", ax): tq * v,
                ("angle_range", ax): math.inf}

    def mean_rate(self, x):
        return float(x[0])

    def least_demanding(self):
        ax = self.axes[0]
        p = self.tt.axis(ax)
        if math.isfinite(p["angle_range"]):
            raise Infeasibility("scheme_swing", self.name, "angle_range", math.inf,
                                p["angle_range"], {"scheme": "continuous rotation"}).error()
        lo, _ = self.bounds()
        pk = {k: num_max(v) for k, v in self.peaks(lo).items()}
        return pk, {"rate": float(lo[0])}


# ===================================================================== reversing

class TrapezoidalFamily(Family):
    """Trapezoidal-rate reversing law, parametrised by the peak rate ``v``, the fraction
    ``r = v^2 / (a S)`` of each half-cycle's swing spent accelerating and decelerating
    (``r = 1``: a triangular rate profile, no cruise) and the sweep ``S``; the
    acceleration is ``a = v^2 / (r S)``. This keeps the box ``0 < r <= 1`` in place of
    the constraint ``v^2 <= a S`` and scales well."""

    name = "trapezoidal-reversing"
    variables = ("rate", "accel_fraction", "sweep")
    units = {"rate": "rad/s", "accel_fraction": "1", "sweep": "rad"}
    coarse_shape = (16, 3, 3)
    dense_shape = (60, 8, 8)
    log_scale = ("rate",)
    trust = (("log", 1.05), ("lin", 0.05), ("lin", 0.2))

    def scales(self):
        return np.array([self.tt.axis(self.axes[0])["max_rate"], 1.0, math.pi])

    def default_bounds(self):
        p = self.tt.axis(self.axes[0])
        rng = min(p["angle_range"], 4 * math.pi)
        return (np.array([1e-3 * p["max_rate"], 0.005, 0.25 * min(rng, math.pi)]),
                np.array([p["max_rate"], 1.0, rng]))

    @staticmethod
    def _vas(x):
        v, r, S = x[0], x[1], x[2]
        return v, v * v / (r * S), S

    def base_law(self, x):
        v, a, S = self._vas(x)
        return TrapezoidalReversing(float(v), float(S), float(a), self.axes[0])

    def law_keys(self, x):
        v, a, S = self._vas(x)
        return {"law": "trapezoidal-reversing", "axis": self.axes[0],
                "rate": f'"{float(v)!r} rad/s"', "sweep": f'"{float(S)!r} rad"',
                "acceleration": f'"{float(a)!r} rad/s^2"'}

    def law_peaks(self, x):
        ax = self.axes[0]
        p = self.tt.axis(ax)
        v, a, S = self._vas(x)
        tq = p["inertia"] * a + p["viscous_friction"] * v + p["coulomb_friction"]
        return {("torque", ax): tq, ("rate", ax): v, ("power", ax): tq * v,
                ("angle_range", ax): S}

    def shape(self, x) -> dict:
        """The ramps last at least 8 steps of the objective's grid (``v / a >= 8 dt``),
        which resolves them at the step midpoints: ``8 dt a / v <= 1``."""
        v, a, _ = self._vas(x)
        return {"ramp": 8 * self.step * a / v}

    def report(self, x):
        v, a, S = self._vas(np.asarray(x, float))
        return {"rate": float(v), "acceleration": float(a), "sweep": float(S),
                "accel_fraction": float(x[1]), "period": float(2 * (S / v + v / a))}

    def mean_rate(self, x):
        v, a, S = self._vas(np.asarray(x, float))
        return S / (S / v + v / a)

    def least_demanding(self):
        # the slowest triangular reversal: the widest sweep needs the least torque, the
        # narrowest the least swing; each limit is tested at its own extreme
        lo, hi = self.bounds()
        xs = [np.array([lo[0], 1.0, S]) for S in (lo[2], hi[2])]
        pks = [{k: num_max(v) for k, v in self.peaks(x).items()} for x in xs]
        pk = {k: min(p[k] for p in pks) for k in pks[0]}
        x = xs[1]
        v, a, _ = self._vas(x)
        return pk, {"rate": float(v), "acceleration": float(a)}


# ===================================================================== indexing

class IndexingFamily(Family):
    """Rotate-and-dwell on a built-in scheme (the option): rotate time ``t_r`` [s] and
    dwell [s], the same for every position, each turn a cycloid."""

    name = "indexing"
    variables = ("rotate_time", "dwell")
    units = {"rotate_time": "s", "dwell": "s"}
    coarse_shape = (6, 24)
    dense_shape = (30, 48)
    log_scale = ("rotate_time", "dwell")
    trust = (("log", 1.1), ("log", 1.1))
    simultaneous = False

    def __init__(self, design, tt, motion=None, bounds=None, heading=None, option=None,
                 step=None):
        self.scheme = option or INDEXING_SCHEMES[self.name][0]
        if self.scheme not in SCHEMES or scheme_axes(self.scheme) != _FAMILY_AXES[self.name]:
            raise AnalysisUnavailableError(
                f"the {self.name} family chooses among the schemes "
                f"{', '.join(INDEXING_SCHEMES[self.name])}; {self.scheme!r} turns "
                f"{'two axes' if self.name == 'indexing' else 'one axis'}")
        rows = scheme_positions(self.scheme)
        self.rows = rows
        self.turn_axis = [r["axis"] for r in rows]
        self.turns = np.array([r["angle"] for r in rows])
        super().__init__(design, tt, motion, bounds, heading, self.scheme, step)
        # swing of each axis, and the inner angle at each outer turn
        ang = {"z": 0.0, "x": 0.0}
        lo, hi = {"z": 0.0, "x": 0.0}, {"z": 0.0, "x": 0.0}
        self.inner_at_outer = []
        for ax, th in zip(self.turn_axis, self.turns):
            if ax == "x":
                self.inner_at_outer.append(ang["z"])
            ang[ax] += th
            lo[ax], hi[ax] = min(lo[ax], ang[ax]), max(hi[ax], ang[ax])
        self.swing = {ax: hi[ax] - lo[ax] for ax in self.axes}

    def _axes(self):
        return scheme_axes(self.scheme)

    def scales(self):
        return np.array([10.0, 100.0])

    def default_bounds(self):
        # a turn of at least 8 steps of the objective's grid (self.step), which resolves
        # it at the step midpoints to 1e-4 (tests/test_objective.py)
        dur = float(self.design.mission.duration)
        n = len(self.turns)
        return np.array([max(0.5, 8 * self.step), 1.0]), np.array([300.0, dur / (4 * n)])

    def base_law(self, x):
        return Indexing(scheme_positions(self.scheme, float(x[1]), float(x[0])),
                        scheme=self.scheme)

    def law_keys(self, x):
        return {"law": "indexing", "scheme": self.scheme, "positions": "[]",
                "rotate_time": f'"{float(x[0])!r} s"', "dwell": f'"{float(x[1])!r} s"'}

    def axis_inertia(self, ax: str) -> float:
        """Inertia [kg*m^2] the axis turns at its turns (the outer one at its largest over
        the inner angles at its turns)."""
        if ax == "z":
            return float(self.tt.axis("z")["inertia"])
        return float(np.max(self.tt.outer_inertia(np.array(self.inner_at_outer))))

    def law_peaks(self, x):
        tr = x[0]
        u = np.linspace(0, 1, 65)
        out = {}
        for ax in self.axes:
            p = self.tt.axis(ax)
            th = float(np.max(np.abs(self.turns[[a == ax for a in self.turn_axis]])))
            J = self.axis_inertia(ax)
            tq = [J * th / tr ** 2 * 2 * math.pi * math.sin(2 * math.pi * s)
                  + p["viscous_friction"] * th / tr * (1 - math.cos(2 * math.pi * s))
                  + p["coulomb_friction"] for s in u]
            rate = [th / tr * (1 - math.cos(2 * math.pi * s)) for s in u]
            out[("torque", ax)] = tq
            out[("rate", ax)] = 2 * th / tr
            out[("power", ax)] = [a * b for a, b in zip(tq, rate)]
            out[("angle_range", ax)] = self.swing[ax]
            if ax == "x":
                out[("acceleration", ax)] = 2 * math.pi * th / tr ** 2
        return out

    def report(self, x):
        out = super().report(x)
        out["period"] = float(len(self.turns) * (x[0] + x[1]))
        return out

    def mean_rate(self, x):
        per_axis = [float(np.sum(np.abs(self.turns[[a == ax for a in self.turn_axis]])))
                    for ax in self.axes]
        return max(per_axis) / (len(self.turns) * (x[0] + x[1]))

    def least_demanding(self):
        # the slowest admissible turn; a scheme that swings wider than the cable allows
        # cannot be helped by any timing
        for ax in self.axes:
            p = self.tt.axis(ax)
            if self.swing[ax] > p["angle_range"] * (1 + 1e-12) + (
                    self._iso["span"] if self._iso is not None and ax == "z" else 0.0):
                raise Infeasibility("scheme_swing", self.name, "angle_range",
                                    self.swing[ax], p["angle_range"],
                                    {"scheme": self.scheme}).error()
        lo, hi = self.bounds()
        pk = {k: num_max(v) for k, v in self.peaks(np.array([hi[0], lo[1]])).items()}
        return pk, {"scheme": self.scheme, "rotate_time": float(hi[0])}


class DualIndexingFamily(IndexingFamily):
    """Rotate-and-dwell on a built-in dual-axis scheme (``8-position-dual``,
    ``16-position``)."""

    name = "indexing-dual"


def family_options(name: str) -> tuple:
    """The discrete options of a family (its indexing schemes), or ``(None,)``."""
    return INDEXING_SCHEMES.get(family_name(name), (None,))


def make_family(name: str, design, tt: Turntable, motion: VehicleMotion | None = None,
                bounds: dict | None = None, heading: HeadingHistory | None = None,
                option: str | None = None, step: float | None = None) -> Family:
    """The :class:`Family` of ``name`` (one of :data:`FAMILIES`; ``"reversing"`` is
    accepted for ``"trapezoidal-reversing"``), for one of its options, on an objective
    of time step ``step`` (default ``analysis.covariance_step``).

    Raises
    ------
    DesignError
        For an unknown family (key ``--family``) or unknown bounded variables.
    """
    return _registry.family_class(name)(design, tt, motion, bounds, heading, option, step)


def design_family(design) -> tuple[str, str | None]:
    """The family of a design's own law and its option (the scheme), for ``insdesign
    optimize`` without ``--family``.

    Raises
    ------
    AnalysisUnavailableError
        For a law no family optimises (``none``, the ideal and lagged reversing laws, a
        tabulated law, an indexing table given row by row), naming it and the families.
    """
    r = design.rotation
    law = r.law
    if law == "sinusoidal":
        return ("sinusoidal-dual" if (r.outer_amplitude or 0.0) > 0 else "sinusoidal"), None
    if law in ("continuous", "trapezoidal-reversing"):
        return law, None
    if law == "indexing" and not r.positions:
        return ("indexing" if scheme_axes(r.scheme) == ("z",) else "indexing-dual"), \
            r.scheme
    why = {"none": "the design does not rotate",
           "reversing": "the ideal reversing law needs an infinite torque at each reversal",
           "lagged-reversing": "the lagged reversing law is the paper's fixed real law",
           "tabulated": "a tabulated law has no parameters to tune",
           "indexing": "an indexing table given row by row (rotation.positions) is not "
                       "one of the built-in schemes"}.get(law, "it has no family")
    raise AnalysisUnavailableError(
        f"the design's rotation law {law!r} is not optimised ({why}); choose a family "
        f"with --family NAME (one of {', '.join(FAMILIES)}) or --family all")


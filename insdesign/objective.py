"""Navigation-error objective of a rotation law, from the linear error model (5)-(8).

The objective is built from the horizontal position sigma ``sigma_h(t) = sqrt(sigma_E^2 +
sigma_N^2)`` [m] caused by the sensor errors of the design's IMU under any rotation law,
single- or dual-axis (``C_bs = R_x(outer) R_z(inner)``, eq. 9). It is built from the
error equations, not from a hand-picked formula, and it evaluates a batch of laws at once
(numpy), fast enough for a dense grid and for IPOPT (:mod:`insdesign.optimization`).

Which statistic of ``sigma_h(t)`` (design key ``analysis.objective``, :data:`OBJECTIVES`)
------------------------------------------------------------------------------------
``"end-window"`` (the default)
    ``sqrt(E[sigma_h^2(t_e)])`` with the end time ``t_e`` uniform over the last
    ``analysis.objective_window`` (a fraction, default 10%) of the mission: the final
    sigma averaged over an uncertain end time. It does not hinge on one instant, so the
    period of the law is not tuned to the phase of the table at the mission end.
``"final"``
    ``sigma_h`` at the mission end (the objective of version 0.1).
``"mission-rms"``
    ``sqrt(mean sigma_h^2)`` over the whole mission.

Each is ``sqrt(sum_j w_j sigma_h^2(t_j))`` over end times ``t_j`` with weights ``w_j``
(:class:`EndTimes`; trapezoid weights on a grid of about 60 s).

Method (exact for the linear model, an adjoint / convolution form of eq. 8)
---------------------------------------------------------------------------
The error state ``x = [dE, dN, dU, dVE, dVN, dVU, phiE, phiN, phiU]`` of
:func:`insdesign.error_model.pinson.nav_matrix` obeys eqs. (5)-(7), ``x' = F(t) x + G(t) r``,
with ``G = [[0, 0], [C_ns, 0], [0, C_ns]]`` and ``C_ns = C_nb(t) C_bs(t)``. ``F(t)``
depends on the path only, not on the law. So the horizontal rows of the transition
matrix to each end time, ``Lambda_j(t) = S Phi(t_j, t)``, are computed once by one
backward sweep of the exact step transition matrices, and the horizontal error at
``t_j`` is a convolution

    dp_j = sum_{k < j} W_jk C_bs,k u_k,      W_jk = S Phi(t_j, t_k+1) Gamma_k B C_nb,k,

of the sensor-frame error signal ``u_k`` with the fixed kernel ``W_jk`` (2 x 3 per step,
body frame). The law enters only through ``C_bs`` and the sensed signals. The error
sources (:class:`insdesign.sensors.TriadSpec`) and their sensor-frame signatures are

* constant bias ``b_i``: ``u_i = 1``; scale factor ``k_i``: ``u_i = omega_i`` (gyro) or
  ``f_i`` (accel), the sensed rate or specific force of sensor axis ``i``, with
  ``omega_s = C_sb omega_ib_b + omega_bs_s`` and ``f_s = C_sb f_b``; scale-factor
  asymmetry: ``u_i = |omega_i|``; misalignment ``m_ij``: ``u_i = omega_j`` or ``f_j``.
  Each is a random constant, so it adds ``sigma^2 sum_j w_j |dp_j|^2``;
* Gauss-Markov instability (``sigma``, ``tau``): ``sigma^2 sum_j w_j sum_kl a_jk .
  a_jl rho^|k-l|``, ``rho = exp(-dt / tau)``, on block sums of ``L <= tau / 100`` steps
  (error below 1% of the Gauss-Markov term), by a first-order recursion;
* white noise (ARW, VRW) of density ``n``: ``(n^2 / dt) sum_j w_j sum_k |a_jk|^2``.

Evaluation: the kernels factor through the 9 error states at the end times,
``W_jk = P_s[j] Z_k`` with ``Z_k = Phi(t_e, t_k+1) Gamma_k B C_nb,k`` for the step ``k``
in the segment ``s`` that ends at the end time ``t_e``, so one compiled pass over the
grid (:func:`insdesign.kernels.objective_sums`) accumulates 9-vectors per source and
law, mapped to the 2 x M rows only at the segment ends. ``engine="numpy"`` evaluates the
same sums by array products on the unfactored kernels (the reference of the tests).

The intra-period ripple, the modulation of the slowly varying errors, the Schuler-loop
response and the rate-dependent errors are all in, with no averaging error; the only
approximations are the sampling of the law at the step midpoints (``substeps`` > 1 takes
the mean of each step's signal over Gauss-Legendre nodes), the Gauss-Markov blocks and a
rounded ``|omega|`` (``abs_smoothing``) in the asymmetry term. Validation: against
:func:`insdesign.covariance_analysis.covariance_analysis` (a P-propagation of the augmented model
with the same ``F``) to about 1e-5 stationary and 1e-4 on the default flight, for the
final and the end-window statistics (``tests/test_objective.py``). The turntable
angle-sensor error (the error of C in eq. 3)
enters only the aircraft attitude ``D = A C``, not the navigation solution.

The angles and rates of a law on the grid are :meth:`insdesign.rotation.RotationLaw.
evaluate`'s: the objective, the covariance engine and the simulation see the same table
angles (a heading-isolated law included).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from . import bias_walk, kernels
from .error_model.pinson import nav_matrix
from .errors import ArgumentError, DesignError
from .sensors import ImuSpec

#: All error-source groups the objective knows, ``"<triad>.<term>"``.
SOURCES = ("gyro.bias", "gyro.bias_instability", "gyro.arw", "gyro.scale_factor",
           "gyro.scale_factor_asymmetry", "gyro.misalignment",
           "accel.bias", "accel.bias_instability", "accel.vrw", "accel.scale_factor",
           "accel.misalignment", "gyro.rrw", "accel.rrw")

#: The statistics of ``sigma_h(t)`` the objective can minimise (``analysis.objective``).
OBJECTIVES = ("end-window", "final", "mission-rms")
#: Default fraction of the mission over which ``"end-window"`` averages.
DEFAULT_WINDOW = 0.1
#: Target spacing of the end times of the averaged objectives [s].
END_TIME_SPACING = 120.0
#: Most end times of an averaged objective.
MAX_END_TIMES = 61
#: Laws evaluated together (memory ~ K x BATCH x 8 bytes per array).
BATCH = 8
#: How the objective is evaluated: ``"compiled"`` (the default, one compiled pass over
#: the grid, :func:`insdesign.kernels.objective_sums`) or ``"numpy"`` (array products,
#: the reference the compiled pass is tested against).
ENGINES = ("compiled", "numpy")


# ===================================================================== reference path

@dataclass
class ReferencePath:
    """The reference path, sampled at the midpoints of the objective grid.

    Attributes
    ----------
    t : ndarray (K,)
        Midpoint times [s]; the steps are ``[k dt, (k+1) dt]``.
    dt : float
        Step [s].
    lat, alt : ndarray (K,)
        Latitude [rad] and altitude [m].
    v_n, f_n : ndarray (K, 3)
        Velocity [m/s] and specific force [m/s^2] in ``n`` (ENU).
    C_nb : ndarray (K, 3, 3)
        Body attitude (the paper's D).
    omega_ib_b : ndarray (K, 3)
        Body angular rate relative to inertial space, in ``b`` [rad/s].
    source : str
        Where the path came from.
    """

    t: NDArray
    dt: float
    lat: NDArray
    alt: NDArray
    v_n: NDArray
    f_n: NDArray
    C_nb: NDArray
    omega_ib_b: NDArray
    source: str = ""

    @property
    def duration(self) -> float:
        """Length of the grid [s]."""
        return self.dt * self.t.size

    @property
    def f_b(self) -> NDArray:
        """Specific force in ``b`` [m/s^2], (K, 3)."""
        return np.einsum("kji,kj->ki", self.C_nb, self.f_n)


def reference_path(design, dt: float) -> ReferencePath:
    """The reference path of a design's mission on a grid of step about ``dt`` [s].

    The step is reduced to ``duration / ceil(duration / dt)`` so that it divides the
    mission. The path is sampled, at the step midpoints, from
    :func:`insdesign.trajectory.build_trajectory`: the same truth as the covariance
    analysis and the simulation.
    """
    from .trajectory import build_trajectory
    duration = float(design.mission.duration)
    n = int(math.ceil(duration / dt - 1e-9))
    if n < 10:
        raise DesignError(f"the mission duration {duration:g} s must span at least 10 "
                          f"objective steps of {dt:g} s", "mission.duration")
    dt = duration / n          # the largest step <= dt that divides the mission
    t = (np.arange(n) + 0.5) * dt
    st = build_trajectory(design).sample(t)
    return ReferencePath(t, float(dt), np.asarray(st.lat, float), np.asarray(st.alt, float),
                         np.asarray(st.V_n, float), np.asarray(st.f_n, float),
                         np.asarray(st.C_nb, float), np.asarray(st.omega_ib_b, float),
                         "insdesign.trajectory")


# ===================================================================== end times

@dataclass(frozen=True)
class EndTimes:
    """The instants whose horizontal variances the objective averages.

    Attributes
    ----------
    kind : str
        One of :data:`OBJECTIVES`.
    index : ndarray of int (M,)
        Step counts: end time ``j`` is ``index[j] * dt`` (1 <= index <= K).
    times : ndarray (M,)
        The end times [s].
    weights : ndarray (M,)
        Non-negative weights summing to 1 (trapezoid weights of a uniform average).
    window : float
        Fraction of the mission averaged over (1 for ``"mission-rms"``, 0 for
        ``"final"``).
    """

    kind: str
    index: NDArray
    times: NDArray
    weights: NDArray
    window: float


def end_times(kind: str, steps: int, dt: float, window: float = DEFAULT_WINDOW
              ) -> EndTimes:
    """The end times and weights of the objective ``kind`` on a grid of ``steps`` x ``dt``.

    Parameters
    ----------
    kind : {'end-window', 'final', 'mission-rms'}
    steps : int
        Steps of the grid (K).
    dt : float
        Step [s].
    window : float
        Fraction of the mission (0, 1] averaged by ``"end-window"``.

    Raises
    ------
    DesignError
        For an unknown kind (key ``analysis.objective``) or a window outside (0, 1]
        (key ``analysis.objective_window``).
    """
    if kind not in OBJECTIVES:
        raise DesignError(f"unknown objective {kind!r}; choose one of "
                          f"{', '.join(OBJECTIVES)}", "analysis.objective")
    if kind == "final":
        return EndTimes(kind, np.array([steps]), np.array([steps * dt]), np.ones(1), 0.0)
    if kind == "mission-rms":
        window = 1.0
    if not (0.0 < float(window) <= 1.0):
        raise DesignError(f"must be a fraction of the mission in (0, 1], got {window!r}",
                          "analysis.objective_window")
    first = steps - int(round(window * steps))
    span = (steps - first) * dt
    m = int(min(MAX_END_TIMES, max(3, math.ceil(span / END_TIME_SPACING) + 1)))
    index = np.unique(np.round(np.linspace(max(first, 0), steps, m)).astype(int))
    if kind == "mission-rms":
        index = index[index > 0] if index[0] == 0 else index
        index = np.unique(np.r_[0, index])
    t = index * dt
    w = np.zeros(index.size)
    h = np.diff(t)
    w[:-1] += h / 2
    w[1:] += h / 2
    keep = index > 0                   # sigma_h(0) = 0: it adds nothing but a weight
    return EndTimes(kind, index[keep], t[keep], w[keep] / w.sum(), float(window))


# ===================================================================== error model (5)

def error_dynamics(path: ReferencePath, vertical_channel: str = "baro-damped") -> NDArray:
    """System matrices ``F_k`` (K, 9, 9) of the error equations (5) along ``path``.

    They are :func:`insdesign.error_model.pinson.nav_matrix`, the same model the covariance
    analysis uses: states ``[dE, dN, dU, dVE, dVN, dVU, phiE, phiN, phiU]`` [m, m/s, rad]
    in ENU, with ``C_ns_computed = (I + [phi x]) C_ns`` so that a sensor-frame gyro error
    enters as ``+C_ns dw_s`` (eq. 7). For ``vertical_channel = "none"`` the vertical
    position and velocity errors are held at zero (their rows and columns are cleared),
    which keeps the 9-state layout of the kernels.
    """
    none = vertical_channel == "none"
    F = nav_matrix(path.lat, path.alt, path.v_n, path.f_n,
                   "free" if none else vertical_channel)
    if none:
        F[:, [2, 5], :] = 0.0
        F[:, :, [2, 5]] = 0.0
    return F


def horizontal_kernel(path: ReferencePath, F: NDArray, index: NDArray | None = None
                      ) -> tuple[NDArray, NDArray]:
    """Kernels ``W_jk`` from body-frame gyro and accel errors to ``dp_E, dp_N`` at the
    end times ``index * dt``.

    ``W_jk = S Phi(t_j, t_{k+1}) Gamma_k B C_nb(t_k)`` for ``k < index[j]`` (zero after),
    with ``Phi_k = expm(F_k dt)`` and ``Gamma_k = int_0^dt expm(F_k s) ds`` (exact for
    inputs constant over a step), by one backward sweep for all end times.

    Parameters
    ----------
    index : ndarray of int (M,), optional
        End steps (default: the mission end only).

    Returns
    -------
    W_gyro, W_accel : ndarray (K, M, 2, 3)
        Horizontal position error [m] at each end time per body-frame error [rad/s,
        m/s^2] held over step ``k``.
    """
    K, dt = path.t.size, path.dt
    index = np.array([K]) if index is None else np.asarray(index, int)
    Phi, Gam = _step_matrices(F, dt)
    M = index.size
    lam = np.zeros((K, M, 2, 9))
    L = np.zeros((M, 2, 9))
    starts = {}
    for j, e in enumerate(index):
        starts.setdefault(int(e), []).append(j)
    for k in range(K - 1, -1, -1):
        for j in starts.get(k + 1, ()):
            L[j, 0, 0] = L[j, 1, 1] = 1.0
        lam[k] = L
        L = L @ Phi[k]
    LG = np.matmul(lam.reshape(K, 2 * M, 9), Gam)
    W_gyro = np.matmul(LG[..., 6:9], path.C_nb).reshape(K, M, 2, 3)
    W_accel = np.matmul(LG[..., 3:6], path.C_nb).reshape(K, M, 2, 3)
    return W_gyro, W_accel


def _step_matrices(F: NDArray, dt: float, order: int = 10) -> tuple[NDArray, NDArray]:
    """``Phi_k = expm(F_k dt)`` and ``Gamma_k = int_0^dt expm(F_k s) ds`` for a batch.

    Scaling and squaring: the Taylor series ``Gamma = h sum (F h)^n / (n+1)!`` (Horner
    form) on ``h = dt / 2^s`` with ``||F h||_inf <= 0.5``, and from it ``Phi = I + F
    Gamma`` (the series of ``Phi`` to one order more), then ``s`` doublings ``Gamma <-
    Gamma + Phi Gamma``, ``Phi <- Phi Phi``. The order is the least (at most ``order``)
    whose first dropped term ``||F h||^(m+1) / (m+1)!`` is below 1e-17 (order 10 at the
    norm 0.5: 1e-11 relative to the Schuler-scale terms, below 1e-13 in the result).
    Vectorised over the batch.
    """
    n = F.shape[1]
    norm = float(np.max(np.abs(F * dt).sum(axis=2))) if F.size else 0.0
    sq = max(0, int(math.ceil(math.log2(norm / 0.5)))) if norm > 0.5 else 0
    h = dt / 2 ** sq
    nh, m, term = norm / 2 ** sq, 1, norm / 2 ** sq
    while m < order and term * nh / (m + 1) > 1e-17:
        m += 1
        term *= nh / m
    order = m
    A = F * h
    d = np.arange(n)
    G = np.zeros_like(A)
    G[:, d, d] = 1.0
    T = np.empty_like(A)
    for m in range(order, 0, -1):           # in place: G <- I + A G / (m + 1)
        np.matmul(A, G, out=T)
        np.divide(T, m + 1, out=T)
        T[:, d, d] += 1.0
        G, T = T, G
    P = np.matmul(A, G)
    P[:, d, d] += 1.0
    G *= h
    for _ in range(sq):
        np.matmul(P, G, out=T)
        G += T
        np.matmul(P, P, out=T)
        P, T = T, P
    return P, G


# ===================================================================== lazy algebra
# Entries of C_bs and the sensed signals are numpy arrays (K, N) or the Python floats
# 0.0 and 1.0 where an axis is not driven; products with them are skipped.

def _mul(a, b):
    if isinstance(a, float):
        if a == 0.0:
            return 0.0
        if a == 1.0:
            return b
        if isinstance(b, float):
            return a * b
    if isinstance(b, float):
        if b == 0.0:
            return 0.0
        if b == 1.0:
            return a
    return a * b


def _add(a, b):
    if isinstance(a, float) and a == 0.0:
        return b
    if isinstance(b, float) and b == 0.0:
        return a
    return a + b


def _is_zero(a) -> bool:
    return isinstance(a, float) and a == 0.0


def _C_bs(alpha, beta):
    """``C_bs = R_x(beta) R_z(alpha)`` entry by entry (eq. 9), lazy in absent axes."""
    ca, sa = (1.0, 0.0) if alpha is None else (np.cos(alpha), np.sin(alpha))
    cb, sb = (1.0, 0.0) if beta is None else (np.cos(beta), np.sin(beta))
    nsa = 0.0 if isinstance(sa, float) else -sa
    nsb = 0.0 if isinstance(sb, float) else -sb
    return [[ca, nsa, 0.0],
            [_mul(cb, sa), _mul(cb, ca), nsb],
            [_mul(sb, sa), _mul(sb, ca), cb]]


# ===================================================================== the objective

class NavigationObjective:
    """A statistic of the horizontal position sigma over the mission [m], as a function
    of the rotation law (single- or dual-axis), evaluated for a batch of laws at once.

    Parameters
    ----------
    design : insdesign.design.Design
        Mission, IMU and analysis settings (the rotation law is *not* read from it).
    dt : float, optional
        Objective step [s]; default ``analysis.covariance_step``. It must resolve the
        fastest law to be evaluated (about 30 steps per period or more).
    sources : iterable of str, optional
        Error-source groups to include (names in :data:`SOURCES`); default all.
    kind : str, optional
        One of :data:`OBJECTIVES`; default ``analysis.objective``.
    window : float, optional
        Fraction of the mission averaged by ``"end-window"``; default
        ``analysis.objective_window``.
    abs_smoothing : float, optional
        ``eps`` [rad/s] of the smooth ``|w| ~ sqrt(w^2 + eps^2)`` in the asymmetry term
        of the gyros that sense a table rate (the others use ``eps / 1000``), so that the
        objective is smooth in the law's parameters. The bias it adds to the rectified
        mean rate is of order ``eps^2 / (peak rate)`` (0.01% at the default 2e-4 rad/s
        and the paper's law).
    substeps : int, optional
        Gauss-Legendre nodes per step at which the law's signals are averaged (1: the
        step midpoint).
    engine : {'compiled', 'numpy'}, optional
        How the sums are evaluated (:data:`ENGINES`); the two agree to rounding.

    Attributes
    ----------
    t : ndarray (K,)
        Midpoint times of the grid [s].
    kind, window : str, float
        The statistic and its window (see the module docstring).
    ends : EndTimes
        The end times and weights.
    engine : str
        How the sums are evaluated (:data:`ENGINES`).
    """

    def __init__(self, design, dt: float | None = None, sources=None,
                 kind: str | None = None, window: float | None = None,
                 abs_smoothing: float = 2e-4, substeps: int = 1, engine: str = "compiled"):
        self.design = design
        if engine not in ENGINES:
            raise ArgumentError(f"engine must be one of {', '.join(ENGINES)}, got "
                                f"{engine!r}")
        self.engine = engine
        dt = float(design.analysis.covariance_step if dt is None else dt)
        if not (math.isfinite(dt) and dt > 0):
            raise DesignError(f"the objective step must be positive, got {dt!r} s",
                              "analysis.covariance_step")
        srcs = tuple(SOURCES if sources is None else sources)
        bad = [s for s in srcs if s not in SOURCES]
        if bad:
            raise ArgumentError(f"unknown error sources {bad}; accepted: "
                                f"{', '.join(SOURCES)}")
        if int(substeps) != substeps or substeps < 1:
            raise ArgumentError(f"substeps must be a whole number >= 1, got {substeps!r}")
        self.sources = srcs
        self.substeps = int(substeps)
        self.abs_smoothing = float(abs_smoothing)
        a = design.analysis
        self.kind = kind or getattr(a, "objective", None) or OBJECTIVES[0]
        win = window if window is not None else getattr(a, "objective_window", None)
        self.spec = ImuSpec.from_design(design)
        self.path = reference_path(design, dt)
        self.t = self.path.t
        self.dt = dt = self.path.dt
        K = self.t.size
        self.ends = end_times(self.kind, K, dt, DEFAULT_WINDOW if win is None else win)
        self.window = self.ends.window
        F = error_dynamics(self.path, design.analysis.vertical_channel)
        if engine == "numpy":
            Wg, Wa = horizontal_kernel(self.path, F, self.ends.index)
            root = np.sqrt(self.ends.weights)[None, :, None, None]
            R = 2 * self.ends.index.size
            # weighted kernels, rows (end time, E/N) per body axis m: D[m] (R, K)
            self._D = {"gyro": [np.ascontiguousarray((Wg * root)[:, :, :, m]
                                                     .reshape(K, R).T) for m in range(3)],
                       "accel": [np.ascontiguousarray((Wa * root)[:, :, :, m]
                                                      .reshape(K, R).T) for m in range(3)]}
            self._Qm = None
        else:
            self._factor_kernels(F)
        self._body = {"gyro": self.path.omega_ib_b, "accel": self.path.f_b}
        if self.substeps > 1:
            x, w = np.polynomial.legendre.leggauss(self.substeps)
            self._sub_t = (self.t[:, None] + 0.5 * dt * x[None, :]).ravel()
            self._sub_w = 0.5 * w
        self.term_names = tuple(s for s in SOURCES if s in self.sources
                                and self._has(s))
        self._walk = bias_walk.term(self, horizontal_kernel, F, _C_bs)   # either engine

    def _factor_kernels(self, F: NDArray) -> None:
        """The kernels of the compiled pass, factored through the 9 error states at the
        end times (see :mod:`insdesign.kernels`): ``W_jk = P_s[j] Z_k`` for step ``k``
        in the segment ``s`` that ends at the end time ``e_s``."""
        path, ends = self.path, self.ends
        Phi, Gam = _step_matrices(F, path.dt)
        e = np.asarray(ends.index, np.int64)            # increasing, unique, >= 1
        lam = kernels.segment_sweep(Phi, e)             # Phi(t_e, t_k+1), (K, 9, 9)
        LG = np.matmul(lam, Gam)
        # Z[t, k, m, :] = Phi(t_e, t_k+1) Gamma_k B C_nb[:, m]: gyro (t = 0), accel (1)
        self._Z = np.ascontiguousarray(np.stack(
            [np.matmul(LG[:, :, 6:9], path.C_nb), np.matmul(LG[:, :, 3:6], path.C_nb)]
        ).transpose(0, 1, 3, 2))
        M, n = e.size, F.shape[1]
        # T[s] = Phi(t_e[s+1], t_e[s]); the rows of segment s: sqrt(w_j) S Phi(t_j, t_e[s])
        P = np.zeros((M, 2 * M, n))
        rows = np.zeros((0, n))
        root = np.sqrt(ends.weights)
        for s in range(M - 1, -1, -1):
            if s < M - 1:
                rows = rows @ (lam[e[s]] @ Phi[e[s]])
            rows = np.vstack([root[s] * np.eye(2, n), rows])
            P[s, 2 * s:] = rows
        self._P = P
        self._seg_end = e
        G = np.matmul(P.transpose(0, 2, 1), P)[np.searchsorted(e, np.arange(path.t.size),
                                                                side="right").clip(0, M - 1)]
        self._Qk = np.ascontiguousarray(
            np.matmul(np.matmul(self._Z, G[None]), self._Z.transpose(0, 1, 3, 2)))
        self._V = np.ascontiguousarray(np.stack([path.omega_ib_b, path.f_b]), float)
        self._weights = None

    def _has(self, source: str) -> bool:
        triad, term = source.split(".")
        tri = self.spec.gyro if triad == "gyro" else self.spec.accel
        attr = {"arw": "noise_density", "vrw": "noise_density"}.get(term, term)
        return bool(np.any(np.asarray(getattr(tri, attr)) > 0))

    # ------------------------------------------------------------------ signals
    def signals(self, law) -> tuple[tuple[str, ...], NDArray, NDArray]:
        """The law's axes, angles [rad] and rates [rad/s] on the grid, ``(n_axes, K)``
        (``(n_axes, K, substeps)`` with substeps)."""
        t = self.t if self.substeps == 1 else self._sub_t
        ang, rate, _ = law.evaluate(t)
        if self.substeps > 1:
            ang = ang.reshape(len(law.axes), -1, self.substeps)
            rate = rate.reshape(len(law.axes), -1, self.substeps)
        return tuple(law.axes), ang, rate

    def _batch(self, laws: Sequence) -> dict:
        """Stack the signals of laws with the same axes: alpha, dalpha, beta, dbeta."""
        out = {"alpha": None, "dalpha": None, "beta": None, "dbeta": None}
        axes = tuple(laws[0].axes)
        sig = [self.signals(lw) for lw in laws]
        for ax, (a, r) in (("z", ("alpha", "dalpha")), ("x", ("beta", "dbeta"))):
            if ax in axes:
                i = axes.index(ax)
                out[a] = np.stack([s[1][i] for s in sig], axis=-1)
                out[r] = np.stack([s[2][i] for s in sig], axis=-1)
        return out

    # ------------------------------------------------------------------ the terms
    def terms(self, laws: Sequence) -> dict[str, NDArray]:
        """Variance of each error-source group [m^2] for each law, ``name -> (N,)``.

        Laws are grouped by their axes and evaluated in batches of :data:`BATCH`.
        """
        laws = list(laws)
        out = {k: np.zeros(len(laws)) for k in self.term_names}
        groups: dict[tuple, list[int]] = {}
        for i, lw in enumerate(laws):
            groups.setdefault(tuple(lw.axes), []).append(i)
        for idx in groups.values():
            for s in range(0, len(idx), BATCH):
                part = idx[s:s + BATCH]
                vals = self._evaluate(**self._batch([laws[i] for i in part]))
                for k, v in vals.items():
                    out[k][part] = v
        return out

    def _evaluate(self, alpha, dalpha, beta, dbeta) -> dict[str, NDArray]:
        """Variance terms for signals (K, N) (or (K, S, N) with substeps)."""
        ev = self._evaluate_numpy if self.engine == "numpy" else self._evaluate_compiled
        return {**ev(alpha, dalpha, beta, dbeta), **(self._walk(alpha, beta) if self._walk else {})}

    def _evaluate_compiled(self, alpha, dalpha, beta, dbeta) -> dict[str, NDArray]:
        """The terms from :func:`insdesign.kernels.objective_sums` (one pass over the
        grid per batch, no per-column arrays)."""
        K, S = self.t.size, self.substeps
        sub_w = self._sub_w if S > 1 else np.ones(1)
        dummy = np.zeros((1, 1, 1))

        def arr(x):
            return dummy if x is None else np.ascontiguousarray(
                np.asarray(x, float).reshape(K, S, -1))
        has_a, has_b = alpha is not None, beta is not None
        # |sig_i| is rounded by abs_smoothing where the table drives sensor axis i
        driven = (has_b, has_a and has_b, has_a)
        eps = np.array([self.abs_smoothing if d else 1e-3 * self.abs_smoothing
                        for d in driven])
        a, b = arr(alpha), arr(beta)
        block, rho, weights = self._sum_weights()
        sq, white, gm = kernels.objective_sums(
            self._Z, self._P, self._seg_end, self._Qk, self._V, np.cos(a), np.sin(a),
            arr(dalpha), np.cos(b), np.sin(b), arr(dbeta), has_a, has_b, sub_w, eps,
            block, rho)
        n = sq.shape[1]
        x = np.concatenate([sq.transpose(1, 0, 2, 3).reshape(n, 30),
                            white.transpose(1, 0, 2).reshape(n, 6),
                            gm.transpose(1, 0, 2).reshape(n, 6)], axis=1)
        vals = x @ weights                                    # (N, terms)
        return {k: vals[:, j].copy() for j, k in enumerate(self.term_names)}

    def _sum_weights(self):
        """The Gauss-Markov blocks and correlations (2, 3) and the weights (42, terms)
        that make the terms of the compiled sums: ``sq`` (triad, axis, signal), white
        and Gauss-Markov sums (triad, axis), each times its sigma squared."""
        if self._weights is not None:
            return self._weights
        K = self.t.size
        block = np.full((2, 3), K, dtype=np.int64)
        rho = np.zeros((2, 3))
        W = np.zeros((42, len(self.term_names)))
        col = {k: j for j, k in enumerate(self.term_names)}

        def put(name, row, value):
            if name in col:
                W[row, col[name]] += value
        for t, (triad, tri) in enumerate((("gyro", self.spec.gyro),
                                          ("accel", self.spec.accel))):
            for i in range(3):
                r = 15 * t + 5 * i                  # the row of sq[t, :, i, 0]
                put(f"{triad}.bias", r, tri.bias[i] ** 2)
                put(f"{triad}.scale_factor", r + 1 + i, tri.scale_factor[i] ** 2)
                for j in range(3):
                    if j != i:
                        put(f"{triad}.misalignment", r + 1 + j, tri.misalignment[i] ** 2)
                if triad == "gyro":
                    put("gyro.scale_factor_asymmetry", r + 4,
                        tri.scale_factor_asymmetry[i] ** 2)
                put("gyro.arw" if triad == "gyro" else "accel.vrw", 30 + 3 * t + i,
                    tri.noise_density[i] ** 2 / self.dt)
                put(f"{triad}.bias_instability", 36 + 3 * t + i,
                    tri.bias_instability[i] ** 2)
                if tri.bias_instability[i] > 0:
                    tau = tri.bias_correlation_time[i]
                    block[t, i] = int(max(1, math.floor(0.01 * tau / self.dt)))
                    rho[t, i] = math.exp(-block[t, i] * self.dt / tau)
        self._weights = (block, rho, W)
        return self._weights

    def _Q(self) -> dict[str, NDArray]:
        """``Q_k = sum_r D[:, r, k] D[:, r, k]^T`` (K, 3, 3) per triad (numpy path)."""
        if self._Qm is None:
            self._Qm = {k: np.einsum("rmk,rnk->kmn", np.stack(v, 1), np.stack(v, 1))
                        for k, v in self._D.items()}
        return self._Qm

    def _evaluate_numpy(self, alpha, dalpha, beta, dbeta) -> dict[str, NDArray]:
        """The terms by numpy products of the lazy ``C_bs`` entries (the reference path
        of the compiled one)."""
        sub = self.substeps > 1
        n = next(a.shape[-1] for a in (alpha, beta) if a is not None) \
            if (alpha is not None or beta is not None) else 1
        C = _C_bs(alpha, beta)
        # table rate in s: [beta' cos a, -beta' sin a, alpha']
        rate_s = [0.0, 0.0, 0.0 if dalpha is None else dalpha]
        if dbeta is not None:
            rate_s[0] = _mul(dbeta, C[0][0])
            rate_s[1] = _mul(dbeta, C[0][1])
        terms = {}
        for triad in ("gyro", "accel"):
            tri = self.spec.gyro if triad == "gyro" else self.spec.accel
            vb = self._body[triad]
            shape = (-1, 1, 1) if sub else (-1, 1)
            v = [vb[:, m].reshape(shape) for m in range(3)]
            sig = []
            for i in range(3):
                s = 0.0
                for m in range(3):
                    s = _add(s, _mul(C[m][i], v[m]))
                if triad == "gyro":
                    s = _add(s, rate_s[i])
                sig.append(s)
            # random constants: (group, sensor axis, sigma, signal or None for 1)
            rows = []
            for i in range(3):
                rows.append((f"{triad}.bias", i, tri.bias[i], 1.0))
                rows.append((f"{triad}.scale_factor", i, tri.scale_factor[i], sig[i]))
                if triad == "gyro":
                    eps = self.abs_smoothing if not _is_zero(rate_s[i]) \
                        else 1e-3 * self.abs_smoothing
                    rows.append(("gyro.scale_factor_asymmetry", i,
                                 tri.scale_factor_asymmetry[i], _smooth_abs(sig[i], eps)))
                for j in range(3):
                    if j != i:
                        rows.append((f"{triad}.misalignment", i, tri.misalignment[i], sig[j]))
            D = self._D[triad]
            K = self.t.size
            cols: dict[int, list] = {0: [], 1: [], 2: []}
            plan = []
            for group, i, sigma, u in rows:
                if group not in self.sources or sigma <= 0:
                    continue
                parts = []
                for m in range(3):
                    col = _mul(C[m][i], u)
                    if _is_zero(col):
                        continue
                    if isinstance(col, float):
                        parts.append((m, None, col))
                        continue
                    col = self._mean_step(col)
                    # the kernel rows applied to the column, (R, N): a column constant
                    # over the laws (K, 1) is projected once and broadcast
                    cols[m].append(np.broadcast_to(D[m] @ col.reshape(K, -1),
                                                   (D[m].shape[0], n)))
                    parts.append((m, len(cols[m]) - 1, 1.0))
                plan.append((group, sigma, parts))
            for group, sigma, parts in plan:
                dp = 0.0
                for m, j, scale in parts:
                    dp = _add(dp, D[m].sum(axis=1)[:, None] * scale if j is None
                              else cols[m][j])
                terms[group] = terms.get(group, 0.0) + sigma ** 2 * np.sum(dp * dp, axis=0)
            noise = "gyro.arw" if triad == "gyro" else "accel.vrw"
            if noise in self.sources and np.any(tri.noise_density > 0):
                terms[noise] = self._white(self._Q()[triad], C, tri.noise_density, n)
            gm = f"{triad}.bias_instability"
            if gm in self.sources and np.any(tri.bias_instability > 0):
                terms[gm] = self._gauss_markov(D, C, tri, n)
        return {k: np.broadcast_to(np.asarray(terms.get(k, 0.0), float), (n,)).copy()
                for k in self.term_names}

    def _mean_step(self, x):
        """A signal's mean over each step: (K, S, N) -> (K, N) with substeps."""
        if self.substeps == 1 or isinstance(x, float):
            return x
        if x.shape[1] == 1:
            return x[:, 0]
        return np.einsum("ksn,s->kn", x, self._sub_w)

    def _project(self, D: NDArray, col, n: int) -> NDArray:
        """``D @ col`` (R, N): the kernel rows applied to one body-frame signal column."""
        if isinstance(col, float):
            return (D.sum(axis=1) * col)[:, None]
        col = self._mean_step(col)
        if col.ndim == 1:
            col = col[:, None]
        if col.shape[0] == 1:
            return D.sum(axis=1)[:, None] * col[0]
        return D @ col

    def _white(self, Q: NDArray, C, density: NDArray, n: int) -> NDArray:
        """White noise: ``(n_i^2 / dt) sum_k C[:, i]^T Q_k C[:, i]``."""
        total = 0.0
        for i in range(3):
            n2 = density[i] ** 2 / self.dt
            if n2 == 0:
                continue
            acc = 0.0
            for m in range(3):
                for mm in range(3):
                    prod = _mul(C[m][i], C[mm][i])
                    if _is_zero(prod):
                        continue
                    prod = self._mean_step(prod) if self.substeps > 1 else prod
                    q = Q[:, m, mm]
                    if isinstance(prod, float):
                        acc = _add(acc, float(q.sum()) * prod)
                    else:
                        p2 = prod if prod.ndim > 1 else prod[:, None]
                        acc = _add(acc, q @ p2 if p2.shape[0] > 1 else q.sum() * p2[0])
            total = _add(total, n2 * acc)
        return total

    def _gauss_markov(self, D: list, C, tri, n: int) -> NDArray:
        """Gauss-Markov bias instability of each sensor axis, on blocks of ``L`` steps."""
        K = self.t.size
        total = 0.0
        for i in range(3):
            sig2, tau = tri.bias_instability[i] ** 2, tri.bias_correlation_time[i]
            if sig2 == 0:
                continue
            L = int(max(1, math.floor(0.01 * tau / self.dt)))
            nb = -(-K // L)
            pad = nb * L - K
            b = 0.0                                       # block sums (R, nb, N)
            for m in range(3):
                c = C[m][i]
                if _is_zero(c):
                    continue
                Dm = D[m] if not pad else np.concatenate(
                    [D[m], np.zeros((D[m].shape[0], pad))], axis=1)
                Dm = Dm.reshape(Dm.shape[0], nb, L)
                if isinstance(c, float):
                    term = (Dm.sum(axis=2) * c)[:, :, None]
                else:
                    c = np.broadcast_to(self._mean_step(c).reshape(K, -1), (K, n))
                    if pad:
                        c = np.concatenate([c, np.zeros((pad, n))], axis=0)
                    term = np.einsum("rbl,bln->rbn", Dm, c.reshape(nb, L, n),
                                     optimize=True)
                b = _add(b, term)
            if isinstance(b, float):
                continue
            total = _add(total, sig2 * gm_quadratic(b, L * self.dt / tau, axis=1).sum(0))
        return total

    # ------------------------------------------------------------------ results
    def variances(self, laws: Sequence) -> NDArray:
        """The objective's variance [m^2] of each law, (N,)."""
        t = self.terms(laws)
        return np.sum([v for v in t.values()], axis=0) if t else np.zeros(len(laws))

    def sigmas(self, laws: Sequence) -> NDArray:
        """The objective [m] of each law (the root of :meth:`variances`), (N,)."""
        return np.sqrt(np.maximum(self.variances(laws), 0.0))

    def variance(self, law) -> float:
        """The objective's variance [m^2] under ``law``."""
        return float(self.variances([law])[0])

    def sigma(self, law) -> float:
        """The objective [m] under ``law``: ``sqrt(sum_j w_j sigma_h^2(t_j))``."""
        return math.sqrt(max(self.variance(law), 0.0))

    def breakdown(self, law) -> dict[str, float]:
        """Contribution of each error-source group [m] (root of its variance)."""
        return {k: math.sqrt(max(float(v[0]), 0.0))
                for k, v in self.terms([law]).items()}

    def settings(self) -> dict:
        """Codes and numbers of the objective (worded by the presentation layer)."""
        return {"kind": self.kind, "window": self.window, "step": self.dt,
                "end_times": self.ends.times, "weights": self.ends.weights,
                "sources": list(self.sources), "substeps": self.substeps}


def _smooth_abs(x, eps: float):
    """``sqrt(x^2 + eps^2)``: ``|x|`` with its kink rounded over ``|x| < eps``."""
    if isinstance(x, float):
        return math.sqrt(x * x + eps * eps)
    return np.sqrt(x * x + eps * eps)


def gm_quadratic(a: NDArray, ratio: float, axis: int = 0) -> NDArray:
    """``sum_jk a_j a_k exp(-ratio |j - k|)`` along ``axis``, in O(K).

    ``S_k = rho (S_{k-1} + a_{k-1}) = sum_{j<k} rho^(k-j) a_j`` by a first-order
    recursion (:func:`scipy.signal.lfilter`); the form is ``sum a^2 + 2 sum a S``.
    """
    from scipy.signal import lfilter
    a = np.asarray(a, float)
    rho = math.exp(-ratio)
    S = lfilter([0.0, rho], [1.0, -rho], a, axis=axis)
    return np.sum(a * a, axis=axis) + 2.0 * np.sum(a * S, axis=axis)

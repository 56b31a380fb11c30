"""The mission's reference path on the objective's grid, the error model (5) along it,
the horizontal kernels and the end times of the statistics.

Everything here depends on the design's mission only, not on the rotation law: it is
computed once per :class:`~insdesign.analyses.objective.NavigationObjective`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from insdesign.core.errors import DesignError
from insdesign.models.error_model.pinson import nav_matrix

__all__ = ["ReferencePath", "reference_path", "EndTimes", "end_times", "error_dynamics",
           "horizontal_kernel", "step_matrices", "OBJECTIVES", "DEFAULT_WINDOW",
           "END_TIME_SPACING", "MAX_END_TIMES"]

#: The statistics of ``sigma_h(t)`` the objective can minimise (``analysis.objective``),
#: the default first (see :mod:`insdesign.analyses.objective`).
OBJECTIVES = ("end-window", "final", "mission-rms", "final-cep", "peak")
#: Default fraction of the mission over which ``"end-window"`` averages.
DEFAULT_WINDOW = 0.1
#: Target spacing of the end times of the averaged objectives [s].
END_TIME_SPACING = 120.0
#: Most end times of an averaged objective.
MAX_END_TIMES = 61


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
    :func:`insdesign.models.trajectory.build_trajectory`: the same truth as the covariance
    analysis and the simulation.

    Parameters
    ----------
    design : Design
        The design whose mission (``mission.duration``, its profile and trajectory) is
        sampled; its rotation law is not read.
    dt : float
        The largest step wanted [s] (the objective's step, ``analysis.covariance_step``
        by default).

    Returns
    -------
    ReferencePath
        The path at the ``K = ceil(duration / dt)`` step midpoints.

    Raises
    ------
    DesignError
        If the mission spans fewer than 10 steps (naming ``mission.duration``).
    """
    from insdesign.models.trajectory import build_trajectory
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
                         "insdesign.models.trajectory")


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
        Fraction of the mission averaged over (1 for ``"mission-rms"`` and ``"peak"``,
        0 for ``"final"`` and ``"final-cep"``).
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
    kind : {'end-window', 'final', 'mission-rms', 'final-cep', 'peak'}
        ``"final"`` and ``"final-cep"`` have the mission end alone; ``"peak"`` the
        end times of ``"mission-rms"`` (its weights are not used).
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
    if kind in ("final", "final-cep"):
        return EndTimes(kind, np.array([steps]), np.array([steps * dt]), np.ones(1), 0.0)
    if kind in ("mission-rms", "peak"):
        window = 1.0
    if not (0.0 < float(window) <= 1.0):
        raise DesignError(f"must be a fraction of the mission in (0, 1], got {window!r}",
                          "analysis.objective_window")
    first = steps - int(round(window * steps))
    span = (steps - first) * dt
    m = int(min(MAX_END_TIMES, max(3, math.ceil(span / END_TIME_SPACING) + 1)))
    index = np.unique(np.round(np.linspace(max(first, 0), steps, m)).astype(int))
    if kind in ("mission-rms", "peak"):
        index = index[index > 0] if index[0] == 0 else index
        index = np.unique(np.r_[0, index])
    t = index * dt
    w = np.zeros(index.size)
    h = np.diff(t)
    w[:-1] += h / 2
    w[1:] += h / 2
    # the mission start is left out with its half weight (sigma_h(0) is the alignment's
    # position sigma: zero for a perfect alignment and a surveyed gyrocompass)
    keep = index > 0
    return EndTimes(kind, index[keep], t[keep], w[keep] / w.sum(), float(window))


# ===================================================================== error model (5)

def error_dynamics(path: ReferencePath, vertical_channel: str = "baro-damped") -> NDArray:
    """System matrices ``F_k`` (K, 9, 9) of the error equations (5) along ``path``.

    They are :func:`insdesign.models.error_model.pinson.nav_matrix`, the same model the covariance
    analysis uses: states ``[dE, dN, dU, dVE, dVN, dVU, phiE, phiN, phiU]`` [m, m/s, rad]
    in ENU, with ``C_ns_computed = (I + [phi x]) C_ns`` so that a sensor-frame gyro error
    enters as ``+C_ns dw_s`` (eq. 7). For ``vertical_channel = "none"`` the vertical
    position and velocity errors are held at zero (their rows and columns are cleared),
    which keeps the 9-state layout of the kernels.

    Parameters
    ----------
    path : ReferencePath
        The reference path (:func:`reference_path`): latitude, altitude, velocity and
        specific force at the step midpoints.
    vertical_channel : {'baro-damped', 'free', 'none'}
        The vertical channel (``analysis.vertical_channel``,
        :data:`~insdesign.models.error_model.pinson.VERTICAL_CHANNELS`); default
        ``"baro-damped"``.

    Returns
    -------
    ndarray (K, 9, 9)
        ``F_k`` [1/s and SI couplings], frozen at the midpoint of step ``k``.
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
    path : ReferencePath
        The reference path (:func:`reference_path`): its step ``dt`` and body attitude
        ``C_nb`` at the step midpoints.
    F : ndarray (K, 9, 9)
        The error dynamics along ``path`` (:func:`error_dynamics`).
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
    Phi, Gam = step_matrices(F, dt)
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


def step_matrices(F: NDArray, dt: float, order: int = 10) -> tuple[NDArray, NDArray]:
    """``Phi_k = expm(F_k dt)`` and ``Gamma_k = int_0^dt expm(F_k s) ds`` for a batch.

    Scaling and squaring: the Taylor series ``Gamma = h sum (F h)^n / (n+1)!`` (Horner
    form) on ``h = dt / 2^s`` with ``||F h||_inf <= 0.5``, and from it ``Phi = I + F
    Gamma`` (the series of ``Phi`` to one order more), then ``s`` doublings ``Gamma <-
    Gamma + Phi Gamma``, ``Phi <- Phi Phi``. The order is the least (at most ``order``)
    whose first dropped term ``||F h||^(m+1) / (m+1)!`` is below 1e-17 (order 10 at the
    norm 0.5: 1e-11 relative to the Schuler-scale terms, below 1e-13 in the result).
    Vectorised over the batch.

    Parameters
    ----------
    F : ndarray (K, n, n)
        System matrices [1/s] (:func:`error_dynamics`).
    dt : float
        Step [s].
    order : int
        The highest order of the Taylor series of ``Gamma`` (fewer terms when they fall
        below 1e-17 sooner); default 10.

    Returns
    -------
    Phi : ndarray (K, n, n)
        ``expm(F_k dt)`` [-].
    Gamma : ndarray (K, n, n)
        ``int_0^dt expm(F_k s) ds`` [s].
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

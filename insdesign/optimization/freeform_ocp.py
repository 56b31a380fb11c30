"""The navigation objective of a free-form periodic law as a CasADi expression of its knots.

The horizontal error at end time ``t_j`` is a convolution of the sensor-frame error
signals with a law-independent kernel (:mod:`insdesign.analyses.objective`, the adjoint form of
the founding paper's eq. 8)::

    dp_j = sum_k W_jk C_bs(alpha_k) u_k,

so the objective's variance is a quadratic form in ``cos alpha_k``, ``sin alpha_k`` and
the sensed rates (which carry ``alpha_k'``). Here the angle history is a periodic cubic
spline through ``N`` knot angles ``a_i`` at ``t_i = i T / N`` (the
:class:`~insdesign.models.rotation.Tabulated` law of those knots, exactly), so that on the
objective's grid ``alpha = B0 a``, ``alpha' = B1 a`` and ``alpha'' = B2 a`` with fixed
matrices ``B0, B1, B2`` (K x N, :func:`spline_basis`). :class:`FreeformObjective` builds
the variance as a CasADi MX graph of ``a``: dense products with the kernels (2M x K per
body axis), so IPOPT gets exact gradients by reverse-mode AD. The terms are those of
:meth:`insdesign.analyses.objective.NavigationObjective.terms` (random constants, white noise,
Gauss-Markov on blocks of ``L`` steps) term by term, on the same grid, and they agree with
it to rounding (``tests/optimization/test_freeform.py``).

Single axis: the law turns the design's ``rotation.axis`` (z or x) alone.

The initial state (a hook for an objective that starts from the design's alignment)
-----------------------------------------------------------------------------------
A start error ``x_0`` with covariance ``P_nn`` and cross covariance ``P_nz`` with the
constant sensor errors adds, per end time, ``A_j P_nn A_j^T + 2 A_j P_nz g_j^T`` with
``A_j = sqrt(w_j) S Phi(t_j, 0)`` (2 x 9, law-independent) and ``g_j`` the law's response
to each sensor error (per unit). :class:`InitialState` holds ``A`` and the two
covariances; they are fixed during one IPOPT solve (an alignment that turns the block by
the law makes them depend on it: the solver's outer loop re-solves with them updated at
the new law, :func:`insdesign.optimization.freeform.freeform_law`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from insdesign.analyses.objective import (
    DEFAULT_WINDOW,
    OBJECTIVES,
    SOURCES,
    end_times,
    error_dynamics,
    horizontal_kernel,
    reference_path,
)
from insdesign.core.errors import ArgumentError
from insdesign.models.imu.spec import ImuSpec

__all__ = ["FreeformObjective", "InitialState", "spline_basis"]


def spline_basis(period: float, knots: int, t: NDArray, derivatives=(0, 1, 2)
                 ) -> list[NDArray]:
    """Matrices ``B_d`` (len(t), knots): the ``d``-th derivative at times ``t`` [s] of
    the periodic cubic spline through ``knots`` angles at ``i * period / knots``.

    The spline is :class:`scipy.interpolate.CubicSpline` with ``bc_type="periodic"``,
    the one :class:`~insdesign.models.rotation.Tabulated` evaluates: ``B_0 @ a`` is the tabulated
    law of the knots ``a`` at ``t``. The spline is linear in its values, so column ``i``
    is the spline of the ``i``-th unit vector.
    """
    from scipy.interpolate import CubicSpline
    n = int(knots)
    tk = np.arange(n + 1) * (period / n)
    tk[-1] = period
    y = np.vstack([np.eye(n), np.eye(n)[:1]])
    sp = CubicSpline(tk, y, bc_type="periodic", axis=0)
    tau = np.mod(np.asarray(t, float), period)
    return [np.asarray(sp(tau, nu=d), float) for d in derivatives]


@dataclass
class InitialState:
    """The initial-state term of the objective (see the module docstring).

    Attributes
    ----------
    A : ndarray (2M, 9)
        ``sqrt(w_j) S Phi(t_j, 0)``, rows (end time, E/N) as in the kernels.
    P_nn : ndarray (9, 9)
        Covariance of the navigation error at the mission start [m, m/s, rad].
    P_nz : dict
        ``(source, axis) -> (9,)``: the cross covariance of ``x_0`` with the constant
        sensor error ``source`` (a name of :data:`insdesign.analyses.objective.SOURCES` with a
        constant signature: bias, scale factor, asymmetry, misalignment ``j`` of axis
        ``i`` as ``(name, i, j)``) [SI of the error].
    """

    A: NDArray
    P_nn: NDArray
    P_nz: dict


class FreeformObjective:
    """The objective's variance [m^2] as a CasADi expression of a periodic law's knots.

    Parameters
    ----------
    design : insdesign.design.Design
        Mission, IMU and analysis keys (the law is not read).
    dt : float, optional
        Objective step [s] (default ``analysis.covariance_step``), as
        :class:`insdesign.analyses.objective.NavigationObjective`.
    axis : str, optional
        The turntable axis the law turns (default ``rotation.axis``).
    abs_smoothing : float
        ``eps`` [rad/s] of the rounded ``|omega|`` of the asymmetry term (the objective's).
    kind, window, sources : optional
        The statistic, its window and the error sources, as
        :class:`~insdesign.analyses.objective.NavigationObjective` takes them (default the
        design's and every source).

    Attributes
    ----------
    t : ndarray (K,)
        Midpoints of the objective's steps [s].
    dt : float
        Its step [s].
    """

    def __init__(self, design, dt: float | None = None, axis: str | None = None,
                 abs_smoothing: float = 2e-4, kind: str | None = None,
                 window: float | None = None, sources=None):
        a = design.analysis
        dt = float(a.covariance_step if dt is None else dt)
        self.axis = axis or design.rotation.axis
        if self.axis not in ("z", "x"):
            raise ArgumentError(f"axis must be 'z' or 'x', got {self.axis!r}")
        self.spec = ImuSpec.from_design(design)
        self.path = reference_path(design, dt)
        self.t, self.dt = self.path.t, self.path.dt
        kind = kind or getattr(a, "objective", None) or OBJECTIVES[0]
        win = window if window is not None else getattr(a, "objective_window", None)
        self.sources = tuple(SOURCES if sources is None else sources)
        self.ends = end_times(kind, self.t.size, self.dt,
                              DEFAULT_WINDOW if win is None else win)
        F = error_dynamics(self.path, a.vertical_channel)
        Wg, Wa = horizontal_kernel(self.path, F, self.ends.index)
        K = self.t.size
        R = 2 * self.ends.index.size
        root = np.sqrt(self.ends.weights)[None, :, None, None]
        self.D = {tri: [np.ascontiguousarray((W * root)[:, :, :, m].reshape(K, R).T)
                        for m in range(3)] for tri, W in (("gyro", Wg), ("accel", Wa))}
        self.body = {"gyro": self.path.omega_ib_b, "accel": self.path.f_b}
        self.abs_smoothing = float(abs_smoothing)
        self._gm_cache: dict = {}

    # ------------------------------------------------------------------ the law
    def basis(self, period: float, knots: int) -> list[NDArray]:
        """``B0, B1, B2`` on the objective's grid (:func:`spline_basis`)."""
        return spline_basis(period, knots, self.t)

    # ------------------------------------------------------------------ the terms
    def variance(self, alpha, dalpha, initial: InitialState | None = None) -> dict:
        """The variance terms [m^2] (``source -> MX``) for the table angle ``alpha``
        [rad] and rate ``dalpha`` [rad/s] on the grid (K x 1 MX or DM each)."""
        c, s = ca.cos(alpha), ca.sin(alpha)
        # C_bs entries (eq. 9) and the table rate in s, lazy in the constants 0 and 1
        if self.axis == "z":
            C = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
            rate_s = [0.0, 0.0, dalpha]
        else:
            C = [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
            rate_s = [dalpha, 0.0, 0.0]
        terms: dict = {}
        unit: dict = {}
        for triad in ("gyro", "accel"):
            tri = self.spec.gyro if triad == "gyro" else self.spec.accel
            D = self.D[triad]
            v = [self.body[triad][:, m] for m in range(3)]
            sig = []
            for i in range(3):
                x = 0.0
                for m in range(3):
                    x = _add(x, _mul(C[m][i], v[m]))
                if triad == "gyro":
                    x = _add(x, rate_s[i])
                sig.append(x)
            rows = []
            for i in range(3):
                rows.append((f"{triad}.bias", (i,), tri.bias[i], 1.0))
                rows.append((f"{triad}.scale_factor", (i,), tri.scale_factor[i], sig[i]))
                if triad == "gyro":
                    eps = self.abs_smoothing if not _is_zero(rate_s[i]) \
                        else 1e-3 * self.abs_smoothing
                    rows.append(("gyro.scale_factor_asymmetry", (i,),
                                 tri.scale_factor_asymmetry[i],
                                 ca.sqrt(_column(sig[i]) ** 2 + eps * eps)))
                for j in range(3):
                    if j != i:
                        rows.append((f"{triad}.misalignment", (i, j), tri.misalignment[i],
                                     sig[j]))
            for name, where, sigma, u in rows:
                if sigma <= 0 or name not in self.sources:
                    continue
                dp = 0.0
                for m in range(3):
                    col = _mul(C[m][where[0]], u)
                    if _is_zero(col):
                        continue
                    if isinstance(col, float):
                        dp = _add(dp, ca.DM(D[m].sum(axis=1) * col))
                    else:
                        dp = _add(dp, ca.mtimes(ca.DM(D[m]), _column(col)))
                unit[(name,) + where] = dp
                terms[name] = _add(terms.get(name, 0.0), sigma ** 2 * ca.sumsqr(dp))
            noise = "gyro.arw" if triad == "gyro" else "accel.vrw"
            if np.any(tri.noise_density > 0) and noise in self.sources:
                terms[noise] = self._white(D, C, tri.noise_density)
            if np.any(tri.bias_instability > 0) \
                    and f"{triad}.bias_instability" in self.sources:
                terms[f"{triad}.bias_instability"] = self._gauss_markov(triad, D, C, tri)
        if initial is not None:
            terms["initial"] = self._initial(initial, unit)
        return {k: v for k, v in terms.items() if not _is_zero(v)}

    def total(self, alpha, dalpha, initial: InitialState | None = None):
        """The objective's variance [m^2]: the sum of :meth:`variance`."""
        out = 0.0
        for v in self.variance(alpha, dalpha, initial).values():
            out = _add(out, v)
        return out

    def _white(self, D, C, density) -> object:
        """White noise: ``(n_i^2 / dt) sum_k C[:, i]^T Q_k C[:, i]``, ``Q_k = sum_r
        D[:, r, k] D[:, r, k]^T``."""
        total = 0.0
        for i in range(3):
            n2 = float(density[i]) ** 2 / self.dt
            if n2 == 0:
                continue
            for m in range(3):
                for mm in range(3):
                    prod = _mul(C[m][i], C[mm][i])
                    if _is_zero(prod):
                        continue
                    q = np.einsum("rk,rk->k", D[m], D[mm])
                    if isinstance(prod, float):
                        total = _add(total, n2 * float(q.sum()) * prod)
                    else:
                        total = _add(total, n2 * ca.dot(ca.DM(q), _column(prod)))
        return total

    def _gauss_markov(self, triad: str, D, C, tri) -> object:
        """Gauss-Markov instability on blocks of ``L = floor(tau / (100 dt))`` steps:
        ``sigma^2 sum_r b_r^T T b_r`` with ``b`` the block sums of the kernel rows
        applied to the signal and ``T_ij = rho^|i - j|`` (the objective's
        :func:`~insdesign.analyses.objective.gm_quadratic` as a matrix)."""
        K = self.t.size
        total = 0.0
        for i in range(3):
            sig2, tau = float(tri.bias_instability[i]) ** 2, float(tri.bias_correlation_time[i])
            if sig2 == 0:
                continue
            L = int(max(1, math.floor(0.01 * tau / self.dt)))
            nb = -(-K // L)
            key = (L, nb, tau)
            if key not in self._gm_cache:
                blk = np.arange(K) // L
                Sb = ca.DM(ca.Sparsity.triplet(K, nb, list(range(K)), blk.tolist()),
                           np.ones(K))
                idx = np.arange(nb)
                T = np.exp(-(L * self.dt / tau) * np.abs(idx[:, None] - idx[None, :]))
                self._gm_cache[key] = (Sb, ca.DM(T))
            Sb, T = self._gm_cache[key]
            b = 0.0
            for m in range(3):
                c = C[m][i]
                if _is_zero(c):
                    continue
                if isinstance(c, float):
                    b = _add(b, ca.mtimes(ca.DM(D[m] * c), Sb))
                else:
                    Dm = ca.DM(D[m])
                    b = _add(b, ca.mtimes(Dm * ca.repmat(_column(c).T, Dm.shape[0], 1), Sb))
            if _is_zero(b):
                continue
            total = _add(total, sig2 * ca.sum1(ca.sum2(b * ca.mtimes(b, T))))
        return total

    def _initial(self, init: InitialState, unit: dict):
        """``sum_j A_j P_nn A_j^T + 2 sum A P_nz g^T`` (see the module docstring)."""
        A = np.asarray(init.A, float)
        out = float(np.trace(A @ np.asarray(init.P_nn, float) @ A.T))
        for key, col in init.P_nz.items():
            g = unit.get(tuple(key))
            if g is None:
                continue
            out = _add(out, 2.0 * ca.dot(ca.DM(A @ np.asarray(col, float)), g))
        return out


# ===================================================================== lazy algebra

def _column(x):
    """A K-vector (numpy or CasADi) as a K x 1 CasADi column."""
    if isinstance(x, np.ndarray):
        return ca.DM(x.reshape(-1, 1))
    return x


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
    if isinstance(a, np.ndarray) and not isinstance(b, np.ndarray):
        return _column(a) * b
    if isinstance(b, np.ndarray) and not isinstance(a, np.ndarray):
        return a * _column(b)
    return a * b


def _add(a, b):
    if isinstance(a, float) and a == 0.0:
        return b
    if isinstance(b, float) and b == 0.0:
        return a
    if isinstance(a, np.ndarray) and not isinstance(b, np.ndarray):
        return _column(a) + b
    if isinstance(b, np.ndarray) and not isinstance(a, np.ndarray):
        return a + _column(b)
    return a + b


def _is_zero(a) -> bool:
    return isinstance(a, float) and a == 0.0


"""The numpy reference of the objective's compiled pass (used by the tests only).

The sensor-error sums of :class:`insdesign.analyses.objective.NavigationObjective` evaluated by
array products on the unfactored kernels ``W_jk`` of
:func:`insdesign.analyses.objective.horizontal_kernel` (weighted by ``sqrt(w_j)``): an independent
evaluation of the same sums, against which the compiled pass
(:func:`insdesign.kernels.objective.objective_sums`, factored through the 9 error states
at the end times) is tested. Its terms are the weighted sums ``sum_j w_j tr(cov_j)`` of every
sensor source group, for laws at phase 0.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from insdesign.analyses.objective import error_dynamics, gm_quadratic, horizontal_kernel

BATCH = 8


# --------------------------------------------------------------------- lazy algebra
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


class NumpyReference:
    """The sensor terms of ``ob`` (a NavigationObjective) by numpy products."""

    def __init__(self, ob):
        self.ob = ob
        self.t, self.dt, self.spec = ob.t, ob.dt, ob.spec
        self.sources = tuple(s for s in ob.sources if s != "alignment")
        self.abs_smoothing, self.substeps = ob.abs_smoothing, ob.substeps
        self._sub_w = getattr(ob, "_sub_w", None)
        self.term_names = tuple(s for s in ob.term_names if s != "alignment")
        F = error_dynamics(ob.path, ob.vertical)
        K = self.t.size
        Wg, Wa = horizontal_kernel(ob.path, F, ob.ends.index)
        root = np.sqrt(ob.ends.weights)[None, :, None, None]
        R = 2 * ob.ends.index.size
        self._D = {"gyro": [np.ascontiguousarray((Wg * root)[:, :, :, m].reshape(K, R).T)
                            for m in range(3)],
                   "accel": [np.ascontiguousarray((Wa * root)[:, :, :, m].reshape(K, R).T)
                             for m in range(3)]}
        self._Qm = None
        self._body = {"gyro": ob.path.omega_ib_b, "accel": ob.path.f_b}

    def terms(self, laws) -> dict:
        """Variance of each sensor source group [m^2] per law, ``name -> (N,)``."""
        laws = list(laws)
        out = {k: np.zeros(len(laws)) for k in self.term_names}
        groups: dict = {}
        for i, lw in enumerate(laws):
            groups.setdefault(tuple(lw.axes), []).append(i)
        for idx in groups.values():
            for s in range(0, len(idx), BATCH):
                part = idx[s:s + BATCH]
                vals = self._evaluate(**self.ob._batch([laws[i] for i in part]))
                for k, v in vals.items():
                    out[k][part] = v
        return out

    def _Q(self) -> dict[str, NDArray]:
        """``Q_k = sum_r D[:, r, k] D[:, r, k]^T`` (K, 3, 3) per triad (numpy path)."""
        if self._Qm is None:
            self._Qm = {k: np.einsum("rmk,rnk->kmn", np.stack(v, 1), np.stack(v, 1))
                        for k, v in self._D.items()}
        return self._Qm

    def _evaluate(self, alpha, dalpha, beta, dbeta) -> dict[str, NDArray]:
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


def _smooth_abs(x, eps: float):
    """``sqrt(x^2 + eps^2)``: ``|x|`` with its kink rounded over ``|x| < eps``."""
    if isinstance(x, float):
        return math.sqrt(x * x + eps * eps)
    return np.sqrt(x * x + eps * eps)

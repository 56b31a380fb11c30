"""The propagation of the linear error model's Monte Carlo runs on the engine's step
matrices, compiled (:func:`insdesign.analyses.montecarlo.monte_carlo` draws the runs'
errors and records their states).
"""

from __future__ import annotations

import numpy as np

from insdesign.kernels.policy import jit

__all__ = ["propagate_runs"]


@jit
def propagate_runs(A, Bz, Gam, d, index, k_off, x, z, W, Z, gm, row, out):
    """``x <- A x + Bz z + Gam w``, ``z <- d z (+ driving noise on gm)`` for each run and
    each step ``k_off + k`` of a window, recording ``x`` after step ``k`` in row
    ``row[k]`` of ``out`` (when >= 0). Each run's arithmetic is independent of the others
    (the same for any batch of runs)."""
    R, nn = x.shape
    nz = z.shape[1]
    m = W.shape[1]
    single = A.shape[0] == 1
    xn = np.empty(nn)
    for k in range(m):
        kk = k_off + k
        r_ = index[kk]
        ka = 0 if single else kk
        for r in range(R):
            for i in range(nn):
                acc = 0.0
                for j in range(nn):
                    acc += A[ka, i, j] * x[r, j]
                for c in range(nz):
                    acc += Bz[r_, i, c] * z[r, c]
                for c in range(6):
                    acc += Gam[r_, i, c] * W[r, k, c]
                xn[i] = acc
            for i in range(nn):
                x[r, i] = xn[i]
            for c in range(nz):
                z[r, c] *= d[c]
            for g in range(gm.shape[0]):
                z[r, gm[g]] += Z[r, k, g]
            if row[k] >= 0:
                for i in range(nn):
                    out[r, row[k], i] = x[r, i]

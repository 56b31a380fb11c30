"""The covariance propagation (8) of the linear error model on the engine's step
matrices, compiled (:func:`insdesign.analyses.covariance.propagate_covariance` prepares
its arrays).
"""

from __future__ import annotations

import numpy as np

from insdesign.kernels.discretization import NAV_BLOCK
from insdesign.kernels.policy import jit

__all__ = ["covariance_kernel"]


@jit
def covariance_kernel(A, Bz, d, Qnn, Qnz, qzz, Pnn, Pnz, pz, out, out_nz, index, rec):
    """``P[k+1] = Phi P Phi^T + Qd`` with ``Phi = [[A, Bz], [0, diag d]]`` and ``P_zz``
    diagonal, in explicit loops on the :data:`NAV_BLOCK`-state navigation block (a 7-state
    model is embedded by
    :func:`insdesign.analyses.covariance.propagate_covariance`); step ``k`` uses row ``index[k]``
    of the step matrices, and ``P_nn`` after it is kept in row ``rec[k + 1]`` of ``out``
    (not kept where that is negative); ``out_nz`` (as many rows as ``out``, or none)
    receives ``P_nz`` in the same rows."""
    N = index.shape[0]
    nn = NAV_BLOCK
    nz = Pnz.shape[1]
    keep_nz = out_nz.shape[0] > 0
    M = np.empty((nn, nz))
    T = np.empty((nn, nn))
    P2 = np.empty((nn, nn))
    for k in range(N):
        r = index[k]
        ka = 0 if A.shape[0] == 1 else k
        kq = 0 if Qnn.shape[0] == 1 else r
        kz = 0 if Qnz.shape[0] == 1 else r
        for i in range(nn):
            for c in range(nz):
                acc = Bz[r, i, c] * pz[c]
                for b in range(nn):
                    acc += A[ka, i, b] * Pnz[b, c]
                M[i, c] = acc
            for j in range(nn):
                acc = 0.0
                for b in range(nn):
                    acc += A[ka, i, b] * Pnn[b, j]
                for c in range(nz):
                    acc += Bz[r, i, c] * Pnz[j, c]
                T[i, j] = acc
        for i in range(nn):
            for j in range(i, nn):
                acc = Qnn[kq, i, j]
                for b in range(nn):
                    acc += T[i, b] * A[ka, j, b]
                for c in range(nz):
                    acc += M[i, c] * Bz[r, j, c]
                P2[i, j] = acc
                P2[j, i] = acc
        row = rec[k + 1]
        for i in range(nn):
            for j in range(nn):
                Pnn[i, j] = P2[i, j]
                if row >= 0:
                    out[row, i, j] = P2[i, j]
            for c in range(nz):
                Pnz[i, c] = M[i, c] * d[c] + Qnz[kz, i, c]
                if keep_nz and row >= 0:
                    out_nz[row, i, c] = Pnz[i, c]
        for c in range(nz):
            pz[c] = d[c] * d[c] * pz[c] + qzz[c]
    return Pnz, pz

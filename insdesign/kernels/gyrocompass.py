"""The covariance of the stationary alignment filter of a candidate law
(:mod:`insdesign.analyses.objective.gyrocompass`), on its blocks: :func:`gyrocompass_filter`,
compiled with reordered sums (``jit(reassociate=True)``) and called through
:func:`insdesign.kernels.policy.interruptible`.
"""

from __future__ import annotations

import numpy as np

from insdesign.kernels.policy import interruptible, jit

__all__ = ["gyrocompass_filter"]


@jit(reassociate=True)
def gyrocompass_filter(A, Bz, Qnn, Qnz, d, qzz, Pnn, Pnz, Pzz, iv, hv, r):
    """The covariance of a stationary alignment filter (the gyrocompass of
    :mod:`insdesign.analyses.objective.gyrocompass`), on its blocks.

    Per step ``k``: ``P <- Phi P Phi^T + Q`` with ``Phi = [[A, Bz_k], [0, diag d]]``,
    ``Q = [[Qnn_k, Qnz_k], [Qnz_k^T, diag qzz]]``, then the update with the measurement
    ``y = hv * x[iv] + v`` (``cov v = r I``): ``P <- P - U S^-1 U^T``, ``U = P[:, iv]
    diag(hv)``, ``S = diag(hv) P[iv, iv] diag(hv) + r I``.

    Parameters
    ----------
    A : ndarray (nn, nn)
    Bz : ndarray (N, nn, nz)
    Qnn : ndarray (N or 1, nn, nn)
    Qnz : ndarray (N or 1, nn, nz)
    d, qzz : ndarray (nz,)
    Pnn, Pnz, Pzz : ndarray
        The prior blocks (updated in place).
    iv : ndarray of int (3,)
        Measured states.
    hv : ndarray (3,)
        Their measurement scale.
    r : float
        Measurement noise variance.

    Returns
    -------
    Pnn, Pnz : ndarray
        The final navigation block and cross block.
    """
    N, nn, nz = Bz.shape
    nm = iv.size
    T = np.empty((nn, nn))
    M = np.empty((nn, nz))
    Un = np.empty((nn, nm))
    Uz = np.empty((nz, nm))
    Wn = np.empty((nn, nm))
    Wz = np.empty((nz, nm))
    S = np.empty((nm, nm))
    Si = np.empty((nm, nm))
    for k in range(N):
        kq = 0 if Qnn.shape[0] == 1 else k
        kz = 0 if Qnz.shape[0] == 1 else k
        # M = A Pnz + B Pzz ; T = A Pnn + B Pzn (Pnn, Pzz symmetric: rows read, so
        # that every inner loop runs along contiguous memory)
        for i in range(nn):
            for c in range(nz):
                acc = 0.0
                for b in range(nz):
                    acc += Bz[k, i, b] * Pzz[c, b]
                M[i, c] = acc
            for b in range(nn):
                aib = A[i, b]
                for c in range(nz):
                    M[i, c] += aib * Pnz[b, c]
            for j in range(nn):
                acc = 0.0
                for b in range(nn):
                    acc += A[i, b] * Pnn[j, b]
                for b in range(nz):
                    acc += Bz[k, i, b] * Pnz[j, b]
                T[i, j] = acc
        for i in range(nn):
            for j in range(i, nn):
                acc = Qnn[kq, i, j]
                for b in range(nn):
                    acc += T[i, b] * A[j, b]
                for b in range(nz):
                    acc += M[i, b] * Bz[k, j, b]
                Pnn[i, j] = acc
                Pnn[j, i] = acc
            for c in range(nz):
                Pnz[i, c] = M[i, c] * d[c] + Qnz[kz, i, c]
        for a in range(nz):
            for c in range(a, nz):
                x = d[a] * Pzz[a, c] * d[c]
                if a == c:
                    x += qzz[a]
                Pzz[a, c] = x
                Pzz[c, a] = x
        # the update
        for m in range(nm):
            v = iv[m]
            for i in range(nn):
                Un[i, m] = Pnn[i, v] * hv[m]
            for c in range(nz):
                Uz[c, m] = Pnz[v, c] * hv[m]
        for m in range(nm):
            for m2 in range(nm):
                S[m, m2] = Un[iv[m], m2] * hv[m]      # hv_m P[v_m, v_m2] hv_m2
            S[m, m] += r
        if nm == 3:                    # the zero-velocity update: the 3 x 3 inverse by
            s00, s01, s02 = S[0, 0], S[0, 1], S[0, 2]      # cofactors (no LAPACK call)
            s10, s11, s12 = S[1, 0], S[1, 1], S[1, 2]
            s20, s21, s22 = S[2, 0], S[2, 1], S[2, 2]
            c00 = s11 * s22 - s12 * s21
            c01 = s12 * s20 - s10 * s22
            c02 = s10 * s21 - s11 * s20
            det = 1.0 / (s00 * c00 + s01 * c01 + s02 * c02)
            Si[0, 0], Si[1, 0], Si[2, 0] = c00 * det, c01 * det, c02 * det
            Si[0, 1] = (s02 * s21 - s01 * s22) * det
            Si[1, 1] = (s00 * s22 - s02 * s20) * det
            Si[2, 1] = (s01 * s20 - s00 * s21) * det
            Si[0, 2] = (s01 * s12 - s02 * s11) * det
            Si[1, 2] = (s02 * s10 - s00 * s12) * det
            Si[2, 2] = (s00 * s11 - s01 * s10) * det
        else:
            Si[:, :] = np.linalg.inv(S)
        for i in range(nn):
            for m in range(nm):
                acc = 0.0
                for m2 in range(nm):
                    acc += Un[i, m2] * Si[m2, m]
                Wn[i, m] = acc
        for c in range(nz):
            for m in range(nm):
                acc = 0.0
                for m2 in range(nm):
                    acc += Uz[c, m2] * Si[m2, m]
                Wz[c, m] = acc
        for i in range(nn):
            for j in range(i, nn):
                acc = 0.0
                for m in range(nm):
                    acc += Wn[i, m] * Un[j, m]
                Pnn[i, j] -= acc
                if j != i:
                    Pnn[j, i] -= acc
            for c in range(nz):
                acc = 0.0
                for m in range(nm):
                    acc += Wn[i, m] * Uz[c, m]
                Pnz[i, c] -= acc
        for a in range(nz):
            for c in range(a, nz):
                acc = 0.0
                for m in range(nm):
                    acc += Wz[a, m] * Uz[c, m]
                Pzz[a, c] -= acc
                if c != a:
                    Pzz[c, a] -= acc
    return Pnn, Pnz



gyrocompass_filter = interruptible(gyrocompass_filter)

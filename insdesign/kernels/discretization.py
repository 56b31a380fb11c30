"""The compiled loops of the error model's discretisation engine
(:func:`insdesign.models.error_model.engine.discretize`, where the scheme is stated): the
shared-power Taylor series of ``expm`` and its scaling and squaring, and the
Gauss-Legendre quadrature of the rotating input over each step, on a fixed
:data:`NAV_BLOCK`-state navigation block.
"""

from __future__ import annotations

import math

import numpy as np

from insdesign.kernels.policy import jit

__all__ = ["NAV_BLOCK", "expm_kernel", "expm_squaring", "step_integrals_kernel"]

#: Navigation block size of the compiled loops (fixed, so that the compiler unrolls
#: them); the 7-state model is padded with zero rows and columns (exact: they do not
#: couple).
NAV_BLOCK = 9


@jit
def expm_kernel(F, svals, tol, max_order, out):
    """``out[k, i] = expm(F[k] svals[i])`` for a stack ``F`` (m, NAV_BLOCK, NAV_BLOCK).

    The Taylor series ``sum_p F^p s^p / p!`` shares the powers ``F^p`` between the
    scalars ``s``. For the error model it converges in about 8 terms at a 1 s step (the
    large entries form a nilpotent chain position <- velocity <- attitude): the order grows
    until the next term is below ``tol`` relative to the largest term so far (and at least
    4 terms). A matrix that would need more than ``max_order`` terms (a long step) is
    done by scaling and squaring instead: ``expm(M) = expm(M / 2^q)^(2^q)`` with
    ``||M / 2^q||_inf <= 1/4`` and a 10-term Taylor series.
    """
    n = NAV_BLOCK                         # a compile-time constant: the loops unroll
    m, ns = F.shape[0], svals.shape[0]
    smax = 0.0
    for i in range(ns):
        smax = max(smax, abs(svals[i]))
    P = np.empty((n, n))                  # F^p
    Q = np.empty((n, n))
    Fk = np.empty((n, n))
    for k in range(m):
        for a in range(n):
            for b in range(n):
                Fk[a, b] = F[k, a, b]
                P[a, b] = 1.0 if a == b else 0.0
                for i in range(ns):
                    out[k, i, a, b] = P[a, b]
        fact = 1.0
        scale = 1.0
        done = False
        for p in range(1, max_order + 1):
            if p == 1:
                Q[:, :] = Fk
            else:
                for a in range(n):
                    for b in range(n):
                        acc = 0.0
                        for c in range(n):
                            acc += P[a, c] * Fk[c, b]
                        Q[a, b] = acc
            fact *= p
            big = 0.0
            for a in range(n):
                for b in range(n):
                    P[a, b] = Q[a, b]
                    big = max(big, abs(Q[a, b]))
            for i in range(ns):
                ci = svals[i] ** p / fact
                for a in range(n):
                    for b in range(n):
                        out[k, i, a, b] += ci * Q[a, b]
            term = big * smax ** p / fact
            scale = max(scale, term)
            if term <= tol * scale and p >= 4:
                done = True
                break
        if not done:
            for i in range(ns):
                expm_squaring(Fk, svals[i], out[k, i], P, Q)


@jit
def expm_squaring(Fk, s, E, T, W):
    """``E = expm(Fk s)`` by scaling and squaring (order-10 Taylor series); ``T``, ``W`` are
    work arrays of the same shape."""
    n = NAV_BLOCK
    nrm = 0.0
    for a in range(n):
        row = 0.0
        for b in range(n):
            row += abs(Fk[a, b] * s)
        nrm = max(nrm, row)
    q = int(math.ceil(math.log2(nrm / 0.25))) if nrm > 0.25 else 0
    div = 2.0 ** q
    for a in range(n):
        for b in range(n):
            E[a, b] = 1.0 if a == b else 0.0
            T[a, b] = E[a, b]
    for p in range(1, 11):                # T <- T (M / 2^q) / p, E <- E + T
        for a in range(n):
            for b in range(n):
                acc = 0.0
                for c in range(n):
                    acc += T[a, c] * (Fk[c, b] * s / div)
                W[a, b] = acc / p
        for a in range(n):
            for b in range(n):
                T[a, b] = W[a, b]
                E[a, b] += W[a, b]
    for _ in range(q):                    # E <- E E
        for a in range(n):
            for b in range(n):
                acc = 0.0
                for c in range(n):
                    acc += E[a, c] * E[c, b]
                W[a, b] = acc
        for a in range(n):
            for b in range(n):
                E[a, b] = W[a, b]


@jit
def step_integrals_kernel(E, C, vals, rows, ez, w, h, qw, qgm1, qgm2, noise, white, gm, Gam,
                          Bz, Qnn, Qnz, Qw, split):
    """Quadrature of the rotating input over each step (the core of
    :func:`insdesign.models.error_model.engine.discretize`).

    The 9 navigation states in the order of :data:`~insdesign.models.error_model.pinson.NAV_STATES`
    (:func:`insdesign.models.error_model.engine._step_integrals`
    embeds the 7-state model). For step ``k`` and node ``j`` (weight ``w_j``),
    ``E[k, 1 + j] = expm(F_n (h - tau_j))`` (``E.shape[0] == 1``: the same for every step)
    and ``G_j`` is eq. (7) with ``C_ns = C[k, j]``. With ``EG_j = E_j G_j``::

        Gam[k]       = sum_j w_j EG_j
        Bz[k][:, c]  = sum_j w_j EG_j[:, rows[c]] vals[k, j, c] ez[j, c]
        Qnn[k]       = sum_j w_j EG_j diag(qw) EG_j^T                       (white)
                     + Bm diag(qgm2) Bm^T                                   (gm)
        Qnz[k]       = Bm diag(qgm1)                                        (gm)

    with ``Bm[:, c] = sum_j (w_j / h) G_j[:, rows[c]] vals[k, j, c]`` the step mean of
    ``G H`` (Gauss-Markov driving noise, see
    :func:`insdesign.models.error_model.engine._gm_step_integrals`). Without
    ``noise`` ``Qnn`` and ``Qnz`` are not touched; without ``white`` the white part is not
    computed and the Gauss-Markov part is added to the ``Qnn`` given. With ``split`` (and
    ``white``) the white part of each input ``c`` is also written to ``Qw[k, c]``
    (``sum_j w_j qw_c EG_j[:, c] EG_j[:, c]^T``; these sum to the white part of ``Qnn``).
    """
    m, nq, nz = vals.shape[0], vals.shape[1], vals.shape[2]
    nn = NAV_BLOCK                        # fixed sizes: the compiler unrolls these loops
    EG = np.empty((nq, nn, 6))
    Gk = np.empty((nn, 6))
    Bk = np.empty((nn, nz))
    Qk = np.empty((nn, nn))
    Bm = np.empty((nn, nz))
    for k in range(m):
        ke = 0 if E.shape[0] == 1 else k
        for j in range(nq):
            for i in range(nn):
                for c in range(3):
                    acc = 0.0
                    acc2 = 0.0
                    for p in range(3):       # velocity rows 3-5, attitude rows 6-8
                        acc += E[ke, j + 1, i, 3 + p] * C[k, j, p, c]
                        acc2 += E[ke, j + 1, i, 6 + p] * C[k, j, p, c]
                    EG[j, i, c] = acc
                    EG[j, i, 3 + c] = acc2
        Gk[:, :] = 0.0
        Bk[:, :] = 0.0
        for j in range(nq):
            wj = w[j]
            for i in range(nn):
                for c in range(6):
                    Gk[i, c] += wj * EG[j, i, c]
            for c in range(nz):
                f = wj * vals[k, j, c] * ez[j, c]
                r = rows[c]
                for i in range(nn):
                    Bk[i, c] += EG[j, i, r] * f
        Gam[k] = Gk
        Bz[k] = Bk
        if not (noise and (white or gm)):
            continue
        if white:
            Qk[:, :] = 0.0
            for j in range(nq):
                for i in range(nn):
                    for i2 in range(i, nn):
                        acc = 0.0
                        for c in range(6):
                            acc += EG[j, i, c] * qw[c] * EG[j, i2, c]
                        Qk[i, i2] += w[j] * acc
            if split:
                for c in range(6):
                    for i in range(nn):
                        for i2 in range(i, nn):
                            acc = 0.0
                            for j in range(nq):
                                acc += w[j] * EG[j, i, c] * EG[j, i2, c]
                            Qw[k, c, i, i2] = qw[c] * acc
                            Qw[k, c, i2, i] = qw[c] * acc
        else:
            Qk[:, :] = Qnn[k]
        if gm:
            Bm[:, :] = 0.0
            for c in range(nz):
                r = rows[c]
                for j in range(nq):
                    f = w[j] / h * vals[k, j, c]
                    for p in range(3):
                        Bm[3 + p if r < 3 else 6 + p, c] += f * C[k, j, p, r % 3]
            for i in range(nn):
                for c in range(nz):
                    Qnz[k, i, c] = Bm[i, c] * qgm1[c]
                for i2 in range(i, nn):
                    acc = 0.0
                    for c in range(nz):
                        acc += Bm[i, c] * qgm2[c] * Bm[i2, c]
                    Qk[i, i2] += acc
        for i in range(nn):
            for i2 in range(i, nn):
                Qnn[k, i, i2] = Qk[i, i2]
                Qnn[k, i2, i] = Qk[i, i2]

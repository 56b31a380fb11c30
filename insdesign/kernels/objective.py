"""The loops of the navigation objective
(:class:`insdesign.analyses.objective.NavigationObjective`): its pass over the grid
(:func:`objective_sums`) and its backward sweep of the transition matrices
(:func:`segment_sweep`), both called through
:func:`insdesign.kernels.policy.interruptible`.
"""

from __future__ import annotations

import math

import numpy as np

from insdesign.kernels.policy import interruptible, jit

__all__ = ["segment_sweep", "objective_sums"]

# The objective (:mod:`insdesign.analyses.objective`) factors its kernels through the 9 error
# states at the end times: for step k in segment s (``seg_end[s-1] <= k < seg_end[s]``,
# the segments ending at the end times), ``W_jk = P_s[j] Z_k``, with ``Z_k = Phi(t_e,
# t_k+1) Gamma_k B C_nb,k`` (9 x 3, ``t_e = seg_end[s] dt``) and ``P_s`` the weighted
# horizontal rows of ``Phi(t_j, t_e)``. A pass over the grid then accumulates 9-vectors,
# mapped to the R rows only at the ends of the segments.

@jit
def segment_sweep(Phi, seg_end):
    """``Lam_k = Phi(t_e, t_k+1)`` (K, 9, 9) for every step before the last segment end,
    by one backward sweep: ``Lam = I`` at the last step of each segment, then
    ``Lam_k = Lam_k+1 Phi_k+1``.

    Parameters
    ----------
    Phi : ndarray (K, n, n)
        Step transition matrices ``expm(F_k dt)``.
    seg_end : ndarray of int (S,)
        Increasing segment ends (step counts, at most K).
    """
    K, n, _ = Phi.shape
    lam = np.zeros((K, n, n))
    L = np.zeros((n, n))
    T = np.zeros((n, n))
    s = seg_end.size - 1
    for k in range(seg_end[s] - 1, -1, -1):
        if s >= 0 and k + 1 == seg_end[s]:
            L[:, :] = 0.0
            for i in range(n):
                L[i, i] = 1.0
            s -= 1
        else:                                   # L <- L Phi_k+1
            for i in range(n):
                for j in range(n):
                    acc = 0.0
                    for m in range(n):
                        acc += L[i, m] * Phi[k + 1, m, j]
                    T[i, j] = acc
            L[:, :] = T
        lam[k] = L
    return lam


@jit
def objective_sums(Z, P, seg_end, V, ca, sa, dalpha, cb, sb, dbeta, has_alpha, has_beta,
                   sub_w, eps, gm_block, gm_rho, gm_rate, white_on):
    """The kernel vectors and quadratic forms of
    :class:`insdesign.analyses.objective.NavigationObjective` for a batch of laws, in one pass
    over the grid.

    For each law ``n``, step ``k`` and node ``s`` (weight ``w_s``):
    ``C_bs = R_x(beta) R_z(alpha)`` (eq. 9), the sensed signals ``sig = C_sb v_b +
    omega_bs_s`` (gyro, ``v_b = omega_ib_b``) or ``C_sb f_b`` (accel), and the kernel of
    sensor axis ``i``, ``E_i = sum_m Z_k[:, m] C_mi`` (9). The R rows are ``E, N`` at
    each end time ``j`` (row ``2 j``, ``2 j + 1``). Per triad ``t`` and axis ``i``:

    * ``dp[t, n, 3 u + i, r] = sum_ks w_s (P E_i)_r u`` for ``u`` = 1, ``sig_0``,
      ``sig_1``, ``sig_2``, ``sqrt(sig_i^2 + eps_i^2)`` (``u`` = 0-4; the last for the
      gyros only): the horizontal error at each end time per unit random constant;
    * ``dg[t, n, i, r]``: the same for ``u = 1`` weighted by ``exp(-t / tau)`` at the
      middle of each Gauss-Markov block (the response to the Gauss-Markov state's
      initial value);
    * ``white[t, n, i, j, :] = sum_ks w_s (a^T E_i)(b^T E_i)`` for the row pairs
      ``(a, b)`` = (E, E), (N, N), (E, N) of end ``j`` (only where ``white_on[t]``);
    * ``gm[t, n, i, j, :] = sum_ab x_a y_b rho^|a-b|`` over the block sums of ``w_s P
      E_i`` over ``gm_block[t, i]`` steps (``rho = gm_rho[t, i]``) for the same row
      pairs, by the recursion of :func:`insdesign.analyses.objective.gm_quadratic`.

    Parameters
    ----------
    Z : ndarray (2, K, 3, 9)
        Factored kernels of the gyro and accel errors per body axis.
    P : ndarray (S, R, 9)
        Rows of each segment, ``R = 2 M``.
    seg_end : ndarray of int (S,)
        Segment ends [steps], one per end time.
    V : ndarray (2, K, 3)
        Body rate [rad/s] and specific force [m/s^2].
    ca, sa, dalpha, cb, sb, dbeta : ndarray (K, S, N)
        cos, sin and rate [rad/s] of the inner and outer angles (read only where
        ``has_alpha`` / ``has_beta``).
    sub_w : ndarray (S,)
        Node weights (summing to 1).
    eps : ndarray (3,)
        Smoothing of ``|sig_i|`` [rad/s] per gyro axis.
    gm_block : ndarray of int (2, 3)
        Gauss-Markov block length [steps] per triad and axis.
    gm_rho : ndarray (2, 3)
        Correlation of consecutive blocks.
    gm_rate : ndarray (2, 3)
        ``dt / tau`` per triad and axis.
    white_on : ndarray of bool (2,)
        Whether to form the white-noise sums of each triad.

    Returns
    -------
    dp : ndarray (2, N, 15, R)
    dg : ndarray (2, N, 3, R)
    white, gm : ndarray (2, N, 3, M, 3)
    """
    nseg, R, _ = P.shape
    M = R // 2
    S = sub_w.size
    N = ca.shape[2] if has_alpha else (cb.shape[2] if has_beta else 1)
    last = seg_end[nseg - 1]
    # 9-state sums of the current segment: rows 0-2 the block sums of w E_i, then
    # E_i u for u = sig_0 (3-5), sig_1 (6-8), sig_2 (9-11), |sig_i| (12-14)
    acc = np.zeros((2, N, 15, 9))
    X = np.zeros((2, N, 3, 9, 9))           # sum w E_i E_i^T of the segment (upper part)
    dp = np.zeros((2, N, 15, R))            # rows 0-2: the bias sums
    dg = np.zeros((2, N, 3, R))
    blk = np.zeros((2, N, 3, R))
    gS = np.zeros((2, N, 3, R))
    blk0 = np.zeros((2, 3), dtype=np.int64)
    gm = np.zeros((2, N, 3, M, 3))
    white = np.zeros((2, N, 3, M, 3))
    y = np.zeros((R, 9))
    E = np.zeros((4, 27))                  # E_i of the (1, 2 or 4) steps, (i, r)
    cu = np.zeros((4, 4))                   # their w, w sig_0, w sig_1, w sig_2
    ab = np.zeros((4, 3))                   # and w |sig_i|
    Cc = np.zeros((4, 9))                   # C_bs, row-major
    rt = np.zeros((4, 3))                   # omega_bs_s
    A = acc.reshape(2, N, 5, 27)         # the same, (u, i) rows of 27 = 3 x 9
    seg = 0
    k = 0
    while k < last:
        # up to four steps at once (one pass over the accumulators), the last of them
        # the only one that may end a segment or a Gauss-Markov block
        nk = 0
        while nk < 4:
            kk = k + nk
            nk += 1
            ends = kk + 1 == last or kk + 1 == seg_end[seg]
            for t in range(2):
                for i in range(3):
                    ends = ends or (kk + 1) % gm_block[t, i] == 0
            if ends:
                break
        if nk == 3:
            nk = 2
        for s in range(S):
            ws = sub_w[s]
            for n in range(N):
                for h in range(nk):
                    kk = k + h
                    c_a, s_a, c_b, s_b = 1.0, 0.0, 1.0, 0.0
                    r0, r1, r2 = 0.0, 0.0, 0.0
                    if has_alpha:
                        c_a, s_a = ca[kk, s, n], sa[kk, s, n]
                        r2 = dalpha[kk, s, n]
                    if has_beta:
                        c_b, s_b = cb[kk, s, n], sb[kk, s, n]
                        db = dbeta[kk, s, n]
                        r0, r1 = db * c_a, db * -s_a
                    Cc[h, 0], Cc[h, 1], Cc[h, 2] = c_a, -s_a, 0.0
                    Cc[h, 3], Cc[h, 4], Cc[h, 5] = c_b * s_a, c_b * c_a, -s_b
                    Cc[h, 6], Cc[h, 7], Cc[h, 8] = s_b * s_a, s_b * c_a, c_b
                    rt[h, 0], rt[h, 1], rt[h, 2] = r0, r1, r2
                for t in range(2):
                    for h in range(nk):
                        kk = k + h
                        c00, c01, c02 = Cc[h, 0], Cc[h, 1], Cc[h, 2]
                        c10, c11, c12 = Cc[h, 3], Cc[h, 4], Cc[h, 5]
                        c20, c21, c22 = Cc[h, 6], Cc[h, 7], Cc[h, 8]
                        v0, v1, v2 = V[t, kk, 0], V[t, kk, 1], V[t, kk, 2]
                        s0 = c00 * v0 + c10 * v1 + c20 * v2
                        s1 = c01 * v0 + c11 * v1 + c21 * v2
                        s2 = c02 * v0 + c12 * v1 + c22 * v2
                        if t == 0:
                            s0 += rt[h, 0]
                            s1 += rt[h, 1]
                            s2 += rt[h, 2]
                            ab[h, 0] = ws * math.sqrt(s0 * s0 + eps[0] * eps[0])
                            ab[h, 1] = ws * math.sqrt(s1 * s1 + eps[1] * eps[1])
                            ab[h, 2] = ws * math.sqrt(s2 * s2 + eps[2] * eps[2])
                        cu[h, 0], cu[h, 1], cu[h, 2], cu[h, 3] = ws, ws * s0, ws * s1, ws * s2
                        if has_beta:
                            for r in range(9):
                                d0, d1, d2 = Z[t, kk, 0, r], Z[t, kk, 1, r], Z[t, kk, 2, r]
                                E[h, r] = d0 * c00 + d1 * c10 + d2 * c20
                                E[h, 9 + r] = d0 * c01 + d1 * c11 + d2 * c21
                                E[h, 18 + r] = d0 * c02 + d1 * c12 + d2 * c22
                        else:                      # C_bs = R_z(alpha)
                            for r in range(9):
                                d0, d1 = Z[t, kk, 0, r], Z[t, kk, 1, r]
                                E[h, r] = d0 * c00 + d1 * c10
                                E[h, 9 + r] = d0 * c01 + d1 * c11
                                E[h, 18 + r] = Z[t, kk, 2, r]
                        if white_on[t]:
                            for i in range(3):
                                for a in range(9):
                                    ea = ws * E[h, 9 * i + a]
                                    for b in range(a, 9):
                                        X[t, n, i, a, b] += ea * E[h, 9 * i + b]
                    if nk == 4:                    # rows (u, i): E_i u, four steps
                        for u in range(4):
                            x0, x1, x2, x3 = cu[0, u], cu[1, u], cu[2, u], cu[3, u]
                            for j in range(27):
                                A[t, n, u, j] += ((x0 * E[0, j] + x1 * E[1, j])
                                                  + (x2 * E[2, j] + x3 * E[3, j]))
                        if t == 0:                 # |sig_i|: the gyros' asymmetry
                            for i in range(3):
                                x0, x1, x2, x3 = ab[0, i], ab[1, i], ab[2, i], ab[3, i]
                                for r in range(9):
                                    j = 9 * i + r
                                    A[t, n, 4, j] += ((x0 * E[0, j] + x1 * E[1, j])
                                                      + (x2 * E[2, j] + x3 * E[3, j]))
                    elif nk == 2:                  # both steps
                        for u in range(4):
                            x0, x1 = cu[0, u], cu[1, u]
                            for j in range(27):
                                A[t, n, u, j] += x0 * E[0, j] + x1 * E[1, j]
                        if t == 0:                 # |sig_i|: the gyros' asymmetry
                            for i in range(3):
                                x0, x1 = ab[0, i], ab[1, i]
                                for r in range(9):
                                    A[t, n, 4, 9 * i + r] += (x0 * E[0, 9 * i + r]
                                                              + x1 * E[1, 9 * i + r])
                    else:
                        for u in range(4):
                            x0 = cu[0, u]
                            for j in range(27):
                                A[t, n, u, j] += x0 * E[0, j]
                        if t == 0:
                            for i in range(3):
                                x0 = ab[0, i]
                                for r in range(9):
                                    A[t, n, 4, 9 * i + r] += x0 * E[0, 9 * i + r]
        k += nk - 1                         # the last step of the group
        seg_done = k + 1 == seg_end[seg]
        r0 = 2 * seg                        # the rows of the ends not passed yet
        for t in range(2):
            for i in range(3):
                blk_done = (k + 1) % gm_block[t, i] == 0 or k == last - 1
                if not (seg_done or blk_done):
                    continue
                for n in range(N):             # this segment's part of the block sums
                    for r in range(r0, R):
                        x = 0.0
                        for j in range(9):
                            x += P[seg, r, j] * acc[t, n, i, j]
                        blk[t, n, i, r] += x
                    for j in range(9):
                        acc[t, n, i, j] = 0.0
                if not blk_done:
                    continue
                rho = gm_rho[t, i]
                decay = math.exp(-gm_rate[t, i] * 0.5 * (blk0[t, i] + k + 1))
                blk0[t, i] = k + 1
                for n in range(N):
                    for j in range(M):
                        bE, bN = blk[t, n, i, 2 * j], blk[t, n, i, 2 * j + 1]
                        sE, sN = gS[t, n, i, 2 * j], gS[t, n, i, 2 * j + 1]
                        gm[t, n, i, j, 0] += bE * bE + 2.0 * bE * sE
                        gm[t, n, i, j, 1] += bN * bN + 2.0 * bN * sN
                        gm[t, n, i, j, 2] += bE * bN + bE * sN + bN * sE
                    for r in range(R):
                        b = blk[t, n, i, r]
                        gS[t, n, i, r] = rho * (gS[t, n, i, r] + b)
                        dp[t, n, i, r] += b
                        dg[t, n, i, r] += decay * b
                        blk[t, n, i, r] = 0.0
        if seg_done:
            for t in range(2):
                for n in range(N):
                    for q in range(3, 15):
                        for r in range(r0, R):
                            x = 0.0
                            for j in range(9):
                                x += P[seg, r, j] * acc[t, n, q, j]
                            dp[t, n, q, r] += x
                        for j in range(9):
                            acc[t, n, q, j] = 0.0
                    if not white_on[t]:
                        continue
                    for i in range(3):
                        for a in range(9):           # symmetric: the lower part
                            for b in range(a):
                                X[t, n, i, a, b] = X[t, n, i, b, a]
                        for r in range(r0, R):
                            for a in range(9):
                                x = 0.0
                                for b in range(9):
                                    x += X[t, n, i, a, b] * P[seg, r, b]
                                y[r, a] = x
                        for j in range(seg, M):
                            eE, eN, eC = 0.0, 0.0, 0.0
                            for a in range(9):
                                eE += P[seg, 2 * j, a] * y[2 * j, a]
                                eN += P[seg, 2 * j + 1, a] * y[2 * j + 1, a]
                                eC += P[seg, 2 * j, a] * y[2 * j + 1, a]
                            white[t, n, i, j, 0] += eE
                            white[t, n, i, j, 1] += eN
                            white[t, n, i, j, 2] += eC
                        for a in range(9):
                            for b in range(9):
                                X[t, n, i, a, b] = 0.0
            seg += 1
        k += 1
    return dp, dg, white, gm



segment_sweep = interruptible(segment_sweep)
objective_sums = interruptible(objective_sums)

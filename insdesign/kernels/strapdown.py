"""The strapdown mechanisation's step loop (eqs. 1-2 of the paper), compiled: the
algorithm of :mod:`insdesign.models.strapdown` (stated there once), on a state vector
(:data:`STATE`) that carries from one chunk of increments to the next.

The scalar WGS-84 (:mod:`insdesign.kernels.earth`) and quaternion
(:mod:`insdesign.kernels.quaternion`) kernels are inlined; the baro-damped vertical loop is
:func:`baro_loop`.
"""

from __future__ import annotations

import math

import numpy as np

from insdesign.kernels.earth import nav_terms, radii
from insdesign.kernels.policy import jit
from insdesign.kernels.quaternion import q_rotate, qmul, qrotvec

__all__ = ["STATE", "STATE_SIZE", "baro_loop", "initial_state", "write_output",
           "mechanize_chunk"]

#: Layout of the kernel's state vector (:class:`insdesign.models.strapdown.Mechanizer`
#: carries it): the block attitude quaternion, the velocity, ``B`` row by row, the
#: altitude, the slow terms at the last two instants (``omega_in_n``, ``G``) and the
#: previous increments.
STATE = {"q": slice(0, 4), "V": slice(4, 7), "B": slice(7, 16), "alt": 16,
         "c_w": slice(17, 20), "c_g": slice(20, 23), "p_w": slice(23, 26),
         "p_g": slice(26, 29), "dtheta": slice(29, 32), "dv": slice(32, 35)}
STATE_SIZE = 35


@jit(inline=True)
def baro_loop(dalt, h, k1, k2):
    """One step ``h`` [s] of the baro-damped vertical loop on ``dalt = h - h_baro`` [m]:
    the decrements ``(h K1 dalt, h K2 dalt)`` of the altitude [m] and the vertical
    velocity [m/s] (``h' -= K1 dalt``, ``v_U' -= K2 dalt``; gains from
    :func:`insdesign.models.error_model.pinson.baro_gains`)."""
    return h * k1 * dalt, h * (k2 * dalt)


@jit
def initial_state(q_init, V_init, B_init, alt_init):
    """The kernel state at the start (slow terms at k-1 and k-2 both those at t0)."""
    st = np.zeros(STATE_SIZE)
    st[0:4] = q_init
    st[4:7] = V_init
    for i in range(3):
        for c in range(3):
            st[7 + 3 * i + c] = B_init[i, c]
    st[16] = alt_init
    sl = B_init[2, 2]
    cl = math.sqrt(B_init[0, 2] * B_init[0, 2] + B_init[1, 2] * B_init[1, 2])
    wie_y, wie_z, wen_x, wen_y, wen_z, gx, gy, gz, rm, rn = nav_terms(
        sl, cl, alt_init, V_init[0], V_init[1], V_init[2])
    st[17], st[18], st[19] = wen_x, wie_y + wen_y, wie_z + wen_z
    st[20], st[21], st[22] = gx, gy, gz
    st[23:26] = st[17:20]
    st[26:29] = st[20:23]
    return st


@jit
def write_output(j, st, out_pos, out_V, out_q):
    b02, b12, b20, b21, b22 = st[9], st[12], st[13], st[14], st[15]
    out_pos[j, 0] = math.atan2(b22, math.sqrt(b02 * b02 + b12 * b12))
    out_pos[j, 1] = math.atan2(b21, b20)
    out_pos[j, 2] = math.atan2(b02, b12)
    out_pos[j, 3] = st[16]
    out_V[j, 0], out_V[j, 1], out_V[j, 2] = st[4], st[5], st[6]
    out_q[j, 0], out_q[j, 1], out_q[j, 2], out_q[j, 3] = st[0], st[1], st[2], st[3]


@jit
def mechanize_chunk(dtheta, dv, h, st, alt_ref, vu_ref, mode, k1, k2, every, countdown, last,
                    out_pos, out_V, out_q, j):
    """Steps of one chunk from the state ``st`` (updated in place).

    ``alt_ref`` and ``vu_ref`` hold the chunk's instants (``n + 1`` values); an output is
    written to row ``j + 1, j + 2, ...`` every ``every`` steps (``countdown`` steps left
    before the next one) and after the chunk's last step when ``last``. Returns the last
    row written and the countdown.

    ``mode`` is the vertical channel: 0 free, 1 baro-damped (gains ``k1``, ``k2``), 2 held
    at the reference (:data:`insdesign.models.strapdown.VERTICAL_MODES`).
    """
    n = dtheta.shape[0]
    q0, q1, q2, q3 = st[0], st[1], st[2], st[3]
    ve, vn, vu = st[4], st[5], st[6]
    b00, b01, b02, b10, b11, b12, b20, b21, b22 = (st[7], st[8], st[9], st[10], st[11],
                                                   st[12], st[13], st[14], st[15])
    alt = st[16]
    # slow terms at k-1 (c_) and k-2 (p_)
    c_wx, c_wy, c_wz = st[17], st[18], st[19]
    c_gx, c_gy, c_gz = st[20], st[21], st[22]
    p_wx, p_wy, p_wz = st[23], st[24], st[25]
    p_gx, p_gy, p_gz = st[26], st[27], st[28]
    pdt0, pdt1, pdt2 = st[29], st[30], st[31]
    pdv0, pdv1, pdv2 = st[32], st[33], st[34]
    # sl, cl and rm of the last slow-term evaluation (a function of B, alt and V)
    sl = b22
    cl = math.sqrt(b02 * b02 + b12 * b12)
    rm = radii(sl, alt)[0]
    for k in range(n):
        dt0, dt1, dt2 = dtheta[k, 0], dtheta[k, 1], dtheta[k, 2]
        dv0, dv1, dv2 = dv[k, 0], dv[k, 1], dv[k, 2]
        # ---- coning
        f0 = dt0 + (pdt1 * dt2 - pdt2 * dt1) / 12.0
        f1 = dt1 + (pdt2 * dt0 - pdt0 * dt2) / 12.0
        f2 = dt2 + (pdt0 * dt1 - pdt1 * dt0) / 12.0
        # ---- rotation compensation and sculling
        u0 = (dv0 + 0.5 * (dt1 * dv2 - dt2 * dv1)
              + ((pdt1 * dv2 - pdt2 * dv1) + (pdv1 * dt2 - pdv2 * dt1)) / 12.0)
        u1 = (dv1 + 0.5 * (dt2 * dv0 - dt0 * dv2)
              + ((pdt2 * dv0 - pdt0 * dv2) + (pdv2 * dt0 - pdv0 * dt2)) / 12.0)
        u2 = (dv2 + 0.5 * (dt0 * dv1 - dt1 * dv0)
              + ((pdt0 * dv1 - pdt1 * dv0) + (pdv0 * dt1 - pdv1 * dt0)) / 12.0)
        # ---- velocity: mid-step slow terms extrapolated from k-1, k-2
        zx = h * (1.5 * c_wx - 0.5 * p_wx)
        zy = h * (1.5 * c_wy - 0.5 * p_wy)
        zz = h * (1.5 * c_wz - 0.5 * p_wz)
        Gx = 1.5 * c_gx - 0.5 * p_gx
        Gy = 1.5 * c_gy - 0.5 * p_gy
        Gz = 1.5 * c_gz - 0.5 * p_gz
        # A u with A = C_ns(q)
        a0, a1, a2 = q_rotate(q0, q1, q2, q3, u0, u1, u2)
        # (I - [zeta x]/2) a
        ve_n = ve + a0 - 0.5 * (zy * a2 - zz * a1) + h * Gx
        vn_n = vn + a1 - 0.5 * (zz * a0 - zx * a2) + h * Gy
        vu_n = vu + a2 - 0.5 * (zx * a1 - zy * a0) + h * Gz
        dalt_baro, dvu_baro = baro_loop(alt - alt_ref[k], h, k1, k2)
        if mode == 1:
            vu_n -= dvu_baro
        elif mode == 2:
            vu_n = vu_ref[k + 1]
        # ---- position: B <- C(xi)^T B, xi = h omega_en_n at mid-step
        vem = 0.5 * (ve + ve_n)
        vnm = 0.5 * (vn + vn_n)
        vum = 0.5 * (vu + vu_n)
        # sl, cl, rm (at k-1) are those of the last slow-term evaluation
        dl = 0.5 * h * vnm / rm          # half-step latitude change (tiny)
        cd = 1.0 - 0.5 * dl * dl
        sd = dl - dl * dl * dl / 6.0
        slm = sl * cd + cl * sd
        clm = cl * cd - sl * sd
        altm = alt + 0.5 * h * vum
        rmm, rnm = radii(slm, altm)
        xx = -h * vnm / rmm
        xy = h * vem / rnm
        xz = h * vem * slm / (clm * rnm)
        x2 = xx * xx + xy * xy + xz * xz
        if x2 > 1e-4:
            xa = math.sqrt(x2)
            ca = math.sin(xa) / xa
            cb = (1.0 - math.cos(xa)) / x2
        else:
            ca = 1.0 - x2 / 6.0 + x2 * x2 / 120.0
            cb = 0.5 - x2 / 24.0 + x2 * x2 / 720.0
        # S = C(xi) = I + ca [xi x] + cb [xi x]^2
        s00 = 1.0 - cb * (xy * xy + xz * xz)
        s11 = 1.0 - cb * (xx * xx + xz * xz)
        s22 = 1.0 - cb * (xx * xx + xy * xy)
        s01 = -ca * xz + cb * xx * xy
        s10 = ca * xz + cb * xx * xy
        s02 = ca * xy + cb * xx * xz
        s20 = -ca * xy + cb * xx * xz
        s12 = -ca * xx + cb * xy * xz
        s21 = ca * xx + cb * xy * xz
        n00 = s00 * b00 + s10 * b10 + s20 * b20
        n01 = s00 * b01 + s10 * b11 + s20 * b21
        n02 = s00 * b02 + s10 * b12 + s20 * b22
        n10 = s01 * b00 + s11 * b10 + s21 * b20
        n11 = s01 * b01 + s11 * b11 + s21 * b21
        n12 = s01 * b02 + s11 * b12 + s21 * b22
        n20 = s02 * b00 + s12 * b10 + s22 * b20
        n21 = s02 * b01 + s12 * b11 + s22 * b21
        n22 = s02 * b02 + s12 * b12 + s22 * b22
        b00, b01, b02, b10, b11, b12, b20, b21, b22 = n00, n01, n02, n10, n11, n12, n20, n21, n22
        if mode == 2:
            alt_n = alt_ref[k + 1]
        else:
            alt_n = alt + h * vum
            if mode == 1:
                alt_n -= dalt_baro
        ve, vn, vu, alt = ve_n, vn_n, vu_n, alt_n
        # ---- slow terms at k
        sl = b22
        cl = math.sqrt(b02 * b02 + b12 * b12)
        wie_y, wie_z, wen_x, wen_y, wen_z, gx, gy, gz, rm, rn = nav_terms(sl, cl, alt, ve,
                                                                          vn, vu)
        n_wx, n_wy, n_wz = wen_x, wie_y + wen_y, wie_z + wen_z
        # ---- attitude: q <- conj(q(zeta)) q q(phi)
        zx = 0.5 * h * (c_wx + n_wx)
        zy = 0.5 * h * (c_wy + n_wy)
        zz = 0.5 * h * (c_wz + n_wz)
        e0, e1, e2, e3 = qrotvec(-zx, -zy, -zz)
        r0, r1, r2, r3 = qrotvec(f0, f1, f2)
        t0, t1, t2, t3 = qmul(q0, q1, q2, q3, r0, r1, r2, r3)
        q0, q1, q2, q3 = qmul(e0, e1, e2, e3, t0, t1, t2, t3)
        nq = 1.0 / math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
        q0 *= nq
        q1 *= nq
        q2 *= nq
        q3 *= nq
        # ---- shift
        p_wx, p_wy, p_wz = c_wx, c_wy, c_wz
        c_wx, c_wy, c_wz = n_wx, n_wy, n_wz
        p_gx, p_gy, p_gz = c_gx, c_gy, c_gz
        c_gx, c_gy, c_gz = gx, gy, gz
        pdt0, pdt1, pdt2 = dt0, dt1, dt2
        pdv0, pdv1, pdv2 = dv0, dv1, dv2
        countdown -= 1
        if countdown == 0 or (last and k == n - 1):
            countdown = every
            j += 1
            out_pos[j, 0] = math.atan2(sl, cl)
            out_pos[j, 1] = math.atan2(b21, b20)
            out_pos[j, 2] = math.atan2(b02, b12)
            out_pos[j, 3] = alt
            out_V[j, 0], out_V[j, 1], out_V[j, 2] = ve, vn, vu
            out_q[j, 0], out_q[j, 1], out_q[j, 2], out_q[j, 3] = q0, q1, q2, q3
    st[0], st[1], st[2], st[3] = q0, q1, q2, q3
    st[4], st[5], st[6] = ve, vn, vu
    st[7], st[8], st[9], st[10], st[11], st[12], st[13], st[14], st[15] = (
        b00, b01, b02, b10, b11, b12, b20, b21, b22)
    st[16] = alt
    st[17], st[18], st[19] = c_wx, c_wy, c_wz
    st[20], st[21], st[22] = c_gx, c_gy, c_gz
    st[23], st[24], st[25] = p_wx, p_wy, p_wz
    st[26], st[27], st[28] = p_gx, p_gy, p_gz
    st[29], st[30], st[31] = pdt0, pdt1, pdt2
    st[32], st[33], st[34] = pdv0, pdv1, pdv2
    return j, countdown

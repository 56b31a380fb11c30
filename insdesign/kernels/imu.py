"""The IMU's compiled loops: the synthesis of the error-free increments of the turning
sensor block (:mod:`insdesign.models.imu.synthesis`, where the inversion of the
mechanisation is stated) and the injection of the sensor errors into them
(:mod:`insdesign.models.imu.errors`, where the error model is stated).
"""

from __future__ import annotations

import math

import numpy as np

from insdesign.core import earth
from insdesign.kernels.earth import nav_terms
from insdesign.kernels.policy import jit
from insdesign.kernels.quaternion import inv_i_plus_skew, q_axis, q_rotate_t, qmul, qmul_axis

__all__ = ["body_terms_kernel", "q_bs", "block_increments", "apply_errors", "ar1_continue"]


# ---------------------------------------------------------------- synthesis

@jit
def body_terms_kernel(h, t, lat, lon, alt, V, psi, theta, phi):
    """The law-independent part of the synthesis.

    Returns ``q_ib`` (N+1, 4) = ``q_ie q_en q_nb``, ``q_nb`` (N+1, 4) and the
    specific-force velocity increment ``y`` (N, 3) in ``n`` with the navigation-frame
    rotation removed: ``(I - [zeta x] / 2)^-1 (V_k+1 - V_k - h (G_k + G_k+1) / 2)``.
    """
    n = t.shape[0] - 1
    q_ib = np.empty((n + 1, 4))
    q_nb = np.empty((n + 1, 4))
    y = np.empty((n, 3))
    for k in range(n + 1):
        a = q_axis(2, -psi[k])
        a = qmul_axis(a, 0, theta[k])
        a = qmul_axis(a, 1, phi[k])
        e = q_axis(2, earth.RATE * t[k] + lon[k] + 0.5 * math.pi)
        e = qmul_axis(e, 0, 0.5 * math.pi - lat[k])
        e = qmul(e[0], e[1], e[2], e[3], a[0], a[1], a[2], a[3])
        q_nb[k, 0], q_nb[k, 1], q_nb[k, 2], q_nb[k, 3] = a
        q_ib[k, 0], q_ib[k, 1], q_ib[k, 2], q_ib[k, 3] = e
    sl = math.sin(lat[0])
    cl = math.cos(lat[0])
    wy, wz, ex, ey, ez, gx, gy, gz, _, _ = nav_terms(sl, cl, alt[0], V[0, 0], V[0, 1], V[0, 2])
    cwx, cwy, cwz = ex, wy + ey, wz + ez
    cgx, cgy, cgz = gx, gy, gz
    for k in range(n):
        sl = math.sin(lat[k + 1])
        cl = math.cos(lat[k + 1])
        wy, wz, ex, ey, ez, gx, gy, gz, _, _ = nav_terms(sl, cl, alt[k + 1], V[k + 1, 0],
                                                         V[k + 1, 1], V[k + 1, 2])
        nwx, nwy, nwz = ex, wy + ey, wz + ez
        y0 = V[k + 1, 0] - V[k, 0] - 0.5 * h * (cgx + gx)
        y1 = V[k + 1, 1] - V[k, 1] - 0.5 * h * (cgy + gy)
        y2 = V[k + 1, 2] - V[k, 2] - 0.5 * h * (cgz + gz)
        # (I - [zeta x]/2)^-1 y, zeta the n-frame rotation over the step
        y[k, 0], y[k, 1], y[k, 2] = inv_i_plus_skew(
            -0.25 * h * (cwx + nwx), -0.25 * h * (cwy + nwy), -0.25 * h * (cwz + nwz),
            y0, y1, y2)
        cwx, cwy, cwz = nwx, nwy, nwz
        cgx, cgy, cgz = gx, gy, gz
    return q_ib, q_nb, y


@jit(inline=True)
def q_bs(outer, inner):
    """``q_bs = q_x(outer) q_z(inner)`` (eq. 9)."""
    if outer == 0.0:
        return q_axis(2, inner)
    return qmul_axis(q_axis(0, outer), 2, inner)


@jit
def block_increments(q_ib, q_nb, y, inner, outer, prev):
    """Error-free increments (N, 3) x 2 and ``q_ns`` (N+1, 4) of the turning block.

    ``prev`` holds the increments of the step before the first one (``dtheta``, ``dv``;
    zeros at the start of a mission), so that consecutive chunks of a mission, each
    overlapping the previous one by one instant, give the same increments as one call.
    """
    n = y.shape[0]
    dth = np.empty((n, 3))
    dvs = np.empty((n, 3))
    q_ns = np.empty((n + 1, 4))
    p0, p1, p2 = prev[0], prev[1], prev[2]       # previous dtheta
    v0, v1, v2 = prev[3], prev[4], prev[5]       # previous dv
    b = q_bs(outer[0], inner[0])
    i0, i1, i2, i3 = qmul(q_ib[0, 0], q_ib[0, 1], q_ib[0, 2], q_ib[0, 3], b[0], b[1], b[2],
                          b[3])
    q0, q1, q2, q3 = qmul(q_nb[0, 0], q_nb[0, 1], q_nb[0, 2], q_nb[0, 3], b[0], b[1], b[2],
                          b[3])
    q_ns[0, 0], q_ns[0, 1], q_ns[0, 2], q_ns[0, 3] = q0, q1, q2, q3
    for k in range(n):
        b = q_bs(outer[k + 1], inner[k + 1])
        e0, e1, e2, e3 = qmul(q_ib[k + 1, 0], q_ib[k + 1, 1], q_ib[k + 1, 2], q_ib[k + 1, 3],
                              b[0], b[1], b[2], b[3])
        a0, a1, a2, a3 = qmul(q_nb[k + 1, 0], q_nb[k + 1, 1], q_nb[k + 1, 2], q_nb[k + 1, 3],
                              b[0], b[1], b[2], b[3])
        q_ns[k + 1, 0], q_ns[k + 1, 1], q_ns[k + 1, 2], q_ns[k + 1, 3] = a0, a1, a2, a3
        # exact rotation of the block over the step: conj(q_is,k) q_is,k+1
        r0, r1, r2, r3 = qmul(i0, -i1, -i2, -i3, e0, e1, e2, e3)
        if r0 < 0:
            r0, r1, r2, r3 = -r0, -r1, -r2, -r3
        s2 = r1 * r1 + r2 * r2 + r3 * r3
        x2 = s2 / (r0 * r0)
        if x2 < 1e-4:    # 2 atan(x) / (x r0), x = s / r0, to O(x^10)
            f = 2.0 / r0 * (1.0 - x2 * (1.0 / 3.0 - x2 * (1.0 / 5.0 - x2 * (1.0 / 7.0
                                                                            - x2 / 9.0))))
        else:
            sq = math.sqrt(s2)
            f = 2.0 * math.atan2(sq, r0) / sq
        # invert the coning formula
        d0, d1, d2 = inv_i_plus_skew(p0 / 12.0, p1 / 12.0, p2 / 12.0, f * r1, f * r2, f * r3)
        # u = C_sn(k) y
        y0, y1, y2 = y[k, 0], y[k, 1], y[k, 2]
        u0, u1, u2 = q_rotate_t(q0, q1, q2, q3, y0, y1, y2)
        # invert rotation compensation and sculling
        u0 -= (v1 * d2 - v2 * d1) / 12.0
        u1 -= (v2 * d0 - v0 * d2) / 12.0
        u2 -= (v0 * d1 - v1 * d0) / 12.0
        w0, w1, w2 = inv_i_plus_skew(0.5 * d0 + p0 / 12.0, 0.5 * d1 + p1 / 12.0,
                                     0.5 * d2 + p2 / 12.0, u0, u1, u2)
        dth[k, 0], dth[k, 1], dth[k, 2] = d0, d1, d2
        dvs[k, 0], dvs[k, 1], dvs[k, 2] = w0, w1, w2
        p0, p1, p2 = d0, d1, d2
        v0, v1, v2 = w0, w1, w2
        i0, i1, i2, i3 = e0, e1, e2, e3
        q0, q1, q2, q3 = a0, a1, a2, a3
    return dth, dvs, q_ns



# ---------------------------------------------------------------- sensor errors

@jit
def apply_errors(x, T, asym, bdt, nscale, w, gm, m, dt, k0, g0):
    """``y = x + T x + asym |x| + b dt + nscale w + dt b_gm`` row by row.

    Row ``k`` is the mission's step ``k0 + k``; ``gm`` holds the Gauss-Markov bias every
    ``m`` steps (linear in between), its row 0 at the grid point ``g0``.
    """
    n = x.shape[0]
    y = np.empty_like(x)
    use_w = w.shape[0] == n
    use_g = gm.shape[0] > 0
    for k in range(n):
        x_0, x_1, x_2 = x[k, 0], x[k, 1], x[k, 2]
        y0 = x_0 + T[0, 0] * x_0 + T[0, 1] * x_1 + T[0, 2] * x_2 + asym[0] * abs(x_0) + bdt[0]
        y1 = x_1 + T[1, 0] * x_0 + T[1, 1] * x_1 + T[1, 2] * x_2 + asym[1] * abs(x_1) + bdt[1]
        y2 = x_2 + T[2, 0] * x_0 + T[2, 1] * x_1 + T[2, 2] * x_2 + asym[2] * abs(x_2) + bdt[2]
        if use_w:
            y0 += nscale[0] * w[k, 0]
            y1 += nscale[1] * w[k, 1]
            y2 += nscale[2] * w[k, 2]
        if use_g:
            kg = k0 + k
            ig = kg // m
            f = (kg - ig * m + 0.5) / m
            i = ig - g0
            y0 += dt * (gm[i, 0] + f * (gm[i + 1, 0] - gm[i, 0]))
            y1 += dt * (gm[i, 1] + f * (gm[i + 1, 1] - gm[i, 1]))
            y2 += dt * (gm[i, 2] + f * (gm[i + 1, 2] - gm[i, 2]))
        y[k, 0], y[k, 1], y[k, 2] = y0, y1, y2
    return y


@jit
def ar1_continue(w, a, last, first):
    """``x_k = a x_{k-1} + w_k``, per column, from ``x_{-1} = last``; with ``first``,
    ``x_0 = last`` (the stationary start; ``w_0`` unused)."""
    n, m = w.shape
    x = np.empty((n, m))
    for j in range(m):
        v = last[j]
        for k in range(n):
            if first and k == 0:
                x[0, j] = v
                continue
            v = a[j] * v + w[k, j]
            x[k, j] = v
    return x

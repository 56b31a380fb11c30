"""The compiled parts of a mission profile (:mod:`insdesign.models.trajectory`, where the
kinematics are stated): the RK4 integration of the position, the manoeuvres' shape and
the profile's kinematics at given times, and the cubic Hermite interpolation of the
position between the grid nodes.
"""

from __future__ import annotations

import math

import numpy as np

from insdesign.kernels.earth import radii
from insdesign.kernels.policy import jit

__all__ = ["rk4_position", "manoeuvre_shape", "kinematics", "hermite"]


@jit
def rk4_position(p0, V_half, h):
    """RK4 of ``(lat, lon, alt)' = (v_N/(M+h), v_E/((N+h) cos lat), v_U)``.

    ``V_half`` holds V_n at the grid nodes and half steps (2 n + 1 rows).
    """
    n = (V_half.shape[0] - 1) // 2
    out = np.empty((n + 1, 3))
    y = p0.copy()
    out[0] = y
    k = np.empty((4, 3))
    for i in range(n):
        for stage in range(4):
            if stage == 0:
                yy0, yy2 = y[0], y[2]
                V = V_half[2 * i]
            elif stage == 3:
                yy0, yy2 = y[0] + h * k[2, 0], y[2] + h * k[2, 2]
                V = V_half[2 * i + 2]
            else:
                yy0, yy2 = y[0] + 0.5 * h * k[stage - 1, 0], y[2] + 0.5 * h * k[stage - 1, 2]
                V = V_half[2 * i + 1]
            rm, rn = radii(math.sin(yy0), yy2)
            k[stage, 0] = V[1] / rm
            k[stage, 1] = V[0] / (rn * math.cos(yy0))
            k[stage, 2] = V[2]
        for j in range(3):
            y[j] += h / 6.0 * (k[0, j] + 2.0 * k[1, j] + 2.0 * k[2, j] + k[3, j])
        out[i + 1] = y
    return out


@jit(inline=True)
def manoeuvre_shape(tau, T, ramp_max):
    """Shape ``s``, its integral ``S`` and derivative ``s'`` of a manoeuvre of duration ``T``
    [s] at ``tau`` in [0, T]: a plateau of height ``c = 1 / (T - r)`` with raised-cosine
    ramps of length ``r = min(T / 4, ramp_max)``; ``S(0) = 0``, ``S(T) = 1``,
    ``s(0) = s(T) = 0``."""
    r = min(T / 4.0, ramp_max)
    c = 1.0 / (T - r)
    if tau < r:
        a = math.pi * tau / r
        return 0.5 * c * (1.0 - math.cos(a)), 0.5 * c * (tau - r / math.pi * math.sin(a)), \
            0.5 * c * math.pi / r * math.sin(a)
    if tau > T - r:
        x = T - tau
        a = math.pi * x / r
        return 0.5 * c * (1.0 - math.cos(a)), 1.0 - 0.5 * c * (x - r / math.pi * math.sin(a)), \
            -0.5 * c * math.pi / r * math.sin(a)
    return c, c * (0.5 * r + (tau - r)), 0.0


@jit
def kinematics(t, start, dur, kind, change, psi0, v0, g0, ramp_max, rates):
    """The profile's kinematics at the times ``t`` (the one implementation of the formulas of
    :mod:`insdesign.models.trajectory`; any order of ``t``).

    ``kind``: 1 turn, 2 climb, 3 speed; ``psi0``, ``v0`` hold the heading and speed at
    each manoeuvre start plus the final ones (len(start) + 1 entries).

    Returns
    -------
    V : (N, 3)
        ``V_n`` [m/s].
    psi, theta, phi : (N,)
        Heading, pitch, roll [rad].
    out : (6, N), or (6, 0) without ``rates``
        The speed along the path and the horizontal speed [m/s], d(speed)/dt [m/s^2], the
        turn rate [rad/s] and its rate [rad/s^2], and d(v_U)/dt [m/s^2].
    """
    n = t.shape[0]
    m = start.shape[0]
    V = np.empty((n, 3))
    psi_o = np.empty(n)
    th_o = np.empty(n)
    ph_o = np.empty(n)
    out = np.empty((6, n if rates else 0))
    j = 0
    for i in range(n):
        ti = t[i]
        # manoeuvre index: last one started (t need not be sorted)
        if j > 0 and ti < start[j - 1]:
            j = 0
        while j < m and start[j] <= ti:
            j += 1
        seg = j - 1
        psi = psi0[seg + 1] if seg >= 0 else psi0[0]
        v = v0[seg + 1] if seg >= 0 else v0[0]
        dpsi = ddpsi = dv = vu = dvu = 0.0
        if seg >= 0 and ti < start[seg] + dur[seg]:
            sh, S, dsh = manoeuvre_shape(ti - start[seg], dur[seg], ramp_max)
            k = kind[seg]
            if k == 1:
                psi = psi0[seg] + change[seg] * S
                dpsi = change[seg] * sh
                ddpsi = change[seg] * dsh
            elif k == 3:
                v = v0[seg] + change[seg] * S
                dv = change[seg] * sh
            else:
                vu = change[seg] * sh
                dvu = change[seg] * dsh
        vh = math.sqrt(max(v * v - vu * vu, 0.0))
        V[i, 0] = vh * math.sin(psi)
        V[i, 1] = vh * math.cos(psi)
        V[i, 2] = vu
        psi_o[i] = psi
        th_o[i] = math.atan2(vu, vh)
        ph_o[i] = math.atan(vh * dpsi / g0)
        if rates:
            out[0, i] = v
            out[1, i] = vh
            out[2, i] = dv
            out[3, i] = dpsi
            out[4, i] = ddpsi
            out[5, i] = dvu
    return V, psi_o, th_o, ph_o, out


@jit
def hermite(grid, pos, dpos, t):
    """Cubic Hermite interpolation of ``pos`` (nodes ``grid``, uniform) at ``t``."""
    n = grid.shape[0]
    h = grid[1] - grid[0]
    out = np.empty((t.shape[0], 3))
    for i in range(t.shape[0]):
        k = int((t[i] - grid[0]) / h)
        if k < 0:
            k = 0
        elif k > n - 2:
            k = n - 2
        x = (t[i] - grid[k]) / h
        x2 = x * x
        x3 = x2 * x
        h00 = 2 * x3 - 3 * x2 + 1
        h10 = (x3 - 2 * x2 + x) * h
        h01 = -2 * x3 + 3 * x2
        h11 = (x3 - x2) * h
        for j in range(3):
            out[i, j] = (h00 * pos[k, j] + h10 * dpos[k, j] + h01 * pos[k + 1, j]
                         + h11 * dpos[k + 1, j])
    return out

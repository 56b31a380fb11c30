"""Quaternion scalar kernels, compiled to be inlined in the loops: the Hamilton product
and direction cosines of :mod:`insdesign.core.frames` (the one home of those formulas),
rotations of a vector, the quaternion of a rotation vector or of a turn about a
coordinate axis, and the exact inverse ``(I + [a x])^-1 x`` that the synthesis of the
increments needs.

Scalar-first quaternions given as components (``q0, q1, q2, q3``); every function is
compiled with ``jit(inline=True)`` (:func:`insdesign.kernels.policy.jit`).
"""

from __future__ import annotations

import math

from insdesign.core import frames
from insdesign.kernels.policy import jit

__all__ = ["qmul", "q_rotate", "q_rotate_t", "qrotvec", "q_axis", "qmul_axis",
           "inv_i_plus_skew"]

#: Hamilton product of two scalar-first quaternions given as components:
#: :func:`insdesign.core.frames.quat_product`.
qmul = jit(frames.quat_product, inline=True)
_dcm = jit(frames.quat_dcm_elements, inline=True)


@jit(inline=True)
def q_rotate(q0, q1, q2, q3, x, y, z):
    """``C_ab v`` for the unit quaternion ``q_ab`` and ``v = (x, y, z)`` in ``b``."""
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = _dcm(q0, q1, q2, q3)
    return (c00 * x + c01 * y + c02 * z, c10 * x + c11 * y + c12 * z,
            c20 * x + c21 * y + c22 * z)


@jit(inline=True)
def q_rotate_t(q0, q1, q2, q3, x, y, z):
    """``C_ab^T v = C_ba v`` for the unit quaternion ``q_ab`` and ``v = (x, y, z)`` in ``a``."""
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = _dcm(q0, q1, q2, q3)
    return (c00 * x + c10 * y + c20 * z, c01 * x + c11 * y + c21 * z,
            c02 * x + c12 * y + c22 * z)


@jit(inline=True)
def qrotvec(x, y, z):
    """Quaternion of the rotation vector ``(x, y, z)`` [rad]."""
    a2 = x * x + y * y + z * z
    if a2 < 1e-2:   # series, truncation below 1e-19 (|angle| < 0.1 rad)
        c = 1.0 - a2 * (1.0 / 8.0 - a2 * (1.0 / 384.0 - a2 * (1.0 / 46080.0
                                                               - a2 / 10321920.0)))
        k = 0.5 - a2 * (1.0 / 48.0 - a2 * (1.0 / 3840.0 - a2 * (1.0 / 645120.0
                                                                - a2 / 185794560.0)))
    else:
        a = math.sqrt(a2)
        c = math.cos(0.5 * a)
        k = math.sin(0.5 * a) / a
    return c, k * x, k * y, k * z


@jit(inline=True)
def q_axis(axis, angle):
    """Quaternion of a rotation by ``angle`` [rad] about the coordinate axis ``axis``
    (0, 1, 2 for x, y, z)."""
    c = math.cos(0.5 * angle)
    s = math.sin(0.5 * angle)
    if axis == 0:
        return c, s, 0.0, 0.0
    if axis == 1:
        return c, 0.0, s, 0.0
    return c, 0.0, 0.0, s


@jit(inline=True)
def qmul_axis(a, axis, angle):
    """``a * q_axis(axis, angle)`` for a quaternion tuple ``a``, skipped for a zero angle."""
    if angle == 0.0:
        return a
    b = q_axis(axis, angle)
    return qmul(a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3])


@jit(inline=True)
def inv_i_plus_skew(ax, ay, az, x, y, z):
    """``(I + [a x])^-1 x``, exactly: ``(I + S)^-1 = I + (S^2 - S) / (1 + |a|^2)``."""
    # S x = a x x
    sx = ay * z - az * y
    sy = az * x - ax * z
    sz = ax * y - ay * x
    # S^2 x = a x (a x x)
    ssx = ay * sz - az * sy
    ssy = az * sx - ax * sz
    ssz = ax * sy - ay * sx
    d = 1.0 + ax * ax + ay * ay + az * az
    return x + (ssx - sx) / d, y + (ssy - sy) / d, z + (ssz - sz) / d

"""Frames, direction-cosine matrices and quaternions.

All conventions are those of the package docstring (:mod:`insdesign`): ``n`` is
East-North-Up, ``b`` is Right-Forward-Up, ``C_ab`` projects from ``b`` to ``a``, and
quaternions are Rodrigues-Hamilton parameters, scalar first, with the Hamilton product.

Every function is vectorised: leading dimensions broadcast, the last one (or two) hold
the vector (or matrix).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core.errors import ArgumentError

_AXES = {"x": 0, "y": 1, "z": 2}


def skew(v: ArrayLike) -> NDArray:
    """Skew-symmetric matrix ``[v x]`` with ``skew(a) @ b == cross(a, b)``.

    Parameters
    ----------
    v : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1] = -v[..., 2]
    out[..., 0, 2] = v[..., 1]
    out[..., 1, 0] = v[..., 2]
    out[..., 1, 2] = -v[..., 0]
    out[..., 2, 0] = -v[..., 1]
    out[..., 2, 1] = v[..., 0]
    return out


def rot(axis: str, angle: ArrayLike) -> NDArray:
    """Elementary DCM ``C_ab`` of a frame ``b`` turned from ``a`` about one axis.

    Parameters
    ----------
    axis : {'x', 'y', 'z'}
        The common axis of ``a`` and ``b``.
    angle : array_like
        Right-handed rotation angle [rad], any shape.

    Returns
    -------
    ndarray, shape ``angle.shape + (3, 3)``
        ``rot('z', a) = [[cos a, -sin a, 0], [sin a, cos a, 0], [0, 0, 1]]``.
    """
    if axis not in _AXES:
        raise ArgumentError(f"axis must be one of 'x', 'y', 'z', not {axis!r}")
    angle = np.asarray(angle, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    k = _AXES[axis]
    i, j = (k + 1) % 3, (k + 2) % 3
    out = np.zeros(angle.shape + (3, 3))
    out[..., k, k] = 1.0
    out[..., i, i] = c
    out[..., j, j] = c
    out[..., i, j] = -s
    out[..., j, i] = s
    return out


# ---------------------------------------------------------------- quaternions

def quat_product(a0, a1, a2, a3, b0, b1, b2, b3):
    """Hamilton product ``a * b`` of scalar-first quaternions given as components.

    Plain arithmetic on floats or arrays: :func:`quat_mult` calls it with arrays and
    :mod:`insdesign.kernels.quaternion` compiles it for the scalar loops.
    """
    return (a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
            a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
            a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
            a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0)


def quat_dcm_elements(q0, q1, q2, q3):
    """The nine elements ``c00, c01, ..., c22`` (row by row) of the DCM ``C_ab`` of a unit
    quaternion ``q_ab`` given as components (plain arithmetic, as :func:`quat_product`)."""
    return (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 - q0 * q3),
            2 * (q1 * q3 + q0 * q2),
            2 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3,
            2 * (q2 * q3 - q0 * q1),
            2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1),
            q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3)


def quat_mult(p: ArrayLike, q: ArrayLike) -> NDArray:
    """Hamilton product ``p * q`` of scalar-first quaternions, shape (..., 4)."""
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    return np.stack(quat_product(*np.moveaxis(p, -1, 0), *np.moveaxis(q, -1, 0)), axis=-1)


def quat_conj(q: ArrayLike) -> NDArray:
    """Conjugate ``[q0, -q1, -q2, -q3]``; for a unit quaternion ``q_ab`` it is ``q_ba``."""
    q = np.array(q, dtype=float)
    q[..., 1:] *= -1.0
    return q


def quat_normalize(q: ArrayLike) -> NDArray:
    """Scale quaternions to unit norm, with a non-negative scalar part."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0, -q, q)


def quat_from_rotvec(r: ArrayLike) -> NDArray:
    """Quaternion of a rotation vector ``r`` [rad] (axis times angle), shape (..., 3)."""
    r = np.asarray(r, dtype=float)
    angle = np.linalg.norm(r, axis=-1, keepdims=True)
    half = 0.5 * angle
    # sin(half)/angle, with its series near zero
    with np.errstate(invalid="ignore", divide="ignore"):
        k = np.where(angle > 1e-8, np.sin(half) / np.where(angle > 0, angle, 1.0),
                     0.5 - angle ** 2 / 48.0)
    return np.concatenate([np.cos(half), k * r], axis=-1)


def quat_to_rotvec(q: ArrayLike) -> NDArray:
    """Rotation vector [rad] of a unit quaternion, with angle in [0, pi]."""
    q = quat_normalize(q)
    v = q[..., 1:]
    s = np.linalg.norm(v, axis=-1, keepdims=True)
    angle = 2.0 * np.arctan2(s, q[..., :1])
    with np.errstate(invalid="ignore", divide="ignore"):
        k = np.where(s > 1e-12, angle / np.where(s > 0, s, 1.0), 2.0 + s ** 2 / 3.0)
    return k * v


def quat_to_dcm(q: ArrayLike) -> NDArray:
    """DCM ``C_ab`` of the unit quaternion ``q_ab``, shape (..., 3, 3)."""
    q = quat_normalize(q)
    c = quat_dcm_elements(*np.moveaxis(q, -1, 0))
    return np.stack(c, axis=-1).reshape(q.shape[:-1] + (3, 3))


def dcm_to_quat(C: ArrayLike) -> NDArray:
    """Unit quaternion ``q_ab`` of a DCM ``C_ab`` (Shepperd's method, stable everywhere)."""
    C = np.asarray(C, dtype=float)
    tr = np.trace(C, axis1=-2, axis2=-1)
    d = np.stack([tr, C[..., 0, 0], C[..., 1, 1], C[..., 2, 2]], axis=-1)
    k = np.argmax(d, axis=-1)
    q = np.empty(C.shape[:-2] + (4,))
    cand = np.empty(C.shape[:-2] + (4, 4))
    # branch 0: from the trace
    s0 = np.sqrt(np.maximum(1 + tr, 1e-300)) * 2
    cand[..., 0, :] = np.stack([0.25 * s0, (C[..., 2, 1] - C[..., 1, 2]) / s0,
                                (C[..., 0, 2] - C[..., 2, 0]) / s0,
                                (C[..., 1, 0] - C[..., 0, 1]) / s0], axis=-1)
    s1 = np.sqrt(np.maximum(1 + C[..., 0, 0] - C[..., 1, 1] - C[..., 2, 2], 1e-300)) * 2
    cand[..., 1, :] = np.stack([(C[..., 2, 1] - C[..., 1, 2]) / s1, 0.25 * s1,
                                (C[..., 0, 1] + C[..., 1, 0]) / s1,
                                (C[..., 0, 2] + C[..., 2, 0]) / s1], axis=-1)
    s2 = np.sqrt(np.maximum(1 - C[..., 0, 0] + C[..., 1, 1] - C[..., 2, 2], 1e-300)) * 2
    cand[..., 2, :] = np.stack([(C[..., 0, 2] - C[..., 2, 0]) / s2,
                                (C[..., 0, 1] + C[..., 1, 0]) / s2, 0.25 * s2,
                                (C[..., 1, 2] + C[..., 2, 1]) / s2], axis=-1)
    s3 = np.sqrt(np.maximum(1 - C[..., 0, 0] - C[..., 1, 1] + C[..., 2, 2], 1e-300)) * 2
    cand[..., 3, :] = np.stack([(C[..., 1, 0] - C[..., 0, 1]) / s3,
                                (C[..., 0, 2] + C[..., 2, 0]) / s3,
                                (C[..., 1, 2] + C[..., 2, 1]) / s3, 0.25 * s3], axis=-1)
    q = np.take_along_axis(cand, k[..., None, None], axis=-2)[..., 0, :]
    return quat_normalize(q)


def dcm_from_rotvec(r: ArrayLike) -> NDArray:
    """DCM ``C_ab`` of a rotation vector [rad] (Rodrigues' formula)."""
    return quat_to_dcm(quat_from_rotvec(r))


# ---------------------------------------------------------------- attitude, eq. (4)

def dcm_from_euler(heading: ArrayLike, pitch: ArrayLike, roll: ArrayLike) -> NDArray:
    """Body-to-navigation DCM ``C_nb`` (the paper's D) from Euler angles.

    ``C_nb = R_z(-heading) @ R_x(pitch) @ R_y(roll)`` for ``n`` = ENU, ``b`` = RFU.

    Parameters
    ----------
    heading : array_like
        Clockwise from true north [rad].
    pitch : array_like
        Nose-up positive [rad].
    roll : array_like
        Right-wing-down positive [rad].

    Returns
    -------
    ndarray, shape ``broadcast(heading, pitch, roll).shape + (3, 3)``
        The product written out element by element.
    """
    psi, theta, phi = np.broadcast_arrays(*(np.asarray(a, float)
                                            for a in (heading, pitch, roll)))
    cp, sp = np.cos(psi), np.sin(psi)
    ct, st = np.cos(theta), np.sin(theta)
    cf, sf = np.cos(phi), np.sin(phi)
    C = np.empty(psi.shape + (3, 3))
    C[..., 0, 0] = cp * cf + sp * st * sf
    C[..., 0, 1] = sp * ct
    C[..., 0, 2] = cp * sf - sp * st * cf
    C[..., 1, 0] = -sp * cf + cp * st * sf
    C[..., 1, 1] = cp * ct
    C[..., 1, 2] = -sp * sf - cp * st * cf
    C[..., 2, 0] = -ct * sf
    C[..., 2, 1] = st
    C[..., 2, 2] = ct * cf
    return C


def euler_from_dcm(C_nb: ArrayLike) -> tuple[NDArray, NDArray, NDArray]:
    """Heading, pitch and roll [rad] from ``C_nb`` (the paper's D): eq. (4).

    In the package axes (``n`` ENU, ``b`` RFU) eq. (4) reads::

        heading = atan2(d12, d22)           in [0, 2 pi)
        pitch   = atan(d32 / sqrt(d31^2 + d33^2))
        roll    = atan2(-d31, d33)

    with ``dij`` the elements of D, counted from 1.
    """
    D = np.asarray(C_nb, dtype=float)
    heading = np.mod(np.arctan2(D[..., 0, 1], D[..., 1, 1]), 2 * np.pi)
    pitch = np.arctan2(D[..., 2, 1], np.hypot(D[..., 2, 0], D[..., 2, 2]))
    roll = np.arctan2(-D[..., 2, 0], D[..., 2, 2])
    return heading, pitch, roll


# ---------------------------------------------------------------- position, eq. (2)

def C_ne_from_position(lat: ArrayLike, lon: ArrayLike, alpha: ArrayLike = 0.0) -> NDArray:
    """Earth-to-navigation DCM ``C_ne`` (the paper's B).

    Parameters
    ----------
    lat, lon : array_like
        Geodetic latitude and longitude [rad].
    alpha : array_like, optional
        Wander angle [rad]: the navigation x axis is turned from east towards north by
        ``alpha`` about the up axis. Zero (the default) gives ``n`` = ENU.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Its rows are the navigation axes resolved in ``e``.
    """
    lat, lon, alpha = np.broadcast_arrays(*(np.asarray(a, float) for a in (lat, lon, alpha)))
    sl, cl = np.sin(lat), np.cos(lat)
    so, co = np.sin(lon), np.cos(lon)
    east = np.stack([-so, co, np.zeros_like(so)], axis=-1)
    north = np.stack([-sl * co, -sl * so, cl], axis=-1)
    up = np.stack([cl * co, cl * so, sl], axis=-1)
    ca, sa = np.cos(alpha)[..., None], np.sin(alpha)[..., None]
    x = ca * east + sa * north
    y = -sa * east + ca * north
    return np.stack([x, y, up], axis=-2)


def position_from_C_ne(C_ne: ArrayLike) -> tuple[NDArray, NDArray, NDArray]:
    """Latitude, longitude and wander angle [rad] from ``C_ne`` (the paper's B): eq. (2).

    ``lat = atan(b33 / sqrt(b13^2 + b23^2))``, ``lon = atan2(b32, b31)``,
    ``alpha = atan2(b13, b23)``, with ``bij`` the elements of B counted from 1.
    """
    B = np.asarray(C_ne, dtype=float)
    lat = np.arctan2(B[..., 2, 2], np.hypot(B[..., 0, 2], B[..., 1, 2]))
    lon = np.arctan2(B[..., 2, 1], B[..., 2, 0])
    alpha = np.arctan2(B[..., 0, 2], B[..., 1, 2])
    return lat, lon, alpha

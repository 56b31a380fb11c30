"""Turntable geometry: the block attitude ``C_bs``, the angle Jacobian and the table rate.

This module is the one home of ``C_bs`` (eq. 9) and of the turntable rate ``omega_bs_s``;
the rotation laws, the error model and the simulation use these functions. The inner
angle alpha turns the block about its z axis, the outer angle beta (dual-axis tables)
about the body x axis: ``C_bs = R_x(beta) @ R_z(alpha)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["C_bs_from_angles", "angle_jacobian_s", "table_rate_s"]


def C_bs_from_angles(inner: ArrayLike, outer: ArrayLike | None = None) -> NDArray:
    """Sensor-block-to-body DCM ``C_bs`` from the turntable angles (eq. 9).

    ``C_bs = R_x(beta) @ R_z(alpha)`` (inner angle alpha about the block z axis, outer
    angle beta about the body x axis), written out::

        [[cos a,         -sin a,          0     ],
         [cos b sin a,    cos b cos a,   -sin b ],
         [sin b sin a,    sin b cos a,    cos b ]]

    This module is the one home of ``C_bs``; the paper's C is its transpose ``C_sb``.

    Parameters
    ----------
    inner : array_like
        Inner-axis angle alpha [rad].
    outer : array_like, optional
        Outer-axis angle beta [rad] (dual-axis tables); None or omitted for zero.

    Returns
    -------
    ndarray, shape ``broadcast(inner, outer).shape + (3, 3)``
    """
    alpha = np.asarray(inner, float)
    ca, sa = np.cos(alpha), np.sin(alpha)
    if outer is None:
        out = np.zeros(alpha.shape + (3, 3))
        out[..., 0, 0] = ca
        out[..., 0, 1] = -sa
        out[..., 1, 0] = sa
        out[..., 1, 1] = ca
        out[..., 2, 2] = 1.0
        return out
    beta = np.asarray(outer, float)
    shape = np.broadcast_shapes(alpha.shape, beta.shape)
    ca, sa = np.broadcast_to(ca, shape), np.broadcast_to(sa, shape)
    cb, sb = np.broadcast_to(np.cos(beta), shape), np.broadcast_to(np.sin(beta), shape)
    out = np.zeros(shape + (3, 3))
    out[..., 0, 0] = ca
    out[..., 0, 1] = -sa
    out[..., 1, 0] = cb * sa
    out[..., 1, 1] = cb * ca
    out[..., 1, 2] = -sb
    out[..., 2, 0] = sb * sa
    out[..., 2, 1] = sb * ca
    out[..., 2, 2] = cb
    return out


def angle_jacobian_s(inner: ArrayLike) -> NDArray:
    """Map ``J`` of small turntable-angle changes ``(d_inner, d_outer)`` to a block rotation.

    With ``C_bs = R_x(beta) @ R_z(alpha)``, a change ``(d alpha, d beta)`` turns the block
    by the small rotation vector ``eps_s = J @ [d alpha, d beta]`` in block axes, with
    ``J = [[0, cos a], [0, -sin a], [1, 0]]``. The same map gives the table rate
    (:func:`table_rate_s`) and the angle-sensor error of the attitude output (eq. 3).

    Parameters
    ----------
    inner : array_like
        Inner-axis angle alpha [rad]; the map does not depend on the outer angle.

    Returns
    -------
    ndarray, shape ``inner.shape + (3, 2)``
        ``J``: its columns are the block-axis rotation per unit inner and per unit
        outer angle change [rad/rad].
    """
    alpha = np.asarray(inner, float)
    J = np.zeros(alpha.shape + (3, 2))
    J[..., 2, 0] = 1.0
    J[..., 0, 1] = np.cos(alpha)
    J[..., 1, 1] = -np.sin(alpha)
    return J


def table_rate_s(inner: ArrayLike, inner_rate: ArrayLike,
                 outer_rate: ArrayLike | None = None) -> NDArray:
    """Turntable rate ``omega_bs_s`` of the block relative to the body, in block axes.

    ``omega_bs_s = J(alpha) @ [alpha', beta'] = [beta' cos(alpha), -beta' sin(alpha),
    alpha']`` (see :func:`angle_jacobian_s`).

    Parameters
    ----------
    inner : array_like
        Inner angle alpha [rad].
    inner_rate, outer_rate : array_like
        alpha' and beta' [rad/s]; ``outer_rate`` None for a single-axis table.

    Returns
    -------
    ndarray, shape ``inner.shape + (3,)`` [rad/s]
    """
    alpha = np.asarray(inner, float)
    out = np.zeros(np.broadcast_shapes(alpha.shape, np.shape(inner_rate)) + (3,))
    out[..., 2] = inner_rate
    if outer_rate is not None:
        out[..., 0] = outer_rate * np.cos(alpha)
        out[..., 1] = -outer_rate * np.sin(alpha)
    return out


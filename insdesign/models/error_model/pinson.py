"""The Pinson error equations (5)-(7): the matrices ``F`` and ``G``, the state names, the
vertical-channel options and the baro loop.

The model is the classical Pinson ("phi-angle") model of a local-level SINS, written in the
ENU navigation frame ``n`` (see :mod:`insdesign`), with the sensor errors of the rotating
sensor block ``s`` entering through the time-varying ``G`` of eq. (7). This module is the
one owner of the vertical-channel options (:data:`VERTICAL_CHANNELS`) and of the baro-loop
constants and gains (:data:`BARO_NATURAL_FREQUENCY`, :data:`BARO_DAMPING`,
:func:`baro_gains`); :mod:`insdesign.models.strapdown` runs the same loop in the nonlinear
mechanisation.

Sign conventions (all errors are *computed minus true*)
--------------------------------------------------------
Position error ``dE, dN, dU`` [m]
    ``dE = (lon_c - lon) (N + h) cos(lat)``, ``dN = (lat_c - lat) (M + h)``,
    ``dU = h_c - h``, with the radii of :func:`insdesign.core.earth.principal_radii` at the true
    position.
Velocity error ``dVE, dVN, dVU`` [m/s]
    ``V_n(computed) - V_n(true)``, resolved in ENU.
Attitude error ``phiE, phiN, phiU`` [rad]
    The small rotation from the true to the computed navigation axes of the sensor block:
    ``C_ns(computed) = (I + [phi x]) C_ns(true)`` (Groves 2013, sec. 14.2; with this sign
    the gyro error enters with ``+C_ns`` exactly as in eq. (7)).
Sensor errors ``bax, bay, baz`` [m/s^2], ``bgx, bgy, bgz`` [rad/s]
    Measured minus true specific force / angular rate, in the sensor-block frame ``s``.

The error equations (5)-(7) are::

    dr'   = F_rr dr + F_rv dV
    dV'   = F_vr dr + F_vv dV - [f_n x] phi        + C_ns da_s
    phi'  = F_pr dr + F_pv dV - [omega_in_n x] phi + C_ns dw_s

i.e. ``x' = F x + G r`` with ``G = [[0, 0], [C_ns, 0], [0, C_ns]]`` (eq. 7), where
``F_vr, F_vv`` hold the Coriolis, transport-rate and gravity terms (``delta g_U =
-dg/dh dU``: the unstable vertical loop) and ``F_pr, F_pv`` the errors of the computed
``omega_in_n = omega_ie_n + omega_en_n``, including the latitude derivatives of the radii
of curvature. The matrix is checked against a central-difference Jacobian of the nonlinear
equations (1) in the tests.

Vertical channel (``vertical=``)
--------------------------------
``"free"``
    The pure inertial channel: one real pole at about ``+sqrt(2 g / R)`` = +1/570 s, which is
    unstable. :class:`~insdesign.models.error_model.systems.ErrorModelInfo` lists it and a
    :class:`UnstableVerticalWarning` is issued.
``"baro-damped"`` (default)
    A second-order baro loop ``dU' = dVU - K1 dU``, ``dVU' = ... - K2 dU`` with an error-free
    barometric altitude, ``K1 = 2 zeta w_v``, ``K2 = w_v**2 - dg/dh`` (``-dg/dh`` is about
    ``2 g / R``) so that the closed loop is ``s**2 + 2 zeta w_v s + w_v**2``, with
    :data:`BARO_NATURAL_FREQUENCY` ``w_v`` = 0.01 rad/s and :data:`BARO_DAMPING` ``zeta`` =
    0.7071.
``"none"``
    ``dU`` and ``dVU`` are left out (7 states); the altitude is taken as known.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core import earth
from insdesign.core.errors import ArgumentError
from insdesign.core.frames import skew

__all__ = [
    "NAV_STATES", "NAV_UNITS", "SENSOR_INPUTS", "SENSOR_INPUT_UNITS", "VERTICAL_CHANNELS",
    "BARO_NATURAL_FREQUENCY", "BARO_DAMPING", "MAX_ABS_LATITUDE", "UnstableVerticalWarning",
    "check_vertical", "check_latitude", "nav_state_names", "nav_indices", "nav_matrix",
    "baro_gains", "input_matrix",
]

#: Names of the 9 navigation error states (ENU), in order.
NAV_STATES = ("dE", "dN", "dU", "dVE", "dVN", "dVU", "phiE", "phiN", "phiU")
#: Units of the navigation error states.
NAV_UNITS = ("m", "m", "m", "m/s", "m/s", "m/s", "rad", "rad", "rad")
#: Sensor-frame error inputs of eq. (6): accelerometers first, then gyros.
SENSOR_INPUTS = ("bax", "bay", "baz", "bgx", "bgy", "bgz")
#: Units of :data:`SENSOR_INPUTS`.
SENSOR_INPUT_UNITS = ("m/s^2",) * 3 + ("rad/s",) * 3
#: The vertical-channel options (see the module docstring), in the order of the
#: mechanisation's mode numbers (:data:`insdesign.models.strapdown.VERTICAL_MODES`).
VERTICAL_CHANNELS = ("free", "baro-damped", "none")
#: Natural frequency ``w_v`` of the baro-damped vertical loop [rad/s].
BARO_NATURAL_FREQUENCY = 0.01
#: Damping ratio ``zeta`` of the baro-damped vertical loop [-].
BARO_DAMPING = 1.0 / math.sqrt(2.0)
#: Largest |latitude| the north-pointing ENU error model accepts [rad] (89.99 deg).
MAX_ABS_LATITUDE = math.radians(89.99)


class UnstableVerticalWarning(UserWarning):
    """The free (undamped) inertial vertical channel is unstable."""


def check_vertical(vertical: str) -> None:
    """Raise :class:`~insdesign.core.errors.ArgumentError` unless ``vertical`` is one of
    :data:`VERTICAL_CHANNELS`.

    Parameters
    ----------
    vertical : str
        A vertical-channel option: ``"free"``, ``"baro-damped"`` or ``"none"`` (see the
        module docstring).

    Raises
    ------
    ArgumentError
        If it is none of them.
    """
    if vertical not in VERTICAL_CHANNELS:
        raise ArgumentError(f"vertical channel {vertical!r} (vertical) is not one of "
                            f"{', '.join(VERTICAL_CHANNELS)}")


def check_latitude(lat: ArrayLike) -> None:
    """Raise :class:`~insdesign.core.errors.ArgumentError` if a latitude [rad] is not finite or
    lies beyond :data:`MAX_ABS_LATITUDE`.

    Parameters
    ----------
    lat : array_like
        Geodetic latitude(s) [rad], any shape; every one is checked.

    Raises
    ------
    ArgumentError
        If one is not finite or ``|lat| > MAX_ABS_LATITUDE`` (89.99 deg): the
        north-pointing ENU frame of the model is singular at the poles.
    """
    lat = np.asarray(lat, float)
    if not np.all(np.isfinite(lat)) or np.any(np.abs(lat) > MAX_ABS_LATITUDE):
        bad = float(np.max(np.abs(np.degrees(lat))))
        raise ArgumentError(
            f"latitude {bad:.6g} deg (lat) is at or too near a pole: the north-pointing ENU "
            f"navigation frame of this error model is singular there (tan(lat), 1/cos(lat)); "
            f"use |latitude| <= 89.99 deg")


def nav_state_names(vertical: str = "baro-damped") -> tuple[str, ...]:
    """Names of the navigation error states for a vertical-channel option.

    Parameters
    ----------
    vertical : {'baro-damped', 'free', 'none'}
        The vertical-channel option; default ``"baro-damped"``.

    Returns
    -------
    tuple of str
        :data:`NAV_STATES` (9 names), or the 7 without ``dU`` and ``dVU`` for ``"none"``.

    Raises
    ------
    ArgumentError
        If ``vertical`` is not one of :data:`VERTICAL_CHANNELS`.
    """
    check_vertical(vertical)
    if vertical == "none":
        return tuple(s for s in NAV_STATES if s not in ("dU", "dVU"))
    return NAV_STATES


def nav_indices(vertical: str = "baro-damped") -> NDArray:
    """Indices into :data:`NAV_STATES` of the states of a vertical-channel option.

    Parameters
    ----------
    vertical : {'baro-damped', 'free', 'none'}
        The vertical-channel option; default ``"baro-damped"``.

    Returns
    -------
    ndarray of int
        ``0..8``, or the 7 indices without ``dU`` (2) and ``dVU`` (5) for ``"none"``.

    Raises
    ------
    ArgumentError
        If ``vertical`` is not one of :data:`VERTICAL_CHANNELS`.
    """
    return np.array([NAV_STATES.index(s) for s in nav_state_names(vertical)])


def nav_matrix(lat: ArrayLike, alt: ArrayLike, V_n: ArrayLike, f_n: ArrayLike,
               vertical: str = "baro-damped") -> NDArray:
    """System matrix ``F`` of the navigation errors (eq. 5), vectorised over time.

    Parameters
    ----------
    lat : array_like, shape (N,) or scalar
        Geodetic latitude [rad]; |lat| must be below 89.99 deg.
    alt : array_like
        Altitude [m].
    V_n : array_like, shape (N, 3) or (3,)
        Ground velocity, ENU [m/s].
    f_n : array_like, shape (N, 3) or (3,)
        Specific force, ENU [m/s^2] (``[0, 0, g]`` at rest).
    vertical : {'baro-damped', 'free', 'none'}
        The vertical-channel option (see the module docstring); default
        ``"baro-damped"``.

    Returns
    -------
    F : ndarray, shape (N, n, n) or (n, n)
        ``n`` = 9, or 7 for ``vertical='none'``; states :func:`nav_state_names`.
    """
    check_vertical(vertical)
    scalar = np.ndim(lat) == 0
    lat = np.atleast_1d(np.asarray(lat, float))
    check_latitude(lat)
    n = lat.size
    alt = np.broadcast_to(np.asarray(alt, float), (n,))
    V = np.broadcast_to(np.asarray(V_n, float), (n, 3))
    f = np.broadcast_to(np.asarray(f_n, float), (n, 3))
    rm, rn = earth.principal_radii(lat, alt)
    sl, cl = np.sin(lat), np.cos(lat)
    tl = sl / cl
    ve, vn, vu = V[:, 0], V[:, 1], V[:, 2]
    W = earth.RATE
    w_ie = earth.rate_n(lat)
    w_en = earth.transport_rate_n(lat, alt, V)
    F = np.zeros((n, 9, 9))
    # d omega_ie = Wie @ dr, d omega_en = Wenr @ dr + Wenv @ dV (dr = [dE, dN, dU])
    Wie = np.zeros((n, 3, 3))
    Wie[:, 1, 1] = -W * sl / rm
    Wie[:, 2, 1] = W * cl / rm
    # latitude derivatives of the radii (without h): dM/dlat, dN/dlat
    drm, drn = earth.radii_lat_gradient(lat)
    Wenr = np.zeros((n, 3, 3))
    Wenr[:, 0, 1] = vn * drm / rm ** 3
    Wenr[:, 0, 2] = vn / rm ** 2
    Wenr[:, 1, 1] = -ve * drn / (rn ** 2 * rm)
    Wenr[:, 1, 2] = -ve / rn ** 2
    Wenr[:, 2, 1] = (ve / (rn * cl ** 2) - ve * tl * drn / rn ** 2) / rm
    Wenr[:, 2, 2] = -ve * tl / rn ** 2
    Wenv = np.zeros((n, 3, 3))
    Wenv[:, 0, 1] = -1.0 / rm
    Wenv[:, 1, 0] = 1.0 / rn
    Wenv[:, 2, 0] = tl / rn
    # position rows (metres, with the time derivative of the metric)
    F[:, 0, 0] = vu / rn - vn * tl / rm + drn * vn / (rm * rn)
    F[:, 0, 1] = ve * tl / rm - ve * drn / (rn * rm)
    F[:, 0, 2] = -ve / rn
    F[:, 0, 3] = 1.0
    F[:, 1, 1] = vu / rm
    F[:, 1, 2] = -vn / rm
    F[:, 1, 4] = 1.0
    F[:, 2, 5] = 1.0
    # velocity rows
    Vx = skew(V)
    F[:, 3:6, 0:3] = Vx @ (2.0 * Wie + Wenr)
    F[:, 3:6, 3:6] = -skew(2.0 * w_ie + w_en) + Vx @ Wenv
    F[:, 3:6, 6:9] = -skew(f)
    # gravity error delta g_U = -(dg/dlat dlat + dg/dh dh)
    dg_dh = earth.gravity_gradient(lat, alt)
    dg_dl = earth.gravity_lat_gradient(lat, alt)
    F[:, 5, 1] += -dg_dl / rm
    F[:, 5, 2] += -dg_dh
    # attitude rows (Groves sign: phi' = -omega_in x phi - d omega_in + C_ns dw_s)
    F[:, 6:9, 0:3] = -(Wie + Wenr)
    F[:, 6:9, 3:6] = -Wenv
    F[:, 6:9, 6:9] = -skew(w_ie + w_en)
    if vertical == "baro-damped":
        k1, k2 = baro_gains(lat, alt)
        F[:, 2, 2] -= k1
        F[:, 5, 2] -= k2
    if vertical == "none":
        keep = nav_indices(vertical)
        F = F[:, keep][:, :, keep]
    return F[0] if scalar else F


def baro_gains(lat: ArrayLike, alt: ArrayLike = 0.0) -> tuple[NDArray, NDArray]:
    """Gains ``K1`` [1/s], ``K2`` [1/s^2] of the baro-damped vertical loop.

    ``K1 = 2 zeta w_v``, ``K2 = w_v**2 - dg/dh`` (``-dg/dh`` is about ``2 g / R``,
    :func:`insdesign.core.earth.gravity_gradient`), so that the closed loop has the
    characteristic polynomial ``s**2 + 2 zeta w_v s + w_v**2``. The error model (``F``) and
    the nonlinear mechanisation (:mod:`insdesign.models.strapdown`) both use these gains.

    Parameters
    ----------
    lat : array_like
        Latitude [rad].
    alt : array_like
        Altitude [m]; default 0.

    Returns
    -------
    K1 : ndarray
        ``2 zeta w_v`` [1/s], broadcast to the shape of ``lat`` and ``alt``.
    K2 : ndarray
        ``w_v**2 - dg/dh`` [1/s^2].
    """
    dg_dh = earth.gravity_gradient(lat, alt)
    wv = BARO_NATURAL_FREQUENCY
    return 2.0 * BARO_DAMPING * wv + np.zeros_like(dg_dh), wv ** 2 - dg_dh


def input_matrix(C_ns: ArrayLike, vertical: str = "baro-damped") -> NDArray:
    """``G = [[0, 0], [C_ns, 0], [0, C_ns]]`` of eq. (7), shape (..., n, 6).

    Parameters
    ----------
    C_ns : array_like, shape (..., 3, 3)
        Sensor-block attitude ``C_ns = C_nb C_bs`` (eq. 9), any leading (time) shape.
    vertical : {'baro-damped', 'free', 'none'}
        The vertical-channel option; ``"none"`` drops the rows of ``dU`` and ``dVU``
        (``n`` = 7, else 9). Default ``"baro-damped"``. It is not checked here.

    Returns
    -------
    G : ndarray, shape ``C_ns.shape[:-2] + (n, 6)``
        Rows the states :func:`nav_state_names`, columns the inputs
        :data:`SENSOR_INPUTS` (accelerometers [m/s^2], then gyros [rad/s]).
    """
    C = np.asarray(C_ns, float)
    G = np.zeros(C.shape[:-2] + (9, 6))
    G[..., 3:6, 0:3] = C
    G[..., 6:9, 3:6] = C
    if vertical == "none":
        G = G[..., nav_indices(vertical), :]
    return G

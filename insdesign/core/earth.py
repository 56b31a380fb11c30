"""The WGS-84 Earth: constants, radii of curvature, normal gravity, Earth and transport rates.

Quantities are SI; vectors are resolved in the navigation frame ``n`` (East-North-Up).
This module is the one home of these formulas: :mod:`insdesign.kernels.earth` compiles them
for the scalar loops, so the numpy code and the compiled code evaluate the same text.
Reference: NIMA TR8350.2, *Department of Defense World Geodetic System 1984*, 3rd ed.
(2000), sections 3 and 4.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Semi-major axis [m].
A = 6378137.0
#: Flattening [-].
F = 1.0 / 298.257223563
#: Semi-minor axis [m].
B = A * (1.0 - F)
#: First eccentricity squared [-].
E2 = F * (2.0 - F)
#: Earth rotation rate [rad/s].
RATE = 7.292115e-5
#: Geocentric gravitational constant, including the atmosphere [m^3/s^2].
GM = 3.986004418e14
#: Normal gravity at the equator [m/s^2].
GE = 9.7803253359
#: Normal gravity at the poles [m/s^2].
GP = 9.8321849378
#: Standard gravity, used for "g" and "ug" units [m/s^2].
G0 = 9.80665
#: Somigliana's constant k = b gp / (a ge) - 1 [-].
_K = B * GP / (A * GE) - 1.0
#: m = omega^2 a^2 b / GM [-].
_M = RATE ** 2 * A ** 2 * B / GM


# ---------------------------------------------------------------- the formulas, once
#
# Each WGS-84 formula is written once, here, in plain arithmetic on ``sin(lat)`` (and
# ``cos(lat)``) that works on floats and on numpy arrays alike. The array API below calls
# them with arrays; :mod:`insdesign.kernels.earth` compiles the same functions (numba, inlined)
# for the scalar loops of the mechanisation, the IMU synthesis and the trajectory.

def radii_sinlat(sin_lat, alt):
    """Meridian and prime-vertical radii plus altitude, ``(M + h, N + h)`` [m].

    ``M = a (1 - e^2) / w^3``, ``N = a / w``, ``w = sqrt(1 - e^2 sin^2 lat)``
    (TR8350.2 eqs. 4-18, 4-15); ``sin_lat`` [-], ``alt`` [m].
    """
    w = np.sqrt(1.0 - E2 * (sin_lat * sin_lat))
    return A * (1.0 - E2) / (w * w * w) + alt, A / w + alt


def radii_dlat_sinlat(sin_lat, cos_lat):
    """Latitude derivatives ``(dM/dlat, dN/dlat)`` [m/rad] of the radii of
    :func:`radii_sinlat`: ``3 M e^2 sin cos / w^2`` and ``N e^2 sin cos / w^2``."""
    w2 = 1.0 - E2 * (sin_lat * sin_lat)
    w = np.sqrt(w2)
    sc = E2 * sin_lat * cos_lat / w2
    return 3.0 * A * (1.0 - E2) / (w * w * w) * sc, A / w * sc


def gravity_sinlat(sin_lat, alt):
    """Normal gravity [m/s^2] from ``sin(lat)`` [-] and altitude [m] (see :func:`gravity`)."""
    s2 = sin_lat * sin_lat
    return (GE * (1.0 + _K * s2) / np.sqrt(1.0 - E2 * s2)
            * (1.0 - 2.0 * alt * (1.0 + F + _M - 2.0 * F * s2) / A + 3.0 * alt * alt / (A * A)))


def gravity_gradient_sinlat(sin_lat, alt):
    """Height derivative ``dg/dh`` [1/s^2] of :func:`gravity_sinlat`, analytically."""
    s2 = sin_lat * sin_lat
    return (GE * (1.0 + _K * s2) / np.sqrt(1.0 - E2 * s2)
            * (6.0 * alt / (A * A) - 2.0 * (1.0 + F + _M - 2.0 * F * s2) / A))


def gravity_dlat_sinlat(sin_lat, cos_lat, alt):
    """Latitude derivative ``dg/dlat`` [m/s^2/rad] of :func:`gravity_sinlat`, analytically:
    ``dg/dlat = 2 sin(lat) cos(lat) dg/d(sin^2 lat)``."""
    s2 = sin_lat * sin_lat
    w2 = 1.0 - E2 * s2
    g0 = GE * (1.0 + _K * s2) / np.sqrt(w2)
    series = 1.0 - 2.0 * alt * (1.0 + F + _M - 2.0 * F * s2) / A + 3.0 * alt * alt / (A * A)
    dg_ds2 = g0 * ((_K / (1.0 + _K * s2) + 0.5 * E2 / w2) * series + 4.0 * F * alt / A)
    return 2.0 * sin_lat * cos_lat * dg_ds2


def earth_rate_sinlat(sin_lat, cos_lat):
    """North and up components of ``omega_ie_n`` [rad/s] (the east one is zero)."""
    return RATE * cos_lat, RATE * sin_lat


def transport_rate_sinlat(sin_lat, cos_lat, rm, rn, ve, vn):
    """``omega_en_n = [-vN / (M + h), vE / (N + h), vE tan(lat) / (N + h)]`` [rad/s] from
    ``sin``, ``cos`` of the latitude, the radii plus altitude [m] and the velocity [m/s]."""
    return -vn / rm, ve / rn, ve * sin_lat / (cos_lat * rn)


# ---------------------------------------------------------------- array API

def principal_radii(lat: ArrayLike, alt: ArrayLike = 0.0) -> tuple[NDArray, NDArray]:
    """Meridian and prime-vertical radii of curvature, plus altitude.

    Parameters
    ----------
    lat : array_like
        Geodetic latitude [rad].
    alt : array_like, optional
        Altitude above the ellipsoid [m].

    Returns
    -------
    rm, rn : ndarray
        ``M + alt`` (north-south) and ``N + alt`` (east-west) [m].
    """
    return radii_sinlat(np.sin(np.asarray(lat, float)), np.asarray(alt, float))


def radii_lat_gradient(lat: ArrayLike) -> tuple[NDArray, NDArray]:
    """Latitude derivatives ``dM/dlat``, ``dN/dlat`` [m/rad] of the radii of curvature of
    :func:`principal_radii` (they do not depend on the altitude).

    Parameters
    ----------
    lat : array_like
        Geodetic latitude [rad].
    """
    lat = np.asarray(lat, float)
    return radii_dlat_sinlat(np.sin(lat), np.cos(lat))


def gravity(lat: ArrayLike, alt: ArrayLike = 0.0) -> NDArray:
    """Magnitude of WGS-84 normal gravity [m/s^2] (Somigliana, with the altitude series).

    ``g(lat, h) = g(lat) [1 - 2 h (1 + f + m - 2 f sin^2 lat) / a + 3 h^2 / a^2]``, with
    Somigliana's closed form ``g(lat) = g_e (1 + k sin^2 lat) / sqrt(1 - e^2 sin^2 lat)``,
    TR8350.2 eqs. (4-1) and (4-3).

    Parameters
    ----------
    lat : array_like
        Geodetic latitude [rad].
    alt : array_like, optional
        Altitude above the ellipsoid [m].
    """
    return gravity_sinlat(np.sin(np.asarray(lat, float)), np.asarray(alt, float))


def gravity_gradient(lat: ArrayLike, alt: ArrayLike = 0.0) -> NDArray:
    """Height gradient ``dg/dh`` of :func:`gravity` [1/s^2], the analytic derivative.

    ``dg/dh = g(lat) [6 h / a^2 - 2 (1 + f + m - 2 f sin^2 lat) / a]``, about
    ``-3.086e-6 1/s^2`` at the surface (the free-air gradient); ``-dg/dh`` is the ``2 g / R``
    of the unstable inertial vertical channel.

    Parameters
    ----------
    lat : array_like
        Geodetic latitude [rad].
    alt : array_like, optional
        Altitude above the ellipsoid [m].
    """
    return gravity_gradient_sinlat(np.sin(np.asarray(lat, float)), np.asarray(alt, float))


def gravity_lat_gradient(lat: ArrayLike, alt: ArrayLike = 0.0) -> NDArray:
    """Latitude derivative ``dg/dlat`` of :func:`gravity` [m/s^2 per rad], analytically.

    Parameters
    ----------
    lat : array_like
        Geodetic latitude [rad].
    alt : array_like, optional
        Altitude above the ellipsoid [m].
    """
    lat = np.asarray(lat, float)
    return gravity_dlat_sinlat(np.sin(lat), np.cos(lat), np.asarray(alt, float))


def gravity_n(lat: ArrayLike, alt: ArrayLike = 0.0) -> NDArray:
    """Normal gravity vector in ``n`` (ENU) [m/s^2], shape (..., 3): ``[0, 0, -g]``."""
    g = gravity(lat, alt)
    z = np.zeros_like(g)
    return np.stack([z, z, -g], axis=-1)


def rate_n(lat: ArrayLike) -> NDArray:
    """Earth rate ``omega_ie_n`` [rad/s] in ENU: ``RATE * [0, cos lat, sin lat]``."""
    lat = np.asarray(lat, float)
    north, up = earth_rate_sinlat(np.sin(lat), np.cos(lat))
    return np.stack([np.zeros_like(lat), north, up], axis=-1)


def transport_rate_n(lat: ArrayLike, alt: ArrayLike, V_n: ArrayLike) -> NDArray:
    """Transport rate ``omega_en_n`` [rad/s] of the north-pointing ENU frame.

    ``[-vN / (M + h), vE / (N + h), vE tan(lat) / (N + h)]`` for ``lat`` [rad], ``alt`` [m]
    and ``V_n`` (..., 3) [m/s], ENU. It is singular at the poles, where a north-pointing
    frame does not exist.
    """
    lat = np.asarray(lat, float)
    V_n = np.asarray(V_n, float)
    sl = np.sin(lat)
    rm, rn = radii_sinlat(sl, np.asarray(alt, float))
    return np.stack(transport_rate_sinlat(sl, np.cos(lat), rm, rn, V_n[..., 0], V_n[..., 1]),
                    axis=-1)


def schuler_period(lat: ArrayLike = 0.0, alt: ArrayLike = 0.0) -> NDArray:
    """Schuler period ``2 pi sqrt(R / g)`` [s], with R the geometric mean radius ``sqrt(M N)``."""
    rm, rn = principal_radii(lat, alt)
    return 2.0 * np.pi * np.sqrt(np.sqrt(rm * rn) / gravity(lat, alt))


def foucault_period(lat: ArrayLike) -> NDArray:
    """Foucault period ``2 pi / (RATE |sin lat|)`` [s] (infinite at the equator)."""
    s = np.abs(np.sin(np.asarray(lat, float)))
    with np.errstate(divide="ignore"):
        return 2.0 * np.pi / (RATE * s)

"""WGS-84 scalar kernels: the radii, normal gravity, Earth and transport rates of
:mod:`insdesign.core.earth`, compiled to be inlined in the loops, and :func:`nav_terms`
built from them.

:mod:`insdesign.core.earth` is the one home of the formulas, written in plain arithmetic
that works on floats and arrays alike; this module compiles the same functions with
``jit(inline=True)`` (:func:`insdesign.kernels.policy.jit`) so that the loops of
:mod:`insdesign.kernels.strapdown`, :mod:`insdesign.kernels.imu` and
:mod:`insdesign.kernels.trajectory` inline them.
"""

from __future__ import annotations

from insdesign.core import earth
from insdesign.kernels.policy import jit

__all__ = ["radii", "gravity", "earth_rate", "transport_rate", "nav_terms"]

#: ``(M + h, N + h)`` [m] from ``sin lat`` and altitude: :func:`insdesign.core.earth.radii_sinlat`.
radii = jit(earth.radii_sinlat, inline=True)
#: Normal gravity [m/s^2]: :func:`insdesign.core.earth.gravity_sinlat`.
gravity = jit(earth.gravity_sinlat, inline=True)
#: ``(north, up)`` Earth rate [rad/s]: :func:`insdesign.core.earth.earth_rate_sinlat`.
earth_rate = jit(earth.earth_rate_sinlat, inline=True)
#: Transport rate ``omega_en_n`` [rad/s]: :func:`insdesign.core.earth.transport_rate_sinlat`.
transport_rate = jit(earth.transport_rate_sinlat, inline=True)


@jit(inline=True)
def nav_terms(sl, cl, alt, ve, vn, vu):
    """Earth rate, transport rate and ``G = g_n - (2 w_ie + w_en) x V`` in ENU (eq. 1).

    Returns ``(wie_y, wie_z, wen_x, wen_y, wen_z, G_x, G_y, G_z, M + h, N + h)``
    (``wie_x = 0``) from ``sin lat``, ``cos lat``, altitude [m] and velocity [m/s].
    """
    rm, rn = radii(sl, alt)
    wie_y, wie_z = earth_rate(sl, cl)
    wen_x, wen_y, wen_z = transport_rate(sl, cl, rm, rn, ve, vn)
    ax = wen_x
    ay = 2.0 * wie_y + wen_y
    az = 2.0 * wie_z + wen_z
    g = gravity(sl, alt)
    gx = -(ay * vu - az * vn)
    gy = -(az * ve - ax * vu)
    gz = -g - (ax * vn - ay * ve)
    return wie_y, wie_z, wen_x, wen_y, wen_z, gx, gy, gz, rm, rn

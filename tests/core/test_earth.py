"""WGS-84: gravity against the normal potential of the level ellipsoid, radii and rates
against published values and closed forms."""

import math

import numpy as np
import pytest

from insdesign.core import earth

# the four defining constants of WGS-84 (TR8350.2 table 3.1), written here so that the
# reference below does not use insdesign.core.earth
A, INV_F, GM, OMEGA = 6378137.0, 298.257223563, 3.986004418e14, 7.292115e-5
B = A * (1 - 1 / INV_F)
E = math.sqrt(A * A - B * B)              # linear eccentricity [m]
E2 = 1 - (B / A) ** 2


def _q(x):
    """Heiskanen-Moritz q = ((1 + 3/x^2) atan x - 3/x) / 2 of x = E/u, as its series
    (the closed form loses 6 digits to cancellation at x = 0.08)."""
    return 0.5 * sum((-1) ** m * x ** (2 * m + 1) * (1 / (2 * m + 1) - 3 / (2 * m + 3))
                     for m in range(1, 20))


def _normal_potential(x, z):
    """Normal gravity potential U [m^2/s^2] of the WGS-84 level ellipsoid (gravitation
    plus centrifugal) at a point of the meridian plane, from its closed form in ellipsoidal
    coordinates (u, beta) (Heiskanen & Moritz 1967, eqs. 2-62, 2-126)."""
    d = x * x + z * z - E * E
    u2 = 0.5 * d * (1 + math.sqrt(1 + 4 * E * E * z * z / (d * d)))
    u = math.sqrt(u2)
    sb2 = z * z / u2
    return (GM / E * math.atan(E / u)
            + 0.5 * OMEGA ** 2 * A * A * _q(E / u) / _q(E / B) * (sb2 - 1 / 3)
            + 0.5 * OMEGA ** 2 * (u2 + E * E) * (1 - sb2))


def _normal_gravity(lat, h, step=20.0):
    """|grad U| [m/s^2] at geodetic latitude ``lat`` [rad] and height ``h`` [m] along the
    normal, by central differences of U (about 1e-10 relative)."""
    N = A / math.sqrt(1 - E2 * math.sin(lat) ** 2)
    x, z = (N + h) * math.cos(lat), (N * (1 - E2) + h) * math.sin(lat)
    gx = (_normal_potential(x + step, z) - _normal_potential(x - step, z)) / (2 * step)
    gz = (_normal_potential(x, z + step) - _normal_potential(x, z - step)) / (2 * step)
    return math.hypot(gx, gz)


def test_equator_and_pole_gravity_from_the_defining_constants():
    """g_e and g_p of earth (10 published digits) against their closed forms in a, f, GM
    and omega (Heiskanen & Moritz 1967, eqs. 2-141, 2-142)."""
    ep = E / B
    m = OMEGA ** 2 * A * A * B / GM
    q0p = 3 * (1 + 1 / ep ** 2) * (1 - math.atan(ep) / ep) - 1
    ge = GM / (A * B) * (1 - m - m / 6 * ep * q0p / _q(ep))
    gp = GM / (A * A) * (1 + m / 3 * ep * q0p / _q(ep))
    assert earth.GE == pytest.approx(ge, rel=1e-11)
    assert earth.GP == pytest.approx(gp, rel=1e-11)
    assert earth.gravity(0.0) == pytest.approx(ge, rel=1e-11)
    assert earth.gravity(np.pi / 2) == pytest.approx(gp, rel=1e-11)


@pytest.mark.parametrize("lat_deg", [0.0, 15.0, 30.0, 45.0, 55.0, 60.0, 75.0, 90.0])
def test_somigliana_equals_the_gradient_of_the_normal_potential(lat_deg):
    """On the ellipsoid, Somigliana's closed form is the exact normal gravity: it agrees
    with |grad U| of the level ellipsoid (measured: 7e-11 relative, the differencing)."""
    lat = math.radians(lat_deg)
    assert float(earth.gravity(lat)) == pytest.approx(_normal_gravity(lat, 0.0), rel=1e-9)


@pytest.mark.parametrize("h, tol", [(1000.0, 3e-8), (10000.0, 2e-7)])
def test_altitude_series_against_the_normal_potential(h, tol):
    """The second-order altitude series (TR8350.2 4-3) against |grad U| at height h:
    it truncates terms of order f h/a (measured: 1e-8 at 1 km, 7e-8 at 10 km)."""
    for lat_deg in (0.0, 30.0, 55.0, 90.0):
        lat = math.radians(lat_deg)
        assert float(earth.gravity(lat, h)) == pytest.approx(_normal_gravity(lat, h), rel=tol)


@pytest.mark.parametrize("lat_deg", [0.0, 30.0, 55.0, 90.0])
def test_gravity_gradient(lat_deg):
    """dg/dh: the exact derivative of earth.gravity (a quadratic in h), and near the
    free-air gradient of the normal field, which at the surface is Bruns'
    -g (1/M + 1/N) - 2 omega^2 (the series of earth.gravity keeps terms to first order
    in f: measured 3.5e-5 relative at the equator, 1e-6 at the pole)."""
    lat = math.radians(lat_deg)
    for h in (0.0, 8000.0):
        diff = (earth.gravity(lat, h + 100.0) - earth.gravity(lat, h - 100.0)) / 200.0
        assert float(earth.gravity_gradient(lat, h)) == pytest.approx(float(diff), rel=1e-9)
    rm, rn = earth.principal_radii(lat)
    bruns = -float(earth.gravity(lat)) * (1 / rm + 1 / rn) - 2 * OMEGA ** 2
    exact = (_normal_gravity(lat, 500.0) - _normal_gravity(lat, -500.0)) / 1000.0
    assert bruns == pytest.approx(exact, rel=3e-6)
    assert float(earth.gravity_gradient(lat, 0.0)) == pytest.approx(bruns, rel=5e-5)
    # vectorised, and about 3.086e-6 1/s^2 (the free-air gradient)
    g = earth.gravity_gradient(np.radians([0.0, 45.0, 90.0]), [0.0, 0.0, 0.0])
    assert g.shape == (3,) and np.all(np.abs(g + 3.086e-6) < 0.01 * 3.086e-6)


@pytest.mark.parametrize("lat_deg", [-70.0, 0.0, 30.0, 55.0, 89.0])
def test_gravity_latitude_gradient(lat_deg):
    """dg/dlat, analytic, against a five-point difference of earth.gravity (truncation
    below 1e-12 relative at a 1e-3 rad step), at the surface and at 10 km."""
    lat, d = math.radians(lat_deg), 1e-3
    for h in (0.0, 10000.0):
        g = [float(earth.gravity(lat + k * d, h)) for k in (-2, -1, 1, 2)]
        diff = (g[0] - 8 * g[1] + 8 * g[2] - g[3]) / (12 * d)
        # (rounding of the difference: about 1e-12 m/s^2/rad)
        assert float(earth.gravity_lat_gradient(lat, h)) == pytest.approx(diff, rel=1e-8,
                                                                          abs=1e-11)


def test_radii_published_values():
    rm, rn = earth.principal_radii(0.0)
    assert rm == pytest.approx(6335439.327, abs=1e-3)   # a (1 - e^2)
    assert rn == pytest.approx(6378137.0, abs=1e-6)     # a
    rm, rn = earth.principal_radii(np.pi / 2)
    assert rm == pytest.approx(6399593.626, abs=1e-3)   # a^2 / b, polar radius of curvature
    assert rn == pytest.approx(6399593.626, abs=1e-3)
    rm, rn = earth.principal_radii(np.radians(45), 100.0)
    assert rm == pytest.approx(6367381.816 + 100, abs=1e-2)
    assert rn == pytest.approx(6388838.290 + 100, abs=1e-2)


def test_radii_latitude_gradient():
    """dM/dlat, dN/dlat against a five-point difference of the radii (truncation below
    1e-9 relative at a 1e-3 rad step); zero at the equator and the pole."""
    d = 1e-3
    for lat in np.radians([-40.0, 10.0, 45.0, 80.0]):
        r = [earth.principal_radii(lat + k * d) for k in (-2, -1, 1, 2)]
        for i in range(2):
            diff = (r[0][i] - 8 * r[1][i] + 8 * r[2][i] - r[3][i]) / (12 * d)
            assert earth.radii_lat_gradient(lat)[i] == pytest.approx(diff, rel=1e-7)
    np.testing.assert_allclose(earth.radii_lat_gradient(np.array([0.0, np.pi / 2])),
                               0.0, atol=1e-8)


def test_rates():
    lat = np.radians(55)
    w = earth.rate_n(lat)
    assert np.linalg.norm(w) == pytest.approx(7.292115e-5)
    assert w[0] == 0.0 and w[2] > 0
    rm, rn = earth.principal_radii(lat, 0.0)
    rho = earth.transport_rate_n(lat, 0.0, [100.0, 200.0, 0.0])
    np.testing.assert_allclose(rho, [-200 / rm, 100 / rn, 100 * np.tan(lat) / rn])


def test_schuler_period():
    assert earth.schuler_period(0.0) / 60 == pytest.approx(84.4, abs=0.2)

"""Accuracy of the mechanisation (1)-(4): error-free closure, closed forms, linear model."""

import math

import numpy as np
import pytest

from insdesign.analyses.simulation import simulate
from insdesign.api import load_design
from insdesign.core import earth
from insdesign.core.errors import ArgumentError
from insdesign.core.units import DEG_PER_H, UG
from insdesign.models import error_model as em
from insdesign.models.error_model.pinson import BARO_DAMPING, BARO_NATURAL_FREQUENCY
from insdesign.models.imu.errors import ImuErrors
from insdesign.models.rotation import law_from_design
from insdesign.models.strapdown import mechanize

B = 0.01 * DEG_PER_H  # 0.01 deg/h [rad/s]


def stationary(law="none", lat="55 deg", extra=()):
    return load_design().with_overrides(
        ['mission.profile="stationary"', f'mission.latitude="{lat}"', 'mission.altitude="0 m"',
         'mission.heading="0 deg"', f'rotation.law="{law}"', *extra])


# ---------------------------------------------------------------- error-free closure

def test_error_free_stationary_3h_100Hz_rotating():
    """Error-free IMU, 55 deg, 3 h, 100 Hz, block turning by the sinusoidal law: closes to
    round-off."""
    d = stationary("sinusoidal")
    r = simulate(d, errors="none")
    assert r.info["steps"] == 1_080_000 and r.t[-1] == pytest.approx(3 * 3600)
    assert r.max_horizontal_error < 1e-6                 # measured: 0 m (earlier 3e-7 m)
    assert np.abs(r.velocity_error_n).max() < 2e-9       # measured: 4.2e-10 m/s
    assert np.abs(r.attitude_error_n).max() < 3e-12      # measured: 6.0e-13 rad
    assert np.abs(r.alpha).max() < 1e-28                 # measured: 7.9e-30 rad (round-off)
    assert r.seed is None


def test_error_free_default_flight_3h_100Hz():
    """The default 3-h flight with turns, a climb and a speed change, error-free: < 0.5 mm."""
    r = simulate(load_design(), errors="none")
    assert r.info["steps"] == 1_080_000
    assert r.max_horizontal_error < 5e-4                 # measured: 1.27e-4 m
    assert np.abs(r.velocity_error_n).max() < 5e-7       # measured: 1.3e-7 m/s
    assert np.abs(r.attitude_error_n).max() < 1e-10      # measured: 2.0e-11 rad
    assert np.abs(r.heading_error).max() < 1e-10         # measured: 1.9e-11 rad


# ---------------------------------------------------------------- closed forms

def test_accelerometer_bias_schuler_closed_form():
    """East accelerometer bias at the equator, no rotation: dE = b (1 - cos w_s t) / w_s^2."""
    b = 10 * UG
    d = stationary("none", lat="0 deg", extra=['analysis.output_step="60 s"',
                                                'mission.duration="2 h"', 'imu.rate="20 Hz"'])
    r = simulate(d, errors=ImuErrors.constant(accel_bias_s=(b, 0, 0)))
    rm, rn = earth.principal_radii(0.0, 0.0)
    ws2 = float(earth.gravity(0.0, 0.0)) / float(rn)
    expect = b / ws2 * (1 - np.cos(math.sqrt(ws2) * r.t))
    scale = 2 * b / ws2                                   # 127 m
    assert np.abs(r.position_error_n[:, 0] - expect).max() < 0.015 * scale  # measured 4.8e-3
    assert np.abs(r.position_error_n[:, 1]).max() < 3e-9 * scale            # measured 5.6e-10


#: The peer value: the same case (0.01 deg/h on the north gyro, stationary at 55 deg N, 3 h
#: at 20 Hz, no rotation, altitude held) flown in pyins, the Python strapdown library
#: (https://github.com/nmayorov/pyins, commit 8377ede, version 1.0.1), by the script
#: ``tests/_peer_pyins.py`` (``PYTHONPATH=<pyins checkout> python tests/_peer_pyins.py``
#: prints "E 2972.25 m  N -916.41 m  horizontal 3110.32 m"). pyins is not a dependency
#: and is not run here: these are its printed figures [m], east and north.
PYINS_NORTH_GYRO_3H_EN = (2972.25, -916.41)


def test_north_gyro_bias_against_pyins():
    """0.01 deg/h on the north gyro, 55 deg, 3 h, no rotation: the east and north error
    against pyins' (:data:`PYINS_NORTH_GYRO_3H_EN`), each to 0.05 %."""
    d = stationary("none", extra=['imu.rate="20 Hz"'])
    r = simulate(d, errors=ImuErrors.constant(gyro_bias_s=(0, B, 0)))
    east, north = r.position_error_n[-1, :2]
    pe, pn = PYINS_NORTH_GYRO_3H_EN
    # measured (insdesign 2972.61 / -916.74 m): east 1.2e-4, north 3.6e-4 relative
    assert east == pytest.approx(pe, rel=5e-4)
    assert north == pytest.approx(pn, rel=5e-4)
    # measured: 0.48 m apart, 1.6e-4 of the 3110.3 m; horizontal 1.4e-4 relative
    assert math.hypot(east - pe, north - pn) < 5e-4 * math.hypot(pe, pn)
    assert r.final_horizontal_error == pytest.approx(math.hypot(pe, pn), rel=5e-4)


# ---------------------------------------------------------------- the linear model

@pytest.mark.parametrize("axis", [0, 1], ids=["east-gyro", "north-gyro"])
def test_horizontal_gyro_bias_no_rotation_matches_linear_model(axis):
    """0.01 deg/h horizontal gyro bias, 55 deg, 3 h, 100 Hz, no rotation: within 0.03 %."""
    d = stationary("none")
    bias = np.eye(3)[axis] * B
    r = simulate(d, errors=ImuErrors.constant(gyro_bias_s=bias))
    lin = em.constant_error_response(r.t, law_from_design(d), lat=d.mission.latitude,
                                     alt=0.0, gyro_bias_s=bias)
    e_nl, e_lin = r.final_horizontal_error, float(np.hypot(*lin.position_error_n[-1, :2]))
    assert e_nl == pytest.approx(e_lin, rel=3e-4)         # measured: 3.6e-5 east, 9.4e-5 north
    assert e_lin > 2500                                   # km-level error without rotation
    # the whole curve, not just the end; measured 2.7e-4 (east gyro), 3.0e-4 (north) of e_lin
    assert np.abs(r.position_error_n - lin.position_error_n)[:, :2].max() < 1e-3 * e_lin


@pytest.mark.parametrize("axis", [0, 1], ids=["east-gyro", "north-gyro"])
def test_sinusoidal_law_cancels_horizontal_gyro_bias(axis):
    """Same bias, block turning at 137.79 deg / 120 s: a small fraction, as the linear model."""
    bias = np.eye(3)[axis] * B
    d0, d = stationary("none", extra=['imu.rate="50 Hz"']), stationary(
        "sinusoidal", extra=['imu.rate="50 Hz"'])
    r0 = simulate(d0, errors=ImuErrors.constant(gyro_bias_s=bias))
    r = simulate(d, errors=ImuErrors.constant(gyro_bias_s=bias))
    assert r.max_horizontal_error < 0.01 * r0.final_horizontal_error   # measured 0.46, 0.45 %
    lin = em.constant_error_response(r.t, law_from_design(d), lat=d.mission.latitude,
                                     alt=0.0, gyro_bias_s=bias)
    scale = np.abs(lin.position_error_n[:, :2]).max()
    # measured 1.5e-6 (east gyro), 1.4e-6 (north gyro) of the linear model's peak
    assert np.abs(r.position_error_n - lin.position_error_n)[:, :2].max() < 5e-6 * scale


# ---------------------------------------------------------------- vertical channel

def test_vertical_channel_modes():
    extra = ['imu.rate="10 Hz"', 'mission.duration="1 h"']
    err = ImuErrors.constant(accel_bias_s=(0, 0, 100 * UG))
    free = simulate(stationary("none", extra=extra + ['analysis.vertical_channel="free"']),
                    errors=err)
    baro = simulate(stationary("none", extra=extra), errors=err)
    none = simulate(stationary("none", extra=extra + ['analysis.vertical_channel="none"']),
                    errors=err)
    # free: the unstable channel dU'' = k^2 dU + b, k^2 = -dg/dh (1 / k = 569 s):
    # dU = b / k^2 (cosh k t - 1), 88.2 km after 1 h; measured 87.3 km, 1.0 % below (the
    # gravity's fall-off is not linear over 87 km)
    lat = float(stationary("none").mission.latitude)
    k2 = -(float(earth.gravity(lat, 1.0)) - float(earth.gravity(lat, -1.0))) / 2.0
    closed = 100 * UG / k2 * (math.cosh(math.sqrt(k2) * free.t[-1]) - 1.0)
    assert free.position_error_n[-1, 2] == pytest.approx(closed, rel=0.03)
    # baro-damped: the second-order loop settles at b / w_v^2 = 9.8 m
    assert baro.position_error_n[-1, 2] == pytest.approx(
        100 * UG / BARO_NATURAL_FREQUENCY ** 2, rel=3e-3)             # measured 6.8e-4
    assert np.all(none.position_error_n[:, 2] == 0) and np.all(none.velocity_error_n[:, 2] == 0)


def test_baro_loop_step_response_closed_form():
    """The nonlinear baro-damped channel with an up-accelerometer bias b is the loop
    dU'' + 2 zeta w dU' + w^2 dU = b (the gains of error_model.pinson cancel the gravity
    feedback): dU = b / w^2 [1 - exp(-zeta w t) (cos(w_d t) + zeta / sqrt(1 - zeta^2)
    sin(w_d t))], w_d = w sqrt(1 - zeta^2)."""
    b = 100 * UG
    d = stationary("none", extra=['imu.rate="10 Hz"', 'mission.duration="30 min"',
                                  'analysis.output_step="10 s"'])
    r = simulate(d, errors=ImuErrors.constant(accel_bias_s=(0, 0, b)))
    w, z = BARO_NATURAL_FREQUENCY, BARO_DAMPING
    wd = w * math.sqrt(1 - z * z)
    t = r.t
    expect = b / w ** 2 * (1 - np.exp(-z * w * t) * (np.cos(wd * t)
                                                      + z / math.sqrt(1 - z * z) * np.sin(wd * t)))
    # measured 8e-4 of the settled value b / w^2 = 9.8 m
    assert np.abs(r.position_error_n[:, 2] - expect).max() < 2e-3 * b / w ** 2


def test_compiled_navigation_terms_are_eq_1():
    """The compiled scalar terms of the mechanisation and the synthesis
    (kernels.earth.nav_terms, kernels.quaternion.q_rotate, qmul) against eq. (1) written
    with earth's and frames' array API: G = g_n - (2 omega_ie_n + omega_en_n) x V_n, C(q) v and the Hamilton product."""
    from insdesign.core import frames
    from insdesign.kernels.earth import nav_terms
    from insdesign.kernels.quaternion import q_rotate, q_rotate_t, qmul
    rng = np.random.default_rng(4)
    for lat, alt in ((0.3, 0.0), (-1.1, 9000.0), (1.5, 300.0)):
        V = rng.normal(size=3) * 150.0
        w_ie, w_en = earth.rate_n(lat), earth.transport_rate_n(lat, alt, V)
        G = earth.gravity_n(lat, alt) - np.cross(2 * w_ie + w_en, V)
        out = nav_terms(math.sin(lat), math.cos(lat), alt, *V)
        np.testing.assert_allclose(out[:2], w_ie[1:], rtol=1e-15)
        np.testing.assert_allclose(out[2:5], w_en, rtol=1e-14, atol=1e-22)
        np.testing.assert_allclose(out[5:8], G, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(out[8:], earth.principal_radii(lat, alt), rtol=1e-15)
    q = frames.quat_normalize(rng.normal(size=4))
    p = frames.quat_normalize(rng.normal(size=4))
    v = rng.normal(size=3)
    C = frames.quat_to_dcm(q)
    np.testing.assert_allclose(q_rotate(*q, *v), C @ v, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(q_rotate_t(*q, *v), C.T @ v, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(frames.quat_to_dcm(qmul(*q, *p)), C @ frames.quat_to_dcm(p),
                               atol=1e-14)


# ---------------------------------------------------------------- bad input

def test_mechanize_rejects_bad_input():
    z = np.zeros((10, 3))
    q, V, C = np.array([1.0, 0, 0, 0]), np.zeros(3), np.eye(3)
    with pytest.raises(ArgumentError, match="vertical must be one of"):
        mechanize(z, z, 0.01, q, V, C, 0.0, vertical="baro")
    with pytest.raises(ArgumentError, match=r"shape \(N, 3\)"):
        mechanize(z, np.zeros((9, 3)), 0.01, q, V, C, 0.0, vertical="free")
    with pytest.raises(ArgumentError, match="alt_ref with N\\+1 = 11"):
        mechanize(z, z, 0.01, q, V, C, 0.0, vertical="baro-damped")
    with pytest.raises(ArgumentError, match="vu_ref"):
        mechanize(z, z, 0.01, q, V, C, 0.0, vertical="none", alt_ref=np.zeros(11))

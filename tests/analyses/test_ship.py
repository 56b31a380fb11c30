"""The ship profile: sea-state motion, exact truth, closure of an error-free IMU, and the
linear error model against the nonlinear SINS on a biased case (issue 12)."""

import math

import numpy as np
import pytest

from insdesign.analyses.simulation import mission_trajectory, simulate
from insdesign.api import load_design
from insdesign.core import earth
from insdesign.core.errors import DesignError
from insdesign.core.frames import dcm_from_euler
from insdesign.core.units import DEG_PER_H, UG
from insdesign.design import builtin_designs
from insdesign.models import error_model as em
from insdesign.models.imu.errors import ImuErrors
from insdesign.models.rotation import law_from_design
from insdesign.models.sea import SEA_STATES, SeaMotion
from insdesign.models.trajectory import ShipTrajectory, build_trajectory

LEGS = ('mission.segments=[{kind="straight", duration="20 min"}, '
        '{kind="turn", duration="4 min", heading_change="45 deg"}, '
        '{kind="speed", duration="10 min", speed_change="-2 m/s"}]')


@pytest.fixture(scope="module")
def ship():
    d = load_design("ship", ['mission.duration="2 h"', LEGS])
    return d, build_trajectory(d)


def test_the_built_in_ship_example():
    """Navigation-grade RLG, dual-axis indexing, 72 h or more, sea motion; by name."""
    assert "ship" in builtin_designs()
    d = load_design("ship")
    assert d.source == "<built-in ship>" and d.mission.profile == "ship"
    assert d.mission.duration >= 72 * 3600.0
    assert d.values["imu.grade"] == "navigation-rlg"
    law = law_from_design(d)
    assert law.name == "indexing" and set(law.axes) == {"z", "x"}
    tr = build_trajectory(d)
    assert isinstance(tr, ShipTrajectory) and tr.motion.moves and not tr.stationary
    assert tr.motion.sea_state == 5
    # the design round-trips through its normalised TOML
    import tomllib

    from insdesign.design.document import _build
    again = _build(tomllib.loads(d.to_toml()), "again", [])
    assert again.digest() == d.digest()


def test_named_sea_state_follows_its_tables():
    """Sea state 5: heave Hs/2 with Hs the middle of WMO's 2.5-4 m band, the NATO modal
    period 9.7 s, tilt = wave slope k Hs / 2 split by the 45-deg sea; given keys win."""
    m = SeaMotion.from_sea_state(5)
    hs, tp = 3.25, 9.7
    assert SEA_STATES[5][1:] == (hs, tp)
    assert m.heave_amplitude == pytest.approx(hs / 2) and m.heave_period == tp
    k = (2 * math.pi / tp) ** 2 / earth.G0            # deep-water wave number
    assert m.pitch_amplitude == pytest.approx(k * hs / 2 / math.sqrt(2), rel=1e-12)
    assert m.roll_amplitude == pytest.approx(m.pitch_amplitude, rel=1e-12)
    assert m.yaw_amplitude == 0
    assert math.degrees(m.pitch_amplitude) == pytest.approx(2.816, abs=1e-3)
    m2 = SeaMotion.from_sea_state(5, roll_amplitude=0.1, roll_period=12.0)
    assert (m2.roll_amplitude, m2.roll_period, m2.pitch_period) == (0.1, 12.0, tp)
    assert not SeaMotion.from_sea_state(0).moves and not SeaMotion.from_sea_state(1).moves
    for code in range(2, 10):     # heights grow with the code
        assert SEA_STATES[code][1] > SEA_STATES[code - 1][1]
    with pytest.raises(DesignError, match="mission.sea.state"):
        SeaMotion.from_sea_state(10)


def test_sea_motion_is_analytic_and_seen_in_the_state(ship):
    d, tr = ship
    m = tr.motion
    assert m.roll_amplitude == pytest.approx(math.radians(5.0))     # the design's key
    t = np.linspace(0.0, 600.0, 2001)
    s = tr.sample(t)
    np.testing.assert_allclose(s.roll, m.roll_amplitude * np.cos(2 * np.pi * t / 10.0),
                               rtol=0, atol=1e-14)
    np.testing.assert_allclose(s.alt - d.mission.altitude,
                               m.heave_amplitude * np.sin(2 * np.pi * t / 9.7), atol=1e-12)
    # during the first straight leg the course is the start heading; the hull yaws about it
    yaw = m.yaw_amplitude * np.sin(2 * np.pi * t / 20.0)
    np.testing.assert_allclose(np.unwrap(s.heading), d.mission.heading + yaw, atol=1e-12)
    assert np.abs(np.hypot(s.V_n[:, 0], s.V_n[:, 1]) - d.mission.speed).max() < 1e-12


@pytest.mark.parametrize("t0", [300.0, 1205.0, 1500.0, 1900.0],
                         ids=["straight", "turn-entry", "turn", "slow-down"])
def test_ship_truth_is_consistent(ship, t0):
    """The analytic rates against central differences of the state itself (an
    independent path): velocity from the position, omega_nb_b from C_nb, and the specific
    force from dV_n/dt, the Coriolis term and gravity (eq. 1)."""
    _, tr = ship
    dt = 1e-3
    t = t0 + np.array([-dt, 0.0, dt])
    s = tr.sample(t)
    rm, rn = earth.principal_radii(s.lat[1], s.alt[1])
    v_num = np.array([(s.lon[2] - s.lon[0]) / (2 * dt) * rn * math.cos(s.lat[1]),
                      (s.lat[2] - s.lat[0]) / (2 * dt) * rm, (s.alt[2] - s.alt[0]) / (2 * dt)])
    np.testing.assert_allclose(v_num, s.V_n[1], rtol=0, atol=4e-6)   # measured 1.9e-6 m/s
    dC = (s.C_nb[2] - s.C_nb[0]) / (2 * dt)
    W = s.C_nb[1].T @ dC                                     # [omega_nb_b x]
    w_num = np.array([W[2, 1], W[0, 2], W[1, 0]])
    np.testing.assert_allclose(w_num, s.omega_nb_b[1], rtol=0, atol=1e-8)   # measured 2.2e-9
    dV = (s.V_n[2] - s.V_n[0]) / (2 * dt)
    w_ie, w_en = earth.rate_n(s.lat[1]), earth.transport_rate_n(s.lat[1], s.alt[1], s.V_n[1])
    f_num = dV + np.cross(2 * w_ie + w_en, s.V_n[1]) - earth.gravity_n(s.lat[1], s.alt[1])
    np.testing.assert_allclose(f_num, s.f_n[1], rtol=0, atol=2e-7)   # measured 4.7e-8 m/s^2
    np.testing.assert_allclose(s.f_b[1], s.C_nb[1].T @ s.f_n[1], atol=1e-12)
    np.testing.assert_allclose(s.C_nb[1], dcm_from_euler(s.heading[1], s.pitch[1], s.roll[1]),
                               atol=1e-15)
    # the IMU-rate sample agrees with the full one
    f = tr.sample(t, full=False)
    for name in ("lat", "lon", "alt", "V_n", "pitch", "roll"):
        np.testing.assert_array_equal(getattr(f, name), getattr(s, name))


def test_turntable_loads_see_the_ship_motion(ship):
    """The body rates the turntable loads are computed from include the hull's roll: the
    rate about the body's forward axis (y, roll) reaches the roll-rate amplitude A w."""
    _, tr = ship
    s = tr.sample(np.linspace(0.0, 60.0, 6001))
    m = tr.motion
    w_roll = m.roll_amplitude * 2 * math.pi / m.roll_period
    # measured 3.0e-3 above A w (the yaw and pitch rates add to it); roll is about body y
    assert np.abs(s.omega_nb_b).max() == pytest.approx(w_roll, rel=0.01)
    assert np.abs(s.omega_nb_b[:, 1]).max() == pytest.approx(w_roll, rel=0.01)


def test_error_free_imu_closes_after_24_h():
    """An error-free IMU on the ship (legs, sea state 5, the hull's roll and yaw, dual-axis
    indexing, 100 Hz) closes: horizontal position error under 2 cm after 24 h (measured
    4.8 mm)."""
    d = load_design("ship", ['mission.duration="24 h"', LEGS])
    r = simulate(d, errors="none")
    assert r.info["steps"] == 24 * 3600 * 100
    assert r.final_horizontal_error < 0.02                    # measured 4.77e-3 m
    assert r.max_horizontal_error < 0.02                      # measured 4.77e-3 m
    assert np.abs(r.attitude_error_n).max() < 4e-11           # measured 8.9e-12 rad


#: The largest difference, nonlinear SINS against the linear model, in position, velocity
#: and attitude, as a fraction of the linear model's peak, measured on the 6-h biased ship:
#: indexing 2.11e-5 7.18e-6 3.28e-6, no rotation 8.73e-5 1.58e-4 3.99e-4. Held at 3 times.
SHIP_LINEAR_TOLERANCE = {"indexing": (6.3e-5, 2.2e-5, 1.0e-5), "none": (2.6e-4, 4.7e-4, 1.2e-3)}


@pytest.mark.parametrize("law", ["indexing", "none"])
def test_linear_model_agrees_with_the_nonlinear_sins_on_a_biased_ship(law):
    """Constant gyro and accelerometer biases on the ship (sea motion, a course change and
    a slow-down), 6 h: the linear model (5)-(7) along the ship's F(t) agrees with the
    nonlinear SINS within 3 times the measured difference (:data:`SHIP_LINEAR_TOLERANCE`:
    3e-6 to 4e-4 of the error scale) in position, velocity and attitude."""
    over = ['mission.duration="6 h"', LEGS] + (['rotation.law="none"'] if law == "none" else [])
    d = load_design("ship", over)
    kw = dict(gyro_bias_s=(0.003 * DEG_PER_H, -0.002 * DEG_PER_H, 0.001 * DEG_PER_H),
              accel_bias_s=(25 * UG, -20 * UG, 10 * UG))
    r = simulate(d, errors=ImuErrors.constant(**kw))
    tl = np.arange(0.0, r.t[-1] + 0.5, 1.0)        # the 1-s grid resolves the sea motion
    lin = em.constant_error_response(tl, law_from_design(d),
                                     trajectory=mission_trajectory(d), **kw)
    idx = np.rint(r.t).astype(int)
    for nl, li, tol in zip((r.position_error_n, r.velocity_error_n, r.attitude_error_n),
                           (lin.position_error_n[idx], lin.velocity_error_n[idx],
                            lin.attitude_error_n[idx]), SHIP_LINEAR_TOLERANCE[law]):
        scale = np.abs(li).max()
        assert scale > 0
        assert np.abs(nl - li).max() < tol * scale


#: every random term of the IMU switched off and a perfect alignment, leaving the turn-on
#: biases (as tests/test_covariance.py's BIAS_ONLY)
BIAS_ONLY = ["alignment.mode=perfect",
             "imu.gyro.bias_instability=0 deg/h", "imu.accel.bias_instability=0 ug",
             "imu.gyro.arw=0 deg/sqrt(h)", "imu.accel.vrw=0 m/s/sqrt(h)",
             "imu.gyro.scale_factor=0 ppm", "imu.accel.scale_factor=0 ppm",
             "imu.gyro.scale_factor_asymmetry=0 ppm", "imu.gyro.misalignment=0 arcsec",
             "imu.accel.misalignment=0 arcsec", "imu.angle_sensor.bias=0 arcsec",
             "imu.angle_sensor.noise=0 arcsec"]


def _bias_superposition(d, t_out):
    """The covariance of independent turn-on biases, computed apart from the covariance
    recursion (8): the root-sum-square of the six unit responses of the linear model
    along the design's own truth (the ship's sea motion included)."""
    from insdesign.models.imu.spec import ImuSpec
    spec = ImuSpec.from_design(d)
    law, traj = law_from_design(d), mission_trajectory(d)
    tl = np.arange(0.0, d.mission.duration + 0.5, 1.0)
    idx = np.rint(t_out).astype(int)
    var = 0.0
    for i, s in enumerate(np.r_[spec.accel.bias, spec.gyro.bias]):
        u = np.zeros(6)
        u[i] = s
        r = em.constant_error_response(tl, law, trajectory=traj, accel_bias_s=u[:3],
                                       gyro_bias_s=u[3:])
        var = var + r.states[idx] ** 2
    return np.sqrt(var)


def test_covariance_of_the_ship_runs_on_its_motion():
    """The covariance engine takes F(t) from the ship's truth: its sigmas of the turn-on
    biases equal the root-sum-square of the linear model's unit responses along the same
    truth (an independent path), on the sea and on a calm sea, whose final horizontal
    sigmas (10.434 and 10.443 m) differ by 1e8 times the tolerance."""
    from insdesign.analyses.covariance import covariance_analysis
    d = load_design("ship", ['mission.duration="1 h"', LEGS] + BIAS_ONLY)
    calm = d.with_overrides(['mission.sea.state=0', 'mission.sea.roll_amplitude="0 deg"',
                             'mission.sea.yaw_amplitude="0 deg"'])
    assert not build_trajectory(calm).motion.moves
    final = []
    for design in (d, calm):
        cov = covariance_analysis(design)
        assert cov.settings["trajectory"] == "ship"
        ref = _bias_superposition(design, cov.t)
        # measured 5.9e-13 (sea), 8.1e-13 (calm) relative, every state and time
        np.testing.assert_allclose(cov.sigma[1:], ref[1:], rtol=4e-12)
        hs = math.hypot(ref[-1, 0], ref[-1, 1])
        assert cov.final_horizontal_sigma == pytest.approx(hs, rel=4e-12)
        final.append(cov.final_horizontal_sigma)
    # the sea's own share, each side checked above: 8.6 mm of 10.44 m (measured 8.3e-4),
    # 1e8 times what the check above resolves
    assert abs(final[1] - final[0]) > 1e-4 * final[0]


@pytest.mark.parametrize("over, key", [
    (['mission.profile="flight"'], "mission.sea.roll_amplitude"),   # sea keys of a flight
    (['mission.segments=[{kind="climb", duration="60 s", altitude_change="10 m"}]'],
     "mission.segments[0]"),
    (['mission.sea.state=11'], "mission.sea.state"),
    (['mission.sea.roll_amplitude="50 deg"'], "mission.sea.roll_amplitude"),
    (['mission.sea.heave_period="0.5 s"'], "mission.sea.heave_period"),
    (['mission.sea.pitch_ampltude="1 deg"'], "mission.sea.pitch_ampltude"),
])
def test_bad_ship_designs_name_the_key(over, key):
    with pytest.raises(DesignError) as exc:
        load_design("ship", over)
    assert exc.value.key == key


def test_knots_are_a_speed():
    d = load_design("ship", ['mission.speed="10 kn"'])
    assert d.mission.speed == pytest.approx(10 * 1852 / 3600)

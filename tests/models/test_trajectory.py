"""Flight profiles: derivatives against finite differences, manoeuvre end states, bad input."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from insdesign.api import load_design
from insdesign.core import earth
from insdesign.core.errors import ArgumentError, DesignError
from insdesign.core.frames import dcm_from_euler, euler_from_dcm
from insdesign.models.trajectory import (
    RAMP_MAX,
    Segment,
    Trajectory,
    build_trajectory,
    stationary_trajectory,
)

DEG = math.pi / 180


@pytest.fixture(scope="module")
def flight():
    return build_trajectory(load_design())


def _segment_times(traj):
    out = []
    for s in traj.segments:
        r = min(s.duration / 4, RAMP_MAX)
        out += [s.start + 0.3 * r, s.start + r + 0.1, s.start + 0.5 * s.duration,
                s.end - 0.7 * r, s.end + 3.0]
    return np.array(out)


def test_default_flight_end_states(flight):
    d = load_design()
    st = flight.sample(np.array([0.0, flight.duration]))
    # turns: +90 -135 +60 deg; speed change -40 m/s; climb +1500 m
    assert flight.duration == pytest.approx(3 * 3600)
    # measured 1.1e-14 deg
    assert math.degrees(st.heading[-1] - st.heading[0]) % 360 == pytest.approx(15.0, abs=5e-14)
    assert np.linalg.norm(st.V_n[-1]) == pytest.approx(180.0, abs=1e-9)
    assert st.alt[-1] - st.alt[0] == pytest.approx(1500.0, abs=3e-9)           # 5.6e-10 m
    assert st.lat[0] == d.mission.latitude and st.lon[0] == d.mission.longitude
    assert np.allclose(st.pitch, 0) and np.allclose(st.roll, 0)


def test_rates_match_finite_differences(flight):
    t = _segment_times(flight)
    e = 1e-3
    a, b, c = flight.sample(t - e), flight.sample(t + e), flight.sample(t)
    # omega_nb_b from dC_nb/dt = C_nb [omega x]
    W = np.einsum("nji,njk->nik", c.C_nb, (b.C_nb - a.C_nb) / (2 * e))
    w = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)
    assert np.abs(w - c.omega_nb_b).max() < 1e-7  # O(e^2) of the central difference
    assert np.abs(c.omega_nb_b).max() > 0.03  # turns are in the sample
    # omega_ib_b = omega_nb_b + C_bn omega_in_n
    w_in = earth.rate_n(c.lat) + earth.transport_rate_n(c.lat, c.alt, c.V_n)
    assert np.allclose(c.omega_ib_b, c.omega_nb_b + np.einsum("nji,nj->ni", c.C_nb, w_in),
                       atol=1e-15)
    # specific force from the velocity derivative (eq. 1 solved for A a)
    dV = (b.V_n - a.V_n) / (2 * e)
    w_ie = earth.rate_n(c.lat)
    f_n = dV + np.cross(2 * w_ie + (w_in - w_ie), c.V_n) - earth.gravity_n(c.lat, c.alt)
    assert np.abs(f_n - c.f_n).max() < 1e-6
    assert np.allclose(np.einsum("nij,nj->ni", c.C_nb, c.f_b), c.f_n, atol=1e-12)
    # position derivative = velocity
    rm, rn = earth.principal_radii(c.lat, c.alt)
    # (cubic Hermite position interpolation: O(h^3) in its derivative)
    assert np.abs((b.lat - a.lat) / (2 * e) * rm - c.V_n[:, 1]).max() < 2e-5
    assert np.abs((b.lon - a.lon) / (2 * e) * rn * np.cos(c.lat) - c.V_n[:, 0]).max() < 1e-5
    assert np.abs((b.alt - a.alt) / (2 * e) - c.V_n[:, 2]).max() < 1e-6
    # C_nb and the Euler angles agree (eq. 4)
    assert np.allclose(c.C_nb, dcm_from_euler(c.heading, c.pitch, c.roll), atol=1e-14)
    hh, pp, rr = euler_from_dcm(c.C_nb)
    assert np.allclose(pp, c.pitch) and np.allclose(rr, c.roll)


def test_rate_and_specific_force_are_continuous(flight):
    """Raised-cosine blending: no jumps at manoeuvre boundaries."""
    edges = np.array([b for s in flight.segments for b in (s.start, s.end)])
    e = 1e-7
    a, b = flight.sample(edges - e), flight.sample(np.minimum(edges + e, flight.duration))
    # the differences across an edge shrink with the gap (finite angular acceleration
    # and jerk), i.e. no step: angular acceleration < 1 rad/s^2, jerk < 10 m/s^3
    assert np.abs(a.omega_ib_b - b.omega_ib_b).max() < 1.0 * 2 * e
    assert np.abs(a.f_b - b.f_b).max() < 10.0 * 2 * e


def test_coordinated_turn(flight):
    turn = flight.segments[0]
    assert turn.kind == "turn"
    tm = np.array([turn.start + 0.5 * turn.duration])
    st = flight.sample(tm)
    rate = -st.omega_nb_b[0, 2] / math.cos(st.roll[0])  # psi' for a level turn
    v = np.linalg.norm(st.V_n[0])
    assert st.roll[0] == pytest.approx(math.atan(v * rate / earth.G0), rel=1e-9)
    # no sideslip force beyond the gravity-model/Coriolis residual
    assert abs(st.f_b[0, 0]) < 0.05
    # the load factor of a coordinated turn: |f| = g / cos(bank)
    assert np.linalg.norm(st.f_b[0]) == pytest.approx(earth.gravity(st.lat[0], st.alt[0])
                                                      / math.cos(st.roll[0]), rel=5e-3)


def test_meridian_arc_matches_independent_quadrature():
    """Flying north at constant speed: arc length int M dlat = v t."""
    lat0 = 40 * DEG
    tr = Trajectory(lat0, 0.3, 0.0, 250.0, 0.0, 3600.0)
    st = tr.sample(np.array([3600.0]))
    arc, _ = quad(lambda p: earth.principal_radii(p, 0.0)[0], lat0, st.lat[0],
                  epsabs=1e-6, epsrel=1e-13)
    assert arc == pytest.approx(250.0 * 3600.0, abs=5e-8)                      # 1.4e-8 m
    assert st.lon[0] == pytest.approx(0.3, abs=1e-14)


def test_stationary():
    lat = 55 * DEG
    tr = stationary_trajectory(lat, 100.0, 600.0, heading=30 * DEG)
    st = tr.sample(np.linspace(0, 600, 7))
    assert np.all(st.V_n == 0) and np.allclose(st.lat, lat) and np.allclose(st.alt, 100.0)
    g = earth.gravity(lat, 100.0)
    assert np.allclose(st.f_n, [0, 0, g], atol=1e-15)
    w_b = np.einsum("nji,nj->ni", st.C_nb, earth.rate_n(st.lat))
    assert np.allclose(st.omega_ib_b, w_b, atol=1e-20)
    assert math.degrees(st.heading[0]) == pytest.approx(30.0)


@pytest.mark.parametrize("segments, key, words", [
    ([{"kind": "speed", "duration": 60.0, "speed_change": -300.0}], "mission.segments[0]",
     "speed"),
    ([{"kind": "turn", "duration": 10.0, "heading_change": math.pi}], "mission.segments[0]",
     "bank"),
    ([{"kind": "climb", "duration": 20.0, "altitude_change": 5000.0}], "mission.segments[0]",
     "vertical speed"),
], ids=["speed-below-minimum", "bank-too-steep", "climb-too-steep"])
def test_bad_manoeuvres(segments, key, words):
    d = load_design()
    d = d.with_overrides([])  # a copy
    d.mission.segments[:] = segments
    with pytest.raises(DesignError) as exc:
        build_trajectory(d)
    assert key in str(exc.value) and words in str(exc.value)


def test_error_names_the_offending_segment_after_straight_ones():
    """Issue 14: straight segments are dropped before the manoeuvres are checked; the
    message must still name the entry of mission.segments that cannot be flown."""
    d = load_design().with_overrides([])
    d.mission.segments[:] = [
        {"kind": "straight", "duration": 300.0},
        {"kind": "straight", "duration": 60.0},
        {"kind": "turn", "duration": 10.0, "heading_change": math.pi},   # bank > 75 deg
        {"kind": "straight", "duration": 60.0}]
    with pytest.raises(DesignError) as exc:
        build_trajectory(d)
    assert exc.value.key == "mission.segments[2]" and "bank" in str(exc.value)
    d.mission.segments[:] = [
        {"kind": "turn", "duration": 60.0, "heading_change": 0.5},
        {"kind": "straight", "duration": 60.0},
        {"kind": "climb", "duration": 20.0, "altitude_change": 5000.0}]
    with pytest.raises(DesignError) as exc:
        build_trajectory(d)
    assert exc.value.key == "mission.segments[2]" and "vertical speed" in str(exc.value)


def test_sample_outside_duration():
    tr = stationary_trajectory(0.5, 0.0, 100.0)
    with pytest.raises(ArgumentError, match=r"\[0, 100\] s"):
        tr.sample(np.array([101.0]))
    with pytest.raises(ArgumentError, match="1-D"):
        tr.sample(np.zeros((2, 2)))


def test_segment_beyond_mission_end():
    with pytest.raises(DesignError, match="after the mission's end"):
        Trajectory(0.5, 0, 0, 200.0, 0.0, 100.0, [Segment("turn", 80.0, 40.0, 0.5)])

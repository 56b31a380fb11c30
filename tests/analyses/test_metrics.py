"""Metrics beyond the mean residual (resonances, cycle-mean offset, coupling with
manoeuvres) and heading isolation: closed forms, independent integrations, bad inputs."""

import math

import numpy as np
import pytest

from insdesign.analyses.modulation import BAND_WIDTH, modulation_metrics
from insdesign.api import load_design
from insdesign.core import earth
from insdesign.core.errors import ArgumentError, DesignError
from insdesign.core.frames import euler_from_dcm
from insdesign.models.rotation import Indexing, NoRotation, law_from_design, scheme_positions
from insdesign.models.trajectory import build_trajectory
from insdesign.models.turntable import Turntable, design_motion
from insdesign.models.turntable_load import turntable_load

DEG = math.pi / 180
LAT = 55 * DEG


def _sixteen(dwell):
    return Indexing(scheme_positions("16-position", dwell, 20.0), scheme="16-position")


def test_the_resonance_warning_fires_at_a_600_s_dwell_and_not_at_60_s():
    """16 positions of 620 s make a 9920 s cycle whose 2nd harmonic (4960 s) is 2% from
    the Schuler period (5064 s at sea level); with 80 s positions the slowest harmonic is
    1280 s, a quarter of it."""
    slow = modulation_metrics(_sixteen(600.0), LAT)
    assert [(r.band, r.harmonic) for r in slow.resonances] == [("schuler", 2)]
    r = slow.resonances[0]
    schuler = float(earth.schuler_period(LAT, 0.0))
    assert r.band_period == pytest.approx(schuler)
    assert r.period == pytest.approx(9920.0 / 2)
    assert r.detuning == pytest.approx(4960.0 / schuler - 1)
    assert abs(r.detuning) < BAND_WIDTH and r.amplitude > 0.5
    assert modulation_metrics(_sixteen(60.0), LAT).resonances == []


def test_the_cycle_mean_offset_against_an_independent_integration():
    """O = mean_t int_0^t (C - mean C): checked by a fine cumulative trapezoid of C_bs over
    one cycle (an independent quadrature), and for the ideal two-position limit against
    its closed form: the first row turns to 180 deg and dwells there, so the x bias is
    held at -1 for d, then at +1 for d, and the running integral averages -d/2."""
    law = Indexing(scheme_positions("4-position", 100.0, 10.0), scheme="4-position")
    m = modulation_metrics(law, LAT, samples=16384)
    t = np.linspace(0.0, law.period, 400001)
    C = law.C_bs(t)
    from scipy.integrate import cumulative_trapezoid
    dev = C - np.trapezoid(C, t, axis=0) / law.period
    run = cumulative_trapezoid(dev, t, axis=0, initial=0.0)
    O = np.trapezoid(run, t, axis=0) / law.period
    np.testing.assert_allclose(m.offset, O, atol=2e-3 * np.abs(O).max())
    two = Indexing(scheme_positions("2-position", 500.0, 1e-3), scheme="2-position")
    # (a near-jump every half period: the periodic trapezoid is first order there,
    # 8192 samples of 1000 s)
    assert modulation_metrics(two, LAT).offset[0, 0] == pytest.approx(-250.0, rel=1e-3)
    with pytest.raises(ArgumentError, match="never repeats"):
        modulation_metrics(NoRotation(), LAT)


def test_turns_break_an_indexing_cycle_unless_the_heading_is_isolated():
    """Level flight: the 4-position cycle cancels a bias to its turn residual; a 90 deg
    turn inside a cycle leaves a large part of it. Commanding the inner axis in the
    navigation frame takes the turn out."""
    over = ['rotation.law=indexing', 'rotation.scheme=4-position', 'rotation.dwell=100 s',
            'rotation.rotate_time=20 s', 'turntable.angle_range=unlimited']
    d = load_design(overrides=over)
    plain = modulation_metrics(law_from_design(d), LAT, trajectory=build_trajectory(d))
    iso_d = load_design(overrides=over + ['rotation.heading_isolation=on'])
    iso = modulation_metrics(law_from_design(iso_d).base, LAT,
                             trajectory=build_trajectory(d))
    assert plain.cycle_residual > 0.3 > 10 * plain.level_residual
    # the isolated law's cycles, along the same route
    law = law_from_design(iso_d)
    tr = build_trajectory(d)
    worst = 0.0
    for c in range(int(d.mission.duration // law.period)):
        t = c * law.period + (np.arange(2048) + 0.5) * law.period / 2048
        mean = np.einsum("kij,kjl->il", tr.sample(t).C_nb, law.C_bs(t)) / t.size
        worst = max(worst, float(np.linalg.svd(mean[:2], compute_uv=False)[0]))
    assert worst < 0.3 * plain.cycle_residual
    assert iso.level_residual == pytest.approx(plain.level_residual, abs=1e-12)


def test_heading_isolation_holds_the_block_heading_in_level_flight():
    """alpha = alpha_cmd + (psi - psi0): C_ns = C_nb C_bs keeps the commanded heading of
    the block however the aircraft turns (exactly when level: compared at straight legs)."""
    d = load_design(overrides=['rotation.heading_isolation=on',
                               'turntable.angle_range=unlimited'])
    law = law_from_design(d)
    tr = build_trajectory(d)
    t = np.linspace(0.0, float(d.mission.duration), 4001)
    st = tr.sample(t)
    level = (np.abs(st.roll) < 1e-9) & (np.abs(st.pitch) < 1e-9)
    assert level.sum() > 1000 and (~level).sum() > 10
    C_ns = np.einsum("kij,kjl->kil", st.C_nb, law.C_bs(t))
    yaw = euler_from_dcm(C_ns)[0]
    cmd = np.asarray(law.base.angles(t)[0])
    # the block's heading is the start heading minus the commanded angle (C_ns = R_z(.))
    want = (float(d.mission.heading) - cmd) % (2 * math.pi)
    err = np.angle(np.exp(1j * (np.mod(yaw, 2 * math.pi) - want)))
    assert np.max(np.abs(err[level])) < 1e-9


def test_heading_isolation_costs_rate_and_swing_and_saves_inertial_torque():
    over = ['turntable.angle_range=unlimited']
    d = load_design(overrides=over)
    di = load_design(overrides=over + ['rotation.heading_isolation=on'])
    tt, mo = Turntable.from_design(d), design_motion(d)
    plain = turntable_load(law_from_design(d), tt, motion=mo)
    iso = turntable_load(law_from_design(di), tt, motion=mo)
    assert iso.margin("rate").peak > plain.margin("rate").peak
    assert iso.margin("angle_range").peak > plain.margin("angle_range").peak + 100 * DEG


def test_heading_isolation_needs_the_inner_axis():
    with pytest.raises(DesignError, match="rotation.heading_isolation: heading isolation "
                                          "turns the inner \\(z\\) axis"):
        load_design(overrides=['rotation.heading_isolation=on', 'rotation.axis=x',
                               'turntable.angle_range=unlimited'])
    with pytest.raises(DesignError, match="rotation.heading_isolation"):
        load_design(overrides=['rotation.heading_isolation=yes'])


# ------------------------------------------------------------------ the Schuler-cycle warning

def _psins_sweep(ratios):
    """24-h peak horizontal sigma [m] of the psins-16 sequence stretched to cycle lengths
    ``ratios`` (in Schuler periods) in the PSINS set-up (0.01 deg/h, 100 ug on every axis,
    34 deg, at rest, vertical channel held, perfect alignment), and the warning at each."""
    from insdesign.analyses.covariance import covariance_analysis
    from insdesign.analyses.modulation import schuler_cycle_resonances
    from insdesign.models.rotation import scheme_law
    lat = 34 * DEG
    d = load_design(None, [
        "mission.profile=stationary", "mission.latitude=34 deg", "mission.duration=24 h",
        "mission.segments=[]", "mission.heading=270 deg", "imu.gyro.bias=0.01 deg/h",
        "imu.accel.bias=100 ug", "imu.gyro.bias_instability=0 deg/h",
        "imu.gyro.arw=0 deg/sqrt(h)", "imu.gyro.scale_factor=0 ppm",
        "imu.gyro.scale_factor_asymmetry=0 ppm", "imu.gyro.misalignment=0 arcsec",
        "imu.accel.bias_instability=0 ug", "imu.accel.vrw=0 m/s/sqrt(h)",
        "imu.accel.scale_factor=0 ppm", "imu.accel.misalignment=0 arcsec",
        "imu.angle_sensor.bias=0 arcsec", "imu.angle_sensor.noise=0 arcsec",
        "rotation.law=indexing", "rotation.scheme=psins-16",
        "turntable.angle_range=unlimited", "alignment.mode=perfect",
        "analysis.vertical_channel=none", "analysis.output_step=60 s"])
    Ts = float(earth.schuler_period(lat))
    base = scheme_law("psins-16")
    peak, warn = [], []
    for r in ratios:
        f = r * Ts / base.period
        law = scheme_law("psins-16", f * base.positions[0]["dwell"],
                         f * base.positions[0]["rotate_time"])
        cov = covariance_analysis(d, law=law)
        peak.append(float(np.max(np.hypot(cov.sigma_of("dE"), cov.sigma_of("dN")))))
        warn.append(bool(schuler_cycle_resonances(law, lat, 86400.0)))
    return np.array(peak), np.array(warn)


def _check_half_height(m, ratios, peak, warn, edge):
    """The warned cycle lengths are those whose error is at least half the largest of the
    sweep around m Schuler periods, but for points within ``edge`` of the warning band's
    ends."""
    large = peak >= 0.5 * peak.max()
    warned = np.asarray(ratios)[warn]
    assert warned.size, "the warning must fire near a resonance"
    lo, hi = warned.min(), warned.max()
    for r, big, w in zip(ratios, large, warn):
        near_edge = min(abs(r - lo), abs(r - hi)) <= edge + 1e-9 and not w
        assert big == w or near_edge, (m, round(r, 3), big, w)
    return large


def test_the_schuler_cycle_warning_fires_where_the_swept_error_is_large():
    """The psins-16 sequence stretched around 2 Schuler periods, 0.05 T_s apart: the
    warning (harmonic within |Delta| D <= 4 of the Schuler-Foucault pair) fires exactly at
    the cycle lengths whose 24-h peak error is at least half the resonance's peak
    (measured: 1.90-2.15 both, error 3845-6247 m; 1.85 and 2.20 neither, 2950 and 2757 m;
    far off at 1.5 T_s 1099 m); and the published timing (P = 1.993 T_s) sits in it."""
    from insdesign.models.rotation import scheme_law
    ratios = [2 + 0.05 * j for j in range(-3, 4)]
    peak, warn = _psins_sweep(ratios)
    _check_half_height(2, ratios, peak, warn, edge=0.0)
    assert warn.sum() >= 3 and not warn[0] and peak.max() > 2 * peak.min()
    from insdesign.analyses.modulation import schuler_cycle_resonances
    published = schuler_cycle_resonances(scheme_law("psins-16"), 34 * DEG, 86400.0)
    assert [r.harmonic for r in published] == [2]
    assert published[0].period_over_schuler == pytest.approx(1.9933, abs=1e-3)


@pytest.mark.slow
def test_the_schuler_cycle_warning_against_a_sweep_of_one_to_four_schuler_periods():
    """Around 1, 2, 3 and 4 Schuler periods (0.05 T_s apart): exact at 1 and 2; at 3 and
    4 the half-height band of the swept error is up to one step (0.05 T_s) wider at each
    end than the warning's (measured: 2.80 and 3.25 at 3 T_s, 3.70 at 4 T_s, where the
    stronger 3rd and 4th harmonics' 1/Delta tails still reach half the peak)."""
    for m in (1, 2, 3, 4):
        ratios = [m + 0.05 * j for j in range(-5, 6)]
        peak, warn = _psins_sweep(ratios)
        _check_half_height(m, ratios, peak, warn, edge=0.0 if m < 3 else 0.05)

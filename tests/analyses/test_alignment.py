"""The initial alignment: the gyrocompass filter against its closed forms, the effect of
turning the block during it, the correlations it leaves with the sensor errors and what
they do to the mission, the design keys, and the draw of initial errors."""

import math

import numpy as np
import pytest

from insdesign.analyses.alignment import (
    AlignmentResult,
    align,
    gyrocompass_heading_sigma,
    sensor_states,
)
from insdesign.analyses.covariance import covariance_analysis
from insdesign.api import load_design
from insdesign.core import earth
from insdesign.core.errors import DesignError
from insdesign.models.imu.errors import ImuErrors
from insdesign.models.imu.spec import ImuSpec

LAT = math.radians(55.0)
#: every error of the IMU off
ZERO = ["imu.gyro.bias=0 deg/h", "imu.accel.bias=0 ug", "imu.gyro.bias_instability=0 deg/h",
        "imu.accel.bias_instability=0 ug", "imu.gyro.arw=0 deg/sqrt(h)",
        "imu.accel.vrw=0 m/s/sqrt(h)", "imu.gyro.scale_factor=0 ppm",
        "imu.accel.scale_factor=0 ppm", "imu.gyro.scale_factor_asymmetry=0 ppm",
        "imu.gyro.misalignment=0 arcsec", "imu.accel.misalignment=0 arcsec",
        "imu.angle_sensor.bias=0 arcsec", "imu.angle_sensor.noise=0 arcsec"]
#: stationary at 55 deg, heading 0 (sensor x, y, z = east, north, up), no rotation
AT_REST = ["mission.profile=stationary", "mission.heading=0 deg", "mission.altitude=0 m",
           "rotation.law=none"]
BIASES = ["imu.accel.bias=100 ug", "imu.gyro.bias=0.05 deg/h"]


def _design(*extra):
    return load_design(None, AT_REST + ZERO + list(extra))


def _A(r, state, sensor):
    return r.regression()[r.state_names.index(state), r.sensor_names.index(sensor)]


# ------------------------------------------------------------------ closed forms

def test_levelling_and_gyrocompassing_leave_the_closed_form_correlations():
    """With turn-on biases on every axis, what a stationary alignment cannot observe is
    ``phi_E = b_N / g``, ``phi_N = -b_E / g`` and ``phi_U = eps_E / (Omega cos L) + tan L
    phi_N`` (the equilibria with zero velocity error). The regression of the final errors
    on the biases is that, shrunk by the finite priors exactly as Bayes says:
    ``c = 1 / (1 + (sigma_implied / sigma_prior)^2)``."""
    d = _design(*BIASES)
    r = align(d)
    g = float(earth.gravity(LAT, 0.0))
    a = earth.RATE * math.cos(LAT)
    sb, se = 100e-6 * 9.80665, math.radians(0.05) / 3600
    tilt0, head0 = d.alignment.prior_tilt, d.alignment.prior_heading
    c_tilt = 1.0 / (1.0 + (sb / g / tilt0) ** 2)
    c_head = 1.0 / (1.0 + (se / a) ** 2 / head0 ** 2)
    assert _A(r, "phiN", "ba_x") == pytest.approx(-c_tilt / g, rel=1e-5)
    assert _A(r, "phiU", "bg_x") == pytest.approx(c_head / a, rel=1e-4)
    assert _A(r, "phiU", "ba_x") == pytest.approx(-math.tan(LAT) / g * c_head, rel=1e-4)
    # phi_E = b_N / g also needs eps_N, eps_U of its equilibrium, whose priors shrink it
    # by (Omega sin L b/g / sigma_eps)^2 + (Omega cos L b/g / sigma_eps)^2 = 1e-3
    assert _A(r, "phiE", "ba_y") == pytest.approx(1.0 / g, rel=2e-3)
    # the sigmas: tilt b / g, heading from eps_E and the tilt term
    assert r.tilt_sigma == pytest.approx([sb / g, sb / g], rel=2e-3)
    assert r.heading_sigma == pytest.approx(math.hypot(se / a, math.tan(LAT) * sb / g),
                                            rel=3e-3)


@pytest.mark.parametrize("minutes", [10, 30])
def test_gyrocompass_heading_noise_is_the_kalman_bucy_solution(minutes):
    """Angle random walk N alone, the tilt observed almost exactly: the heading sigma is
    ``sqrt(N^2 / a coth(a T + acoth(a p0 / N^2)))`` (about N / (Omega cos L sqrt(T)))."""
    prior = math.radians(10.0)
    d = _design("imu.gyro.arw=0.005 deg/sqrt(h)", f"alignment.duration={minutes} min",
                "alignment.velocity_noise=1e-6 m/s", "alignment.prior_heading=10 deg")
    r = align(d)
    N = math.radians(0.005) / 60.0
    T = minutes * 60.0
    exact = gyrocompass_heading_sigma(N, LAT, T, prior)
    assert r.heading_sigma == pytest.approx(exact, rel=1e-3)
    a = earth.RATE * math.cos(LAT)
    assert exact == pytest.approx(N / (a * math.sqrt(T)), rel=5e-3)   # a T = 0.025-0.075
    # the formula's own limits: diffuse prior, and the long-time value N / sqrt(a)
    assert gyrocompass_heading_sigma(N, LAT, T) == pytest.approx(exact, rel=1e-4)
    assert gyrocompass_heading_sigma(N, LAT, 1e7) == pytest.approx(N / math.sqrt(a))


def test_turning_the_block_during_the_alignment_averages_the_gyro_bias_out_of_the_heading():
    """Held, the east gyro bias and the heading cannot be told apart (sigma_psi =
    eps / (Omega cos L) = 19.9 arcmin for 0.05 deg/h); turned by the sinusoid at the J0
    zero, the filter separates them."""
    held = align(_design("imu.gyro.bias=0.05 deg/h", "rotation.law=sinusoidal",
                         "alignment.rotation=none"))
    turned = align(_design("imu.gyro.bias=0.05 deg/h", "rotation.law=sinusoidal",
                           "alignment.rotation=law"))
    a = earth.RATE * math.cos(LAT)
    assert held.heading_sigma == pytest.approx(math.radians(0.05) / 3600 / a, rel=3e-3)
    assert turned.heading_sigma < 0.03 * held.heading_sigma
    assert held.settings["rotation"] == "none" and turned.settings["rotation"] == "law"


def test_the_alignment_cancels_the_constant_errors_of_a_block_that_does_not_turn():
    """The east accelerometer and gyro biases are what a stationary alignment cannot
    observe: aligned by gyrocompass, a non-rotating INS at rest starts in the equilibrium
    of those biases (tilt -b_E / g, heading eps_E / (Omega cos L) + tan L phi_N), so its
    error stays where the alignment left it instead of growing as after a perfect
    alignment. Turning the block in the mission breaks the cancellation. (The biases the
    alignment can observe are estimated but not fed back: they are not cancelled. What
    is left is the prior's share of the unobservable heading, small with a wide prior.)"""
    over = ['imu.accel.bias=["100 ug", "0 ug", "0 ug"]',
            'imu.gyro.bias=["0.05 deg/h", "0 deg/h", "0 deg/h"]', "mission.duration=3 h",
            "alignment.prior_heading=30 deg"]
    perfect = covariance_analysis(_design(*over, "alignment.mode=perfect"))
    aligned = covariance_analysis(_design(*over))
    assert aligned.final_horizontal_sigma < 0.02 * perfect.final_horizontal_sigma
    turning = covariance_analysis(_design(*over, "rotation.law=sinusoidal",
                                          "alignment.rotation=none"))
    assert turning.final_horizontal_sigma > 20 * aligned.final_horizontal_sigma


# ------------------------------------------------------------------ the default: as flown

def test_a_rotating_design_aligns_with_its_law_by_default():
    """``alignment.rotation = "auto"`` (the default) resolves to ``"law"`` when the law
    turns and ``"none"`` when it does not; the normalised design shows it resolved, a
    design derived with another law resolves again, a value set stays, and a law passed
    to :func:`align` (an optimiser's candidate) is aligned with as the design's own."""
    from insdesign.models.rotation import NoRotation
    d = load_design(None)
    assert d.alignment.rotation == "law" and "alignment.rotation" not in d.explicit
    assert 'rotation = "law"' in d.to_toml()
    assert d.si()["alignment.rotation"] == "law"
    assert load_design(None, ["rotation.law=none"]).alignment.rotation == "none"
    assert d.with_overrides(["rotation.law=none"]).alignment.rotation == "none"
    assert load_design(None, ["alignment.rotation=auto"]).digest() == d.digest()
    held = load_design(None, ["alignment.rotation=none"])
    assert held.alignment.rotation == "none"
    assert held.with_overrides(["rotation.amplitude=90 deg"]
                               ).alignment.rotation == "none"
    short = ["alignment.duration=2 min", "mission.profile=stationary"]
    r = align(load_design(None, short))
    assert r.settings["rotation"] == "law" and r.settings["rotation_setting"] == "auto"
    r0 = align(load_design(None, short), law=NoRotation("z"))
    assert r0.settings["rotation"] == "none"
    rs = align(load_design(None, short + ["alignment.rotation=law"]))
    assert rs.settings["rotation_setting"] == "set"
    np.testing.assert_array_equal(rs.P_nav, r.P_nav)
    with pytest.raises(DesignError, match="alignment.rotation"):
        load_design(None, ["alignment.rotation=turning"])


def test_on_the_default_design_the_sinusoid_beats_no_rotation_by_more_than_twice():
    """The issue's must-show: with the default alignment, the paper's sinusoid gives a
    final horizontal sigma at least 2x smaller than no rotation (measured 7292 m against
    18369 m: 2.52x). Aligned with the block held and then rotated, the heading error that
    cancelled the east gyro bias stays while the bias is modulated away, and rotation
    does worse than none (20566 m): the reason for the default."""
    sine = covariance_analysis(load_design(None))
    still = covariance_analysis(load_design(None, ["rotation.law=none"]))
    held = covariance_analysis(load_design(None, ["alignment.rotation=none"]))
    assert sine.settings["alignment"]["rotation"] == "law"
    assert still.settings["alignment"]["rotation"] == "none"
    assert still.final_horizontal_sigma > 2.0 * sine.final_horizontal_sigma
    assert held.final_horizontal_sigma > still.final_horizontal_sigma


# ------------------------------------------------------------------ the mission's start

def test_the_mission_starts_from_the_joint_covariance():
    d = load_design(None, ["mission.profile=stationary", "mission.duration=10 min"])
    res = covariance_analysis(d)
    al = res.alignment
    assert res.settings["initial_alignment"] == "gyrocompass"
    np.testing.assert_array_equal(res.P_nav[0], al.P_nav)
    assert res.settings["initial_sigma"]["phiU"] == pytest.approx(al.heading_sigma)
    # the joint covariance is a covariance: positive semi-definite
    nz = len(al.sensor_names)
    J = np.block([[al.P_nav, al.P_nz], [al.P_nz.T, np.diag(al.sensor_sigma ** 2)]])
    D = np.sqrt(np.diag(J))
    D[D == 0] = 1.0
    assert np.linalg.eigvalsh(J / D[:, None] / D[None, :]).min() > -1e-9
    assert J.shape == (9 + nz, 9 + nz)
    # the part independent of the sensor errors is smaller than the whole
    assert np.all(np.diag(al.independent_covariance()) <= np.diag(al.P_nav) * (1 + 1e-12))


def test_given_and_perfect_alignments():
    d = load_design(None, ["alignment.mode=given", "alignment.tilt=1 arcmin",
                           'alignment.heading="6 arcmin"', "alignment.velocity=0.1 m/s",
                           "alignment.position=10 m"])
    r = align(d)
    assert r.tilt_sigma == pytest.approx([math.radians(1 / 60)] * 2)
    assert r.heading_sigma == pytest.approx(math.radians(0.1))
    assert r.final_sigma("dVN") == pytest.approx(0.1) and r.final_sigma("dU") == 10.0
    assert not np.any(r.P_nz)
    np.testing.assert_allclose(r.independent_covariance(), r.P_nav)
    p = align(load_design(None, ["alignment.mode=perfect"]))
    assert not np.any(p.P_nav) and p.mode == "perfect"


def test_alignment_keys_are_validated():
    with pytest.raises(DesignError, match=r"alignment.tilt: alignment.mode = \"given\" "
                                          r"needs alignment.tilt"):
        load_design(None, ["alignment.mode=given"])
    with pytest.raises(DesignError, match="Did you mean 'alignment.duration'"):
        load_design(None, ["alignment.duraton=5 min"])
    with pytest.raises(DesignError, match="alignment.mode: 'gyro' is not one of"):
        load_design(None, ["alignment.mode=gyro"])
    with pytest.raises(DesignError, match="alignment.duration"):
        load_design(None, ["alignment.duration=-5 min"])
    with pytest.raises(DesignError, match="alignment.velocity_noise"):
        load_design(None, ["alignment.velocity_noise=0 m/s"])


# ------------------------------------------------------------------ the draw

def test_draw_gives_the_joint_distribution():
    """``x0 = A z + e``: with z drawn from the prior, the sample covariance of (x0, z) is
    the alignment's joint covariance (2000 draws: within 5 standard errors)."""
    d = load_design(None, ["mission.profile=stationary", "alignment.duration=5 min"])
    r = align(d)
    rng = np.random.default_rng(3)
    n = 2000
    z = rng.standard_normal((n, len(r.sensor_names))) * r.sensor_sigma
    x = np.array([r.draw(zi, rng) for zi in z])
    i = r.state_names.index("phiU")
    j = r.sensor_names.index("bg_x")
    s_xx = np.mean(x[:, i] ** 2)
    assert s_xx == pytest.approx(r.P_nav[i, i], rel=5 * math.sqrt(2 / n))
    rho = r.P_nz[i, j] / math.sqrt(r.P_nav[i, i] * r.sensor_sigma[j] ** 2)
    s_xz = np.mean(x[:, i] * z[:, j])
    se = math.sqrt((1 + rho ** 2) / n) * math.sqrt(r.P_nav[i, i]) * r.sensor_sigma[j]
    assert abs(s_xz - r.P_nz[i, j]) < 5 * se


def test_sensor_states_read_an_error_realisation_in_layout_order():
    d = load_design(None, [])
    r = align(d)
    e = ImuErrors.from_spec(ImuSpec.from_design(d), 7)
    e = ImuErrors(**{**e.__dict__, "gyro_gm_initial": np.array([1.0, 2.0, 3.0])})
    z = sensor_states(r.sensor_names, e)
    names = list(r.sensor_names)
    assert z[names.index("bg_y")] == e.gyro_bias[1]
    assert z[names.index("sfa_z")] == e.accel_scale_factor[2]
    assert z[names.index("mg_zx")] == e.gyro_misalignment[2, 0]
    assert z[names.index("ma_xy")] == e.accel_misalignment[0, 1]
    assert z[names.index("gmg_z")] == 3.0 and z[names.index("gma_x")] == 0.0
    assert z[names.index("ang_inner")] == e.angle_bias[0]


def test_result_table_and_plot(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    r = align(load_design(None, ["alignment.duration=2 min"]))
    assert isinstance(r, AlignmentResult) and r.t[-1] == 120.0
    path = r.export(tmp_path / "alignment.csv")
    from insdesign.core.tables import read_table
    cols, units = read_table(path)
    np.testing.assert_allclose(cols["sigma_phiU"], r.sigma[:, r.state_names.index("phiU")])
    assert units["sigma_phiU"] == "rad" and units["t"] == "s"
    ax = r.plot().axes[0]
    assert ax.get_ylabel() == "1 sigma [arcmin]" and len(ax.get_lines()) == 3
    i = r.state_names.index("phiU")
    np.testing.assert_allclose(ax.get_lines()[2].get_ydata(),
                               np.degrees(r.sigma[:, i]) * 60, rtol=1e-12)
    assert ax.get_xlabel() == "time in the alignment [s]"
    plt.close("all")


# ------------------------------------------------------------------ the README's figures

def _readme():
    from pathlib import Path
    return " ".join((Path(__file__).resolve().parents[2] / "README.md").read_text().split())


def _figure(text, pattern):
    """The number a README phrase states (the one capture group), and its decimals."""
    import re
    m = re.search(pattern, text)
    assert m is not None, f"README no longer says {pattern!r}"
    s = m.group(1)
    return float(s), len(s.partition(".")[2])


def test_the_readme_alignment_figures_are_the_products():
    """Every figure of the README's set-up and alignment paragraphs against the
    covariance analysis that gives it, to the precision printed."""
    nmi = 1852.0
    text = _readme()
    runs = {k: covariance_analysis(load_design(None, ov)) for k, ov in (
        ("default", []), ("held", ["alignment.rotation=none"]),
        ("none", ["rotation.law=none"]), ("perfect", ["alignment.mode=perfect"]))}
    d = load_design(None)
    checks = [
        (r"FAILED \(CEP ([\d.]+) nmi against", runs["default"].final_cep / nmi),
        (r"against 2 nmi, growth ([\d.]+) nmi/h", runs["default"].horizontal_sigma_growth
         * 3600 / nmi),
        (r"CEP [\d.]+ nmi against ([\d.]+) nmi, growth", d.requirements.cep / nmi),
        (r"nmi/h against ([\d.]+) nmi/h\)", d.requirements.horizontal_error_growth
         * 3600 / nmi),
        (r"horizontal sigma of ([\d.]+) nmi \(CEP [\d.]+ nmi\), worse",
         runs["held"].final_horizontal_sigma / nmi),
        (r"horizontal sigma of [\d.]+ nmi \(CEP ([\d.]+) nmi\), worse",
         runs["held"].final_cep / nmi),
        (r"worse than the ([\d.]+) nmi of no rotation", runs["none"].final_horizontal_sigma
         / nmi),
        (r"default design ends at ([\d.]+) nmi \(CEP", runs["default"].final_horizontal_sigma
         / nmi),
        (r"ends at [\d.]+ nmi \(CEP ([\d.]+) nmi\)", runs["default"].final_cep / nmi),
        (r"nmi\), ([\d.]+) times better than no rotation",
         runs["none"].final_horizontal_sigma / runs["default"].final_horizontal_sigma),
        (r"a perfect alignment gives ([\d.]+) nmi \(PASSED\)", runs["perfect"].final_cep
         / nmi),
    ]
    for pattern, value in checks:
        said, decimals = _figure(text, pattern)
        assert said == round(value, decimals), (pattern, said, value)
    assert runs["perfect"].final_cep <= d.requirements.cep < runs["default"].final_cep

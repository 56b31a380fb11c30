"""Tests of the covariance analysis (8): CEP, propagation against independent paths, CLI."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from insdesign.analyses.covariance import covariance_analysis, propagate_covariance
from insdesign.api import load_design
from insdesign.cli.covariance import covariance as cli_command
from insdesign.core.errors import DesignError
from insdesign.models import error_model as em
from insdesign.models.imu.spec import ImuSpec
from insdesign.models.rotation import Sinusoidal
from insdesign.presentation.covariance import display_sigma

#: the paper's case: stationary, perfect alignment (the machinery is checked without the
#: alignment's correlations; tests/test_alignment.py checks those)
STATIONARY = ["mission.profile=stationary", "alignment.mode=perfect"]
#: every random term of the IMU switched off, leaving the turn-on biases
BIAS_ONLY = STATIONARY + [
    "imu.gyro.bias_instability=0 deg/h", "imu.accel.bias_instability=0 ug",
    "imu.gyro.arw=0 deg/sqrt(h)", "imu.accel.vrw=0 m/s/sqrt(h)",
    "imu.gyro.scale_factor=0 ppm", "imu.accel.scale_factor=0 ppm",
    "imu.gyro.scale_factor_asymmetry=0 ppm", "imu.gyro.misalignment=0 arcsec",
    "imu.accel.misalignment=0 arcsec", "imu.angle_sensor.bias=0 arcsec",
    "imu.angle_sensor.noise=0 arcsec"]


# ------------------------------------------------------------------ propagation
def test_bias_covariance_equals_superposition_of_responses():
    """P from the engine's Bz path equals the sum of squared unit responses (Gam path)."""
    d = load_design(None, BIAS_ONLY + ["mission.duration=1 h"])
    res = covariance_analysis(d, output_step=60.0)
    spec = ImuSpec.from_design(d)
    law = Sinusoidal(d.rotation.amplitude, d.rotation.period)
    sig = np.r_[spec.accel.bias, spec.gyro.bias]
    var = np.zeros_like(res.sigma)
    for i in range(6):
        u = np.zeros(6)
        u[i] = sig[i]
        r = em.constant_error_response(np.arange(0.0, 3601.0), law, lat=d.mission.latitude,
                                       alt=d.mission.altitude, accel_bias_s=u[:3],
                                       gyro_bias_s=u[3:])
        var += r.states[np.rint(res.t).astype(int)] ** 2
    np.testing.assert_allclose(res.sigma[1:], np.sqrt(var[1:]), rtol=2e-12)  # measured 3.6e-13


def test_vrw_short_time_closed_form():
    """Accelerometer white noise alone: sigma_V = VRW sqrt(t) while t << Schuler period."""
    over = [o for o in BIAS_ONLY if not o.startswith("imu.accel.vrw")]
    over += ["imu.gyro.bias=0 deg/h", "imu.accel.bias=0 ug", "mission.duration=60 s"]
    d = load_design(None, over)
    res = covariance_analysis(d, output_step=1.0, step=0.5)
    vrw = ImuSpec.from_design(d).accel.noise_density[0]
    t = res.t[-1]
    for name in ("dVE", "dVN"):
        assert res.sigma_of(name)[-1] == pytest.approx(vrw * math.sqrt(t), rel=2e-3)
    # position: integral of the random walk, sigma = VRW sqrt(t^3 / 3)
    assert res.sigma_of("dN")[-1] == pytest.approx(vrw * math.sqrt(t ** 3 / 3), rel=2e-3)


def _plain_recursion(disc, P0_nav, sigma_z0):
    """(8) in its plain form, independent of the compiled block recursion: the whole
    augmented ``Phi = [[A, Bz], [0, diag d]]`` and ``Q_d = [[Qnn, Qnz], [Qnz^T, diag Qzz]]``
    of every step, ``P <- Phi P Phi^T + Q_d``."""
    nn, nz = disc.layout.n_nav, disc.layout.n_sensor
    n = nn + nz
    P = np.zeros((n, n))
    P[:nn, :nn] = P0_nav
    P[nn:, nn:] = np.diag(np.asarray(sigma_z0) ** 2)
    out = [P[:nn, :nn].copy()]
    for k in range(disc.t.size - 1):
        r = disc.index[k]
        Phi, Q = np.zeros((n, n)), np.zeros((n, n))
        Phi[:nn, :nn] = disc.A[0 if disc.A.shape[0] == 1 else k]
        Phi[:nn, nn:] = disc.Bz[r]
        Phi[nn:, nn:] = np.diag(disc.d)
        Q[:nn, :nn] = disc.Qnn[0 if disc.Qnn.shape[0] == 1 else r]
        if disc.Qnz is not None:
            Q[:nn, nn:] = disc.Qnz[r]
            Q[nn:, :nn] = disc.Qnz[r].T
        Q[nn:, nn:] = np.diag(disc.Qzz)
        P = Phi @ P @ Phi.T + Q
        out.append(P[:nn, :nn].copy())
    return np.array(out), np.sqrt(np.diag(P)[nn:])


@pytest.mark.parametrize("case", ["stationary-9", "flight-7"])
def test_compiled_recursion_matches_the_plain_form(case):
    """The compiled recursion (block form, P_zz diagonal, a 7-state model embedded in the
    9-state block) against the plain augmented recursion, with every error term; stationary
    (periodic compaction, one A) and along the flight without the vertical channel (one A
    per step)."""
    from insdesign.models.rotation import law_from_design
    from insdesign.models.trajectory import build_trajectory
    over = STATIONARY if case == "stationary-9" else ["analysis.vertical_channel=none"]
    d = load_design(None, over)
    spec, law = ImuSpec.from_design(d), law_from_design(d)
    layout = em.ErrorStateLayout.from_spec(spec, vertical=d.analysis.vertical_channel)
    assert layout.n_nav == (9 if case == "stationary-9" else 7) and layout.n_sensor > 20
    t = np.arange(0.0, 1201.0) + (0.0 if case == "stationary-9" else 2000.0)
    disc = em.discretize(t, law, build_trajectory(d), layout=layout,
                         noise=em.noise_densities(spec), attitude=False)
    P0 = np.diag(np.r_[np.zeros(layout.n_nav - 3), 1e-8, 2e-8, 3e-7])
    sz0 = layout.initial_sigma(spec)
    P, sz = propagate_covariance(disc, P0, sz0)
    Pr, szr = _plain_recursion(disc, P0, sz0)
    dg = np.sqrt(np.einsum("kii->ki", Pr))
    # measured: 9e-14 of sqrt(P_ii P_jj)
    assert np.all(np.abs(P - Pr) <= 1e-10 * dg[:, :, None] * dg[:, None, :] + 1e-300)
    np.testing.assert_allclose(sz, szr, rtol=1e-12)


def test_result_fields_and_definitions():
    d = load_design(None, STATIONARY + ["mission.duration=1 h"])
    res = covariance_analysis(d)
    assert res.t[0] == 0.0 and res.t[-1] == pytest.approx(3600.0)
    np.testing.assert_allclose(res.horizontal_sigma ** 2,
                               res.sigma_of("dE") ** 2 + res.sigma_of("dN") ** 2)
    assert res.final_horizontal_sigma == res.horizontal_sigma[-1]
    tc = res.t - res.t.mean()
    assert res.horizontal_sigma_growth == pytest.approx(
        float(tc @ res.horizontal_sigma / (tc @ tc)))
    # CEP / sigma_h runs from 0.6745 (1-D) to sqrt(2 ln 2 / 2) = 0.8326 (circular)
    assert 0.6744 <= res.final_cep / res.final_horizontal_sigma <= 0.8326
    assert res.settings["initial_alignment"] == "perfect"
    assert set(display_sigma(res)) == set(res.state_names)
    assert display_sigma(res)["phiE"][1] == "arcmin"
    # the turntable angle-sensor error adds to the body attitude, not the navigation
    assert np.all(res.body_attitude_sigma[-1] >= res.sigma[-1, 6:9] - 1e-15)


def test_rotation_bounds_the_bias_growth():
    """The paper's claim, through (8): the sinusoidal law cuts the sigma growth."""
    rot = covariance_analysis(load_design(None, BIAS_ONLY))
    none = covariance_analysis(load_design(None, BIAS_ONLY + ["rotation.law=none"]))
    assert rot.horizontal_sigma_growth < 0.5 * none.horizontal_sigma_growth


def test_cli_json_fields():
    d = load_design(None, STATIONARY + ["mission.duration=30 min"])
    out = cli_command(d, SimpleNamespace(json=True, quiet=True))
    data = out.data
    for key in ("final_horizontal_sigma", "cep", "horizontal_sigma_growth", "modal_periods",
                "units"):
        assert key in data
    assert data["units"]["cep"] == "m" and data["units"]["horizontal_sigma_growth"] == "m/s"
    assert set(data["modal_periods"]) == {"schuler", "foucault", "earth_rate"}
    from insdesign.core.earth import schuler_period
    assert data["modal_periods"]["schuler"] == pytest.approx(
        float(schuler_period(d.mission.latitude, d.mission.altitude)), rel=1e-14)  # 1.8e-16
    assert "CEP" in out.text and "nmi" in out.text


def test_bad_inputs():
    d = load_design(None, STATIONARY + ["mission.duration=10 min"])
    with pytest.raises(DesignError, match="covariance_step"):
        covariance_analysis(d, step=-1.0)
    with pytest.raises(DesignError, match="pole"):
        covariance_analysis(load_design(None, STATIONARY + ["mission.latitude=90 deg"]))


def test_gauss_markov_gyro_short_time_closed_form():
    """A GM gyro bias alone: Var(phi) = 2 s^2 tau^2 (t/tau - 1 + exp(-t/tau)) while the
    Schuler loop is negligible (t = 60 s); checks P0, the in-step decay and Q_d of GM."""
    over = [o for o in BIAS_ONLY if not o.startswith("imu.gyro.bias_instability")]
    over += ["imu.gyro.bias=0 deg/h", "imu.accel.bias=0 ug", "mission.duration=60 s",
             "imu.gyro.bias_correlation_time=10 s", "rotation.law=none"]
    d = load_design(None, over)
    res = covariance_analysis(d, output_step=1.0)
    spec = ImuSpec.from_design(d)
    s, tau = spec.gyro.bias_instability[0], 10.0
    t = res.t
    expected = np.sqrt(2 * s * s * tau * tau * (t / tau - 1 + np.exp(-t / tau)))
    for name in ("phiE", "phiN", "phiU"):
        np.testing.assert_allclose(res.sigma_of(name)[1:], expected[1:], rtol=2e-3)


@pytest.mark.parametrize("arw", [(0.005, 0.005, 0.005), (0.002, 0.01, 0.004)],
                         ids=["isotropic", "per-axis"])
def test_stationary_shortcuts_match_the_general_path(arw):
    """Periodic compaction and the rotation-invariant white-noise Q_d (stationary) give the
    covariance of the general per-step path."""
    from insdesign.models.rotation import law_from_design
    from insdesign.models.trajectory import build_trajectory
    d = load_design(None, STATIONARY + ["mission.duration=20 min",
                                        "imu.gyro.arw=[" + ", ".join(
                                            f'"{a} deg/sqrt(h)"' for a in arw) + "]"])
    spec = ImuSpec.from_design(d)
    law = law_from_design(d)
    traj = build_trajectory(d)

    class Moving:
        stationary = False

        def sample(self, t):
            return traj.sample(t)

    layout = em.ErrorStateLayout.from_spec(spec)
    t = np.arange(0.0, 1201.0)
    P = []
    for tr in (traj, Moving()):
        disc = em.discretize(t, law, tr, layout=layout, noise=em.noise_densities(spec))
        P.append(propagate_covariance(disc, np.zeros((9, 9)), layout.initial_sigma(spec))[0])
    dg = np.sqrt(np.einsum("kii->ki", P[1]))
    assert np.all(np.abs(P[0] - P[1]) <= 1e-9 * dg[:, :, None] * dg[:, None, :] + 1e-300)


def test_windowed_flight_equals_one_window(monkeypatch):
    """A flight is discretised in windows; chaining them changes nothing."""
    import insdesign.analyses.mission as mission
    d = load_design()
    monkeypatch.setattr(mission, "WINDOW_STEPS", 700)
    a = covariance_analysis(d, duration=2400.0)
    monkeypatch.setattr(mission, "WINDOW_STEPS", 10 ** 7)
    b = covariance_analysis(d, duration=2400.0)
    np.testing.assert_allclose(a.P_nav, b.P_nav, rtol=1e-12, atol=0)
    np.testing.assert_allclose(a.body_attitude_sigma, b.body_attitude_sigma, rtol=1e-12)

"""Monte Carlo of the linear model against the covariance analysis (8), and seeding."""

import numpy as np
import pytest

from insdesign.analyses.covariance import covariance_analysis
from insdesign.analyses.montecarlo import monte_carlo
from insdesign.api import load_design
from insdesign.core.errors import ArgumentError, DesignError


def _compare(design, runs=1000, times=(3600.0, 10800.0), tol=0.10):
    mc = monte_carlo(design, runs=runs, record_times=times)
    cov = covariance_analysis(design)
    worst = 0.0
    for T in times:
        i = int(np.argmin(np.abs(cov.t - T)))
        j = int(np.argmin(np.abs(mc.t - T)))
        assert cov.t[i] == pytest.approx(T) and mc.t[j] == pytest.approx(T)
        rel = mc.sigma[j] / cov.sigma[i] - 1
        worst = max(worst, float(np.max(np.abs(rel))))
        assert np.all(np.abs(rel) < tol), dict(zip(cov.state_names, np.round(rel, 3)))
        h = mc.horizontal_sigma[j] / cov.horizontal_sigma[i] - 1
        assert abs(h) < tol
    return worst


def test_monte_carlo_matches_covariance_stationary_1000_runs():
    """All 43 states of the default IMU, sinusoidal law, stationary, 1 h and 3 h."""
    d = load_design(None, ["mission.profile=stationary"])
    worst = _compare(d)
    assert worst < 0.10


def test_monte_carlo_matches_covariance_on_the_flight():
    """The linear model's 1000-run Monte Carlo along the default flight against the
    covariance (8), every state at 1 h and 3 h: a sigma of 1000 runs has a relative
    standard error of about 2.2 %, so the 10 % bound is 4.5 of them (and rejects a
    covariance 15 % off)."""
    d = load_design()
    assert _compare(d) < 0.10


def test_seed_is_recorded_and_reproducible():
    d = load_design(None, ["mission.profile=stationary", "mission.duration=10 min"])
    a = monte_carlo(d, runs=20, seed=123)
    b = monte_carlo(d, runs=20, seed=123)
    c = monte_carlo(d, runs=20, seed=124)
    assert a.seed == 123 and a.runs == 20
    np.testing.assert_array_equal(a.errors, b.errors)
    assert not np.allclose(a.errors[:, -1], c.errors[:, -1])
    default = monte_carlo(d, runs=5)
    assert default.seed == d.analysis.seed
    assert a.errors.shape == (20, a.t.size, 9)


def test_bad_inputs():
    d = load_design(None, ["mission.profile=stationary", "mission.duration=10 min"])
    with pytest.raises(DesignError, match="at least 1 run"):
        monte_carlo(d, runs=0)
    with pytest.raises(ArgumentError, match=r"record_times must lie in \[0, 600\] s"):
        monte_carlo(d, runs=2, record_times=[1e6])


def test_windowed_flight_monte_carlo_is_window_independent(monkeypatch):
    import insdesign.analyses.mission as mission
    d = load_design()
    monkeypatch.setattr(mission, "WINDOW_STEPS", 600)     # windows of 512 steps
    a = monte_carlo(d, runs=8, seed=5, duration=1500.0)
    monkeypatch.setattr(mission, "WINDOW_STEPS", 10 ** 7)
    b = monte_carlo(d, runs=8, seed=5, duration=1500.0)
    np.testing.assert_allclose(a.errors, b.errors, rtol=1e-12, atol=1e-300)


# ====================================================================== nonlinear

import io  # noqa: E402
import json  # noqa: E402
from contextlib import redirect_stderr, redirect_stdout  # noqa: E402

from insdesign import cli  # noqa: E402
from insdesign.analyses.montecarlo import nonlinear_monte_carlo  # noqa: E402
from insdesign.runtime.executor import run_seed  # noqa: E402

#: a short flight at a low IMU rate: the nonlinear runs take about 0.02 s each
QUICK = ["mission.duration=20 min", "imu.rate=20 Hz",
         'mission.segments=[{kind = "straight", duration = "5 min"}, '
         '{kind = "turn", duration = "60 s", heading_change = "90 deg"}]']


@pytest.fixture(scope="module")
def quick_ensemble():
    d = load_design(None, QUICK)
    return d, nonlinear_monte_carlo(d, runs=60, workers=2)


def test_nonlinear_runs_do_not_depend_on_the_workers(quick_ensemble):
    """Run i draws from run_seed(seed, i) alone: serial, two processes and the first runs
    of a larger ensemble are the same bit for bit; another seed differs."""
    d, big = quick_ensemble
    one = nonlinear_monte_carlo(d, runs=5, workers=1, covariance=False)
    two = nonlinear_monte_carlo(d, runs=5, workers=2, covariance=False)
    np.testing.assert_array_equal(one.east, two.east)
    np.testing.assert_array_equal(one.north, two.north)
    np.testing.assert_array_equal(one.east, big.east[:5])
    assert list(one.run_seeds) == [run_seed(d.analysis.seed, i) for i in range(5)]
    assert one.settings["executor"] == {"kind": "serial", "workers": 1}
    assert two.settings["executor"] == {"kind": "processes", "workers": 2}
    other = nonlinear_monte_carlo(d, runs=5, seed=1, workers=1, covariance=False)
    assert not np.allclose(other.east[:, -1], one.east[:, -1])


def test_nonlinear_runs_at_a_given_rate_and_output_step(quick_ensemble):
    """rate= and output_step= (a long mission's report lowers them) reach every run: run
    0 is simulate() of its own draw at that rate, from its alignment draw."""
    from insdesign.analyses.alignment import align
    from insdesign.analyses.simulation import simulate
    from insdesign.models.imu.errors import ImuErrors
    from insdesign.models.imu.spec import ImuSpec
    d, _ = quick_ensemble
    r = nonlinear_monte_carlo(d, runs=2, workers=1, covariance=False, rate=10.0,
                              output_step=60.0)
    assert r.settings["imu_rate"] == 10.0
    np.testing.assert_allclose(np.diff(r.t), 60.0)
    s0 = run_seed(d.analysis.seed, 0)
    one = simulate(d, ImuErrors.from_spec(ImuSpec.from_design(d), s0), seed=s0,
                   initial=align(d), rate=10.0, output_step=60.0)
    np.testing.assert_array_equal(r.east[0], one.position_error_n[:, 0])
    np.testing.assert_array_equal(r.north[0], one.position_error_n[:, 1])


def test_nonlinear_ensemble_agrees_with_the_covariance(quick_ensemble):
    """The covariance's CEP, 95 % radius and sigma_h lie within the ensemble's sampling
    error (60 runs starting from the gyrocompass alignment). The test asks for 99.9 %
    intervals, so that it fails by chance once in a thousand seeds or so, not once in
    seven as three 95 % intervals would (the product's default is 95 %)."""
    d, r = quick_ensemble
    st = r.statistics(confidence=0.999)
    assert st["agrees"] == {"cep50": True, "cep95": True, "sigma_h": True}
    cov = covariance_analysis(d)
    assert st["covariance"]["cep50"] == pytest.approx(cov.final_cep, rel=1e-6)
    assert st["covariance"]["sigma_h"] == pytest.approx(cov.final_horizontal_sigma,
                                                        rel=1e-12)
    f = st["final"]["cep50"]
    assert f["value"] == pytest.approx(np.median(r.final_horizontal))
    assert f["low"] < f["value"] < f["high"] and f["coverage"] >= 0.999
    assert np.all(r.max_horizontal >= r.final_horizontal)


def test_a_nonlinear_ensemble_of_the_default_flight_agrees_with_the_covariance_decisively():
    """The default 3-h flight (turns, climb, speed change; the sinusoidal law; the
    gyrocompass alignment), its IMU sampled at 20 Hz so that 200 nonlinear runs cost
    about a fifth of the 100-Hz check below: the covariance's CEP50, CEP95 and sigma_h each
    lie in the ensemble's 99.9 % interval, every interval is finite (closed, not
    half-open), and the test can fail: the sigma_h interval excludes a covariance 25 %
    too small or too large (measured: 6089-8862 m about the covariance's 7292 m, a
    half-width of about 19 %)."""
    d = load_design(None, ["imu.rate=20 Hz"])
    r = nonlinear_monte_carlo(d, runs=200, workers=2)
    st = r.statistics(confidence=0.999)
    f, cov = st["final"], st["covariance"]
    for key in ("cep50", "cep95", "rms"):
        assert np.isfinite(f[key]["low"]) and np.isfinite(f[key]["high"]), (key, f[key])
        assert f[key]["low"] < f[key]["value"] < f[key]["high"]
    assert st["agrees"] == {"cep50": True, "cep95": True, "sigma_h": True}, (f, cov)
    lo, hi = f["rms"]["low"], f["rms"]["high"]
    assert not lo <= 0.75 * cov["sigma_h"] <= hi and not lo <= 1.25 * cov["sigma_h"] <= hi


@pytest.mark.slow
def test_200_nonlinear_runs_of_the_default_flight_agree_with_the_covariance():
    d = load_design()
    r = nonlinear_monte_carlo(d, runs=200, workers=2)
    assert r.statistics(confidence=0.999)["agrees"] == {"cep50": True, "cep95": True,
                                                        "sigma_h": True}


def test_cli_montecarlo_json_and_text():
    argv = ["montecarlo", "-q", "--runs", "4", "--workers", "1"]
    for q in QUICK:
        argv += ["--set", q]
    out = io.StringIO()
    with redirect_stdout(out), redirect_stderr(io.StringIO()):
        assert cli.main(argv + ["--json"]) == 0
    data = json.loads(out.getvalue())
    r = nonlinear_monte_carlo(load_design(None, QUICK), runs=4, workers=1)
    assert data["final_horizontal_error"] == pytest.approx(list(r.final_horizontal),
                                                           rel=1e-12)
    assert data["run_seeds"] == list(r.run_seeds) and data["runs"] == 4
    assert data["statistics"]["final"]["cep50"]["value"] == pytest.approx(
        float(np.median(r.final_horizontal)))
    out = io.StringIO()
    with redirect_stdout(out), redirect_stderr(io.StringIO()):
        assert cli.main(argv) == 0
    text = out.getvalue().splitlines()
    assert text[0].startswith("# nonlinear Monte Carlo of 'paper-default': 4 runs")
    err = io.StringIO()
    with redirect_stdout(io.StringIO()), redirect_stderr(err):
        with pytest.raises(SystemExit) as exc:
            cli.main(["montecarlo", "--runs", "0"])
    assert exc.value.code == 2 and "expected a whole number >= 1, got '0'" in err.getvalue()


def test_nonlinear_result_table_and_plot(quick_ensemble, tmp_path):
    import matplotlib.pyplot as plt

    from insdesign.core.tables import read_table
    _, r = quick_ensemble
    cols, units = read_table(r.export(tmp_path / "mc.csv"))
    np.testing.assert_allclose(cols["horizontal_p50"], np.median(r.horizontal, axis=0))
    assert units["covariance_r95"] == "m"
    ax = r.plot().axes[0]
    assert ax.get_ylabel() in ("horizontal error [m]", "horizontal error [nmi]")
    assert len(ax.get_lines()) == 4 and len(ax.collections) == 1     # lines and the band
    plt.close("all")
    with pytest.raises(DesignError, match="at least 1 run"):
        nonlinear_monte_carlo(load_design(None, QUICK), runs=0)

"""Allan deviation of the sensor-noise model (insdesign.models.imu.allan), the datasheet entry, and the
rate random walk through the error model.

Independent paths: the closed forms against a numerical integral of the noise spectra;
our overlapping estimator against allantools; the closed-form model curve against the
product's own simulated sensor output (insdesign.models.imu.errors); the covariance of a rate random walk
against its closed-form error growth; the linear Monte Carlo against the covariance.
"""

import math

import allantools  # the test extra: an independent Allan-deviation implementation
import numpy as np
import pytest
from scipy import integrate, stats

from insdesign.api import load_design
from insdesign.core.errors import DesignError
from insdesign.core.units import (
    ARW_DEG_PER_SQRT_H,
    DEG_PER_H,
    RRW_DEG_PER_H_SQRT_H,
    RRW_UG_PER_SQRT_H,
    UG,
)
from insdesign.models.imu.allan import (
    FLICKER_FLOOR,
    GM_PEAK,
    GM_PEAK_TAU,
    TriadAllan,
    avar_gauss_markov,
    avar_rate_random_walk,
    avar_white,
    floor_of_gauss_markov,
    gauss_markov_from_floor,
    imu_allan,
    overlapping_adev,
)
from insdesign.models.imu.errors import ImuErrors
from insdesign.models.imu.spec import ImuSpec

# ------------------------------------------------------------------ closed forms

def _avar_from_psd(S1, tau):
    """``sigma^2(tau) = 2 int_0^inf S1(f) sin^4(pi f tau) / (pi f tau)^2 df`` (S1 the
    one-sided PSD of the rate), by quadrature over x = pi f tau."""
    g = lambda x: S1(x / (math.pi * tau)) * math.sin(x) ** 4 / x ** 2  # noqa: E731
    edges = np.r_[0.0, np.arange(1, 4001) * math.pi]          # one lobe per interval
    tot = sum(integrate.quad(g, a, b, limit=50, epsabs=0, epsrel=1e-11)[0]
              for a, b in zip(edges[:-1], edges[1:]))
    # tail beyond x = 4000 pi: S1 there ~ its high-frequency asymptote c / x^2 times the
    # mean of sin^4 (3/8) over x^2: int c 3/8 / x^4 dx, negligible for these spectra
    return 2.0 * tot / (math.pi * tau)


@pytest.mark.parametrize("tau", [3.0, 100.0, 567.8, 5000.0])
def test_gauss_markov_and_rrw_closed_forms_against_the_spectrum(tau):
    """GM: S1 = 4 s^2 T / (1 + (2 pi f T)^2); RRW: S1 = 2 K^2 / (2 pi f)^2. Measured
    agreement 1e-9 (GM) and 2e-4 (RRW: its integrand's tail beyond x = 4000 pi is 1/x^2,
    cut; the cut is 3/8 / (4000 pi) = 3e-5 of the integral... plus the quadrature)."""
    s, T = 1.3, 300.0
    gm = _avar_from_psd(lambda f: 4 * s * s * T / (1 + (2 * math.pi * f * T) ** 2), tau)
    assert float(avar_gauss_markov(s, T, tau)) == pytest.approx(gm, rel=1e-6)
    K = 0.7
    rw = _avar_from_psd(lambda f: 2 * K * K / (2 * math.pi * f) ** 2, tau)
    assert float(avar_rate_random_walk(K, tau)) == pytest.approx(rw, rel=1e-6)
    N = 0.2
    wn = _avar_from_psd(lambda f: 2 * N * N, tau)
    # white: the integrand's tail (mean 3/8 over x^2) cut at x = 4000 pi: 3e-5 relative
    assert float(avar_white(N, tau)) == pytest.approx(wn, rel=1e-4)


def test_gauss_markov_peak_and_asymptotes():
    """The GM Allan deviation peaks at 1.8926 T with 0.6174 sigma (brute-force scan); it is
    a random walk of density sqrt(2 s^2 / T) for tau << T and white of density
    s sqrt(2 T) for tau >> T; the flicker floor is sqrt(2 ln2 / pi) = 0.6643."""
    s, T = 2.0, 50.0
    tau = np.logspace(0, 4, 400001) * T / 100
    a = np.sqrt(avar_gauss_markov(s, T, tau))
    k = int(np.argmax(a))
    assert tau[k] / T == pytest.approx(GM_PEAK_TAU, rel=1e-4)
    assert a[k] / s == pytest.approx(GM_PEAK, rel=1e-9)
    small, big = 1e-4 * T, 1e5 * T
    assert float(avar_gauss_markov(s, T, small)) == pytest.approx(
        2 * s * s / T * small / 3, rel=1e-3)        # next term: -3/4 tau/T
    assert float(avar_gauss_markov(s, T, big)) == pytest.approx(
        2 * s * s * T / big, rel=2e-5)              # next term: -3/2 T/tau
    assert FLICKER_FLOOR == pytest.approx(0.66428, abs=1e-5)
    sig, tc = gauss_markov_from_floor(0.01, 400.0)
    assert floor_of_gauss_markov(sig, tc) == pytest.approx((0.01, 400.0), rel=1e-15)


def test_datasheet_entry_sets_the_gauss_markov_bias():
    """A datasheet floor of 0.003 deg/h at 400 s and 20 ug at 100 s: the spec's GM has its
    Allan peak there (scan of the model curve with the white and RRW terms off)."""
    d = load_design(None, ["imu.gyro.datasheet.bias_instability=0.003 deg/h",
                           "imu.gyro.datasheet.bias_instability_tau=400 s",
                           "imu.accel.datasheet.bias_instability=20 ug",
                           "imu.accel.datasheet.bias_instability_tau=100 s"])
    spec = ImuSpec.from_design(d)
    assert spec.gyro.bias_correlation_time == pytest.approx(400.0 / GM_PEAK_TAU)
    tau = np.logspace(0, 4, 20001)
    for tri, floor, tf in ((spec.gyro, 0.003 * DEG_PER_H, 400.0),
                           (spec.accel, 20 * UG, 100.0)):
        m = TriadAllan("x", np.zeros(3), tri.bias_instability, tri.bias_correlation_time,
                       np.zeros(3))
        a = m.adev(tau)
        k = np.argmax(a, axis=1)
        assert tau[k] == pytest.approx(np.full(3, tf), rel=5e-4)   # the grid: 4.6e-4
        assert a[np.arange(3), k] == pytest.approx(np.full(3, floor), rel=1e-7)


def test_datasheet_entry_errors():
    with pytest.raises(DesignError, match="bias_instability_tau"):
        load_design(None, ["imu.gyro.datasheet.bias_instability=0.003 deg/h"])
    with pytest.raises(DesignError, match="not both"):
        load_design(None, ["imu.gyro.datasheet.bias_instability=0.003 deg/h",
                           "imu.gyro.datasheet.bias_instability_tau=400 s",
                           "imu.gyro.bias_instability=0.002 deg/h"])
    with pytest.raises(DesignError, match="set imu.accel.datasheet.bias_instability"):
        load_design(None, ["imu.accel.datasheet.bias_instability_tau=40 s"])
    with pytest.raises(DesignError, match="imu.gyro.rrw"):
        load_design(None, ["imu.gyro.rrw=11 deg/h/sqrt(h)"])          # above its hi
    with pytest.raises(DesignError, match="rate random walk"):
        load_design(None, ["imu.gyro.rrw=0.1 deg/h"])                 # wrong dimension


# ------------------------------------------------------------------ the estimator

def test_overlapping_estimator_equals_allantools():
    rng = np.random.default_rng(3)
    y = np.cumsum(rng.standard_normal(20000)) * 1e-3 + rng.standard_normal(20000)
    m = np.array([1, 2, 7, 50, 333, 3000])
    taus, ad, _, _ = allantools.oadev(y, rate=10.0, data_type="freq", taus=m * 0.1)
    assert taus == pytest.approx(m * 0.1)
    assert overlapping_adev(y, 0.1, m) == pytest.approx(ad, rel=1e-10)


# ------------------------------------------------------------------ simulated sensors

def _local_alpha(model, tau):
    """The power-law FM noise type alpha (0 white, -1 flicker-like, -2 random walk) of the
    model curve at tau: from its local log-log slope mu of the Allan variance,
    alpha = -mu - 1, rounded to the nearest of 0, -1, -2."""
    t = np.array([tau / 1.1, tau * 1.1])
    v = model.avar(t).mean(axis=0)
    mu = math.log(v[1] / v[0]) / math.log(1.21)
    return int(min(0, max(-2, round(-mu - 1))))


@pytest.fixture(scope="module")
def simulated_output():
    """4 h of the product's own error injection (ImuErrors.stream, as the nonlinear
    simulation uses it), stationary (zero true increments), 10 Hz, seed 7, noise terms only:
    ARW 0.01 deg/sqrt(h), GM 0.01 deg/h for 300 s, RRW 0.05 deg/h/sqrt(h) on the gyros;
    VRW 0.02 m/s/sqrt(h), GM 20 ug for 200 s, RRW 30 ug/sqrt(h) on the accelerometers."""
    dt, hours = 0.1, 4.0
    n = int(hours * 3600 / dt)
    g = dict(white=0.01 * ARW_DEG_PER_SQRT_H, s=0.01 * DEG_PER_H, T=300.0,
             K=0.05 * RRW_DEG_PER_H_SQRT_H)
    a = dict(white=0.02 / 60.0, s=20 * UG, T=200.0, K=30 * RRW_UG_PER_SQRT_H)
    e = ImuErrors(gyro_noise=np.full(3, g["white"]), gyro_gm_sigma=np.full(3, g["s"]),
                  gyro_gm_tau=np.full(3, g["T"]), gyro_rrw=np.full(3, g["K"]),
                  accel_noise=np.full(3, a["white"]), accel_gm_sigma=np.full(3, a["s"]),
                  accel_gm_tau=np.full(3, a["T"]), accel_rrw=np.full(3, a["K"]), seed=7)
    zero = np.zeros((n, 3))
    dth, dv = e.stream(n, dt).apply(zero, zero)
    models = {k: TriadAllan(k, np.full(3, p["white"]), np.full(3, p["s"]),
                            np.full(3, p["T"]), np.full(3, p["K"]))
              for k, p in (("gyro", g), ("accel", a))}
    return dt, {"gyro": dth / dt, "accel": dv / dt}, models


@pytest.mark.parametrize("sensor", ["gyro", "accel"])
def test_simulated_sensor_allan_deviation_matches_the_closed_form(simulated_output, sensor):
    """Overlapping ADEV (allantools) of the 3 axes of the simulated output, their mean
    Allan variance, against the model curve at 8 taus from 0.1 s to 1440 s (1/10 of the
    record). Tolerance: the two-sided 99.9 % chi-squared interval of the 3-axis mean, with
    3 x Greenhall's equivalent degrees of freedom for the local noise type of the curve
    (allantools.edf_greenhall). Measured ratios est/model: 0.999-1.03 up to 250 s, 0.93-1.13
    beyond, all inside their intervals (edf about 2e5 at 0.1 s, 40 at 1440 s)."""
    dt, rates, models = simulated_output
    y, model = rates[sensor], models[sensor]
    n = y.shape[0]
    m = np.array([1, 5, 30, 100, 400, 1057, 2525, 14399])
    taus = m * dt
    avar = np.zeros(m.size)
    for ax in range(3):
        t_at, ad, _, _ = allantools.oadev(y[:, ax], rate=1 / dt, data_type="freq",
                                          taus=taus)
        assert t_at == pytest.approx(taus)
        avar += ad ** 2 / 3
    want = model.avar(taus).mean(axis=0)
    p = 1e-3
    for k, (mk, tau) in enumerate(zip(m, taus)):
        edf = 3 * allantools.edf_greenhall(alpha=_local_alpha(model, tau), d=2, m=int(mk),
                                           N=n, overlapping=True, modified=False)
        lo = avar[k] * edf / stats.chi2.ppf(1 - p / 2, edf)
        hi = avar[k] * edf / stats.chi2.ppf(p / 2, edf)
        assert lo <= want[k] <= hi, (sensor, tau, math.sqrt(avar[k] / want[k]), edf)


def test_imu_allan_of_a_grade():
    """The model of the default grade (no RRW): ARW asymptote at tau = 1 h is the ARW in
    deg/sqrt(h) read in deg/h, and the curve's minimum lies near the GM peak."""
    spec = ImuSpec.from_design(load_design(None))
    g = imu_allan(spec)["gyro"]
    asym = g.asymptotes([3600.0])["white"][:, 0]
    assert asym / DEG_PER_H == pytest.approx(spec.gyro.noise_density / ARW_DEG_PER_SQRT_H)
    floor, tf = g.floor()
    assert floor == pytest.approx(GM_PEAK * spec.gyro.bias_instability)
    vmin, _ = g.minimum()
    assert np.all(vmin <= g.adev(tf).diagonal())


# ------------------------------------------------------------------ the error model

def _rrw_engine(K_g=(0, 0, 0), K_a=(0, 0, 0), T=600.0, h=1.0, lat=math.radians(45)):
    from insdesign.analyses.covariance import propagate_covariance
    from insdesign.models.error_model.engine import discretize
    from insdesign.models.error_model.layout import ErrorStateLayout
    from insdesign.models.rotation import NoRotation
    layout = ErrorStateLayout(terms=("rate-random-walk",), vertical="free")
    noise = {"vrw": np.zeros(3), "arw": np.zeros(3), "gm_sigma_a": np.zeros(3),
             "gm_sigma_g": np.zeros(3), "rrw_a": np.asarray(K_a, float),
             "rrw_g": np.asarray(K_g, float)}
    t = np.arange(int(T / h) + 1) * h
    disc = discretize(t, NoRotation("z"), lat=lat, layout=layout, noise=noise)
    P, _ = propagate_covariance(disc, np.zeros((9, 9)), np.zeros(6))
    return t, P, layout


def test_covariance_of_a_vertical_gyro_rrw_is_k2_t3_over_3():
    """Stationary, level, heading 0 (sensor z = up): phi_U = -int b dt with b = K W(t), so
    var(phi_U) = K^2 t^3 / 3 (Earth-rate coupling through the tilts is of order
    (Omega t)^2 = 1.9e-3 at 600 s). Measured: -2.0e-4 relative at 600 s."""
    K = 0.05 * RRW_DEG_PER_H_SQRT_H
    t, P, layout = _rrw_engine(K_g=(0, 0, K))
    i = layout.index("phiU")
    want = K * K * t[-1] ** 3 / 3
    assert P[-1, i, i] == pytest.approx(want, rel=5e-4)


def test_covariance_of_an_accel_rrw_is_k2_t5_over_20():
    """Stationary, sensor x = east: dE'' = b_E with b = K W(t), so var(dE) = K^2 t^5 / 20
    for t << the Schuler period (the coupling -g phi is of order (omega_s t)^2 = 5.5e-3 at
    60 s, times a small factor). Measured: -7.4e-4 relative at 60 s."""
    K = 30 * RRW_UG_PER_SQRT_H
    t, P, layout = _rrw_engine(K_a=(K, 0, 0), T=60.0, h=0.5)
    i = layout.index("dE")
    want = K * K * t[-1] ** 5 / 20
    assert P[-1, i, i] == pytest.approx(want, rel=2e-3)


def test_linear_monte_carlo_matches_the_covariance_of_rrw():
    """Rate random walks only (gyro 0.2 deg/h/sqrt(h), accel 100 ug/sqrt(h)), stationary,
    sinusoidal law, perfect alignment, 1 h: 1000 seeded runs of the linear model against the
    covariance. Tolerance: the two-sided 99.9 % chi-squared interval of a sample variance
    of 1000 zero-mean runs (0.86 .. 1.15 of the variance) on each of dE, dN, phiU (2000
    runs of seeds 1 and 2 gave 0.98 .. 1.07). Measured ratios:
    within 0.92 .. 1.07."""
    from insdesign.analyses.covariance import covariance_analysis
    from insdesign.analyses.montecarlo import monte_carlo
    d = load_design(None, ["mission.profile=stationary", "mission.duration=1 h",
                           "alignment.mode=perfect", "imu.gyro.rrw=0.2 deg/h/sqrt(h)",
                           "imu.accel.rrw=100 ug/sqrt(h)", "imu.gyro.arw=0 deg/sqrt(h)",
                           "imu.accel.vrw=0 m/s/sqrt(h)"])
    terms = ("rate-random-walk",)
    cov = covariance_analysis(d, terms=terms)
    runs = 1000
    mc = monte_carlo(d, runs=runs, terms=terms, record_times=[3600.0])
    p = 1e-3
    lo, hi = (stats.chi2.ppf(q, runs) / runs for q in (p / 2, 1 - p / 2))
    for name in ("dE", "dN", "phiU"):
        i = cov.state_names.index(name)
        v_mc = float(np.mean(mc.errors[:, -1, i] ** 2))     # zero-mean errors
        ratio = v_mc / cov.P_nav[-1, i, i]
        assert lo <= ratio <= hi, (name, ratio)


# ------------------------------------------------------------------ the plot

def test_allan_plot_and_report_figure():
    """The plot: two log-log panels with their units, one curve per axis group and the
    term asymptotes; the design section carries the figure and the numbers with units."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from insdesign.presentation.allan import plot_allan
    from insdesign.reporting.document import FigureBlock
    from insdesign.reporting.sections.design import design_section
    d = load_design(None, ["imu.gyro.rrw=0.001 deg/h/sqrt(h)",
                           'imu.gyro.arw=["0.005 deg/sqrt(h)", "0.005 deg/sqrt(h)", '
                           '"0.01 deg/sqrt(h)"]'])
    models = imu_allan(ImuSpec.from_design(d))
    fig = plot_allan(models)
    g, a = fig.axes
    assert g.get_xscale() == "log" and g.get_yscale() == "log"
    assert "deg/h" in g.get_ylabel() and "ug" in a.get_ylabel()
    assert "[s]" in g.get_xlabel()
    labels = [ln.get_label() for ln in g.get_lines()]
    assert "gyro xy" in labels and "gyro z" in labels
    assert "rate random walk K sqrt(tau/3)" in labels
    # the white asymptote of the z gyro at tau = 1 h is its ARW in deg/sqrt(h), in deg/h
    z = next(ln for ln in g.get_lines() if ln.get_label() == "gyro z")
    tz, yz = z.get_data()
    k = int(np.argmin(np.abs(np.log(tz / 3600.0))))
    assert yz[k] == pytest.approx(models["gyro"].adev(tz[k])[2, 0] / DEG_PER_H)
    plt.close(fig)
    # a triad without noise: a panel that says so (and no log-scale warning)
    import warnings
    z3 = np.zeros(3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = plot_allan({"accel": TriadAllan("accel", z3, z3, np.full(3, 60.0), z3)})
    assert "no noise terms specified" in [t.get_text() for t in fig.axes[0].texts]
    plt.close(fig)

    class Ctx:
        def try_get(self, name):
            return None, None
    s = design_section(d, Ctx())
    figs = [b for b in s.blocks if isinstance(b, FigureBlock)]
    assert len(figs) == 1 and "Allan deviation" in figs[0].caption
    f = plt.figure()
    figs[0].draw(f, (0.1, 0.1, 0.8, 0.8))
    assert len(f.axes) == 2
    plt.close(f)
    assert s.units["allan_gyro_rrw"] == "rad/s/sqrt(s)"
    assert s.numbers["allan_gyro_rrw"] == pytest.approx([0.001 * RRW_DEG_PER_H_SQRT_H] * 3)


def test_check_json_and_text_give_the_sensor_noise():
    """``insdesign check``: the noise terms with their Allan floors, SI with units in the
    JSON, datasheet units in the text (comment lines: the text still loads back)."""
    from insdesign.cli.check import check
    d = load_design(None, ["imu.gyro.datasheet.bias_instability=0.003 deg/h",
                           "imu.gyro.datasheet.bias_instability_tau=400 s",
                           "imu.accel.rrw=5 ug/sqrt(h)"])
    res = check(d, None)
    g = res.data["sensor_noise"]["gyro"]
    assert g["allan_floor"] == pytest.approx([0.003 * DEG_PER_H] * 3)
    assert g["allan_floor_tau"] == pytest.approx([400.0] * 3)
    assert res.data["sensor_noise"]["accel"]["rrw"] == pytest.approx([5 * RRW_UG_PER_SQRT_H] * 3)
    units = res.data["units"]["sensor_noise"]
    for k in ("gyro", "accel"):
        assert set(units[k]) == set(res.data["sensor_noise"][k])
    assert units["accel"]["rrw"] == "m/s^2/sqrt(s)"
    assert "bias instability 0.003 deg/h at 400 s" in res.text
    assert "rate random walk 5 ug/sqrt(h)" in res.text


def _rrw_design(*extra):
    return load_design(None, ["mission.profile=stationary", "mission.duration=2 h",
                              "imu.gyro.rrw=0.01 deg/h/sqrt(h)",
                              "imu.accel.rrw=10 ug/sqrt(h)", *extra])


def test_gyrocompass_leaves_the_walk_at_k_sqrt_t_and_a_consistent_joint_covariance():
    """After a gyrocompass of T = alignment.duration the walks have sigma K sqrt(T), and
    the mission's initial joint covariance [[P_nn, P_nz], [P_zn, diag(sigma^2)]] is positive
    semi-definite (measured smallest eigenvalue of its correlation form: 1.8e-3)."""
    from insdesign.analyses.alignment import align
    d = _rrw_design("alignment.mode=gyrocompass")
    al = align(d)
    T = float(d.alignment.duration)
    i = al.sensor_names.index("rwg_x")
    assert al.sensor_sigma[i] == pytest.approx(0.01 * RRW_DEG_PER_H_SQRT_H * math.sqrt(T))
    i = al.sensor_names.index("rwa_z")
    assert al.sensor_sigma[i] == pytest.approx(10 * RRW_UG_PER_SQRT_H * math.sqrt(T))
    s = al.sensor_sigma
    keep = s > 0
    J = np.block([[al.P_nav, al.P_nz[:, keep]], [al.P_nz[:, keep].T, np.diag(s[keep] ** 2)]])
    dinv = 1 / np.sqrt(np.diag(J))
    assert np.linalg.eigvalsh(J * dinv[:, None] * dinv[None, :]).min() > -1e-9


@pytest.mark.parametrize("mode", ["perfect", "gyrocompass"])
def test_budget_gives_the_rrw_its_own_source_and_still_sums_to_the_total(mode):
    """Measured: the contributions sum to the total to 7e-13 (perfect) and 2e-13
    (gyrocompass) of the final east variance."""
    from insdesign.analyses.budget import error_budget
    b = error_budget(_rrw_design(f"alignment.mode={mode}"))
    assert "rate-random-walk" in b.source
    assert {"rwg_x", "rwa_y"} <= set(b.names)
    iE = b.state_names.index("dE")
    err = np.max(np.abs(b.var.sum(0)[:, iE] - b.P_total[:, iE, iE]))
    assert err < 1e-9 * b.P_total[-1, iE, iE]
    rw = [k for k, s in enumerate(b.source) if s == "rate-random-walk"]
    assert b.var[rw, -1, iE].sum() > 0


@pytest.mark.parametrize("triad, rel", [("gyro", 1e-5), ("accel", 1e-3)])
def test_objective_rrw_term_agrees_with_the_covariance_analysis(triad, rel):
    """The optimiser's RRW term (insdesign.analyses.objective.bias_walk) against the covariance
    analysis, RRW only (white noise off), stationary sinusoid, 2 h, final statistic.
    Measured: 1.6e-6 (gyro), 3.6e-4 (accel: the objective's step model)."""
    from insdesign.analyses.covariance import covariance_analysis
    from insdesign.analyses.objective import NavigationObjective
    from insdesign.models.rotation import law_from_design
    key = {"gyro": "imu.gyro.rrw=0.01 deg/h/sqrt(h)", "accel": "imu.accel.rrw=100 ug/sqrt(h)"}
    d = load_design(None, [key[triad], "mission.duration=2 h", "alignment.mode=perfect",
                           "mission.profile=stationary", "imu.gyro.arw=0 deg/sqrt(h)",
                           "imu.accel.vrw=0 m/s/sqrt(h)"])
    law = law_from_design(d)
    c = covariance_analysis(d, law=law, terms=("rate-random-walk",))
    iE, iN = c.state_names.index("dE"), c.state_names.index("dN")
    want = math.sqrt(c.P_nav[-1, iE, iE] + c.P_nav[-1, iN, iN])
    ob = NavigationObjective(d, sources=[f"{triad}.rrw"], kind="final", phases=1)
    assert ob.term_names == (f"{triad}.rrw",)
    assert ob.sigma(law) == pytest.approx(want, rel=rel)


def test_nonlinear_simulation_matches_the_covariance_of_rrw():
    """Linear against nonlinear: 200 seeded runs of the nonlinear SINS (the product's RRW
    injection, 10 Hz, stationary, sinusoidal law, perfect alignment, 30 min; gyro RRW
    1 deg/h/sqrt(h), accel RRW 300 ug/sqrt(h), nothing else) against the covariance of the
    rate-random-walk states. Tolerance: the two-sided 99.9 % chi-squared interval of a
    zero-mean sample variance of 200 runs (0.70 .. 1.36). Measured ratios: dE 0.95, dN 0.96,
    phiE 1.11, phiN 1.19, phiU 1.00 (horizontal sigma about 430 m)."""
    from insdesign.analyses.covariance import covariance_analysis
    from insdesign.analyses.simulation import simulate
    d = load_design(None, ["mission.profile=stationary", "mission.duration=30 min",
                           "alignment.mode=perfect", "imu.rate=10 Hz",
                           "imu.gyro.rrw=1 deg/h/sqrt(h)", "imu.accel.rrw=300 ug/sqrt(h)",
                           "imu.gyro.arw=0 deg/sqrt(h)", "imu.accel.vrw=0 m/s/sqrt(h)"])
    spec = ImuSpec.from_design(d)
    cov = covariance_analysis(d, terms=("rate-random-walk",))
    runs = 200
    pos, att = [], []
    for s in range(runs):
        r = simulate(d, errors=ImuErrors(gyro_rrw=spec.gyro.rate_random_walk,
                                         accel_rrw=spec.accel.rate_random_walk, seed=s),
                     seed=s, output_step=60.0)
        assert r.t[-1] == pytest.approx(1800.0)
        pos.append(r.position_error_n[-1])
        att.append(r.attitude_error_n[-1])
    pos, att = np.array(pos), np.array(att)
    p = 1e-3
    lo, hi = (stats.chi2.ppf(q, runs) / runs for q in (p / 2, 1 - p / 2))
    for k, name in enumerate(("dE", "dN")):
        i = cov.state_names.index(name)
        assert lo <= np.mean(pos[:, k] ** 2) / cov.P_nav[-1, i, i] <= hi, name
    for k, name in enumerate(("phiE", "phiN", "phiU")):
        i = cov.state_names.index(name)
        assert lo <= np.mean(att[:, k] ** 2) / cov.P_nav[-1, i, i] <= hi, name

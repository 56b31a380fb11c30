"""The error budget: the contributions sum to the covariance exactly, one contribution
against an independent run with only that source on, the vertical gyro bias against its
closed form, the engine's split process noise, the groupings and what the CLI shows."""

import io
import json
import math
from contextlib import redirect_stderr, redirect_stdout

import numpy as np
import pytest

from insdesign import cli
from insdesign.analyses.budget import error_budget
from insdesign.analyses.budget_result import SOURCES, BudgetResult
from insdesign.analyses.covariance import covariance_analysis
from insdesign.api import load_design
from insdesign.core import earth
from insdesign.core.errors import ArgumentError
from insdesign.core.format import fmt, fmt_pct
from insdesign.core.statistics import cep_from_covariance
from insdesign.models.error_model.engine import discretize, noise_densities
from insdesign.models.error_model.layout import ErrorStateLayout
from insdesign.models.imu.spec import ImuSpec
from insdesign.models.rotation import law_from_design
from insdesign.models.trajectory import build_trajectory
from insdesign.presentation.budget import dominant_text, group_label, term_label

#: every error of the IMU off (a test switches on what it needs)
ZERO = {"imu.gyro.bias": "0 deg/h", "imu.accel.bias": "0 ug",
        "imu.gyro.bias_instability": "0 deg/h", "imu.accel.bias_instability": "0 ug",
        "imu.gyro.arw": "0 deg/sqrt(h)", "imu.accel.vrw": "0 m/s/sqrt(h)",
        "imu.gyro.scale_factor": "0 ppm", "imu.accel.scale_factor": "0 ppm",
        "imu.gyro.scale_factor_asymmetry": "0 ppm", "imu.gyro.misalignment": "0 arcsec",
        "imu.accel.misalignment": "0 arcsec", "imu.angle_sensor.bias": "0 arcsec",
        "imu.angle_sensor.noise": "0 arcsec"}
SHORT_FLIGHT = ["mission.duration=40 min",
                'mission.segments=[{kind = "straight", duration = "10 min"}, '
                '{kind = "turn", duration = "60 s", heading_change = "90 deg"}]']


def only(**on):
    """Overrides that switch every IMU error off except those given (key -> value)."""
    keys = {**ZERO, **{f"imu.{k.replace('__', '.')}": v for k, v in on.items()}}
    return [f"{k}={json.dumps(v) if isinstance(v, list) else v}" for k, v in keys.items()]


CASES = {
    "flight-gyrocompass": SHORT_FLIGHT,
    "flight-perfect": SHORT_FLIGHT + ["alignment.mode=perfect"],
    "stationary-rotating-alignment": ["mission.profile=stationary", "mission.duration=1 h",
                                      "alignment.rotation=law"],
    "stationary-given-vertical-none": ["mission.profile=stationary", "mission.duration=1 h",
                                       "analysis.vertical_channel=none",
                                       "alignment.mode=given", "alignment.tilt=1 arcmin",
                                       "alignment.heading=5 arcmin"],
    "gyro-arw-anisotropic": ["mission.profile=stationary", "mission.duration=30 min",
                             'imu.gyro.arw=["0.005 deg/sqrt(h)", "0.002 deg/sqrt(h)", '
                             '"0.01 deg/sqrt(h)"]'],
}


# ------------------------------------------------------------------ exact additivity

@pytest.mark.parametrize("case", CASES.values(), ids=CASES.keys())
def test_contributions_sum_to_the_total_covariance_at_every_output_time(case):
    d = load_design(None, case)
    b = error_budget(d, full=True)
    cov = covariance_analysis(d)
    np.testing.assert_array_equal(b.P_total, cov.P_nav)      # the same propagation
    S = b.P.sum(axis=0)
    dg = np.sqrt(np.diagonal(b.P_total, axis1=1, axis2=2))
    scale = dg[:, :, None] * dg[:, None, :]
    assert np.all(np.abs(S - b.P_total) <= 1e-9 * scale + 1e-300)
    # the quantities that add, and the heading output with the angle sensor
    for what in ("horizontal", "velocity", "heading", "phiE"):
        parts, total = b.quantity(what)
        np.testing.assert_allclose(parts.sum(axis=0)[1:], total[1:], rtol=1e-9)
    np.testing.assert_allclose(np.sqrt(b.heading_var_total), cov.body_attitude_sigma[:, 2],
                               rtol=1e-12)
    assert b.final_cep == pytest.approx(cov.final_cep, rel=1e-12)
    for by in ("source", "axis", "term"):
        assert sum(b.shares("horizontal", by).values()) == pytest.approx(1.0, rel=1e-9)
    # every term (both phases) is a covariance: non-negative variances (a phase alone
    # may be negative: the alignment cancels a sensor error of a block that does not turn)
    floor = -1e-9 * np.diagonal(b.P_total, axis1=1, axis2=2)
    for g, idx in b.groups("term").items():
        assert np.all(b.var[idx].sum(axis=0) >= floor), g
    # the phases of each source add up to it, and the source x phase table to one
    rows = b.phase_table("source")
    assert sum(r["alignment_share"] + r["mission_share"] for r in rows) == pytest.approx(
        1.0, rel=1e-9)
    for r in rows:
        assert r["share"] == pytest.approx(b.shares()[r["group"]], rel=1e-12, abs=1e-15)


def test_engine_split_process_noise_sums_to_the_whole():
    """``discretize(split_noise=True)``: the white noise of each input and the Gauss-Markov
    driving noise of each state add up to the step's ``Qnn`` (flight, stationary
    isotropic and anisotropic, and the 7-state model)."""
    for over in ([], ["mission.profile=stationary"],
                 ["mission.profile=stationary", 'imu.accel.vrw=["0.01 m/s/sqrt(h)", '
                  '"0.02 m/s/sqrt(h)", "0.01 m/s/sqrt(h)"]'],
                 ["analysis.vertical_channel=none"]):
        d = load_design(None, over)
        spec, law = ImuSpec.from_design(d), law_from_design(d)
        lay = ErrorStateLayout.from_spec(spec, None, d.analysis.vertical_channel, 1)
        disc = discretize(np.arange(0.0, 241.0), law, build_trajectory(d), layout=lay,
                          noise=noise_densities(spec), split_noise=True, attitude=False)
        total = disc.Qw.sum(axis=1)
        for c in np.flatnonzero(disc.gm_weight):
            total = total + disc.gm_noise(c)
        scale = np.abs(disc.Qnn).max()
        np.testing.assert_allclose(np.broadcast_to(total, disc.Qnn.shape), disc.Qnn,
                                   rtol=0, atol=1e-14 * scale)
        plain = discretize(np.arange(0.0, 241.0), law, build_trajectory(d), layout=lay,
                           noise=noise_densities(spec), attitude=False)
        np.testing.assert_array_equal(plain.Qnn, disc.Qnn)     # split changes nothing
        assert plain.Qw is None


# ------------------------------------------------------------------ independent runs

@pytest.mark.parametrize("term, on", [
    ("bg_x", {"gyro__bias": ["0.05 deg/h", "0 deg/h", "0 deg/h"]}),
    ("arw_y", {"gyro__arw": ["0 deg/sqrt(h)", "0.005 deg/sqrt(h)", "0 deg/sqrt(h)"]}),
    ("gmg_z", {"gyro__bias_instability": ["0 deg/h", "0 deg/h", "0.005 deg/h"]}),
    ("sfa_y", {"accel__scale_factor": ["0 ppm", "100 ppm", "0 ppm"]}),
    ("mg_xz", {"gyro__misalignment": ["10 arcsec", "0 arcsec", "0 arcsec"]}),
], ids=["gyro-bias-x", "arw-y", "gauss-markov-z", "accel-scale-factor-y",
        "gyro-misalignment-xz"])
def test_a_contribution_equals_an_independent_run_with_only_that_source(term, on):
    """With a perfect (or given) alignment a source's contribution is what a covariance
    analysis with that source alone gives. (A misalignment value of an axis is the sigma
    of both its angles; the run with it alone has both, so the budget's two terms are
    summed.)"""
    base = SHORT_FLIGHT + ["alignment.mode=perfect"]
    b = error_budget(load_design(None, base), full=True)
    alone = covariance_analysis(load_design(None, base + only(**on)))
    names = [term] if not term.startswith("mg_") else ["mg_xy", "mg_xz"]
    P = sum(b.P[b.names.index(n)] for n in names)
    dg = np.sqrt(np.diagonal(alone.P_nav, axis1=1, axis2=2))
    assert np.all(np.abs(P[1:] - alone.P_nav[1:]) <= 1e-9 * (dg * dg.max(axis=1)[:, None]
                                                                )[1:, :, None])


def test_the_vertical_gyro_bias_term_against_its_closed_form():
    """At rest, a vertical gyro bias eps turns the heading at eps and, through the Earth
    rate, tilts the level axes: the north position error grows as ``R Omega cos(L) eps
    t^2 / 2``. With the known corrections for what that leading term leaves out (the
    Earth-rate rotation of the drift and the Schuler transient),
    ``R eps cos L [(1 - cos Omega t) / Omega - Omega (1 - cos w_s t) / w_s^2]``, it
    holds to 0.6 % over 3 h; the leading term alone holds to 2 % at one Schuler period,
    where the transient vanishes (it leaves out (Omega t)^2 / 12 = 1.1 % there). The term
    is read from the budget of the whole IMU (perfect alignment, no rotation, heading 0
    so that z is up)."""
    d = load_design(None, ["mission.profile=stationary", "alignment.mode=perfect",
                           "rotation.law=none", "mission.heading=0 deg",
                           "mission.altitude=0 m", "analysis.output_step=60 s"])
    b = error_budget(d)
    eps = float(ImuSpec.from_design(d).gyro.bias[2])
    L = float(d.mission.latitude)
    rm, rn = earth.principal_radii(L, 0.0)
    R = math.sqrt(rm * rn)
    W = earth.RATE
    ws = 2 * math.pi / float(earth.schuler_period(L, 0.0))
    sN = np.sqrt(b.var[b.names.index("bg_z"), :, b.state_names.index("dN")])
    t = b.t
    full = R * eps * math.cos(L) * ((1 - np.cos(W * t)) / W - W * (1 - np.cos(ws * t)) / ws ** 2)
    sel = t >= 600
    np.testing.assert_allclose(sN[sel], full[sel], rtol=6e-3)
    k = np.argmin(np.abs(t - 2 * math.pi / ws))
    assert sN[k] == pytest.approx(R * W * math.cos(L) * eps * t[k] ** 2 / 2, rel=0.02)


# ------------------------------------------------------------------ groups and words

def test_groups_shares_and_cep():
    d = load_design(None, SHORT_FLIGHT)
    b = error_budget(d)
    by_source = b.groups("source")
    assert list(by_source) == [s for s in SOURCES if s in by_source]
    assert set(i for g in by_source.values() for i in g) == set(range(len(b.names)))
    axis = b.groups("axis")
    assert {"gyro x", "accel z", "prior", "zupt"} <= set(axis)
    assert set(b.groups("phase")) == {"alignment", "mission"}
    assert all(b.sensor[i] == "gyro" and b.axis[i] == "x" for i in axis["gyro x"])
    g, share = b.dominant("source")
    assert share == max(b.shares("horizontal", "source").values())
    # CEP alone and without, from the 2x2 sums
    rows = {r["group"]: r for r in b.table("source")}
    iE, iN = b.state_names.index("dE"), b.state_names.index("dN")
    idx = by_source["bias"]
    P2 = np.array([[b.var[idx, -1, iE].sum(), b.cov_EN[idx, -1].sum()],
                   [b.cov_EN[idx, -1].sum(), b.var[idx, -1, iN].sum()]])
    assert rows["bias"]["cep_alone"] == pytest.approx(float(cep_from_covariance(P2)))
    tot = b.P_total[-1][np.ix_([iE, iN], [iE, iN])]
    assert rows["bias"]["cep_without"] == pytest.approx(float(cep_from_covariance(tot - P2)))
    assert rows["bias"]["horizontal_sigma"] == pytest.approx(math.sqrt(P2[0, 0] + P2[1, 1]))
    # the one line "what dominates", made from the numbers
    top = max((n for n, s in zip(b.names, b.source) if s == g),
              key=lambda n: b.shares("horizontal", "term")[n])
    # the dominant source's own sigma (the root of its variance), not the total's
    own = math.sqrt(b.grouped("horizontal", "source")[g][-1])
    assert b.group_sigma(g) == pytest.approx(own, rel=1e-12)
    row = next(r for r in b.phase_table() if r["group"] == g)
    assert dominant_text(b) == (
        f"What dominates: {group_label(g, 'source')}, {fmt_pct(share)} of the horizontal "
        f"position variance at the end (its own sigma {fmt(own, 'nmi')}, of a total "
        f"{fmt(b.final_horizontal_sigma, 'nmi')}); {fmt_pct(row['alignment_share'])} "
        f"through the alignment, {fmt_pct(row['mission_share'])} in the mission; "
        f"the largest single term is {term_label(top)} "
        f"({fmt_pct(b.shares('horizontal', 'term')[top])}).")
    assert term_label("mg_xz") == "gyro x misalignment (about z)"
    assert term_label("vrw_y") == "accelerometer y VRW"


def test_bad_arguments_name_what_is_accepted():
    b = error_budget(load_design(None, ["mission.profile=stationary",
                                        "mission.duration=10 min"]))
    with pytest.raises(ArgumentError, match="by must be one of source, axis, term, phase"):
        b.groups("sensor")
    with pytest.raises(ArgumentError, match="unknown budget quantity 'tilt'"):
        b.quantity("tilt")


def test_budget_table_export_and_plot(tmp_path):
    import matplotlib.pyplot as plt

    from insdesign.core.tables import read_table
    b = error_budget(load_design(None, ["mission.profile=stationary",
                                        "mission.duration=20 min"]))
    assert isinstance(b, BudgetResult)
    cols, units = read_table(b.export(tmp_path / "budget.csv"))
    parts = [cols[f"horizontal_variance_{g}"] for g in b.groups("source")]
    np.testing.assert_allclose(np.sum(parts, axis=0), cols["horizontal_variance_total"],
                               rtol=1e-9, atol=1e-12)
    assert units["horizontal_variance_bias"] == "m^2"
    fig = b.plot(labels={"bias": "turn-on bias"}, kind="time")
    axes = fig.axes
    assert axes[0].get_ylabel() == "horizontal position variance [nmi^2]"
    assert axes[1].get_ylabel() == "heading variance [arcmin^2]"
    assert "turn-on bias" in [t.get_text() for t in axes[0].get_legend().get_texts()]
    # the stack's top is the total, in nmi^2
    top = sum(c.get_paths()[0].vertices[:, 1].max() for c in axes[0].collections[-1:])
    assert top == pytest.approx(b.quantity("horizontal")[1].max() / 1852 ** 2, rel=1e-6)
    plt.close("all")


def test_cli_budget_json_is_the_budget_and_the_text_its_table():
    argv = ["budget", "-q", "--set", "mission.profile=stationary", "--set",
            "mission.duration=30 min"]
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = cli.main(argv + ["--json"])
    assert code == 0
    data = json.loads(out.getvalue())
    b = error_budget(load_design(None, ["mission.profile=stationary",
                                        "mission.duration=30 min"]))
    assert data["final_cep"] == pytest.approx(b.final_cep, rel=1e-12)
    assert data["dominant"]["source"] == b.dominant("source")[0]
    assert [r["group"] for r in data["by_source"]] == list(b.groups("source"))
    assert data["units"]["heading_sigma"] == "rad" and data["warnings"] == []
    assert data["settings"]["initial_alignment"].startswith("stationary gyrocompass")
    out = io.StringIO()
    with redirect_stdout(out), redirect_stderr(io.StringIO()):
        assert cli.main(argv) == 0
    lines = out.getvalue().splitlines()
    assert lines[4] == dominant_text(b)
    row = next(r for r in data["by_source"] if r["group"] == "bias")
    bias_line = next(x for x in lines if x.startswith("turn-on bias "))
    assert bias_line.split()[2] == format(row["horizontal_sigma"] / 1852, ".4g")


def test_a_covariance_beyond_the_small_angle_range_is_a_warning_not_a_number():
    """The tactical-grade IMU on the default 3-h flight reaches a 4.2 deg attitude sigma:
    covariance and budget warn on stderr and in the JSON (code linear_model), worded from
    the numbers in the result's settings; the default design does not."""
    from insdesign.analyses.covariance import SMALL_ANGLE_LIMIT
    from insdesign.presentation.covariance import validity_warnings
    cov = covariance_analysis(load_design(None, ["imu.grade=tactical"]))
    lm = cov.settings["linear_model"]
    k = cov.state_names.index("phiE")
    assert lm["max_attitude_sigma"] == pytest.approx(cov.sigma[:, k:k + 3].max())
    assert lm["small_angle"] is False and lm["limit"] == SMALL_ANGLE_LIMIT
    (text,) = validity_warnings(cov.settings)
    assert text.startswith(f"the attitude sigma reaches "
                           f"{fmt(lm['max_attitude_sigma'], 'deg')}, beyond the small-angle "
                           f"range of the linear error model (3 deg)")
    for command in ("covariance", "budget"):
        out, err = io.StringIO(), io.StringIO()
        with redirect_stdout(out), redirect_stderr(err):
            assert cli.main([command, "--json", "-q", "--set", "imu.grade=tactical"]) == 0
        data = json.loads(out.getvalue())
        assert data["warnings"] == [{"code": "linear_model", "message": text}]
        assert " ".join(err.getvalue().split()) == f"insdesign: warning: {text}"
    assert validity_warnings(covariance_analysis(load_design(None, SHORT_FLIGHT)).settings) \
        == []


# ------------------------------------------------------------------ one source at a time

def _frozen_gain_alignment(d, layout, law, spec_truth, sources):
    """The gyrocompass of ``d`` as a truth model against a filter model, written apart
    from insdesign.analyses.alignment (the classical covariance analysis of a suboptimal filter):
    the filter (SI coordinates, its own loop) runs on the full model of ``d`` and gives
    the gains ``K_k``; the truth has only the errors of ``spec_truth`` (``sources``:
    which of "nav-prior", "sensors", "zupt" are on). With ``X = (x, e)``, ``e = x -
    x_hat``: ``x <- Phi_t x + w``, ``e <- (I - K H)(Phi_f e + (Phi_t - Phi_f) x + w) -
    K v``. (The pair ``(x, x_hat)`` would do as well in exact arithmetic, but loses 5
    digits to the difference of two nearly equal covariances.) Returns the mission's
    initial (P_nav, P_nz, var_z) of the truth: the navigation error ``e_nav`` and the true
    sensor errors ``x_z``, and the filter's own covariance."""
    from insdesign.analyses.alignment import resolve_rotation
    from insdesign.models.rotation import NoRotation
    from insdesign.models.trajectory import stationary_trajectory
    a, m = d.alignment, d.mission
    step = d.analysis.covariance_step
    N = int(round(a.duration / step))
    t = np.arange(N + 1) * step
    traj = stationary_trajectory(m.latitude, m.altitude, t[-1], m.heading, m.longitude)
    law_a = law if resolve_rotation(d, law) == "law" else NoRotation(law.axes[0])
    nn, nz = layout.n_nav, layout.n_sensor
    n = nn + nz

    def model(spec):
        disc = discretize(t, law_a, traj, layout=layout, noise=noise_densities(spec),
                          attitude=False)
        Phi = np.zeros((disc.Bz.shape[0], n, n))
        Phi[:, :nn, :nn] = disc.A[0]
        Phi[:, :nn, nn:] = disc.Bz
        Phi[:, nn:, nn:] = np.diag(disc.d)
        Q = np.zeros_like(Phi)
        Q[:, :nn, :nn] = disc.Qnn
        if disc.Qnz is not None:
            Q[:, :nn, nn:] = disc.Qnz
            Q[:, nn:, :nn] = np.swapaxes(disc.Qnz, 1, 2)
        Q[:, nn:, nn:] = np.diag(disc.Qzz)
        return Phi, Q, disc.index

    nav0 = {"dE": a.position, "dN": a.position, "dU": a.position,
            "dVE": a.velocity_noise, "dVN": a.velocity_noise, "dVU": a.velocity_noise,
            "phiE": a.prior_tilt, "phiN": a.prior_tilt, "phiU": a.prior_heading}
    prior = np.r_[[nav0[x] for x in layout.names[:nn]],
                  layout.initial_sigma(ImuSpec.from_design(d))] ** 2
    truth0 = np.r_[[nav0[x] for x in layout.names[:nn]] if "nav-prior" in sources
                   else np.zeros(nn), layout.initial_sigma(spec_truth)] ** 2
    Phi, Q, index = model(ImuSpec.from_design(d))
    Phit, Qt, index_t = model(spec_truth)
    iv = [layout.names.index(v) for v in ("dVE", "dVN", "dVU")]
    H = np.zeros((3, n))
    H[[0, 1, 2], iv] = 1.0
    R = np.eye(3) * a.velocity_noise ** 2
    Rt = R if "zupt" in sources else 0 * R
    P = np.diag(prior)
    X = np.zeros((2 * n, 2 * n))
    X[:n, :n] = X[n:, n:] = X[:n, n:] = X[n:, :n] = np.diag(truth0)   # x_hat_0 = 0
    I = np.eye(n)
    for k in range(N):
        r, rt = index[k], index_t[k]
        P = Phi[r] @ P @ Phi[r].T + Q[r]
        K = np.linalg.solve(H @ P @ H.T + R, H @ P).T
        P = (I - K @ H) @ P @ (I - K @ H).T + K @ R @ K.T
        IKH = I - K @ H
        F = np.block([[Phit[rt], 0 * I], [IKH @ (Phit[rt] - Phi[r]), IKH @ Phi[r]]])
        G = np.vstack([I, IKH])
        L = np.vstack([0 * K, -K])
        X = F @ X @ F.T + G @ Qt[rt] @ G.T + L @ Rt @ L.T
    T = np.zeros((nn + nz, 2 * n))                 # (e_nav, x_z)
    T[:nn, n:n + nn] = np.eye(nn)
    T[nn:, nn:n] = np.eye(nz)
    J = T @ X @ T.T
    return J[:nn, :nn], J[:nn, nn:], np.diag(J)[nn:], P


def _one_at_a_time(d, keys_on, sources):
    """The final horizontal variance [m^2] with only ``keys_on`` (IMU keys) non-zero in
    truth, through a frozen-gain alignment and a covariance analysis of the mission."""
    from insdesign.analyses.alignment import AlignmentResult
    from insdesign.analyses.mission import mission_setup
    su = mission_setup(d)
    truth = load_design(None, list(d.overrides) + only(**keys_on))
    Pn, Pnz, vz, _ = _frozen_gain_alignment(d, su.layout, su.law,
                                            ImuSpec.from_design(truth), sources)
    nn = su.layout.n_nav
    lay = ErrorStateLayout.from_spec(ImuSpec.from_design(truth), None,
                                     d.analysis.vertical_channel or "baro-damped",
                                     angle_axes=su.layout.angle_axes)
    cols = [su.layout.names[nn:].index(x) for x in lay.names[nn:]]
    al = AlignmentResult("gyrocompass", np.zeros(1), tuple(lay.names[:nn]),
                         tuple(lay.units[:nn]), np.zeros((1, nn)), Pn, Pnz[:, cols],
                         tuple(lay.names[nn:]), np.sqrt(vz[cols]), {"mode": "gyrocompass"})
    res = covariance_analysis(truth, law=su.law, alignment=al)
    return res.final_horizontal_sigma ** 2


#: source -> (the IMU keys it is, which parts of the alignment's truth are on)
ONE_AT_A_TIME = {
    "angle-random-walk": ({"gyro__arw": "0.005 deg/sqrt(h)"}, ("sensors",)),
    "velocity-random-walk": ({"accel__vrw": "0.01 m/s/sqrt(h)"}, ("sensors",)),
    "bias": ({"gyro__bias": "0.05 deg/h", "accel__bias": "100 ug"}, ("sensors",)),
    "gauss-markov": ({"gyro__bias_instability": "0.005 deg/h",
                      "accel__bias_instability": "10 ug"}, ("sensors",)),
    "asymmetry": ({"gyro__scale_factor_asymmetry": "1 ppm"}, ("sensors",)),
    "prior": ({}, ("nav-prior",)),
    "zupt": ({}, ("zupt",)),
}


#: the cases of the default run (about 3 s each); the others are marked slow
_FAST = {("angle-random-walk", "law"), ("angle-random-walk", "none"), ("bias", "law"),
         ("prior", "law"), ("zupt", "none")}


@pytest.mark.parametrize("source, rotation", [
    pytest.param(src, rot, id=f"{src}-{rot}",
                 marks=() if (src, rot) in _FAST else pytest.mark.slow)
    for src in ONE_AT_A_TIME for rot in ("law", "none")])
def test_a_source_share_equals_the_one_at_a_time_run_gyrocompass_included(source, rotation):
    """The budget's share of a source (both phases) equals a run with only that source
    non-zero in truth, the gyrocompass included: the alignment filter keeping the gains
    the full model gives it (a real filter is tuned to the whole IMU, not to the error
    present), then the mission's covariance. The reference is computed apart from the
    budget: a truth-and-estimate propagation of the alignment in SI with its own filter
    loop, and a covariance analysis of a design with only that source's keys. Measured
    agreement 9e-13 relative at worst (all 14 cases); the issue asks for 1 %. On this
    40-min flight the gyro ARW's share is 84 % aligned with the law and 6.8 % held (the
    budget filed most of it under "initial alignment" before the phases)."""
    base = SHORT_FLIGHT + [f"alignment.rotation={rotation}"]
    d = load_design(None, base)
    b = error_budget(d)
    keys, parts = ONE_AT_A_TIME[source]
    ref = _one_at_a_time(d, keys, parts)
    total = b.quantity("horizontal")[1][-1]
    got = b.grouped("horizontal", "source")[source][-1]
    assert got == pytest.approx(ref, rel=1e-10), (got / total, ref / total)
    assert b.shares()[source] == pytest.approx(ref / total, rel=1e-10)


def test_the_ranked_chart_shows_each_source_in_one_colour_with_its_phases():
    """``BudgetResult.plot()`` with the words of the presentation (``ranked_figure``):
    two panels (by source, by sensor axis), ranked, labelled with units; a bar's segments
    add to its share; each source has one colour in both panels; the alignment phase is
    hatched; the tick labels do not overlap. Without words, the codes."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    from insdesign.analyses.budget_result import source_colors
    from insdesign.presentation.budget import ranked_figure
    b = error_budget(load_design(None, ["mission.profile=stationary",
                                        "mission.duration=20 min"]))
    codes = [t.get_text() for t in b.plot().axes[0].get_yticklabels()]
    assert set(codes) <= set(b.source)
    fig = ranked_figure(b)
    ax_s, ax_a = fig.axes[:2]
    assert ax_s.get_title().startswith("by source") and \
        ax_a.get_title().startswith("by sensor axis")
    for ax in (ax_s, ax_a):
        assert ax.get_xlabel().endswith("[%]") and "horizontal position" in ax.get_xlabel()
    labels = [t.get_text() for t in ax_s.get_yticklabels()]
    shares = b.shares("horizontal", "source")
    ranked = [g for g in sorted(shares, key=shares.get, reverse=True) if shares[g] != 0]
    short = {"zero-velocity measurement noise": "ZUPT noise",
             "scale-factor asymmetry": "SF asymmetry"}
    words = [group_label(g, "source") for g in ranked]
    assert labels == [short.get(w, w) for w in words]          # largest first, at the top
    assert list(ax_s.get_yticks()) == sorted(ax_s.get_yticks(), reverse=True)
    # bars: the segments of the top source add to its share, in its colour
    top = ranked[0]
    colour = source_colors(b.source)[top]
    y_top = ax_s.get_yticks()[0]
    segs = [p for p in ax_s.patches if isinstance(p, Rectangle)
            and abs(p.get_y() + p.get_height() / 2 - y_top) < 1e-9]
    assert sum(p.get_width() for p in segs) == pytest.approx(100 * shares[top], rel=1e-9)
    assert all(np.allclose(p.get_facecolor()[:3], colour) for p in segs)
    # one colour per source in both panels, alignment hatched
    cols = {tuple(np.round(p.get_facecolor()[:3], 6)) for p in ax_a.patches}
    assert cols <= {tuple(np.round(c, 6)) for c in source_colors(b.source).values()}
    assert any(p.get_hatch() for p in ax_s.patches) and any(not p.get_hatch()
                                                            for p in ax_s.patches)
    texts = [t.get_text() for t in fig.legends[0].get_texts()] if fig.legends else \
        [t.get_text() for a in fig.axes for t in (a.get_legend().get_texts()
                                                  if a.get_legend() else [])]
    assert "through the alignment" in texts and "in the mission" in texts
    # readable: no two tick labels of a panel overlap
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    for ax in (ax_s, ax_a):
        boxes = [t.get_window_extent(r) for t in ax.get_yticklabels() if t.get_text()]
        assert not any(a.overlaps(c) for i, a in enumerate(boxes) for c in boxes[i + 1:])
        boxes = [t.get_window_extent(r) for t in ax.get_xticklabels() if t.get_text()]
        assert not any(a.overlaps(c) for i, a in enumerate(boxes) for c in boxes[i + 1:])
    plt.close("all")


def test_the_readme_budget_figures_are_the_products():
    """The README's budget paragraph: the output block is the CLI's text of the default
    design (its totals and its "what dominates" line)."""
    from pathlib import Path
    text = " ".join((Path(__file__).resolve().parents[2] / "README.md").read_text().split())
    out = io.StringIO()
    with redirect_stdout(out), redirect_stderr(io.StringIO()):
        assert cli.main(["budget", "-q"]) == 0
    lines = out.getvalue().splitlines()
    assert f"$ insdesign budget -q {lines[3]} {lines[4]} ```" in text


@pytest.mark.slow
def test_the_readme_held_and_perfect_budget_figures_are_the_products():
    """The README's held and perfect-alignment budget figures (two 3-h budgets)."""
    import re
    from pathlib import Path
    text = " ".join((Path(__file__).resolve().parents[2] / "README.md").read_text().split())
    held = error_budget(load_design(None, ["alignment.rotation=none"]))
    src, share = held.dominant()
    m = re.search(r"Held during the alignment, the (.+?) dominates instead \(([\d.]+) %, "
                  r"its own sigma ([\d.]+) nmi\)", text)
    assert m and m.group(1) == group_label(src, "source")
    assert m.group(2) == fmt_pct(share).split()[0]
    assert m.group(3) == fmt(held.group_sigma(src), "nmi").split()[0]
    perfect = error_budget(load_design(None, ["alignment.mode=perfect"]))
    m = re.search(r"With a perfect alignment the vertical gyro's bias dominates \(([\d.]+) %",
                  text)
    term, tshare = perfect.dominant("term")
    assert term == "bg_z" and m.group(1) == fmt_pct(tshare).split()[0]

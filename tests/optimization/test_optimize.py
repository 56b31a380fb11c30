"""The optimiser: every family on its own terms, closed forms, brute-force grids, the
certificate, multipliers against re-solves, honest statuses, infeasibility diagnoses,
Pareto curves, the trade table and the CLI."""

import math
import types

import numpy as np
import pytest

from insdesign import optimization as opt
from insdesign.analyses.objective import NavigationObjective
from insdesign.api import load_design
from insdesign.cli.optimize import optimize as cli_command
from insdesign.core.errors import (
    AnalysisUnavailableError,
    ArgumentError,
    DesignError,
    InfeasibleDesignError,
)
from insdesign.models.limits import load_verdict
from insdesign.models.rotation import NoRotation, Sinusoidal, law_from_design
from insdesign.models.turntable import Turntable, design_motion, sinusoid_peaks
from insdesign.models.turntable_load import turntable_load
from insdesign.optimization import (
    FAMILIES,
    J0_ZERO,
    RotationProblem,
    design_family,
    make_family,
    optimize_rotation,
    pareto_curve,
    relaxed_solve,
    trade_table,
)
from insdesign.optimization.families.base import num_max
from insdesign.presentation.optimum import (
    constraint_rows,
    pareto_status_texts,
    relaxed_text,
    relaxing_buys,
)

DEG = math.pi / 180
HORIZONTAL_BIASES = ['mission.profile=stationary', 'mission.segments=[]',
                     'imu.gyro.bias=["0.05 deg/h","0.05 deg/h","0 deg/h"]',
                     'imu.accel.bias=["100 ug","100 ug","0 ug"]']
#: rate-limited: 20 deg/s at the J0 amplitude gives T >= 43.3 s, torque is ample
RATE_LIMITED = HORIZONTAL_BIASES + ['mission.duration=1 h']
#: torque-limited: 5 kg*m^2 and 0.05 N*m give T >= 109 s, the rate limit is far away
TORQUE_LIMITED = RATE_LIMITED + ['turntable.inertia=5 kg*m^2',
                                 'turntable.max_torque=0.05 N*m',
                                 'turntable.max_rate=200 deg/s']
BIAS_SOURCES = ["gyro.bias", "accel.bias"]
#: a 1-h flight with two turns and a climb, on slip rings
SHORT_FLIGHT = ['mission.duration=1 h', 'turntable.angle_range=unlimited',
                'mission.segments=[{kind="straight", duration="15 min"}, '
                '{kind="turn", duration="30 s", heading_change="90 deg"}, '
                '{kind="straight", duration="20 min"}, '
                '{kind="climb", duration="3 min", altitude_change="800 m"}, '
                '{kind="turn", duration="40 s", heading_change="-120 deg"}]']
SIXTEEN = ['rotation.law=indexing', 'rotation.scheme=16-position', 'rotation.dwell=60 s',
           'rotation.rotate_time=20 s']


def _problem(overrides, family="sinusoidal", **kw):
    d = load_design(overrides=overrides)
    ob = NavigationObjective(d, sources=BIAS_SOURCES, kind="final")
    return RotationProblem(d, family, ob, **kw)


@pytest.fixture(scope="module")
def rate_problem():
    return _problem(RATE_LIMITED)


@pytest.fixture(scope="module")
def torque_problem():
    return _problem(TORQUE_LIMITED)


# ===================================================================== J0 optimum

def test_rotation_cuts_the_constant_bias_error_to_its_j0_residual():
    d = load_design(overrides=HORIZONTAL_BIASES)
    ob = NavigationObjective(d, sources=["gyro.bias"], kind="final")
    still = ob.sigma(NoRotation())
    assert ob.sigma(Sinusoidal(J0_ZERO, 60.0)) < 2e-3 * still
    # away from the zero the residual is about |J0| of the unrotated error
    from scipy.special import j0
    r = ob.sigma(Sinusoidal(90 * DEG, 60.0)) / still
    assert r == pytest.approx(abs(j0(90 * DEG)), abs=0.03)


def test_optimum_amplitude_is_the_j0_zero_and_shifts_with_the_period():
    """Constant horizontal biases only (3 h, stationary): at a period short against
    Schuler (84 min) the optimum amplitude is 137.79 deg within 0.1 deg. As the period
    grows, the even harmonics J2, J4... of cos(phi_m sin wt) are no longer filtered out by
    the Schuler loop, and the optimum moves above the J0 zero."""
    d = load_design(overrides=HORIZONTAL_BIASES[:3])
    # one start of the law (phases=1): the classical J0 physics of a law started at 0
    ob = NavigationObjective(d, sources=["gyro.bias"], kind="final", phases=1)
    amp = {}
    for T in (60.0, 600.0, 2400.0):
        r = optimize_rotation(d, "sinusoidal", objective=ob, bounds={"period": T})
        assert r.success, r.message
        assert r.x["period"] == pytest.approx(T)
        amp[T] = r.x["amplitude"] / DEG
    assert amp[60.0] == pytest.approx(J0_ZERO / DEG, abs=0.1)
    assert amp[60.0] < amp[600.0] < amp[2400.0]
    assert amp[2400.0] - J0_ZERO / DEG > 0.3


def shortest_sinusoid(tt, axis, amplitude):
    """Shortest period [s] of ``amplitude sin(2 pi t / T)`` within the torque and rate
    limits of ``tt`` (closed form; the brute force's own, apart from the optimiser's)."""
    p = tt.axis(axis)
    J, b, Tc = p["inertia"], p["viscous_friction"], p["coulomb_friction"]
    r = (p["max_torque"] - Tc) / amplitude
    w2 = (-b * b + math.sqrt(b ** 4 + 4 * J * J * r * r)) / (2 * J * J)
    return 2 * math.pi / min(math.sqrt(w2), p["max_rate"] / amplitude)


def _grid_best(prob, nA=21, nT=31):
    """Brute force over (amplitude, period) in the feasible set, including its edge:
    for each amplitude the periods run from the shortest feasible one upwards."""
    p = prob.tt.axis("z")
    lo, hi = prob.fam.bounds()
    best = (math.inf, None)
    for A in np.linspace(0.85 * J0_ZERO, 1.1 * J0_ZERO, nA):
        T0 = max(shortest_sinusoid(prob.tt, "z", A), lo[1])
        for T in T0 * (1 + np.concatenate([[0.0], np.geomspace(1e-4, 1.0, nT - 1)])):
            cf = sinusoid_peaks(A, T, p["inertia"], p["viscous_friction"],
                                p["coulomb_friction"])
            if cf["torque"] > p["max_torque"] * (1 + 1e-9) or \
                    cf["rate"] > p["max_rate"] * (1 + 1e-9) or T > hi[1]:
                continue
            s = prob.objective.sigma(Sinusoidal(A, T))
            if s < best[0]:
                best = (s, (A, T))
    return best


@pytest.mark.parametrize("which, active", [("rate", "rate"), ("torque", "torque")],
                         ids=["rate-limited", "torque-limited"])
def test_optimum_agrees_with_a_brute_force_grid(which, active, rate_problem,
                                                torque_problem):
    prob = rate_problem if which == "rate" else torque_problem
    res = prob.solve()
    assert res.success, res.message
    assert res.active_constraints == [active]
    best, _ = _grid_best(prob)
    assert res.objective <= best * (1 + 1e-9)
    assert abs(res.objective - best) / best < 0.005
    assert res.load.feasible


@pytest.mark.parametrize("which, limit, key", [("rate", "max_rate", "rate"),
                                               ("torque", "max_torque", "torque")],
                         ids=["rate", "torque"])
def test_multipliers_agree_with_finite_difference_resolves(which, limit, key,
                                                           rate_problem, torque_problem):
    prob = rate_problem if which == "rate" else torque_problem
    res = prob.solve()
    v = prob.tt.axis("z")[limit]
    h = 1e-4 * v
    up, down = prob.solve(**{limit: v + h}), prob.solve(**{limit: v - h})
    fd = (up.objective - down.objective) / (2 * h)
    assert res.sensitivity[key] == pytest.approx(fd, rel=0.01)
    assert res.sensitivity[key] < 0          # more of the limit lowers the error
    # the words come from the same numbers: the step times the sensitivity
    step, unit, noun = (0.1, "N*m", "torque") if key == "torque" else (1.0, "deg/s", "rate")
    per_unit = res.sensitivity[key] * (1.0 if key == "torque" else DEG)
    assert relaxing_buys(res) == [
        f"another {step:g} {unit} of {noun} would lower the objective by "
        f"{-per_unit * step:.3g} m (d objective / d limit = {per_unit:+.3g} m per {unit})"]
    row = {r["name"]: r for r in constraint_rows(res)}[key]
    assert row["active"] and row["worth"] == relaxing_buys(res)[0]


# ===================================================================== honest statuses

def test_a_run_that_does_not_improve_on_its_start_is_listed_and_its_start_kept(
        monkeypatch, rate_problem):
    """IPOPT fails in every run: each run is listed as a failed sub-solve (status -2,
    in words), and the result is the best law evaluated, the best point of the scan
    (status BEST_POINT, a success: a feasible law, not a converged optimum), whose bounds
    are not reported as active. Referee: the objective at the result's law, and the
    scan's best over the coarse grid."""
    import casadi as ca

    def fail(self):
        raise RuntimeError("Error in step computation (forced by the test)")
    monkeypatch.setattr(ca.Opti, "solve", fail)
    res = rate_problem.solve()
    assert (res.status, res.success) == (opt.BEST_POINT, True)
    assert res.message == opt.STATUS_MESSAGES[opt.BEST_POINT]
    assert not any(c.endswith(("_min", "_max")) for c in res.active_constraints)
    assert all(v == 0.0 for v in res.multipliers.values())
    np.testing.assert_array_equal(res.x_vector, res.x0)
    assert res.objective == pytest.approx(rate_problem.objective.sigma(res.law), rel=1e-12)
    assert len(res.failures) == len(res.starts) >= 1
    assert all(f["status"] == opt.NOT_IMPROVED for f in res.failures)
    fam = rate_problem.fam
    lim = rate_problem.limits(rate_problem.tt, fam)
    coarse = [x for x in fam.coarse() if fam.feasible(x, lim)]
    assert res.objective <= min(rate_problem.objective.sigmas(
        [fam.law(x) for x in coarse])) * (1 + 1e-12)
    from insdesign.presentation.optimum import failures_text
    assert all("IPOPT did not improve on its start" in t for t in failures_text(res))


def test_the_dense_check_grid_reports_the_gap_and_never_leaves_a_better_point(
        rate_problem):
    res = rate_problem.solve(certify=True)
    c = res.certificate
    assert c["points"] == 15 * 160 and 0 < c["feasible"] <= c["points"]
    grid = rate_problem.fam.dense()
    lim = rate_problem.limits(rate_problem.tt, rate_problem.fam)
    feasible = [x for x in grid if rate_problem.fam.feasible(x, lim)]
    best = min(rate_problem.objective.sigmas([rate_problem.fam.law(x) for x in feasible]))
    assert c["best"] == pytest.approx(best, rel=1e-12)
    assert c["gap"] == pytest.approx(res.objective / best - 1, rel=1e-9)
    assert c["gap"] <= c["tolerance"] and res.status != opt.LOCAL


def test_the_search_states_what_it_evaluated_and_claims_no_bound(rate_problem,
                                                                 monkeypatch):
    """The result's evaluation count is the objective's own (counted apart, by wrapping
    ``sigmas``), and the words say "best found in N evaluations" with the spacing and no
    bound."""
    from insdesign.presentation.optimum import search_text
    ob = rate_problem.objective
    count = {"n": 0}
    real = type(ob).sigmas

    def counted(self, laws):
        count["n"] += len(laws)
        return real(self, laws)
    monkeypatch.setattr(type(ob), "sigmas", counted)
    res = rate_problem.solve()
    assert res.search["evaluations"] == count["n"] > 0
    text = search_text(res)
    assert text.startswith(f"best found in {res.search['evaluations']} evaluations")
    assert "period" in text and "No bound on the distance to the global optimum" in text
    assert {r["variable"] for r in res.search["spacing"]} == {"amplitude", "period"}


# ===================================================================== the design's law

def test_the_design_law_is_returned_when_nothing_found_beats_it():
    """The design's own sinusoid has a period (12 s) below the family's box (20 s and
    up), where constant biases average out better: no law of the box beats it (the
    referee: a brute-force scan of the box), so it is the answer (status DESIGN_LAW),
    with its own parameters and objective, and an improvement of zero."""
    d = load_design(overrides=RATE_LIMITED + ['rotation.period=12 s',
                                              'turntable.max_rate=200 deg/s'])
    ob = NavigationObjective(d, sources=BIAS_SOURCES, kind="final")
    prob = RotationProblem(d, "sinusoidal", ob)
    own = ob.sigma(law_from_design(d))
    fam = prob.fam
    lo, hi = fam.bounds()
    scan = [np.array([a, T]) for a in np.linspace(lo[0], hi[0], 12)
            for T in np.geomspace(lo[1], hi[1], 40)]
    assert min(ob.sigmas([fam.law(x) for x in scan])) > own      # the referee
    res = prob.solve()
    assert (res.status, res.success) == (opt.DESIGN_LAW, True)
    assert (res.family, res.objective) == ("sinusoidal", pytest.approx(own, rel=1e-12))
    assert res.x["period"] == pytest.approx(12.0) and res.x["amplitude"] == \
        pytest.approx(d.rotation.amplitude)
    assert res.design_law["feasible"] and res.improvement == 0.0
    from insdesign.presentation.optimum import design_law_text
    assert "nothing found beats it, so it is the answer: keep it" in design_law_text(res)


def test_a_better_design_law_of_another_family_is_said_beside_the_family_optimum():
    from insdesign.presentation.optimum import design_law_text
    d = load_design(overrides=RATE_LIMITED + ['rotation.period=12 s',
                                              'turntable.max_rate=200 deg/s'])
    ob = NavigationObjective(d, sources=BIAS_SOURCES, kind="final")
    res = RotationProblem(d, "indexing", ob, scheme="2-position").solve()
    assert res.family == "indexing" and res.success
    assert res.design_law["objective"] < res.objective and res.improvement < 0
    assert design_law_text(res).endswith("law found: keep the design's law")


def test_the_optimum_is_never_worse_than_the_design_law_and_says_by_how_much():
    d = load_design(overrides=RATE_LIMITED)
    ob = NavigationObjective(d, sources=BIAS_SOURCES, kind="final")
    res = RotationProblem(d, "sinusoidal", ob).solve()
    own = ob.sigma(law_from_design(d))
    assert res.design_law["objective"] == pytest.approx(own, rel=1e-12)
    assert res.objective <= own
    assert res.improvement == pytest.approx(own - res.objective, rel=1e-12)


# ===================================================================== every family

@pytest.mark.parametrize("family", FAMILIES)
def test_each_family_solves_to_a_feasible_law_of_its_own(family):
    d = load_design(overrides=SHORT_FLIGHT)
    ob = NavigationObjective(d, sources=BIAS_SOURCES + ["gyro.scale_factor_asymmetry"])
    res = optimize_rotation(d, family, objective=ob)
    assert res.family == family and res.success, res.message
    assert res.message == opt.STATUS_MESSAGES[res.status]
    assert res.load.feasible, load_verdict(res.load.margins)
    assert res.objective == pytest.approx(ob.sigma(res.law), rel=1e-9)
    assert res.objective <= min(s["start_objective"] for s in res.starts) * (1 + 1e-9)
    assert tuple(res.law.axes) == res.axes
    if family.startswith("indexing"):
        assert res.x["scheme"] in res.options and len(res.options) >= 2


@pytest.mark.parametrize("family", FAMILIES)
def test_the_closed_form_peaks_bound_the_sampled_load(family):
    """The constraint's peaks (closed forms plus the vehicle bounds) are at or above
    the load sampled over a period and the mission's manoeuvres, an independent path."""
    d = load_design(overrides=SHORT_FLIGHT + [
        'turntable.inertia=["0.4 kg*m^2", "0.7 kg*m^2"]',
        'turntable.block_inertia=["0.3 kg*m^2", "0.35 kg*m^2", "0.4 kg*m^2"]'])
    tt, motion = Turntable.from_design(d), design_motion(d)
    rng = np.random.default_rng(7)
    for opt_ in opt.family_options(family):
        fam = make_family(family, d, tt, motion, option=opt_)
        lo, hi = fam.bounds()
        for _ in range(3):
            x = lo + (hi - lo) * rng.uniform(0.05, 0.6, lo.size)
            if family == "trapezoidal-reversing":
                x[1] = 0.5
            pk = fam.peaks(x)
            load = turntable_load(fam.law(x), tt, motion=motion)
            for ax in fam.axes:
                assert num_max(pk[("torque", ax)]) >= load.margin("torque", ax).peak * (
                    1 - 1e-6)
                assert num_max(pk[("rate", ax)]) >= load.margin("rate", ax).peak * (1 - 1e-9)


def test_the_design_family_is_the_default_and_never_switches_silently():
    assert design_family(load_design()) == ("sinusoidal", None)
    d = load_design(overrides=SIXTEEN + ['turntable.angle_range=unlimited'])
    assert design_family(d) == ("indexing-dual", "16-position")
    d = load_design(overrides=['rotation.outer_amplitude=100 deg',
                               'rotation.outer_period=300 s',
                               'turntable.angle_range=unlimited'])
    assert design_family(d) == ("sinusoidal-dual", None)
    d = load_design(overrides=['rotation.law=lagged-reversing', 'rotation.rate=6 deg/s',
                               'turntable.angle_range=unlimited'])
    with pytest.raises(AnalysisUnavailableError,
                       match="rotation law 'lagged-reversing' is not optimised"):
        RotationProblem(d)


def test_a_sixteen_position_design_gets_an_optimum_of_its_own_family():
    """The dual-axis 16-position design: the optimum is a dual-axis indexing law, at or
    below the design's own law, and no point of a dwell x rotate-time grid of its scheme
    is better by more than 0.5%."""
    d = load_design(overrides=SHORT_FLIGHT + SIXTEEN + ['analysis.covariance_step=2 s'])
    ob = NavigationObjective(d)
    prob = RotationProblem(d, None, ob)
    res = prob.solve()
    assert (res.family, res.success) == ("indexing-dual", True), res.message
    own = ob.sigma(law_from_design(d))
    assert res.objective <= own
    fam = prob.families[res.option]
    lo, hi = fam.bounds()
    lim = prob.limits(prob.tt, fam)
    grid = [np.array([tr, dw]) for tr in np.geomspace(lo[0], hi[0], 12)
            for dw in np.geomspace(lo[1], hi[1], 16)]
    grid = [x for x in grid if fam.feasible(x, lim)]
    best = ob.sigmas([fam.law(x) for x in grid]).min()
    assert res.objective <= best * 1.005


def test_the_heavy_block_example_binds_the_torque_and_its_multiplier_holds():
    """The built-in heavy-block design (by name): a torque-limited rotate time. The
    first-order gain of the torque multiplier agrees with re-solves at relaxed limits:
    to 5% at 1% more torque, to 10% at 5% more. From a perfect alignment (the paper's
    case): from its held gyrocompass the objective's optimum does not turn fast enough
    to bind the torque (rotating undoes the alignment's cancellation of the biases)."""
    d = load_design("heavy-block", ["alignment.mode=perfect"])
    assert d.source == "<built-in heavy-block>"
    prob = RotationProblem(d)
    res = prob.solve()
    assert res.success and res.family == "indexing", res.message
    assert "torque" in res.active_constraints
    assert res.constraint_peaks["torque"] == pytest.approx(0.012, rel=1e-6)
    assert res.sensitivity["torque"] < 0
    for frac, tol in ((0.01, 0.05), (0.05, 0.1)):
        rec = relaxed_solve(prob, res, "torque", frac * 0.012, local=True)
        assert rec["gain"] > 0
        assert rec["gain"] == pytest.approx(rec["first_order"], rel=tol)
    assert relaxed_text(rec).startswith("another 0.0006 N*m of torque lowers the "
                                        "objective by ")
    # the whole search at the relaxed limit buys at least as much
    assert relaxed_solve(prob, res, "torque", 0.05 * 0.012)["gain"] >= rec["gain"]


# ===================================================================== infeasibility

def test_torque_below_coulomb_friction_is_infeasible():
    d = load_design(overrides=RATE_LIMITED + ['turntable.max_torque=0.005 N*m'])
    with pytest.raises(InfeasibleDesignError, match=r"turntable.max_torque.*Coulomb"):
        optimize_rotation(d, "sinusoidal",
                          objective=NavigationObjective(d, sources=["gyro.bias"]))


def test_torque_no_sinusoid_can_meet_names_the_limit_and_the_excess():
    d = load_design(overrides=RATE_LIMITED + ['turntable.inertia=1000 kg*m^2',
                                              'turntable.max_torque=0.0105 N*m'])
    ob = NavigationObjective(d, sources=["gyro.bias"])
    with pytest.raises(InfeasibleDesignError) as exc:
        optimize_rotation(d, "sinusoidal", objective=ob)
    # the required torque is the closed form at the smallest amplitude and the longest
    # period of the box (every peak grows with both): a true lower bound
    from insdesign.optimization.families.sinusoidal import MIN_AMPLITUDE as A
    need = sinusoid_peaks(A, 900.0, 1000.0, 0.002, 0.01)["torque"]
    why = exc.value.infeasibility
    assert (why.kind, why.family, why.limit) == ("limit", "sinusoidal", "torque")
    assert why.required == pytest.approx(need, rel=1e-12) and why.available == 0.0105
    assert why.law == {"amplitude": A, "period": 900.0}
    assert str(exc.value).startswith(
        f"turntable.max_torque 0.0105 N*m is below the {need:.3g} N*m that the slowest "
        f"admissible sinusoid (1.1")


def test_cli_reports_infeasible_torque_without_traceback(capsys):
    from insdesign.cli import main
    code = main(["optimize", "--no-certify", "--set", "turntable.max_torque=0.005 N*m",
                 "--set", "mission.duration=1 h", "--set", "mission.segments=[]"])
    err = " ".join(capsys.readouterr().err.split())
    assert code == 2
    assert err == ("insdesign: error: infeasible design: turntable.max_torque 0.005 N*m "
                   "cannot even overcome the Coulomb friction 0.01 N*m (exceeded by "
                   "0.005 N*m); no rotation law can move this table")


# ===================================================================== an IMU without errors

#: every error of the IMU set to zero (issue 14)
ZERO_IMU = [f"imu.{k}=0" for k in (
    "gyro.bias", "gyro.bias_instability", "gyro.arw", "gyro.scale_factor",
    "gyro.scale_factor_asymmetry", "gyro.misalignment", "accel.bias",
    "accel.bias_instability", "accel.vrw", "accel.scale_factor", "accel.misalignment",
    "angle_sensor.bias", "angle_sensor.noise")]


def test_an_imu_without_errors_gives_a_clean_optimum_and_no_solver_noise(capfd):
    # a perfect alignment too: a gyrocompass leaves a (law-independent) error of its own
    d = load_design(overrides=RATE_LIMITED + ZERO_IMU + ["alignment.mode=perfect"])
    ob = NavigationObjective(d)
    for family in ("sinusoidal", "trapezoidal-reversing"):
        prob = RotationProblem(d, family, ob)
        assert prob.law_independent
        res = prob.solve()
        assert (res.status, res.success, res.solver_status, res.iterations) == (
            opt.LAW_INDEPENDENT, True, "", 0)
        assert res.objective == 0.0 and ob.sigma(res.law) == 0.0
        assert res.load.feasible
        assert all(v == 0.0 for v in res.sensitivity.values())
    # the sinusoid with the least wear: the longest period allowed
    res = optimize_rotation(d, "sinusoidal", objective=ob)
    assert res.x["period"] == pytest.approx(float(d.mission.duration) / 4)
    capfd.readouterr()
    from insdesign.cli import main
    args = ["optimize", "-q"] + [a for o in RATE_LIMITED + ZERO_IMU + ["alignment.mode=perfect"]
                                 for a in ("--set", o)]
    assert main(args) == 0
    out, err = capfd.readouterr()
    assert err == "" and "NaN" not in out and "CasADi" not in out
    assert out.splitlines()[0] == ("optimum of the sinusoidal law: status 4, "
                                   + opt.STATUS_MESSAGES[opt.LAW_INDEPENDENT])


# ===================================================================== Pareto, free form

def test_pareto_curve_in_torque_can_only_improve(torque_problem):
    curve = pareto_curve(None, "max_torque", [0.3, 0.03, 0.1, 0.05],
                         problem=torque_problem)
    ok = np.isfinite(curve.objective)
    assert ok.all(), curve.status
    order = np.argsort(curve.values)
    assert np.all(np.diff(curve.objective[order]) <= 0)
    assert np.all(curve.peak_torque <= np.array(curve.values) * (1 + 1e-6))
    assert np.all(curve.status >= 0)
    low = pareto_curve(None, "max_torque", [0.009], problem=torque_problem)
    assert np.isnan(low.objective[0]) and low.status.tolist() == [opt.INFEASIBLE]
    why = low.infeasibility[0]
    assert (why.kind, why.limit, why.available) == ("friction", "coulomb_friction", 0.009)
    assert pareto_status_texts(low) == [
        "Infeasible: turntable.max_torque 0.009 N*m cannot even overcome the Coulomb "
        "friction 0.01 N*m (exceeded by 0.001 N*m); no rotation law can move this table"]
    with pytest.raises(ArgumentError, match="parameter must be one of"):
        pareto_curve(None, "max_torqe", [0.1], problem=torque_problem)


def test_a_pareto_point_keeps_the_previous_optimum_when_its_solve_ends_worse(
        monkeypatch, torque_problem):
    """Nested feasible sets: the optimum at a lower limit is feasible at a higher one, so
    a re-solve that ends worse (forced here) keeps it; the most relaxed point is the
    whole search's."""
    real = RotationProblem.resolve

    def worse(self, optimum, **kw):
        r = real(self, optimum, **kw)
        r.objective *= 1.5           # a solve that ends in a worse basin
        return r
    monkeypatch.setattr(RotationProblem, "resolve", worse)
    curve = pareto_curve(None, "max_torque", [0.05, 0.055, 0.06], problem=torque_problem)
    assert curve.kept.tolist() == [False, True, False]
    assert curve.objective[1] == curve.objective[0]
    assert curve.objective[2] <= curve.objective[1]
    assert pareto_status_texts(curve)[1].startswith("kept")


# ===================================================================== trade table, CLI

def test_the_trade_table_has_every_family_and_the_isolated_variants():
    d = load_design(overrides=SHORT_FLIGHT + ['analysis.covariance_step=2 s',
                                              'turntable.axes=2'])
    ob = NavigationObjective(d, sources=BIAS_SOURCES)
    tab = trade_table(d, certify=False, objective=ob)
    fams = {(r.family, r.isolated) for r in tab.rows}
    assert {(f, False) for f in FAMILIES} <= fams
    assert ("indexing", True) in fams and ("sinusoidal", True) in fams
    for r in tab.rows:
        if r.result is not None:
            assert r.result.family == r.family and r.result.isolated == r.isolated
            assert set(r.budget) == set(ob.term_names)
            total = math.sqrt(sum(v ** 2 for v in r.budget.values()))
            assert total == pytest.approx(r.result.objective, rel=1e-9)
    best = tab.best()
    assert best.objective == min(r.objective for r in tab.rows if r.result is not None
                                 and r.result.success)


def test_a_single_axis_table_lists_dual_axis_families_as_not_buildable():
    """The default design's law turns one axis, so its turntable has one (implied): the
    dual-axis families are listed, excluded and never ranked; every row says in words
    how it stands. ``turntable.axes = 2`` makes them candidates."""
    from insdesign.presentation.optimum import row_reason, trade_json, trade_text
    d = load_design(overrides=['mission.duration=1 h', 'mission.segments=[]'])
    fams = ("sinusoidal", "sinusoidal-dual", "indexing-dual")
    tab = trade_table(d, fams, isolation=False, objective=NavigationObjective(
        d, sources=BIAS_SOURCES))
    assert tab.axes == 1
    by = {r.family: r for r in tab.rows}
    for f in ("sinusoidal-dual", "indexing-dual"):
        assert by[f].excluded.startswith(f"not buildable: the {f} family turns 2 axes "
                                         f"and the turntable has 1")
        assert by[f].result is None
    assert tab.best().family == "sinusoidal"
    data = trade_json(tab)
    assert all(row["reason"] for row in data["rows"])
    assert [row["ranked"] for row in data["rows"]] == [True, False, False]
    assert "not buildable" in trade_text(tab)
    assert all(row_reason(r) for r in tab.rows)
    two = load_design(overrides=['mission.duration=1 h', 'mission.segments=[]',
                                 'turntable.axes=2'])
    tab2 = trade_table(two, ("sinusoidal-dual",), isolation=False,
                       objective=NavigationObjective(two, sources=BIAS_SOURCES))
    assert not tab2.rows[0].excluded and tab2.rows[0].result is not None
    with pytest.raises(DesignError, match="turntable.axes"):
        load_design(overrides=['rotation.outer_amplitude=30 deg', 'turntable.axes=1',
                               'rotation.outer_period=300 s'])


def test_cli_command_json_fields():
    d = load_design(overrides=['mission.duration=1 h', 'mission.segments=[]'])
    out = cli_command(d, types.SimpleNamespace(json=True, quiet=True, family=None,
                                               check_grid=False))
    data = out.data
    assert out.exit_code == 0
    assert (data["success"], data["family"]) == (True, "sinusoidal")
    assert data["status"] in (opt.OPTIMAL, opt.ACCEPTABLE, opt.STALLED, opt.BEST_POINT)
    assert data["message"] == opt.STATUS_MESSAGES[data["status"]]
    assert set(data["status_codes"]) >= {str(c) for c in opt.STATUS_MESSAGES}
    assert data["objective_kind"] == "end-window"
    assert data["units"]["objective"] == "m" and data["certificate"] is None
    assert data["objective"] <= data["design_law_objective"] * (1 + 1e-9)
    assert data["design_law"]["objective"] == data["design_law_objective"]
    assert data["improvement"]["absolute"] == pytest.approx(
        data["design_law_objective"] - data["objective"], rel=1e-12)
    assert data["units"]["improvement"] == {"absolute": "m", "relative": "1"}
    assert data["search"]["evaluations"] > 0
    assert all(f["status"] < 0 and f["message"] for f in data["failures"])
    assert len(data["failures_text"]) == len(data["failures"])
    assert data["effort"]["step"] == 1.0 and data["units"]["effort"]["step"] == "s"
    assert set(data["x"]) == {"amplitude", "period"}
    lines = out.text.splitlines()
    assert lines[0] == (f"optimum of the sinusoidal law: status {data['status']}, "
                        f"{data['message']} [IPOPT: {data['solver_status']}]")
    assert lines[1] == f"  amplitude      {data['x']['amplitude'] / DEG:12.5g} deg"
    assert lines[2] == f"  period         {data['x']['period']:12.5g} s"
    assert ("  failed sub-solves: none" in lines) == (not data["failures"])
    assert any(x.startswith("  the design's own law (sinusoidal, ") for x in lines)
    assert any(x.startswith(f"  best found in {data['search']['evaluations']} "
                            f"evaluations of the objective (step 1 s)") for x in lines)


@pytest.mark.parametrize("override", ['turntable.angle_range=90 deg',
                                      'turntable.angle_range=20 deg',
                                      'turntable.max_rate=0.1 deg/s',
                                      'turntable.max_power=2e-5 W'])
def test_cli_finds_a_feasible_law_where_the_design_law_does_not_fit(override, capsys):
    """Searching is optimize's job: a design whose own law does not fit the table (the
    cable, the rate, the power) gets a small, slow sinusoid that does, exit 0. Referee:
    the sampled load of the returned law on the changed table
    (:func:`insdesign.models.turntable_load.turntable_load`, apart from the closed forms)."""
    import json

    from insdesign.cli import main
    from insdesign.models.rotation import Sinusoidal
    assert main(["optimize", "-q", "--json", "--set", override]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["success"] and data["family"] == "sinusoidal"
    d = load_design(overrides=[override], law_swing=False)
    law = Sinusoidal(data["x"]["amplitude"], data["x"]["period"])
    load = turntable_load(law, Turntable.from_design(d), motion=design_motion(d))
    assert load.feasible, load_verdict(load.margins)
    assert not data["design_law"]["feasible"] and data["design_law"]["why"]


def test_the_amplitude_box_follows_the_cable_and_the_infeasibility_bound_is_a_bound():
    """A 20 deg cable: amplitudes up to 10 deg. The least demanding sinusoid's needs are
    lower bounds of every peak over the box (a brute-force scan of it)."""
    d = load_design(overrides=['turntable.angle_range=20 deg'], law_swing=False)
    prob = RotationProblem(d)
    fam = prob.fam
    lo, hi = fam.bounds()
    assert hi[0] == pytest.approx(10 * DEG) and lo[0] <= 1.2 * DEG
    need, _ = fam.least_demanding()
    for x in fam.grid((9, 9)):
        pk = {k: num_max(v) for k, v in fam.peaks(x).items()}
        for key, v in need.items():
            assert v <= pk[key] * (1 + 1e-12), (key, x)


def test_cli_family_choice_and_refusals(capsys):
    from insdesign.cli import main
    assert main(["optimize", "--family", "spiral"]) == 2
    assert "--family: unknown law family 'spiral'" in " ".join(
        capsys.readouterr().err.split())
    assert main(["optimize", "--set", "rotation.law=none"]) == 3
    err = " ".join(capsys.readouterr().err.split())
    assert err.startswith("insdesign: error: the design's rotation law 'none' is not "
                          "optimised (the design does not rotate); choose a family")


def test_bad_arguments_are_typed_errors_that_name_them(rate_problem):
    d = load_design(overrides=RATE_LIMITED)
    ob = rate_problem.objective
    with pytest.raises(DesignError, match="unknown law family 'spiral'; choose one of "
                                          "sinusoidal, sinusoidal-dual"):
        RotationProblem(d, "spiral", ob)
    with pytest.raises(DesignError, match=r"unknown variables \['periode'\] of the "
                                          r"sinusoidal family; its variables are "
                                          r"amplitude, period"):
        RotationProblem(d, "sinusoidal", ob, bounds={"periode": 60.0})
    with pytest.raises(ArgumentError, match="unknown turntable parameter 'max_torqe'"):
        rate_problem.solve(max_torqe=0.3)


# ===================================================================== slow checks

@pytest.mark.slow
def test_the_default_sinusoid_optimum_is_within_half_a_percent_of_a_dense_grid():
    d = load_design()
    res = RotationProblem(d).solve(certify=True)
    c = res.certificate
    assert res.success and c["gap"] <= 0.005, c


@pytest.mark.slow
def test_every_family_of_the_default_trade_table_is_within_half_a_percent_of_its_grid():
    """``--family all`` on the default design: every feasible family's optimum is certified
    (no point of its dense grid better by more than 0.5%), and the families the 300 deg
    cable cannot carry are rows with the reason, not silent omissions."""
    d = load_design(overrides=['turntable.axes=2'])
    tab = trade_table(d, certify=True)
    assert {r.family for r in tab.rows} == set(FAMILIES)
    solved = [r for r in tab.rows if r.result is not None and r.result.success]
    assert {r.family for r in solved} >= {"sinusoidal", "trapezoidal-reversing", "indexing"}
    for r in solved:
        c = r.result.certificate
        assert c is not None and c["feasible"] > 0, r.label
        assert c["gap"] <= 0.005, (r.label, c)
    for r in tab.rows:
        if r.result is None:
            assert r.infeasibility is not None or r.unavailable, r.label


@pytest.mark.slow
def test_the_robust_objective_gives_nearly_the_same_optimum_for_missions_5pc_apart():
    """The end-window objective on missions 5% shorter and longer: the nominal optimum,
    flown on either, is within 0.5% of that mission's own optimum, and the amplitudes
    agree to 2 deg (the final-instant objective moves the period with the end's phase)."""
    out = {}
    for f in (0.95, 1.0, 1.05):
        d = load_design(overrides=[f"mission.duration={3 * f:g} h"])
        prob = RotationProblem(d)
        out[f] = (prob, prob.solve(certify=True))
    nominal = out[1.0][1].law
    for f in (0.95, 1.05):
        prob, r = out[f]
        assert r.success and r.certificate["gap"] <= 0.005
        assert prob.objective.sigma(nominal) <= r.objective * 1.005
    A = [r.x["amplitude"] for _, r in out.values()]
    assert max(A) - min(A) < 2 * DEG


# ===================================================================== monotone in limits

_LIMIT_ATTR = {"torque": "max_torque", "rate": "max_rate", "power": "max_power",
               "angle_range": "angle_range"}


def _monotone_problem():
    d = load_design(overrides=RATE_LIMITED + ['turntable.max_power=0.05 W',
                                              'turntable.angle_range=300 deg',
                                              'turntable.inertia=1 kg*m^2',
                                              'turntable.max_torque=0.3 N*m'])
    ob = NavigationObjective(d, sources=BIAS_SOURCES, kind="final")
    return RotationProblem(d, "sinusoidal", ob)


_MONO = {}


def test_tightening_a_limit_never_improves_and_loosening_never_worsens():
    """Property test (hypothesis, derandomized, a few examples): for any limit and any
    tightening factor, the optimum at the tighter limit is never better than the
    optimum at the looser one. The feasible sets are nested, so the looser solve is
    warm-started from the tighter optimum (feasible there too) and the search never
    returns worse than a feasible start; the tighter solve is warm-started from the
    looser optimum where it is still feasible."""
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as hs

    prob = _MONO.setdefault("p", _monotone_problem())

    @settings(max_examples=4, derandomize=True, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(hs.sampled_from(sorted(_LIMIT_ATTR)), hs.floats(0.2, 0.9))
    def check(limit, factor):
        attr = _LIMIT_ATTR[limit]
        value = float(getattr(prob.tt, attr)[0])
        loose0 = prob.solve()
        try:
            tight = prob.solve(starts=[loose0.x_vector], **{attr: factor * value})
        except InfeasibleDesignError:
            return                      # tightened out of reach: nothing to compare
        loose = prob.solve(starts=[tight.x_vector, loose0.x_vector])
        assert prob.feasible_at(tight)  # nested: the tight optimum fits the loose table
        assert loose.objective <= tight.objective * (1 + 1e-12), (limit, factor)
        assert loose.objective <= loose0.objective * (1 + 1e-12)
    check()


def test_infeasibility_includes_the_vehicles_own_angular_acceleration():
    """The heavy block on a flight with a 20-s, 90-deg turn: holding the block through
    the turn takes ``I_z |omega_dot_z| + |I_y - I_x| (w_x^2 + w_y^2) / 2`` plus the
    Coulomb friction whatever the law (the referee: the vehicle's motion sampled apart),
    above the 0.012 N*m motor, so the diagnosis names the vehicle, not a slower law."""
    ov = ['mission.segments=[{kind="straight", duration="20 min"}, '
          '{kind="turn", duration="20 s", heading_change="90 deg"}]']
    d = load_design("heavy-block", ov)
    m = design_motion(d)
    I = Turntable.from_design(d).principal_inertia
    w, wd = m.omega_ib_b, m.omega_dot_ib_b
    floor = float(np.max(I[2] * np.abs(wd[:, 2]) + abs(I[1] - I[0])
                         * (w[:, 0] ** 2 + w[:, 1] ** 2) / 2)) + 0.004
    with pytest.raises(InfeasibleDesignError) as exc:
        RotationProblem(d).solve()
    why = exc.value.infeasibility
    assert (why.kind, why.limit, why.available) == ("vehicle", "torque", 0.012)
    assert why.required == pytest.approx(floor, rel=1e-12) and floor > 0.012
    assert "the vehicle's own angular motion" in str(exc.value)


def test_the_report_and_the_cli_give_the_same_optimum():
    """One computation: the report's optimum (``reporting.providers.optimum.optimum`` on its
    context) is the CLI's (``optimize_design``), at the same stated effort."""
    from insdesign.optimization import design_problem, optimize_design
    from insdesign.reporting.providers import optimum
    d = load_design(overrides=['mission.duration=1 h', 'mission.segments=[]'])

    class Ctx:
        design = d

        def get(self, key):
            return {"rotation_problem": design_problem(d),
                    "motion": design_motion(d)}[key]
    rep = optimum.optimum(Ctx())
    cli = optimize_design(d).result
    assert rep["x"] == cli.x and rep["objective"] == cli.objective
    assert rep["result"].design_law["objective"] == cli.design_law["objective"]
    assert rep["effort"].step == 1.0

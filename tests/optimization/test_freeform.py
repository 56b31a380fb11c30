"""The error-optimal free-form law: its CasADi objective against the package's objective
term by term, the AD gradient against differences, never worse than the best sinusoid,
every turntable limit on a refined mesh, the torque's convergence with the mesh, and the
written design through the CLI (check --strict, covariance) against the optimiser."""

import json
import math

import casadi as ca
import numpy as np
import pytest

from insdesign.analyses.objective import NavigationObjective
from insdesign.api import load_design
from insdesign.cli import main
from insdesign.core.errors import AnalysisUnavailableError, ArgumentError
from insdesign.models.rotation import Sinusoidal, Tabulated, law_from_design
from insdesign.models.turntable import Turntable
from insdesign.models.turntable_load import check_feasible, turntable_load
from insdesign.optimization import RotationProblem, make_family
from insdesign.optimization.export import optimum_overrides, write_design
from insdesign.optimization.freeform import freeform_law, freeform_optimum
from insdesign.optimization.freeform_ocp import FreeformObjective, spline_basis

#: a 1-h flight with a turn and a climb; the alignment set explicitly (the objective
#: starts from a perfect one)
SHORT = ['mission.duration=1 h', 'alignment.mode=perfect',
         'mission.segments=[{kind="straight", duration="15 min"}, '
         '{kind="turn", duration="30 s", heading_change="90 deg"}, '
         '{kind="straight", duration="20 min"}, '
         '{kind="climb", duration="3 min", altitude_change="800 m"}, '
         '{kind="turn", duration="40 s", heading_change="-120 deg"}]']
#: stationary, a heavy block and a weak motor: the torque limit binds
HEAVY = ['mission.profile=stationary', 'mission.segments=[]', 'mission.duration=1 h',
         'alignment.mode=perfect', 'turntable.inertia=5 kg*m^2',
         'turntable.max_torque=0.05 N*m', 'turntable.max_rate=200 deg/s']


@pytest.fixture(scope="module")
def short():
    return load_design(overrides=SHORT)


@pytest.fixture(scope="module")
def short_result(short):
    return freeform_optimum(short, NavigationObjective(short))


def _knots(N, T, rng):
    tk = np.arange(N) * T / N
    return 2.3 * np.sin(2 * np.pi * tk / T) + 0.3 * rng.standard_normal(N)


@pytest.mark.parametrize("axis", ["z", "x"])
def test_the_casadi_objective_is_the_navigation_objective_term_by_term(short, axis):
    """Every variance term of the CasADi graph equals NavigationObjective's on the same
    tabulated law (measured below 5e-14 relative, here and on the default flight)."""
    d = short.with_overrides([f"rotation.axis={axis}"])
    fo = FreeformObjective(d)
    ob = NavigationObjective(d, phases=1)      # the graph is the law's phase 0
    rng = np.random.default_rng(20)
    T, N = 317.0, 20
    a = _knots(N, T, rng)
    law = Tabulated(np.arange(N) * T / N, a, period=T, axes=(axis,))
    B0, B1, _ = fo.basis(T, N)
    x = ca.MX.sym("a", N)
    terms = fo.variance(ca.mtimes(ca.DM(B0), x), ca.mtimes(ca.DM(B1), x))
    vals = np.array(ca.Function("f", [x], [ca.vertcat(*terms.values())])(a)).ravel()
    ref = ob.terms([law])
    assert set(terms) == set(ref)
    for k, v in zip(terms, vals):
        assert v == pytest.approx(ref[k][0], rel=1e-10), k


def test_the_spline_basis_is_the_tabulated_law():
    T, N = 100.0, 16
    a = np.random.default_rng(1).standard_normal(N)
    t = np.linspace(-30, 450, 777)
    B = spline_basis(T, N, t)
    ang, rate, acc = Tabulated(np.arange(N) * T / N, a, period=T).evaluate(t)
    for Bd, ref in zip(B, (ang[0], rate[0], acc[0])):
        assert np.max(np.abs(Bd @ a - ref)) < 1e-12 * max(1.0, np.max(np.abs(ref)))


def test_the_ad_gradient_matches_central_differences(short):
    fo = FreeformObjective(short, dt=4.0)
    T, N = 300.0, 12
    a = _knots(N, T, np.random.default_rng(3))
    B0, B1, _ = fo.basis(T, N)
    x = ca.MX.sym("a", N)
    v = fo.total(ca.mtimes(ca.DM(B0), x), ca.mtimes(ca.DM(B1), x))
    f = ca.Function("f", [x], [v, ca.gradient(v, x)])
    val, g = (np.array(o).ravel() for o in f(a))
    h = 1e-5
    fd = np.array([(float(f(a + h * e)[0]) - float(f(a - h * e)[0])) / (2 * h)
                   for e in np.eye(N)])
    # measured 2.8e-10 relative to the largest component (the differences' own error)
    assert np.max(np.abs(g - fd)) <= 1e-8 * np.max(np.abs(fd))


def test_freeform_is_never_worse_than_the_best_sinusoid_and_fits_the_turntable(
        short, short_result):
    r = short_result
    ff = r.freeform
    assert r.success, r.message
    ob = NavigationObjective(short)
    best_sin = RotationProblem(short, "sinusoidal", ob).solve()
    # the referee: the package's objective on the returned law and on the sinusoid
    assert ff["sinusoid"]["objective"] == pytest.approx(best_sin.objective, rel=1e-12)
    assert ob.sigma(r.law) == pytest.approx(r.objective, rel=1e-12)
    assert r.objective <= best_sin.objective
    assert ff["gain"] == pytest.approx(best_sin.objective - r.objective, rel=1e-9)
    # every limit on the mesh of check --strict and on a 4x finer one, with manoeuvres
    assert r.load.feasible and ff["mesh"]["feasible_refined"]
    tt = Turntable.from_design(short)
    fine = turntable_load(r.law, tt, samples=32000)
    swing = r.law.swing()[0]
    assert swing[1] - swing[0] <= float(short.turntable.angle_range[0])
    assert fine.margin("torque").peak <= float(short.turntable.max_torque[0])
    # the refined-mesh objective keeps the ranking
    assert ff["mesh"]["objective_half_step"] <= ff["mesh"]["sinusoid_half_step"]


def test_the_torque_converges_with_the_mesh():
    """Heavy block, weak motor: the free-form law uses the torque limit (the best sinusoid,
    0.0275 N*m, does not). 12 and 24 knots give peak torques that agree to 1% (measured
    0.70%; 24 against 48 knots 0.30%) and objectives to 0.5% (measured 0.24%; 1284.8,
    1281.7, 1280.8 m at 12, 24, 48 knots); the NLP's constraint points agree with the
    refined check to 1% (measured 0.41%: the NLP counts the vehicle's bound and the
    Coulomb friction in full at every point), the check of ``check --strict`` with the
    4x refined one to 1e-3 (measured 2e-4)."""
    d = load_design(overrides=HEAVY)
    ob = NavigationObjective(d, dt=4.0)
    sin = RotationProblem(d, "sinusoidal", ob).solve()
    peaks, objectives = [], []
    for n in (12, 24):
        r = freeform_law(d, intervals=n, objective=ob, sinusoid=sin, evaluate=False)
        assert r.load.feasible and r.mesh["feasible_refined"]
        assert r.objective <= r.sinusoid["objective"]
        assert "torque" in [m.name for m in r.load.margins if m.margin < 1e-2]
        peaks.append(r.mesh["peak_torque_refined"])
        objectives.append(r.objective)
        assert r.mesh["peak_torque_check"] == pytest.approx(r.mesh["peak_torque_refined"],
                                                            rel=1e-3)
        assert r.mesh["peak_torque_nlp"] == pytest.approx(r.mesh["peak_torque_refined"],
                                                          rel=1e-2)
    assert peaks[0] == pytest.approx(peaks[1], rel=1e-2)
    assert objectives[0] == pytest.approx(objectives[1], rel=5e-3)


def test_freeform_is_not_a_parametric_family(short):
    with pytest.raises(AnalysisUnavailableError, match="not a parametric family"):
        make_family("freeform", short, Turntable.from_design(short))
    with pytest.raises(ArgumentError, match="intervals must be at least 12 knots, got 5"):
        freeform_law(short, intervals=5)


def test_the_written_design_is_the_optimisers_law(short, short_result, tmp_path):
    """write_design: the tabulated law of the file is the optimiser's to 1e-8 rad over
    2000 s (measured 2.4e-10: the 12-digit period), its objective equal to 1e-10, and
    the turntable check passes."""
    d2 = write_design(short, short_result, tmp_path / "ff.toml")
    law = law_from_design(d2)
    assert d2.rotation.law == "tabulated"
    t = np.linspace(0, 2000, 4001)
    # measured 1.9e-9 rad (12 significant digits of the knots and the period)
    assert np.max(np.abs(law.angles(t) - short_result.law.angles(t))) < 1e-8
    assert NavigationObjective(d2).sigma(law) == pytest.approx(short_result.objective,
                                                               rel=1e-10)
    check_feasible(d2)
    assert any(o.startswith("rotation.sample_angles=") for o in
               optimum_overrides(short, short_result))


def test_cli_freeform_write_check_strict_and_covariance(tmp_path, capsys):
    """``optimize --family freeform --json --write-design``, then ``check --strict`` and
    ``covariance --json`` of the written file: the covariance's final sigma is the
    optimiser's final-statistic objective to 5e-4 (measured 1.2e-4 here, 1.2e-5 on the
    default 3-h flight; the best sinusoid on this 1-h flight agrees to 5.0e-4: the
    objective's own agreement with the covariance path at one instant after the
    turns)."""
    path = tmp_path / "freeform.toml"
    sets = sum((["--set", s] for s in SHORT + ["analysis.objective=final"]), [])
    assert main(["optimize", "--family", "freeform", "--json", "-q", "--write-design",
                 str(path)] + sets) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["family"] == "freeform" and out["success"]
    assert out["objective"] <= out["best_sinusoid_objective"]
    assert out["gain"] == pytest.approx(out["best_sinusoid_objective"] - out["objective"])
    ff = out["freeform"]
    assert len(ff["knot_angles"]) == ff["knots"] and out["units"]["freeform"][
        "knot_angles"] == "rad"
    assert out["written_design"] == str(path)
    assert main(["check", "--strict", str(path), "--json"]) == 0
    capsys.readouterr()
    assert main(["covariance", str(path), "--json", "-q"]) == 0
    cov = json.loads(capsys.readouterr().out)
    # the covariance is the law at its phase 0; the optimiser's objective is the mean
    # over analysis.objective_phases, so the referee is the objective at phase 0 alone
    from insdesign.models.rotation import law_from_design
    d2 = load_design(str(path))
    phase0 = NavigationObjective(d2, phases=1).sigma(law_from_design(d2))
    assert cov["final_horizontal_sigma"] == pytest.approx(phase0, rel=5e-4)
    assert NavigationObjective(d2).sigma(law_from_design(d2)) == pytest.approx(
        out["objective"], rel=1e-9)
    # the README's figures of this 1-h flight, each the output's own to the digits printed
    # (measured 1382.9 m against 1720.8 m, 20 %; the written designs' covariance at phase
    # 0: 1373.2 m and, for the best sinusoid, 1697.9 m)
    from _readme import assert_readme_says
    sin = ff["sinusoid"]
    sin_design = load_design(overrides=SHORT + [
        "analysis.objective=final", "rotation.law=sinusoidal",
        f'rotation.amplitude="{sin["amplitude"]!r} rad"',
        f'rotation.period="{sin["period"]!r} s"'])
    from insdesign.analyses.covariance import covariance_analysis
    sin_cov = covariance_analysis(sin_design).final_horizontal_sigma
    said = (r"on a 1-h flight with two turns and a climb, aligned perfectly "
            r"\(`analysis.objective = \"final\"`\), ")
    assert_readme_says(said + r"([\d.]+) m against", out["objective"])
    assert_readme_says(said + r"[\d.]+ m against ([\d.]+) m", out["best_sinusoid_objective"])
    assert_readme_says(said + r"[\d.]+ m against [\d.]+ m \(([\d.]+) %",
                       100 * out["gain"] / out["best_sinusoid_objective"])
    assert_readme_says(r"the written designs at their phase 0: ([\d.]+) m",
                       cov["final_horizontal_sigma"])
    assert_readme_says(r"the written designs at their phase 0: [\d.]+ m and ([\d.]+) m",
                       sin_cov)
    # and the settings it names: 24 knots, the last 10 % of the mission, 4 phases
    assert_readme_says(r"a periodic cubic spline through ([\d]+) knot angles", ff["knots"])
    assert_readme_says(r"over the last ([\d]+)% of the mission",
                       100 * load_design().analysis.objective_window)
    assert_readme_says(r"`analysis.objective_phases` \(default ([\d]+)\)",
                       out["objective_settings"]["phases"])
    assert_readme_says(r"the objective is the mean over ([\d]+) phases of the law",
                       out["objective_settings"]["phases"])


def test_cli_write_design_of_a_sinusoid(tmp_path, capsys):
    path = tmp_path / "sin.toml"
    sets = sum((["--set", s] for s in SHORT), [])
    assert main(["optimize", "--family", "sinusoidal", "--json", "-q", "--no-certify",
                 "--write-design", str(path)] + sets) == 0
    out = json.loads(capsys.readouterr().out)
    d2 = load_design(path)
    assert d2.rotation.law == "sinusoidal"
    law = law_from_design(d2)
    assert isinstance(law, Sinusoidal)
    assert law.amplitude == pytest.approx(out["x"]["amplitude"], rel=1e-11)
    assert NavigationObjective(d2).sigma(law) == pytest.approx(out["objective"], rel=1e-9)
    assert main(["check", "--strict", str(path)]) == 0


def test_cli_write_design_refuses_a_directory(tmp_path, capsys):
    sets = sum((["--set", s] for s in SHORT), [])
    assert main(["optimize", "--family", "sinusoidal", "-q", "--no-certify",
                 "--write-design", str(tmp_path)] + sets) == 2
    assert "--write-design" in capsys.readouterr().err


@pytest.mark.slow
def test_default_design_freeform_not_above_the_sinusoid_and_feasible(tmp_path, capsys):
    """The issue's must-show: ``optimize --family freeform --json`` on the default
    design: feasible by ``check --strict`` of the written design, objective not above the
    best sinusoid's (alignment perfect; the README's figures, checked here)."""
    path = tmp_path / "default-freeform.toml"
    assert main(["optimize", "--family", "freeform", "--json", "-q", "--set",
                 "alignment.mode=perfect", "--write-design", str(path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["objective"] <= out["best_sinusoid_objective"]
    assert main(["check", "--strict", str(path)]) == 0
    d2 = load_design(path)
    assert NavigationObjective(d2).sigma(law_from_design(d2)) == pytest.approx(
        out["objective"], rel=1e-10)
    assert math.isfinite(out["freeform"]["mesh"]["objective_half_step"])
    from _readme import assert_readme_says
    said = r"On the default design aligned perfectly \(`--set alignment.mode=perfect`\) it gives "
    assert_readme_says(said + r"([\d.]+) m against", out["objective"])
    assert_readme_says(said + r"[\d.]+ m against the best sinusoid's ([\d.]+) m",
                       out["best_sinusoid_objective"])
    assert_readme_says(said + r"[\d.]+ m against the best sinusoid's [\d.]+ m \(([\d.]+) %",
                       100 * out["gain"] / out["best_sinusoid_objective"])


def test_the_report_optimisation_section_of_a_tabulated_design_is_the_freeform_law(
        tmp_path):
    """A design whose law is tabulated (as --write-design writes a free-form optimum):
    the report's optimisation section solves the free-form law, states its gain over
    the best sinusoid and plots the law, its rate and torque against the limits."""
    from insdesign.reporting.context import ReportContext
    from insdesign.reporting.document import FigureBlock, Paragraph
    from insdesign.reporting.providers import register_all
    from insdesign.reporting.sections import optimization_section
    d = load_design(overrides=['mission.duration=30 min', 'mission.segments=[]',
                               'alignment.mode=perfect', 'rotation.law=tabulated',
                               'rotation.sample_times=["0 s", "60 s", "120 s"]',
                               'rotation.sample_angles=["0 deg", "100 deg", "-100 deg"]',
                               'rotation.period="180 s"'])
    ctx = ReportContext(d)
    register_all(ctx)
    ctx.register("comparison", lambda c: [])         # not this test's subject
    s = optimization_section(d, ctx)
    assert s.numbers["optimum_family"] == "freeform"
    gain = s.numbers["freeform_gain"]
    gain = gain["value"] if isinstance(gain, dict) else gain
    assert gain >= 0
    text = " ".join(b.text for b in s.blocks if isinstance(b, Paragraph))
    assert "The law is free-form" in text and "gains" in text
    assert any(isinstance(b, FigureBlock) for b in s.blocks)


def test_the_initial_state_term_is_the_joint_gaussian_variance(short):
    """The hook for an objective that starts from the alignment: ``tr(A P_nn A^T) + 2 A
    P_nz g`` with ``g`` the law's response to a unit sensor error, against ``g`` built
    here from :func:`insdesign.analyses.objective.horizontal_kernel` directly (the vertical gyro's
    bias under a z table: ``C_bs[:, 2] = e3`` at every angle)."""
    from insdesign.analyses.objective import (
        end_times,
        error_dynamics,
        horizontal_kernel,
        reference_path,
    )
    from insdesign.optimization.freeform_ocp import InitialState
    fo = FreeformObjective(short, dt=4.0)
    path = reference_path(short, 4.0)
    ends = end_times(short.analysis.objective, path.t.size, path.dt)
    Wg, _ = horizontal_kernel(path, error_dynamics(path, short.analysis.vertical_channel),
                              ends.index)
    g = (Wg[..., 2] * np.sqrt(ends.weights)[None, :, None]).sum(0).ravel()
    rng = np.random.default_rng(7)
    R = 2 * ends.index.size
    A = rng.standard_normal((R, 9))
    L = rng.standard_normal((9, 9))
    P = L @ L.T
    col = rng.standard_normal(9) * 1e-6
    init = InitialState(A, P, {("gyro.bias", 2): col})
    T, N = 250.0, 12
    a = _knots(N, T, rng)
    B0, B1, _ = fo.basis(T, N)
    term = fo.variance(ca.DM(B0 @ a), ca.DM(B1 @ a), init)["initial"]
    ref = np.trace(A @ P @ A.T) + 2 * (A @ col) @ g
    assert float(term) == pytest.approx(ref, rel=1e-10)


@pytest.mark.slow
def test_the_trade_table_has_a_freeform_row_started_from_the_sinusoidal_row(short):
    from insdesign.optimization import trade_table
    from insdesign.presentation.optimum import trade_json, trade_text
    ob = NavigationObjective(short)
    tab = trade_table(short, families=("sinusoidal",), isolation=False, certify=False,
                      objective=ob, freeform=True)
    rows = {r.family: r for r in tab.rows}
    sin, ff = rows["sinusoidal"], rows["freeform"]
    assert ff.result.success
    assert ff.result.freeform["sinusoid"]["objective"] == pytest.approx(sin.objective,
                                                                       rel=1e-12)
    assert ff.objective <= sin.objective
    assert tab.best().family == "freeform"
    data = trade_json(tab)
    row = next(r for r in data["rows"] if r["family"] == "freeform")
    assert len(row["freeform"]["knot_angles"]) == row["freeform"]["knots"]
    assert "freeform" in trade_text(tab)

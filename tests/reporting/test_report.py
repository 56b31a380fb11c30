"""Tests of ``insdesign report``: the PDF, its JSON, verdicts, atomic writing, bad designs.

The PDF is checked through its text (pypdf) and by rendering pages (pypdfium2). Most
tests use a short mission (30 min, no segments, 20 Monte Carlo runs); the full default
design runs once, in the slow set. The report as a process (its worker, Ctrl-C, what it
leaves behind) is tested in ``test_report_process.py``.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pypdf
import pypdfium2
import pytest
from _report_support import SHORT, STRICT_WARNINGS, TITLES, pdf_text, quick_analyses, run_cli  # noqa: F401

from insdesign.api import load_design
from insdesign.core.format import fmt, fmt_entry, fmt_pct
from insdesign.reporting import requirements as R
from insdesign.reporting import write_report
from insdesign.reporting.context import ReportContext, Unavailable

pytestmark = STRICT_WARNINGS



@pytest.fixture(scope="module")
def short_report(tmp_path_factory):
    d = tmp_path_factory.mktemp("report")
    design = load_design(None, SHORT)
    res = write_report(design, d / "short.pdf", quiet=True, command="pytest short report")
    pages = pdf_text(res.pdf)
    data = json.loads(res.json.read_text())
    return res, pages, data, design


# ------------------------------------------------------------------ the PDF and JSON

def test_pdf_has_every_section_and_the_json_beside_it(short_report):
    res, pages, data, design = short_report
    assert res.pdf.exists() and res.json.exists()
    assert res.json == res.pdf.with_suffix(".json")
    assert len(pages) == res.pages == data["report"]["pages"] >= 10
    text = "\n".join(pages)
    for title in TITLES:
        assert title in text, title
    # the outline is the list of section pages; each section's title is on its page
    for entry in data["report"]["outline"]:
        assert entry["title"] in pages[entry["page"] - 1]
    # the title page: name, version, commit (in a checkout), date, digest
    assert design.name in pages[0]
    assert data["provenance"]["digest"] == design.digest()
    assert design.digest()[:32] in pages[0] and design.digest()[32:] in pages[0]
    assert data["provenance"]["date"] in pages[0]
    assert data["provenance"]["insdesign_version"] in pages[0]
    reader = pypdf.PdfReader(str(res.pdf))
    assert design.digest() in reader.metadata["/Subject"]


def test_numbers_in_the_json_are_the_numbers_in_the_pdf(short_report):
    res, pages, data, design = short_report
    text = "\n".join(pages)
    secs = data["sections"]
    # requirement verdicts: limit, value and margin as printed on the summary page
    summary = pages[data["report"]["outline"][0]["page"] - 1]
    assert data["requirements"], "the default design sets requirements"
    for v in data["requirements"]:
        assert v["key"] in summary
        assert fmt(v["limit"], v["unit"]) in summary
        assert v["status"] in summary
        assert fmt(v["value"], v["unit"]) in summary
        assert fmt_pct(v["margin"]) in summary
    # closed-form modal periods (min, 5 digits)
    em = secs["error_model"]["numbers"]
    for k in ("schuler", "foucault", "earth_rate"):
        assert fmt(em[f"{k}_period_closed_form"], "min", 5) in text
        assert fmt(em[f"{k}_period_model"], "min", 5) in text
    from insdesign.analyses.modulation import analyze
    from insdesign.models.rotation import law_from_design
    err = analyze(law_from_design(design)).abserr     # noise below it is shown as 0
    mod = secs["modulation"]["numbers"]
    assert fmt(mod["horizontal_residual_fraction"], "1") in text
    assert fmt(mod["mean_rate"], "deg/s") in text
    assert fmt(mod["swing"], "deg") in text
    for x in np.ravel(mod["mean_C_ns"]):
        assert fmt_entry(x, err["mean_C_ns"]) in text
    # kinematics and loads of the law
    law = secs["rotation_law"]["numbers"]
    assert fmt(law["swing_z"], "deg") in text
    assert fmt(law["peak_rate_z"], "deg/s") in text
    assert fmt(law["peak_torque"], "N*m") in text
    mis = secs["mission"]["numbers"]
    for k, unit in (("cep", "nmi"), ("final_horizontal_sigma", "nmi"),
                    ("horizontal_sigma_growth", "nmi/h"), ("final_horizontal_error", "nmi"),
                    ("max_horizontal_error", "nmi"),
                    ("monte_carlo_final_horizontal_rms", "nmi")):
        assert fmt(mis[k], unit) in text, k
    opt = secs["optimization"]["numbers"]
    for k, unit in (("optimum_amplitude", "deg"), ("optimum_period", "s"),
                    ("optimum_objective", "m"), ("optimum_peak_torque", "N*m"),
                    ("optimum_swing", "deg"), ("optimum_covariance_check", "m")):
        assert fmt(opt[k], unit) in text, k
    for c in opt["constraints"]:
        assert " ".join(c["worth"].split()) in " ".join(text.split()), c["name"]
    laws = secs["comparison"]["numbers"]["laws"]
    assert len(laws) == 7          # the six laws compared and this design's own
    for r in laws:
        assert fmt(r["peak_torque"], "N*m", 3) in text, r["name"]
        assert fmt(r["swing"], "deg", 4) in text, r["name"]
        assert fmt(r["final_horizontal_sigma"], "nmi") in text, r["name"]
    # the units of every recorded number are given
    for key, sec in secs.items():
        for name in sec["numbers"]:
            if isinstance(sec["numbers"][name], (int, float)) and not isinstance(
                    sec["numbers"][name], bool) and name != "monte_carlo_runs":
                assert name in sec["units"], (key, name)


def _check_against_the_analyses(data, design):
    """Every headline number of a complete report against the analysis that makes it,
    run here directly (same design, law and seeds), and the sections against each
    other where two paths compute the same quantity."""
    from insdesign.analyses.covariance import covariance_analysis
    from insdesign.analyses.modal import modal_analysis
    from insdesign.analyses.modulation import analyze
    from insdesign.analyses.montecarlo import monte_carlo
    from insdesign.analyses.simulation import simulate
    from insdesign.models.rotation import NoRotation, Sinusoidal, law_from_design
    from insdesign.models.turntable import Turntable, design_motion
    from insdesign.models.turntable_load import turntable_load
    from insdesign.presentation.optimum import constraint_rows
    secs = {k: s["numbers"] for k, s in data["sections"].items()}
    # a complete report: every section shows all it has, nothing failed
    assert data["failures"] == {}
    for key, sec in data["sections"].items():
        assert (sec["status"], sec["unavailable"], sec["not_computed"]) == \
            ("complete", [], []), key
    assert {v["status"] for v in data["requirements"]} <= {R.PASSED, R.FAILED}
    close = {"rel": 1e-9, "abs": 1e-12}
    law = law_from_design(design)
    # modulation (eq. 11) and the turntable
    m = analyze(law, angle_range=design.turntable.angle_range[[0]])
    assert secs["modulation"]["horizontal_residual_fraction"] == pytest.approx(
        m.horizontal_residual_fraction, **close)
    np.testing.assert_allclose(secs["modulation"]["mean_C_ns"], m.mean_C_ns, atol=1e-12)
    load = turntable_load(law, Turntable.from_design(design), motion=design_motion(design))
    assert secs["rotation_law"]["peak_torque"] == pytest.approx(
        load.margin("torque", "z").peak, **close)
    assert secs["rotation_law"]["torque_margin"] == pytest.approx(
        load.margin("torque", "z").margin, **close)
    # modal periods at rest
    lat, alt = float(design.mission.latitude), float(design.mission.altitude)
    periods = modal_analysis(lat, alt, 0.0, float(design.mission.heading),
                             vertical=design.analysis.vertical_channel).periods()
    for k in ("schuler", "foucault", "earth_rate"):
        assert secs["error_model"][f"{k}_period_model"] == pytest.approx(periods[k], **close)
    # the mission: covariance (8), nonlinear simulation (1)-(4), Monte Carlo
    cov = covariance_analysis(design, law=law)
    mis = secs["mission"]
    assert mis["cep"] == pytest.approx(float(cov.final_cep), **close)
    assert mis["final_horizontal_sigma"] == pytest.approx(
        float(cov.final_horizontal_sigma), **close)
    seed = int(design.analysis.seed)
    sim = simulate(design, errors="spec", seed=seed, law=law)
    assert mis["final_horizontal_error"] == pytest.approx(sim.final_horizontal_error, **close)
    assert mis["max_horizontal_error"] == pytest.approx(sim.max_horizontal_error, **close)
    runs = int(design.analysis.monte_carlo_runs)
    mc = monte_carlo(design, runs=runs, seed=seed, law=law)
    iE, iN = mc.state_names.index("dE"), mc.state_names.index("dN")
    hz = np.hypot(mc.errors[:, -1, iE], mc.errors[:, -1, iN])
    assert mis["monte_carlo_final_horizontal_rms"] == pytest.approx(
        float(np.sqrt(np.mean(hz ** 2))), **close)
    # covariance against Monte Carlo, independent paths (RMS of `runs` draws): the ratio's
    # two-sided 99.9 % interval if the runs follow the covariance, sum_i |e_i|^2 a sum of
    # lambda_1 chi2_1 + lambda_2 chi2_1 over the runs (lambda the horizontal covariance's
    # eigenvalues), taken as a scaled chi2 of Satterthwaite's degrees of freedom. Measured
    # ratio 1.018 in [0.591, 1.451] at 20 runs (nu 28.5; a 200 000-draw sample of the exact
    # law gives 0.609, 1.464): 20 runs cannot see less than about 40 %, so this check
    # catches a broken path, not a drift; the Monte Carlo tests hold the ensemble.
    from scipy.stats import chi2
    ih = [cov.state_names.index("dE"), cov.state_names.index("dN")]
    lam = np.linalg.eigvalsh(cov.P_nav[-1][np.ix_(ih, ih)])
    nu = runs * lam.sum() ** 2 / (lam ** 2).sum()
    lo, hi = np.sqrt(chi2.ppf([0.0005, 0.9995], nu) / nu)
    assert lo < mis["monte_carlo_final_horizontal_rms"] / mis["final_horizontal_sigma"] < hi
    seeds = secs["reproducibility"]["seeds"]
    assert seed in seeds.values() and seeds["analysis.seed"] == seed
    # the optimum, and what relaxing each limit is worth
    # the CLI's computation (one effort): the report gives the same optimum
    from insdesign.optimization import optimize_design
    opt = optimize_design(design).result                 # the design's own family
    o = secs["optimization"]
    assert o["optimum_family"] == opt.label == "sinusoidal"
    assert o["optimum_amplitude"] == pytest.approx(opt.x["amplitude"], rel=1e-7)
    assert o["optimum_period"] == pytest.approx(opt.x["period"], rel=1e-7)
    assert o["optimum_objective"] == pytest.approx(opt.objective, rel=1e-7)
    assert "certificate_gap" not in o
    assert o["design_law_objective"] == pytest.approx(opt.design_law["objective"], rel=1e-9)
    assert o["search_evaluations"] == opt.search["evaluations"]
    # the words of the same numbers (what relaxing an active limit buys, re-solved)
    assert o["constraints"] == constraint_rows(opt, o["relaxed"])
    # the objective against the covariance analysis of the same law and statistic
    assert abs(o["optimum_objective_vs_covariance"]) < 2e-3
    # the comparison's optimum row is the covariance analysis of the optimum law
    laws = {r["name"]: r for r in secs["comparison"]["laws"]}
    best = covariance_analysis(design, law=Sinusoidal(o["optimum_amplitude"],
                                                      o["optimum_period"]))
    assert laws["optimum"]["final_horizontal_sigma"] == pytest.approx(
        float(best.final_horizontal_sigma), rel=1e-6)
    assert o["optimum_covariance_final"] == laws["optimum"]["final_horizontal_sigma"]
    assert o["optimum_covariance_check"] == laws["optimum"]["objective_statistic"]
    # the optimiser's objective assumes a perfect alignment: its check is made alike
    perfect = covariance_analysis(design.with_overrides(["alignment.mode=perfect"]),
                                  law=Sinusoidal(o["optimum_amplitude"], o["optimum_period"]))
    assert laws["optimum"]["final_horizontal_sigma_perfect_alignment"] == pytest.approx(
        float(perfect.final_horizontal_sigma), rel=1e-6)
    none = covariance_analysis(design, law=NoRotation())
    assert laws["none"]["final_horizontal_sigma"] == pytest.approx(
        float(none.final_horizontal_sigma), **close)
    # the summary repeats the sections' numbers
    for sec, name in (("modulation", "horizontal_residual_fraction"),
                      ("rotation_law", "peak_torque"), ("mission", "cep"),
                      ("mission", "final_horizontal_sigma"),
                      ("optimization", "optimum_objective")):
        assert secs["summary"][name] == secs[sec][name], name
    verdicts = {v["key"]: v for v in data["requirements"]}
    assert verdicts["cep"]["value"] == mis["cep"]


def test_the_short_report_is_complete_and_its_numbers_are_the_analyses(short_report):
    res, pages, data, design = short_report
    _check_against_the_analyses(data, design)


def test_missing_analyses_are_said_on_their_page_never_with_placeholder_numbers(
        tmp_path, quick_analyses):
    res = write_report(load_design(None, SHORT), tmp_path / "q.pdf", quiet=True)
    data = json.loads(res.json.read_text())
    pages = pdf_text(res.pdf)
    text = " ".join(" ".join(pages).split())
    said = [msg for sec in data["sections"].values() for msg in sec["unavailable"]]
    assert len(said) >= 5            # the analyses the fixture leaves out
    for key, sec in data["sections"].items():
        assert sec["status"] == ("partial" if sec["unavailable"] else "complete"), key
        for msg in sec["unavailable"]:
            assert "not available in this version" in msg
            assert " ".join(msg.split())[:60] in text, msg   # on the page
    # no number where its analysis gave none
    mis = data["sections"]["mission"]["numbers"]
    assert not {"cep", "final_horizontal_sigma", "max_horizontal_error"} & set(mis)
    assert "optimum_amplitude" not in data["sections"]["optimization"]["numbers"]
    # a requirement not evaluated carries no value and no margin, but the reason
    ne = [v for v in data["requirements"] if v["status"] == R.NOT_EVALUATED]
    assert {v["key"] for v in ne} == {"cep", "horizontal_error_growth"}
    for v in ne:
        assert v["value"] is None and v["margin"] is None
        assert "covariance analysis not available in this version" in v["reason"]


def test_the_j0_zero_of_the_report_cancels_a_bias_in_the_modulation_analysis(short_report):
    """The report's J0 zero (eq. 13), checked by the product's numeric period average of
    C_ns (insdesign.analyses.modulation), not by scipy against a literal."""
    from scipy.special import j0

    from insdesign.analyses.modulation import analyze
    from insdesign.models.rotation import Sinusoidal
    res, pages, data, design = short_report
    mod = data["sections"]["modulation"]["numbers"]
    zero = mod["j0_first_zero"]

    def residual(amplitude):
        return analyze(Sinusoidal(amplitude, 120.0)).horizontal_residual_fraction

    assert residual(zero) < 1e-15                                       # measured 1.8e-16
    # and sharply so: half a degree away, about J1(zero) * 0.5 deg = 4.5e-3 survives, the
    # closed form |J0| there (measured 4.539e-3 and 4.522e-3, to 2.1e-14 relative)
    for off in (-0.5, 0.5):
        a = zero + math.radians(off)
        assert residual(a) == pytest.approx(abs(j0(a)), rel=1e-13)
    assert math.degrees(zero) == pytest.approx(137.79, abs=0.005)      # the paper's
    # the numeric sweep of the report against the closed form (13): independent paths
    amp = np.asarray(mod["residual_sweep_amplitude"])
    assert len(amp) == 25 and amp[0] == 0.0
    np.testing.assert_allclose(mod["residual_sweep_fraction"], j0(amp), atol=1e-9)


def test_pages_render_to_images_with_content(short_report):
    res = short_report[0]
    pdf = pypdfium2.PdfDocument(str(res.pdf))
    assert len(pdf) == res.pages
    for i in (0, 1, 4):
        img = np.asarray(pdf[i].render(scale=0.5).to_pil().convert("L"))
        assert img.shape[0] > img.shape[1]          # A4 portrait
        dark = np.mean(img < 128)
        assert 0.002 < dark < 0.5, (i, dark)       # neither blank nor a black page
    pdf.close()


def test_figures_are_vector_and_numbered(short_report):
    res, pages, data, _ = short_report
    assert data["report"]["figures"] >= 2
    text = "\n".join(pages)
    for k in range(1, data["report"]["figures"] + 1):
        assert f"Figure {k}." in text
    for k in range(1, data["report"]["tables"] + 1):
        assert f"Table {k}." in text
    raw = res.pdf.read_bytes()
    assert b"/Subtype /Image" not in raw     # no raster images: vector figures only


def test_comparison_shows_infeasible_laws_with_the_reason(short_report):
    from insdesign.models.limits import margin_text
    from insdesign.models.rotation import Reversing
    from insdesign.models.turntable import Turntable
    from insdesign.models.turntable_load import turntable_load
    res, pages, data, design = short_report
    laws = data["sections"]["comparison"]["numbers"]["laws"]
    names = [r["name"] for r in laws]
    assert names == ["none", "ideal reversing", "lagged reversing",
                     "sinusoidal at the J0 zero", "this design's law", "optimum",
                     "4-position indexing"]
    by = {r["name"]: r for r in laws}
    # a 360 deg sweep on the default 300 deg cable is infeasible, and says why: the
    # cable (from the design check), then every other limit it exceeds, made from the
    # turntable's margins of the same law
    ideal = by["ideal reversing"]
    assert ideal["feasible"] is False
    cable, others = ideal["reason"].split("; peak torque", 1)
    assert "turntable.angle_range = 300 deg" in cable
    load = turntable_load(Reversing(math.radians(6.0), 2 * math.pi),
                          Turntable.from_design(design))
    over = [m for m in load.violations if m.name != "angle_range"]
    assert [m.name for m in over] == ["torque"]      # an instant rate reversal
    assert ideal["reason"].endswith("; " + margin_text(over[0]))
    text = " ".join(" ".join(pages).split())
    assert "ideal reversing is not feasible on this turntable" in text
    # the paper's numbers: J0 zero cancels, the lagged law leaves 22 % (the paper's figure,
    # to its two digits); the report's figure is the product's own, 0.224269 (against the
    # lag's ODE in tests/test_modulation.py), computed here (measured: equal to 1e-16)
    from insdesign.analyses.modulation import analyze
    from insdesign.models.rotation import LaggedReversing
    assert by["sinusoidal at the J0 zero"]["horizontal_residual_fraction"] < 1e-6
    lagged = by["lagged reversing"]["horizontal_residual_fraction"]
    assert lagged == pytest.approx(0.22, abs=0.005)                        # the paper's 22 %
    assert lagged == pytest.approx(analyze(LaggedReversing(
        math.radians(6.0), 2 * math.pi, 10.0, reversal="angle")).horizontal_residual_fraction,
        rel=1e-12)
    assert by["none"]["horizontal_residual_fraction"] == pytest.approx(1.0)
    # the sinusoid at the report's J0 zero: swing 2 phi_m, mean rate 4 phi_m / T
    s = by["sinusoidal at the J0 zero"]
    zero = data["sections"]["modulation"]["numbers"]["j0_first_zero"]
    assert s["mean_rate"] == pytest.approx(4 * zero / 120.0, rel=1e-6)
    assert s["swing"] == pytest.approx(2 * zero, rel=1e-6)


def test_a_law_over_the_torque_limit_alone_is_named_by_its_margin(monkeypatch):
    """Without a cable problem, the reason is the exceeded limits themselves, worded from
    the turntable's margins (the analysis holds the margins, not words)."""
    from insdesign.models.limits import margin_text
    from insdesign.models.rotation import Sinusoidal
    from insdesign.models.turntable import Turntable
    from insdesign.models.turntable_load import turntable_load
    from insdesign.reporting import providers
    from insdesign.reporting.providers import comparison
    from insdesign.reporting.sections.comparison import infeasibility
    design = load_design(None, SHORT + ['turntable.max_torque="0.005 N*m"'])
    ctx = ReportContext(design)
    providers.register_all(ctx)
    ctx.register("optimum", lambda c: (_ for _ in ()).throw(Unavailable("left out")))
    monkeypatch.setattr(comparison, "variant_covariance", lambda design, overrides, *a, **k: None)
    by = {r["name"]: r for r in ctx.get("comparison")}
    row = by["sinusoidal at the J0 zero"]
    zero = float(row["swing"]) / 2
    load = turntable_load(Sinusoidal(zero, 120.0), Turntable.from_design(design))
    assert [m.name for m in load.violations] == ["torque"]
    assert row["feasible"] is False and "cable" not in row
    assert [m.name for m in row["violations"]] == ["torque"]
    assert row["violations"][0].peak == pytest.approx(load.violations[0].peak, rel=1e-12)
    assert infeasibility(row) == margin_text(row["violations"][0])
    assert f"{load.violations[0].peak:.3g} N*m > limit 0.005 N*m" in infeasibility(row)


# ------------------------------------------------------------------ verdicts

def test_verdict_margins_against_hand_values():
    d = load_design(None, ['requirements.cep="2 nmi"', "requirements.torque_margin=0.5",
                           "requirements.residual_fraction=0.01"])
    v = {x.key: x for x in R.evaluate(d, {"cep": 1852.0, "torque_margin": 0.25,
                                          "horizontal_residual_fraction": 0.02}, {})}
    assert v["cep"].status == R.PASSED and v["cep"].margin == pytest.approx(0.5)
    assert v["torque_margin"].status == R.FAILED
    assert v["torque_margin"].margin == pytest.approx(-0.5)   # (0.25 - 0.5) / 0.5
    assert v["residual_fraction"].status == R.FAILED
    assert v["residual_fraction"].margin == pytest.approx(-1.0)
    # horizontal_error_growth is set by the default design but has no metric here
    assert v["horizontal_error_growth"].status == R.NOT_EVALUATED
    # exactly at the limit passes with zero margin
    (w,) = [x for x in R.evaluate(d, {"cep": 2 * 1852.0}, {}) if x.key == "cep"]
    assert w.status == R.PASSED and w.margin == pytest.approx(0.0)


def test_failed_requirement_is_shown_failed_and_strict_exits_1(tmp_path, monkeypatch,
                                                                capsys, quick_analyses):
    from insdesign.cli import main
    monkeypatch.chdir(tmp_path)
    # no rotation leaves the horizontal bias whole: residual fraction 1 > 0.01
    args = ["report", *(x for o in SHORT for x in ("--set", o)), "--set", "rotation.law=none",
            "-o", "fail.pdf", "-q"]
    assert main(args + ["--strict"]) == 1
    out = capsys.readouterr().out
    assert "residual_fraction FAILED" in out
    assert (tmp_path / "fail.pdf").exists() and (tmp_path / "fail.json").exists()
    data = json.loads((tmp_path / "fail.json").read_text())
    v = {x["key"]: x for x in data["requirements"]}
    assert v["residual_fraction"]["status"] == "FAILED"
    assert v["residual_fraction"]["value"] == pytest.approx(1.0)
    assert v["residual_fraction"]["margin"] == pytest.approx((0.01 - 1.0) / 0.01)
    assert data["all_requirements_passed"] is False
    pages = pdf_text(tmp_path / "fail.pdf")
    summary = pages[data["report"]["outline"][0]["page"] - 1]
    assert "Overall verdict: FAILED" in " ".join(summary.split())
    assert "requirements FAILED" in pages[0]
    # without --strict the same report exits 0 (no analysis failed)
    assert data["failures"] == {}
    assert main(args) == 0


def test_strict_passes_when_every_requirement_is_met(tmp_path, monkeypatch, quick_analyses):
    from insdesign.cli import main
    monkeypatch.chdir(tmp_path)
    # a design whose only requirement is the residual fraction, met at the J0 zero
    p = tmp_path / "d.toml"
    p.write_text('[mission]\nname = "only-residual"\nprofile = "stationary"\n'
                 'duration = "20 min"\nsegments = []\n[rotation]\nlaw = "sinusoidal"\n'
                 'amplitude = "137.7864 deg"\nperiod = "120 s"\n'
                 '[turntable]\nangle_range = "300 deg"\n'
                 '[requirements]\nresidual_fraction = 0.001\n')
    assert main(["report", str(p), "--strict", "-q"]) == 0
    data = json.loads((tmp_path / "reports" / "only-residual.json").read_text())
    assert [v["status"] for v in data["requirements"]] == ["PASSED"]
    assert data["requirements"][0]["value"] < 1e-5


# ------------------------------------------------------------------ bad designs, atomicity

@pytest.mark.parametrize("override", [
    'turntable.inertia="-1 kg*m^2"',
    'rotation.amplitude="137 m"',
    "rotation.amplitudee=3",
    'rotation.amplitude="170 deg"',      # a swing of 340 deg on a 300 deg cable
    'rotation.period="0 s"',
], ids=["negative-inertia", "wrong-unit", "typo", "beyond-cable", "zero-period"])
def test_bad_design_never_produces_a_report(tmp_path, monkeypatch, capsys, override):
    from insdesign.cli import main
    monkeypatch.chdir(tmp_path)
    assert main(["report", "--set", override, "-o", "bad.pdf"]) == 2
    err = capsys.readouterr().err
    assert "insdesign: error:" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []      # no PDF, no JSON, no partial file


def test_bad_design_file_from_a_real_process(tmp_path):
    (tmp_path / "bad.toml").write_text('[turntable]\ninertia = "-0.05 kg*m^2"\n')
    p = run_cli("bad.toml", cwd=tmp_path)
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert "turntable.inertia" in p.stderr and "Traceback" not in p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == ["bad.toml"]


def test_wrong_output_suffix_is_refused(tmp_path, monkeypatch, capsys):
    from insdesign.cli import main
    monkeypatch.chdir(tmp_path)
    assert main(["report", "-o", "report.txt"]) == 2
    assert "--output" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_failed_write_leaves_no_partial_file_and_keeps_the_old_one(tmp_path, monkeypatch,
                                                                   quick_analyses):
    from insdesign.reporting import document
    design = load_design(None, SHORT)
    old = tmp_path / "r.pdf"
    old.write_bytes(b"old report")

    def boom(self, path, metadata=None):
        Path(path).write_bytes(b"%PDF-1.4 half a page")
        raise RuntimeError("disk full")

    monkeypatch.setattr(document.Document, "save", boom)
    with pytest.raises(RuntimeError, match="disk full"):
        write_report(design, old, quiet=True)
    assert old.read_bytes() == b"old report"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.pdf"]


def test_default_path_is_reports_design_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    from insdesign.reporting import default_path
    d = load_design(None, ['mission.name="wing / tip 2"'])
    assert default_path(d) == Path("reports") / "wing_tip_2.pdf"


# ------------------------------------------------------------------ the context

def test_context_memoises_and_reports_unavailable_and_failures():
    calls = []
    ctx = ReportContext(load_design(None, SHORT))
    ctx.register("a", lambda c: calls.append(1) or 42)

    def missing(c):
        raise Unavailable("the optimiser handles single-axis schemes")

    ctx.register("b", missing)
    ctx.register("c", lambda c: 1 / 0)
    assert ctx.get("a") == 42 and ctx.get("a") == 42 and calls == [1]
    assert ctx.try_get("b") == (None, "the optimiser handles single-axis schemes")
    val, why = ctx.try_get("c")
    assert val is None and "ZeroDivisionError" in why and "c" in ctx.failures


# ------------------------------------------------------------------ the full default

@pytest.mark.slow
def test_full_default_report_from_the_cli(tmp_path):
    """The default design's report is complete, and its numbers are the analyses'."""
    p = run_cli(cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
    assert "Traceback" not in p.stderr
    pdf = tmp_path / "reports" / "paper-default.pdf"
    text = "\n".join(pdf_text(pdf))
    for title in TITLES:
        assert title in text
    data = json.loads(pdf.with_suffix(".json").read_text())
    # issue 10: the realistic gyrocompass default turns the CEP's PASSED into FAILED; a
    # perfect alignment (the paper's case) would meet it
    verdicts = {v["key"]: v for v in data["requirements"]}
    assert data["all_requirements_passed"] is False
    assert verdicts["cep"]["status"] == R.FAILED
    assert verdicts["cep"]["value"] == pytest.approx(
        data["sections"]["mission"]["numbers"]["cep"], rel=1e-12)
    assert data["sections"]["alignment"]["numbers"]["cep_perfect"] <= verdicts["cep"]["limit"]
    _check_against_the_analyses(data, load_design(None))


@pytest.mark.slow
def test_the_heavy_block_law_figure_shows_the_torque_limit_binding():
    """The report's optimum of the built-in heavy-block design: the torque constraint is
    active, the turntable's own load of the optimum law (sampled independently of the
    figure's curves) peaks at the limit, and the law figure's torque panel reaches the
    limit line drawn on it."""
    from matplotlib.figure import Figure

    from insdesign.models.turntable import Turntable
    from insdesign.models.turntable_load import turntable_load
    from insdesign.reporting import providers
    from insdesign.reporting.document import FigureBlock
    from insdesign.reporting.sections.optimization import optimization_section
    # from a perfect alignment: from its held gyrocompass the objective's optimum does not
    # turn fast enough to bind the torque (rotating undoes the alignment's cancellation)
    d = load_design("heavy-block", ["alignment.mode=perfect"])
    ctx = ReportContext(d)
    providers.register_all(ctx)
    for name in ("pareto", "comparison", "covariance"):
        ctx.register(name, lambda c: (_ for _ in ()).throw(Unavailable("left out")))
    opt = ctx.get("optimum")
    assert opt["success"], opt["message"]
    assert "torque" in {c.partition(":")[0] for c in opt["active_constraints"]}
    limit = float(d.turntable.max_torque[0])
    load = turntable_load(opt["result"].law, Turntable.from_design(d), samples=20000,
                          motion=ctx.get("motion"))
    assert load.margin("torque", "z").peak == pytest.approx(limit, rel=2e-3)
    cv = opt["curves"]
    assert cv["axes"] == ["z"]
    drawn = float(np.abs(cv["torque"][0]).max() + cv["band"][0])
    assert drawn == pytest.approx(limit, rel=2e-3)
    # the figure itself: the torque panel's curve meets its +/- limit lines
    blocks = [b for b in optimization_section(d, ctx).blocks if isinstance(b, FigureBlock)
              and b.caption.startswith("The optimum ")]
    assert len(blocks) == 1
    fig = Figure(figsize=(8, 6))
    blocks[0].draw(fig, (0.1, 0.1, 0.8, 0.8))
    ax = fig.axes[-1]
    assert ax.get_ylabel() == "required torque [N*m]"
    limits = sorted(abs(float(ln.get_ydata()[0])) for ln in ax.get_lines()
                    if ln.get_linestyle() == "--")
    curve = max(float(np.abs(ln.get_ydata()).max()) for ln in ax.get_lines()
                if ln.get_linestyle() != "--")
    assert limits and limits[0] == pytest.approx(limit, rel=1e-12)
    assert curve == pytest.approx(limit, rel=2e-3)


# ------------------------------------------------------------------ the output path

@pytest.fixture
def no_analysis(monkeypatch):
    """Fail the test if any analysis starts (the output path is checked before)."""
    from insdesign.reporting import providers

    def register(ctx):
        raise AssertionError("an analysis was set up before the output path was checked")

    monkeypatch.setattr(providers, "register_all", register)


@pytest.mark.parametrize("case", ["proc", "parent-is-a-file", "under-a-file", "is-a-dir"])
def test_unwritable_output_is_refused_before_any_analysis(tmp_path, monkeypatch, capsys,
                                                          no_analysis, case):
    from insdesign.cli import main
    monkeypatch.chdir(tmp_path)
    (tmp_path / "my.toml").write_text("# not a folder\n")
    target = {"proc": "/proc/x.pdf", "parent-is-a-file": "my.toml/x.pdf",
              "under-a-file": "my.toml/sub/x.pdf", "is-a-dir": "adir.pdf"}[case]
    if case == "is-a-dir":
        (tmp_path / "adir.pdf").mkdir()
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(["report", "-o", target, "-q"]) == 2
    err = capsys.readouterr().err
    assert "insdesign: error:" in err and "Traceback" not in err
    assert "--output" in err and target in " ".join(err.split())
    assert len(err.strip().splitlines()) <= 6          # one paragraph, not a dump
    assert sorted(p.name for p in tmp_path.iterdir()) == before   # nothing left
    assert (tmp_path / "my.toml").read_text() == "# not a folder\n"
    assert not Path("/proc/x.pdf").exists()


def test_unwritable_output_from_a_real_process_has_no_traceback(tmp_path):
    (tmp_path / "my.toml").write_text("# a file\n")
    p = run_cli("-o", "my.toml/x.pdf", "-q", cwd=tmp_path)   # /proc/x.pdf: in-process
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert "Traceback" not in p.stderr and "--output" in p.stderr, p.stderr
    assert "'my.toml' is a file, not a folder" in " ".join(p.stderr.split())
    assert p.stdout == ""
    assert sorted(x.name for x in tmp_path.iterdir()) == ["my.toml"]


def test_os_error_while_writing_is_a_clear_message_and_leaves_nothing(tmp_path, monkeypatch,
                                                                     capsys, quick_analyses):
    import errno

    from insdesign.cli import main
    from insdesign.reporting import document
    monkeypatch.chdir(tmp_path)

    def full(self, path, metadata=None):
        Path(path).write_bytes(b"%PDF-1.4 half a page")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(document.Document, "save", full)
    args = ["report", *(x for o in SHORT for x in ("--set", o)), "-o", "out/r.pdf", "-q"]
    assert main(args) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "Traceback" not in err and "--output" in err
    assert "No space left on device" in err and "out/r.pdf" in err
    assert list(tmp_path.iterdir()) == []   # no PDF, JSON, .part, nor the folder it made


# ------------------------------------------------------------------ bad designs found late

def test_route_to_the_pole_never_produces_a_report(tmp_path, monkeypatch, capsys):
    """A route that flies north from 88.9 deg reaches the pole: no report at all.

    Whichever finds it - the design check when the design loads, or the covariance
    analysis (the only analysis left in) while the report runs - the exit is 2 and
    nothing is written.
    """
    from insdesign.cli import main
    from insdesign.reporting import background, providers
    real = providers.register_all

    def register(ctx):   # only the covariance analysis, the one that meets the pole
        real(ctx)
        for name in ("rotation_problem", "optimum", "pareto", "simulation", "montecarlo",
                     "comparison", "modal"):
            ctx.register(name, lambda c, name=name: (_ for _ in ()).throw(
                Unavailable(f"{name} is left out in this test")))

    monkeypatch.setattr(providers, "register_all", register)
    monkeypatch.setattr(background, "start", lambda ctx: None)
    monkeypatch.chdir(tmp_path)
    args = ["report", "--set", 'mission.latitude="88.9 deg"', "--set",
            'mission.heading="0 deg"', "-o", "pole.pdf", "-q"]   # default segments
    assert main(args) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "Traceback" not in err and "pole" in err, err
    assert "insdesign: error:" in err and "latitude" in err
    assert list(tmp_path.iterdir()) == []


def test_design_error_raised_by_any_analysis_aborts_and_writes_nothing(tmp_path, monkeypatch,
                                                                       quick_analyses):
    from insdesign.core.errors import DesignError
    from insdesign.reporting import providers
    inner = providers.register_all      # the quick set, from the fixture

    def register(ctx):
        inner(ctx)
        ctx.register("modulation", lambda c: (_ for _ in ()).throw(
            DesignError("segment 2 cannot be flown: a 3 g turn at 250 m/s",
                        "mission.segments")))

    monkeypatch.setattr(providers, "register_all", register)
    with pytest.raises(DesignError, match="segment 2 cannot be flown"):
        write_report(load_design(None, SHORT), tmp_path / "r.pdf", quiet=True)
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ wording of missing results

def test_reasons_are_worded_for_what_happened():
    from insdesign.core.errors import AnalysisUnavailableError, DesignError, InfeasibleDesignError
    from insdesign.reporting.context import INFEASIBLE, NOT_COMPUTED, UNAVAILABLE
    from insdesign.reporting.sections import Section
    ctx = ReportContext(load_design(None, SHORT))

    def raiser(exc):
        def f(c):
            raise exc
        return f

    ctx.register("modal", raiser(Unavailable("the modal analysis handles level flight")))
    ctx.register("simulation", raiser(AnalysisUnavailableError("tabulated laws: not yet")))
    ctx.register("optimum", raiser(InfeasibleDesignError("no amplitude meets 0.001 N*m")))
    ctx.register("covariance", raiser(np.linalg.LinAlgError("singular matrix")))
    ctx.register("montecarlo", raiser(DesignError("reaches the pole", "mission.latitude")))
    kinds = {n: ctx.try_get(n)[1].kind for n in ("modal", "simulation", "optimum",
                                                 "covariance")}
    assert kinds == {"modal": UNAVAILABLE, "simulation": UNAVAILABLE,
                     "optimum": INFEASIBLE, "covariance": NOT_COMPUTED}
    assert "covariance" in ctx.failures and "optimum" not in ctx.failures
    with pytest.raises(DesignError, match="reaches the pole"):
        ctx.try_get("montecarlo")
    with pytest.raises(DesignError):            # memoised, and still not a section note
        ctx.try_get("montecarlo")
    s = Section("x", "X")
    for what, name in (("A", "modal"), ("B", "optimum"), ("C", "covariance")):
        s.missing(what, ctx.try_get(name)[1])
    assert s.unavailable == ["A: not available in this version: the modal analysis "
                             "handles level flight"]
    assert s.not_computed[0] == ("B: infeasible on this turntable: no amplitude meets "
                                 "0.001 N*m")
    assert s.not_computed[1].startswith("C: could not be computed: covariance analysis "
                                        "failed: LinAlgError: singular matrix")
    assert s.as_json()["status"] == "partial"


def test_failed_and_infeasible_analyses_are_not_called_unavailable(tmp_path, monkeypatch,
                                                                  capsys, quick_analyses):
    from insdesign.cli import main
    from insdesign.core.errors import InfeasibleDesignError
    from insdesign.reporting import providers
    from insdesign.reporting.providers import optimum
    inner = providers.register_all

    def register(ctx):
        inner(ctx)

        def infeasible(c):
            raise InfeasibleDesignError("no sinusoidal law meets turntable.max_torque = "
                                        "0.001 N*m")

        def broken(c):
            raise FloatingPointError("overflow in the Riccati step")

        ctx.register("rotation_problem", infeasible)   # the real optimum and Pareto
        ctx.register("optimum", optimum.optimum)      # providers meet it
        ctx.register("pareto", optimum.pareto)
        ctx.register("modal", broken)

    monkeypatch.setattr(providers, "register_all", register)
    monkeypatch.chdir(tmp_path)
    args = ["report", *(x for o in SHORT for x in ("--set", o)), "-o", "w.pdf", "-q"]
    assert main(args) == 1                 # an analysis failed unexpectedly: exit 1
    assert "FloatingPointError" in capsys.readouterr().out
    data = json.loads((tmp_path / "w.json").read_text())
    text = " ".join(" ".join(pdf_text(tmp_path / "w.pdf")).split())
    opt = data["sections"]["optimization"]
    assert opt["unavailable"] == [] and opt["not_computed"]
    assert opt["not_computed"][0] == ("the constrained optimum: infeasible on this "
                                      "turntable: no sinusoidal law meets "
                                      "turntable.max_torque = 0.001 N*m")
    em = data["sections"]["error_model"]
    assert em["unavailable"] == []
    assert em["not_computed"][0].startswith(
        "periods from the model's poles, and the frequency response: could not be "
        "computed: modal analysis failed: FloatingPointError: overflow in the Riccati step")
    for msg in opt["not_computed"] + em["not_computed"]:
        assert "not available in this version" not in msg
        assert " ".join(msg.split())[:60] in text, msg
    # what is really left out in this test is still said to be not available
    assert any("not available in this version" in m
               for m in data["sections"]["mission"]["unavailable"])
    assert "infeasible on this turntable: no sinusoidal law" in text


# ------------------------------------------------------------------ provenance

def _git_repo(path, with_package=True, message="x"):
    path.mkdir()
    if with_package:
        (path / "insdesign").mkdir()
        (path / "insdesign" / "__init__.py").write_text('"""a clone"""\n')
    else:
        (path / "README").write_text("another project\n")
    g = ["git", "-C", str(path), "-c", "user.name=t", "-c", "user.email=t@t",
         "-c", "commit.gpgsign=false"]
    subprocess.run(g + ["init", "-q"], check=True)
    subprocess.run(g + ["add", "-A"], check=True)
    subprocess.run(g + ["commit", "-q", "-m", message], check=True)
    return subprocess.run(g + ["rev-parse", "HEAD"], check=True, capture_output=True,
                          text=True).stdout.strip()


def test_the_commit_is_the_packages_own_never_the_working_directorys(tmp_path,
                                                                      monkeypatch):
    """An installed insdesign (no checkout around the package) run inside a clone at
    another commit records 'unknown', not the clone's commit; the commit pip recorded for
    an install from git (PEP 610 direct_url.json) is the package's own."""
    import shutil
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    from insdesign.reporting import provenance as P
    site = tmp_path / "site-packages"          # where 'pip install .' puts insdesign
    (site / "insdesign").mkdir(parents=True)
    monkeypatch.setattr(P, "_package_root", lambda: site)
    monkeypatch.setattr(P, "_installed_commit", lambda: None)
    _git_repo(tmp_path / "clone")
    monkeypatch.chdir(tmp_path / "clone")      # a clone in the working directory ...
    assert P.git_commit_and_source() == (None, None)       # ... is not the package
    prov = P.provenance(load_design(None), "pytest")
    assert prov["git_commit"] is None
    assert P.commit_text(prov) == "unknown (insdesign was not imported from a git checkout)"
    # pip's record of an install from git
    monkeypatch.setattr(P, "_installed_commit", lambda: "0123abc")
    assert P.git_commit_and_source() == ("0123abc", P.FROM_INSTALL)
    # the checkout the package is imported from, +dirty with a change
    head = _git_repo(tmp_path / "pkg")
    monkeypatch.setattr(P, "_package_root", lambda: tmp_path / "pkg")
    assert P.git_commit_and_source() == (head, P.FROM_PACKAGE)
    (tmp_path / "pkg" / "insdesign" / "__init__.py").write_text('"""changed"""\n')
    assert P.git_commit_and_source()[0] == head + "+dirty"


def test_commit_of_the_package_checkout_comes_first(tmp_path, monkeypatch):
    import shutil
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    from insdesign.reporting import provenance as P
    head = _git_repo(tmp_path / "pkg")
    monkeypatch.setattr(P, "_package_root", lambda: tmp_path / "pkg")
    other = _git_repo(tmp_path / "wd", message="another clone")
    monkeypatch.chdir(tmp_path / "wd")
    assert head != other
    assert P.git_commit_and_source() == (head, P.FROM_PACKAGE)


# ------------------------------------------------------------------ an infeasible law

def test_summary_says_failed_when_the_law_is_infeasible_on_the_turntable(tmp_path,
                                                                        monkeypatch,
                                                                        short_report,
                                                                        quick_analyses):
    """The default law needs 0.0104 N*m; a 0.005 N*m motor cannot carry it.

    The CLI rejects such a design before any analysis (insdesign.design.document.check_feasible);
    the report, called as a library, still says FAILED on its summary and title pages.
    """
    from insdesign import reporting as rep
    from insdesign.cli.report import report as report_command
    from insdesign.models.turntable import Turntable
    from insdesign.models.turntable_load import turntable_load
    design = load_design(None, SHORT + ['turntable.max_torque="0.005 N*m"'])
    from insdesign.models.rotation import law_from_design
    load = turntable_load(law_from_design(design), Turntable.from_design(design))
    assert not load.feasible         # an independent check of the premise
    res = write_report(design, tmp_path / "bad-law.pdf", quiet=True)
    pages = pdf_text(res.pdf)
    data = json.loads(res.json.read_text())
    assert data["law_feasible"] is False
    summary = " ".join(pages[data["report"]["outline"][0]["page"] - 1].split())
    assert "Overall verdict: FAILED: this design's rotation law is not feasible on its " \
           "turntable" in summary
    assert "FAILED - the turntable cannot carry out this design's rotation law" in summary
    assert "peak torque" in summary and "0.005 N*m" in summary
    assert "FAILED: the turntable cannot carry out this design's rotation law" in \
        " ".join(pages[0].split())
    # --strict fails on it; without --strict the report says so on the terminal
    for strict, code in ((False, 0), (True, 1)):
        monkeypatch.setattr(rep, "write_report", lambda *a, **k: res)
        args = type("A", (), {"output": None, "quiet": True, "strict": strict})()
        out = report_command(design, args)
        assert out.exit_code == code
        assert "rotation law is not feasible on its turntable" in out.text
    # a feasible law gets no such notice (the module fixture's default design)
    _, ok_pages, ok_data, _ = short_report
    assert ok_data["law_feasible"] is True
    assert "cannot carry out this design's rotation law" not in " ".join(
        " ".join(ok_pages).split())


# ------------------------------------------------------------------ tables and text flow

def test_mission_table_headers_and_readable_real_timings(short_report):
    res, pages, data, _ = short_report
    text = "\n".join(pages)
    flat = " ".join(text.split())
    assert "quantity value [nmi, nmi/h] in SI [m, m/s]" in flat
    rep = data["sections"]["reproducibility"]["numbers"]
    tim, where = rep["timings"], rep["timings_where"]
    repro = " ".join(" ".join(pages[data["report"]["outline"][-1]["page"] - 1:]).split())
    from insdesign.core.format import fmt_seconds
    from insdesign.reporting.sections import ANALYSIS_NAMES
    for name, t in tim.items():
        assert name in ANALYSIS_NAMES, name
        assert f"{ANALYSIS_NAMES[name]} {fmt_seconds(t)} {where[name]}" in repro, name
        if "_" in name:
            assert f" {name} " not in repro, name        # no internal names
    # the covariance of a 30 min flight takes real time, wherever it ran: never the
    # microseconds of picking up a finished result
    assert tim["covariance"] > 1e-3
    assert fmt_seconds(5e-6) == "< 1 ms" and fmt_seconds(0.0123) == "0.0123 s"


def test_text_flow_fills_lines_and_keeps_formulas_whole(short_report):
    from insdesign.reporting.document import _SLACK, TEXT_W, _width_pt, _wrap
    res, pages, data, _ = short_report
    summary = pages[data["report"]["outline"][0]["page"] - 1]
    lines = summary.splitlines()
    # the margin formulas are never cut, and no line starts inside one
    assert any("(limit\xa0-\xa0value)\xa0/\xa0limit" in ln for ln in lines)
    assert not any(ln.startswith("- value") or ln.startswith("limit) /") for ln in lines)
    # greedy fill: each line but the last would overflow with the next word
    para = ("The margin is negative exactly when the requirement fails. " * 6).strip()
    out = _wrap(para, 8.5, TEXT_W)
    limit = TEXT_W * 72 * _SLACK * 10 / 8.5
    space = _width_pt("a a") - _width_pt("aa")
    assert " ".join(out) == para and len(out) > 2
    for ln, nxt in zip(out, out[1:]):
        assert _width_pt(ln) <= limit + 1e-9
        assert _width_pt(ln) + space + _width_pt(nxt.split(" ")[0]) > limit
    # a line of narrow characters is as full as one of wide ones
    narrow, wide = _wrap("il " * 200, 8.5, TEXT_W)[0], _wrap("MW " * 200, 8.5, TEXT_W)[0]
    assert len(narrow) > 2 * len(wide)
    assert _width_pt(narrow) == pytest.approx(_width_pt(wide), rel=0.05)


def test_a_broken_analysis_module_is_an_import_error_not_an_unavailable_notice(tmp_path):
    """The report imports the analysis modules directly: an import bug stops it loudly."""
    code = ("import sys; sys.modules['insdesign.analyses.covariance'] = None\n"
            "from insdesign.reporting import write_report\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=tmp_path, timeout=120)
    assert p.returncode != 0
    assert "ModuleNotFoundError" in p.stderr and "insdesign.analyses.covariance" in p.stderr


# ------------------------------------------------------------------ degenerate designs

#: every error of the IMU set to zero
ZERO_ERRORS = [f"imu.{k}=0" for k in (
    "gyro.bias", "gyro.bias_instability", "gyro.arw", "gyro.scale_factor",
    "gyro.scale_factor_asymmetry", "gyro.misalignment", "accel.bias",
    "accel.bias_instability", "accel.vrw", "accel.scale_factor", "accel.misalignment",
    "angle_sensor.bias", "angle_sensor.noise")]


def test_an_imu_without_errors_gets_a_report_that_says_what_it_can(tmp_path, monkeypatch,
                                                                    capsys):
    """Issue 14: every error zero made the optimisation section divide by a zero sigma."""
    from insdesign.cli import main
    monkeypatch.chdir(tmp_path)
    args = ["report", *(x for o in SHORT + ZERO_ERRORS + ["alignment.mode=perfect"]
                        for x in ("--set", o)),      # a gyrocompass has its own noise
            "-o", "zero.pdf", "-q"]
    assert main(args) == 0
    err = capsys.readouterr().err
    assert "Traceback" not in err and "ZeroDivisionError" not in err
    data = json.loads((tmp_path / "zero.json").read_text())
    assert data["failures"] == {}
    # no sensor error, no navigation error: the covariance is exactly zero
    mis = data["sections"]["mission"]["numbers"]
    assert mis["cep"] == 0.0 and mis["final_horizontal_sigma"] == 0.0
    opt = data["sections"]["optimization"]["numbers"]
    assert opt["optimum_covariance_check"] == 0.0
    assert opt["optimum_objective_minus_covariance"] == 0.0
    assert "optimum_objective_vs_covariance" not in opt       # no ratio to a zero sigma
    text = " ".join(" ".join(pdf_text(tmp_path / "zero.pdf")).split())
    from insdesign.optimization import LAW_INDEPENDENT, STATUS_MESSAGES
    assert f"Optimiser: {STATUS_MESSAGES[LAW_INDEPENDENT]}." in text     # no IPOPT run
    assert opt["optimum_objective"] == 0.0
    # every requirement is judged, none divided by zero
    assert {v["status"] for v in data["requirements"]} == {R.PASSED}


def test_a_requirement_of_zero_has_the_difference_as_its_margin():
    d = load_design(None, ["requirements.residual_fraction=0", "requirements.torque_margin=0"])
    v = {x.key: x for x in R.evaluate(d, {"horizontal_residual_fraction": 3e-5,
                                          "torque_margin": 0.25}, {})}
    assert v["residual_fraction"].status == R.FAILED
    assert v["residual_fraction"].margin == pytest.approx(-3e-5)
    assert v["torque_margin"].status == R.PASSED
    assert v["torque_margin"].margin == pytest.approx(0.25)


def test_a_comparison_row_without_result_is_worded_by_its_kind():
    from insdesign.reporting.context import INFEASIBLE, Reason
    from insdesign.reporting.document import Paragraph, Table
    from insdesign.reporting.sections import comparison_section
    ctx = ReportContext(load_design(None, SHORT))
    why = Reason("no sinusoidal law meets turntable.max_torque = 0.001 N*m", INFEASIBLE)
    ctx.register("comparison", lambda c: [
        {"name": "none", "law": "no rotation", "feasible": True, "reason": "",
         "horizontal_residual_fraction": 1.0, "mean_rate": 0.0, "swing": 0.0,
         "peak_torque": 0.0, "final_horizontal_sigma": 3000.0},
        {"name": "optimum", "law": "-", "not_computed": why, "why_kind": INFEASIBLE}])
    s = comparison_section(ctx.design, ctx)
    (table,) = [b for b in s.blocks if isinstance(b, Table)]
    assert table.rows[1][:2] == ["optimum", "infeasible on this turntable"]
    notes = [b.text for b in s.blocks if isinstance(b, Paragraph)][1:]
    assert notes == ["optimum: infeasible on this turntable: no sinusoidal law meets "
                     "turntable.max_torque = 0.001 N*m"]


def test_budget_alignment_and_ensemble_sections_are_the_analyses(short_report):
    """The report's budget, alignment and Monte Carlo pages against the analyses run
    here: the dominant source and its share, the summary's "what dominates" line, a
    budget per compared law, the alignment's assumption and CEPs, the ensemble's
    statistics and the statistic each requirement is judged on."""
    from insdesign.analyses.budget import error_budget
    from insdesign.analyses.covariance import covariance_analysis
    from insdesign.presentation.budget import dominant_text
    from insdesign.reporting.sections.alignment import ASSUMPTION
    res, pages, data, design = short_report
    text = " ".join(" ".join(pages).split())
    secs = data["sections"]
    b = error_budget(design)
    bud = secs["budget"]["numbers"]
    src, share = b.dominant("source")
    assert bud["dominant_source"] == src
    assert bud["dominant_share"] == pytest.approx(share, rel=1e-9)
    assert sum(r["share"] for r in bud["by_source"]) == pytest.approx(1.0, rel=1e-9)
    assert secs["summary"]["numbers"]["what_dominates"] == dominant_text(b)
    assert " ".join(dominant_text(b).split()) in text
    for r in secs["comparison"]["numbers"]["laws"]:
        if r.get("shares"):
            assert sum(r["shares"].values()) == pytest.approx(1.0, rel=1e-9), r["name"]
            assert r["dominant"] == max(r["shares"], key=r["shares"].get)
    assert " ".join(ASSUMPTION.split()) in text
    al = secs["alignment"]["numbers"]
    assert al["mode"] == design.alignment.mode == "gyrocompass"
    perfect = covariance_analysis(design.with_overrides(["alignment.mode=perfect"]))
    assert al["cep_perfect"] == pytest.approx(float(perfect.cep[-1]), rel=1e-9)
    assert al["cep_design"] == pytest.approx(secs["mission"]["numbers"]["cep"], rel=1e-12)
    mc = secs["monte_carlo"]["numbers"]
    assert mc["runs"] == 20
    assert mc["final_cep50_low"] <= mc["final_cep50_value"] <= mc["final_cep50_high"]
    assert set(mc["judged_on"]) == {v["key"] for v in data["requirements"]}
    assert fmt(mc["final_cep50_value"], "nmi") in text

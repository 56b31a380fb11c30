"""The CLI package: exit codes, one-paragraph errors, and each command's adapter
(design -> analysis -> presentation), with its JSON checked against the analysis that
made it."""

import io
import json
import math
from contextlib import redirect_stderr, redirect_stdout

import pytest

from insdesign import cli
from insdesign.analyses.modal import modal_analysis
from insdesign.api import load_design
from insdesign.cli.report import report as report_command
from insdesign.cli.result import CommandResult
from insdesign.core.errors import AnalysisUnavailableError

DEG = math.pi / 180
SHORT = ["--set", "mission.profile=stationary", "--set", "mission.segments=[]",
         "--set", "mission.duration=20 min", "--set", "alignment.mode=perfect"]


def run(*argv):
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = cli.main(list(argv))
    return code, out.getvalue(), " ".join(err.getvalue().split())


# ------------------------------------------------------------------ exit codes, errors

def test_exit_codes_are_documented_and_the_commands_listed():
    assert set(cli.EXIT_CODES) == {0, 1, 2, 3, 130, 143}
    assert list(cli.COMMANDS) == ["check", "modulation", "covariance", "simulate",
                                  "budget", "montecarlo", "optimize", "report"]
    code, out, _ = run()
    assert code == 2 and out.startswith("usage: insdesign")


def test_a_bad_key_is_an_invalid_design_and_a_bad_flag_an_invalid_command_line():
    code, out, err = run("check", "--set", "rotation.amplitud=1")
    assert (code, out) == (2, "")
    assert err.startswith("insdesign: error: invalid design: rotation.amplitud: unknown key")
    assert err.endswith("Did you mean 'rotation.amplitude'?")
    code, out, err = run("check", "--set", "rotation.amplitude")
    assert (code, out) == (2, "")
    assert err.startswith("insdesign: error: invalid command line: --set: override "
                          "'rotation.amplitude' is not of the form KEY=VALUE")


def test_a_law_the_turntable_cannot_carry_is_a_warning_and_strict_refuses_it(monkeypatch):
    """A what-if analysis computes on a law the turntable cannot carry, with a warning on
    stderr; --strict refuses it before any analysis (exit 2)."""
    ran = []
    monkeypatch.setitem(cli.COMMANDS, "covariance", (
        lambda d, a: ran.append(d) or CommandResult({}, "done"), "covariance"))
    code, out, err = run("covariance", "--set", "turntable.max_torque=0.001 N*m")
    assert (code, out, len(ran)) == (0, "done\n", 1)
    assert err.startswith("insdesign: warning: the turntable cannot carry this design's "
                          "rotation law; the results assume that it does: "
                          "turntable.max_torque: This law is not feasible on this "
                          "turntable: peak torque 0.0107 N*m > limit 0.001 N*m at t = ")
    code, out, err = run("covariance", "--strict", "--set", "turntable.max_torque=0.001 N*m")
    assert (code, out, len(ran)) == (2, "", 1)
    assert err.startswith("insdesign: error: infeasible design: turntable.max_torque: This "
                          "law is not feasible on this turntable: peak torque 0.0107 N*m > "
                          "limit 0.001 N*m at t = ")
    assert err.endswith("'insdesign optimize' finds the best law that fits.")


def test_an_analysis_that_does_not_handle_the_design_exits_3(monkeypatch):
    def unavailable(design, args):
        raise AnalysisUnavailableError("the objective handles single-axis laws")
    monkeypatch.setitem(cli.COMMANDS, "modulation", (unavailable, "modulation"))
    assert run("modulation") == (3, "", "insdesign: error: the objective handles "
                                        "single-axis laws")


def test_interrupted_exits_130(monkeypatch):
    def interrupted(design, args):
        raise KeyboardInterrupt
    monkeypatch.setitem(cli.COMMANDS, "modulation", (interrupted, "modulation"))
    assert run("modulation") == (130, "", "insdesign: error: interrupted (SIGINT); no "
                                          "output file was written or changed")


def test_an_import_bug_in_insdesign_is_a_bug_not_a_notice(monkeypatch):
    """The old CLI turned a ModuleNotFoundError of its own modules into 'not available in
    this version' (exit 3); an import bug must surface as one."""
    def broken(design, args):
        import insdesign.no_such_module  # noqa: F401 - the import is the point
    monkeypatch.setitem(cli.COMMANDS, "modulation", (broken, "modulation"))
    with pytest.raises(ModuleNotFoundError, match="insdesign.no_such_module"):
        cli.main(["modulation"])


# ------------------------------------------------------------------ the commands

def test_check_prints_the_normalised_design_that_loads_back(tmp_path):
    code, out, err = run("check")
    d = load_design()
    assert (code, err) == (0, "")
    head = out.splitlines()[:2]
    assert head == [f"# design {d.name!r} from <built-in default>, valid",
                    f"# normalised design (sha256 {d.digest()[:16]}); it loads back as is"]
    p = tmp_path / "d.toml"
    p.write_text(out)
    assert load_design(p).digest() == d.digest()
    code, out, _ = run("check", "--json")
    data = json.loads(out)
    assert data["design"]["digest"] == d.digest()
    assert data["si"] == json.loads(json.dumps(d.si()))


def test_modulation_json_is_the_analysis_and_the_text_its_table():
    code, out, _ = run("modulation", "--json")
    data = json.loads(out)
    assert code == 0
    d = load_design()
    assert (data["design"]["name"], data["design"]["digest"]) == (d.name, d.digest())
    assert data["heading"] == pytest.approx(30 * DEG) and data["units"]["heading"] == "rad"
    assert set(data["abserr"]) <= set(data) and data["abserr"]["mean_C_ns"] < 1e-13
    code, text, _ = run("modulation")
    lines = text.splitlines()
    assert lines[:2] == [
        "# design 'paper-default' (<built-in default>); body level, heading 30 deg",
        "# modulation analysis: sinusoidal, amplitude 137.8 deg, period 120 s, axis z"]
    assert (f"horizontal residual fraction  {data['horizontal_residual_fraction']:10.6f}   "
            "(largest, over bias directions)") in lines


def test_covariance_json_holds_the_sentences_of_the_result_codes():
    code, out, _ = run("covariance", "--json", "-q", *SHORT)
    data = json.loads(out)
    assert code == 0
    s = data["settings"]
    assert s["initial_alignment"] == ("perfect (zero initial position, velocity and "
                                      "attitude error)")
    assert s["cep"] == "exact for the 2x2 horizontal covariance"
    assert s["initial_attitude_sigma"] == [0.0, 0.0, 0.0]
    m = load_design(None, [a for a in SHORT if a != "--set"]).mission
    periods = modal_analysis(m.latitude, m.altitude).periods()
    assert data["modal_periods"] == pytest.approx(periods, rel=1e-12)
    code, text, _ = run("covariance", "-q", *SHORT)
    lines = text.splitlines()
    assert lines[:2] == ["# covariance analysis (8): 43 states, step 1 s, 0.3333 h",
                         "# initial alignment: perfect (zero initial position, velocity "
                         "and attitude error)"]
    sh = data["final_horizontal_sigma"]
    assert lines[2] == f"final horizontal sigma   {sh:.6g} m  ({sh / 1852:.6g} nmi)"
    assert lines[-1] == (f"modal periods (at rest, 55 deg): Schuler "
                         f"{periods['schuler'] / 60:.4f} min, Foucault "
                         f"{periods['foucault'] / 3600:.4f} h, Earth rate "
                         f"{periods['earth_rate'] / 3600:.4f} h")


def test_simulate_text_shows_the_json_numbers_in_display_units():
    args = ["simulate", "-q", *SHORT, "--set", "imu.rate=20 Hz"]
    code, out, _ = run(*args, "--json")
    data = json.loads(out)
    assert code == 0 and data["steps"] == 24000 and data["units"]["imu_rate"] == "Hz"
    code, text, _ = run(*args)
    lines = text.splitlines()
    fhe = data["final_horizontal_error"]
    assert lines[1] == (f"# 24000 steps at 20 Hz, 0.3333 h, vertical channel baro-damped, "
                        f"sensor errors drawn from the spec with seed {data['seed']}")
    assert lines[2] == f"{'final horizontal error':34s} {fhe:12.4g} m ({fhe / 1852:.4g} nmi)"
    ae = [x / (DEG / 3600) for x in data["final_attitude_error_n"]]
    assert lines[6] == (f"{'final attitude error phi E, N, U':34s} {ae[0]:10.4g} "
                        f"{ae[1]:10.4g} {ae[2]:10.4g} arcsec")


def test_report_adapter_exit_codes_follow_strict_and_failures(monkeypatch):
    """The report adapter's exit code: 1 under --strict with a requirement not met or an
    infeasible law, 1 for a failed analysis, else 0 (the report itself is faked)."""
    import types

    from insdesign.reporting.requirements import FAILED, PASSED

    def fake(verdicts, feasible=True, failures=None):
        return types.SimpleNamespace(
            pages=3, pdf="r.pdf", json="r.json", verdicts=verdicts, failures=failures or {},
            data={"law_feasible": feasible,
                  "sections": {"summary": {"numbers": {"law_infeasible_reason": "why"}}}})

    ok = types.SimpleNamespace(key="cep", sense="max", limit=1852.0, value=926.0,
                               unit="nmi", margin=0.5, status=PASSED)
    bad = types.SimpleNamespace(key="cep", sense="max", limit=1852.0, value=3704.0,
                                unit="nmi", margin=-1.0, status=FAILED)
    d = load_design()
    cases = [((fake([ok]), False), 0), ((fake([bad]), False), 0), ((fake([bad]), True), 1),
             ((fake([ok], feasible=False), True), 1),
             ((fake([ok], failures={"x": "boom"}), False), 1)]
    import insdesign.reporting as rep
    for (res, strict), code in cases:
        monkeypatch.setattr(rep, "write_report", lambda *a, r=res, **k: r)
        args = types.SimpleNamespace(output=None, quiet=True, strict=strict)
        out = report_command(d, args)
        assert out.exit_code == code
        assert out.files == ["r.pdf", "r.json"] and out.data["files"] == ["r.pdf", "r.json"]
    monkeypatch.setattr(rep, "write_report", lambda *a, **k: fake([bad], feasible=False))
    text = report_command(d, types.SimpleNamespace(output=None, quiet=True, strict=True)).text
    assert text.splitlines() == [
        "# design review report of 'paper-default': 3 pages", "# wrote r.pdf",
        "# wrote r.json",
        f"{'requirement':<34} {'limit':>14} {'value':>14} {'margin':>9}  verdict",
        f"{'requirements.cep':<34} {'<= 1 nmi':>14} {'2 nmi':>14} {'-100 %':>9}  FAILED",
        "FAILED: this design's rotation law is not feasible on its turntable: why",
        "--strict: requirements.cep FAILED, the rotation law is infeasible on the turntable"]

"""One JSON shape across commands: every command's ``--json`` validates against the JSON
Schema of the envelope and of its body, spells the design's identity one way, names the
unit of each number, and lists its warnings; ``--timeseries`` writes the result's time
series."""

import io
import json
import math
from contextlib import redirect_stderr, redirect_stdout

import jsonschema
import numpy as np
import pytest

from insdesign import cli
from insdesign.api import load_design
from insdesign.core.tables import read_table
from insdesign.core.units import parse_unit
from insdesign.presentation.envelope import BODIES, ENVELOPE_KEYS, SCHEMA_VERSION, json_schema

SHORT = ["mission.profile=stationary", "mission.segments=[]", "mission.duration=20 min",
         "imu.rate=20 Hz", "analysis.monte_carlo_runs=4"]
SET = [a for kv in SHORT for a in ("--set", kv)]
WEAK = ["--set", "turntable.max_torque=0.001 N*m"]


def run(*argv):
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = cli.main(list(argv))
    return code, out.getvalue(), " ".join(err.getvalue().split())


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """Every command's --json on the short design (the report written to a temporary
    folder)."""
    out = {}
    for name in cli.COMMANDS:
        extra = ["-o", str(tmp_path_factory.mktemp("report") / "r.pdf")] \
            if name == "report" else []
        code, text, _ = run(name, "--json", "-q", *SET, *extra)
        assert code == 0, name
        out[name] = json.loads(text)
    return out


def test_every_command_has_a_body_schema():
    """A command added to the CLI gets the envelope by construction; its body schema is
    what documents it, so every command has one."""
    assert set(BODIES) == set(cli.COMMANDS)


@pytest.mark.parametrize("name", list(cli.COMMANDS))
def test_each_json_validates_against_its_schema_and_the_whole(outputs, name):
    data = outputs[name]
    jsonschema.validate(data, json_schema(name))
    jsonschema.validate(data, json_schema())
    assert data["command"] == name and data["schema_version"] == SCHEMA_VERSION
    assert list(data)[:len(ENVELOPE_KEYS)] == list(ENVELOPE_KEYS)


def test_the_schemas_are_valid_and_refuse_a_broken_envelope(outputs):
    jsonschema.Draft202012Validator.check_schema(json_schema())
    for name in cli.COMMANDS:
        jsonschema.Draft202012Validator.check_schema(json_schema(name))
    data = dict(outputs["covariance"])
    bad = {**data, "design": {**data["design"], "digest": "not-a-digest"}}
    with pytest.raises(jsonschema.ValidationError, match="does not match"):
        jsonschema.validate(bad, json_schema())
    with pytest.raises(jsonschema.ValidationError, match="'cep' is a required property"):
        jsonschema.validate({k: v for k, v in data.items() if k != "cep"},
                            json_schema("covariance"))
    with pytest.raises(jsonschema.ValidationError, match="'units' is a required property"):
        jsonschema.validate({k: v for k, v in data.items() if k != "units"}, json_schema())


def test_the_design_is_spelled_one_way(outputs):
    """Before, the identity was 'digest', 'design'+'digest', 'settings.design_digest',
    'design_digest', and nothing for optimize."""
    d = load_design(None, SHORT)
    block = {"name": d.name, "source": "<built-in default>", "digest": d.digest(),
             "overrides": SHORT}
    for name, data in outputs.items():
        assert data["design"] == block, name
        flat = json.dumps({k: v for k, v in data.items() if k != "design"})
        assert d.digest() not in flat or name == "report", name   # the report's provenance
        assert '"design_digest"' not in flat and '"digest":' not in flat.replace(
            '"digest": ""', "") or name == "report", name


def _units(units, prefix=""):
    for k, v in units.items():
        if isinstance(v, dict):
            yield from _units(v, f"{prefix}{k}.")
        else:
            yield f"{prefix}{k}", v


@pytest.mark.parametrize("name", list(cli.COMMANDS))
def test_every_unit_is_a_unit(outputs, name):
    """Each unit of the units map is a unit expression (with an optional note in
    parentheses, 'm (ENU)')."""
    for key, unit in _units(outputs[name]["units"]):
        expr = unit.split(" (")[0]
        factor, _ = parse_unit(expr)
        assert factor == 1.0, (name, key, unit)      # SI: no scale factor


def _floats(value):
    if isinstance(value, bool) or value is None:
        return False
    if isinstance(value, float) or value in ("inf", "-inf", "nan"):
        return True
    if isinstance(value, list):
        return any(_floats(v) for v in value)
    return False


@pytest.mark.parametrize("name", ["modulation", "covariance", "simulate", "optimize"])
def test_every_number_has_a_unit(outputs, name):
    """Each top-level key of the body holding real numbers has an entry in units
    (counts, codes and words need none)."""
    data = outputs[name]
    missing = [k for k, v in data.items() if k not in ENVELOPE_KEYS and _floats(v)
               and k not in data["units"]]
    assert not missing, missing


def test_check_units_are_those_of_each_key(outputs):
    units = outputs["check"]["units"]["si"]
    d = load_design(None, SHORT)
    assert units["mission.latitude"] == "rad" and units["imu.gyro.arw"] == "rad/sqrt(s)"
    assert units["turntable.max_torque"] == "N*m" and units["imu.accel.bias"] == "m/s^2"
    # a stationary profile reads no segments: neither the normalised design nor si has them
    assert "mission.segments" not in units and "mission.segments" not in d.si()
    from insdesign.design import SCHEMA
    from insdesign.presentation.design import check_json
    flight = check_json(load_design(), SCHEMA)["units"]["si"]
    assert flight["mission.segments"]["heading_change"] == "rad"
    assert outputs["check"]["si"]["mission.latitude"] == pytest.approx(d.mission.latitude)


# ------------------------------------------------------------------ warnings

@pytest.mark.parametrize("name", ["check", "modulation"])
def test_an_infeasible_law_is_a_warning_in_the_json_and_strict_refuses(name):
    code, text, err = run(name, "--json", *SET, *WEAK)
    data = json.loads(text)
    assert code == 0 and err.startswith("insdesign: warning: the turntable cannot carry")
    assert [w["code"] for w in data["warnings"]] == ["infeasible_law"]
    assert "peak torque 0.0104 N*m > limit 0.001 N*m" in data["warnings"][0]["message"]
    jsonschema.validate(data, json_schema(name))
    code, text, err = run(name, "--json", "--strict", *SET, *WEAK)
    assert (code, text) == (2, "") and err.startswith("insdesign: error: infeasible design")


def test_modulation_of_an_infeasible_law_gives_its_residuals():
    """The kinematic analysis does not depend on the motor: the residuals are those of
    the same law on a strong turntable."""
    weak = json.loads(run("modulation", "--json", *SET, *WEAK)[1])
    strong = json.loads(run("modulation", "--json", *SET)[1])
    assert weak["mean_C_ns"] == strong["mean_C_ns"] and strong["warnings"] == []
    assert weak["horizontal_residual_fraction"] == strong["horizontal_residual_fraction"]


def test_optimize_does_not_warn_about_the_designs_own_law():
    """The default law needs 0.0104 N*m; the optimiser slows it down to fit 0.0102."""
    weak = ["--set", "turntable.max_torque=0.0102 N*m"]
    assert run("modulation", "--strict", *SET, *weak)[0] == 2
    code, text, err = run("optimize", "--json", "-q", *SET, *weak)
    data = json.loads(text)
    assert (code, err, data["warnings"]) == (0, "", [])
    assert data["peak_torque"] <= 0.0102 * (1 + 1e-6) and data["success"]


# ------------------------------------------------------------------ --timeseries

@pytest.mark.parametrize("name", ["simulate", "covariance"])
@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_timeseries_writes_the_results_table(name, suffix, tmp_path):
    import insdesign
    path = tmp_path / f"ts{suffix}"
    code, text, _ = run(name, "-q", "--json", *SET, "--timeseries", str(path))
    assert code == 0
    cols, units = read_table(path)
    api = {"simulate": insdesign.simulate, "covariance": insdesign.covariance}[name]
    df = api(None, SHORT).to_pandas()
    np.testing.assert_array_equal(cols["t"], df.index.to_numpy())
    for k in df.columns:
        np.testing.assert_array_equal(cols[k], df[k].to_numpy(), err_msg=k)
        assert units[k] == df.attrs["units"][k]
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


def test_a_bad_timeseries_path_is_refused_before_any_analysis(tmp_path, monkeypatch):
    ran = []
    monkeypatch.setitem(cli.COMMANDS, "simulate", (lambda d, a: ran.append(d), "simulate"))
    code, out, err = run("simulate", "--timeseries", str(tmp_path / "x.xlsx"))
    assert (code, out, ran) == (2, "", [])
    assert err == (f"insdesign: error: invalid command line: --timeseries: the file name "
                   f"must end in .csv or .parquet, got '{tmp_path / 'x.xlsx'}'")
    code, _, err = run("simulate", "--timeseries", str(tmp_path))
    assert code == 2 and "is a directory" in err and ran == []


def test_an_unwritable_timeseries_path_is_an_error_without_a_file(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    code, out, err = run("covariance", "-q", *SET, "--timeseries", str(blocker / "x.csv"))
    assert (code, out) == (2, "")
    assert err.startswith("insdesign: error: invalid command line: --timeseries: cannot "
                          "write") and "is a file, not a folder" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_the_json_keeps_its_numbers(outputs):
    """The envelope moved the identity keys only: the numbers are the analysis'."""
    import insdesign
    cov = insdesign.covariance(None, SHORT)
    assert outputs["covariance"]["cep"] == cov.final_cep
    assert outputs["covariance"]["final_sigma"]["dN"] == float(cov.sigma_of("dN")[-1])
    assert math.isfinite(outputs["simulate"]["final_horizontal_error"])


def test_the_report_cites_what_is_known_of_the_founding_paper(outputs):
    """On its reproducibility page and in its JSON; the title, authors and journal are
    said to be unknown, not guessed."""
    from pypdf import PdfReader

    from insdesign.presentation.report_command import FOUNDING_PAPER
    rep = outputs["report"]
    assert rep["sections"]["reproducibility"]["numbers"]["founding_paper"] == FOUNDING_PAPER
    text = " ".join(" ".join((p.extract_text() or "").split())
                    for p in PdfReader(rep["files"][0]).pages)
    assert "Its title, authors and journal are not known to us" in text
    assert "forced rotation of its sensor block" in text


def test_budget_and_montecarlo_bodies(outputs):
    """The two commands of issue 10: the budget's shares add to one and its groups to
    the total variance; the Monte Carlo's statistics are intervals around their values,
    one per run in the lists; their schemas refuse a body without its statistics."""
    b = outputs["budget"]
    for by in ("by_source", "by_axis", "by_term"):
        assert sum(r["share"] for r in b[by]) == pytest.approx(1.0, rel=1e-9), by
        assert math.sqrt(sum(r["horizontal_variance"] for r in b[by])) == pytest.approx(
            b["final_horizontal_sigma"], rel=1e-9), by
    assert b["dominant"]["source"] == max(b["by_source"], key=lambda r: r["share"])["group"]
    m = outputs["montecarlo"]
    assert m["runs"] == 4 == len(m["final_horizontal_error"]) == len(m["run_seeds"])
    for key, stats in (("final", ("cep50", "cep95", "rms")), ("max", ("cep50", "cep95"))):
        for k in stats:
            st = m["statistics"][key][k]
            lo = -math.inf if st["low"] == "-inf" else st["low"]
            hi = math.inf if st["high"] == "inf" else st["high"]
            assert lo <= st["value"] <= hi, (key, k)
    assert m["statistics"]["final"]["cep50"]["value"] == pytest.approx(
        float(np.quantile(m["final_horizontal_error"], 0.5)), rel=1e-12)
    for name, key in (("budget", "by_source"), ("montecarlo", "statistics")):
        with pytest.raises(jsonschema.ValidationError, match=f"'{key}' is a required"):
            jsonschema.validate({k: v for k, v in outputs[name].items() if k != key},
                                json_schema(name))
    broken = json.loads(json.dumps(m))
    del broken["statistics"]["final"]["cep95"]["high"]
    with pytest.raises(jsonschema.ValidationError, match="'high' is a required"):
        jsonschema.validate(broken, json_schema("montecarlo"))


# ------------------------------------------------------------------ every unit of every JSON

#: Keys whose numbers are dimensionless by their name: counts, probabilities, ratios,
#: status codes, seeds, indices.
_DIMENSIONLESS = {"runs", "n", "count", "coverage", "p", "probability", "confidence",
                  "share", "fraction", "ratio", "status", "steps", "seed", "run_seeds",
                  "harmonic", "index", "workers", "iterations", "term_share",
                  "schema_version"}
_DIMENSIONLESS_SUFFIXES = ("_share", "_fraction", "_ratio", "_count", "_runs", "_steps",
                           "_seed", "_seeds", "_probability", "_coverage", "_index")


def _numeric_leaves(value, path=(), row=None):
    """(key path, the 'key' of the row it is in or None, value) of every number in a
    JSON value (lists are not keys)."""
    if isinstance(value, bool) or value is None:
        return
    if isinstance(value, (int, float)) or value in ("inf", "-inf", "nan"):
        yield path, row, value
    elif isinstance(value, dict):
        key = next((value[k] for k in ("key", "name") if isinstance(value.get(k), str)),
                   row)
        for k, v in value.items():
            yield from _numeric_leaves(v, path + (k,), key)
    elif isinstance(value, list):
        for v in value:
            yield from _numeric_leaves(v, path, row)


def _unit_of(units, path, row=None):
    """The unit the map gives a key path: a string on the way applies to the whole
    subtree; in a table whose rows carry a ``key`` or ``name`` (the report's requirements,
    the optimiser's constraints), a field the map does not name takes the unit of the
    row's key; None when the map names none."""
    u = _unit_at(units, path)
    if u is None and row is not None and path:
        u = _unit_at(units, path[:-1] + (row,))
    return u


def _unit_at(units, path):
    u = units
    for key in path:
        if isinstance(u, str):
            return u
        if not isinstance(u, dict) or key not in u:
            return None
        u = u[key]
    return u if isinstance(u, str) else None


def _unit_problems(data):
    """What is wrong with the units of one command's JSON: numbers without a unit, and
    dimensionless quantities (by their key's name) with a unit other than '1'."""
    body = {k: v for k, v in data.items() if k not in ENVELOPE_KEYS}
    missing, wrong = [], []
    for path, row, _ in _numeric_leaves(body):
        unit = _unit_of(data["units"], path, row)
        name = ".".join(map(str, path))
        if unit is None:
            missing.append(name)
            continue
        leaf = next((p for p in reversed(path) if isinstance(p, str)), "")
        if (leaf in _DIMENSIONLESS or leaf.endswith(_DIMENSIONLESS_SUFFIXES)) and \
                unit.split(" (")[0] != "1":
            wrong.append(f"{name}: {unit!r}")
    return sorted(set(missing)), sorted(set(wrong))


@pytest.mark.parametrize("name", list(cli.COMMANDS))
def test_every_numeric_key_of_every_json_has_its_unit(outputs, name):
    """Walks the whole body of each command's --json on the default design: every number,
    at any depth, has a unit in the envelope's units map ('1' for none), and the counts,
    probabilities, ratios and codes have '1' (issue 18: montecarlo gave 'm' to coverage,
    p, n and confidence)."""
    missing, wrong = _unit_problems(outputs[name])
    assert not missing, f"{name}: numbers without a unit: {missing[:40]}"
    assert not wrong, f"{name}: dimensionless with a unit: {wrong[:40]}"


SHIP_SHORT = ["--set", "mission.duration=1 h", "--set", "mission.segments=[]",
              "--set", "analysis.monte_carlo_runs=4", "--set", "imu.rate=20 Hz"]


@pytest.fixture(scope="module")
def ship_outputs(tmp_path_factory):
    """The quick commands' --json on the ship example (shortened)."""
    out = {}
    for name in ("check", "modulation", "covariance", "simulate", "budget", "montecarlo"):
        code, text, err = run(name, "ship", "--json", "-q", *SHIP_SHORT)
        assert code in (0, 1), (name, err)
        out[name] = json.loads(text)
    return out


@pytest.mark.parametrize("name", ["check", "modulation", "covariance", "simulate", "budget",
                                  "montecarlo"])
def test_every_numeric_key_of_the_ship_json_has_its_unit(ship_outputs, name):
    missing, wrong = _unit_problems(ship_outputs[name])
    assert not missing, f"{name}: numbers without a unit: {missing[:40]}"
    assert not wrong, f"{name}: dimensionless with a unit: {wrong[:40]}"


def test_the_unit_walker_finds_what_it_must():
    """The walker is not vacuous: a number without a unit and a probability in metres are
    found, a unit on the way covers its subtree."""
    data = {"units": {"a": "m", "b": {"c": "s"}, "stats": "m"}, "a": [1.0, 2.0],
            "b": {"c": 3.0, "d": 4.0}, "stats": {"coverage": 0.95, "value": 1.0}, "e": 1}
    missing, wrong = _unit_problems(data)
    assert missing == ["b.d", "e"]
    assert wrong == ["stats.coverage: 'm'"]

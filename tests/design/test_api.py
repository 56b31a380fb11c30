"""The top-level API: its doctests run, the names reach the same functions however the
modules were imported, ``import insdesign`` stays light, and a design is taken in every
form the docstrings promise."""

import doctest
import math
import subprocess
import sys
import warnings

import numpy as np
import pytest

import insdesign
import insdesign.api as api
from insdesign import _API as API
from insdesign.api import load_design
from insdesign.core.errors import (
    ArgumentError,
    DesignError,
    InfeasibleDesignError,
    InfeasibleLawWarning,
)
from insdesign.design import Design

SHORT = ["mission.profile=stationary", "mission.segments=[]", "mission.duration=20 min",
         "imu.rate=20 Hz"]
#: a law the default turntable cannot carry (it needs 0.0104 N*m)
WEAK = ["turntable.max_torque=0.001 N*m"]


def test_the_doctests_of_the_api_run():
    """Every function of the top-level API has an example, and each example runs."""
    finder, runner = doctest.DocTestFinder(), doctest.DocTestRunner()
    found = finder.find(api) + finder.find(load_design, "load_design")
    tests = {t.name.rpartition(".")[2]: t for t in found if t.examples}
    assert set(tests) >= {"api", "load_design", "simulate", "covariance", "optimize",
                          "report"}
    for t in tests.values():
        runner.run(t)
    failed, attempted = runner.summarize(verbose=False)
    assert failed == 0 and attempted >= 20


def test_each_top_level_name_is_documented_and_reached_from_the_package():
    for name in API:
        fn = getattr(api, name)
        assert "Examples" in fn.__doc__ and "Returns" in fn.__doc__, name
        assert name in insdesign.__all__ and name in dir(insdesign)
    assert insdesign.simulate is api.simulate
    assert insdesign.load_design is load_design


def test_the_api_names_are_functions_whatever_was_imported_first():
    """No module has the name of a top-level function, so importing the modules behind
    them does not replace the functions (Python binds a submodule to its package's
    attribute of the same name)."""
    import insdesign.analyses.covariance as cv
    import insdesign.optimization as opt
    import insdesign.reporting as rep
    assert insdesign.covariance is api.covariance and callable(cv.covariance_analysis)
    assert insdesign.optimize is api.optimize and callable(opt.optimize_rotation)
    assert insdesign.report is api.report and callable(rep.write_report)
    with pytest.raises(AttributeError, match="no attribute 'simulat'"):
        insdesign.simulat  # noqa: B018


def test_calling_a_module_is_the_api_function(monkeypatch):
    seen = []
    monkeypatch.setattr(api, "covariance", lambda *a, **k: seen.append((a, k)) or "ran")
    assert insdesign.covariance("x.toml", strict=True) == "ran"
    assert seen == [(("x.toml",), {"strict": True})]


def test_import_insdesign_stays_light():
    """``import insdesign`` loads none of the analysis modules (nor numpy)."""
    code = ("import sys, insdesign; mods = [m for m in sys.modules if m.startswith("
            "('insdesign.', 'numpy', 'scipy', 'control', 'casadi', 'numba', 'matplotlib'))];"
            "print(sorted(mods))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == ("['insdesign._version', 'insdesign.core', 'insdesign.core.conventions', "
                   "'insdesign.core.errors']")


def test_a_design_is_a_design_a_path_or_none(tmp_path):
    d = load_design(None, SHORT)
    assert api.as_design(d) is d
    assert api.as_design(None, SHORT).digest() == d.digest()
    p = tmp_path / "d.toml"
    p.write_text(d.to_toml())
    assert api.as_design(p).digest() == d.digest() == api.as_design(str(p)).digest()
    assert api.as_design(d, ["rotation.period=60 s"]).rotation.period == 60.0
    assert api.as_design(d, "rotation.period=60 s").rotation.period == 60.0
    with pytest.raises(ArgumentError, match="design must be a Design .* got a dict"):
        api.as_design({"mission": {}})
    with pytest.raises(DesignError, match="does not exist"):
        insdesign.simulate(tmp_path / "missing.toml")


def test_the_readme_line_runs_on_a_short_design():
    res = insdesign.simulate(insdesign.load_design(None, SHORT))
    assert res.t[-1] == 1200.0 and res.seed == load_design().analysis.seed


# ------------------------------------------------------------------ an infeasible law

def test_an_infeasible_law_warns_and_the_numbers_are_the_building_blocks():
    """The what-if analyses compute on a law the turntable cannot carry, with a warning
    naming the limit; ``strict`` refuses before computing; the numbers are those of the
    building block, which never consults the turntable."""
    from insdesign.analyses.covariance import covariance_analysis
    d = load_design(None, SHORT + WEAK)
    with pytest.warns(InfeasibleLawWarning, match=r"cannot carry .* peak torque 0\.0104 "
                                                  r"N\*m > limit 0\.001 N\*m"):
        res = insdesign.covariance(d)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ref = covariance_analysis(d)
    np.testing.assert_array_equal(res.sigma, ref.sigma)
    with pytest.raises(InfeasibleDesignError, match="turntable.max_torque"):
        insdesign.covariance(d, strict=True)
    with pytest.raises(InfeasibleDesignError, match="turntable.max_torque"):
        insdesign.simulate(d, strict=True)
    with pytest.warns(InfeasibleLawWarning):
        insdesign.simulate(d, errors="none")


def test_a_feasible_law_gives_no_warning():
    d = load_design(None, SHORT)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert api.check_law(d) is None
    assert isinstance(d, Design)


# ============================================== the API as a notebook user expects it

PERFECT_SHORT = [*SHORT, "alignment.mode=perfect"]


def test_overrides_as_a_string_or_a_mapping():
    one = load_design(None, "rotation.amplitude=140 deg")
    assert one.rotation.amplitude == pytest.approx(math.radians(140))
    via_api = api.covariance(None, {"mission.profile": "stationary",
                                          "mission.segments": [],
                                          "mission.duration": "20 min",
                                          "imu.rate": "20 Hz", "alignment.mode": "perfect"})
    by_list = api.covariance(None, PERFECT_SHORT)
    assert via_api.final_horizontal_sigma == by_list.final_horizontal_sigma


def test_every_result_has_a_working_repr_and_an_html_table():
    d = load_design(None, PERFECT_SHORT)
    results = {"covariance": api.covariance(d), "simulate": api.simulate(d),
               "budget": api.budget(d),
               "monte_carlo": api.monte_carlo(d, runs=2),
               "optimize": api.optimize(d, certify=False)}
    for name, r in results.items():
        assert repr(r), name
        page = r._repr_html_()
        assert page.startswith("<table>") and "</table>" in page, name
    assert repr(d).startswith("<Design 'paper-default' from <built-in default>, overrides")
    assert "[rotation]" in d._repr_html_()
    opt = results["optimize"]
    assert repr(opt).splitlines()[0] == "RotationOptimum of the sinusoidal family"
    assert "options: {}" in repr(opt)            # scipy's formatter raised on it
    page = opt._repr_html_()
    # the amplitude in deg (SI rad inside), as the optimum gives it
    amp = math.degrees(opt.x["amplitude"])
    assert f"<th style='text-align:left'>amplitude</th><td>{amp:.5g}</td><td>deg</td>" in page
    cov = results["covariance"]._repr_html_()
    assert "<th>t [min]</th>" in cov and "cep [" in cov


def test_the_notebook_page_runs_as_written():
    """docs/notebook.rst is a notebook written as a page: every cell is a doctest."""
    from pathlib import Path
    page = Path(__file__).resolve().parents[2] / "docs" / "notebook.rst"
    res = doctest.testfile(str(page), module_relative=False,
                           optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.failed == 0 and res.attempted >= 20


def test_the_readmes_first_screen_states_the_default_designs_numbers():
    """The README's opening section on the default report: each number in it is the
    default design's (read from the design, not typed twice), and the picture exists."""
    import re
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    text = (root / "README.md").read_text(encoding="utf-8")
    first = text.split("## What the default report shows, and why", 1)[1] \
        .split("\n## ", 1)[0]
    d = load_design()
    shown = {"mission.duration": "3-h", "mission.latitude": "55 deg",
             "rotation.amplitude": "137.79 deg", "turntable.max_torque": "0.4 N*m",
             "turntable.max_rate": "20 deg/s", "turntable.angle_range": "300-deg",
             "requirements.cep": "2 nmi", "requirements.horizontal_error_growth": "1 nmi/h"}
    for key, words in shown.items():
        assert words in first, words
        assert d.display(key).replace(" ", "-") == words.replace(" ", "-") or \
            d.display(key) == words or (key == "mission.duration" and
                                        d.mission.duration == 3 * 3600.0), key
    assert d.imu.grade == "medium-accuracy" and "medium-accuracy IMU" in first
    assert d.rotation.law == "sinusoidal" and "sinusoidal law" in first
    assert f"{d.requirements.residual_fraction:g} of a constant bias" in first
    assert math.degrees(d.mission.latitude) == pytest.approx(55.0)
    pic = re.search(r"!\[[^\]]*\]\((docs/report-summary\.png)\)", first)
    assert pic and (root / pic.group(1)).stat().st_size > 10_000

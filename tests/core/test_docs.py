"""The documentation: it builds warning-free, the design-file reference (generated from
the schema) lists every key that ``insdesign check`` prints, and the user guide's examples
run and show the numbers insdesign computes."""

import doctest
import io
import subprocess
import sys
from contextlib import redirect_stdout
from pathlib import Path

import matplotlib
import pytest

from insdesign import cli
from insdesign.api import load_design
from insdesign.design import SCHEMA

matplotlib.use("Agg")
DOCS = Path(__file__).resolve().parents[2] / "docs"
sys.path.insert(0, str(DOCS / "_ext"))
import insdesign_docs  # noqa: E402


def _check_keys(*argv) -> set[str]:
    """The dotted keys of ``insdesign check`` output (TOML), segments as ``key[].sub``."""
    import tomllib
    out = io.StringIO()
    with redirect_stdout(out):
        assert cli.main(["check", *argv]) == 0
    keys = set()

    def walk(d, prefix=""):
        for k, v in d.items():
            if isinstance(v, dict):
                walk(v, f"{prefix}{k}.")
            elif isinstance(v, list) and v and isinstance(v[0], dict):
                keys.add(prefix + k)
                keys.update(f"{prefix}{k}[].{s}" for row in v for s in row)
            else:
                keys.add(prefix + k)
    walk(tomllib.loads(out.getvalue()))
    return keys


def test_the_schema_reference_lists_every_key_check_prints():
    text = insdesign_docs.schema_rst()
    listed = {ln.split("``")[1] for ln in text.splitlines() if ln.startswith("   * - ``")}
    assert set(SCHEMA) <= listed
    for argv in ([], ["--set", "rotation.law=indexing", "--set",
                      'rotation.positions=[{axis = "z", angle = "180 deg", dwell = "10 s"}, '
                      '{axis = "z", angle = "-180 deg", dwell = "10 s"}]',
                      "--set", "requirements.torque_margin=0.2"]):
        printed = _check_keys(*argv)
        assert printed and printed <= listed, printed - listed


def test_the_schema_reference_gives_unit_default_and_range():
    rows = insdesign_docs.schema_rst().split("   * - ")
    row = next(r for r in rows if r.startswith("``turntable.max_torque``"))
    assert "``N*m``" in row and "``0.4 N*m``" in row and "> ``0 N*m``" in row
    assert "<= ``10000 N*m``" in row and "[inner, outer]" in row
    row = next(r for r in rows if r.startswith("``mission.latitude``"))
    assert "``-90 deg`` to ``90 deg``" in row and "``55 deg``" in row
    row = next(r for r in rows if r.startswith("``imu.gyro.bias``"))
    assert "from ``imu.grade``" in row


def test_the_guide_runs_as_written():
    """Every example of the guide is a doctest: its numbers are insdesign's."""
    res = doctest.testfile(str(DOCS / "guide.rst"), module_relative=False,
                           optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.failed == 0 and res.attempted >= 30


def test_the_docs_build_warning_free(tmp_path):
    """One command, from the checkout: sphinx -W (every warning an error)."""
    pytest.importorskip("numpydoc")   # the 'docs' extra (the 'test' extra installs it)
    out = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q",
                          "-b", "html", "-d", str(tmp_path / "doctrees"), str(DOCS),
                          str(tmp_path / "html")], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stderr == ""
    page = (tmp_path / "html" / "design-files.html").read_text(encoding="utf-8")
    assert all(f"<code class=\"docutils literal notranslate\"><span class=\"pre\">{k}"
               f"</span></code>" in page for k in SCHEMA)
    cli_page = (tmp_path / "html" / "cli.html").read_text(encoding="utf-8")
    assert "--timeseries" in cli_page and "--strict" in cli_page


def test_the_studies_page_has_every_study():
    text = insdesign_docs.studies_rst()
    studies = sorted(p.name for p in (DOCS.parent / "studies").glob("*.py")
                     if p.name != "paths.py")
    assert [ln.strip("`") for ln in text.splitlines() if ln.startswith("``studies/")] == \
        [f"studies/{s}" for s in studies]
    assert "137.79 deg" in text and load_design().rotation.law == "sinusoidal"


def test_the_readme_python_section_runs(tmp_path, monkeypatch):
    """The README's Python block, as written, on the default design."""
    import re

    import matplotlib.pyplot as plt
    text = (DOCS.parent / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks and "insdesign.simulate(design)" in blocks[0]
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    with redirect_stdout(out):
        for code in blocks:
            exec(compile(code, "README.md", "exec"), {})
    plt.close("all")
    assert (tmp_path / "errors.csv").exists()
    assert re.search(r"^\d+ m after 3 h$", out.getvalue(), re.M)
    assert re.search(r" IPOPT converged there \(a local optimum\)$", out.getvalue(), re.M)

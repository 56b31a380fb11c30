"""Every study in ``studies/`` runs with ``--fast`` and writes its artefacts (as CI runs
python-control's examples), and the studies reproduce the paper's numbers.

Each study runs in a subprocess with ``INSDESIGN_REPORTS`` pointing at a fresh folder, so
the test knows exactly which files it wrote.
"""

from __future__ import annotations

import json
import math
import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

STUDIES = Path(__file__).resolve().parents[2] / "studies"
SCRIPTS = sorted(p for p in STUDIES.glob("*.py") if p.name != "paths.py")
_RUNS: dict[str, tuple] = {}
#: The founding paper's residual of the lagged uniform law (6 deg/s, tau 10 s, reversal
#: at 0/360 deg): "22 %", two digits, so held to +-0.005 (the discussion of eq. (12)).
PAPER_LAGGED_RESIDUAL = 0.22


def _product_lagged_residual() -> float:
    """insdesign's own figure for the paper's lagged law (0.224269; against the lag's ODE
    in tests/test_modulation.py), computed here, not typed."""
    from insdesign.analyses.modulation import analyze
    from insdesign.models.rotation import LaggedReversing
    d = math.pi / 180.0
    return analyze(LaggedReversing(6 * d, 360 * d, 10.0, reversal="angle")
                   ).horizontal_residual_fraction


UMASK = 0o022                         # the studies run under this umask: files are 0644


def _run_one(script: Path, tmp_root: Path):
    out = tmp_root / script.stem
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, INSDESIGN_REPORTS=str(out), MPLBACKEND="Agg")
    p = subprocess.run([sys.executable, str(script), "--fast"], capture_output=True,
                       text=True, env=env, timeout=600, cwd=str(out), umask=UMASK)
    return p, out / "studies"


def run_study(script: Path, tmp_root: Path):
    """``script --fast``, run once per session; returns (process, output folder)."""
    if script.name not in _RUNS:
        _RUNS[script.name] = _run_one(script, tmp_root)
    return _RUNS[script.name]


@pytest.fixture(scope="session")
def tmp_root(tmp_path_factory):
    """The output root; every study is started here, two at a time (two cores)."""
    from concurrent.futures import ThreadPoolExecutor
    root = tmp_path_factory.mktemp("studies")
    with ThreadPoolExecutor(max_workers=2) as pool:
        futs = {s.name: pool.submit(_run_one, s, root) for s in SCRIPTS}
        for name, f in futs.items():
            _RUNS[name] = f.result()
    return root


def test_there_are_studies():
    names = {p.name for p in SCRIPTS}
    assert {"fig12_growth_ratio.py", "scheme_comparison.py"} <= names


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_study_runs_fast_and_writes_its_artefacts(script, tmp_root):
    p, out = run_study(script, tmp_root)
    assert p.returncode == 0, f"{script.name} failed:\n{p.stdout[-2000:]}\n{p.stderr[-3000:]}"
    assert out.is_dir(), f"{script.name} wrote nothing under INSDESIGN_REPORTS/studies"
    files = [f for f in out.iterdir()]
    assert files, script.name
    assert not [f for f in files if f.name.endswith(".part")], "partial files left behind"
    for f in files:
        assert f.stat().st_size > 0, f
        # the umask's mode, as for reports (issue 14: mkstemp's 0600 before)
        assert stat.S_IMODE(f.stat().st_mode) == 0o666 & ~UMASK, (f, oct(f.stat().st_mode))
    jsons = [f for f in files if f.suffix == ".json"]
    assert jsons, f"{script.name} writes no JSON of its numbers"
    for f in jsons:
        data = json.loads(f.read_text())          # strict JSON (no NaN literals)
        assert "units" in json.dumps(data), f"{f.name} names no units"
    for f in files:
        if f.suffix == ".pdf":
            assert f.read_bytes()[:5] == b"%PDF-"
        if f.suffix == ".png":
            assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _study_json(name, tmp_root):
    script = STUDIES / f"{name}.py"
    assert script.exists(), script
    p, out = run_study(script, tmp_root)
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads((out / f"{name}.json").read_text())


def _residual(amplitude: float) -> float:
    """The product's own residual of a horizontal bias under the sinusoidal law at
    ``amplitude`` [rad]: the numeric period average of C_ns (insdesign.analyses.modulation)."""
    from insdesign.analyses.modulation import analyze
    from insdesign.models.rotation import Sinusoidal
    return analyze(Sinusoidal(amplitude, 120.0)).horizontal_residual_fraction


def test_paper_numbers_reproduces_the_papers_three_numbers(tmp_root):
    data = _study_json("paper_numbers", tmp_root)
    units = data["units"]
    # 1. 137.79 deg: the amplitude at which the modulation analysis leaves no bias
    phi = data["compensating_amplitude"]
    assert units["compensating_amplitude"] == "rad"
    assert _residual(phi) < 1e-9
    assert _residual(phi + math.radians(1.0)) > 5e-3       # and nowhere near it
    assert data["compensating_amplitude_numeric_residual"] < 1e-9
    assert data["compensating_amplitude_deg"] == pytest.approx(math.degrees(phi), rel=1e-12)
    assert data["compensating_amplitude_deg"] == pytest.approx(137.79, abs=0.005)
    assert data["sinusoidal_swing"] == pytest.approx(2 * phi, rel=1e-12)
    assert data["sinusoidal_needs_slip_rings"] is False     # 275.6 deg < 360 deg
    # 2. the lagged uniform law leaves 22 % (the paper, to its two digits); the study's
    # figure is the product's (measured: equal to 1e-16)
    assert data["lagged_residual"] == pytest.approx(PAPER_LAGGED_RESIDUAL, abs=0.005)
    assert data["lagged_residual"] == pytest.approx(_product_lagged_residual(), rel=1e-12)
    assert data["ideal_reversing_residual"] < 1e-9
    # 3. the mean rate 23 % lower: 4 phi_m / 720 deg, closed form and numeric
    assert data["mean_rate_ratio"] == pytest.approx(4 * phi / (4 * math.pi), rel=1e-12)
    assert data["mean_rate_ratio_numeric"] == pytest.approx(data["mean_rate_ratio"],
                                                            rel=1e-4)
    assert data["mean_rate_reduction"] == pytest.approx(0.2345, abs=5e-4)
    # the J0 curve of the study: numeric averages against the closed form (13)
    import numpy as np
    from scipy.special import j0
    c = data["curves"]
    np.testing.assert_allclose(c["sinusoidal_residual_numeric"], j0(c["amplitude"]),
                               atol=1e-9)
    assert c["max_abs_difference_to_J0"] < 1e-9


def test_fig12_curves_reach_zero_at_the_j0_zero(tmp_root):
    data = _study_json("fig12_growth_ratio", tmp_root)
    assert _residual(data["j0_first_zero"]) < 1e-9
    lin = data["linear"]
    import numpy as np
    from scipy.special import j0
    amp = np.asarray(lin["amplitude"])
    assert amp[0] == 0 and math.degrees(amp[-1]) == pytest.approx(180.0)
    # the linear model's growth ratio is |J0| to within 0.02 over 0..180 deg
    for comp in ("lat", "lon"):
        r = np.asarray(lin[f"ratio_{comp}"])
        assert np.max(np.abs(np.abs(r) - np.abs(j0(amp)))) < 0.02
        assert r[0] == pytest.approx(1.0, abs=1e-9)       # no rotation: ratio 1
        # the curve reaches zero at 137.79 deg (within half a degree)
        assert math.degrees(lin[f"zero_{comp}"]) == pytest.approx(137.79, abs=0.5)
    nl = data["nonlinear"]        # the study fails (exit 1) if the simulation does
    assert nl is not None and "nonlinear_unavailable" not in data
    namp = np.asarray(nl["amplitude"])
    for comp in ("lat", "lon"):
        r = np.asarray(nl[f"ratio_{comp}"])
        assert np.max(np.abs(np.abs(r) - np.abs(j0(namp)))) < 0.02
        assert math.degrees(nl[f"zero_{comp}"]) == pytest.approx(137.79, abs=0.5)
        # nonlinear and linear agree on where the growth vanishes
        assert nl[f"zero_{comp}"] == pytest.approx(lin[f"zero_{comp}"], abs=math.radians(0.5))


def test_scheme_comparison_cancels_what_each_scheme_should(tmp_root):
    data = _study_json("scheme_comparison", tmp_root)
    by = {r["scheme"]: r for r in data["schemes"]}
    assert set(by) == {"none", "continuous", "ideal reversing", "lagged reversing",
                       "sinusoidal at the J0 zero", "4-position", "8-position",
                       "8-position-dual", "16-position", "16-position, 600 s dwell"}
    # the Schuler-band warning fires for the 600 s dwell, not for 60 s
    assert by["16-position"]["resonances"] == []
    assert by["16-position, 600 s dwell"]["resonances"][0].startswith("schuler: harmonic 2")
    assert by["none"]["horizontal_residual_fraction"] == pytest.approx(1.0)
    for name in ("continuous", "ideal reversing", "sinusoidal at the J0 zero", "8-position"):
        assert by[name]["horizontal_residual_fraction"] < 1e-9, name
    lagged = by["lagged reversing"]["horizontal_residual_fraction"]
    assert lagged == pytest.approx(PAPER_LAGGED_RESIDUAL, abs=0.005)       # the paper's 22 %
    assert lagged == pytest.approx(_product_lagged_residual(), rel=1e-12)  # measured 1e-16
    # single-axis schemes leave the vertical bias whole; only dual-axis cancels it
    for name, r in by.items():
        if r["axes"] == "single":
            assert r["vertical_residual_fraction"] == pytest.approx(1.0, abs=1e-9), name
    assert by["16-position"]["vertical_residual_fraction"] < 1e-9
    # so with a bias on every gyro the 16-position scheme beats every single-axis one
    best_single = min(r["final_error_all_gyro_bias"] for r in data["schemes"]
                      if r["axes"] == "single")
    assert by["16-position"]["final_error_all_gyro_bias"] < 0.1 * best_single
    # a continuous rotation needs slip rings; the sinusoid at the J0 zero a 275.6 deg cable
    assert by["continuous"]["needs_slip_rings"] is True
    s, u = by["sinusoidal at the J0 zero"], by["ideal reversing"]
    phi = s["swing"] / 2                                      # swing 2 phi_m
    assert _residual(phi) < 1e-9
    assert math.degrees(s["swing"]) == pytest.approx(275.57, abs=0.01)
    # mean-rate ratio of the sinusoid to the uniform law: 4 phi_m / 720 deg at equal period
    ratio = (s["mean_rate"] * s["period"]) / (u["mean_rate"] * u["period"])
    assert ratio == pytest.approx(4 * phi / (4 * math.pi), rel=1e-6)


def test_the_readme_psins_figures_are_the_studys(tmp_root):
    """The README's studies table: the psins-16 error of the deterministic biases (the
    24-h peak, 1.78 km) and of psins-16 stretched to 4 Schuler periods (17.5 km), each the
    study's own figure to the digits printed (measured on the --fast run at a 5 Hz IMU:
    1775.2 m and 17483.9 m)."""
    from _readme import assert_readme_says
    data = _study_json("psins_schemes", tmp_root)
    assert data["units"]["nominal_peak"] == "m"
    by = {r["scheme"]: r for r in data["schemes"]}
    said = r"the psins-16 peak error ([\d.]+) km \(deterministic, over 24 h\)"
    assert_readme_says(said, by["psins-16"]["nominal_peak"] / 1000)
    stretched = (said.replace(r"([\d.]+)", r"[\d.]+")
                 + r", ([\d.]+) km with its cycle stretched to 4 Schuler periods")
    assert_readme_says(stretched, by["psins-16 x 4 T_s"]["nominal_peak"] / 1000)

"""Signed error scenarios (``analysis.error_scenario``) and the simulation's start from the
initial alignment: the paper's case from the CLI and the design file alone, against the
Python API and the linear model; signs; what the random scenario refuses."""

import io
import json
import math
from contextlib import redirect_stderr, redirect_stdout

import numpy as np
import pytest

from insdesign import cli
from insdesign.analyses.covariance import covariance_analysis
from insdesign.analyses.simulation import initial_errors, simulate
from insdesign.api import load_design
from insdesign.core.errors import ArgumentError, DesignError
from insdesign.models import error_model as em
from insdesign.models.imu.errors import ImuErrors
from insdesign.models.imu.spec import ImuSpec
from insdesign.models.rotation import NoRotation
from insdesign.models.trajectory import build_trajectory

DEG_PER_H = math.pi / 180 / 3600

PAPER = """# The founding paper's case: a constant drift of 0.01 deg/h on the north gyro,
# stationary at 55 deg for 3 h, no rotation, perfect alignment.
[mission]
name = "paper-north-gyro"
profile = "stationary"
latitude = "55 deg"
heading = "0 deg"
duration = "3 h"

[imu]
gyro.bias = ["0 deg/h", "{bias}", "0 deg/h"]
gyro.bias_instability = "0 deg/h"
gyro.arw = "0 deg/sqrt(h)"
gyro.scale_factor = "0 ppm"
gyro.scale_factor_asymmetry = "0 ppm"
gyro.misalignment = "0 arcsec"
accel.bias = "0 ug"
accel.bias_instability = "0 ug"
accel.vrw = "0 m/s/sqrt(h)"
accel.scale_factor = "0 ppm"
accel.misalignment = "0 arcsec"
angle_sensor.bias = "0 arcsec"
angle_sensor.noise = "0 arcsec"

[rotation]
law = "none"

[alignment]
mode = "perfect"

[analysis]
error_scenario = "nominal"
"""


def _cli_json(*argv):
    out = io.StringIO()
    with redirect_stdout(out), redirect_stderr(io.StringIO()):
        code = cli.main(list(argv) + ["--json", "-q"])
    assert code == 0
    return json.loads(out.getvalue())


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    path = tmp_path_factory.mktemp("paper") / "paper.toml"
    path.write_text(PAPER.replace("{bias}", "0.01 deg/h"))
    return path


def test_the_papers_case_runs_from_the_cli_and_the_design_file_alone(paper):
    """``insdesign simulate paper.toml --json`` gives the final error of the Python API
    with ``ImuErrors.constant`` (the same numbers: both inject the same deterministic
    error), and the linear model's response agrees with the nonlinear SINS."""
    data = _cli_json("simulate", str(paper))
    d = load_design(paper)
    api = simulate(d, ImuErrors.constant(gyro_bias_s=(0.0, 0.01 * DEG_PER_H, 0.0)))
    np.testing.assert_allclose(data["final_position_error_n"], api.position_error_n[-1],
                               rtol=1e-12)
    assert data["final_horizontal_error"] == pytest.approx(api.final_horizontal_error,
                                                           rel=1e-12)
    assert data["seed"] is None and set(data["initial_errors"].values()) == {0.0}
    assert data["error_scenario"].startswith("nominal sensor errors")
    # the README's figures: 2.97 km east, -0.92 km north (3.11 km) after 3 h (measured
    # 2972.61, -916.74, 3110.76 m; pyins gives 2972.25 / -916.41 m, tests/test_strapdown.py)
    from _readme import assert_readme_says
    e, n = data["final_position_error_n"][:2]
    said = r"`insdesign simulate paper.toml --json`: "
    assert_readme_says(said + r"([-\d.]+) km east", e / 1000)
    assert_readme_says(said + r"[-\d.]+ km east, ([-\d.]+) km north", n / 1000)
    assert_readme_says(said + r"[-\d.]+ km east, [-\d.]+ km north \(([\d.]+) km\)",
                       math.hypot(e, n) / 1000)
    lin = em.constant_error_response(np.arange(0.0, 10801.0), NoRotation(),
                                     lat=d.mission.latitude,
                                     gyro_bias_s=(0.0, 0.01 * DEG_PER_H, 0.0))
    np.testing.assert_allclose(api.position_error_n[-1, :2], lin.position_error_n[-1, :2],
                               rtol=0, atol=1e-3 * api.final_horizontal_error)  # 3.0e-4
    # and the covariance, the magnitude as 1 sigma: one source, so sigma_h = |error|
    cov = covariance_analysis(d)
    assert cov.final_horizontal_sigma == pytest.approx(math.hypot(e, n), rel=4e-4)  # 9.4e-5


def test_a_negative_value_is_a_signed_error_in_the_nominal_scenario_only(tmp_path):
    path = tmp_path / "negative.toml"
    path.write_text(PAPER.replace("{bias}", "-0.01 deg/h").replace("mission.duration", "")
                    .replace('duration = "3 h"', 'duration = "1 h"'))
    d = load_design(path)
    assert ImuSpec.from_design(d, signed=True).gyro.bias[1] == pytest.approx(-0.01 * DEG_PER_H)
    assert ImuSpec.from_design(d).gyro.bias[1] == pytest.approx(0.01 * DEG_PER_H)
    neg = simulate(d)
    pos = simulate(d, ImuErrors.constant(gyro_bias_s=(0.0, 0.01 * DEG_PER_H, 0.0)))
    # a sign flip flips the error (to the nonlinear SINS' second order)
    np.testing.assert_allclose(neg.position_error_n[-1, :2], -pos.position_error_n[-1, :2],
                               rtol=0, atol=1e-3 * pos.final_horizontal_error)
    with pytest.raises(DesignError, match=r"imu.gyro.bias: 0 deg/h, -0.01 deg/h, 0 deg/h: "
                                          r"a negative value is a signed error, which only "
                                          r"analysis.error_scenario = \"nominal\" accepts"):
        load_design(path, ["analysis.error_scenario=random"])
    with pytest.raises(DesignError, match="imu.gyro.arw"):
        load_design(path, ["imu.gyro.arw=-0.001 deg/sqrt(h)"])   # a density is never signed


def test_nominal_misalignment_and_noise_terms():
    spec = ImuSpec.from_design(load_design(None, ["analysis.error_scenario=nominal",
                                                  'imu.gyro.misalignment=["10 arcsec", '
                                                  '"-5 arcsec", "0 arcsec"]']), signed=True)
    e = ImuErrors.nominal(spec, seed=4)
    a = math.radians(10 / 3600)
    np.testing.assert_allclose(e.gyro_misalignment[0], [0.0, a, a])
    np.testing.assert_allclose(e.gyro_misalignment[1], [-a / 2, 0.0, -a / 2])
    # noise terms keep their intensities and stay random, with the seed
    np.testing.assert_array_equal(e.gyro_noise, spec.gyro.noise_density)
    assert e.random and e.seed == 4


def test_the_simulation_starts_from_the_alignment():
    """The initial errors are drawn jointly with the sensor errors: their conditional mean
    follows the sensor errors through the alignment's regression (here: the heading that
    the east gyro bias leaves), the draw is seeded, and given errors are used as given."""
    d = load_design(None, ["mission.profile=stationary", "mission.duration=10 min",
                           "mission.heading=0 deg", "rotation.law=none"])
    err = ImuErrors.from_spec(ImuSpec.from_design(d), 11)
    x0, err2, seed, mode = initial_errors(d, err, seed=11)
    assert mode == "gyrocompass" and seed == 11
    assert err2.gyro_gm_initial is not None and err.gyro_gm_initial is None
    again, _, _, _ = initial_errors(d, err, seed=11)
    np.testing.assert_array_equal(x0, again)
    from insdesign.analyses.alignment import align
    al = align(d)
    a = earth_rate_cos = 7.292115e-5 * math.cos(d.mission.latitude)
    # the heading is mostly the east gyro bias over Omega cos L (20 arcmin for 0.05 deg/h)
    assert x0[8] == pytest.approx(err.gyro_bias[0] / a, abs=4 * math.sqrt(
        al.independent_covariance()[8, 8]) + 0.1 * abs(err.gyro_bias[0] / earth_rate_cos))
    r = simulate(d, err, seed=11, initial="alignment")
    np.testing.assert_allclose(r.attitude_error_n[0], x0[6:9], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r.position_error_n[0], x0[:3], atol=1e-6)
    assert r.info["initial_alignment"] == "gyrocompass" and r.info["alignment_seed"] == 11
    given = np.array([1.0, 2.0, 0.0, 0.01, 0.0, 0.0, 1e-4, 0.0, 1e-3])
    g = simulate(d, ImuErrors.none(), initial=given)
    np.testing.assert_allclose(g.attitude_error_n[0], given[6:9], rtol=1e-9)
    assert g.info["initial_alignment"] == "given-errors"
    # explicit errors start without initial error, the design's own from its alignment
    assert simulate(d, err).info["initial_alignment"] == "perfect"
    own = simulate(d, seed=11)
    assert own.info["initial_alignment"] == "gyrocompass"
    np.testing.assert_array_equal(own.info["initial_errors"], x0)
    with pytest.raises(ArgumentError, match="initial must be 9 finite initial errors"):
        simulate(d, ImuErrors.none(), initial=[1.0, 2.0])


def test_covariance_of_the_nominal_scenario_uses_the_magnitudes():
    base = ["mission.profile=stationary", "mission.duration=30 min",
            "alignment.mode=perfect"]
    neg = covariance_analysis(load_design(None, base + ["analysis.error_scenario=nominal",
                                                        "imu.accel.bias=-100 ug"]))
    pos = covariance_analysis(load_design(None, base + ["imu.accel.bias=100 ug"]))
    np.testing.assert_array_equal(neg.P_nav, pos.P_nav)
    assert build_trajectory(load_design(None, base)).stationary

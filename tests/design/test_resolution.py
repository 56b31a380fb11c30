"""Strict checks of rotation laws the analyses cannot resolve (insdesign.models.rotation.
check_resolution): every law's timing keys, the criterion against the covariance, the CLI."""

from __future__ import annotations

import io
from contextlib import redirect_stderr, redirect_stdout

import pytest

from insdesign.api import load_design
from insdesign.cli import main
from insdesign.core.errors import DesignError
from insdesign.models.rotation import MIN_SAMPLES, MIN_STEPS

UNLIMITED = "turntable.angle_range=unlimited"
FAST = ["turntable.max_rate=30000 deg/s", "turntable.max_torque=1e4 N*m", UNLIMITED,
        "analysis.allow_implausible=true"]      # a table fast enough for any law

# (overrides that make one interval too short at a 1 s step and 100 Hz, the key named,
#  the same law with the interval long enough)
CASES = {
    "sinusoidal period": (["rotation.period=3 s"], "rotation.period",
                          ["rotation.period=4 s"]),
    "sinusoidal outer period": (["rotation.outer_amplitude=30 deg",
                                 "rotation.outer_period=2 s"], "rotation.outer_period",
                                ["rotation.outer_amplitude=30 deg",
                                 "rotation.outer_period=8 s"]),
    "continuous rate": (["rotation.law=continuous", "rotation.rate=120 deg/s"],
                        "rotation.rate", ["rotation.law=continuous",
                                          "rotation.rate=90 deg/s"]),
    "reversing rate": (["rotation.law=reversing", "rotation.rate=100 deg/s",
                        "rotation.sweep=300 deg"], "rotation.rate",
                       ["rotation.law=reversing", "rotation.rate=75 deg/s",
                        "rotation.sweep=300 deg"]),
    "trapezoidal rate": (["rotation.law=trapezoidal-reversing", "rotation.rate=100 deg/s",
                          "rotation.sweep=300 deg", "rotation.acceleration=1000 deg/s^2"],
                         "rotation.rate",
                         ["rotation.law=trapezoidal-reversing", "rotation.rate=50 deg/s",
                          "rotation.sweep=300 deg", "rotation.acceleration=1000 deg/s^2"]),
    "lagged tau": (["rotation.law=lagged-reversing", "rotation.rate=6 deg/s",
                    "rotation.sweep=290 deg", "rotation.tau=2 s"], "rotation.tau",
                   ["rotation.law=lagged-reversing", "rotation.rate=6 deg/s",
                    "rotation.sweep=290 deg", "rotation.tau=4 s"]),
    "lagged reversal interval": (["rotation.law=lagged-reversing", "rotation.rate=6 deg/s",
                                  "rotation.sweep=290 deg", "rotation.reversal=timer",
                                  "rotation.reversal_interval=3 s"],
                                 "rotation.reversal_interval",
                                 ["rotation.law=lagged-reversing", "rotation.rate=6 deg/s",
                                  "rotation.sweep=290 deg", "rotation.reversal=timer",
                                  "rotation.reversal_interval=40 s"]),
    "indexing rotate time": (["rotation.law=indexing", "rotation.rotate_time=2 s"],
                             "rotation.rotate_time",
                             ["rotation.law=indexing", "rotation.rotate_time=4 s"]),
    "indexing dwell": (["rotation.law=indexing", "rotation.dwell=0.5 s"], "rotation.dwell",
                       ["rotation.law=indexing", "rotation.dwell=0 s"]),
    "indexing row rotate time": (["rotation.law=indexing", 'rotation.positions=[{axis="z", '
                                  'angle="180 deg", rotate_time="1 s"}, {axis="z", '
                                  'angle="-180 deg"}]'],
                                 "rotation.positions[0].rotate_time",
                                 ["rotation.law=indexing", 'rotation.positions=[{axis="z", '
                                  'angle="180 deg", rotate_time="5 s"}, {axis="z", '
                                  'angle="-180 deg"}]']),
    "indexing row dwell": (["rotation.law=indexing", 'rotation.positions=[{axis="z", '
                            'angle="180 deg"}, {axis="z", angle="-180 deg", '
                            'dwell="0.2 s"}]'], "rotation.positions[1].dwell",
                           ["rotation.law=indexing", 'rotation.positions=[{axis="z", '
                            'angle="180 deg"}, {axis="z", angle="-180 deg", '
                            'dwell="1 s"}]']),
    "published scheme at a coarse step": (["rotation.law=indexing",
                                           "rotation.scheme=psins-1axis-4",
                                           "analysis.covariance_step=10 s"],
                                          "rotation.scheme",
                                          ["rotation.law=indexing",
                                           "rotation.scheme=psins-1axis-4",
                                           "analysis.covariance_step=7.5 s"]),
    "tabulated period": (["rotation.law=tabulated", 'rotation.sample_times=["0 s", "1 s", '
                          '"2 s"]', 'rotation.sample_angles=["0 deg", "20 deg", "0 deg"]',
                          "rotation.period=2 s"], "rotation.period",
                         ["rotation.law=tabulated", 'rotation.sample_times=["0 s", "2 s", '
                          '"4 s"]', 'rotation.sample_angles=["0 deg", "20 deg", "0 deg"]',
                          "rotation.period=4 s"]),
    "tabulated samples": (["rotation.law=tabulated", 'rotation.sample_times=["0 s", "0.5 s",'
                           ' "20 s"]', 'rotation.sample_angles=["0 deg", "20 deg", "0 deg"]',
                           "rotation.period=40 s"], "rotation.sample_times",
                          ["rotation.law=tabulated", 'rotation.sample_times=["0 s", "1 s", '
                           '"20 s"]', 'rotation.sample_angles=["0 deg", "20 deg", "0 deg"]',
                           "rotation.period=40 s"]),
    "the IMU rate": (["rotation.period=4 s", "imu.rate=1.5 Hz"], "rotation.period",
                     ["rotation.period=4 s", "imu.rate=2 Hz"]),
}


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_every_law_key_too_fast_is_an_error_naming_it(case):
    """Each law's timing key below the criterion (MIN_STEPS covariance steps and
    MIN_SAMPLES IMU samples per period, turn, sweep or lag; one of each per non-zero
    dwell) is a DesignError naming the key, its value, the limit and what passes; at
    the limit (or with the fix it names) the design loads."""
    bad, key, good = CASES[case]
    with pytest.raises(DesignError) as exc:
        load_design(None, FAST + bad)
    assert exc.value.key == key, str(exc.value)
    msg = str(exc.value)
    assert "analysis.covariance_step" in msg and "imu.rate" in msg and "at least" in msg
    load_design(None, FAST + good)


def test_the_criterion_against_the_covariance():
    """At the limit (a 4 s sinusoid, 4 steps of 1 s) the covariance's final sigma agrees
    with a 0.05 s step to 3.1e-5 (measured; allowed 1e-4); just below it (3.9 s) the
    design is refused. The 2-step period that the check refuses errs by 5.3 % and a
    1-step one by a factor 650 (measured, MIN_STEPS docstring)."""
    from insdesign.analyses.covariance import covariance_analysis
    base = FAST + ["mission.profile=stationary", "mission.segments=[]",
                   "mission.duration=1 h", "alignment.mode=perfect"]
    assert (MIN_STEPS, MIN_SAMPLES) == (4, 8)
    coarse = covariance_analysis(load_design(None, base + ["rotation.period=4 s"]))
    fine = covariance_analysis(load_design(None, base + ["rotation.period=4 s",
                                                         "analysis.covariance_step=0.05 s"]))
    rel = coarse.final_horizontal_sigma / fine.final_horizontal_sigma - 1
    assert abs(rel) < 1e-4
    with pytest.raises(DesignError, match="at least 4 s"):
        load_design(None, base + ["rotation.period=3.9 s"])


def test_cli_check_and_covariance_refuse_a_nanosecond_period():
    """The case of the issue: a 1e-9 s period passed `check` with warnings and gave a CEP of
    1e16 m; now exit 2 with the key, the value and the limit."""
    for cmd in ("check", "covariance"):
        out, err = io.StringIO(), io.StringIO()
        with redirect_stdout(out), redirect_stderr(err):
            code = main([cmd, "--set", "rotation.period=1e-9 s", "-q"])
        assert code == 2
        text = " ".join(err.getvalue().split())
        assert "rotation.period" in text and "1e-09 s" in text and "4 s" in text
        assert out.getvalue() == ""

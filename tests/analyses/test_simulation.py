"""simulate(): linear against nonlinear on the default flight, the lagged law, outputs, CLI."""

import json
import subprocess
import sys

import numpy as np
import pytest

from insdesign.analyses.simulation import OUTPUT_NAMES, imu_truth, simulate
from insdesign.api import load_design
from insdesign.core.errors import ArgumentError
from insdesign.core.units import DEG_PER_H, UG
from insdesign.models import error_model as em
from insdesign.models.imu.errors import ImuErrors
from insdesign.models.rotation import law_from_design

B = 0.01 * DEG_PER_H


CASES = {
    "gyro-x": dict(gyro_bias_s=(B, 0, 0)),
    "gyro-y": dict(gyro_bias_s=(0, B, 0)),
    "gyro-z": dict(gyro_bias_s=(0, 0, B)),
    "accel-x": dict(accel_bias_s=(100 * UG, 0, 0)),
    "accel-z": dict(accel_bias_s=(0, 0, 100 * UG)),
    "combined": dict(gyro_bias_s=(B, -2 * B, 0.5 * B), accel_bias_s=(50 * UG, -80 * UG, 30 * UG)),
}
#: The largest difference, nonlinear against linear, of each case's position, velocity and
#: attitude error, as a fraction of the linear model's peak: measured (3-h default flight,
#: 100 Hz) gyro-x 1.10e-3 2.70e-3 1.78e-3, gyro-y 0.97e-3 2.14e-3 0.99e-3, gyro-z 1.68e-3
#: 14.5e-3 0.78e-3, accel-x 1.99e-3 1.37e-3 1.92e-3, accel-z 1.52e-3 0.34e-3 1.37e-3,
#: combined 1.59e-3 9.33e-3 0.78e-3. Held at 3 times these.
LINEAR_TOLERANCE = {"gyro-x": (3.3e-3, 8.1e-3, 5.4e-3), "gyro-y": (2.9e-3, 6.5e-3, 3.0e-3),
                    "gyro-z": (5.1e-3, 0.044, 2.4e-3), "accel-x": (6.0e-3, 4.1e-3, 5.8e-3),
                    "accel-z": (4.6e-3, 1.1e-3, 4.2e-3), "combined": (4.8e-3, 0.028, 2.4e-3)}


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_linear_vs_nonlinear_default_flight_with_rotation(case):
    """Default 3-h flight, sinusoidal law, 100 Hz: the linear model (5)-(7) within 3 times
    the measured difference (:data:`LINEAR_TOLERANCE`: 0.03-1.5 % of the error scale) for
    position, velocity and attitude."""
    d = load_design()
    kw = CASES[case]
    r = simulate(d, errors=ImuErrors.constant(**kw))
    traj, _ = imu_truth(d)
    lin = em.constant_error_response(r.t, law_from_design(d), lat=d.mission.latitude,
                                     alt=d.mission.altitude, trajectory=traj, **kw)
    for nl, li, tol in zip((r.position_error_n, r.velocity_error_n, r.attitude_error_n),
                           (lin.position_error_n, lin.velocity_error_n, lin.attitude_error_n),
                           LINEAR_TOLERANCE[case]):
        scale = np.abs(li).max()
        assert scale > 0
        assert np.abs(nl - li).max() < tol * scale


def test_lagged_reversing_law_leaves_the_papers_residual():
    """The real uniform law (6 deg/s, tau 10 s, reversal at 0/360 deg) leaves about 22% of a
    horizontal gyro bias uncompensated (paper, eq. 12 discussion): nonlinear simulation
    against the no-rotation run and against the law's mean cos (insdesign.analyses.modulation)."""
    base = ['mission.profile="stationary"', 'mission.heading="0 deg"', 'mission.altitude="0 m"',
            'turntable.angle_range="unlimited"', 'imu.rate="50 Hz"', 'rotation.rate="6 deg/s"']
    d0 = load_design().with_overrides(base + ['rotation.law="none"'])
    d = load_design().with_overrides(base + ['rotation.law="lagged-reversing"'])
    law = law_from_design(d)
    err = ImuErrors.constant(gyro_bias_s=(0, B, 0))
    r0, r = simulate(d0, errors=err), simulate(d, errors=err)
    ratio = r.final_horizontal_error / r0.final_horizontal_error
    # the paper's figure, "22 %", to its two digits (measured 0.22451)
    assert ratio == pytest.approx(0.22, abs=0.005)
    from insdesign.analyses import modulation
    frac = modulation.analyze(law).horizontal_residual_fraction      # the product's, 0.22427
    assert ratio == pytest.approx(frac, rel=4e-3)                    # measured 1.08e-3
    # and the growth goes on: the error at the end is far above mid-run (measured 1.99 x)
    mid = r.horizontal_error[len(r.t) // 2]
    assert r.final_horizontal_error > 1.5 * mid
    lin = em.constant_error_response(r.t, law, lat=d.mission.latitude, alt=0.0,
                                     gyro_bias_s=(0, B, 0))
    scale = np.abs(lin.position_error_n[:, :2]).max()
    # measured 7.2e-5 of the linear model's peak
    assert np.abs(r.position_error_n - lin.position_error_n)[:, :2].max() < 3e-4 * scale


@pytest.fixture(scope="module")
def short():
    seg = ('mission.segments=[{kind="straight", duration="5 min"}, '
           '{kind="turn", duration="60 s", heading_change="90 deg"}]')
    return load_design().with_overrides(['mission.duration="20 min"', 'imu.rate="20 Hz"', seg])


def test_spec_errors_are_seeded(short):
    a = simulate(short, errors="spec")
    b = simulate(short, errors="spec")
    c = simulate(short, errors="spec", seed=5)
    assert a.seed == short.analysis.seed and c.seed == 5
    assert np.array_equal(a.position_error_n, b.position_error_n)
    assert not np.allclose(a.position_error_n, c.position_error_n)
    assert a.final_horizontal_error > 0.1


def test_result_outputs(short):
    r = simulate(short, errors=ImuErrors.constant(gyro_bias_s=(B, 0, 0)))
    assert r.t[0] == 0 and np.allclose(np.diff(r.t), short.analysis.output_step)
    assert r.position_error_n.shape == (len(r.t), 3)
    resp = r.to_timeresponse()
    assert list(resp.output_labels) == list(OUTPUT_NAMES)
    assert np.array_equal(resp.outputs[1], r.position_error_n[:, 1])
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pandas"):
            r.to_pandas()
    else:
        df = r.to_pandas()
        assert list(df.columns) == list(OUTPUT_NAMES)
    s = r.summary()
    assert s["final_horizontal_error"] == r.final_horizontal_error
    assert set(s["units"]) >= {"final_horizontal_error", "max_horizontal_error"}


def test_angle_sensor_error_only_corrupts_the_body_attitude(short):
    e = ImuErrors(angle_bias=[1e-4, 0])
    r = simulate(short, errors=e)
    assert r.max_horizontal_error < 5e-3                  # unaffected: measured 1.4e-3 m
    assert np.abs(r.heading_error).max() == pytest.approx(1e-4, rel=5e-7)  # measured 1.2e-7
    assert np.abs(r.attitude_error_n).max() < 1e-9        # measured 2.6e-10 rad


def test_bad_errors_argument(short):
    with pytest.raises(ArgumentError, match="errors must be"):
        simulate(short, errors="random")


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "insdesign", "simulate", *args],
                          capture_output=True, text=True, timeout=300)


def test_cli_json():
    p = _cli("--json", "-q", "--set", 'mission.duration="15 min"', "--set", 'imu.rate="20 Hz"',
             "--set", "mission.segments=[]")
    assert p.returncode == 0, p.stderr
    data = json.loads(p.stdout)
    for k in ("final_horizontal_error", "max_horizontal_error", "final_velocity_error_n",
              "final_attitude_error_n", "seed", "units"):
        assert k in data
    assert data["units"]["final_horizontal_error"] == "m"
    assert data["seed"] == load_design().analysis.seed
    assert data["max_horizontal_error"] >= data["final_horizontal_error"] > 0
    p = _cli("-q", "--set", 'mission.duration="15 min"', "--set", 'imu.rate="20 Hz"',
             "--set", "mission.segments=[]")
    assert p.returncode == 0 and "final horizontal error" in p.stdout and " m " in p.stdout


def test_cli_bad_manoeuvre():
    seg = '[{kind="speed", duration="60 s", speed_change="-500 m/s"}]'
    p = _cli("--set", f"mission.segments={seg}")
    assert p.returncode == 2
    assert "mission.segments[0]" in p.stderr and "Traceback" not in p.stderr


@pytest.mark.parametrize("case", ["spec-lever-dual", "none-20Hz", "gauss-markov-fast"])
def test_results_do_not_depend_on_the_chunk_size(case, monkeypatch):
    """The streaming engines (truth, synthesis, errors, mechanisation in chunks) give bit
    for bit the same run with chunks of 997 steps and 5-row draws as in one chunk: the
    random draws (white noise, Gauss-Markov), the lever-arm term across chunk ends and
    the vertical channel's references included."""
    import insdesign.analyses.simulation as sm
    import insdesign.models.imu.errors as imu
    seg = ('mission.segments=[{kind="straight", duration="2 min"}, '
           '{kind="turn", duration="60 s", heading_change="90 deg"}]')
    over = {"spec-lever-dual": ['imu.lever_arm=["0.1 m", "-0.2 m", "0.05 m"]',
                                'rotation.law="indexing"', 'rotation.scheme="16-position"',
                                'turntable.angle_range="unlimited"'],
            "none-20Hz": ['analysis.vertical_channel="none"', 'imu.rate="20 Hz"'],
            "gauss-markov-fast": ['imu.gyro.bias_correlation_time="30 s"',
                                  'imu.accel.bias_correlation_time="2 s"']}[case]
    d = load_design().with_overrides(['mission.duration="5 min"', 'imu.rate="50 Hz"', seg]
                                     + over)
    monkeypatch.setattr(sm, "CHUNK_STEPS", 1 << 30)
    whole = simulate(d)
    monkeypatch.setattr(sm, "CHUNK_STEPS", 997)
    monkeypatch.setattr(imu, "DRAW_ROWS", 5)
    chunked = simulate(d)
    assert whole.info["steps"] > 5 * 997
    for name in ("t", "position_error_n", "velocity_error_n", "attitude_error_n",
                 "body_attitude_error_n", "heading_error", "lat", "lon", "alt"):
        np.testing.assert_array_equal(getattr(chunked, name), getattr(whole, name),
                                      err_msg=name)
    assert whole.final_horizontal_error > 0


def test_amplitude_sweep_follows_bessel_j0():
    """The paper's Figs. 1-2: with a constant horizontal gyro bias the error with rotation,
    relative to the error without, is J0(phi_m) (eq. 13), zero at 137.79 deg."""
    from scipy.special import j0

    from insdesign.analyses.sweeps import amplitude_sweep
    d = load_design().with_overrides(['mission.profile="stationary"', 'mission.heading="0 deg"',
                                      'imu.rate="20 Hz"'])
    amps = np.radians([0, 30, 60, 90, 120, 137.79, 160, 180])
    sw = amplitude_sweep(d, amps, period=120.0,
                         errors=ImuErrors.constant(gyro_bias_s=(B, 0, 0)))
    assert sw.reference.final_horizontal_error > 2500
    assert np.abs(sw.ratio - j0(amps)).max() < 1e-3           # measured 2.1e-4
    assert abs(sw.ratio[5]) < 8e-4                            # measured 1.6e-4
    assert sw.final_horizontal_error[5] < 3e-3 * sw.reference.final_horizontal_error  # 6.8e-4
    with pytest.raises(ValueError, match="amplitudes"):
        amplitude_sweep(d, [-1.0])


def test_last_output_is_the_mission_end():
    d = load_design().with_overrides(['analysis.output_step="7 s"', 'imu.rate="20 Hz"',
                                      'mission.duration="100 s"', "mission.segments=[]"])
    r = simulate(d, errors=ImuErrors.constant(gyro_bias_s=(B, 0, 0)))
    assert r.t[-1] == pytest.approx(100.0) and r.t[-2] == pytest.approx(98.0)
    assert np.allclose(np.diff(r.t[:-1]), 7.0)

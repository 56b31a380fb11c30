"""Long missions: the covariance and discretisation engines in bounded memory (issue 12).

The streaming simulation's chunk independence is tested in ``test_simulation.py``; the
ship profile in ``test_ship.py``.
"""

import math

import numpy as np
import pytest

from insdesign.analyses.covariance import covariance_analysis, propagate_covariance
from insdesign.api import load_design
from insdesign.core.errors import ArgumentError, DesignError
from insdesign.design import MAX_DURATION
from insdesign.models import error_model as em
from insdesign.models.imu.errors import ImuErrors, gauss_markov
from insdesign.models.imu.spec import ImuSpec
from insdesign.models.rotation import RotationLaw, Sinusoidal, law_from_design
from insdesign.models.trajectory import stationary_trajectory

STATIONARY = ['mission.profile="stationary"']


@pytest.fixture(scope="module")
def stationary_disc():
    d = load_design(None, STATIONARY)
    spec = ImuSpec.from_design(d)
    layout = em.ErrorStateLayout.from_spec(spec)
    law = law_from_design(d)
    traj = stationary_trajectory(d.mission.latitude, d.mission.altitude)
    return d, spec, layout, law, traj


def test_recorded_covariance_is_the_full_one_at_those_steps(stationary_disc):
    """propagate_covariance(record=...) keeps P_nav only at the given grid points, and
    those are bit for bit the full propagation's (9 states and the 7-state embedding)."""
    d, spec, _, law, traj = stationary_disc
    t = np.arange(0.0, 1801.0)
    for vertical in ("baro-damped", "none"):
        layout = em.ErrorStateLayout.from_spec(spec, vertical=vertical)
        disc = em.discretize(t, law, traj, layout=layout, noise=em.noise_densities(spec))
        nn = layout.n_nav
        full, sz, st = propagate_covariance(disc, np.zeros((nn, nn)),
                                            layout.initial_sigma(spec), return_state=True)
        rec = np.array([0, 7, 600, 1799, 1800])
        part, sz2, st2 = propagate_covariance(disc, np.zeros((nn, nn)),
                                              layout.initial_sigma(spec), return_state=True,
                                              record=rec)
        assert part.shape == (5, nn, nn)
        np.testing.assert_array_equal(part, full[rec])
        np.testing.assert_array_equal(sz, sz2)
        np.testing.assert_array_equal(st[0], full[-1])       # the final state chains
        np.testing.assert_array_equal(st2[0], full[-1])
        np.testing.assert_array_equal(st[1], st2[1])
    with pytest.raises(ArgumentError, match="record must be increasing"):
        propagate_covariance(disc, np.zeros((nn, nn)), layout.initial_sigma(spec),
                             record=[5, 3])


def test_periodic_windows_reuse_one_period(stationary_disc):
    """A stationary IMU with a periodic law is discretised once, for one period (120 steps
    of 1 s), and every window of a long grid reuses those step matrices with its phase:
    the same as discretising each window on its own."""
    _, spec, layout, law, traj = stationary_disc
    t = np.arange(0.0, 10001.0)
    noise = em.noise_densities(spec)
    wins = list(em.discretize_windows(t, law, traj, window=1000, layout=layout,
                                      noise=noise, attitude=False))
    assert [(a, b) for a, b, _ in wins][:2] == [(0, 1000), (1000, 2000)]
    assert wins[-1][1] == 10000
    for a, b, disc in wins:
        assert disc.periodic_steps == 120
        np.testing.assert_array_equal(disc.t, t[a:b + 1])
        assert disc.index[0] == a % 120
    a, b, reused = wins[7]
    own = em.discretize(t[a:b + 1], law, traj, layout=layout, noise=noise, attitude=False)
    for name in ("A", "Bz", "Gam", "Qnn", "d"):
        x, y = getattr(reused, name), getattr(own, name)
        assert x.shape[0] == y.shape[0]
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-12 * np.abs(y).max())
    np.testing.assert_array_equal(reused.index, own.index)


def test_a_day_long_stationary_mission_is_compacted_to_one_period(stationary_disc):
    """The check that the law repeats allows for the rounding of its phase at large t
    (eps 2 pi t / T): a 24-h grid is compacted to one period, as a 3-h one (it used not
    to be, and the 72-h covariance kept 2 GB of step matrices)."""
    _, spec, layout, law, traj = stationary_disc
    disc = em.discretize(np.arange(0.0, 86401.0), law, traj, layout=layout, attitude=False)
    assert disc.periodic_steps == 120


class _NotPeriodic(RotationLaw):
    """Declares a 120-s period but drifts by 1e-6 rad per period (a wrong declaration)."""

    name = "test-not-periodic"
    axes = ("z",)
    period = 120.0

    def _evaluate(self, t):
        w = 2 * math.pi / self.period
        return (np.array([2.4 * np.sin(w * t) + 1e-6 * t / 120.0]),
                np.array([2.4 * w * np.cos(w * t) + 1e-6 / 120.0]),
                np.array([-2.4 * w * w * np.sin(w * t)]))


def test_a_law_that_does_not_repeat_is_not_compacted(stationary_disc):
    _, spec, layout, _, traj = stationary_disc
    law = _NotPeriodic()
    disc = em.discretize(np.arange(0.0, 3601.0), law, traj, layout=layout, attitude=False)
    assert disc.periodic_steps == 3600


def test_windowed_stationary_covariance_equals_one_window(monkeypatch):
    """Windows of 700 steps (reusing the period's matrices) give the covariance of one
    window of the whole mission, to rounding (the sensor sigma chains through a sqrt)."""
    import insdesign.analyses.mission as mission
    d = load_design(None, STATIONARY)
    monkeypatch.setattr(mission, "WINDOW_STEPS", 700)
    a = covariance_analysis(d, duration=7200.0)
    monkeypatch.setattr(mission, "WINDOW_STEPS", 10 ** 7)
    b = covariance_analysis(d, duration=7200.0)
    np.testing.assert_allclose(a.P_nav, b.P_nav, rtol=1e-12, atol=0)
    np.testing.assert_allclose(a.cep, b.cep, rtol=1e-12)


def test_missions_up_to_30_days_are_accepted():
    d = load_design(None, STATIONARY + ['mission.duration="30 d"'])
    assert d.mission.duration == MAX_DURATION == 30 * 86400.0
    with pytest.raises(DesignError, match="mission.duration") as exc:
        load_design(None, STATIONARY + ['mission.duration="721 h"'])
    assert "at most" in str(exc.value)


def test_kilohertz_rates_are_accepted():
    assert load_design(None, ['imu.rate="1 kHz"']).imu.rate == 1000.0
    assert load_design(None, ['imu.rate="2.5 kHz"']).imu.rate == 2500.0


def test_error_stream_in_chunks_equals_apply():
    """ErrorStream fed in uneven chunks gives the measurements of ImuErrors.apply on the
    whole record: the white-noise and Gauss-Markov draws continue across chunks."""
    import insdesign.models.imu.errors as imu
    rng = np.random.default_rng(5)
    n = 4000
    x, y = rng.standard_normal((n, 3)) * 1e-4, rng.standard_normal((n, 3)) * 1e-2
    e = ImuErrors(gyro_bias=[1e-6, 0, 2e-6], gyro_noise=[1e-4, 2e-4, 3e-4],
                  accel_noise=[1e-3, 0, 1e-3], gyro_gm_sigma=[1e-6, 2e-6, 0],
                  gyro_gm_tau=[3.0, 50.0, 10.0], accel_gm_sigma=[0, 1e-3, 0],
                  accel_scale_factor=[1e-4, 0, 0], seed=11)
    whole = e.apply(x, y, 0.01)
    old = imu.DRAW_ROWS
    try:
        imu.DRAW_ROWS = 7
        s = e.stream(n, 0.01)
        parts = [s.apply(x[a:b], y[a:b]) for a, b in ((0, 1), (1, 555), (555, 556),
                                                     (556, 3999), (3999, 4000))]
    finally:
        imu.DRAW_ROWS = old
    np.testing.assert_array_equal(np.vstack([p[0] for p in parts]), whole[0])
    np.testing.assert_array_equal(np.vstack([p[1] for p in parts]), whole[1])
    with pytest.raises(ArgumentError, match="made for 4000 steps"):
        s.apply(x[:1], y[:1])


def test_gauss_markov_stream_gives_the_helper_samples():
    """The two-pass Gauss-Markov stream gives gauss_markov's samples (driving normals
    first, then the stationary start), row range by row range."""
    import insdesign.models.imu.errors as imu
    from insdesign.models.imu.errors import _GaussMarkovStream
    ref = gauss_markov(1000, 0.5, [1.0, 2.0, 0.5], [5.0, 50.0, 1.0],
                       np.random.default_rng([3, 20]))
    old = imu.DRAW_ROWS
    try:
        imu.DRAW_ROWS = 13
        s = _GaussMarkovStream(1000, 0.5, [1.0, 2.0, 0.5], [5.0, 50.0, 1.0], [3, 20])
        got = [s.rows(a, b) for a, b in ((0, 0), (0, 10), (10, 10), (11, 500),
                                         (500, 999))]
    finally:
        imu.DRAW_ROWS = old
    np.testing.assert_array_equal(got[0], ref[:1])
    np.testing.assert_array_equal(got[1], ref[:11])
    np.testing.assert_array_equal(got[3], ref[11:501])
    np.testing.assert_array_equal(got[4], ref[500:])
    with pytest.raises(ArgumentError, match="beyond the grid"):
        s.rows(999, 1000)


def test_sinusoid_over_a_month_is_still_one_period():
    """The phase-rounding allowance is not a blanket: at 30 days a sinusoid still repeats
    to 1e-12 per period of elapsed time, a drift of 1e-6 rad per period does not."""
    from insdesign.models.error_model.engine import _law_repeats
    t = np.arange(0.0, 30 * 86400.0 + 1.0, 60.0)[-200:]     # the month's last 200 min
    assert _law_repeats(Sinusoidal(2.405, 120.0), t, 60.0, 4, 2)
    assert not _law_repeats(_NotPeriodic(), t, 60.0, 4, 2)


def test_beyond_the_old_step_cap_an_error_free_imu_still_closes():
    """3 h at 1 kHz is 10.8 M IMU steps, beyond the 10 M that were refused before
    streaming; an error-free IMU closes (stationary: the error is the mechanisation's
    truncation alone)."""
    from insdesign.analyses.simulation import simulate
    d = load_design(None, STATIONARY + ['imu.rate="1 kHz"', 'mission.duration="3 h"'])
    r = simulate(d, errors="none")
    assert r.info["steps"] == 10_800_000
    assert r.final_horizontal_error < 0.01


def test_a_long_covariance_coarsens_its_default_output_step(monkeypatch):
    """Without an ``analysis.output_step`` in the design, a covariance of more than
    MAX_DEFAULT_OUTPUTS outputs gets the coarser step duration / MAX_DEFAULT_OUTPUTS; the
    values at the kept instants are those of the fine run, and a step the design sets is
    kept as it is."""
    import insdesign.analyses.mission as mission
    over = ["mission.profile=stationary", 'mission.duration="2 h"']
    fine = covariance_analysis(load_design(None, over))
    assert fine.settings["output_step_s"] == 10.0 and fine.t.size == 721
    monkeypatch.setattr(mission, "MAX_DEFAULT_OUTPUTS", 100)
    coarse = covariance_analysis(load_design(None, over))
    assert coarse.settings["output_step_s"] == 72.0          # ceil(7200 s / 100)
    assert coarse.t.size == 101 and coarse.t[-1] == 7200.0
    common, i, j = np.intersect1d(coarse.t, fine.t, return_indices=True)
    assert common.size == 21                                 # every 360 s
    np.testing.assert_allclose(coarse.P_nav[i], fine.P_nav[j], rtol=1e-12, atol=0)
    kept = covariance_analysis(load_design(None, over + ['analysis.output_step="10 s"']))
    assert kept.settings["output_step_s"] == 10.0 and kept.t.size == 721

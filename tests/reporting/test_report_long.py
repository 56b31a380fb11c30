"""The report of a long mission: bounded work that the report states, and its
independent analyses on a dask cluster (issue 12)."""

import numpy as np
import pytest

from insdesign.api import load_design
from insdesign.presentation.report_command import effort_sentences
from insdesign.reporting import background, providers
from insdesign.reporting import effort as eff_mod
from insdesign.reporting.context import ReportContext
from insdesign.reporting.effort import report_effort
from insdesign.reporting.sections.mission import mission_section

SHORT = ["mission.profile=stationary", 'mission.duration="10 min"', 'imu.rate="20 Hz"',
         "analysis.monte_carlo_runs=4"]


def test_the_default_design_is_computed_as_the_command_line_computes_it():
    e = report_effort(load_design())
    assert e.reduced == ()
    assert (e.simulation_rate, e.objective_step, e.output_step) == (100.0, 1.0, 10.0)
    assert effort_sentences(e, "mission") == [] == effort_sentences(e, "optimisation")


def test_the_ship_report_bounds_its_simulation_objective_and_monte_carlo():
    """72 h at 100 Hz is 25.9 M IMU steps: the report simulates at 33.3 Hz (8.64 M steps,
    as 24 h at 100 Hz), optimises on a 3-s objective step (86,400 steps, the optimiser's
    effort, the same as insdesign optimize's) over periods of 90 s and more, and flies its 50 Monte Carlo runs at 16.7 Hz (216 M steps in all, as
    200 runs of the default 3-h flight); and it says so, with the numbers."""
    e = report_effort(load_design("ship"))
    assert e.reduced == ("simulation_rate", "objective_step", "monte_carlo_rate")
    assert e.simulation_rate * 72 * 3600 == pytest.approx(eff_mod.SIMULATION_STEPS)
    assert e.objective_step == pytest.approx(3.0) and e.min_period == pytest.approx(90.0)
    assert 50 * 72 * 3600 * e.monte_carlo_rate == pytest.approx(eff_mod.MONTE_CARLO_STEPS)
    assert e.output_step == 60.0
    mission = " ".join(effort_sentences(e, "mission"))
    assert "33.33 Hz" in mission and "100 Hz" in mission and "16.67 Hz" in mission
    opt = " ".join(effort_sentences(e, "optimisation"))
    assert "3 s step" in opt and "90 s" in opt


def test_the_monte_carlo_rate_has_a_floor_and_keeps_its_runs():
    # 5 days: simulated at 20 Hz; 100 runs at 5 Hz would fit, but not below the floor
    d = load_design(None, ["mission.profile=stationary", 'mission.duration="5 d"',
                           "analysis.monte_carlo_runs=100"])
    e = report_effort(d)
    assert e.simulation_rate == pytest.approx(20.0)
    assert e.monte_carlo_rate == eff_mod.MONTE_CARLO_MIN_RATE
    assert "monte_carlo_rate" in e.reduced
    small = report_effort(load_design(None, ["analysis.monte_carlo_runs=10"]))
    assert small.monte_carlo_rate == small.simulation_rate == 100.0
    assert "monte_carlo_rate" not in small.reduced


def test_a_month_keeps_at_most_its_output_samples():
    d = load_design(None, ["mission.profile=stationary", 'mission.duration="30 d"'])
    e = report_effort(d)
    assert "output_step" in e.reduced
    assert 30 * 86400 / e.output_step <= eff_mod.OUTPUT_SAMPLES
    assert e.output_step % d.analysis.covariance_step == 0       # on the covariance grid
    assert "130 s" in " ".join(effort_sentences(e, "mission"))


def test_the_report_runs_the_simulation_at_its_bounded_rate(monkeypatch):
    """With the bound at 6000 steps, a 10-min mission at 20 Hz (12,000 steps) is
    simulated at 10 Hz, its outputs every 30 s instead of 10 s; the mission section
    says so; the Monte Carlo and the covariance keep the same output times."""
    monkeypatch.setattr(eff_mod, "SIMULATION_STEPS", 6000)
    monkeypatch.setattr(eff_mod, "OUTPUT_SAMPLES", 20)
    d = load_design(None, SHORT)
    ctx = ReportContext(d)
    providers.register_all(ctx)
    sim = ctx.get("simulation")
    assert sim["info"]["imu_rate"] == 10.0 and sim["info"]["steps"] == 6000
    np.testing.assert_allclose(np.diff(sim["t"]), 30.0)
    cov, mc = ctx.get("covariance"), ctx.get("montecarlo")
    np.testing.assert_allclose(cov["t"], sim["t"])
    np.testing.assert_allclose(mc["t"], sim["t"])
    s = mission_section(d, ctx)
    text = " ".join(b.text for b in s.blocks if hasattr(b, "text"))
    assert "10 Hz instead of the design's 20 Hz" in text
    assert "every 30 s instead of every 10 s" in text
    assert s.numbers["effort"]["simulation_rate"] == 10.0


def test_the_report_sends_its_independent_analyses_to_a_dask_cluster(monkeypatch):
    """analysis.scheduler (the CLI's --scheduler): the covariance, the simulation, the
    Monte Carlo and the comparison's covariances are jobs on the cluster, with the same
    numbers as computed in this process."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        d = load_design(None, SHORT).with_execution(scheduler=cluster.scheduler_address)
        ctx = ReportContext(d)
        providers.register_all(ctx)
        try:
            background.start(ctx)
            assert {"covariance", "simulation", "montecarlo"} <= set(ctx.background)
            remote = {n: ctx.get(n) for n in ("covariance", "simulation", "montecarlo")}
            rows = [k for k in ctx.background if k.startswith("comparison:")]
            assert len(rows) == 6       # five laws and this design's own
            comp = ctx.get("comparison")
        finally:
            background.stop(ctx)
    assert all(ctx.where[n] == "worker process" for n in remote)
    local = ReportContext(load_design(None, SHORT))
    providers.register_all(local)
    np.testing.assert_array_equal(remote["covariance"]["horizontal_sigma"],
                                  local.get("covariance")["horizontal_sigma"])
    for name in ("simulation", "montecarlo"):
        np.testing.assert_array_equal(remote[name]["north"], local.get(name)["north"])
    none = next(r for r in comp if r["name"] == "none")
    assert none["final_horizontal_sigma"] > 0


def test_a_part_that_runs_out_of_memory_is_said_and_the_rest_goes_on():
    """A long mission's simulation that runs out of memory: the mission section says it
    could not be computed and why, and shows the covariance and the Monte Carlo."""
    d = load_design(None, SHORT)
    ctx = ReportContext(d)
    providers.register_all(ctx)

    def out_of_memory(c):
        raise MemoryError("cannot allocate 2.9 GB")
    ctx.register("simulation", out_of_memory)
    s = mission_section(d, ctx)
    assert "final_horizontal_sigma" in s.numbers and "monte_carlo_runs" in s.numbers
    assert "final_horizontal_error" not in s.numbers
    said = " ".join(str(r) for r in s.not_computed)
    assert "could not be computed" in said and "MemoryError" in said
    assert "simulation" in ctx.failures

"""How much a report computes for a long mission: bounded work, stated in the report.

A report runs every analysis of a design; for a mission of days some of them would grow
with the mission (the nonlinear simulation with its IMU steps, the optimiser with its
objective steps). :func:`report_effort` bounds them, and the report says what it did
(:func:`insdesign.presentation.report_command.effort_sentences`):

* the nonlinear simulation runs at most :data:`SIMULATION_STEPS` IMU steps: a longer
  mission is simulated at a lower IMU rate (the same sensor errors, drawn at that rate);
* the optimiser runs exactly as ``insdesign optimize`` runs it, at the effort of
  :func:`insdesign.optimization.search_effort` (its objective has at most
  :data:`OBJECTIVE_STEPS` steps: a longer mission gets a coarser step, and the optimiser
  then searches periods of at least :data:`STEPS_PER_PERIOD` such steps), so the report
  and the command line give the same optimum;
* each time history keeps at most :data:`OUTPUT_SAMPLES` samples: a longer one is shown
  at a longer output step;
* the nonlinear Monte Carlo flies at most :data:`MONTE_CARLO_STEPS` IMU steps over all
  its runs (200 runs of the default 3-h flight at 100 Hz): a longer ensemble runs at a
  lower IMU rate, never below :data:`MONTE_CARLO_MIN_RATE`; the number of runs, which
  sets the statistics' confidence, is kept.

The covariance analysis, which sets the requirements' verdicts, always runs at the
design's ``analysis.covariance_step``. A design whose mission fits within these bounds
(the default 3-h flight does) is computed exactly as the command line computes it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from insdesign.optimization.study import OBJECTIVE_STEPS, STEPS_PER_PERIOD, search_effort

__all__ = ["SIMULATION_STEPS", "OBJECTIVE_STEPS", "OUTPUT_SAMPLES", "STEPS_PER_PERIOD",
           "MONTE_CARLO_STEPS", "MONTE_CARLO_MIN_RATE", "ReportEffort", "report_effort"]

#: Most IMU steps of the report's nonlinear simulation (24 h at 100 Hz).
SIMULATION_STEPS = 8_640_000

#: Most samples of a time history in the report.
OUTPUT_SAMPLES = 20_000
#: Most IMU steps of the report's nonlinear Monte Carlo, over all its runs.
MONTE_CARLO_STEPS = 216_000_000
#: The lowest IMU rate the report's nonlinear Monte Carlo runs at [Hz].
MONTE_CARLO_MIN_RATE = 10.0


@dataclass(frozen=True)
class ReportEffort:
    """What the report computes (numbers; the sentences are made by the presentation).

    Attributes
    ----------
    imu_rate : float
        The design's IMU rate [Hz].
    simulation_rate : float
        The rate the report's nonlinear simulation runs at [Hz].
    objective_step : float
        The optimiser's objective step [s] (the design's covariance step, or coarser).
    min_period : float or None
        The shortest period the optimiser searches [s], when the objective is coarser
        than the design's step; else None (the family's own bound).
    output_step : float
        The output step of the time histories [s].
    monte_carlo_rate : float
        The IMU rate of the report's nonlinear Monte Carlo runs [Hz].
    reduced : tuple of str
        Which of ``"simulation_rate"``, ``"objective_step"``, ``"output_step"``,
        ``"monte_carlo_rate"`` differ from the design's.
    """

    imu_rate: float
    simulation_rate: float
    covariance_step: float
    objective_step: float
    min_period: float | None
    design_output_step: float
    output_step: float
    monte_carlo_rate: float = 0.0
    reduced: tuple = field(default_factory=tuple)

    def to_dict(self) -> dict:
        return {"imu_rate": self.imu_rate, "simulation_rate": self.simulation_rate,
                "covariance_step": self.covariance_step,
                "objective_step": self.objective_step, "min_period": self.min_period,
                "design_output_step": self.design_output_step,
                "output_step": self.output_step,
                "monte_carlo_rate": self.monte_carlo_rate, "reduced": list(self.reduced),
                "units": {"imu_rate": "Hz", "simulation_rate": "Hz",
                          "covariance_step": "s", "objective_step": "s",
                          "min_period": "s", "design_output_step": "s",
                          "output_step": "s", "monte_carlo_rate": "Hz"}}


def report_effort(design) -> ReportEffort:
    """The bounded effort of a report of ``design`` (see the module docstring)."""
    T = float(design.mission.duration)
    rate = float(design.imu.rate)
    step = float(design.analysis.covariance_step)
    out = float(design.analysis.output_step)
    reduced = []
    sim_rate = rate
    if T * rate > SIMULATION_STEPS:
        sim_rate = SIMULATION_STEPS / T
        reduced.append("simulation_rate")
    eff = search_effort(design)             # the optimiser's, the CLI's as well
    obj_step, min_period = eff.step, eff.min_period
    if eff.reduced:
        reduced.append("objective_step")
    out_step = out
    if T / out > OUTPUT_SAMPLES:
        # a whole number of covariance steps, so that the outputs stay on its grid
        out_step = math.ceil(T / OUTPUT_SAMPLES / step) * step
        reduced.append("output_step")
    mc_rate = sim_rate
    runs = int(design.analysis.monte_carlo_runs)
    if runs * T * mc_rate > MONTE_CARLO_STEPS:
        mc_rate = min(sim_rate, max(MONTE_CARLO_MIN_RATE, MONTE_CARLO_STEPS / (runs * T)))
        if mc_rate < sim_rate:
            reduced.append("monte_carlo_rate")
    return ReportEffort(rate, sim_rate, step, obj_step, min_period, out, out_step, mc_rate,
                        tuple(reduced))

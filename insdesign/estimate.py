"""What a long command will do and roughly how long it takes, said before the work, and
a refusal of work beyond reason.

The nonlinear Monte Carlo dominates ``montecarlo`` and ``report``: each run integrates
the mission's IMU steps (``mission.duration * imu.rate``) and keeps its time series of
``duration / output_step + 1`` samples in the main process. The model is

* time = runs x steps per run x :data:`SECONDS_PER_STEP` / workers (+ :data:`REPORT_BASE`
  for the report's other analyses);
* memory = runs x samples x :data:`BYTES_PER_SAMPLE`.

:data:`SECONDS_PER_STEP` was measured on a 2-core machine (1.0 us per IMU step per
run, the default 3-h flight); a machine shared with other work takes up to about 3x
longer, so the time is an order of magnitude, and the progress bar's ETA (per completed
run) refines it. :func:`check` refuses work whose estimate exceeds :data:`MAX_SECONDS`
or half the memory this machine has available.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from .errors import DesignError

__all__ = ["SECONDS_PER_STEP", "BYTES_PER_SAMPLE", "MAX_SECONDS", "REPORT_BASE",
           "WorkEstimate", "montecarlo_estimate", "report_estimate", "check",
           "available_memory"]

#: Wall time of one IMU step of one nonlinear run in one process [s] (measured on 2 cores).
SECONDS_PER_STEP = 1.0e-6
#: Memory per run and output sample in the main process [bytes] (time, east and north as
#: float64, with the result's copies).
BYTES_PER_SAMPLE = 40
#: The longest estimated work accepted [s] (one day).
MAX_SECONDS = 24 * 3600.0
#: The report's analyses besides its nonlinear Monte Carlo [s] (about 40 s on 2 cores).
REPORT_BASE = 40.0


def available_memory() -> float:
    """``MemAvailable`` of ``/proc/meminfo`` [bytes]; ``inf`` where it is unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    return math.inf


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.3g} days"


def _bytes(n: float) -> str:
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n / 1e3:.3g} kB"


@dataclass(frozen=True)
class WorkEstimate:
    """The size and expected cost of a command's work.

    Attributes
    ----------
    command : str
    runs : int
        Nonlinear Monte Carlo runs.
    steps_per_run : int
        IMU steps of each run.
    samples_per_run : int
        Output samples of each run.
    workers : int
        Processes the runs share.
    seconds : float
        Expected wall time [s].
    memory : float
        Memory of the runs' results in the main process [bytes].
    """

    command: str
    runs: int
    steps_per_run: int
    samples_per_run: int
    workers: int
    seconds: float
    memory: float

    def sentence(self) -> str:
        """E.g. ``'montecarlo: 40 runs x 1.08 M IMU steps on 2 workers: about 22 s,
        1.73 MB of results'``."""
        what = (f"{self.runs} nonlinear runs x {self.steps_per_run / 1e6:.3g} M IMU steps "
                f"on {self.workers} worker{'s' if self.workers != 1 else ''}")
        if self.command == "report":
            what = f"every analysis, with {what}"
        return (f"{self.command}: {what}: about {_duration(self.seconds)} "
                f"(an order of magnitude), {_bytes(self.memory)} of results")

    def as_dict(self) -> dict:
        return {"runs": self.runs, "steps_per_run": self.steps_per_run,
                "samples_per_run": self.samples_per_run, "workers": self.workers,
                "seconds": self.seconds, "memory": self.memory,
                "seconds_per_step": SECONDS_PER_STEP}

    #: units of :meth:`as_dict` (for a JSON envelope)
    UNITS = {"seconds": "s", "memory": "1 (bytes)", "seconds_per_step": "s",
             "steps_per_run": "1", "samples_per_run": "1", "runs": "1", "workers": "1"}


def _workers(design, workers: int | None) -> int:
    if workers is None:
        workers = design.values.get("analysis.workers") or os.cpu_count() or 1
    return max(1, int(workers))


def montecarlo_estimate(design, runs: int | None = None, workers: int | None = None, *,
                        rate: float | None = None, output_step: float | None = None,
                        command: str = "montecarlo") -> WorkEstimate:
    """The estimate of :func:`insdesign.montecarlo.nonlinear_monte_carlo` with these
    arguments (see the module docstring)."""
    runs = int(design.analysis.monte_carlo_runs if runs is None else runs)
    T = float(design.mission.duration)
    rate = float(design.imu.rate if rate is None else rate)
    step = float(design.analysis.output_step if output_step is None else output_step)
    steps = int(math.ceil(T * rate))
    samples = int(math.floor(T / step)) + 1
    w = min(_workers(design, workers), max(runs, 1))
    seconds = runs * steps * SECONDS_PER_STEP / w
    return WorkEstimate(command, runs, steps, samples, w, seconds,
                        float(runs) * samples * BYTES_PER_SAMPLE)


def report_estimate(design, monte_carlo_rate: float, output_step: float) -> WorkEstimate:
    """The estimate of the report: its nonlinear Monte Carlo at the report's effort
    (the IMU rate [Hz] and output step [s] of
    :func:`insdesign.reporting.effort.report_effort`) on the pool of its worker, and
    :data:`REPORT_BASE` for the rest."""
    mc = montecarlo_estimate(design, rate=monte_carlo_rate, output_step=output_step,
                             command="report")
    return WorkEstimate("report", mc.runs, mc.steps_per_run, mc.samples_per_run,
                        mc.workers, mc.seconds + REPORT_BASE, mc.memory)


def check(estimate: WorkEstimate, key: str = "--runs") -> None:
    """Refuse work beyond reason.

    Raises
    ------
    DesignError
        With ``key``, the estimate and what is accepted, when the estimated time exceeds
        :data:`MAX_SECONDS` or the memory half of :func:`available_memory`.
    """
    avail = available_memory()
    too_long = estimate.seconds > MAX_SECONDS
    too_big = estimate.memory > 0.5 * avail
    if not (too_long or too_big):
        return
    why = []
    if too_long:
        why.append(f"about {_duration(estimate.seconds)} of work (at most "
                   f"{_duration(MAX_SECONDS)} is accepted)")
    if too_big:
        why.append(f"{_bytes(estimate.memory)} of results in memory (this machine has "
                   f"{_bytes(avail)} available; at most half is accepted)")
    raise DesignError(f"{estimate.runs} runs of {estimate.steps_per_run / 1e6:.3g} M IMU "
                      f"steps on {estimate.workers} workers would need "
                      f"{' and '.join(why)}; ask for fewer runs, a shorter mission or a "
                      f"lower imu.rate", key)

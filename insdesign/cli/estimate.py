"""What a long command will do and roughly how long it takes, said before the work, and
a refusal of work beyond reason.

The nonlinear Monte Carlo dominates ``montecarlo`` and ``report``: each run integrates
the mission's IMU steps (``mission.duration * imu.rate``) and keeps its time series of
``duration / output_step + 1`` samples in the main process. The model is

* time = runs x steps per run x :data:`SECONDS_PER_STEP` / workers (+ :data:`REPORT_BASE`
  for the report's other analyses), times the load factor of :func:`load_factor` (the
  machine's other work, from its 1-min load average);
* memory = runs x samples x :data:`BYTES_PER_SAMPLE`.

:data:`SECONDS_PER_STEP` was measured on a 2-core machine (1.0 us per IMU step per
run, the default 3-h flight); a machine shared with other work takes up to about 3x
longer, so the time is an order of magnitude, and the progress bar's ETA (per completed
run) refines it. The load factor scales the model to the load at the start (measured:
the default report on 2 cores at a load of 7-10 took 2.7x the idle-core estimate).
:func:`check` refuses work whose idle-core estimate exceeds :data:`MAX_SECONDS` or half
the memory this machine has available.

``optimize`` is estimated apart (:func:`optimize_estimate`): its cost is the number of
objective evaluations its search makes times the cost of one evaluation, calibrated in
the process on laws of the family's own scan.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from insdesign.core.errors import DesignError

__all__ = ["SECONDS_PER_STEP", "BYTES_PER_SAMPLE", "MAX_SECONDS", "REPORT_BASE",
           "WorkEstimate", "load_factor", "montecarlo_estimate", "report_estimate",
           "check", "available_memory", "OptimizeEstimate", "optimize_estimate",
           "IPOPT_FILL", "FREEFORM_EVALUATIONS", "CALIBRATION_LAWS"]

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


def load_factor(workers: int) -> float:
    """How much longer work of ``workers`` processes takes on this machine now than on
    idle cores: ``(load + workers) / cores`` when that exceeds 1 (each process gets its
    share of the cores), with ``load`` the 1-min load average (the other work), else 1."""
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):
        return 1.0
    cores = os.cpu_count() or 1
    return max(1.0, (load + workers) / cores)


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
    load: float = 1.0

    def sentence(self) -> str:
        """E.g. ``'montecarlo: 40 runs x 1.08 M IMU steps on 2 workers: about 22 s,
        1.73 MB of results'``."""
        what = (f"{self.runs} nonlinear runs x {self.steps_per_run / 1e6:.3g} M IMU steps "
                f"on {self.workers} worker{'s' if self.workers != 1 else ''}")
        if self.command == "report":
            what = f"every analysis, with {what}"
        load = f" at {self.load:.2g}x for this machine's load" if self.load > 1.05 else ""
        return (f"{self.command}: {what}: about {_duration(self.seconds)}{load} "
                f"(an order of magnitude), {_bytes(self.memory)} of results")

    def as_dict(self) -> dict:
        return {"runs": self.runs, "steps_per_run": self.steps_per_run,
                "samples_per_run": self.samples_per_run, "workers": self.workers,
                "seconds": self.seconds, "memory": self.memory,
                "seconds_per_step": SECONDS_PER_STEP, "load_factor": self.load}

    #: units of :meth:`as_dict` (for a JSON envelope)
    UNITS = {"seconds": "s", "memory": "1 (bytes)", "seconds_per_step": "s",
             "steps_per_run": "1", "samples_per_run": "1", "runs": "1", "workers": "1",
             "load_factor": "1"}


def _workers(design, workers: int | None) -> int:
    if workers is None:
        workers = design.values.get("analysis.workers") or os.cpu_count() or 1
    return max(1, int(workers))


def montecarlo_estimate(design, runs: int | None = None, workers: int | None = None, *,
                        rate: float | None = None, output_step: float | None = None,
                        command: str = "montecarlo") -> WorkEstimate:
    """The estimate of :func:`insdesign.analyses.montecarlo.nonlinear_monte_carlo` with these
    arguments (see the module docstring)."""
    runs = int(design.analysis.monte_carlo_runs if runs is None else runs)
    T = float(design.mission.duration)
    rate = float(design.imu.rate if rate is None else rate)
    step = float(design.analysis.output_step if output_step is None else output_step)
    steps = int(math.ceil(T * rate))
    samples = int(math.floor(T / step)) + 1
    w = min(_workers(design, workers), max(runs, 1))
    f = load_factor(w)
    seconds = runs * steps * SECONDS_PER_STEP / w * f
    return WorkEstimate(command, runs, steps, samples, w, seconds,
                        float(runs) * samples * BYTES_PER_SAMPLE, f)


def report_estimate(design, monte_carlo_rate: float, output_step: float) -> WorkEstimate:
    """The estimate of the report: its nonlinear Monte Carlo at the report's effort
    (the IMU rate [Hz] and output step [s] of
    :func:`insdesign.reporting.effort.report_effort`) on the pool of its worker, and
    :data:`REPORT_BASE` for the rest."""
    mc = montecarlo_estimate(design, rate=monte_carlo_rate, output_step=output_step,
                             command="report")
    return WorkEstimate("report", mc.runs, mc.steps_per_run, mc.samples_per_run,
                        mc.workers, mc.seconds + REPORT_BASE * mc.load, mc.memory,
                        mc.load)


def check(estimate: WorkEstimate, key: str = "--runs") -> None:
    """Refuse work beyond reason.

    Raises
    ------
    DesignError
        With ``key``, the estimate and what is accepted, when the estimated time exceeds
        :data:`MAX_SECONDS` or the memory half of :func:`available_memory`.
    """
    avail = available_memory()
    seconds = estimate.seconds / max(estimate.load, 1.0)    # idle cores: deterministic
    too_long = seconds > MAX_SECONDS
    too_big = estimate.memory > 0.5 * avail
    if not (too_long or too_big):
        return
    why = []
    if too_long:
        why.append(f"about {_duration(seconds)} of work (at most "
                   f"{_duration(MAX_SECONDS)} is accepted)")
    if too_big:
        why.append(f"{_bytes(estimate.memory)} of results in memory (this machine has "
                   f"{_bytes(avail)} available; at most half is accepted)")
    raise DesignError(f"{estimate.runs} runs of {estimate.steps_per_run / 1e6:.3g} M IMU "
                      f"steps on {estimate.workers} workers would need "
                      f"{' and '.join(why)}; ask for fewer runs, a shorter mission or a "
                      f"lower imu.rate", key)


# ===================================================================== optimize

#: Fraction of its evaluation budget an IPOPT run spends, on average (measured: the
#: default design's 2 runs spent 130 of 400).
IPOPT_FILL = 0.35
#: The free-form law's solve (``--family freeform``, the trade table's last row), in
#: objective evaluations of the design (measured on the default design: about 15 s of
#: work at 0.04 s an evaluation on 2 cores).
FREEFORM_EVALUATIONS = 400
#: Laws of the family's coarse scan evaluated to calibrate one evaluation (after one
#: warm-up law); fewer when one evaluation takes longer than 0.25 s.
CALIBRATION_LAWS = 8


@dataclass(frozen=True)
class OptimizeEstimate:
    """The size and expected cost of ``insdesign optimize``.

    Attributes
    ----------
    command : str
        ``"optimize"``.
    family : str
        The family asked for (``"all"`` for the trade table).
    rows : int
        Families and variants solved (1, or the trade table's rows).
    options : int
        Laws families solved, each scheme of an indexing family counted.
    evaluations : int
        Objective evaluations expected (the scans, zooms and IPOPT runs, the free-form
        solve counted as :data:`FREEFORM_EVALUATIONS`).
    objective_steps : int
        Steps of the objective.
    seconds_per_evaluation : float
        The calibrated cost of one evaluation [s].
    build_seconds : float
        The objective's build time [s] (measured).
    workers : int
        Processes the rows share.
    seconds : float
        Expected wall time [s].
    """

    command: str
    family: str
    rows: int
    options: int
    evaluations: int
    objective_steps: int
    seconds_per_evaluation: float
    build_seconds: float
    workers: int
    seconds: float

    def sentence(self) -> str:
        """E.g. ``'optimize: 1 family (1 scheme), about 420 objective evaluations of
        10800 steps at 0.075 s each: about 40 s (an order of magnitude)'``."""
        fam = (f"{self.rows} famil{'ies' if self.rows != 1 else 'y'}"
               f" ({self.options} scheme{'s' if self.options != 1 else ''})")
        on = (f" on {self.workers} workers" if self.workers > 1 else "")
        return (f"{self.command}: {fam}, about {self.evaluations} objective evaluations "
                f"of {self.objective_steps} steps at {self.seconds_per_evaluation:.3g} s "
                f"each{on}: about {_duration(self.seconds)} (an order of magnitude)")

    def as_dict(self) -> dict:
        return {"family": self.family, "rows": self.rows, "options": self.options,
                "evaluations": self.evaluations, "objective_steps": self.objective_steps,
                "seconds_per_evaluation": self.seconds_per_evaluation,
                "build_seconds": self.build_seconds, "workers": self.workers,
                "seconds": self.seconds}

    #: units of :meth:`as_dict` (for a JSON envelope)
    UNITS = {"family": "1", "rows": "1", "options": "1", "evaluations": "1",
             "objective_steps": "1", "seconds_per_evaluation": "s", "build_seconds": "s",
             "workers": "1", "seconds": "s"}


def _option_evaluations(fam, lim: dict, steps: int, ipopt_runs: int) -> tuple[int, list]:
    """The evaluations of one option's search (:mod:`insdesign.optimization.problem`):
    its feasible coarse points, the zoom's local grids (:data:`~insdesign.optimization.
    scan.ZOOM_BASINS` grids of 5 points a variable for up to two free variables, else
    3) and ``ipopt_runs`` IPOPT runs at :data:`IPOPT_FILL` of their budget. Returns the
    count and the feasible coarse points."""
    import numpy as np

    from insdesign.optimization.nlp import IPOPT_EVALUATIONS, IPOPT_WORK
    from insdesign.optimization.scan import ZOOM_BASINS, ZOOM_LEVELS
    lo, hi = fam.bounds()
    pts = [p for p in (np.clip(p, lo, hi) for p in fam.coarse()) if fam.feasible(p, lim)]
    free = sum(c is not None for c in fam.cells())
    n = 5 if free <= 2 else 3
    zoom = sum(ZOOM_BASINS[min(k, len(ZOOM_BASINS) - 1)] for k in range(ZOOM_LEVELS)) \
        * n ** free
    budget = int(np.clip(IPOPT_WORK / max(steps, 1), *IPOPT_EVALUATIONS))
    if not pts:               # the feasibility search of the whole box, then as above
        from insdesign.optimization.scan import FEASIBILITY_BUDGET
        return FEASIBILITY_BUDGET, []
    return int(len(pts) + zoom + ipopt_runs * IPOPT_FILL * budget), pts


def _problems(design, family: str, objective):
    """The (problem, isolated) rows ``optimize`` solves: one, or the trade table's."""
    from insdesign.core.errors import AnalysisUnavailableError, DesignError
    from insdesign.optimization.design_law import table_axes
    from insdesign.optimization.families import FAMILIES
    from insdesign.optimization.registry import family_axes
    from insdesign.optimization.study import design_problem
    from insdesign.optimization.trade import _motion, _turns
    if family != "all":
        return [design_problem(design, family, motion=_motion(design), objective=objective)]
    out = []
    turns = _turns(design)
    for fam in FAMILIES:
        if family_axes(fam, design) > table_axes(design):
            continue                                   # listed, not solved
        for iso in ((False, True) if turns else (False,)):
            try:
                out.append(design_problem(design, fam, motion=_motion(design),
                                          isolated=iso, objective=objective))
            except (AnalysisUnavailableError, DesignError):
                pass
    return out


def optimize_estimate(design, family: str | None = None, workers: int | None = None
                      ) -> OptimizeEstimate:
    """The estimate of ``insdesign optimize`` (``family`` None: the design's own, a name,
    ``"freeform"`` or ``"all"``).

    It counts

    * the objective's build (measured: the objective is built here, once per process,
      and the command then reuses it, :func:`insdesign.optimization.trade._objective`);
    * per family, variant and indexing scheme: the feasible points of the coarse scan,
      the zoom's local grids and IPOPT's runs (:data:`~insdesign.optimization.problem.
      STARTS` for one option, one for each other option) at :data:`IPOPT_FILL` of their
      evaluation budget (``IPOPT_WORK / steps``, clipped); the free-form solve as
      :data:`FREEFORM_EVALUATIONS`; one breakdown a row;
    * times the cost of one evaluation, calibrated on :data:`CALIBRATION_LAWS` distinct
      laws of the family's coarse scan (their alignment, phases and mission length are
      those of the search), under the machine's present load;
    * for ``--family all``: the rows shared by the workers, each of which builds its
      own objective once, slowed by their share of the loaded cores
      (``load_factor(workers) / load_factor(1)``, :func:`load_factor`).

    It does not count the interpreter's start and imports (about 5 s), the relaxed
    re-solves of active limits (IPOPT runs from the optimum, one per active limit),
    ``--check-grid``'s dense grid, IPOPT's own linear algebra (small beside the
    objective), nor a change of load during the work. The real number of IPOPT
    evaluations depends on where it converges; the time is an order of magnitude.
    """
    import time as _time

    from insdesign.optimization.families import design_family
    from insdesign.optimization.trade import _CACHE, _objective
    name = family or ("freeform" if design.rotation.law == "tabulated"
                      else design_family(design)[0])
    t0 = _time.perf_counter()
    fresh = ("objective", design.digest()) not in _CACHE
    ob = _objective(design)
    build = _time.perf_counter() - t0 if fresh else 0.0
    steps = max(int(len(getattr(ob, "t", ()))), 1)
    probs = _problems(design, "sinusoidal" if name == "freeform" else name, ob)
    from insdesign.optimization.problem import STARTS
    evals, options, sample = 0, 0, []
    for prob in probs:
        tt = prob._turntable()
        for k, opt in enumerate(prob.options):
            fam = prob._family(opt, tt)
            n, pts = _option_evaluations(fam, prob.limits(tt, fam), steps,
                                         STARTS if k == 0 else 1)
            evals += n + 1
            options += 1
            if not sample and pts:
                sample = [fam.law(p) for p in pts[:: max(1, len(pts) // 16)]]
    if name == "freeform":
        evals, options = FREEFORM_EVALUATIONS, 1
    elif name == "all":
        evals += FREEFORM_EVALUATIONS
    per = _calibrate(ob, sample)
    w = 1
    if name == "all":
        w = min(_workers(design, workers), max(len(probs), 1))
    rows = 1 if name == "freeform" else len(probs) + (1 if name == "all" else 0)
    # the calibration ran in one process under the present load; w processes share the
    # cores with it
    share = load_factor(w) / load_factor(1) if w > 1 else 1.0
    seconds = build + (evals * per / w + (build if w > 1 else 0.0)) * share
    return OptimizeEstimate("optimize", name, rows, options, int(evals), steps, per, build,
                            w, seconds)


def _calibrate(ob, laws: list) -> float:
    """Seconds of one objective evaluation: one warm-up law, then up to
    :data:`CALIBRATION_LAWS` distinct laws in one batch (fewer for a costly objective)."""
    import time as _time

    from insdesign.models.rotation import law_from_design
    laws = list(laws) or [law_from_design(ob.design)]
    t0 = _time.perf_counter()
    ob.sigmas(laws[:1])
    first = _time.perf_counter() - t0
    n = max(1, min(CALIBRATION_LAWS if first < 0.25 else 2, len(laws) - 1))
    batch = laws[1:1 + n] or laws[:1]
    t0 = _time.perf_counter()
    ob.sigmas(batch)
    return (_time.perf_counter() - t0) / len(batch)

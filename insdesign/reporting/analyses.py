"""Adapters from the analysis modules to the report: one provider per analysis.

Each provider takes the :class:`~insdesign.reporting.context.ReportContext` and returns a
plain dict in SI units (the 'view' that the sections read), so that the sections do not
depend on the result classes of the analysis modules. The analysis modules are imported
directly: an import error is a bug, never an "unavailable" notice. A provider raises
:class:`~insdesign.reporting.context.Unavailable` only for an analysis that the design does
not ask for (zero Monte Carlo runs); an analysis that cannot handle this design raises
:class:`~insdesign.core.errors.AnalysisUnavailableError`, which the context words alike.
"""

from __future__ import annotations

import math
import mmap
import multiprocessing as mp
import os
import signal
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from insdesign.analyses.alignment import align
from insdesign.analyses.budget import error_budget
from insdesign.analyses.covariance import covariance_analysis
from insdesign.analyses.modal import gyro_bias_frequency_response, modal_analysis
from insdesign.analyses.modulation import J0_ZERO, analyze, modulation_metrics
from insdesign.analyses.montecarlo import monte_carlo, nonlinear_monte_carlo
from insdesign.analyses.objective import NavigationObjective
from insdesign.analyses.simulation import simulate
from insdesign.core.errors import InsDesignError
from insdesign.core.interrupt import check as check_interrupt
from insdesign.core.interrupt import worker_init
from insdesign.models.rotation import Sinusoidal, law_from_design
from insdesign.models.trajectory import build_trajectory
from insdesign.models.turntable import Turntable, design_motion, vehicle_torque_bounds
from insdesign.models.turntable_load import turntable_load
from insdesign.optimization import pareto_curve
from insdesign.reporting.context import (
    NOT_REQUESTED,
    UNAVAILABLE,
    ReportContext,
    Timed,
    Unavailable,
)
from insdesign.reporting.effort import ReportEffort, report_effort
from insdesign.runtime.executor import SerialExecutor

# ------------------------------------------------------------------ rotation and table

def law(ctx: ReportContext):
    return law_from_design(ctx.design)


def motion(ctx: ReportContext):
    """The vehicle's manoeuvres (:func:`insdesign.models.turntable.design_motion`)."""
    return design_motion(ctx.design)


def turntable(ctx: ReportContext) -> dict:
    """Torque, power and margins of the design's law (``insdesign.models.turntable``), over a
    period on a still vehicle and at the mission's manoeuvres.

    ``load`` is the :class:`~insdesign.models.turntable.TurntableLoad` itself, whose margins the
    sections read (and word through :func:`insdesign.presentation.load_verdict`);
    ``torque_fn`` gives the gimbal torques on a still vehicle, ``vehicle_bound`` [N*m]
    per axis the bound of the vehicle's and coupling terms over the mission (the
    optimiser's worst case over the law's phase).
    """
    table = Turntable.from_design(ctx.design)
    lw = ctx.get("law")
    mo = ctx.get("motion")
    load = turntable_load(lw, table, motion=mo)

    def torque_fn(t):
        z = np.zeros(np.shape(t))
        ang, rate, acc = lw.evaluate(t)
        h = {ax: (ang[i], rate[i], acc[i]) for i, ax in enumerate(lw.axes)}
        inner, outer = h.get("z", (z, z, z)), h.get("x", (z, z, z))
        tq = dict(zip(("z", "x"), table.gimbal_torques(*inner, *outer)))
        return np.array([tq[a] for a in lw.axes])

    peak_t = [load.margin("torque", a).peak for a in lw.axes]
    peak_p = [load.margin("power", a).peak for a in lw.axes]
    margin = min(load.margin("torque", a).margin for a in lw.axes)
    rates = {a: load.margin("rate", a).peak for a in lw.axes}
    bound = vehicle_torque_bounds(table, mo, tuple(lw.axes), rates.get("z", 0.0),
                                  rates.get("x", 0.0))
    return {"torque_fn": torque_fn, "peak_torque": np.array(peak_t),
            "peak_power": np.array(peak_p), "torque_margin": margin,
            "still_peak_torque": np.array([load.still_peak_torque[a] for a in lw.axes]),
            "vehicle_bound": np.array([float(bound[a]) for a in lw.axes]),
            "feasible": load.feasible, "load": load}


def law_load(design, lw, motion=None) -> dict:
    """Peak torque and exceeded limits of any law on the design's turntable, with the
    vehicle's manoeuvres when given.

    ``violations`` is the list of :class:`~insdesign.models.turntable.Margin` that the law
    exceeds (empty when it is feasible).
    """
    load = turntable_load(lw, Turntable.from_design(design), motion=motion)
    return {"peak_torque": max(load.margin("torque", a).peak for a in lw.axes),
            "feasible": load.feasible, "violations": load.violations}


def metrics(ctx: ReportContext):
    """The metrics beyond the mean residual (:func:`insdesign.analyses.modulation.
    modulation_metrics`): resonances, cycle-mean offset, coupling with manoeuvres."""
    lw = ctx.get("law")
    if not math.isfinite(lw.period):
        raise Unavailable("the law never repeats: it has no modulation spectrum")
    d = ctx.design
    return modulation_metrics(lw, float(d.mission.latitude), float(d.mission.altitude), d,
                              build_trajectory(d))


# ------------------------------------------------------------------ modulation

def modulation(ctx: ReportContext) -> dict:
    """``insdesign.analyses.modulation.analyze`` of the design's law, as a dict (SI)."""
    design = ctx.design
    lw = ctx.get("law")
    idx = [0 if a == "z" else 1 for a in lw.axes]
    r = analyze(lw, angle_range=design.turntable.angle_range[idx])
    return r.to_dict()


def law_modulation(design, lw) -> dict:
    """Modulation summary of any law on the design's turntable."""
    return analyze(lw).to_dict()


def residual_sweep(ctx: ReportContext):
    """Numeric residual of the sinusoidal law, mean(cos phi) (signed), at 25 amplitudes.

    An independent check of the closed form J0 (eq. 13): ``insdesign.analyses.modulation``
    averages ``C_ns`` numerically over a period.
    """
    amp = np.linspace(0.0, 360.0, 25)
    vals = [analyze(Sinusoidal(math.radians(a), 120.0)).mean_C_ns[0, 0] for a in amp]
    return amp, np.array(vals)


# ------------------------------------------------------------------ error model

def modal(ctx: ReportContext) -> dict:
    """Modes of the error model at the mission start and the gyro-bias frequency response."""
    d = ctx.design
    lat, alt = float(d.mission.latitude), float(d.mission.altitude)
    speed = float(d.mission.speed) if d.mission.profile == "flight" else 0.0
    heading = float(d.mission.heading)
    vc = d.analysis.vertical_channel
    r = modal_analysis(lat, alt, speed, heading, vertical=vc)
    r0 = modal_analysis(lat, alt, 0.0, heading, vertical=vc)   # comparable to closed forms
    rows = []
    for m in r.modes:
        rows.append({"mode": m.label, "pole_real": m.pole.real, "pole_imag": m.pole.imag,
                     "period": m.period, "time_constant": m.time_constant})
    T = ctx.get("law").period
    fr = gyro_bias_frequency_response(
        lat, alt=alt, modulation_period=T if math.isfinite(T) else None, vertical=vc)
    mag = np.abs(np.asarray(fr.response.complex)).reshape(len(fr.outputs), -1)
    return {"periods": r0.periods(), "modes": rows, "speed": speed,
            "frequency_response": {"omega": fr.omega, "magnitude": mag,
                                   "outputs": list(fr.outputs), "input": fr.input,
                                   "schuler_frequency": fr.schuler_frequency,
                                   "modulation_frequency": fr.modulation_frequency,
                                   "gain_at_modulation": fr.gain_at_modulation}}


# ------------------------------------------------------------------ mission analyses

def effort(ctx: ReportContext) -> ReportEffort:
    """How much the report computes for this mission (:mod:`insdesign.reporting.effort`)."""
    return report_effort(ctx.design)


def covariance_view(design, lw=None, eff: ReportEffort | None = None) -> dict:
    """``insdesign.analyses.covariance.covariance_analysis`` of a design (and law), as a dict,
    with its outputs every ``eff.output_step``."""
    eff = report_effort(design) if eff is None else eff
    r = covariance_analysis(design, law=lw, output_step=eff.output_step)
    return {"t": np.asarray(r.t), "sigma_north": np.asarray(r.sigma_of("dN")),
            "sigma_east": np.asarray(r.sigma_of("dE")),
            "horizontal_sigma": np.asarray(r.horizontal_sigma),
            "cep_history": np.asarray(r.cep), "cep": float(r.final_cep),
            "final_horizontal_sigma": float(r.final_horizontal_sigma),
            "horizontal_sigma_growth": float(r.horizontal_sigma_growth),
            "settings": dict(r.settings)}


def covariance(ctx: ReportContext) -> dict:
    return covariance_view(ctx.design, ctx.get("law"), ctx.get("effort"))


def simulation(ctx: ReportContext) -> dict:
    return simulation_view(ctx.design, ctx.get("law"), ctx.get("effort"))


def simulation_view(design, lw, eff: ReportEffort) -> dict:
    """One nonlinear run (``insdesign.analyses.simulation.simulate``) with the spec's errors, at
    the report's IMU rate and output step (:mod:`insdesign.reporting.effort`)."""
    seed = int(design.analysis.seed)
    r = simulate(design, errors="spec", seed=seed, law=lw, rate=eff.simulation_rate,
                 output_step=eff.output_step)
    return {"seeds": {"nonlinear simulation (sensor errors drawn from the spec)": r.seed},
            "t": np.asarray(r.t), "north": r.position_error_n[:, 1],
            "east": r.position_error_n[:, 0],
            "final_horizontal_error": r.final_horizontal_error,
            "max_horizontal_error": r.max_horizontal_error,
            "info": {k: v for k, v in r.info.items() if k != "timings"}}


def montecarlo(ctx: ReportContext) -> dict:
    return montecarlo_view(ctx.design, ctx.get("law"), ctx.get("effort"))


def montecarlo_view(design, lw, eff: ReportEffort) -> dict:
    """Seeded Monte Carlo runs of the linear model (``insdesign.analyses.montecarlo``), recorded
    every ``eff.output_step``; in this process (the report runs it as one of its
    independent analyses, already in a worker)."""
    d = design
    n = int(d.analysis.monte_carlo_runs)
    if n == 0:
        raise Unavailable("the design sets analysis.monte_carlo_runs = 0", NOT_REQUESTED)
    T = float(d.mission.duration)
    rec = np.unique(np.r_[np.arange(0.0, T, eff.output_step), T])
    r = monte_carlo(d, runs=n, seed=int(d.analysis.seed), law=lw, record_times=rec,
                    executor=SerialExecutor())
    iE, iN = r.state_names.index("dE"), r.state_names.index("dN")
    return {"seeds": {f"Monte Carlo, {r.runs} runs of the linear model": int(r.seed)},
            "t": np.asarray(r.t), "north": r.errors[:, :, iN], "east": r.errors[:, :, iE]}


def nonlinear_montecarlo(ctx: ReportContext) -> dict:
    """The nonlinear Monte Carlo (``insdesign.analyses.montecarlo.nonlinear_monte_carlo``):
    ``analysis.monte_carlo_runs`` seeded runs of the nonlinear SINS in worker processes,
    with their percentiles and the covariance beside them."""
    d = ctx.design
    n = int(d.analysis.monte_carlo_runs)
    if n == 0:
        raise Unavailable("the design sets analysis.monte_carlo_runs = 0", NOT_REQUESTED)
    eff = ctx.get("effort")     # a long mission's runs at the report's IMU rate
    r = nonlinear_monte_carlo(d, runs=n, law=ctx.get("law"), rate=eff.monte_carlo_rate,
                              output_step=eff.output_step)
    return {"seeds": {f"nonlinear Monte Carlo, {r.runs} runs (run i: run_seed(seed, i))":
                      int(r.seed)}, "result": r}


# ------------------------------------------------------------------ budget and alignment

def budget(ctx: ReportContext) -> dict:
    """The error budget of the design's law (``insdesign.analyses.budget.error_budget``): the
    covariance analysis' total split by source and sensor axis."""
    return {"result": error_budget(ctx.design, law=ctx.get("law"),
                                   output_step=ctx.get("effort").output_step)}


def alignment(ctx: ReportContext) -> dict:
    """The initial alignment (``insdesign.analyses.alignment.align``) and what it does to the
    mission's CEP: with it, with a perfect one, and (a gyrocompass of a design whose law
    turns) with the block held and turning by the law during it, one of which is the
    design's own (``effect["held"]``, ``effect["turning"]``)."""
    d, lw = ctx.design, ctx.get("law")
    al = align(d, law=lw)
    cov = ctx.get("covariance")
    effect = {"design": {"cep": cov["cep"],
                         "final_horizontal_sigma": cov["final_horizontal_sigma"]}}
    others = {}
    if al.mode != "perfect":
        others["perfect"] = ["alignment.mode=perfect"]
    if al.mode == "gyrocompass" and getattr(lw, "name", None) != "none":
        own = "turning" if al.settings.get("rotation") == "law" else "held"
        effect[own] = effect["design"]
        other = "held" if own == "turning" else "turning"
        others[other] = [f"alignment.rotation={'none' if other == 'held' else 'law'}"]
    for key, ov in others.items():
        v = covariance_view(d.with_overrides(ov), lw)
        effect[key] = {"cep": v["cep"],
                       "final_horizontal_sigma": v["final_horizontal_sigma"]}
    return {"result": al, "settings": cov["settings"], "effect": effect}


def rotation_problem(ctx: ReportContext):
    """The optimisation problem of the design's own law family (never another one: a law
    no family optimises is unavailable), built once for the optimum and the Pareto
    curve, exactly as ``insdesign optimize`` builds it
    (:func:`insdesign.optimization.design_problem`: one effort, stated)."""
    from insdesign.optimization import design_problem
    return design_problem(ctx.design, motion=ctx.get("motion"))


def optimum(ctx: ReportContext) -> dict:
    """The optimum of the design's law family on its turntable, beside the design's own
    law, and what relaxing each active limit buys (re-solved): the computation of
    ``insdesign optimize`` (:func:`insdesign.optimization.optimize_design`), so the
    report and the CLI give the same optimum.

    ``result`` is the :class:`~insdesign.optimization.RotationOptimum` itself, whose
    sensitivities the section words (:func:`insdesign.presentation.constraint_rows`);
    ``status`` is IPOPT's status, ``code`` the optimiser's integer status, ``relaxed``
    the :func:`insdesign.optimization.relaxed_solve` records.
    """
    if ctx.design.rotation.law == "tabulated":
        return _freeform_optimum(ctx)
    from insdesign.optimization import optimize_design
    prob = ctx.get("rotation_problem")
    out = optimize_design(ctx.design, problem=prob)
    r, relaxed = out.result, out.relaxed
    fam = prob.families.get(r.option) if r.family == prob.family else None
    if fam is None:
        from insdesign.optimization import make_family
        fam = make_family(r.family, ctx.design, prob.tt, prob.motion, None, None, r.option,
                          prob.step)
    curves = _law_curves(r, prob.tt, prob.motion, fam.simultaneous)
    rec = _optimum_record(r, curves, fam.overrides(r.x_vector), relaxed, prob.objective.ends)
    ob = prob.objective
    rec.update({"objective_settings": ob.settings(),
                "phase_offsets": (ob.phase_offsets(r.law) if r.law is not None
                                  else np.zeros(0)),
                "phase_values": (ob.phase_values(r.law) if r.law is not None
                                 else np.zeros(0)),
                "effort": out.effort})
    return rec


def _law_curves(r, tt, motion, simultaneous: bool = True) -> dict | None:
    """The optimum law over up to two periods: angle, rate, torque on a still vehicle and
    the bound of the vehicle's terms (the constraint the optimiser holds)."""
    if r.law is None:
        return None
    T = r.law.period
    span = 2 * T if math.isfinite(T) else 600.0
    t = np.linspace(0.0, span, 2001)
    ang, rate, acc = r.law.evaluate(t)
    z = np.zeros(t.size)
    h = {ax: (ang[i], rate[i], acc[i]) for i, ax in enumerate(r.law.axes)}
    tq = dict(zip(("z", "x"), tt.gimbal_torques(*h.get("z", (z, z, z)),
                                                *h.get("x", (z, z, z)))))
    bound = vehicle_torque_bounds(tt, motion, tuple(r.law.axes),
                                  r.peaks["per_axis"].get("z", {}).get("rate", 0.0),
                                  r.peaks["per_axis"].get("x", {}).get("rate", 0.0),
                                  simultaneous)
    return {"t": t, "angle": ang, "rate": rate,
            "torque": np.array([tq[a] for a in r.law.axes]),
            "band": [float(bound[a]) for a in r.law.axes], "axes": list(r.law.axes)}


def _freeform_optimum(ctx: ReportContext) -> dict:
    """The optimum of a design whose law is tabulated: the error-optimal free-form law
    (:func:`insdesign.optimization.freeform.freeform_optimum`), beside the best sinusoid,
    on the report's objective step."""
    from insdesign.optimization.export import optimum_overrides
    from insdesign.optimization.freeform import freeform_optimum
    d = ctx.design
    eff = ctx.get("effort")
    ob = NavigationObjective(d, dt=eff.objective_step) if "objective_step" in eff.reduced \
        else NavigationObjective(d)
    r = freeform_optimum(d, ob, motion=ctx.get("motion"))
    curves = _law_curves(r, Turntable.from_design(d), ctx.get("motion"))
    out = _optimum_record(r, curves, optimum_overrides(d, r), [], ob.ends)
    out["freeform"] = r.freeform
    return out


def _optimum_record(r, curves, overrides, relaxed, ends) -> dict:
    """The optimum's record; ``ends`` are its objective's end times and weights."""
    return {"x": dict(r.x), "label": r.label, "family": r.family, "option": r.option,
            "ends": ends,
            "curves": curves,
            "isolated": bool(r.isolated), "overrides": overrides,
            "objective": r.objective, "objective_unit": r.objective_unit,
            "objective_kind": r.objective_kind, "objective_window": r.objective_window,
            "objective_label": r.objective_name, "peak_torque": r.peaks["torque"],
            "peak_rate": r.peaks["rate"], "swing": r.peaks["swing"],
            "mean_rate": r.peaks["mean_rate"], "margin": r.peaks["margin"],
            "status": r.solver_status, "code": int(r.status), "success": bool(r.success),
            "message": r.message, "active_constraints": list(r.active_constraints),
            "iterations": r.iterations, "certificate": r.certificate,
            "options": dict(r.options), "relaxed": relaxed, "result": r}


#: Number of torque limits on the error-against-torque-limit curve.
PARETO_POINTS = 5


def pareto(ctx: ReportContext) -> dict:
    """Best objective of the design's law family against the torque limit (one curve;
    it can only improve as the limit is relaxed)."""
    prob = ctx.get("rotation_problem")
    p = prob.tt.axis(prob.axes[0])
    lo = p["coulomb_friction"] * 1.05 if p["coulomb_friction"] > 0 else 0.01 * p["max_torque"]
    values = np.geomspace(max(lo, 1e-4), 2.0 * p["max_torque"], PARETO_POINTS)
    r = pareto_curve(ctx.design, "max_torque", values=values, problem=prob)
    return {"torque_limit": r.values, "objective": r.objective, "curve": r, "unit": "m",
            "label": r.label}


# ------------------------------------------------------------------ comparison of laws

#: The laws of the comparison: (name, overrides of the design's [rotation]).
#: The reversing laws use the paper's case: 6 deg/s through 360 deg, tau = 10 s,
#: reversal on reaching the angle limits.
COMPARISON_LAWS = (
    ("none", ["rotation.law=none"]),
    ("ideal reversing", ["rotation.law=reversing", 'rotation.rate="6 deg/s"',
                         'rotation.sweep="360 deg"']),
    ("lagged reversing", ["rotation.law=lagged-reversing", 'rotation.rate="6 deg/s"',
                          'rotation.sweep="360 deg"', 'rotation.tau="10 s"',
                          "rotation.reversal=angle"]),
    ("sinusoidal at the J0 zero", None),     # amplitude insdesign.analyses.modulation.J0_ZERO
    ("this design's law", []),               # the design itself, beside its optimum
    ("optimum", None),                       # from insdesign.optimization
    ("4-position indexing", ["rotation.law=indexing", "rotation.scheme=4-position"]),
)


def _variant(design, overrides):
    """The design with ``overrides``; (variant, None) or (None, reason)."""
    try:
        d = design.with_overrides(overrides)
        return d, law_from_design(d), None
    except InsDesignError as exc:
        return None, None, str(exc)


def _law_overrides(design) -> dict[str, list[str]]:
    """The overrides of every comparison law that does not need the optimum."""
    period = design.rotation.period if design.rotation.period is not None else 120.0
    out = {}
    for name, ov in COMPARISON_LAWS:
        if name == "optimum":
            continue
        if name == "sinusoidal at the J0 zero":
            ov = ["rotation.law=sinusoidal",
                  f'rotation.amplitude="{math.degrees(J0_ZERO):.6f} deg"',
                  f'rotation.period="{period:.6g} s"']
        out[name] = ov
    return out


def variant_covariance(design, overrides, perfect_alignment: bool = False) -> dict | None:
    """Final horizontal sigma and CEP [m] of the design under a law given by overrides,
    with its error budget: ``dominant`` (the source with the largest share of the
    horizontal variance at the end) and ``shares`` (each source's share).

    A law that the turntable's cable cannot carry is analysed with slip rings (the
    comparison says so). None when even that is not a valid design. With
    ``perfect_alignment`` also ``final_horizontal_sigma_perfect_alignment`` [m] and
    ``perfect_alignment_history`` (its times [s] and horizontal sigmas [m]), since the
    optimiser's objective assumes a perfect alignment.
    """
    d, lw, _ = _variant(design, overrides)
    if lw is None:
        d, lw, _ = _variant(design, list(overrides) + ['turntable.angle_range="unlimited"'])
    if lw is None:
        return None
    b = error_budget(d, law=lw, output_step=report_effort(d).output_step)
    src, share = b.dominant("source")
    out = {"final_horizontal_sigma": b.final_horizontal_sigma, "cep": b.final_cep,
           "dominant": src, "dominant_share": share,
           "shares": b.shares("horizontal", "source")}
    if perfect_alignment:
        # the optimiser's objective starts from the design's alignment, as this budget
        out["objective_history"] = (b.t, np.sqrt(np.maximum(b.quantity("horizontal")[1],
                                                            0.0)))
        if design.alignment.mode == "perfect":
            t, hs = b.t, np.sqrt(np.maximum(b.quantity("horizontal")[1], 0.0))
        else:
            v = covariance_view(d.with_overrides(["alignment.mode=perfect"]), lw)
            t, hs = v["t"], v["horizontal_sigma"]
        out["final_horizontal_sigma_perfect_alignment"] = float(hs[-1])
        out["perfect_alignment_history"] = (t, hs)
    return out


#: Analyses that run in the worker process (they do not need the optimiser). The
#: nonlinear Monte Carlo, the longest, comes last and runs its own pool of processes
#: forked from the worker (single-threaded, so that they fork safely); the comparison's
#: jobs queued after it are taken back by the main process when it gets to them first.
BACKGROUND = ("covariance", "simulation", "montecarlo", "budget", "alignment",
              "nonlinear_montecarlo")


#: Analyses the main process runs first while the worker is busy (the optimiser).
FOREGROUND_FIRST = ("motion", "rotation_problem", "optimum", "pareto", "modal",
                    "residual_sweep")

_FORKED_CTX: ReportContext | None = None   # the context, as the worker sees it after fork
_SKIP: mmap.mmap | None = None   # one flag per job, shared with the worker: 1 = skip it


def _run_provider(name: str) -> Timed:
    """Run analysis ``name`` in the worker; its result with the wall time it took there."""
    value = _FORKED_CTX.get(name)
    return Timed(value, _FORKED_CTX.timings.get(name, float("nan")))


def _in_worker(index: int, fn, *args):
    """Run job ``index`` in the worker, unless the main process has claimed it."""
    if _SKIP[index]:
        return None
    return fn(*args)


class _Job:
    """A result on its way from the worker process (the sections' end of it).

    :meth:`claim` takes a job back that the worker has not started: the worker skips
    it (its flag in the shared :data:`_SKIP`) and the caller computes it itself. This
    is not ``Future.cancel()``: when a busy worker is terminated, Python 3.11's pool
    thread marks every pending future broken and dies of an ``InvalidStateError`` on
    one that was cancelled. A job claimed in the instant the worker starts it is
    computed twice, and the worker's result is dropped.
    """

    def __init__(self, future, index: int):
        self.future = future
        self.index = index

    def claim(self) -> bool:
        """True when the worker has not started the job (it will skip it now)."""
        if self.future.running() or self.future.done():
            return False
        _SKIP[self.index] = 1
        return True

    def result(self):
        return self.future.result()

    def running(self) -> bool:
        return self.future.running()

    def done(self) -> bool:
        return self.future.done()


def _timed(fn, *args) -> Timed:
    """``fn(*args)`` with its wall time, for a job on the executor's cluster."""
    t0 = time.perf_counter()
    value = fn(*args)
    return Timed(value, time.perf_counter() - t0)


class _RemoteJob:
    """A result on its way from a dask worker: it is never taken back (the cluster is
    waited for), and a lost result is computed in the main process."""

    def __init__(self, future):
        self.future = future

    def claim(self) -> bool:
        return False

    def result(self):
        return self.future.result()

    def done(self) -> bool:
        return self.future.done()


def start_background(ctx: ReportContext) -> None:
    """Start the analyses that do not need the optimiser in worker processes.

    The design's covariance, nonlinear simulation and Monte Carlo, then the covariance
    of every comparison law, are independent of each other and of the optimisation: they
    run on the design's executor (:func:`insdesign.runtime.executor.executor_for`) while the main
    process builds and solves the optimisation (the long pole). On a dask cluster
    (``analysis.scheduler``, ``--scheduler``) each is a self-contained job of the
    design, the law and the report's effort (:mod:`insdesign.reporting.effort`); locally
    they go to ``analysis.workers - 1`` forked workers (default one per core, less the
    main process: one worker on two cores). Their results come back by value and are the
    same as a serial run's. Without ``fork``, with one worker, or with the environment
    variable ``INSDESIGN_REPORT_SERIAL`` set, nothing starts, and each analysis runs in
    the main process when asked for. :func:`stop_background` must follow, also when this
    raises (e.g. ``KeyboardInterrupt``).

    The local workers are forked at the submits with SIGINT blocked in the forking
    thread, so that a Ctrl-C in that instant cannot reach one before
    :func:`insdesign.core.interrupt.worker_init` has made it ignore SIGINT (SIGTERM alike); in
    the main process the signal is delivered once unblocked.
    """
    if os.environ.get("INSDESIGN_REPORT_SERIAL"):
        return
    try:
        ctx.get("law")           # computed once, before the fork
        eff = ctx.get("effort")
    except Exception:  # noqa: BLE001 - the sections will say why
        return
    if ctx.design.values.get("analysis.scheduler"):
        _start_on_cluster(ctx, eff)
        return
    workers = ctx.design.values.get("analysis.workers") or (os.cpu_count() or 1)
    if workers < 2 or "fork" not in mp.get_all_start_methods():
        return
    try:
        pool = ProcessPoolExecutor(max_workers=workers - 1,
                                   mp_context=mp.get_context("fork"),
                                   initializer=worker_init)
    except OSError:   # no semaphores here (e.g. no /dev/shm): compute serially
        return
    global _FORKED_CTX
    _FORKED_CTX = ctx            # the workers fork at the submits and inherit it
    ctx.pool = pool
    jobs = [(name, _run_provider, (name,)) for name in BACKGROUND]
    jobs += [(f"comparison:{name}", variant_covariance, (ctx.design, ov, name == "optimum"))
             for name, ov in _law_overrides(ctx.design).items()]
    global _SKIP
    _SKIP = mmap.mmap(-1, len(jobs))     # anonymous and shared: the workers see it
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        for i, (key, fn, args) in enumerate(jobs):
            ctx.background[key] = _Job(pool.submit(_in_worker, i, fn, *args), i)
            if i == 0 and workers == 2:   # the one worker is forked: Ctrl-C may come
                signal.pthread_sigmask(signal.SIG_SETMASK, mask)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)


def _start_on_cluster(ctx: ReportContext, eff: ReportEffort) -> None:
    """The independent analyses as jobs on the design's dask cluster."""
    from insdesign.runtime.executor import executor_for
    ex = executor_for(ctx.design)
    ctx.pool = ex
    d, lw = ctx.design, ctx.get("law")
    jobs = [("covariance", covariance_view, (d, lw, eff)),
            ("simulation", simulation_view, (d, lw, eff)),
            ("montecarlo", montecarlo_view, (d, lw, eff))]
    jobs += [(f"comparison:{name}", variant_covariance, (d, ov, name == "optimum"))
             for name, ov in _law_overrides(d).items()]
    for key, fn, args in jobs:
        # the comparison reads a bare value; the analyses come with their wall time
        job = ex.submit(fn, *args) if key.startswith("comparison:") else \
            ex.submit(_timed, fn, *args)
        ctx.background[key] = _RemoteJob(job)


def stop_background(ctx: ReportContext) -> None:
    """Stop the worker process and wait until it and the pool's thread are gone.

    Results that are still pending or running in the worker are no longer wanted (the
    report is written, or it stopped): a worker that still has work is terminated. The
    pool is then shut down with ``wait=True``. With ``wait=False`` its
    manager thread outlived this call, and at interpreter exit CPython's
    ``concurrent.futures.process._python_exit`` could write to the thread's wake-up pipe
    while the thread was closing it (an unlocked check-then-write in
    ``_ThreadWakeup.wakeup``, fixed in CPython 3.12.8 / 3.13.1, gh-125451): the
    ``Exception ignored ... OSError: [Errno 9] Bad file descriptor`` that about one
    report in 15 ended with.
    """
    global _FORKED_CTX
    _FORKED_CTX = None
    pool, ctx.pool = ctx.pool, None
    jobs, ctx.background = list(ctx.background.values()), {}
    if pool is None:
        return
    if not isinstance(pool, ProcessPoolExecutor):   # an insdesign executor (a cluster)
        pool.cancel([job.future for job in jobs if not job.done()])
        pool.close()
        return
    if not all(job.done() for job in jobs):
        _terminate_workers(pool)
    pool.shutdown(wait=True)


def _terminate_workers(pool: ProcessPoolExecutor) -> None:
    """Terminate the pool's worker processes now (SIGTERM, SIGKILL for one still alive
    after 0.5 s); the pool then breaks and its manager thread ends. A worker's own pool
    (the nonlinear Monte Carlo's) dies with it (:func:`insdesign.core.interrupt.worker_init`).
    Python 3.14 has ``ProcessPoolExecutor.terminate_workers`` for this; before it, the
    processes are the pool's ``_processes``."""
    procs = list((pool._processes or {}).values())
    terminate = getattr(pool, "terminate_workers", None)
    if terminate is not None:
        terminate()
    else:
        for proc in procs:
            proc.terminate()
    for proc in procs:
        proc.join(0.5)
        if proc.is_alive():
            proc.kill()
            proc.join(1.0)


def _covariance_of_row(ctx, name, design, overrides) -> dict | None:
    job = ctx.background.pop(f"comparison:{name}", None)
    if job is not None and not job.claim():   # running or done in the worker: wait
        try:
            return job.result()
        except Exception:  # noqa: BLE001 - a lost worker: compute it here
            pass
    # not started yet: do it here (the optimum also with the objective's alignment)
    return variant_covariance(design, overrides, perfect_alignment=name == "optimum")


def comparison(ctx: ReportContext) -> list[dict]:
    """The standard laws on the design's turntable and IMU (see :data:`COMPARISON_LAWS`).

    Each row: ``name``, ``law`` (description), ``feasible``, and why not as data:
    ``cable`` (the design check's message when the law's swing is beyond the cable, or
    the law cannot be made at all) and ``violations`` (the other exceeded limits, as
    :class:`~insdesign.models.turntable.Margin`); ``peak_torque`` [N*m], ``mean_rate`` [rad/s],
    ``swing`` [rad],
    ``horizontal_residual_abserr`` (the precision of the residual) [-],
    ``horizontal_residual_fraction`` [-] and, when the covariance analysis is available,
    ``final_horizontal_sigma`` and ``cep`` [m], with the law's budget: ``dominant``
    (source code), ``dominant_share``, ``shares`` (by source); for the optimum also
    ``final_horizontal_sigma_perfect_alignment``. A law the turntable cannot carry out is analysed
    on the same table with slip rings and unlimited torque, so that its numbers are
    still shown next to the reason.
    """
    design = ctx.design
    period = design.rotation.period if design.rotation.period is not None else 120.0
    rows = []
    for name, ov in COMPARISON_LAWS:
        if name == "sinusoidal at the J0 zero":
            ov = ["rotation.law=sinusoidal",
                  f'rotation.amplitude="{math.degrees(J0_ZERO):.6f} deg"',
                  f'rotation.period="{period:.6g} s"']
        if name == "optimum":
            opt, why = ctx.try_get("optimum")
            if opt is None:
                # "unavailable" when the design's law has no family to optimise;
                # "not_computed" when it ran and failed or found no feasible law
                key = "unavailable" if why.kind == UNAVAILABLE else "not_computed"
                rows.append({"name": name, "law": "-", key: why, "why_kind": why.kind})
                continue
            ov = list(opt["overrides"])
        row = {"name": name, "overrides": ov}
        d, lw, why = _variant(design, ov)
        if lw is None:
            row["cable"] = why
            d, lw, why2 = _variant(design, ov + ['turntable.angle_range="unlimited"'])
            if lw is None:
                row.update(law="-", feasible=False, cable=why2 or why, violations=[])
                rows.append(row)
                continue
        row["law"] = lw.describe()
        m = law_modulation(d, lw)
        row.update(horizontal_residual_fraction=m["horizontal_residual_fraction"],
                   horizontal_residual_abserr=m["abserr"]["horizontal_residual_fraction"],
                   mean_rate=m["mean_rate"], swing=m["swing"])
        load = law_load(design, lw, ctx.get("motion"))
        row["peak_torque"] = load["peak_torque"]
        over = load["violations"]
        if "cable" in row:   # the cable check already said so; keep the other limits
            over = [m for m in over if m.name != "angle_range"]
        row["violations"] = over
        row["feasible"] = not (over or "cable" in row)
        try:
            cov = _covariance_of_row(ctx, name, design, ov)
            if cov is not None:
                cov.pop("perfect_alignment_history", None)
                hist = cov.pop("objective_history", None)
                row.update(cov)
                if name == "optimum" and hist is not None:
                    # the optimiser's statistic of the same law at phase 0, from the
                    # design's alignment (the objective's own mission)
                    ob = ctx.get("rotation_problem").objective
                    ends = opt.get("ends") or ob.ends
                    sig = np.interp(ends.times, hist[0], hist[1])
                    row["objective_statistic"] = (
                        float(np.max(sig)) if ob.kind == "peak" else
                        float(cov["cep"]) if ob.kind == "final-cep" else
                        float(np.sqrt(ends.weights @ sig ** 2)))
        except Unavailable as exc:
            row["why_error"] = str(exc)
        rows.append(row)
    return rows


# ------------------------------------------------------------------ registration

def _guarded(fn):
    """``fn`` such that an error left by an interrupt (a ``KeyboardInterrupt`` caught on
    the way, numba's ``SystemError`` of an interrupted kernel) is the interrupt again,
    never an analysis failure (:func:`insdesign.core.interrupt.check`)."""
    def provider(ctx):
        try:
            return fn(ctx)
        except Exception as exc:
            check_interrupt(exc)
            raise
    provider.__name__ = getattr(fn, "__name__", "provider")
    provider.__doc__ = fn.__doc__
    return provider


def register_all(ctx: ReportContext) -> None:
    """Register every provider on ``ctx``."""
    for name, fn in {"law": law, "effort": effort, "motion": motion, "metrics": metrics,
                     "turntable": turntable, "modulation": modulation,
                     "residual_sweep": residual_sweep, "comparison": comparison,
                     "modal": modal, "covariance": covariance, "simulation": simulation,
                     "montecarlo": montecarlo, "optimum": optimum,
                     "nonlinear_montecarlo": nonlinear_montecarlo, "budget": budget,
                     "alignment": alignment,
                     "rotation_problem": rotation_problem,
                     "pareto": pareto}.items():
        ctx.register(name, _guarded(fn))

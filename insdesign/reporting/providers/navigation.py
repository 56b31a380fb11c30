"""The providers of the navigation errors over the mission: the error model's modes, the
covariance analysis, the nonlinear simulation, the Monte Carlo runs, the error budget and
the initial alignment, at the report's effort (:mod:`insdesign.reporting.effort`).

The ``*_view`` functions take the design, the law and the effort rather than the context,
so that a worker process or a cluster can run them from plain data
(:mod:`insdesign.reporting.background`).
"""

from __future__ import annotations

import math

import numpy as np

from insdesign.analyses.alignment import align
from insdesign.analyses.budget import error_budget
from insdesign.analyses.covariance import covariance_analysis
from insdesign.analyses.modal import gyro_bias_frequency_response, modal_analysis
from insdesign.analyses.montecarlo import monte_carlo, nonlinear_monte_carlo
from insdesign.analyses.simulation import simulate
from insdesign.reporting.context import NOT_REQUESTED, ReportContext, Unavailable
from insdesign.reporting.effort import ReportEffort, report_effort
from insdesign.runtime.executor import SerialExecutor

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

"""The providers of the optimisation: the problem of the design's law family, its optimum
beside the design's own law (as ``insdesign optimize`` computes it), and the best objective
against the torque limit."""

from __future__ import annotations

import math

import numpy as np

from insdesign.analyses.objective import NavigationObjective
from insdesign.models.turntable import Turntable, vehicle_torque_bounds
from insdesign.optimization import pareto_curve
from insdesign.reporting.context import ReportContext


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
    sensitivities the section words (:func:`insdesign.presentation.optimum.constraint_rows`);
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

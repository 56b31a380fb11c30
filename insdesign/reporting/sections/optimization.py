"""The optimisation section: the best law found in the design's own law family beside
the design's own law (the same computation as ``insdesign optimize``), the objective it
minimises and why, what the search evaluated (all it claims), any failed sub-solve, its
active constraints with what relaxing each buys (re-solved), and the best objective
against the torque limit."""

from __future__ import annotations

import numpy as np

from insdesign.analyses.modulation import J0_ZERO
from insdesign.core.display import VARIABLE_UNITS
from insdesign.core.format import fmt, fmt_pct
from insdesign.optimization import OPTIMAL
from insdesign.presentation.optimum import (
    STATUS_WORDS,
    alignment_text,
    certificate_text,
    constraint_rows,
    constraint_units,
    design_law_text,
    failures_text,
    objective_text,
    pareto_status_texts,
    phase_text,
    search_text,
)
from insdesign.presentation.report_command import effort_sentences
from insdesign.reporting import figures
from insdesign.reporting.context import Reason
from insdesign.reporting.document import FAIL_COLOR, NOTE_COLOR, FigureBlock, Paragraph, Table
from insdesign.reporting.sections.common import Section


def _limit_of(design, name: str, attr: str, axes) -> float:
    arr = getattr(design.turntable, attr)
    return float(arr[0 if axes[0] == "z" else 1])


def optimization_section(design, ctx) -> Section:
    """The best law found beside the design's, its active constraints, and the error
    against the torque limit.

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose ``[turntable]`` limits (``max_torque`` [N*m], ``max_rate``
        [rad/s], ``angle_range`` [rad]) the optimum's peaks and curves are set against.
    ctx : ReportContext
        The run's shared, memoised analyses
        (:class:`~insdesign.reporting.context.ReportContext`): ``"optimum"``
        (:func:`~insdesign.optimization.optimize_design`, as ``insdesign optimize``),
        ``"effort"``, ``"comparison"`` (the optimum law's covariance check),
        ``"pareto"`` (the error against the torque limit), ``"covariance"`` and, when
        registered, ``"trade"`` (the trade chart); each missing one is said on the page.

    Returns
    -------
    Section
        Key ``"optimization"``: the optimum's table, its constraints and what relaxing
        each is worth, the law and Pareto figures, and the numbers (``optimum_objective``
        [m], ``pareto_torque_limit`` [N*m], ...).
    """
    s = Section("optimization", "Optimisation of the rotation law")
    opt, reason = ctx.try_get("optimum")
    if opt is None:
        s.missing("the constrained optimum", reason)
    else:
        res = opt["result"]
        unit = opt["objective_unit"]
        eff, _ = ctx.try_get("effort")
        notes = [] if eff is None else effort_sentences(eff, "optimisation")
        intro = (["The free-form periodic law of this design's rotation axis that "
                  "minimises the objective (from the error model (5)-(8) with this IMU's "
                  "errors), subject to the turntable's torque, rate, power and "
                  "angle-range limits with the vehicle's manoeuvres in the torque, by "
                  "IPOPT (CasADi) from the best sinusoid on the same limits; a local "
                  "optimum, with no certificate. The objective assumes a perfect initial "
                  "alignment (it starts the error model from zero); 'The initial "
                  "alignment' shows what the design's alignment adds."]
                 if res.family == "freeform" else None)
        s.blocks.append(Paragraph(" ".join(intro + notes) if intro else " ".join([
            f"The parameters of this design's own law family, {opt['label']}, that "
            f"minimise the objective (from the error model (5)-(8) with this IMU's "
            f"errors: biases, Gauss-Markov instability, noise, scale factor and its "
            f"asymmetry, misalignment), subject to the turntable's torque, rate, power and "
            f"angle-range limits, with the vehicle's manoeuvres in the torque: a global "
            f"scan, its zoom and IPOPT (CasADi Opti), with the design's own law as a "
            f"candidate, so the result is never worse than it. This is the computation "
            f"of 'insdesign optimize' on the same design, at the same effort. "
            + alignment_text(opt.get("objective_settings", {}))
            + f" The paper's amplitude, the first zero of J0, is "
            f"{fmt(J0_ZERO, 'deg', 5)}."] + notes)))
        st = opt.get("objective_settings", {})
        pv = np.asarray(opt.get("phase_values", []), float)
        s.blocks.append(Paragraph("Search: " + search_text(res, opt.get("effort")) + "."))
        own = getattr(res, "design_law", None) or {}
        s.blocks.append(Paragraph(design_law_text(res)[0].upper()
                                  + design_law_text(res)[1:] + "."))
        if own:
            s.numbers["design_law_label"] = own.get("label")
            s.numbers["design_law_feasible"] = bool(own.get("feasible"))
            if own.get("objective") is not None and np.isfinite(own["objective"]):
                s.put("design_law_objective", float(own["objective"]), unit)
                if own.get("feasible"):
                    s.put("optimum_improvement", float(own["objective"] - opt["objective"]),
                          unit)
        s.put("search_evaluations", int((res.get("search") or {}).get("evaluations", 0)),
              "1")
        fails = failures_text(res)
        s.numbers["failed_subsolves"] = fails
        if fails:
            s.blocks.append(Paragraph("Failed sub-solves (listed, none dropped): "
                                      + "; ".join(fails) + ".", size=8.5,
                                      color=NOTE_COLOR))
        s.blocks.append(Paragraph(
            "Objective: " + objective_text(opt["objective_kind"], opt["objective_window"])
            + " (design key analysis.objective). " + phase_text(st, pv)))
        if st:
            s.numbers["objective_alignment"] = st.get("alignment")
            s.numbers["objective_alignment_rotation"] = st.get("alignment_rotation")
            s.put("objective_phases", int(st.get("phases", 1)), "1")
            s.numbers["objective_phase_statistic"] = st.get("phase_statistic")
        if pv.size:
            s.put("optimum_phase_values", pv, unit)
            s.put("optimum_phase_offsets", np.asarray(opt["phase_offsets"], float), "s")
        s.numbers["optimum_family"] = opt["label"]
        s.numbers["objective_kind"] = opt["objective_kind"]
        s.put("objective_window", float(opt["objective_window"]), "1")
        rows = []
        for k, v in opt["x"].items():
            if isinstance(v, str):
                rows.append([k, v, ""])
                s.numbers[f"optimum_{k}"] = v
                continue
            du = VARIABLE_UNITS.get(k, "1")
            s.put(f"optimum_{k}", float(v), {"deg": "rad", "deg/s": "rad/s",
                                             "deg/s^2": "rad/s^2"}.get(du, du))
            note = (f"{fmt(v - J0_ZERO, 'deg', 3)} from the J0 zero"
                    if k in ("amplitude", "outer_amplitude") else "")
            rows.append([k, fmt(v, du) if du != "1" else fmt(v, "1", 3), note])
        s.put("optimum_objective", float(opt["objective"]), unit)
        s.put("optimum_peak_torque", float(opt["peak_torque"]), "N*m")
        s.put("optimum_peak_rate", float(opt["peak_rate"]), "rad/s")
        s.put("optimum_mean_rate", float(opt["mean_rate"]), "rad/s")
        s.put("optimum_swing", float(opt["swing"]), "rad")
        s.put("optimum_margin", float(opt["margin"]), "1")
        s.numbers["optimum_status"] = opt["status"]
        s.put("optimum_code", int(opt["code"]), "1")
        s.numbers["active_constraints"] = list(opt["active_constraints"])
        axes = list(res.axes)
        rows += [[f"objective ({opt['objective_kind']})", fmt(opt["objective"], unit),
                  fmt(opt["objective"], "nmi")],
                 ["peak torque (period and manoeuvres)", fmt(opt["peak_torque"], "N*m"),
                  f"limit {fmt(_limit_of(design, 'torque', 'max_torque', axes), 'N*m')}"],
                 ["peak rate", fmt(opt["peak_rate"], "deg/s"),
                  f"limit {fmt(_limit_of(design, 'rate', 'max_rate', axes), 'deg/s')}"],
                 ["mean rate", fmt(opt["mean_rate"], "deg/s"), ""],
                 ["swing", fmt(opt["swing"], "deg"),
                  f"allowed {fmt(_limit_of(design, 'swing', 'angle_range', axes), 'deg')}"],
                 ["smallest margin", fmt_pct(opt["margin"]), ""],
                 ["status", f"{opt['code']}: {STATUS_WORDS.get(opt['code'], '')}",
                  f"IPOPT {opt['status'] or 'not run'}, {opt['iterations']} iterations"]]
        own = getattr(res, "design_law", None) or {}
        if own and own.get("objective") is not None and np.isfinite(own["objective"]):
            rows.append([f"the design's own law ({own['label']})",
                         fmt(own["objective"], unit),
                         "feasible; the same objective" if own.get("feasible") else
                         f"not a candidate: {own.get('why', '')}"])
        cert = opt["certificate"]
        if cert:
            s.put("certificate_best", float(cert["best"]), unit)
            s.put("certificate_gap", float(cert["gap"]), "1")
            s.put("certificate_points", int(cert["points"]), "1")
            rows.append(["dense check grid", fmt(cert["best"], unit),
                         f"gap {fmt_pct(cert['gap'], 2)} over {cert['points']} points"])
        comp = ctx.try_get("comparison")[0]
        row = next((r for r in comp or [] if r.get("name") == "optimum"
                    and r.get("final_horizontal_sigma") is not None), None)
        if row is not None:
            check = s.put("optimum_covariance_check", float(row["objective_statistic"]),
                          "m")
            s.put("optimum_covariance_final", float(row["final_horizontal_sigma"]), "m")
            # the check is the mission of phase 0 (offset 0), the objective's first phase
            ref = float(pv[0]) if pv.size else float(opt["objective"])
            diff = ref - check
            if check != 0:
                rel = s.put("optimum_objective_vs_covariance", diff / check, "1")
                note = f"objective differs by {fmt_pct(rel, 2)}"
            else:   # an IMU without errors: no relative difference to a zero sigma
                s.put("optimum_objective_minus_covariance", diff, "m")
                note = ("both zero" if diff == 0
                        else f"objective differs by {fmt(diff, 'm')}")
            rows.append(["the same law and statistic at phase 0, full covariance analysis "
                         "(8) from the design's alignment",
                         fmt(check, "m"), note])
            rows.append(["the same law: horizontal sigma at mission end (covariance, this "
                         "design's alignment)",
                         fmt(row["final_horizontal_sigma"], "m"),
                         fmt(row["final_horizontal_sigma"], "nmi")])
        s.blocks.append(Table(["quantity", "value", "note"], rows, widths=[3.6, 1.6, 2.6],
                              caption=f"The optimum of the {opt['label']} law on this "
                                      f"turntable.", align=["l", "r", "l"]))
        if cert:
            s.blocks.append(Paragraph(certificate_text(res), size=8.5))
        ff = opt.get("freeform")
        if ff is not None:
            _freeform_blocks(s, ff, unit)
        cv = opt["curves"]
        if cv is not None:
            idx = [0 if a == "z" else 1 for a in cv["axes"]]
            tab = design.turntable
            limits = {"angle": [np.degrees(float(tab.angle_range[i]) / 2) for i in idx],
                      "rate": [np.degrees(float(tab.max_rate[i])) for i in idx],
                      "torque": [float(tab.max_torque[i]) for i in idx]}
            s.blocks.append(FigureBlock(
                figures.law_panels(cv["t"], np.degrees(cv["angle"]), np.degrees(cv["rate"]),
                                   cv["torque"], limits, cv["axes"], torque_band=cv["band"]),
                height=5.0,
                caption=f"The optimum {opt['label']} law against the turntable limits: "
                        f"torque on a still vehicle, dotted with the bound of the vehicle's "
                        f"terms at the worst manoeuvre (the torque constraint); where the "
                        f"dotted peak meets the limit line the torque limit binds"
                        + (" (active here)" if any(c.partition(":")[0] == "torque"
                                                   for c in opt["active_constraints"])
                           else "") + "."))
        if opt["code"] != OPTIMAL:      # the solver's own account of its status
            s.blocks.append(Paragraph(
                f"Optimiser: {opt['message']}.", size=8.5,
                color=NOTE_COLOR if opt["success"] else FAIL_COLOR))
        if opt["options"]:
            parts = []
            for name, o in opt["options"].items():
                parts.append(f"{name} {fmt(o['objective'], unit)}" if "objective" in o
                             else f"{name} infeasible on this turntable")
            s.numbers["schemes"] = {k: o.get("objective") for k, o in opt["options"].items()}
            s.blocks.append(Paragraph("Schemes compared (each at its own optimum): "
                                      + "; ".join(parts) + "."))
        act = constraint_rows(res, opt["relaxed"])
        s.numbers["constraints"] = act
        s.units["constraints"] = constraint_units([r["name"] for r in act])
        s.numbers["relaxed"] = [dict(r) for r in opt["relaxed"]]
        s.blocks.append(Paragraph("Active constraints: "
                                  + (", ".join(opt["active_constraints"]) or
                                     "none (the optimum is interior: the turntable limits "
                                     "do not bind)") + "."))
        if act:
            s.blocks.append(Table(["constraint", "active", "what relaxing it is worth"],
                                  [[c["name"], "yes" if c["active"] else "no", c["worth"]]
                                   for c in act], widths=[1.6, 0.8, 5.6],
                                  caption="Constraints at the optimum: what relaxing an "
                                          "active limit buys is re-solved at the relaxed "
                                          "value (the IPOPT multiplier's first order "
                                          "beside it).", align=["l", "l", "l"]))
    _trade_chart(s, ctx)
    par, r2 = ctx.try_get("pareto")
    if par is None:
        s.missing("the error-against-torque-limit curve", r2)
    else:
        obj = np.asarray(par["objective"], float)
        s.put("pareto_torque_limit", np.asarray(par["torque_limit"]), "N*m")
        s.put("pareto_objective", obj, par["unit"])
        status = s.numbers["pareto_status"] = pareto_status_texts(par["curve"])
        ok = np.isfinite(obj)
        hl = []
        cov, _ = ctx.try_get("covariance")
        if cov is not None:
            hl.append((cov["final_horizontal_sigma"] / 1852.0,
                       "this design's law (sigma at mission end)"))
        if not ok.any():
            s.missing("the error-against-torque-limit curve", Reason(
                f"IPOPT gave no finite objective at any of the {len(obj)} torque limits "
                f"(status {', '.join(sorted(set(status)))})"))
            return s
        s.blocks.append(FigureBlock(
            figures.xy_curve(np.asarray(par["torque_limit"])[ok],
                             {f"best {par['label']} law": obj[ok] / 1852.0},
                             "torque limit [N*m]", "best objective [nmi]", markers=True,
                             logx=True,
                             vlines=[(float(design.turntable.max_torque[0]),
                                      "this turntable")], hlines=hl),
            height=3.3, caption="Best achievable objective against the torque limit of "
                                "this turntable (Pareto curve; each point starts from the "
                                "previous optimum and keeps it when its own solve ends "
                                "worse, so the curve can only improve as the limit is "
                                "relaxed), with this design's law for reference; where "
                                "the curve is flat the torque limit does not bind."))
        bad = [(t, st) for t, st, o in zip(par["torque_limit"], status, obj)
               if not np.isfinite(o)]
        for t, st in bad:
            s.blocks.append(Paragraph(f"torque limit {fmt(t, 'N*m')}: {st}", size=8,
                                      color=FAIL_COLOR))
    return s


def _freeform_blocks(s: Section, ff: dict, unit: str) -> None:
    """The free-form law beside the best sinusoid on the same limits, and its checks."""
    sin, mesh = ff["sinusoid"], ff["mesh"]
    s.put("freeform_objective", float(ff["objective"]), unit)
    s.put("freeform_sinusoid_objective", float(sin["objective"]), unit)
    s.put("freeform_gain", float(ff["gain"]), unit)
    s.put("freeform_period", float(ff["period"]), "s")
    s.put("freeform_knot_angles", np.asarray(ff["knot_angles"], float), "rad")
    text = (f"The law is free-form: the periodic cubic spline through {ff['knots']} knot "
            f"angles on axis {ff['axis']} (rotation.sample_angles) that minimises the "
            f"objective itself, by IPOPT on the error model with exact (automatic) "
            f"derivatives, under the same limits, started from the best sinusoid "
            f"(amplitude {fmt(sin['amplitude'], 'deg')}, period {fmt(sin['period'], 's')}, "
            f"{fmt(sin['objective'], unit)}). It gains {fmt(ff['gain'], unit)} "
            f"({fmt_pct(ff['gain_fraction'], 2)}) over that sinusoid.")
    if "objective_half_step" in mesh:
        half_gain = mesh["sinusoid_half_step"] - mesh["objective_half_step"]
        s.put("freeform_gain_half_step", float(half_gain), unit)
        text += (f" On a grid of half the step ({fmt(mesh['step'], 's')}) the free-form law "
                 f"gives {fmt(mesh['objective_half_step'], unit)} and the sinusoid "
                 f"{fmt(mesh['sinusoid_half_step'], unit)}, a gain of "
                 f"{fmt(half_gain, unit)}")
        rel = mesh["objective_half_step"] / ff["objective"] - 1 if ff["objective"] else 0.0
        text += (f": the objective's step resolves this law to {fmt_pct(abs(rel), 2)}, so "
                 f"the gain is uncertain by about that much (a finer "
                 f"analysis.covariance_step resolves it)." if abs(rel) > 1e-3 else ".")
    text += (f" Its peak torque is {fmt(mesh['peak_torque_check'], 'N*m')} on "
             f"{mesh['check_samples']} samples of the period and the manoeuvres, and "
             f"{fmt(mesh['peak_torque_refined'], 'N*m')} on {mesh['refined_samples']}.")
    s.blocks.append(Paragraph(text))


def _trade_chart(s: Section, ctx) -> None:
    """The trade chart of every family (:func:`insdesign.optimization.trade_plot.plot_trade`)
    when the report has a trade table (an analysis named ``trade``)."""
    if "trade" not in getattr(ctx, "_providers", {}):
        return
    trade, _ = ctx.try_get("trade")
    table = trade.get("result") if isinstance(trade, dict) else trade
    if table is None or not getattr(table, "rows", None):
        return
    from insdesign.optimization.trade_plot import plot_trade

    def draw(fig, rect):
        x0, y0, w, h = rect                  # room on the left for the family names
        ax = fig.add_axes([x0 + 0.22 * w, y0 + 0.18 * h, 0.78 * w, 0.74 * h])
        plot_trade(table, ax=ax)
    s.blocks.append(FigureBlock(draw, height=1.6 + 0.3 * len(table.rows), caption=(
        "Trade of the rotation-law families on this turntable: each family's optimum "
        "objective (lower is better), the limits that bind at the optimum written at the "
        "bar's end, the families with no optimum (infeasible, not applicable) at the "
        "bottom, and this design's own law as the dashed line.")))

"""The optimisation section: the certified optimum of the design's own law family, the
objective it minimises and why, its active constraints with what relaxing each buys
(re-solved), and the best objective against the torque limit."""

from __future__ import annotations

import numpy as np

from ...modulation import J0_ZERO
from ...optimization import OPTIMAL
from ...presentation.display import VARIABLE_UNITS
from ...presentation.format import fmt, fmt_pct
from ...presentation.optimum import (certificate_text, constraint_rows, objective_text,
                                     pareto_status_texts)
from ...presentation.report import effort_sentences
from .. import figures
from ..context import Reason
from ..document import FAIL_COLOR, NOTE_COLOR, FigureBlock, Paragraph, Table
from .common import Section


def _limit_of(design, name: str, attr: str, axes) -> float:
    arr = getattr(design.turntable, attr)
    return float(arr[0 if axes[0] == "z" else 1])


def optimization_section(design, ctx) -> Section:
    """The certified optimum, its active constraints, and error against torque limit."""
    s = Section("optimization", "Optimisation of the rotation law")
    opt, reason = ctx.try_get("optimum")
    if opt is None:
        s.missing("the constrained optimum", reason)
    else:
        res = opt["result"]
        unit = opt["objective_unit"]
        eff, _ = ctx.try_get("effort")
        notes = [] if eff is None else effort_sentences(eff, "optimisation")
        s.blocks.append(Paragraph(" ".join([
            f"The parameters of this design's own law family, {opt['label']}, that "
            f"minimise the objective (from the error model (5)-(8) with this IMU's "
            f"errors: biases, Gauss-Markov instability, noise, scale factor and its "
            f"asymmetry, misalignment), subject to the turntable's torque, rate, power and "
            f"angle-range limits, with the vehicle's manoeuvres in the torque: a global "
            f"scan and IPOPT (CasADi Opti), checked against a dense grid on the same "
            f"objective (the certificate). The objective assumes a perfect initial "
            f"alignment (it starts the error model from zero); 'The initial alignment' "
            f"shows what the design's alignment adds. The paper's amplitude, the first "
            f"zero of J0, is {fmt(J0_ZERO, 'deg', 5)}."] + notes)))
        s.blocks.append(Paragraph(
            "Objective: " + objective_text(opt["objective_kind"], opt["objective_window"])
            + " (design key analysis.objective)."))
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
                 ["solver status", opt["status"] or "not run",
                  f"{opt['iterations']} iterations"]]
        cert = opt["certificate"]
        if cert:
            s.put("certificate_best", float(cert["best"]), unit)
            s.put("certificate_gap", float(cert["gap"]), "1")
            s.put("certificate_points", int(cert["points"]), "1")
            rows.append(["dense grid (certificate)", fmt(cert["best"], unit),
                         f"gap {fmt_pct(cert['gap'], 2)} over {cert['points']} points"])
        comp = ctx.try_get("comparison")[0]
        row = next((r for r in comp or [] if r.get("name") == "optimum"
                    and r.get("final_horizontal_sigma") is not None), None)
        if row is not None:
            check = s.put("optimum_covariance_check", float(row["objective_statistic"]),
                          "m")
            s.put("optimum_covariance_final", float(row["final_horizontal_sigma"]), "m")
            diff = float(opt["objective"]) - check
            if check != 0:
                rel = s.put("optimum_objective_vs_covariance", diff / check, "1")
                note = f"objective differs by {fmt_pct(rel, 2)}"
            else:   # an IMU without errors: no relative difference to a zero sigma
                s.put("optimum_objective_minus_covariance", diff, "m")
                note = ("both zero" if diff == 0
                        else f"objective differs by {fmt(diff, 'm')}")
            rows.append(["the same law and statistic, full covariance analysis (8), perfect "
                         "alignment (the objective's assumption)",
                         fmt(check, "m"), note])
            rows.append(["the same law: horizontal sigma at mission end (covariance, this "
                         "design's alignment)",
                         fmt(row["final_horizontal_sigma"], "m"),
                         fmt(row["final_horizontal_sigma"], "nmi")])
        s.blocks.append(Table(["quantity", "value", "note"], rows, widths=[3.6, 1.6, 2.6],
                              caption=f"The optimum of the {opt['label']} law on this "
                                      f"turntable.", align=["l", "r", "l"]))
        s.blocks.append(Paragraph(certificate_text(res), size=8.5))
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


def _trade_chart(s: Section, ctx) -> None:
    """The trade chart of every family (:func:`insdesign.presentation.plotting.plot_trade`)
    when the report has a trade table (an analysis named ``trade``)."""
    if "trade" not in getattr(ctx, "_providers", {}):
        return
    trade, _ = ctx.try_get("trade")
    table = trade.get("result") if isinstance(trade, dict) else trade
    if table is None or not getattr(table, "rows", None):
        return
    from ...presentation.plotting import plot_trade

    def draw(fig, rect):
        x0, y0, w, h = rect                  # room on the left for the family names
        ax = fig.add_axes([x0 + 0.22 * w, y0 + 0.18 * h, 0.78 * w, 0.74 * h])
        plot_trade(table, ax=ax)
    s.blocks.append(FigureBlock(draw, height=1.6 + 0.3 * len(table.rows), caption=(
        "Trade of the rotation-law families on this turntable: each family's optimum "
        "objective (lower is better), the limits that bind at the optimum written at the "
        "bar's end, the families with no optimum (infeasible, not applicable) at the "
        "bottom, and this design's own law as the dashed line.")))

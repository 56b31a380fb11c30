"""Words and tables about the optimiser's results (:mod:`insdesign.optimization`).

"What relaxing a limit buys" is made here, once, from numbers: the re-solve at the
relaxed limit (:func:`insdesign.optimization.relaxed_solve`; :func:`relaxed_text`) and, beside
it, the first-order sensitivity ``d objective / d limit`` of IPOPT's multipliers
(:func:`relaxing_text`):

* :func:`relaxed_text` - ``"another 0.1 N*m of torque lowers the objective by 35.4 m
  (re-solved; first order 36.0 m)"``;
* :func:`relaxing_text` - one limit, first order: ``"another 0.1 N*m of torque would
  lower the objective by 35.4 m (d objective / d limit = -354 m per N*m)"``;
* :func:`relaxing_buys` - that sentence for each active limit (the CLI's ``buys``);
* :func:`constraint_rows` - one row per limit and active bound, with ``worth``, for the
  report's constraint table.

Also :func:`status_text` (the status line), :func:`certificate_text`,
:func:`optimum_text` (the ``insdesign optimize`` table), :func:`optimize_json` (its
``--json``), :func:`trade_text` and :func:`trade_json` (``--family all``),
:func:`objective_text` (which statistic, and why) and :func:`pareto_status_texts` (one
word or sentence per point of a :class:`~insdesign.optimization.ParetoCurve`).
"""

from __future__ import annotations

import math
from typing import Any

from .display import PEAK_UNITS, VARIABLE_UNITS, si_unit
from .format import fmt, number
from .limits import LIMITS, infeasibility_message

#: Status code of a point where no law meets the limits (insdesign.optimization.INFEASIBLE).
_INFEASIBLE = -4

#: Why each objective statistic, in words (``analysis.objective``).
OBJECTIVE_WHY = {
    "end-window": "the final horizontal sigma averaged over an uncertain end time (the "
                  "last {window} of the mission): it does not hinge on one instant, so "
                  "the law is not tuned to the table's phase at the mission end",
    "final": "the horizontal sigma at the mission end (one instant: the optimum period "
             "can hinge on the table's phase at that instant)",
    "mission-rms": "the RMS of the horizontal sigma over the whole mission",
}


def _limit(name: str):
    """The :class:`~.limits.Limit` of a constraint name (``"torque"``, ``"rate:x"``)
    and the axis suffix (``""`` or ``" (axis x)"``)."""
    base, _, axis = name.partition(":")
    return LIMITS[base], (f" (axis {axis})" if axis else "")


def objective_text(kind: str, window: float) -> str:
    """Which statistic of the horizontal sigma the optimiser minimises, and why."""
    return f"{kind}: " + OBJECTIVE_WHY[kind].format(window=f"{number(100 * window, 'g')}%")


def relaxing_text(name: str, sensitivity: float) -> str:
    """What another step of limit ``name`` buys, to first order.

    Parameters
    ----------
    name : str
        A constraint name (``"torque"``, ``"torque:x"``), its limit in
        :data:`.limits.LIMITS`.
    sensitivity : float
        ``d objective / d limit`` [m per SI unit of the limit].
    """
    lim, where = _limit(name)
    per_unit = sensitivity * lim.scale                    # m per display unit
    gain = -per_unit * lim.step                           # objective decrease [m]
    step = f"another {number(lim.step, 'g')} {lim.unit} of {lim.noun}{where}"
    if gain == 0:
        return f"{step} would not change the objective (zero multiplier)"
    verb = "lower" if gain > 0 else "raise"
    return (f"{step} would {verb} the objective by {number(abs(gain), '.3g')} m "
            f"(d objective / d limit = {number(per_unit, '+.3g')} m per {lim.unit})")


def relaxed_text(rec: dict) -> str:
    """What relaxing a limit by its step buys, re-solved (a record of
    :func:`insdesign.optimization.relaxed_solve`)."""
    lim, where = _limit(rec["limit"])
    step = (rec["relaxed"] - rec["value"]) / lim.scale
    head = f"another {number(step, 'g')} {lim.unit} of {lim.noun}{where}"
    gain = rec["gain"]
    if gain <= 0:
        return f"{head} does not lower the objective (re-solved)"
    return (f"{head} lowers the objective by {number(gain, '.3g')} m (re-solved; first "
            f"order {number(rec['first_order'], '.3g')} m)")


def relaxing_buys(opt: Any) -> list[str]:
    """:func:`relaxing_text` for each active limit of ``opt`` (a RotationOptimum)."""
    return [relaxing_text(name, opt.sensitivity[name]) for name in opt.active_constraints
            if name in opt.sensitivity]


def constraint_rows(opt: Any, relaxed: list | None = None) -> list[dict]:
    """One row per turntable limit, and one per active bound of the search box.

    Each row: ``name``, ``active`` (bool), ``sensitivity`` (``d objective / d limit`` [m
    per SI unit], None for a limit the turntable does not have or a bound) and ``worth``
    (what relaxing it is worth, in words: re-solved where ``relaxed`` has it).
    """
    rows = []
    done = {r["limit"]: r for r in (relaxed or [])}
    names = []
    for base in LIMITS:
        mine = sorted(n for n in opt.sensitivity if n.partition(":")[0] == base)
        names += mine or [base]
    for name in names:
        lim, _ = _limit(name)
        sens = opt.sensitivity.get(name)
        active = name in opt.active_constraints
        if sens is None:
            worth = "no such limit on this turntable"
        elif not active:
            worth = (f"not active: relaxing it gains nothing at this optimum "
                     f"(d objective / d limit = {number(sens * lim.scale, '+.2g')} m per "
                     f"{lim.unit})")
        elif name in done:
            worth = relaxed_text(done[name])
        else:
            worth = relaxing_text(name, sens)
        rows.append({"name": name, "active": active, "sensitivity": sens, "worth": worth})
    for name in opt.active_constraints:
        if name.partition(":")[0] not in LIMITS:
            rows.append({"name": name, "active": True, "sensitivity": None,
                         "worth": "a bound of the search box (not a turntable limit)"})
    return rows


def status_text(opt: Any) -> str:
    """IPOPT's status and the solver's message: ``"Solve_Succeeded (optimum found)"``."""
    return f"{opt.solver_status} ({opt.message})" if opt.solver_status else opt.message


def certificate_text(opt: Any) -> str:
    """The certificate in words: the gap to the dense grid on the same objective."""
    c = getattr(opt, "certificate", None)
    if not c and getattr(opt, "family", "") == "freeform":
        return ("certificate: none (a local optimum of the free-form NLP, started from the "
                "best sinusoid, which it never does worse than)")
    if not c:
        return "certificate: not computed (--no-certify)"
    if not c["feasible"]:
        return "certificate: no point of the dense grid meets the limits"
    gap = 100 * c["gap"]
    rel = ("below the grid's best" if gap < 0 else "within" if c["gap"] <= c["tolerance"]
           else "ABOVE the tolerance of")
    return (f"certificate: dense grid of {c['points']} points ({c['feasible']} feasible), "
            f"best {number(c['best'], '.5g')} m; the optimum is {number(gap, '+.2f')}% "
            f"from it ({rel} {number(100 * c['tolerance'], 'g')}%)"
            if rel.startswith("ABOVE") or rel == "within" else
            f"certificate: dense grid of {c['points']} points ({c['feasible']} feasible), "
            f"best {number(c['best'], '.5g')} m; the optimum is {number(gap, '+.2f')}% "
            f"from it (below the grid's best)")


def _x_text(x: dict, sep: str = ", ") -> str:
    out = []
    for k, v in x.items():
        if isinstance(v, str):
            out.append(f"{k} {v}")
            continue
        unit = VARIABLE_UNITS.get(k, "1")
        out.append(f"{k} {number(v, '.4g', unit)}" + ("" if unit == "1" else f" {unit}"))
    return sep.join(out)


def optimum_text(opt: Any, relaxed: list | None = None) -> list[str]:
    """The optimum as a table with units (lines), as ``insdesign optimize`` prints it."""
    lines = [f"optimum of the {opt.label} law: {status_text(opt)}"]
    for k, v in opt.x.items():
        if isinstance(v, str):
            lines.append(f"  {k:<14} {v:>12}")
            continue
        unit = VARIABLE_UNITS.get(k, "1")
        lines.append(f"  {k:<14} {number(v, '12.5g', unit)}"
                     + ("" if unit == "1" else f" {unit}"))
    lines.append(f"  {'objective':<14} {number(opt.objective, '12.5g')} "
                 f"{opt.objective_unit}  ({objective_text(opt.objective_kind, opt.objective_window)})")
    for k in ("torque", "rate", "power", "swing", "mean_rate"):
        label = f"peak {k:<9}" if k in ("torque", "rate", "power") else f"{k:<14}"
        lines.append(f"  {label} {number(opt.peaks[k], '12.5g', PEAK_UNITS[k])} "
                     f"{PEAK_UNITS[k]}")
    lines.append(f"  {'margin':<14} {number(100 * opt.peaks['margin'], '12.3g')} %  "
                 f"(smallest, over a period and the mission's manoeuvres)")
    lines.append("  active constraints: " + (", ".join(opt.active_constraints) or "none"))
    done = {r["limit"] for r in (relaxed or [])}
    lines += [f"  {relaxed_text(r)}" for r in (relaxed or [])]
    lines += [f"  {relaxing_text(n, opt.sensitivity[n])}" for n in opt.active_constraints
              if n in opt.sensitivity and n not in done]
    lines.append(f"  {certificate_text(opt)}")
    if getattr(opt, "options", None):
        parts = []
        for name, o in opt.options.items():
            parts.append(f"{name} {number(o['objective'], '.5g')} m" if "objective" in o
                         else f"{name} infeasible")
        lines.append("  schemes compared: " + "; ".join(parts))
    return lines


def optimize_text(opt: Any, paper_amplitude: float, current: float | None,
                  relaxed: list | None = None) -> str:
    """The text of ``insdesign optimize``: the optimum, the paper's amplitude (for the
    sinusoid) and the design's own law on the same objective."""
    lines = optimum_text(opt, relaxed)
    if "amplitude" in opt.x:
        lines.append(f"  paper amplitude (J0 zero, eq. 13): {fmt(paper_amplitude, 'deg', 5)}; "
                     f"optimum differs by "
                     f"{number(opt.x['amplitude'] - paper_amplitude, '+.2f', 'deg')} deg")
    if current is not None:
        diff = 100 * (opt.objective / current - 1) if current > 0 else math.nan
        lines.append(f"  the design's own law gives {number(current, '.5g')} m on the same "
                     f"objective (the optimum is {number(diff, '+.2f')}%)")
    return "\n".join(lines)


def _x_units(x: dict) -> dict:
    return {k: si_unit(VARIABLE_UNITS.get(k, "1")) for k, v in x.items()
            if not isinstance(v, str)}


def _limit_units(names, per: str = "") -> dict:
    return {n: (f"m/({si_unit(_limit(n)[0].unit)})" if per else si_unit(_limit(n)[0].unit))
            for n in names}


_PEAK_SI = {"torque": "N*m", "rate": "rad/s", "power": "W", "swing": "rad",
            "mean_rate": "rad/s", "margin": "1"}


def optimum_units(opt: Any) -> dict:
    """The units map of :func:`optimum_json` (SI unit expressions, nested as the keys)."""
    per_axis = {ax: {"torque": "N*m", "rate": "rad/s", "power": "W", "angle_range": "rad"}
                for ax in opt.peaks.get("per_axis", {})}
    out = {"x": _x_units(opt.x), "objective": "m", "objective_window": "1",
           "sensitivity": _limit_units(opt.sensitivity, per="m"),
           "constraint_peaks": _limit_units(opt.constraint_peaks),
           "peaks": dict(_PEAK_SI, per_axis=per_axis), "peak_torque": "N*m",
           "peak_rate": "rad/s",
           "relaxed": {"value": "1", "relaxed": "1", "objective": "m", "gain": "m",
                       "first_order": "m"},
           "starts": {"start_objective": "m", "objective": "m"},
           "options": {name: {"objective": "m", "x": _x_units(o.get("x", {}))}
                       for name, o in (opt.options or {}).items()}}
    if opt.certificate:
        out["certificate"] = {"best": "m", "gap": "1", "tolerance": "1", "time": "s",
                              "best_x": _x_units(opt.certificate.get("best_x", {}))}
    return out


def optimum_json(opt: Any, relaxed: list | None = None) -> dict:
    """The JSON of one optimum (SI, with ``units``); a relaxed limit's ``value`` and
    ``relaxed`` are in the limit's SI unit (``sensitivity``'s denominator)."""
    return {
        "family": opt.family, "label": opt.label, "option": opt.option,
        "isolated": bool(opt.isolated), "axes": list(opt.axes), "x": opt.x,
        "objective": opt.objective, "objective_kind": opt.objective_kind,
        "objective_window": opt.objective_window,
        "status": opt.status, "solver_status": opt.solver_status,
        "success": bool(opt.success), "message": opt.message,
        "active_constraints": opt.active_constraints, "sensitivity": opt.sensitivity,
        "constraint_peaks": opt.constraint_peaks, "peaks": opt.peaks,
        "peak_torque": opt.peaks["torque"], "peak_rate": opt.peaks["rate"],
        "buys": relaxing_buys(opt),
        "relaxed": relaxed or [], "relaxed_text": [relaxed_text(r) for r in relaxed or []],
        "certificate": opt.certificate, "options": opt.options, "starts": opt.starts,
        "units": optimum_units(opt),
    }


def optimize_json(opt: Any, paper_amplitude: float, current: float | None,
                  breakdown: dict, relaxed: list | None = None) -> dict:
    """The body of ``insdesign optimize --json`` for one family (SI, with ``units``; the
    design's identity is the envelope's, :mod:`.envelope`)."""
    out = optimum_json(opt, relaxed)
    out.update({"paper_amplitude": paper_amplitude, "design_law_objective": current,
                "breakdown": breakdown,
                "objective_text": objective_text(opt.objective_kind, opt.objective_window)})
    out["units"].update({"paper_amplitude": "rad", "design_law_objective": "m",
                         "breakdown": {k: "m" for k in breakdown}})
    return out


def _row_cells(r: Any) -> list[str]:
    res = r.result
    if res is None:
        why = (infeasibility_message(r.infeasibility) if r.infeasibility is not None
               else r.unavailable)
        return [r.label, "-", "-", "-", "-", "-", "-", "infeasible: " + why
                if r.infeasibility is not None else "n/a: " + why]
    c = res.certificate
    gap = number(100 * c["gap"], "+.2f") + "%" if c and c.get("feasible") else "-"
    top = sorted(r.budget.items(), key=lambda kv: -kv[1])[:2]
    budget = ", ".join(f"{k} {number(v, '.3g')}" for k, v in top)
    return [res.label, number(res.objective, ".5g"),
            number(res.peaks["torque"], ".3g"),
            number(res.peaks["rate"], ".3g", "deg/s"),
            number(res.peaks["swing"], ".4g", "deg"),
            number(100 * res.peaks["margin"], ".3g"), gap,
            f"{res.status} {'ok' if res.success else 'FAILED'}; {budget}"]


def trade_text(table: Any) -> str:
    """The trade table of ``insdesign optimize --family all``."""
    head = ["family", "sigma [m]", "torque [N*m]", "rate [deg/s]", "swing [deg]",
            "margin [%]", "gap", "status; largest budget terms [m]"]
    rows = [head] + [_row_cells(r) for r in table.rows]
    width = [max(len(row[i]) for row in rows) for i in range(len(head) - 1)]
    lines = [f"trade table, objective {objective_text(table.objective_kind, table.objective_window)}"]
    for row in rows:
        lines.append("  " + "  ".join(c.ljust(w) for c, w in zip(row, width)) + "  " + row[-1])
    best = table.best()
    if best is not None:
        lines.append(f"  best: {best.label}, {number(best.objective, '.5g')} m")
    if table.design_law_objective is not None:
        lines.append(f"  the design's own law: {number(table.design_law_objective, '.5g')} m")
    iso = {r.family: r for r in table.rows if r.isolated and r.result is not None}
    for fam, ri in iso.items():
        plain = next((r for r in table.rows if r.family == fam and not r.isolated
                      and r.result is not None), None)
        if plain is not None:
            d = plain.objective - ri.objective
            lines.append(f"  heading isolation on {fam}: {number(d, '+.4g')} m "
                         f"({'gains' if d > 0 else 'costs'}; rate "
                         f"{number(ri.result.peaks['rate'], '.3g', 'deg/s')} vs "
                         f"{number(plain.result.peaks['rate'], '.3g', 'deg/s')} deg/s, torque "
                         f"{number(ri.result.peaks['torque'], '.3g')} vs "
                         f"{number(plain.result.peaks['torque'], '.3g')} N*m)")
    return "\n".join(lines)


def trade_json(table: Any) -> dict:
    """The ``--json`` object of ``insdesign optimize --family all``."""
    rows = []
    for r in table.rows:
        row = {"family": r.family, "isolated": r.isolated, "label": r.label,
               "budget": r.budget, "time": r.time}
        if r.result is not None:
            row.update(optimum_json(r.result))
            row["label"] = r.result.label
            ff = getattr(r.result, "freeform", None)
            if ff is not None:          # the free-form row: its knots, gain and checks
                row["freeform"] = {k: v for k, v in ff.items() if k != "units"}
        else:
            row.update({"status": _INFEASIBLE if r.infeasibility is not None else None,
                        "success": False,
                        "message": (infeasibility_message(r.infeasibility)
                                    if r.infeasibility is not None else r.unavailable)})
        rows.append(row)
    best = table.best()
    for row in rows:                       # the units map is the envelope's, once
        row.pop("units", None)
    return {"family": "all", "objective_kind": table.objective_kind,
            "objective_window": table.objective_window,
            "objective_text": objective_text(table.objective_kind, table.objective_window),
            "rows": rows, "best": None if best is None else best.label,
            "design_law_objective": table.design_law_objective, "time": table.time,
            "units": {"rows": {"objective": "m", "objective_window": "1",
                               "budget": "m", "time": "s", "peaks": dict(_PEAK_SI),
                               "peak_torque": "N*m", "peak_rate": "rad/s",
                               "freeform": {"period": "s", "knot_times": "s",
                                            "knot_angles": "rad", "objective": "m",
                                            "gain": "m"}},
                      "objective_window": "1", "design_law_objective": "m", "time": "s"}}


def pareto_status_texts(curve: Any) -> list[str]:
    """One text per point of a Pareto curve: IPOPT's status where it ran (``"kept"``
    where the point keeps the previous one's optimum), else ``"Infeasible: <why>"``."""
    out = []
    kept = getattr(curve, "kept", [False] * len(curve.status))
    for code, solver, why, k in zip(curve.status, curve.solver_status, curve.infeasibility,
                                    kept):
        if int(code) == _INFEASIBLE:
            out.append("Infeasible: " + (infeasibility_message(why) if why is not None
                                         else "no law of the family meets the limits"))
        elif k:
            out.append("kept (the previous point's optimum is still the best)")
        else:
            out.append(solver or "not run")
    return out


def freeform_json(opt: Any) -> dict:
    """The free-form keys of ``insdesign optimize --family freeform --json``: the knots,
    the best sinusoid's objective beside the free-form one, the gain, the mesh check and
    the margins (SI; ``units`` to merge into the envelope's)."""
    rec = dict(opt.freeform)
    units = rec.pop("units")
    return {"freeform": rec, "best_sinusoid_objective": rec["sinusoid"]["objective"],
            "gain": rec["gain"],
            "units": {"freeform": units, "best_sinusoid_objective": "m", "gain": "m"}}


def freeform_text(opt: Any) -> str:
    """The free-form law against the best sinusoid, and its checks, in words."""
    f = opt.freeform
    s, m = f["sinusoid"], f["mesh"]
    lines = [f"  free-form law: {f['knots']} knots of a periodic cubic spline on axis "
             f"{f['axis']}, period {number(f['period'], '.6g')} s",
             f"  best sinusoid on the same limits: amplitude "
             f"{number(s['amplitude'], '.5g', 'deg')} deg, period {number(s['period'], '.5g')} "
             f"s, {number(s['objective'], '.6g')} m; the free-form law gains "
             f"{number(f['gain'], '.4g')} m ({number(100 * f['gain_fraction'], '.3g')}%)"]
    if "objective_half_step" in m:
        lines.append(f"  refined mesh (objective step {number(m['step'], 'g')} s): free-form "
                     f"{number(m['objective_half_step'], '.6g')} m, sinusoid "
                     f"{number(m['sinusoid_half_step'], '.6g')} m")
    lines.append(f"  peak torque: {number(m['peak_torque_nlp'], '.4g')} N*m at the NLP's "
                 f"points, {number(m['peak_torque_check'], '.4g')} N*m on "
                 f"{m['check_samples']} samples and the manoeuvres, "
                 f"{number(m['peak_torque_refined'], '.4g')} N*m on {m['refined_samples']} "
                 f"({'feasible' if m['feasible_refined'] else 'INFEASIBLE'} on the refined "
                 f"mesh)")
    return "\n".join(lines)

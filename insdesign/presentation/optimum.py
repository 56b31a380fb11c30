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

from insdesign.core.display import PEAK_UNITS, VARIABLE_UNITS, si_unit
from insdesign.core.format import fmt, number
from insdesign.models.limits import LIMITS
from insdesign.optimization.infeasibility import infeasibility_message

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
    "final-cep": "the CEP at the mission end, from the 2x2 horizontal covariance (the "
                 "CEP the covariance analysis prints)",
    "peak": "the largest horizontal sigma over the mission (sampled every few minutes)",
}


def phase_text(settings: dict, values=None) -> str:
    """How the objective treats the law's phase relative to the mission, and (with the
    chosen law's per-phase values [m]) their spread."""
    n = int(settings.get("phases", 1))
    if n <= 1:
        out = ("The law is evaluated at one phase only (analysis.objective_phases = 1): "
               "started at the mission start.")
    else:
        how = ("the root mean square" if settings.get("phase_statistic") == "mean"
               else "the worst")
        out = (f"The objective is {how} of its values with the law started at {n} "
               f"equally spaced offsets over its period (analysis.objective_phases, "
               f"analysis.objective_phase_statistic), so that no law wins by timing its "
               f"turns to this flight plan.")
    if values is not None and len(values) > 1:
        v = [float(x) for x in values]
        spread = (f" ({number(100 * (max(v) / min(v) - 1), '.3g')}% spread)"
                  if min(v) > 0 else "")
        out += (f" Across its {len(v)} phases the chosen law gives {number(min(v), '.5g')} "
                f"to {number(max(v), '.5g')} m{spread}.")
    return out


def alignment_text(settings: dict) -> str:
    """Where the objective's mission starts (the design's alignment)."""
    mode = settings.get("alignment", "perfect")
    if mode == "perfect":
        return "The objective starts from a perfect alignment (alignment.mode = perfect)."
    if mode == "given":
        return ("The objective starts from the design's given alignment sigmas "
                "(alignment.mode = given).")
    rot = ("the block turning by each candidate law during it, so the alignment is "
           "recomputed for every law" if settings.get("alignment_rotation") == "law"
           else "the block held still during it")
    return ("The objective starts from the design's gyrocompass alignment, with its "
            f"correlation with the sensor errors ({rot}): the mission that the "
            "covariance analysis reports.")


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
    """The status code, its meaning and IPOPT's own status: ``"status 0, best law found;
    IPOPT converged there (a local optimum) [IPOPT: Solve_Succeeded]"``."""
    ipopt = f" [IPOPT: {opt.solver_status}]" if opt.solver_status else ""
    return f"status {int(opt.status)}, {opt.message}{ipopt}"


#: Every status code in words (the JSON's ``status_codes``; the CLI and report explain
#: the one they show).
STATUS_WORDS = {
    0: "a feasible law, the best evaluated; IPOPT converged there (a local optimum)",
    1: "a feasible law, the best evaluated; IPOPT converged there to its acceptable "
       "tolerance",
    2: "a feasible law, the best evaluated; IPOPT stopped there unable to improve",
    3: "(not returned any more) a point of the check grid is better",
    4: "the objective does not depend on the law: every feasible law is as good",
    5: "a feasible law, the best evaluated: a point of the scan that IPOPT, started "
       "there, did not improve (not a converged optimum)",
    6: "the design's own law: no law the search evaluated beats it (keep it)",
    -1: "a sub-solve failed: IPOPT did not converge",
    -2: "a sub-solve failed: IPOPT did not improve on its start",
    -3: "a sub-solve failed: the solver's point is not a valid law",
    -4: "no law of the family (or scheme) meets the turntable limits",
}


def _step_text(rec: dict) -> str:
    v = rec["variable"]
    if rec["scale"] == "log":
        return f"{v} {number(100 * rec['step'], '.2g')} %"
    unit = VARIABLE_UNITS.get(v, "1")
    return f"{v} {number(rec['step'], '.2g', unit)}" + ("" if unit == "1" else f" {unit}")


def search_text(opt: Any, effort: Any = None) -> str:
    """What the search evaluated, all it claims: ``"best found in 298 evaluations of
    the objective (step 1 s): a scan of 240 points at spacing amplitude 0.1 rad,
    period 3.1 %, zoomed to ...; no bound on the distance to the global optimum"``."""
    sr = getattr(opt, "search", None) or {}
    if not sr:
        return "search: not recorded"
    step = "" if effort is None else (
        f" (step {number(effort.step, 'g')} s" + (
            f", the design's {number(effort.design_step, 'g')} s coarsened so that the "
            f"mission has at most {effort.to_dict()['max_steps']:,} steps)"
            if effort.reduced else ")"))
    spacing = ", ".join(_step_text(r) for r in sr.get("spacing", [])) or "one point"
    finest = ", ".join(_step_text(r) for r in sr.get("finest", []))
    what = ("a scan" if sr.get("scan") == "coarse" else
            "a search of the whole box for feasible laws (no point of the coarse scan met "
            "the limits)" if sr.get("scan") == "feasibility" else "a scan")
    opts = sr.get("options", 1)
    return (f"best found in {sr.get('evaluations', 0)} evaluations of the objective{step}"
            f"{' over ' + str(opts) + ' schemes' if opts > 1 else ''}: {what} of "
            f"{sr.get('scan_points', 0)} points at spacing {spacing}"
            + (f", zoomed to {finest} around the best basins" if finest else "")
            + f", then IPOPT from {sr.get('ipopt_runs', 0)} of them. No bound on the "
              f"distance to the global optimum is claimed: a valley of the objective "
              f"narrower than the spacing can be missed")


def design_law_text(opt: Any) -> str:
    """The design's own law beside the optimum, in words."""
    own = getattr(opt, "design_law", None)
    if not own:
        return "the design's own law: not evaluated"
    head = f"the design's own law ({own['label']}"
    head += (", " + _x_text({k: v for k, v in own["x"].items() if k != "scheme"})
             if own.get("x") else "") + ")"
    if not math.isfinite(own["objective"]):
        return f"{head}: {own['why']}"
    val = f"{number(own['objective'], '.5g')} m on the same objective"
    if not own["feasible"]:
        return (f"{head}: {val}, but not a candidate: {own['why']} on this turntable; the "
                f"optimum is the best law that fits")
    if int(opt.status) == 6:
        return f"{head}: {val}; nothing found beats it, so it is the answer: keep it"
    gain = own["objective"] - opt.objective
    rel = 100 * gain / own["objective"] if own["objective"] > 0 else 0.0
    if gain < 0:
        return (f"{head}: {val}, better by {number(-gain, '.4g')} m than the best "
                f"{opt.label} law found: keep the design's law")
    if gain == 0:
        return f"{head}: {val}; the optimum is the same law"
    return (f"{head}: {val}; the optimum is better by {number(gain, '.4g')} m "
            f"({number(rel, '.3g')} %)")


def failures_text(opt: Any) -> list[str]:
    """One line per failed sub-solve, with its status in words."""
    out = []
    for f in getattr(opt, "failures", None) or []:
        code = int(f["status"])
        what = f.get("what") or f.get("option") or opt.label
        extra = ""
        if "start_objective" in f:
            a, b = f["start_objective"], f["objective"]
            extra = (f" (from {number(a, '.5g')} m, kept)" if b >= a else
                     f" (from {number(a, '.5g')} m to {number(b, '.5g')} m)")
        out.append(f"{what}: status {code}, {STATUS_WORDS.get(code, '')}{extra}; "
                   f"{f.get('message', '')}")
    return out


def certificate_text(opt: Any) -> str:
    """The dense check grid in words (``--check-grid``): the gap to its best point."""
    c = getattr(opt, "certificate", None)
    if not c and getattr(opt, "family", "") == "freeform":
        return ("certificate: none (a local optimum of the free-form NLP, started from the "
                "best sinusoid, which it never does worse than)")
    if not c:
        return "dense check grid: not computed (--check-grid computes it)"
    if not c["feasible"]:
        return "dense check grid: no point of it meets the limits"
    gap = 100 * c["gap"]
    spacing = ", ".join(_step_text(r) for r in c.get("spacing", []))
    return (f"dense check grid: {c['points']} points ({c['feasible']} feasible) at "
            f"spacing {spacing}, best {number(c['best'], '.5g')} m; the optimum is "
            f"{number(gap, '+.2f')}% from it (a check at that spacing, not a bound)")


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
                 f"{opt.objective_unit}  "
                 f"({objective_text(opt.objective_kind, opt.objective_window)})")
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
    if getattr(opt, "certificate", None):
        lines.append(f"  {certificate_text(opt)}")
    if getattr(opt, "options", None):
        parts = []
        for name, o in opt.options.items():
            parts.append(f"{name} {number(o['objective'], '.5g')} m" if "objective" in o
                         else f"{name} infeasible")
        lines.append("  schemes compared: " + "; ".join(parts))
    return lines


def optimize_text(opt: Any, paper_amplitude: float, effort: Any = None,
                  relaxed: list | None = None, objective_settings: dict | None = None,
                  phase_values=None) -> str:
    """The text of ``insdesign optimize``: the optimum, the design's own law beside it
    with the improvement, the failed sub-solves, what the search evaluated, the
    objective's alignment and the chosen law's spread across its phases (when given), and
    the paper's amplitude (for the sinusoid)."""
    lines = optimum_text(opt, relaxed)
    if objective_settings is not None:
        lines.append("  " + alignment_text(objective_settings))
        lines.append("  " + phase_text(objective_settings, phase_values))
    lines.append(f"  {design_law_text(opt)}")
    fails = failures_text(opt)
    lines += ["  failed sub-solves (listed, none dropped):"] + [f"    {f}" for f in fails] \
        if fails else ["  failed sub-solves: none"]
    lines.append(f"  {search_text(opt, effort)}")
    if "amplitude" in opt.x:
        lines.append(f"  paper amplitude (J0 zero, eq. 13): {fmt(paper_amplitude, 'deg', 5)}; "
                     f"optimum differs by "
                     f"{number(opt.x['amplitude'] - paper_amplitude, '+.2f', 'deg')} deg")
    return "\n".join(lines)


def _x_units(x: dict) -> dict:
    return {k: si_unit(VARIABLE_UNITS.get(k, "1")) for k, v in x.items()
            if not isinstance(v, str)}


def _limit_units(names, per: str = "") -> dict:
    return {n: (f"m/({si_unit(_limit(n)[0].unit)})" if per else si_unit(_limit(n)[0].unit))
            for n in names}


def constraint_units(names) -> dict:
    """The unit of the sensitivity ``d objective / d limit`` of each named constraint
    (rows of :func:`constraint_rows` take the unit of their ``name``): a turntable limit
    per its unit, a variable's bound (``amplitude_min``) per the variable's."""
    out = {}
    for n in names:
        base = n.partition(":")[0]
        var = base.rsplit("_", 1)[0]
        if base in LIMITS:
            out.update(_limit_units([n], per="m"))
        elif var in VARIABLE_UNITS:
            out[n] = f"m/({si_unit(VARIABLE_UNITS[var])})"
    return out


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
           "starts": {"start_objective": "m", "objective": "m", "status": "1",
                      "x0": _x_units(opt.x)},
           "status": "1",
           "options": {name: {"objective": "m", "status": "1",
                              "x": _x_units(o.get("x", {}))}
                       for name, o in (opt.options or {}).items()}}
    if opt.certificate:
        out["certificate"] = {"best": "m", "gap": "1", "tolerance": "1", "time": "s",
                              "points": "1", "feasible": "1",
                              "best_x": _x_units(opt.certificate.get("best_x", {})),
                              "spacing": {"step": "1 (scale log: a ratio's excess over "
                                                  "1; lin: the record's unit)"}}
    own = getattr(opt, "design_law", None) or {}
    out["design_law"] = {"objective": "m", "x": _x_units(own.get("x") or {})}
    out["improvement"] = {"absolute": "m", "relative": "1"}
    out["failures"] = {"start_objective": "m", "objective": "m"}
    out["search"] = {"evaluations": "1", "scan_points": "1", "points": "1",
                     "ipopt_runs": "1", "options": "1 (IPOPT's options, counts and "
                                                   "tolerances)",
                     "spacing": {"step": "1 (scale log: a ratio's excess over 1; lin: "
                                         "the record's unit)"},
                     "finest": {"step": "1 (scale log: a ratio's excess over 1; lin: "
                                        "the record's unit)"}}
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
        "status_text": STATUS_WORDS.get(int(opt.status), opt.message),
        "design_law": _design_law_json(opt), "improvement": _improvement(opt),
        "design_law_text": design_law_text(opt),
        "failures": list(getattr(opt, "failures", None) or []),
        "failures_text": failures_text(opt),
        "search": getattr(opt, "search", None) or {},
        "units": optimum_units(opt),
    }


def _design_law_json(opt: Any) -> dict:
    own = dict(getattr(opt, "design_law", None) or {})
    return own


def _improvement(opt: Any) -> dict:
    """The optimum against the design's own law: ``absolute`` [m] (design - optimum)
    and ``relative`` (of the design's), NaN when the design's law is not feasible."""
    own = getattr(opt, "design_law", None) or {}
    d = own.get("objective", math.nan)
    if not own.get("feasible"):
        return {"absolute": math.nan, "relative": math.nan}
    gain = float(d - opt.objective)
    return {"absolute": gain, "relative": gain / d if d > 0 else math.nan}


def optimize_json(opt: Any, paper_amplitude: float, effort: Any, breakdown: dict,
                  relaxed: list | None = None, objective_settings: dict | None = None,
                  phase_offsets=None, phase_values=None) -> dict:
    """The body of ``insdesign optimize --json`` for one family (SI, with ``units``; the
    design's identity is the envelope's, :mod:`.envelope`). ``status_codes`` explains
    every status code in words. ``objective_settings``
    (:meth:`insdesign.analyses.objective.NavigationObjective.settings`) and the chosen law's
    ``phase_values`` [m] at ``phase_offsets`` [s] are recorded when given."""
    out = optimum_json(opt, relaxed)
    own = getattr(opt, "design_law", None) or {}
    out.update({"paper_amplitude": paper_amplitude,
                "design_law_objective": own.get("objective"),
                "breakdown": breakdown,
                "objective_text": objective_text(opt.objective_kind, opt.objective_window),
                "search_text": search_text(opt, effort),
                "effort": effort.to_dict() if effort is not None else None,
                "status_codes": {str(k): v for k, v in STATUS_WORDS.items()}})
    eff_units = (out["effort"] or {}).pop("units", {}) if out["effort"] else {}
    out["units"].update({"paper_amplitude": "rad", "design_law_objective": "m",
                         "breakdown": {k: "m" for k in breakdown}, "effort": eff_units})
    if objective_settings is not None:
        st = {k: (v.tolist() if hasattr(v, "tolist") else v)
              for k, v in objective_settings.items()}
        out["objective_settings"] = st
        out["objective_text"] += ". " + alignment_text(st)
        out["units"]["objective_settings"] = {"window": "1", "step": "s",
                                              "end_times": "s", "weights": "1",
                                              "phases": "1", "substeps": "1",
                                              "abs_smoothing": "rad/s"}
    if phase_values is not None:
        v = [float(x) for x in phase_values]
        out["phase_values"] = v
        out["phase_offsets"] = [float(x) for x in phase_offsets]
        out["phase_spread"] = (max(v) / min(v) - 1) if v and min(v) > 0 else 0.0
        out["phase_text"] = phase_text(objective_settings or {}, v)
        out["units"].update({"phase_values": "m", "phase_offsets": "s",
                             "phase_spread": "1"})
    return out


def row_reason(row: Any) -> str:
    """Why a row is not ranked (or how it stands), in words."""
    if row.excluded:
        return row.excluded
    if row.result is None:
        if row.infeasibility is not None:
            return "infeasible: " + infeasibility_message(row.infeasibility)
        return "not applicable: " + row.unavailable
    r = row.result
    if not r.success:
        return f"failed (status {r.status}): {r.message}"
    fails = len(getattr(r, "failures", None) or [])
    return f"status {r.status}: {r.message}" + (
        f"; {fails} failed sub-solve{'s' if fails > 1 else ''} listed" if fails else "")



def _reason(r: Any) -> str:
    return row_reason(r)


def _row_cells(r: Any) -> list[str]:
    res = r.result
    if res is None or r.excluded:
        return [r.label, "-", "-", "-", "-", "-", _reason(r)]
    top = sorted(r.budget.items(), key=lambda kv: -kv[1])[:2]
    budget = ", ".join(f"{k} {number(v, '.3g')}" for k, v in top)
    return [res.label, number(res.objective, ".5g"),
            number(res.peaks["torque"], ".3g"),
            number(res.peaks["rate"], ".3g", "deg/s"),
            number(res.peaks["swing"], ".4g", "deg"),
            number(100 * res.peaks["margin"], ".3g"),
            f"{_reason(r)}; largest budget terms {budget} m"]


def trade_text(table: Any, effort: Any = None) -> str:
    """The trade table of ``insdesign optimize --family all``: every family's best law
    found, each row saying in words how it stands (or why it failed or was excluded),
    the design's own law beside them."""
    head = ["family", "sigma [m]", "torque [N*m]", "rate [deg/s]", "swing [deg]",
            "margin [%]", "status, in words"]
    rows = [head] + [_row_cells(r) for r in table.rows]
    width = [max(len(row[i]) for row in rows) for i in range(len(head) - 1)]
    step = "" if effort is None else f"; objective step {number(effort.step, 'g')} s"
    lines = [f"trade table, objective "
             f"{objective_text(table.objective_kind, table.objective_window)}",
             f"  turntable axes: {getattr(table, 'axes', 1)} (turntable.axes); families "
             f"that need more are listed as not buildable, never ranked{step}"]
    for row in rows:
        lines.append("  " + "  ".join(c.ljust(w) for c, w in zip(row, width)) + "  " + row[-1])
    best = table.best()
    own = getattr(table, "design_law", None) or {}
    if best is not None:
        lines.append(f"  best buildable: {best.label}, {number(best.objective, '.5g')} m")
    if own:
        if own.get("feasible"):
            gain = (own["objective"] - best.objective) if best is not None else math.nan
            lines.append(f"  the design's own law ({own['label']}): "
                         f"{number(own['objective'], '.5g')} m"
                         + (f"; the best row is better by {number(gain, '.4g')} m"
                            if best is not None and gain > 0 else
                            "; no row beats it: keep it" if best is not None else ""))
        elif math.isfinite(own.get("objective", math.nan)):
            lines.append(f"  the design's own law ({own['label']}): "
                         f"{number(own['objective'], '.5g')} m, not a candidate: "
                         f"{own['why']}")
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


def trade_json(table: Any, effort: Any = None) -> dict:
    """The ``--json`` object of ``insdesign optimize --family all``: each row with its
    ``reason`` in words and ``excluded`` (not buildable on this turntable)."""
    rows = []
    for r in table.rows:
        row = {"family": r.family, "isolated": r.isolated, "label": r.label,
               "budget": r.budget, "time": r.time, "excluded": bool(r.excluded),
               "reason": _reason(r), "ranked": r.result is not None and
               bool(r.result.success) and not r.excluded}
        if r.result is not None:
            row.update(optimum_json(r.result))
            row["label"] = r.result.label
            ff = getattr(r.result, "freeform", None)
            if ff is not None:          # the free-form row: its knots, gain and checks
                row["freeform"] = {k: v for k, v in ff.items() if k != "units"}
        else:
            row.update({"status": _INFEASIBLE if r.infeasibility is not None else None,
                        "success": False, "message": _reason(r)})
        rows.append(row)
    best = table.best()
    for row in rows:                       # the units map is the envelope's, once
        row.pop("units", None)
    eff = effort.to_dict() if effort is not None else None
    eff_units = eff.pop("units", {}) if eff else {}
    return {"family": "all", "objective_kind": table.objective_kind,
            "objective_window": table.objective_window,
            "objective_text": objective_text(table.objective_kind, table.objective_window),
            "axes": getattr(table, "axes", 1),
            "rows": rows, "best": None if best is None else best.label,
            "design_law_objective": table.design_law_objective,
            "design_law": dict(getattr(table, "design_law", None) or {}),
            "time": table.time, "effort": eff,
            "status_codes": {str(k): v for k, v in STATUS_WORDS.items()},
            "units": {"rows": {"objective": "m", "objective_window": "1",
                               "budget": "m", "time": "s", "peaks": dict(_PEAK_SI),
                               "peak_torque": "N*m", "peak_rate": "rad/s",
                               "freeform": {"period": "s", "knot_times": "s",
                                            "knot_angles": "rad", "objective": "m",
                                            "gain": "m"}},
                      "objective_window": "1", "design_law_objective": "m", "time": "s",
                      "design_law": {"objective": "m"}, "effort": eff_units}}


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

"""IPOPT on one law family: the NLP of one run, its trust box moved, and the result.

From a start ``x0`` in a trust box around it (:func:`~insdesign.optimization.scan._trust_box`),
CasADi Opti on the scaled variables ``x / scale``::

    minimise  G (sigma(x) / sigma_ref - 1)      (G = OBJECTIVE_GAIN)
    subject to  peak_l(x) / limit_l <= 1   (torque, rate, power, swing, per axis)
                lo <= x <= hi

``sigma`` is a :class:`casadi.Callback` around the objective
(:mod:`insdesign.optimization.callback`), the peaks the family's closed forms. A
constraint's multiplier ``mu`` converts to the objective change per unit of the limit,
``d sigma* / d limit = -mu sigma_ref / (G limit)`` (:func:`optimum`'s ``sensitivity``).
"""

from __future__ import annotations

import math
from typing import Callable

import casadi as ca
import numpy as np

from insdesign.models.turntable import Turntable
from insdesign.models.turntable_load import turntable_load
from insdesign.optimization import result as st
from insdesign.optimization.callback import _Objective
from insdesign.optimization.families import J0_ZERO
from insdesign.optimization.families.base import Family, num_max
from insdesign.optimization.result import RotationOptimum
from insdesign.optimization.scan import _trust_box

# The objective is sampled on the grid of the error model: smooth in a law's parameters
# between the instants where a phase boundary crosses a sample, and rippled by the
# table's phase at the manoeuvres. IPOPT converges to its tolerance in a smooth basin;
# where the ripple keeps the gradient test from settling, it accepts a feasible point
# once the objective stops changing (1e-9 relative over 4 iterations).
_IPOPT = {"print_time": False, "show_eval_warnings": False, "ipopt.print_level": 0,
          "ipopt.sb": "yes",
          "ipopt.tol": 1e-7, "ipopt.acceptable_tol": 1e10,
          "ipopt.acceptable_dual_inf_tol": 1e10, "ipopt.acceptable_obj_change_tol": 1e-7,
          "ipopt.acceptable_constr_viol_tol": 1e-9, "ipopt.acceptable_compl_inf_tol": 1e-6,
          "ipopt.acceptable_iter": 4, "ipopt.max_iter": 40, "ipopt.constr_viol_tol": 1e-10,
          "ipopt.bound_relax_factor": 0.0, "ipopt.bound_push": 1e-9,
          "ipopt.bound_frac": 1e-9, "ipopt.mu_init": 1e-6,
          "ipopt.hessian_approximation": "limited-memory"}
#: IPOPT return statuses of a converged solve.
_CONVERGED = {"Solve_Succeeded": st.OPTIMAL, "Solved_To_Acceptable_Level": st.ACCEPTABLE}
#: The work of one IPOPT run, in objective steps (evaluations times the objective's
#: steps): a run gets ``IPOPT_WORK / steps`` evaluations, between
#: :data:`IPOPT_EVALUATIONS` (its gradients are batched central differences); a run that
#: spends them stops at its last iterate (status -1 when that is better than its start,
#: else -2). Deterministic: it depends on the design, not on the machine. The default
#: 3-h flight at 1 s gets 200 evaluations a run, the 72-h ship at 3 s 40.
IPOPT_WORK = 3.5e6
IPOPT_EVALUATIONS = (40, 200)
#: Times IPOPT's trust box moves with an optimum on its edge.
REFINE_MOVES = 1
#: IPOPT minimises ``OBJECTIVE_GAIN (sigma / sigma_ref - 1)``: the objective varies by a
#: few 1e-3 relative over a family's box, so the gain keeps it above the barrier terms.
OBJECTIVE_GAIN = 100.0


def refine(fam: Family, tt: Turntable, lim: dict, objective, motion, x0, sigma0: float,
           tally: Callable[[int], None] | None = None) -> RotationOptimum:
    """IPOPT in a trust box around ``x0``, moved (at most :data:`REFINE_MOVES` times)
    while the optimum lies on an edge of the box that is not a bound of the family.

    Parameters
    ----------
    fam : Family
        The family (one option).
    tt : Turntable
    lim : dict
        ``(limit, axis) -> value`` [SI].
    objective : NavigationObjective
    motion : VehicleMotion or None
        The vehicle's manoeuvres (for the result's sampled load).
    x0 : array_like
        The start (decision variables, SI), feasible.
    sigma0 : float
        The objective at the start [m].
    tally : callable, optional
        Called with the objective evaluations of each IPOPT run.

    Returns
    -------
    RotationOptimum
    """
    glo, ghi = fam.bounds()
    r = solve_nlp(fam, tt, lim, objective, motion, x0, sigma0, tally)
    for _ in range(REFINE_MOVES):
        if not r.success or r.status == st.NOT_IMPROVED:
            break
        lo, hi = _trust_box(fam, r.x0, glo, ghi)
        x = r.x_vector
        edge = any((x[i] <= lo[i] * (1 + 1e-9) and lo[i] > glo[i]) or
                   (x[i] >= hi[i] * (1 - 1e-9) and hi[i] < ghi[i])
                   for i in range(x.size))
        if not edge:
            break
        nxt = solve_nlp(fam, tt, lim, objective, motion, x, r.objective, tally)
        if not nxt.success or nxt.objective >= r.objective:
            break
        r = nxt
    return r

def solve_nlp(fam: Family, tt: Turntable, lim: dict, objective, motion, x0,
              sigma0: float, tally: Callable[[int], None] | None = None
              ) -> RotationOptimum:
    """One IPOPT run from ``x0`` (the arguments of :func:`refine`); the start is kept
    (NOT_IMPROVED) if IPOPT ends worse."""
    glo, ghi = fam.bounds()
    lo, hi = _trust_box(fam, np.asarray(x0, float), glo, ghi)
    scale = fam.scales()
    ob = objective
    sref = max(sigma0, 1e-300)

    def fn(zs):
        return OBJECTIVE_GAIN * (ob.sigmas([fam.law(np.asarray(z) * scale)
                                            for z in zs]) / sref - 1.0)

    steps = max(int(np.size(getattr(ob, "t", ()))), 1)
    budget = int(np.clip(IPOPT_WORK / steps, *IPOPT_EVALUATIONS))
    cb = _Objective(fn, len(fam.variables), lo / scale, hi / scale, budget)
    opti = ca.Opti()
    z = opti.variable(len(fam.variables))
    x = z * ca.DM(scale)
    # ---- objective: the statistic of the horizontal position sigma, scaled
    opti.minimize(cb(z))
    # ---- turntable constraints, as peak / limit <= 1
    cons = {}
    for key, expr in fam.peaks(x).items():
        L = lim.get(key)
        if L is None or not math.isfinite(L):
            continue
        items = expr if isinstance(expr, list) else [expr]
        items = [e for e in items if isinstance(e, (ca.MX, ca.SX))]
        if not items:
            continue                # fixed by the family (checked by diagnose)
        g = ca.vertcat(*items) / L
        con = g <= 1
        opti.subject_to(con)
        cons[key] = (g, con)
    # ---- the family's own shape constraints
    for expr in fam.shape(x).values():
        opti.subject_to(expr <= 1)
    # ---- variable bounds (scaled)
    opti.subject_to(opti.bounded(ca.DM(lo / scale), z, ca.DM(hi / scale)))
    opti.solver("ipopt", dict(_IPOPT))
    opti.set_initial(z, np.asarray(x0, float) / scale)
    try:
        sol = opti.solve()
        stats, getv = sol.stats(), sol.value
    except RuntimeError:          # IPOPT failed: report its status, not a traceback
        try:
            stats, getv = opti.stats(), opti.debug.value
        except RuntimeError:      # it failed before its first iterate
            stats = {"return_status": "Solver_Failure", "iter_count": 0}
            subs0 = opti.initial() + opti.value_parameters()

            def getv(e):
                return opti.value(e, subs0)
    solver_status = stats.get("return_status", "unknown")
    if cb.spent:
        solver_status = "Evaluation_Budget_Spent"
    status = _CONVERGED.get(solver_status, st.NOT_CONVERGED)
    zv = np.atleast_1d(np.asarray(getv(z), float)).ravel()
    xv = np.clip(zv * scale, lo, hi)
    cb.budget = None                  # the end point is always evaluated
    sigma = (float(cb.values([xv / scale])[0]) / OBJECTIVE_GAIN + 1.0) * sref
    if solver_status == "Search_Direction_Becomes_Too_Small" \
            and fam.feasible(xv, lim) and sigma <= sigma0 * (1 + 1e-9):
        status = st.STALLED
    # converged at (or within 1e-6 of) its start: the start is the optimum
    if status >= 0 and sigma0 * (1 - 1e-12) <= sigma <= sigma0 * (1 + 1e-6) \
            and fam.feasible(x0, lim):
        xv, sigma = np.asarray(x0, float), min(sigma, sigma0)
    improved = sigma <= sigma0 * (1 + 1e-12) and (status >= 0
                                                   or sigma < sigma0 * (1 - 1e-12))
    if not improved or not fam.feasible(xv, lim):
        # keep the start: it is the best point found, not an optimum
        status, xv, sigma = st.NOT_IMPROVED, np.asarray(x0, float), sigma0
        subs = opti.initial() + opti.value_parameters()

        def getv(e):               # values at the start; its multipliers are zero
            return opti.value(e, subs)
    res = optimum(fam, tt, lim, objective, motion, xv, sigma, sref, status, solver_status,
                  stats, getv, cons, opti)
    res.x0 = np.asarray(x0, float)
    res.evaluations = cb.evaluations
    if tally is not None:
        tally(cb.evaluations)
    return res


def optimum(fam: Family, tt: Turntable, lim: dict, objective, motion, x, sigma, sref,
            status, solver_status, stats, getv, cons, opti) -> RotationOptimum:
    """The result at ``x`` (objective ``sigma`` [m], against ``sref``): the active
    constraints, their multipliers and sensitivities (from ``getv`` and the constraints
    ``cons`` of ``opti``, None for a point no NLP solved), the closed-form and the sampled
    peaks (:func:`~insdesign.models.turntable_load.turntable_load` with ``motion``)."""
    names = {key: key[0] if len(fam.axes) == 1 else f"{key[0]}:{key[1]}" for key in lim}
    mult, sens, active = {}, {}, []
    pk_num = {names[k]: num_max(v) for k, v in fam.peaks(np.asarray(x, float)).items()
              if k in names}
    for key, L in lim.items():
        name = names[key]
        if not math.isfinite(L):
            continue
        g_max = pk_num.get(name, 0.0) / L
        mu = 0.0
        if key in cons and getv is not None and status != st.NOT_IMPROVED:
            try:
                mu = float(np.sum(np.asarray(getv(opti.dual(cons[key][1])), float)))
            except RuntimeError:
                mu = 0.0
        mult[name] = mu
        if g_max > 1 - 1e-5 or (g_max > 1 - 1e-3 and mu > 1e-6):
            active.append(name)
        # d sigma* / d limit [m per SI unit]; zero for a constraint that is slack
        sens[name] = -mu * sref / (OBJECTIVE_GAIN * L) if name in active else 0.0
    lo, hi = fam.bounds()
    if status != st.NOT_IMPROVED:
        for i, v in enumerate(fam.variables):
            if hi[i] > lo[i]:
                if x[i] <= lo[i] + 1e-6 * abs(lo[i]) + 1e-4 * (hi[i] - lo[i]):
                    active.append(f"{v}_min")
                if x[i] >= hi[i] - 1e-6 * abs(hi[i]) - 1e-4 * (hi[i] - lo[i]):
                    active.append(f"{v}_max")
    message = st.STATUS_MESSAGES[status]
    try:
        law = fam.law(x)
        load = turntable_load(law, tt, motion=motion)
        per_axis = {ax: {k: load.margin(k, ax).peak
                         for k in ("torque", "rate", "power", "angle_range")}
                    for ax in fam.axes}
        peaks = {"torque": max(v["torque"] for v in per_axis.values()),
                 "rate": max(v["rate"] for v in per_axis.values()),
                 "power": max(v["power"] for v in per_axis.values()),
                 "swing": max(v["angle_range"] for v in per_axis.values()),
                 "mean_rate": float(fam.mean_rate(x)),
                 "margin": min(m.margin for m in load.margins),
                 "per_axis": per_axis}
    except ValueError as exc:  # a failed solve can leave an invalid law (DesignError)
        law, load = None, None
        peaks = {k: math.nan for k in ("torque", "rate", "power", "swing", "mean_rate",
                                       "margin")}
        peaks["per_axis"] = {}
        status = st.INVALID_LAW
        message = f"{st.STATUS_MESSAGES[status]} ({exc})"
    ob = objective
    return RotationOptimum(
        family=fam.name, option=fam.option, isolated=fam.isolated, label=fam.label,
        axes=fam.axes, x=fam.report(x), objective=sigma, objective_unit="m",
        objective_kind=ob.kind, objective_window=ob.window,
        objective_name=f"horizontal position sigma, {ob.kind}",
        status=status, success=status >= 0, message=message,
        solver_status=solver_status, x_vector=np.array(x, float),
        active_constraints=active, multipliers=mult, sensitivity=sens, peaks=peaks,
        constraint_peaks=pk_num, law=law, load=load, sigma_ref=sref,
        iterations=int(stats.get("iter_count", -1)), paper_amplitude=J0_ZERO,
        options={}, certificate=None, starts=[])


def run_record(fam: Family, r: RotationOptimum) -> dict:
    """The record of one IPOPT run: its start, objectives and status."""
    return {"x0": fam.report(r.x0), "start_objective": float(r.sigma_ref),
            "objective": float(r.objective), "status": int(r.status),
            "solver_status": r.solver_status, "message": r.message}

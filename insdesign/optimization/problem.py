"""The optimisation of one law family on one design: a global stage, IPOPT, a certificate.

1. **Global stage.** The family's coarse grid (:meth:`~insdesign.optimization.families.
   Family.coarse`) is filtered by the closed-form peaks against the limits and scanned
   on the objective (a batch evaluation of the laws, :class:`insdesign.analyses.objective.
   NavigationObjective`); its best points in distinct basins start IPOPT.
2. **IPOPT** (CasADi Opti) from each start, on the scaled variables ``x / scale``::

       minimise  G (sigma(x) / sigma_ref - 1)      (G = OBJECTIVE_GAIN)
       subject to  peak_l(x) / limit_l <= 1   (torque, rate, power, swing, per axis)
                   lo <= x <= hi

   ``sigma`` is a :class:`casadi.Callback` around the objective, its gradient a batched
   central difference (the objective evaluates the rotation law itself, the one
   implementation of its angles); the peaks are closed forms, differentiated by CasADi.
   A constraint's multiplier ``mu`` converts to the objective change per unit of the
   limit, ``d sigma* / d limit = -mu sigma_ref / (G limit)`` (``sensitivity``).
3. **Certificate.** The family's dense grid on the same objective; if a grid point is
   better than the optimum by more than ``tolerance``, IPOPT starts again from it. The
   gap ``sigma* / sigma_grid - 1`` is reported, and the status is honest: converged
   (:data:`OPTIMAL` and kin), a local optimum (:data:`LOCAL`, a grid point stays better),
   or not improved on its start (:data:`NOT_IMPROVED`, ``success`` false, no bounds
   listed as active).
"""

from __future__ import annotations

import math
import time

import casadi as ca
import numpy as np

from insdesign.analyses.objective import NavigationObjective
from insdesign.core.errors import AnalysisUnavailableError, ArgumentError, InfeasibleDesignError
from insdesign.models.limits import LIMITS
from insdesign.models.turntable import (
    Turntable,
    design_motion,
    turntable_load,
    vehicle_torque_bounds,
)
from insdesign.optimization import result as st
from insdesign.optimization.callback import FD_STEP, _Objective  # noqa: F401 (FD_STEP re-exported)
from insdesign.optimization.design_law import design_x, table_axes
from insdesign.optimization.families import J0_ZERO, design_family, family_options, make_family
from insdesign.optimization.families.base import Family, num_max
from insdesign.optimization.registry import family_name
from insdesign.optimization.result import Infeasibility, RotationOptimum
from insdesign.optimization.scan import (
    _basins,
    _spacing,  # noqa: F401 (the constants re-exported)
    _trust_box,
    _zoom,
)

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
#: Default relative tolerance of the certificate (the optimum within 0.5% of the grid).
CERTIFICATE_TOLERANCE = 5e-3
#: Points of the feasibility search over the whole box when no point of the coarse scan
#: meets the limits (about this many in all, spread over the free variables).
FEASIBILITY_BUDGET = 400
#: IPOPT runs from the best points of the global stage in distinct basins.
STARTS = 2
#: Options (indexing schemes) other than the best one whose scan comes within this
#: fraction of the best scan also get IPOPT runs (one each); the others keep their scan's
#: best point (status BEST_POINT).
OPTION_MARGIN = 0.02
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


# ===================================================================== the problem

class RotationProblem:
    """The optimisation of one law family on one design, re-solvable at other limits.

    Parameters
    ----------
    design : insdesign.design.Design
    family : str, optional
        One of :data:`~insdesign.optimization.FAMILIES`; default the design's own
        (:func:`~insdesign.optimization.families.design_family`).
    objective : NavigationObjective, optional
        Built from the design when omitted (its grid must resolve the fastest law).
    bounds : dict, optional
        Variable -> (lo, hi) in SI, or a scalar to fix it (e.g. ``{"period": 60.0}``).
    scheme : str, optional
        Restrict an indexing family to one built-in scheme (default: choose among all
        of the family's schemes).
    isolated : bool, optional
        Heading isolation; default ``rotation.heading_isolation``.
    motion : VehicleMotion, optional
        The vehicle's manoeuvres (default :func:`insdesign.models.turntable.design_motion`).

    Turntable parameters can be changed per solve (:meth:`solve` keyword arguments,
    ``max_torque=0.3``; a scalar applies to every axis the family drives, a pair to the
    inner and outer axes): this is how :func:`~insdesign.optimization.pareto_curve` and the
    check of a multiplier run.
    """

    def __init__(self, design, family: str | None = None,
                 objective: NavigationObjective | None = None, bounds: dict | None = None,
                 scheme: str | None = None, isolated: bool | None = None, motion=None):
        self.design = design
        if family is None:
            family, own = design_family(design)
            scheme = scheme or None
        self.family = family_name(family)
        self.tt = Turntable.from_design(design)
        self.motion = design_motion(design) if motion is None else motion
        if isolated is None:
            isolated = getattr(design.rotation, "heading_isolation", "off") == "on"
        self.isolated = bool(isolated)
        heading = None
        if self.isolated:
            from insdesign.models.rotation.isolation import HeadingHistory
            from insdesign.models.trajectory import build_trajectory
            heading = HeadingHistory(build_trajectory(design))
        self.heading = heading
        self.bounds = bounds
        self.options = (scheme,) if scheme else family_options(self.family)
        self.objective = objective or NavigationObjective(design)
        self.step = float(self.objective.dt)
        self.families = {opt: make_family(self.family, design, self.tt, self.motion,
                                          bounds, heading, opt, self.step)
                         for opt in self.options}
        self.law_independent = not self.objective.term_names
        self.axes = next(iter(self.families.values())).axes
        #: How many axes the turntable has (``turntable.axes``, or the design's law's).
        self.table_axes = table_axes(design)

    @property
    def fam(self) -> Family:
        """The family of the first option."""
        return next(iter(self.families.values()))

    # ---------------------------------------------------------------- turntable
    def _turntable(self, **changes) -> Turntable:
        if not changes:
            return self.tt
        vals = {}
        for k, v in changes.items():
            if k not in Turntable.__dataclass_fields__ or k == "block_inertia":
                names = [f for f in Turntable.__dataclass_fields__ if f != "block_inertia"]
                raise ArgumentError(f"unknown turntable parameter {k!r}; accepted: "
                                    f"{', '.join(names)}")
            arr = np.array(getattr(self.tt, k), float)
            if np.ndim(v) == 0:
                for ax in self.axes:
                    arr[0 if ax == "z" else 1] = float(v)
            else:
                arr[:] = np.broadcast_to(np.asarray(v, float), (2,))
            vals[k] = arr
        return self.tt.replace(**vals)

    def limits(self, tt: Turntable, fam: Family) -> dict:
        """``(limit, axis) -> value`` [SI] of the family's axes."""
        return {(name, ax): tt.axis(ax)[lim.attribute] for name, lim in LIMITS.items()
                for ax in fam.axes}

    def _family(self, opt, tt: Turntable) -> Family:
        fam = self.families[opt]
        if tt is self.tt:
            return fam
        return make_family(self.family, self.design, tt, self.motion, self.bounds,
                           self.heading, opt, self.step)

    def diagnose(self, fam: Family, tt: Turntable) -> None:
        """Raise :class:`~insdesign.core.errors.InfeasibleDesignError` when no law of the
        family meets the limits.

        The test law is the least demanding one that still cancels the mean projection
        of the horizontal biases (eq. 11): the J0-zero amplitude (or the widest swing the
        cable allows) at the longest admissible period, for the sinusoid; the slowest
        admissible reversal or turn, for the others
        (:meth:`~insdesign.optimization.families.base.Family.least_demanding`). The error carries
        the numbers as an :class:`~insdesign.optimization.Infeasibility` (its
        ``infeasibility`` attribute).
        """
        for ax in fam.axes:
            p = tt.axis(ax)
            if p["coulomb_friction"] >= p["max_torque"]:
                raise Infeasibility("friction", fam.name, "coulomb_friction",
                                    p["coulomb_friction"], p["max_torque"]).error()
        need, law = fam.least_demanding()
        lim = self.limits(tt, fam)
        # the vehicle's own angular motion (and the friction) at a table that does not
        # turn: no law can need less torque than that
        veh = vehicle_torque_bounds(tt, self.motion, tuple(fam.axes), 0.0, 0.0,
                                    fam.simultaneous)
        for ax in fam.axes:
            floor = float(veh.get(ax, 0.0)) + tt.axis(ax)["coulomb_friction"]
            L = lim.get(("torque", ax), math.inf)
            if not fam.isolated and float(veh.get(ax, 0.0)) > 0 \
                    and floor > L * (1 + 1e-9):
                raise Infeasibility("vehicle", fam.name, "torque", floor, L,
                                    {"axis": ax, "vehicle": float(veh[ax])}).error()
        for key, value in need.items():
            if key[0] == "angle_range" and not math.isfinite(value):
                continue
            if key in lim and value > lim[key] * (1 + 1e-9):
                if len(fam.axes) > 1:
                    law = dict(law, axis=key[1])
                raise Infeasibility("limit", fam.name, key[0], value, lim[key], law).error()

    # ---------------------------------------------------------------- the design's law
    def own_law(self, tt: Turntable | None = None) -> dict:
        """The design's own law on the same objective and turntable (a candidate of
        every solve).

        Returns
        -------
        dict
            ``label`` (the law in words), ``family`` and ``option`` (None for a law no
            family optimises), ``x`` (its parameters, SI, when it is a law of this
            problem's family), ``objective`` [m] (NaN when the law cannot be built),
            ``feasible`` (it meets the limits: the family's closed forms for a law of a
            family, else the sampled load) and ``why`` (why not, in words).
        """
        from insdesign.models.rotation.base import LAWS
        from insdesign.models.rotation.from_design import isolate_heading
        tt = self.tt if tt is None else tt
        d = self.design
        r = d.rotation
        out = {"label": r.law, "family": None, "option": None, "x": None,
               "objective": math.nan, "feasible": False, "why": ""}
        try:
            law = LAWS[r.law].from_design(d)
            if getattr(r, "heading_isolation", "off") == "on":
                law = isolate_heading(law, d)
        except (KeyError, ValueError) as exc:
            out["why"] = f"the design's law cannot be built ({exc})"
            return out
        out["objective"] = float(self.objective.sigma(law))
        try:
            name, option = design_family(d)
        except AnalysisUnavailableError:
            name, option = None, None
        out["family"], out["option"] = name, option
        fam = None
        if name is not None:
            fam = make_family(name, d, tt, self.motion, None, self.heading if
                              getattr(r, "heading_isolation", "off") == "on" else None,
                              option, self.step)
            out["label"] = fam.label
            x = design_x(fam, d)
            if x is None:
                fam = None
            else:
                out["x"] = fam.report(x)
                out["x_vector"] = x
        if fam is not None:
            out["feasible"] = bool(fam.feasible(out["x_vector"], self.limits(tt, fam)))
            if not out["feasible"]:
                out["why"] = "it exceeds a turntable limit (the optimiser's closed-form " \
                             "peaks with the vehicle's manoeuvres)"
        else:
            load = turntable_load(law, tt, motion=self.motion)
            bad = [m for m in load.margins if m.margin < -1e-9]
            out["feasible"] = not bad
            if bad:
                out["why"] = "it exceeds " + ", ".join(sorted({m.name for m in bad}))
        if out["feasible"] and self.table_axes < 2 and "x" in law.axes:
            out["feasible"] = False
            out["why"] = "it turns the outer axis of a single-axis turntable"
        return out

    def _inside(self, x) -> bool:
        lo, hi = self.fam.bounds()
        return bool(np.all(x >= lo * (1 - 1e-12)) and np.all(x <= hi * (1 + 1e-12)))

    def _design_result(self, own: dict, tt: Turntable) -> RotationOptimum | None:
        """The design's own law as a result (:data:`DESIGN_LAW`), when it is a law of a
        family."""
        if own.get("x_vector") is None:
            return None
        iso = self.heading if getattr(self.design.rotation, "heading_isolation",
                                      "off") == "on" else None
        if iso is None and own["family"] and \
                getattr(self.design.rotation, "heading_isolation", "off") == "on":
            return None
        fam = make_family(own["family"], self.design, tt, self.motion, None, iso,
                          own["option"], self.step)
        x = own["x_vector"]
        res = self._result(fam, tt, self.limits(tt, fam), x, own["objective"],
                           own["objective"], st.DESIGN_LAW, "", {"iter_count": 0}, None,
                           {}, None)
        res.x0, res.starts = x, []
        return res

    # ---------------------------------------------------------------- solve
    def solve(self, certify: bool = False, starts=(), tolerance: float =
              CERTIFICATE_TOLERANCE, **turntable_changes) -> RotationOptimum:
        """The best law found over the family's options, never worse than the design's
        own law; keyword arguments change turntable parameters.

        Parameters
        ----------
        certify : bool
            Also scan the family's dense grid (``check_grid``): a check at a finer
            spacing, not a bound; a better grid point starts IPOPT again.
        starts : sequence of array_like
            Extra starts (decision variables, SI), e.g. the optimum of a neighbouring
            problem (:func:`pareto_curve` passes it). The result is never worse than a
            feasible start.
        tolerance : float
            Relative gap above which a point of the dense grid is taken as better.

        Raises
        ------
        InfeasibleDesignError
            When no law of any option meets the limits and neither does the design's
            own law (the message names the limit and by how much it is exceeded).
        """
        t0 = time.perf_counter()
        tt = self._turntable(**turntable_changes)
        self._evaluations = 0
        results, errors, failures, scans = {}, [], [], {}
        for opt in self.options:
            fam = self._family(opt, tt)
            try:
                sc = self._scan(fam, tt, starts)
            except InfeasibleDesignError as exc:
                errors.append(exc)
                failures.append({"option": opt, "what": fam.label,
                                 "status": st.INFEASIBLE, "message": str(exc)})
                continue
            if isinstance(sc, RotationOptimum):
                results[opt] = sc
            else:
                scans[opt] = sc
        if scans:
            # IPOPT where it can matter: the best option's best basins, one run for an
            # option whose scan comes within OPTION_MARGIN of the best, else the scan's
            # best point of that option (one run from it)
            top = min(sc["best"] for sc in scans.values())
            for opt, sc in scans.items():
                n = STARTS if sc["best"] <= top else (
                    1 if sc["best"] <= top * (1 + OPTION_MARGIN) else 0)
                results[opt] = self._finish(sc, n, certify, tolerance) if n else \
                    self._scan_best(sc)
        own = self.own_law(tt)
        # the design's law competes unless the caller restricted the box and the law is
        # not inside it (then it is reported beside the result, not returned)
        # (a law of another family than the one asked for is reported beside, with the
        # words "keep it" when it is better, but a family's result stays of the family)
        own_iso = getattr(self.design.rotation, "heading_isolation", "off") == "on"
        compete = own["feasible"] and own["family"] == self.family and \
            own_iso == self.isolated and own.get("x_vector") is not None and (
                not self.bounds or self._inside(own["x_vector"]))
        if not results:
            res = self._design_result(own, tt) if compete else None
            if res is None:
                raise errors[0]
            best = res
        else:
            best = min(results.values(), key=lambda r: r.objective)
            if compete and own["objective"] < best.objective * (1 - 1e-12):
                res = self._design_result(own, tt)
                if res is not None:
                    res.search, res.global_stage = best.search, best.global_stage
                    res.check_grid = best.get("check_grid")
                    res.starts = best.starts
                    best = res
        best.options = {}
        if len(self.options) > 1:
            best.options = {opt: {"objective": r.objective, "x": r.x, "status": r.status,
                                  "success": bool(r.success), "message": r.message}
                            for opt, r in results.items()}
            for f in failures:
                best.options[f["option"]] = {"status": st.INFEASIBLE, "success": False,
                                             "message": f["message"]}
        for opt, r in results.items():
            for run in r.starts:
                if run["status"] < 0:
                    failures.append({"option": opt, "what": r.label, **run})
        evals = self._evaluations
        best.design_law = {k: v for k, v in own.items() if k != "x_vector"}
        best.improvement = (own["objective"] - best.objective
                            if own["feasible"] else math.nan)
        best.failures = failures
        best.search = dict(best.get("search") or {}, evaluations=evals,
                           options=len(self.options),
                           ipopt_runs=sum(len(r.starts) for r in results.values()))
        best.evaluations = evals
        best.solve_time = time.perf_counter() - t0
        return best
    def feasible_at(self, optimum: RotationOptimum, **turntable_changes) -> bool:
        """Whether the law of ``optimum`` (of this problem) meets the limits at changed
        turntable parameters."""
        tt = self._turntable(**turntable_changes)
        fam = self._family(optimum.option, tt) if optimum.family == self.family else \
            make_family(optimum.family, self.design, tt, self.motion, None,
                        self.heading if optimum.isolated else None, optimum.option,
                        self.step)
        return bool(fam.feasible(optimum.x_vector, self.limits(tt, fam)))

    def resolve(self, optimum: RotationOptimum, **turntable_changes) -> RotationOptimum:
        """IPOPT alone from ``optimum`` (of this problem) at changed turntable parameters:
        the same basin, for a Pareto point or the check of a multiplier."""
        tt = self._turntable(**turntable_changes)
        fam = self._family(optimum.option, tt)
        self.diagnose(fam, tt)
        lim = self.limits(tt, fam)
        x0 = optimum.x_vector
        if optimum.family != self.family or not fam.feasible(x0, lim):
            raise InfeasibleDesignError("the optimum does not meet the changed limits")
        sig = optimum.objective
        r = self._refine(fam, tt, lim, x0, sig)
        r.certificate, r.starts = None, [self._run_record(fam, r)]
        r.global_stage = {"coarse": 0, "points": 0, "starts": 1}
        if r.status < 0:
            r.status, r.message = st.BEST_POINT, st.STATUS_MESSAGES[st.BEST_POINT]
            r.success = True
        return r

    def _scan_best(self, state: dict) -> RotationOptimum:
        """The best point of a scan as the option's result (no IPOPT run: its scan is
        more than :data:`OPTION_MARGIN` above the best option's)."""
        fam, tt, lim = state["fam"], state["tt"], state["lim"]
        k = int(np.argmin(state["vals"]))
        x, sig = np.asarray(state["pts"][k], float), float(state["vals"][k])
        res = self._result(fam, tt, lim, x, sig, sig, st.BEST_POINT, "",
                           {"iter_count": 0}, None, {}, None)
        res.x0, res.starts, res.certificate, res.check_grid = x, [], None, None
        res.global_stage = {"coarse": state["n_coarse"], "points": len(state["pts"]),
                            "starts": 0, "scan": state["scanned"]}
        res.search = {"scan": state["scanned"], "scan_points": state["n_coarse"],
                      "points": len(state["pts"]), "ipopt_runs": 0,
                      "spacing": _spacing(fam, None), "finest": state["finest"]}
        return res

    def _run_record(self, fam: Family, r: RotationOptimum) -> dict:
        return {"x0": fam.report(r.x0), "start_objective": float(r.sigma_ref),
                "objective": float(r.objective), "status": int(r.status),
                "solver_status": r.solver_status, "message": r.message}

    def _sigmas(self, fam: Family):
        ob = self.objective

        def sigmas(xs):
            if not len(xs):
                return np.zeros(0)
            self._evaluations = getattr(self, "_evaluations", 0) + len(xs)
            return ob.sigmas([fam.law(x) for x in xs])
        return sigmas

    def _feasible_points(self, fam: Family, lim: dict) -> list[np.ndarray]:
        """Feasibility over the whole box: a grid of :data:`FEASIBILITY_POINTS` values a
        variable (log-spaced where the family's scale is), every one of its points kept
        that meets the limits."""
        lo, hi = fam.bounds()
        free = sum(h > l for l, h in zip(lo, hi))
        n = max(3, int(round(FEASIBILITY_BUDGET ** (1.0 / max(free, 1)))))
        axes = []
        for i, v in enumerate(fam.variables):
            if hi[i] <= lo[i]:
                axes.append(np.array([lo[i]]))
            elif lo[i] > 0 and (v in fam.log_scale or hi[i] / lo[i] > 10):
                axes.append(np.geomspace(lo[i], hi[i], n))
            else:
                axes.append(np.linspace(lo[i], hi[i], n))
        mesh = np.meshgrid(*axes, indexing="ij")
        pts = [np.array(p) for p in np.stack([m.ravel() for m in mesh], 1)]
        return [p for p in pts if fam.feasible(p, lim)]

    def _solve_family(self, fam: Family, tt: Turntable, certify: bool, starts,
                      tolerance: float, runs_for=None) -> RotationOptimum:
        """The scan of one option and IPOPT from its best basins (``runs_for(scan best)``
        of them, default :data:`STARTS`)."""
        state = self._scan(fam, tt, starts)
        if isinstance(state, RotationOptimum):
            return state
        n = STARTS if runs_for is None else runs_for(state)
        return self._finish(state, n, certify, tolerance)

    def _scan(self, fam: Family, tt: Turntable, starts):
        """The global stage of one option: the coarse scan (or the feasibility search of
        the whole box), the starts and the design's law, and the zoom."""
        self.diagnose(fam, tt)
        lim = self.limits(tt, fam)
        lo, hi = fam.bounds()
        sigmas = self._sigmas(fam)
        # ---- global stage: the coarse grid, filtered by the limits, with the starts
        # and the design's own law (when it is a law of this family and option)
        extra = [np.asarray(s, float) for s in starts if s is not None]
        mine = design_x(fam, self.design)
        if mine is not None:
            extra.append(mine)
        extra = [x for x in extra if x.size == lo.size and np.all(x >= lo * (1 - 1e-12))
                 and np.all(x <= hi * (1 + 1e-12))]
        pts = [np.clip(p, lo, hi) for p in fam.coarse()]
        pts = [p for p in pts + extra if fam.feasible(p, lim)]
        scanned = "coarse"
        if not pts:
            # no point of the coarse scan fits: search the whole box for one that does
            pts = self._feasible_points(fam, lim)
            scanned = "feasibility"
            if not pts:
                raise Infeasibility("no_start", fam.name, law={
                    k[0] if len(fam.axes) == 1 else f"{k[0]}:{k[1]}": v
                    for k, v in lim.items() if math.isfinite(v)}).error()
        if self.law_independent:
            return self._law_independent(fam, tt, pts)
        vals = sigmas(pts)
        n_coarse = len(pts)
        pts, vals, finest = _zoom(fam, lim, pts, vals, lo, hi, sigmas)
        return {"fam": fam, "tt": tt, "lim": lim, "pts": pts, "vals": vals,
                "n_coarse": n_coarse, "finest": finest, "scanned": scanned,
                "best": float(np.min(vals))}

    def _finish(self, state: dict, starts: int, certify: bool, tolerance: float
                ) -> RotationOptimum:
        """IPOPT from the ``starts`` best basins of a scan (at least one run: the scan's
        best point is the result when IPOPT does not improve on it), and the dense
        check grid with ``certify``."""
        fam, tt, lim = state["fam"], state["tt"], state["lim"]
        pts, vals = state["pts"], state["vals"]
        n_coarse, finest, scanned = state["n_coarse"], state["finest"], state["scanned"]
        lo, hi = fam.bounds()
        sigmas = self._sigmas(fam)
        picked = _basins(pts, vals, lo, hi, fam, max(1, starts))
        runs = [self._refine(fam, tt, lim, pts[i], float(vals[i])) for i in picked]
        check = None
        if certify:
            tc = time.perf_counter()
            dense = [p for p in fam.dense() if fam.feasible(p, lim)]
            dvals = sigmas(dense)
            k = int(np.argmin(dvals)) if dense else -1
            cur = min(r.objective for r in runs)
            if dense and dvals[k] < cur * (1 - tolerance):
                # a better basin: IPOPT from the grid's best point
                runs.append(self._refine(fam, tt, lim, dense[k], float(dvals[k])))
            check = {"points": len(fam.dense()), "feasible": len(dense),
                     "best": float(dvals[k]) if dense else math.nan,
                     "best_x": fam.report(dense[k]) if dense else {},
                     "gap": (min(r.objective for r in runs) / float(dvals[k]) - 1)
                     if dense else math.nan,
                     "tolerance": tolerance, "time": time.perf_counter() - tc,
                     "spacing": _spacing(fam, fam.dense_shape)}
        # every run returns a feasible law (its start when IPOPT did not improve): the
        # best of them is the best law evaluated, whatever IPOPT's status
        records = [self._run_record(fam, r) for r in runs]
        best = min(runs, key=lambda r: r.objective)
        if best.status < 0:
            best.status = st.BEST_POINT
            best.message = st.STATUS_MESSAGES[st.BEST_POINT]
            best.success = True
        best.certificate = check
        best.check_grid = check
        best.starts = records
        best.global_stage = {"coarse": n_coarse, "points": len(pts), "starts": len(picked),
                             "scan": scanned}
        best.search = {"scan": scanned, "scan_points": n_coarse, "points": len(pts),
                       "ipopt_runs": len(runs),
                       "spacing": _spacing(fam, None), "finest": finest}
        return best

    def _refine(self, fam: Family, tt: Turntable, lim: dict, x0, sigma0: float
                ) -> RotationOptimum:
        """IPOPT in a trust box around ``x0``, moved (at most three times) while the
        optimum lies on an edge of the box that is not a bound of the family."""
        glo, ghi = fam.bounds()
        r = self._ipopt(fam, tt, lim, x0, sigma0)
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
            nxt = self._ipopt(fam, tt, lim, x, r.objective)
            if not nxt.success or nxt.objective >= r.objective:
                break
            r = nxt
        return r

    def _ipopt(self, fam: Family, tt: Turntable, lim: dict, x0, sigma0: float
               ) -> RotationOptimum:
        """One IPOPT run from ``x0``; the start is kept (NOT_IMPROVED) if IPOPT ends
        worse."""
        glo, ghi = fam.bounds()
        lo, hi = _trust_box(fam, np.asarray(x0, float), glo, ghi)
        scale = fam.scales()
        ob = self.objective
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
        res = self._result(fam, tt, lim, xv, sigma, sref, status, solver_status, stats,
                           getv, cons, opti)
        res.x0 = np.asarray(x0, float)
        res.evaluations = cb.evaluations
        self._evaluations = getattr(self, "_evaluations", 0) + cb.evaluations
        return res

    def _law_independent(self, fam: Family, tt: Turntable, pts) -> RotationOptimum:
        """Every feasible law is optimal: the candidate with the lowest mean rate."""
        x0 = min(pts, key=lambda c: float(fam.mean_rate(c)))
        sigma = float(self.objective.sigma(fam.law(x0)))
        res = self._result(fam, tt, self.limits(tt, fam), x0, sigma, sigma,
                           st.LAW_INDEPENDENT, "", {"iter_count": 0}, None, {}, None)
        res.x0 = x0
        res.certificate = None
        res.starts = []
        res.search = {"scan": "law-independent", "scan_points": len(pts),
                      "points": len(pts), "ipopt_runs": 0, "spacing": _spacing(fam, None),
                      "finest": _spacing(fam, None)}
        return res

    def _result(self, fam: Family, tt: Turntable, lim: dict, x, sigma, sref, status,
                solver_status, stats, getv, cons, opti) -> RotationOptimum:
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
            load = turntable_load(law, tt, motion=self.motion)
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
        ob = self.objective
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


def optimize_rotation(design, family: str | None = None,
                      objective: NavigationObjective | None = None,
                      bounds: dict | None = None, certify: bool = False,
                      scheme: str | None = None, isolated: bool | None = None,
                      **turntable_changes) -> RotationOptimum:
    """Optimal parameters of a law family on the design's turntable and mission.

    Parameters
    ----------
    design : insdesign.design.Design
    family : str, optional
        One of :data:`~insdesign.optimization.FAMILIES`; default the design's own family
        (never another silently: a law no family optimises is refused).
    objective : NavigationObjective, optional
        Reuse a built objective (it depends only on mission, IMU and analysis keys).
    bounds : dict, optional
        Variable bounds or fixed values in SI, e.g. ``{"period": 60.0}``.
    certify : bool
        Compute the certificate (the dense grid on the same objective).
    scheme : str, optional
        Restrict an indexing family to one scheme.
    isolated : bool, optional
        Heading isolation (default ``rotation.heading_isolation``).
    **turntable_changes
        Turntable parameters of the family's axes, e.g. ``max_torque=0.2``.

    Returns
    -------
    RotationOptimum
    """
    return RotationProblem(design, family, objective, bounds, scheme, isolated).solve(
        certify=certify, **turntable_changes)


def relaxed_solve(problem: RotationProblem, optimum: RotationOptimum, limit: str,
                  step: float, local: bool = False) -> dict:
    """What relaxing one limit by ``step`` buys, by re-solving at the relaxed value.

    With ``local`` the re-solve is IPOPT alone from the optimum (the same basin): the
    check of the multiplier's first-order prediction. Without, it is the whole search
    (the global stage, started also from the optimum): what the relaxation buys, a
    better basin included.

    Parameters
    ----------
    problem : RotationProblem
        The problem ``optimum`` came from.
    optimum : RotationOptimum
    limit : str
        A constraint name of the optimum (``"torque"``, ``"rate:x"``, ...).
    step : float
        The relaxation [SI unit of the limit], added on the limit's axis.

    Returns
    -------
    dict
        ``limit``, ``axis``, ``value`` (the limit [SI]), ``relaxed`` (value + step),
        ``objective`` (the re-solved objective [m]), ``gain`` (the decrease [m];
        positive when relaxing helps; the re-solve starts from the optimum, which stays
        feasible, so it is never negative), ``first_order`` (``-sensitivity * step``
        [m]) and ``status`` of the re-solve.
    """
    name, _, axis = limit.partition(":")
    axis = axis or problem.axes[0]
    attr = {"torque": "max_torque", "rate": "max_rate", "power": "max_power",
            "angle_range": "angle_range"}[name]
    value = float(getattr(problem.tt, attr)[0 if axis == "z" else 1])
    arr = np.array(getattr(problem.tt, attr), float)
    arr[0 if axis == "z" else 1] = value + step
    if local:
        r = problem.resolve(optimum, **{attr: arr})
    else:
        r = problem.solve(starts=(optimum.x_vector,), **{attr: arr})
    obj = min(r.objective, optimum.objective) if r.success else optimum.objective
    return {"limit": limit, "axis": axis, "value": value, "relaxed": value + step,
            "objective": obj, "gain": optimum.objective - obj,
            "first_order": -optimum.sensitivity.get(limit, 0.0) * step,
            "status": int(r.status)}

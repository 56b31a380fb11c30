"""The optimisation of one law family on one design: a global stage, IPOPT, a certificate.

1. **Global stage.** The family's coarse grid (:meth:`~insdesign.optimization.families.
   base.Family.coarse`) is filtered by the closed-form peaks against the limits and scanned
   on the objective (a batch evaluation of the laws, :class:`insdesign.analyses.objective.
   NavigationObjective`); its best points in distinct basins start IPOPT.
2. **IPOPT** (:mod:`~insdesign.optimization.nlp`) from each start, in a trust box:
   ``G (sigma(x) / sigma_ref - 1)`` minimised subject to ``peak_l(x) / limit_l <= 1``
   (the family's closed-form peaks, differentiated by CasADi) and the box; a
   constraint's multiplier converts to the objective change per unit of the limit
   (``sensitivity``).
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

import numpy as np

from insdesign.analyses.objective import NavigationObjective
from insdesign.core.errors import ArgumentError, InfeasibleDesignError
from insdesign.models.limits import LIMITS
from insdesign.models.turntable import (
    Turntable,
    design_motion,
    vehicle_torque_bounds,
)
from insdesign.optimization import result as st
from insdesign.optimization.design_law import design_result, design_x, own_law, table_axes
from insdesign.optimization.families import design_family, family_options, make_family
from insdesign.optimization.families.base import Family
from insdesign.optimization.nlp import optimum, refine, run_record
from insdesign.optimization.registry import family_name
from insdesign.optimization.result import Infeasibility, RotationOptimum
from insdesign.optimization.scan import _basins, _spacing, _zoom, feasible_points

#: Default relative tolerance of the certificate (the optimum within 0.5% of the grid).
CERTIFICATE_TOLERANCE = 5e-3
#: IPOPT runs from the best points of the global stage in distinct basins.
STARTS = 2
#: Options (indexing schemes) other than the best one whose scan comes within this
#: fraction of the best scan also get IPOPT runs (one each); the others keep their scan's
#: best point (status BEST_POINT).
OPTION_MARGIN = 0.02


# ===================================================================== the problem

class RotationProblem:
    """The optimisation of one law family on one design, re-solvable at other limits.

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose mission, IMU and analysis keys make the objective, whose
        ``[turntable]`` gives the limits (:meth:`Turntable.from_design
        <insdesign.models.turntable.Turntable.from_design>`), and whose own law is a
        candidate of every solve.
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

    Notes
    -----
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
        """``(limit, axis) -> value`` [SI] of the family's axes.

        Parameters
        ----------
        tt : Turntable
            The turntable whose limits are read (the problem's, or one with changed
            parameters).
        fam : Family
            The family whose axes (``"z"`` inner, ``"x"`` outer) are listed.

        Returns
        -------
        dict
            ``(name, axis) -> value`` for every limit of
            :data:`~insdesign.models.limits.LIMITS`: ``"torque"`` [N*m], ``"rate"``
            [rad/s], ``"power"`` [W] (``inf``: no limit), ``"angle_range"`` [rad]
            (``inf``: slip rings).
        """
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

        Parameters
        ----------
        fam : Family
            The family (one option) to test, built on ``tt``.
        tt : Turntable
            The turntable whose limits apply.

        Raises
        ------
        InfeasibleDesignError
            When the Coulomb friction alone reaches the torque limit, the vehicle's own
            motion at a still table needs more torque than the limit, or the least
            demanding law exceeds a limit.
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

    def _inside(self, x) -> bool:
        lo, hi = self.fam.bounds()
        return bool(np.all(x >= lo * (1 - 1e-12)) and np.all(x <= hi * (1 + 1e-12)))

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
            Relative gap above which a point of the dense grid is taken as better [1];
            default :data:`CERTIFICATE_TOLERANCE` (0.5%).
        **turntable_changes
            Turntable parameters for this solve only (a
            :class:`~insdesign.models.turntable.Turntable` field but ``block_inertia``,
            SI: ``max_torque`` [N*m], ``max_rate`` [rad/s], ``max_power`` [W],
            ``angle_range`` [rad], ``inertia`` [kg*m^2], ``viscous_friction``
            [N*m*s/rad], ``coulomb_friction`` [N*m]); a scalar applies to every axis
            the family drives, a pair to the inner and outer axes.

        Returns
        -------
        RotationOptimum
            The best option's result, with ``options`` (each option's), ``design_law``
            (the design's own law on the same objective), ``improvement`` [m],
            ``failures``, ``search`` and ``solve_time`` [s].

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
        own = own_law(self, tt)
        # the design's law competes unless the caller restricted the box and the law is
        # not inside it (then it is reported beside the result, not returned)
        # (a law of another family than the one asked for is reported beside, with the
        # words "keep it" when it is better, but a family's result stays of the family)
        own_iso = getattr(self.design.rotation, "heading_isolation", "off") == "on"
        compete = own["feasible"] and own["family"] == self.family and \
            own_iso == self.isolated and own.get("x_vector") is not None and (
                not self.bounds or self._inside(own["x_vector"]))
        if not results:
            res = design_result(self, own, tt) if compete else None
            if res is None:
                raise errors[0]
            best = res
        else:
            best = min(results.values(), key=lambda r: r.objective)
            if compete and own["objective"] < best.objective * (1 - 1e-12):
                res = design_result(self, own, tt)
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
        turntable parameters.

        Parameters
        ----------
        optimum : RotationOptimum
            A result of this problem (its family, option, isolation and ``x_vector``).
        **turntable_changes
            Turntable parameters [SI], as for :meth:`solve`.

        Returns
        -------
        bool
            True when the family's closed-form peaks of the law meet every limit.
        """
        tt = self._turntable(**turntable_changes)
        fam = self._family(optimum.option, tt) if optimum.family == self.family else \
            make_family(optimum.family, self.design, tt, self.motion, None,
                        self.heading if optimum.isolated else None, optimum.option,
                        self.step)
        return bool(fam.feasible(optimum.x_vector, self.limits(tt, fam)))

    def resolve(self, optimum: RotationOptimum, **turntable_changes) -> RotationOptimum:
        """IPOPT alone from ``optimum`` (of this problem) at changed turntable parameters:
        the same basin, for a Pareto point or the check of a multiplier.

        Parameters
        ----------
        optimum : RotationOptimum
            A result of this problem: the start, which must meet the changed limits.
        **turntable_changes
            Turntable parameters [SI], as for :meth:`solve`.

        Returns
        -------
        RotationOptimum
            IPOPT's result from ``optimum`` (status
            :data:`~insdesign.optimization.BEST_POINT` when IPOPT did not improve on it).

        Raises
        ------
        InfeasibleDesignError
            When no law of the family meets the changed limits, or ``optimum`` does not.
        """
        tt = self._turntable(**turntable_changes)
        fam = self._family(optimum.option, tt)
        self.diagnose(fam, tt)
        lim = self.limits(tt, fam)
        x0 = optimum.x_vector
        if optimum.family != self.family or not fam.feasible(x0, lim):
            raise InfeasibleDesignError("the optimum does not meet the changed limits")
        sig = optimum.objective
        r = refine(fam, tt, lim, self.objective, self.motion, x0, sig, self._tally)
        r.certificate, r.starts = None, [run_record(fam, r)]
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
        res = optimum(fam, tt, lim, self.objective, self.motion, x, sig, sig,
                      st.BEST_POINT, "", {"iter_count": 0}, None, {}, None)
        res.x0, res.starts, res.certificate, res.check_grid = x, [], None, None
        res.global_stage = {"coarse": state["n_coarse"], "points": len(state["pts"]),
                            "starts": 0, "scan": state["scanned"]}
        res.search = {"scan": state["scanned"], "scan_points": state["n_coarse"],
                      "points": len(state["pts"]), "ipopt_runs": 0,
                      "spacing": _spacing(fam, None), "finest": state["finest"]}
        return res

    def _tally(self, evaluations: int) -> None:
        """Count objective evaluations of the current solve."""
        self._evaluations = getattr(self, "_evaluations", 0) + evaluations

    def _sigmas(self, fam: Family):
        ob = self.objective

        def sigmas(xs):
            if not len(xs):
                return np.zeros(0)
            self._tally(len(xs))
            return ob.sigmas([fam.law(x) for x in xs])
        return sigmas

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
            pts = feasible_points(fam, lim)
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
        runs = [refine(fam, tt, lim, self.objective, self.motion, pts[i], float(vals[i]),
                       self._tally) for i in picked]
        check = None
        if certify:
            tc = time.perf_counter()
            dense = [p for p in fam.dense() if fam.feasible(p, lim)]
            dvals = sigmas(dense)
            k = int(np.argmin(dvals)) if dense else -1
            cur = min(r.objective for r in runs)
            if dense and dvals[k] < cur * (1 - tolerance):
                # a better basin: IPOPT from the grid's best point
                runs.append(refine(fam, tt, lim, self.objective, self.motion, dense[k],
                                   float(dvals[k]), self._tally))
            check = {"points": len(fam.dense()), "feasible": len(dense),
                     "best": float(dvals[k]) if dense else math.nan,
                     "best_x": fam.report(dense[k]) if dense else {},
                     "gap": (min(r.objective for r in runs) / float(dvals[k]) - 1)
                     if dense else math.nan,
                     "tolerance": tolerance, "time": time.perf_counter() - tc,
                     "spacing": _spacing(fam, fam.dense_shape)}
        # every run returns a feasible law (its start when IPOPT did not improve): the
        # best of them is the best law evaluated, whatever IPOPT's status
        records = [run_record(fam, r) for r in runs]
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

    def _law_independent(self, fam: Family, tt: Turntable, pts) -> RotationOptimum:
        """Every feasible law is optimal: the candidate with the lowest mean rate."""
        x0 = min(pts, key=lambda c: float(fam.mean_rate(c)))
        sigma = float(self.objective.sigma(fam.law(x0)))
        res = optimum(fam, tt, self.limits(tt, fam), self.objective, self.motion, x0, sigma,
                      sigma, st.LAW_INDEPENDENT, "", {"iter_count": 0}, None, {}, None)
        res.x0 = x0
        res.certificate = None
        res.starts = []
        res.search = {"scan": "law-independent", "scan_points": len(pts),
                      "points": len(pts), "ipopt_runs": 0, "spacing": _spacing(fam, None),
                      "finest": _spacing(fam, None)}
        return res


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
        A result of ``problem.solve``, whose ``sensitivity`` gives the first-order
        prediction and whose law starts the re-solve.
    limit : str
        A constraint name of the optimum (``"torque"``, ``"rate:x"``, ...).
    step : float
        The relaxation [SI unit of the limit], added on the limit's axis.
    local : bool, optional
        Re-solve by IPOPT alone from the optimum (:meth:`RotationProblem.resolve`)
        instead of the whole search (:meth:`RotationProblem.solve`, the default).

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

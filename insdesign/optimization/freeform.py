"""The error-optimal free-form periodic law: a direct transcription in CasADi + IPOPT.

The law is a periodic cubic spline through ``N`` knot angles ``a_i`` at ``t_i = i T / N``
on the design's rotation axis (single axis), written as a
:class:`~insdesign.models.rotation.Tabulated` law of those knots. For a period ``T`` it solves::

    minimise    sigma^2(a) / sigma_0^2          (the navigation objective, eq. 8,
                                                 :mod:`~insdesign.optimization.freeform_ocp`)
    subject to  |J alpha'' + b alpha'| + T_c + tau_vehicle <= T_max      (torque)
                |alpha'| <= rate limit
                (J alpha'' + b alpha') alpha' + (T_c + tau_vehicle) |alpha'| <= P_max
                c - R / 2 <= alpha <= c + R / 2   (swing, R = turntable.angle_range)

at 8 points per knot interval (``alpha = B0 a`` etc.: the constraints are linear in the
knots but for the power), with ``tau_vehicle`` the bound of the vehicle's and the
coupling terms over the mission (:func:`insdesign.models.turntable.vehicle_torque_bounds`, the
one :mod:`~insdesign.optimization.families` adds), ``c`` a free centre and ``sigma_0`` the
objective at the start. IPOPT gets the exact gradient (reverse-mode AD of the CasADi
graph) and a limited-memory Hessian.

The start is the best sinusoid on the same limits (:class:`RotationProblem`, family
``sinusoidal``), sampled at the knots; the spline through them is the sinusoid to about
1e-6 rad, so the free-form law contains it and can only do better (a solve that ends
worse than its start keeps the start). The period is that sinusoid's; its multiples
(``multiples``, each started from the free-form law at the sinusoid's period repeated,
which they contain) and other periods (``periods``) can be added. The NLP's objective
runs on a grid of at most :data:`OCP_STEP`; the referee keeps the design's step. When
the turntable check on :data:`CHECK_SAMPLES` finds a limit exceeded between the NLP's
constraint points, that limit is tightened by its overshoot and the NLP re-solved (at
most :data:`TIGHTEN` times), and only then is the law scaled about its centre.

The final value always comes from :meth:`insdesign.analyses.objective.NavigationObjective.sigma`
(whatever objective the package has, so the comparison with the sinusoid is on the same
terms). If no candidate beats the sinusoid, the sinusoid's knots are returned with status
``NOT_IMPROVED`` (``success`` false: nothing better than the sinusoid was found).

The initial state (an objective that starts from the design's alignment): when the
objective has ``initial_state_terms(law)`` (an
:class:`~insdesign.optimization.freeform_ocp.InitialState` or a mapping of its fields),
the terms are held fixed in one IPOPT solve and updated at the new law between
:data:`OUTER_ITERATIONS` solves (a fixed-point loop).

Verification (in the result): the turntable check of :func:`insdesign.models.turntable.
turntable_load` with the vehicle's manoeuvres on the samples of ``insdesign check
--strict`` and on four times as many, and the objective on a grid of half the step
(``mesh``). A law the check rejects is never called an optimum.
"""

from __future__ import annotations

import math
import time

import casadi as ca
import numpy as np
from scipy.optimize import OptimizeResult

from insdesign.analyses.objective import NavigationObjective
from insdesign.core.errors import ArgumentError
from insdesign.models.rotation import Sinusoidal, Tabulated
from insdesign.models.turntable import Turntable, design_motion, vehicle_torque_bounds
from insdesign.models.turntable_load import turntable_load
from insdesign.optimization import result as st
from insdesign.optimization.freeform_ocp import FreeformObjective, InitialState, spline_basis
from insdesign.optimization.result import Infeasibility

#: IPOPT settings (limited-memory Hessian: the objective's exact Hessian is dense in the
#: knots and costs N reverse sweeps). The objective is flat near the optimum (the variance
#: moves by a few 1e-3 over the
#: whole search), so IPOPT accepts a point once the variance (scaled to 1 at the start)
#: changes by less than 1e-5 over 3 iterations (5e-6 of sigma: about 2 cm on the
#: default design).
_IPOPT = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
          "ipopt.tol": 1e-9, "ipopt.acceptable_tol": 1e-4, "ipopt.acceptable_iter": 3,
          "ipopt.acceptable_obj_change_tol": 1e-5, "ipopt.max_iter": 150,
          "ipopt.hessian_approximation": "limited-memory",
          "ipopt.constr_viol_tol": 1e-9, "ipopt.mu_strategy": "adaptive"}
#: Constraint points per knot interval.
CONSTRAINT_POINTS = 8
#: Samples over the period of the turntable check: those of ``insdesign check --strict``
#: (:func:`insdesign.models.turntable_load.check_feasible`), and four times as many for the refined
#: check in ``mesh``.
CHECK_SAMPLES = 4000
#: Default knots of the spline.
KNOTS = 24
#: Largest step [s] of the NLP's objective grid (the referee, the design's
#: ``NavigationObjective``, keeps its own step): the NLP on a 4-s grid costs a quarter
#: of the 1-s one; the sinusoid's objective moves by 2.3e-4 relative between the two on
#: the default design, against a gain of about 2.6e-3.
OCP_STEP = 4.0
#: Relative back-off of every limit in the NLP (the check on the refined mesh then has
#: room for the spline between constraint points).
BACKOFF = 1e-4
#: Multiples of the best sinusoid's period the free-form law is solved at by default:
#: the period alone, for time (on the default design ``(1, 2)`` gives 4413.3 m instead of
#: 4420.7 m, against the sinusoid's 4431.9 m, at 73 s CPU instead of about 20 s).
MULTIPLES = (1,)
#: Solves with tightened limits when the turntable check finds a limit exceeded between
#: the NLP's constraint points (after them the law is scaled about its centre).
TIGHTEN = 3
#: Outer (fixed-point) iterations when the objective has an initial-state term that
#: depends on the law (``NavigationObjective.initial_state_terms``).
OUTER_ITERATIONS = 3


class FreeformResult(OptimizeResult):
    """Result of :func:`freeform_law`.

    Attributes
    ----------
    law : insdesign.models.rotation.Tabulated
        The optimal law: the periodic cubic spline through ``knot_angles``.
    period : float
        [s]
    knot_times, knot_angles : ndarray (N,)
        [s], [rad]: the law's ``rotation.sample_times`` and ``rotation.sample_angles``.
    objective : float
        :meth:`insdesign.analyses.objective.NavigationObjective.sigma` of the law [m].
    sinusoid : dict
        The best sinusoid on the same limits: ``amplitude`` [rad], ``period`` [s],
        ``objective`` [m], ``status``.
    gain : float
        ``sinusoid objective - objective`` [m] (>= 0).
    candidates : list of dict
        Each period solved: ``period`` [s], ``objective`` [m], ``solver_status``,
        ``iterations``.
    mesh : dict
        The refined-mesh check: ``objective_half_step`` [m] (the law on a grid of half
        the step), ``sinusoid_half_step`` [m], ``peak_torque_nlp`` (the largest torque
        at the NLP's constraint points, with the vehicle bound), ``peak_torque_check``
        [N*m] (the turntable check on ``check_samples`` samples over the period and the
        manoeuvres, the one ``insdesign check --strict`` runs), ``peak_torque_refined``
        and ``feasible_refined`` (the same on four times as many samples).
    load : insdesign.models.turntable_load.TurntableLoad
        The turntable check of the law (margins with the vehicle's manoeuvres).
    peaks : dict
        ``torque`` [N*m], ``rate`` [rad/s], ``power`` [W], ``swing`` [rad], ``margin`` (1).
    scale : float
        The factor the law was scaled by about its centre to pass the check (1: none).
    status : int
        :data:`~insdesign.optimization.OPTIMAL` (or ``ACCEPTABLE``) when IPOPT converged
        and the law passes the turntable check; ``NOT_IMPROVED`` when it does not beat
        the sinusoid (the sinusoid's knots are returned); ``NOT_CONVERGED`` otherwise.
    success, message, solver_status, iterations, solve_time
        As :class:`~insdesign.optimization.RotationOptimum`.
    """


def _limits(design, tt: Turntable, axis: str, motion) -> dict:
    p = tt.axis(axis)
    veh = float(vehicle_torque_bounds(tt, motion, (axis,))[axis])
    return {"J": p["inertia"], "b": p["viscous_friction"], "Tc": p["coulomb_friction"],
            "torque": p["max_torque"], "rate": p["max_rate"], "power": p["max_power"],
            "range": p["angle_range"], "vehicle": veh}


def _start(design, objective, tt, motion, sinusoid=None):
    """The best sinusoid on the design's limits (family ``sinusoidal``)."""
    if sinusoid is not None:
        return sinusoid
    from insdesign.optimization.problem import RotationProblem
    prob = RotationProblem(design, "sinusoidal", objective, isolated=False, motion=motion)
    return prob.solve()


def solve_knots(fo: FreeformObjective, period: float, a0: np.ndarray, lim: dict,
                initial: InitialState | None = None, backoff: float = BACKOFF,
                factors: dict | None = None, phases: int = 1) -> tuple[np.ndarray, dict]:
    """One IPOPT solve of the knots at a fixed period from ``a0``; returns the knots
    [rad] and IPOPT's stats. ``factors`` (``torque``, ``rate``, ``power``, ``range``)
    scale the limits the NLP holds (the tightening after a failed turntable check).

    ``phases`` > 1: the mean of the variance over the law started at ``p T / phases``
    (the objective's robust statistic, :mod:`insdesign.analyses.objective.phases`; the alignment
    term of the unshifted law for every phase, as the objective has it), exact when the
    shift is a whole number of knots (``N`` a multiple of ``phases``), else phase 0
    alone."""
    f = {"torque": 1.0, "rate": 1.0, "power": 1.0, "range": 1.0, **(factors or {})}
    N = a0.size
    B0, B1, _ = fo.basis(period, N)
    tc = np.arange(N * CONSTRAINT_POINTS) * (period / (N * CONSTRAINT_POINTS))
    C0, C1, C2 = spline_basis(period, N, tc)
    opti = ca.Opti()
    a = opti.variable(N)
    P = int(phases) if phases > 1 and N % int(phases) == 0 else 1
    var = 0.0
    for p in range(P):
        sh = p * N // P
        ap = a if sh == 0 else ca.vertcat(a[sh:], a[:sh])    # started T p / P later
        var = var + fo.total(ca.mtimes(ca.DM(B0), ap), ca.mtimes(ca.DM(B1), ap),
                             initial) / P
    v0 = float(ca.Function("v0", [a], [var])(a0))
    # ---- objective: the navigation objective's variance, scaled to 1 at the start
    opti.minimize(var / v0)
    # ---- turntable limits at the constraint points, as value / limit <= 1
    k = 1.0 - backoff
    rate = ca.mtimes(ca.DM(C1), a)
    tq = lim["J"] * ca.mtimes(ca.DM(C2), a) + lim["b"] * rate
    fixed = lim["Tc"] + lim["vehicle"]
    if lim["torque"] <= fixed:
        raise Infeasibility("friction", "freeform", "max_torque", fixed,
                            lim["torque"]).error()
    room = (lim["torque"] - fixed) * k * f["torque"]
    opti.subject_to(opti.bounded(-1.0, tq / room, 1.0))
    opti.subject_to(opti.bounded(-1.0, rate / (lim["rate"] * k * f["rate"]), 1.0))
    if math.isfinite(lim["power"]):
        pw = tq * rate + fixed * ca.sqrt(rate * rate + 1e-12)
        opti.subject_to(pw / (lim["power"] * k * f["power"]) <= 1.0)
    if math.isfinite(lim["range"]):
        c = opti.variable()
        ang = ca.mtimes(ca.DM(C0), a)
        half = lim["range"] / 2 * k * f["range"]
        opti.subject_to(opti.bounded(-1.0, (ang - c) / half, 1.0))
        opti.set_initial(c, 0.5 * (float(np.max(C0 @ a0)) + float(np.min(C0 @ a0))))
    opti.set_initial(a, a0)
    opti.solver("ipopt", dict(_IPOPT))
    try:
        sol = opti.solve()
        av, stats = np.asarray(sol.value(a), float).ravel(), sol.stats()
    except RuntimeError:
        av, stats = np.asarray(opti.debug.value(a), float).ravel(), opti.stats()
    return av, stats


def _tighten(factors: dict, violations, lim: dict) -> dict:
    """Tighter NLP limits after a turntable check found ``violations`` between the
    constraint points: each violated limit by its overshoot (the torque's by the excess
    over the room the law's own torque has), with 1e-4 to spare."""
    f = dict(factors)
    for m in violations:
        key = {"angle_range": "range"}.get(m.name, m.name)
        if m.name == "torque":
            room = lim["torque"] - lim["Tc"] - lim["vehicle"]
            cut = (m.peak - m.limit) / room
            f[key] = f.get(key, 1.0) * max(0.5, 1.0 - cut - 1e-4)
        else:
            f[key] = f.get(key, 1.0) * max(0.5, m.limit / m.peak * (1.0 - 1e-4))
    return f


#: Sensor-state prefix of the error-state layout -> the free-form graph's constant source.
_CONSTANT_SOURCE = {"bg": "gyro.bias", "ba": "accel.bias", "sfg": "gyro.scale_factor",
                    "sfa": "accel.scale_factor", "asg": "gyro.scale_factor_asymmetry",
                    "mg": "gyro.misalignment", "ma": "accel.misalignment"}


def _initial_state(terms, fo=None) -> InitialState | None:
    """The objective's initial-state terms at a law as the graph's :class:`InitialState`.

    ``terms`` is an :class:`InitialState`, None (a perfect alignment), or the mapping of
    :meth:`insdesign.analyses.objective.NavigationObjective.initial_state_terms` (``response``
    ``Y_j`` at the end ``times`` with their ``weights``, ``P_nn``, ``P_nz`` on the
    ``sensor_names``): then ``A`` is ``sqrt(w_j) Y_j`` at the end times of the graph
    ``fo`` (the same times on both grids), and ``P_nz`` keeps the columns of the random
    constants (the Gauss-Markov states' cross terms are left out of the graph; the final
    value is the objective's own, which has them). None if the end times differ."""
    if terms is None or isinstance(terms, InitialState):
        return terms
    if "A" in terms:
        return InitialState(np.asarray(terms["A"], float), np.asarray(terms["P_nn"], float),
                            dict(terms.get("P_nz", {})))
    times = np.asarray(terms["times"], float)
    want = fo.ends.times
    idx = np.searchsorted(times, want)
    if idx.max(initial=0) >= times.size or not np.allclose(times[idx], want, atol=1e-6):
        return None
    Y = np.asarray(terms["response"], float)[idx]                     # (M, 2, 9)
    A = (np.sqrt(fo.ends.weights)[:, None, None] * Y).reshape(-1, Y.shape[-1])
    P_nz = np.asarray(terms["P_nz"], float)
    cols = {}
    axes = "xyz"
    for c, name in enumerate(terms["sensor_names"]):
        kind, _, sub = name.partition("_")
        src = _CONSTANT_SOURCE.get(kind)
        if src is None or not np.any(P_nz[:, c]):
            continue
        cols[(src,) + tuple(axes.index(ch) for ch in sub)] = P_nz[:, c]
    return InitialState(A, np.asarray(terms["P_nn"], float), cols)


def knot_law(period: float, knots: np.ndarray, axis: str) -> Tabulated:
    """The :class:`~insdesign.models.rotation.Tabulated` law of ``knots`` [rad] at
    ``i * period / N``."""
    N = len(knots)
    return Tabulated(np.arange(N) * (period / N), np.asarray(knots, float), period=period,
                     axes=(axis,))


def _check(law, tt, motion, samples):
    return turntable_load(law, tt, samples=samples, motion=motion)


def _repair(period, knots, axis, tt, motion, samples):
    """Scale the law about its centre until the turntable check passes: the swing, rate
    and the law's own torque all shrink with the scale. Returns (knots, scale, load)."""
    kn = np.asarray(knots, float)
    law = knot_law(period, kn, axis)
    load = _check(law, tt, motion, samples)
    if load.feasible:
        return kn, 1.0, load
    c = 0.5 * (kn.max() + kn.min())
    s = 1.0
    for m in load.violations:
        if m.name == "angle_range":
            sw = law.swing()[0]
            s = min(s, m.limit / (sw[1] - sw[0]))
        elif m.limit > 0 and math.isfinite(m.limit):
            s = min(s, m.limit / m.peak)
    for _ in range(20):
        s *= 1.0 - 1e-6
        kk = c + s * (kn - c)
        law = knot_law(period, kk, axis)
        load = _check(law, tt, motion, samples)
        if load.feasible:
            return kk, s, load
        s *= 0.999
    return kn, 1.0, _check(knot_law(period, kn, axis), tt, motion, samples)


def freeform_law(design, intervals: int = KNOTS, objective: NavigationObjective | None = None,
                 evaluate: bool = True, periods=None, sinusoid=None,
                 motion=None, multiples=MULTIPLES) -> FreeformResult:
    """The free-form periodic law that minimises the navigation objective under every
    turntable limit (see the module docstring).

    Parameters
    ----------
    design : insdesign.design.Design
    intervals : int
        Knots of the periodic spline (one knot interval each), at least 12.
    objective : NavigationObjective, optional
        The referee of the final value (built from the design when omitted).
    evaluate : bool
        Also evaluate the refined-mesh objective check (``mesh``).
    periods : sequence of float, optional
        Other periods [s] to solve at (each from a sinusoid at that period).
    multiples : sequence of int
        Multiples of the best sinusoid's period to solve at, each started from the
        free-form law at that period repeated (so never worse); default
        :data:`MULTIPLES`.
    sinusoid : RotationOptimum, optional
        The best sinusoid, when already solved.
    motion : VehicleMotion, optional
        The vehicle's manoeuvres (default from the design).

    Returns
    -------
    FreeformResult

    Raises
    ------
    ArgumentError
        For fewer than 12 knots.
    InfeasibleDesignError
        When no sinusoid meets the limits (there is no start).
    """
    t0 = time.perf_counter()
    N = int(intervals)
    if N < 12:
        raise ArgumentError(f"intervals must be at least 12 knots, got {N}")
    axis = design.rotation.axis
    tt = Turntable.from_design(design)
    motion = design_motion(design) if motion is None else motion
    ob = objective or NavigationObjective(design)
    lim = _limits(design, tt, axis, motion)
    best_sin = _start(design, ob, tt, motion, sinusoid)
    A0, T0 = float(best_sin.x["amplitude"]), float(best_sin.x["period"])
    sig_sin = float(ob.sigma(Sinusoidal(A0, T0, axis)))
    fo = FreeformObjective(design, dt=max(ob.dt, min(OCP_STEP, T0 / 100)), axis=axis,
                           abs_smoothing=ob.abs_smoothing, kind=ob.kind, window=ob.window,
                           sources=ob.sources)
    # the candidates: the sinusoid's period, its multiples (started from the free-form
    # law at T0 repeated, which they contain), and any other periods asked for (started
    # from a sinusoid of the J0-zero amplitude at that period)
    cand = [(T0, 1)] + [(m * T0, int(m)) for m in multiples if int(m) > 1] \
        + [(float(T), 0) for T in (periods or ()) if abs(T - T0) > 1e-9 * T0]
    hook = getattr(ob, "initial_state_terms", None)
    candidates, best = [], None
    base = None
    for T, m in cand:
        if m > 1 and base is not None:
            a = np.tile(base, m)
        else:
            n_t = N * max(m, 1) if m else max(N, int(round(N * T / T0)))
            a = A0 * np.sin(2 * math.pi * np.arange(n_t) * (T / n_t) / (T0 if m else T))
            if not _check(knot_law(T, a, axis), tt, motion, CHECK_SAMPLES).feasible:
                a = a * 0.5     # the J0 sinusoid at this period does not fit
        a_start = a.copy()
        stats, its = {}, 0
        factors = {}
        for outer in range(OUTER_ITERATIONS if callable(hook) else 1):
            init = _initial_state(hook(knot_law(T, a, axis)), fo) if callable(hook) else None
            for _ in range(TIGHTEN):
                a, stats = solve_knots(fo, T, a, lim, init, factors=factors,
                                       phases=getattr(ob, "phases", 1))
                its += int(stats.get("iter_count", 0))
                load = _check(knot_law(T, a, axis), tt, motion, CHECK_SAMPLES)
                if load.feasible:
                    break
                factors = _tighten(factors, load.violations, lim)
        kn, scale, load = _repair(T, a, axis, tt, motion, CHECK_SAMPLES)
        law = knot_law(T, kn, axis)
        sig = float(ob.sigma(law)) if load.feasible else math.inf
        start_law = knot_law(T, a_start, axis)
        start_load = _check(start_law, tt, motion, CHECK_SAMPLES)
        if start_load.feasible:
            s0 = float(ob.sigma(start_law))
            if s0 < sig:        # IPOPT ended worse than its start: keep the start
                kn, scale, load, law, sig = a_start, 1.0, start_load, start_law, s0
        if m == 1:
            base = kn
        rec = {"period": T, "knots": int(kn.size), "objective": sig,
               "solver_status": stats.get("return_status", "unknown"),
               "iterations": its, "scale": scale, "feasible": bool(load.feasible)}
        candidates.append(rec)
        if best is None or sig < best[0]:
            best = (sig, T, kn, law, load, stats, scale)
    sig, T, kn, law, load, stats, scale = best
    solver_status = stats.get("return_status", "unknown")
    status = {"Solve_Succeeded": st.OPTIMAL,
              "Solved_To_Acceptable_Level": st.ACCEPTABLE}.get(solver_status,
                                                                st.NOT_CONVERGED)
    if not (sig <= sig_sin):
        # no improvement on the sinusoid (or no feasible free-form law): the sinusoid's
        # knots, the start, are returned
        T = T0
        kn = A0 * np.sin(2 * math.pi * np.arange(N) / N)
        kn, scale, load = _repair(T, kn, axis, tt, motion, CHECK_SAMPLES)
        law = knot_law(T, kn, axis)
        sig = float(ob.sigma(law))
        status = st.NOT_IMPROVED
    if not load.feasible:
        status = st.NOT_CONVERGED
    message = st.STATUS_MESSAGES[status]
    if status == st.NOT_IMPROVED:
        message = ("the free-form solve did not improve on the best sinusoid, whose knots "
                   "are returned")
    N = kn.size
    tc = np.arange(N * CONSTRAINT_POINTS) * (T / (N * CONSTRAINT_POINTS))
    _, C1, C2 = spline_basis(T, N, tc)
    nlp_tq = float(np.max(np.abs(lim["J"] * (C2 @ kn) + lim["b"] * (C1 @ kn)))) \
        + lim["Tc"] + lim["vehicle"]
    res = FreeformResult(
        law=law, period=float(T), knot_times=np.arange(N) * (T / N), knot_angles=kn,
        objective=sig, sinusoid={"amplitude": A0, "period": T0, "objective": sig_sin,
                                 "status": int(best_sin.status)},
        gain=sig_sin - sig, candidates=candidates, load=load, scale=scale,
        peaks={"torque": load.margin("torque").peak, "rate": load.margin("rate").peak,
               "power": load.margin("power").peak,
               "swing": load.margin("angle_range").peak,
               "margin": min(m.margin for m in load.margins)},
        status=status, success=status >= 0 and load.feasible, message=message,
        solver_status=solver_status, iterations=int(stats.get("iter_count", -1)),
        axis=axis, knots=N, vehicle_torque=lim["vehicle"],
        mesh={"peak_torque_nlp": nlp_tq, "peak_torque_check": load.margin("torque").peak,
              "check_samples": CHECK_SAMPLES})
    fine_load = _check(law, tt, motion, 4 * CHECK_SAMPLES)
    res.mesh.update(peak_torque_refined=fine_load.margin("torque").peak,
                    feasible_refined=bool(fine_load.feasible),
                    refined_samples=4 * CHECK_SAMPLES)
    if evaluate:
        fine = NavigationObjective(design, dt=ob.dt / 2)
        res.mesh["objective_half_step"] = float(fine.sigma(law))
        res.mesh["sinusoid_half_step"] = float(fine.sigma(Sinusoidal(A0, T0, axis)))
        res.mesh["step"] = ob.dt / 2
    res.solve_time = time.perf_counter() - t0
    res.units = {"period": "s", "knot_times": "s", "knot_angles": "rad", "objective": "m",
                 "gain": "m", "vehicle_torque": "N*m",
                 "peaks": {"torque": "N*m", "rate": "rad/s", "power": "W", "swing": "rad",
                           "margin": "1"}}
    return res


def law_keys(res: FreeformResult) -> dict:
    """The ``[rotation]`` keys (values with units) of a free-form result's tabulated law."""
    times = ", ".join(f'"{t!r} s"' for t in res.knot_times)
    angles = ", ".join(f'"{a!r} rad"' for a in res.knot_angles)
    return {"law": "tabulated", "axis": res.axis, "period": f'"{float(res.period)!r} s"',
            "sample_times": f"[{times}]", "sample_angles": f"[{angles}]",
            "heading_isolation": "off"}


def freeform_optimum(design, objective: NavigationObjective | None = None,
                     sinusoid=None, motion=None, **kw):
    """:func:`freeform_law` as a :class:`~insdesign.optimization.RotationOptimum` (family
    ``"freeform"``), the result type of every family, for the CLI, the trade table and the
    report; the free-form details are its ``freeform`` dict (knots, the best sinusoid,
    the gain, the mesh check, the candidates).

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose mission, IMU, turntable and ``rotation.axis`` the law is for.
    objective : NavigationObjective, optional
        The referee of the final value (built from the design when omitted).
    sinusoid : RotationOptimum, optional
        The best sinusoid, when already solved (the start and the reference).
    motion : VehicleMotion, optional
        The vehicle's manoeuvres (default from the design).
    **kw
        Further keywords of :func:`freeform_law`: ``intervals``, ``evaluate``,
        ``periods``, ``multiples``.

    Returns
    -------
    RotationOptimum
        Family ``"freeform"``, ``x`` its period [s] and knot count, ``x_vector`` the
        period and the knot angles [rad], ``sigma_ref`` the best sinusoid's objective
        [m].

    Raises
    ------
    InfeasibleDesignError
        When no sinusoid meets the limits (there is no start).
    """
    from insdesign.optimization.families import J0_ZERO
    from insdesign.optimization.result import RotationOptimum
    ob = objective or NavigationObjective(design)
    r = freeform_law(design, objective=ob, sinusoid=sinusoid, motion=motion, **kw)
    load, ax = r.load, r.axis
    per_axis = {ax: {k: load.margin(k, ax).peak
                     for k in ("torque", "rate", "power", "angle_range")}}
    rate = load.rate[ax]
    peaks = dict(r.peaks, mean_rate=float(np.mean(np.abs(rate))), per_axis=per_axis)
    active = [m.name for m in load.margins if math.isfinite(m.limit) and m.margin < 1e-3]
    opt = RotationOptimum(
        family="freeform", option=None, isolated=False, label="freeform", axes=(ax,),
        x={"period": r.period, "knots": float(r.knots)}, objective=r.objective,
        objective_unit="m", objective_kind=ob.kind, objective_window=ob.window,
        objective_name=f"horizontal position sigma, {ob.kind}", status=r.status,
        success=bool(r.success), message=r.message, solver_status=r.solver_status,
        x_vector=np.r_[r.period, r.knot_angles], active_constraints=active,
        multipliers={}, sensitivity={}, peaks=peaks,
        constraint_peaks={"torque": r.mesh["peak_torque_nlp"]}, law=r.law, load=load,
        sigma_ref=r.sinusoid["objective"], iterations=r.iterations,
        paper_amplitude=J0_ZERO, options={}, certificate=None,
        starts=[{"x0": {"amplitude": r.sinusoid["amplitude"],
                        "period": r.sinusoid["period"]},
                 "start_objective": r.sinusoid["objective"], "objective": r.objective,
                 "status": int(r.status)}])
    opt.freeform = freeform_record(r)
    opt.solve_time = r.solve_time
    return opt


def freeform_record(r: FreeformResult) -> dict:
    """The JSON-ready free-form details (SI) with their ``units``."""
    return {"axis": r.axis, "period": r.period, "knots": int(r.knots),
            "knot_times": [float(t) for t in r.knot_times],
            "knot_angles": [float(a) for a in r.knot_angles],
            "objective": r.objective, "sinusoid": dict(r.sinusoid), "gain": r.gain,
            "gain_fraction": r.gain / r.sinusoid["objective"]
            if r.sinusoid["objective"] > 0 else 0.0,
            "vehicle_torque": r.vehicle_torque, "scale": r.scale, "mesh": dict(r.mesh),
            "candidates": list(r.candidates), "solve_time": r.solve_time,
            "margins": [{"name": m.name, "axis": m.axis, "peak": m.peak,
                         "limit": m.limit, "margin": m.margin} for m in r.load.margins],
            "units": {"period": "s", "knot_times": "s", "knot_angles": "rad",
                      "objective": "m", "gain": "m", "gain_fraction": "1",
                      "vehicle_torque": "N*m", "scale": "1", "solve_time": "s",
                      "sinusoid": {"amplitude": "rad", "period": "s", "objective": "m"},
                      "mesh": {"objective_half_step": "m", "sinusoid_half_step": "m",
                               "peak_torque_nlp": "N*m", "peak_torque_check": "N*m",
                               "peak_torque_refined": "N*m", "step": "s"},
                      "candidates": {"period": "s", "objective": "m"},
                      "margins": {"peak": "SI of the limit (N*m, rad/s, W, rad)",
                                  "limit": "SI of the limit", "margin": "1"}}}


__all__ = ["FreeformResult", "freeform_law", "freeform_optimum", "freeform_record",
           "solve_knots", "knot_law", "law_keys"]

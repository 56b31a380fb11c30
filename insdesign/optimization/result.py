"""Results of the rotation-law optimiser: numbers, an integer status, the solver's message.

In the style of :class:`scipy.optimize.OptimizeResult`: ``status`` is an integer code
(:data:`STATUS_MESSAGES`), ``success`` is ``status >= 0``, ``message`` is the solver's
one-line account of the status, and IPOPT's own return status is kept apart in
``solver_status``. The sentences a person reads about a result ("another 0.1 N*m of
torque would lower the objective by ...", why a limit is infeasible) are made by
:mod:`insdesign.presentation` from these numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import OptimizeResult

from insdesign.core.errors import ArgumentError, InfeasibleDesignError
from insdesign.core.tables import Tabular
from insdesign.optimization.infeasibility import infeasibility_message

#: Peaks of :attr:`RotationOptimum.peaks` and their SI units.
_PEAK_SI = {"torque": "N*m", "rate": "rad/s", "power": "W", "swing": "rad",
            "mean_rate": "rad/s"}

# Status codes. ``status >= 0`` (``success``): the result is a feasible law, the best of
# every law the search evaluated (the scan, its zoom, IPOPT's iterates, the starts given
# and the design's own law); the codes say how it was reached. ``status < 0``: a failed
# sub-solve (an IPOPT run, an indexing scheme, a Pareto point), listed in ``failures``
# and ``starts``; a whole solve with no feasible law raises InfeasibleDesignError.
# None of them bounds the distance to the global optimum: the search states what it
# evaluated (``search``), see the docstring of RotationOptimum.

#: IPOPT converged (``Solve_Succeeded``) at the returned law: a local optimum (first-
#: order conditions met in its basin), the best law evaluated.
OPTIMAL = 0
#: IPOPT stopped at its acceptable tolerance (``Solved_To_Acceptable_Level``).
ACCEPTABLE = 1
#: IPOPT could not move further from a feasible point
#: (``Search_Direction_Becomes_Too_Small``, typically started at the optimum, as in a
#: warm-started Pareto point): a converged, feasible point.
STALLED = 2
#: (Kept for compatibility; no longer returned: a better point of the dense check grid
#: starts IPOPT again and the better law is returned.)
LOCAL = 3
#: The objective does not depend on the law (e.g. every error source of the IMU is
#: zero): every feasible law is optimal. IPOPT is not run; the feasible start with the
#: lowest mean rate (the least wear on the turntable) is returned.
LAW_INDEPENDENT = 4
#: The best law evaluated is a point of the scan (or a start), not a converged IPOPT
#: iterate: IPOPT, started there, did not improve on it (its run is listed with its own
#: status). A feasible law, the best found; not a stationary point.
BEST_POINT = 5
#: No law of the family that the search evaluated beats the design's own law, which is
#: returned (its parameters, in its own family): keep the design's law.
DESIGN_LAW = 6
#: IPOPT did not converge (a sub-solve); ``x`` is its last iterate.
NOT_CONVERGED = -1
#: IPOPT did not improve on its start (a sub-solve), which it returns; not an optimum,
#: and its bounds are not reported as active.
NOT_IMPROVED = -2
#: The solver's point is not a valid law of the family (its peaks are NaN).
INVALID_LAW = -3
#: No law of the family meets the turntable limits (a scheme of an indexing family, a
#: point of a Pareto curve, a row of a trade table; a single solve raises
#: :class:`~insdesign.core.errors.InfeasibleDesignError` instead).
INFEASIBLE = -4

#: Status code -> the solver's message.
STATUS_MESSAGES = {
    OPTIMAL: "best law found; IPOPT converged there (a local optimum)",
    ACCEPTABLE: "best law found; IPOPT converged there to its acceptable tolerance",
    STALLED: "best law found; IPOPT stopped there with a search direction too small to "
             "make progress",
    LOCAL: "a local optimum: a point of the check grid is better",
    LAW_INDEPENDENT: "the objective does not depend on the rotation law, so every "
                     "feasible law is optimal; the one with the lowest mean rate is "
                     "returned",
    BEST_POINT: "best law found, a point of the scan: IPOPT started there did not improve "
                "on it (a feasible law, not a converged optimum)",
    DESIGN_LAW: "no law found beats the design's own law, which is returned: keep it",
    NOT_CONVERGED: "IPOPT did not converge (or spent its evaluation budget); the values "
                   "are its last iterate",
    NOT_IMPROVED: "IPOPT did not improve on its start, so the start is kept",
    INVALID_LAW: "the solver's point is not a valid law of the family",
    INFEASIBLE: "no law of the family meets the turntable limits",
}


class RotationOptimum(OptimizeResult, Tabular):
    """Result of :func:`~insdesign.optimization.optimize_rotation` (an ``OptimizeResult``).

    A :class:`~insdesign.core.tables.Tabular` of one row (the optimum's variables, objective,
    status, peaks and sensitivities, SI; optima of several families or designs concatenate
    with ``pandas.concat``): ``.to_pandas()``, ``.export(path)``; ``.plot()`` draws the
    optimal law over one period against the turntable's limits.

    Attributes
    ----------
    family : str
        Law family (:data:`~insdesign.optimization.FAMILIES`).
    option : str or None
        The family's discrete choice (the indexing scheme).
    isolated : bool
        Heading isolation (the inner axis in the navigation frame).
    axes : tuple of str
        The axes the law drives.
    x : dict
        Optimal parameters, SI (``amplitude`` [rad], ``period`` [s], ...).
    x_vector : ndarray
        The same as the family's decision variables, SI.
    objective : float
        The objective [m] (``objective_unit``): a statistic of the horizontal position
        sigma, ``objective_kind`` (``analysis.objective``).
    objective_unit, objective_kind : str
        ``"m"`` and the statistic (``"end-window"``, ``"final"``, ``"mission-rms"``).
    objective_window : float
        The window fraction of ``"end-window"``.
    status : int
        A code of :data:`STATUS_MESSAGES`: 0 :data:`OPTIMAL`, 1 :data:`ACCEPTABLE`, 2
        :data:`STALLED` (IPOPT converged at the returned law), 4 :data:`LAW_INDEPENDENT`,
        5 :data:`BEST_POINT` (a scan point IPOPT did not improve), 6
        :data:`DESIGN_LAW` (the design's own law is the best found). Negative codes
        are those of failed sub-solves (``failures``): -1 :data:`NOT_CONVERGED`, -2
        :data:`NOT_IMPROVED`, -3 :data:`INVALID_LAW`, -4 :data:`INFEASIBLE`. Limits
        that neither any law of the family nor the design's own law can meet raise
        :class:`~insdesign.core.errors.InfeasibleDesignError`.
    success : bool
        ``status >= 0``: a feasible law, the best of every law evaluated, the design's
        own included. It is **not** a certificate of global optimality (see
        ``search``).
    message : str
        The solver's account of ``status``.
    solver_status : str
        IPOPT's return status (``"Solve_Succeeded"``, ...; ``""`` when IPOPT was not run).
    active_constraints : list of str
        Limits (``torque``, ``rate``, ``power``, ``angle_range``; ``torque:x`` etc. for a
        dual-axis family) and variable bounds (``period_max``, ...) that hold with
        equality at the optimum. Bounds are never listed for :data:`NOT_IMPROVED`.
    multipliers : dict
        Raw IPOPT multipliers of the scaled constraints ``peak / limit <= 1``.
    sensitivity : dict
        Limit -> ``d objective / d limit`` [m per SI unit of the limit], zero for a slack
        limit; limits the turntable does not have are absent.
    peaks : dict
        The law's sampled peaks over a period and the mission's manoeuvres: torque
        [N*m], rate [rad/s], power [W], swing [rad] (the largest over the axes), mean
        rate [rad/s], margin (the smallest, 1), and ``per_axis``.
    constraint_peaks : dict
        The peaks the constraints bound (closed forms with the vehicle bounds), by
        constraint name [SI].
    law : insdesign.models.rotation.RotationLaw or None
        The optimal law (None for :data:`INVALID_LAW`).
    load : insdesign.models.turntable_load.TurntableLoad or None
        Its load on the turntable, with the vehicle's manoeuvres.
    search : dict
        What the search evaluated, all it claims: ``evaluations`` (objective
        evaluations in all), ``scan`` (``"coarse"``, or ``"feasibility"`` when no coarse
        point met the limits and the whole box was searched), ``scan_points``,
        ``points`` (with the zoom), ``ipopt_runs``, ``spacing`` and ``finest`` (per free
        variable: ``scale`` ``"log"`` with ``step`` the ratio's excess over 1, or
        ``"lin"`` with ``step`` in SI): the best law found in that many evaluations at
        that spacing. Valleys of the objective narrower than the spacing can be missed;
        no bound on the distance to the global optimum is claimed.
    design_law : dict
        The design's own law on the same objective and turntable: ``label``,
        ``family``, ``option``, ``x`` (SI, when a law of a family), ``objective`` [m],
        ``feasible``, ``why`` (why not).
    improvement : float
        ``design_law objective - objective`` [m] (>= 0 when the design's law is
        feasible; NaN when it is not).
    failures : list of dict
        Every failed sub-solve: ``what`` (the family and option), ``status`` (< 0),
        ``message`` (and, for an IPOPT run, ``x0``, ``start_objective``, ``objective``,
        ``solver_status``).
    certificate, check_grid : dict or None
        With ``certify``: a dense check grid on the same objective (``points``,
        ``feasible``, ``best`` [m], ``best_x`` (SI), ``gap`` (``objective / best - 1``),
        ``tolerance``, ``time`` [s], ``spacing``); a check at a finer spacing, not a
        bound. None when not computed.
    starts : list of dict
        The IPOPT runs: start ``x0`` (SI), its objective, the end point's, the status.
    options : dict
        For a family with options (indexing schemes): each option's optimum summary.
    paper_amplitude : float
        The paper's amplitude, the J0 zero 2.40483 rad (137.79 deg), for comparison.
    x0, sigma_ref, iterations, solve_time
        Start of the returned run, objective there [m], IPOPT iterations, wall time [s].
    """

    def __repr__(self) -> str:
        # scipy's OptimizeResult formatter fails on an empty nested dict (options)
        from insdesign.core.html import mapping_repr
        return mapping_repr(self, f"{type(self).__name__} of the "
                                  f"{self.get('label', self.get('family', '?'))} family")

    def _html_title(self) -> str:
        return (f"optimum of the {self.get('label', self.get('family', '?'))} law: "
                f"{self.get('message', '')}")

    def _columns(self) -> tuple[dict, dict]:
        from insdesign.core.display import VARIABLE_UNITS, si_unit
        from insdesign.models.limits import LIMITS
        cols: dict = {"family": np.array([self.family])}
        units: dict = {}
        cols["label"] = np.array([self.get("label", self.family)])
        for k, v in self.x.items():
            if isinstance(v, str):
                cols[k] = np.array([v])
                continue
            cols[k], units[k] = np.array([float(v)]), si_unit(VARIABLE_UNITS.get(k, "1"))
        cols["objective"], units["objective"] = np.array([float(self.objective)]), \
            self.objective_unit
        cols["status"] = np.array([int(self.status)])
        cols["success"] = np.array([bool(self.success)])
        cols["solver_status"] = np.array([self.solver_status])
        for k, unit in _PEAK_SI.items():
            cols[f"peak_{k}" if k in ("torque", "rate", "power") else k] = \
                np.array([float(self.peaks.get(k, np.nan))])
            units[f"peak_{k}" if k in ("torque", "rate", "power") else k] = unit
        for name, sens in self.sensitivity.items():
            base = name.partition(":")[0]
            cols[f"sensitivity_{name}"] = np.array([float(sens)])
            units[f"sensitivity_{name}"] = f"m/({si_unit(LIMITS[base].unit)})" \
                if base in LIMITS else ""
        cols["active_constraints"] = np.array([";".join(self.active_constraints)])
        return cols, units

    def plot(self, axes=None):
        """The optimal law over one period: angle, rate and torque of each driven axis in
        display units, against the turntable's rate and torque limits.

        Parameters
        ----------
        axes : sequence of 3 matplotlib Axes, optional

        Returns
        -------
        matplotlib.figure.Figure

        Raises
        ------
        ArgumentError
            When the result has no law (status ``INVALID_LAW``).
        """
        from insdesign.core.figures import Panel, Series, plot_panels
        if self.get("load") is None:
            raise ArgumentError(f"this optimum has no law to plot (status {self.status}: "
                                f"{self.message})")
        ld = self.load

        def limits(name):
            out = []
            for m in ld.margins:
                if m.name == name and np.isfinite(m.limit):
                    out += [(m.limit, f"{name} limit ({m.axis})"), (-m.limit, "")]
            return out
        return plot_panels(ld.t, "s", "time in the period", [
            Panel("table angle", "rad", [Series(a, v) for a, v in ld.angle.items()],
                  unit="deg"),
            Panel("table rate", "rad/s", [Series(a, v) for a, v in ld.rate.items()],
                  limits=limits("rate"), unit="deg/s"),
            Panel("motor torque", "N*m", [Series(a, v) for a, v in ld.torque.items()],
                  limits=limits("torque"))],
            title=f"optimum of the {self.get('label', self.family)} law: {self.objective:.4g} "
                  f"{self.objective_unit}", axes=axes, ncols=1)


@dataclass(frozen=True)
class Infeasibility:
    """Why no law of a family meets the turntable limits: numbers, worded by
    :func:`insdesign.optimization.infeasibility.infeasibility_message`.

    Attributes
    ----------
    kind : str
        ``"limit"`` (a limit below the need of the family's least demanding law),
        ``"friction"`` (the torque limit does not overcome the Coulomb friction),
        ``"scheme_swing"`` (a scheme swings wider than the cable allows),
        ``"swing"`` (the cable is too short for any law that cancels the mean
        horizontal projection), ``"no_start"`` (no start of the scan meets the limits).
    family : str
        The law family.
    limit : str
        The limit (a name of :data:`insdesign.models.limits.LIMITS`, or
        ``"coulomb_friction"``).
    required, available : float
        What the test law needs and what the turntable has [SI].
    law : dict
        The test law's parameters, SI (for ``"no_start"``: the axis' limits).
    """

    kind: str
    family: str
    limit: str = ""
    required: float = float("nan")
    available: float = float("nan")
    law: dict = field(default_factory=dict)

    def error(self) -> InfeasibleDesignError:
        """The :class:`~insdesign.core.errors.InfeasibleDesignError` to raise, with this
        record as its ``infeasibility`` attribute."""
        exc = InfeasibleDesignError(infeasibility_message(self))
        exc.infeasibility = self
        return exc


class CurvePoints:
    """The per-point arrays of a Pareto curve while it is filled (the serial and the
    executor path of :func:`insdesign.optimization.pareto_curve` share it).

    ``why`` (the :class:`Infeasibility` of a point, or None) and ``kept`` (the previous
    optimum kept, being still feasible and better) are set by the caller; :meth:`put`
    records an optimum at a point.
    """

    def __init__(self, n: int):
        self.objective = np.full(n, math.nan)
        self.status = np.full(n, INFEASIBLE, dtype=int)
        self.x, self.solver_status = [{}] * n, [""] * n
        self.why, self.active = [None] * n, [[]] * n
        self.peak_torque, self.kept = np.full(n, math.nan), np.zeros(n, bool)

    def put(self, i: int, r: "RotationOptimum") -> None:
        """Record the optimum ``r`` at point ``i`` (its objective NaN if not a success)."""
        self.objective[i] = r.objective if r.success else math.nan
        self.x[i], self.status[i], self.solver_status[i] = r.x, r.status, r.solver_status
        self.peak_torque[i], self.active[i] = r.peaks["torque"], list(r.active_constraints)

    def fields(self) -> dict:
        """The arrays as :class:`~insdesign.optimization.ParetoCurve` fields."""
        return dict(objective=self.objective, x=self.x, status=self.status,
                    solver_status=self.solver_status, infeasibility=self.why,
                    peak_torque=self.peak_torque, active=self.active, kept=self.kept)

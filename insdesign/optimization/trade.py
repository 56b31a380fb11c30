"""The trade table: every family's optimum on one design, side by side.

``insdesign optimize --family all``: for each family (and, where the family drives the
inner axis and the vehicle turns, its heading-isolated variant) the optimum with its
objective, its error budget, the turntable's peaks and smallest margin, the status and
the certificate. The budget is a per-family column that a budget function plugs into:
by default the objective's own breakdown by error source (``NavigationObjective.
breakdown``); :func:`trade_table` takes any ``budget(design, law) -> dict``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from insdesign.analyses.objective import NavigationObjective
from insdesign.core.errors import AnalysisUnavailableError, DesignError, InfeasibleDesignError
from insdesign.models.turntable import design_motion
from insdesign.optimization.design_law import own_law, table_axes
from insdesign.optimization.families import FAMILIES, design_family
from insdesign.optimization.problem import RotationProblem
from insdesign.optimization.registry import family_axes
from insdesign.optimization.study import design_problem, search_effort


@dataclass
class TradeRow:
    """One family's entry of a trade table.

    Attributes
    ----------
    family : str
    isolated : bool
    label : str
    result : RotationOptimum or None
        None when no law of the family meets the limits.
    budget : dict
        Error source -> its sigma [m] at the optimum (see the module docstring).
    infeasibility : Infeasibility or None
        Why no law of the family meets the limits.
    unavailable : str
        Why the family does not apply to this design ("" when it does).
    time : float
        Solve time [s].
    excluded : str
        Why the turntable cannot carry the family (it needs more axes than the
        turntable has), "" when it can: such a row is listed, never ranked.
    """

    family: str
    isolated: bool
    label: str
    result: object = None
    budget: dict = field(default_factory=dict)
    infeasibility: object = None
    unavailable: str = ""
    time: float = 0.0
    excluded: str = ""

    @property
    def objective(self) -> float:
        """The optimum's objective [m], NaN when there is none."""
        return self.result.objective if self.result is not None else math.nan


@dataclass
class TradeTable:
    """Every family's optimum on one design.

    Attributes
    ----------
    rows : list of TradeRow
    objective_kind : str
    objective_window : float
    design_law_objective : float or None
        The design's own law on the same objective [m].
    time : float
        Wall time [s].
    design_law : dict
        The design's own law (:func:`~insdesign.optimization.design_law.own_law`):
        objective, feasible, why.
    axes : int
        The turntable's axes (``turntable.axes``, or the design's law's).
    """

    rows: list
    objective_kind: str
    objective_window: float
    design_law_objective: float | None = None
    time: float = 0.0
    design_law: dict = field(default_factory=dict)
    axes: int = 1

    def plot(self, ax=None):
        """The trade chart: each family's optimum against the objective, ranked, with the
        limits that bind, and the families with no optimum shown as such
        (:func:`insdesign.optimization.trade_plot.plot_trade`).

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Draw on it instead of a new figure.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from insdesign.optimization.trade_plot import plot_trade
        return plot_trade(self, ax=ax)

    def best(self) -> TradeRow | None:
        """The row with the lowest objective among the successful optima the turntable
        can carry (excluded rows are never ranked)."""
        ok = [r for r in self.rows if r.result is not None and r.result.success
              and not r.excluded]
        return min(ok, key=lambda r: r.objective) if ok else None


def _row(item: tuple) -> "TradeRow":
    """One row of the trade table (an executor item ``(design, family, isolated,
    certify)``; a worker builds the design's objective once, :func:`_objective`)."""
    design, fam, iso, certify = item
    label = fam + (" (heading-isolated)" if iso else "")
    t1 = time.perf_counter()
    need = family_axes(fam, design)
    have = table_axes(design)
    if need > have:
        if iso:
            return None                 # one row says it for the family
        return TradeRow(fam, iso, label, excluded=(
            f"not buildable: the {fam} family turns {need} axes and the turntable has "
            f"{have} (turntable.axes = {have}"
            + ("" if getattr(design.turntable, "axes", None) is not None else
               ", implied by the design's law") + ")"))
    try:
        prob = design_problem(design, fam, motion=_motion(design), isolated=iso,
                              objective=_objective(design))
    except (AnalysisUnavailableError, DesignError) as exc:
        if iso:
            return None                 # the family does not drive the inner axis
        return TradeRow(fam, iso, label, unavailable=str(exc))
    try:
        res = prob.solve(certify=certify)
    except InfeasibleDesignError as exc:
        return TradeRow(fam, iso, prob.fam.label,
                        infeasibility=getattr(exc, "infeasibility", None),
                        unavailable=str(exc), time=time.perf_counter() - t1)
    b = prob.objective.breakdown(res.law) if res.law is not None else {}
    return TradeRow(fam, iso, res.label, res, b, time=time.perf_counter() - t1)


_CACHE: dict = {}


def _objective(design) -> NavigationObjective:
    """The design's objective at the search effort, built once per process."""
    key = ("objective", design.digest())
    if key not in _CACHE:
        _CACHE.clear()
        _CACHE[key] = NavigationObjective(design, dt=search_effort(design).step)
        _CACHE[("motion", design.digest())] = design_motion(design)
    return _CACHE[key]


def _motion(design):
    _objective(design)
    return _CACHE[("motion", design.digest())]


def trade_table(design, families=FAMILIES, isolation: bool = True, certify: bool = False,
                objective: NavigationObjective | None = None,
                budget: Callable | None = None, executor=None,
                freeform: bool = False) -> TradeTable:
    """The optimum of every family on ``design`` (``insdesign optimize --family all``).

    A family the turntable cannot carry (it needs two axes and ``turntable.axes`` is
    1, or the design's single-axis law implies 1) is listed as excluded, not ranked;
    every row that is not a success says why in words
    (:func:`insdesign.presentation.optimum.row_reason`).

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose mission, IMU, turntable and own law every row shares; each
        family is solved by :func:`~insdesign.optimization.design_problem` at the
        effort of :func:`~insdesign.optimization.search_effort`.
    families : sequence of str
        Default every family of :data:`~insdesign.optimization.FAMILIES`.
    isolation : bool
        Also solve the heading-isolated variant of every family on the inner axis (when
        the mission changes heading).
    certify : bool
        Each optimum's dense check grid (a check, not a bound).
    objective : NavigationObjective, optional
        One objective for all (built from the design at the search effort when omitted;
        with an ``executor`` each worker builds its own).
    budget : callable, optional
        ``budget(design, law) -> dict`` (error source -> sigma [m]); default the
        objective's breakdown.
    executor : insdesign.runtime.executor.Executor, optional
        Where the rows run (one item per family and variant); default serially here.
    freeform : bool
        Also the free-form law on the design's rotation axis
        (:func:`~insdesign.optimization.freeform.freeform_optimum`, started from the
        sinusoidal row's optimum; about 10-15 s more on the default design).

    Returns
    -------
    TradeTable
        One :class:`TradeRow` per family and variant (and the free-form law), with the
        design's own law on the same objective.
    """
    t0 = time.perf_counter()
    if objective is not None:
        _CACHE.clear()
        _CACHE[("objective", design.digest())] = objective
        _CACHE[("motion", design.digest())] = design_motion(design)
    ob = _objective(design)
    turns = _turns(design)
    items = [(design, fam, iso, certify) for fam in families
             for iso in ((False, True) if isolation and turns else (False,))]
    if executor is not None and len(items) > 1:
        rows = executor.map(_row, items, label="trade table rows")
    else:
        rows = [_row(it) for it in items]
    rows = [r for r in rows if r is not None]
    if budget is not None:
        for r in rows:
            if r.result is not None and r.result.law is not None:
                r.budget = budget(design, r.result.law)
    if freeform:
        rows.append(_freeform_row(design, ob, _motion(design), rows, budget))
    own = own_law(RotationProblem(design, None if _own_family(design) else FAMILIES[0], ob,
                                  motion=_motion(design)))
    own.pop("x_vector", None)
    return TradeTable(rows, ob.kind, ob.window, own["objective"]
                      if math.isfinite(own["objective"]) else None,
                      time.perf_counter() - t0, own, table_axes(design))


def _own_family(design) -> bool:
    try:
        design_family(design)
        return True
    except AnalysisUnavailableError:
        return False


def _turns(design) -> bool:
    """Whether the mission changes heading (so that heading isolation can matter)."""
    if design.mission.profile == "stationary":
        return False
    from insdesign.models.rotation.isolation import HeadingHistory
    from insdesign.models.trajectory import build_trajectory
    h = HeadingHistory(build_trajectory(design))
    t = np.linspace(0.0, h.duration, 2000)
    return bool(np.ptp(h(t)[0]) > 1e-6)


def _freeform_row(design, ob, motion, rows, budget) -> TradeRow:
    """The free-form law's row, started from the sinusoidal row's optimum."""
    from insdesign.optimization.freeform import freeform_optimum
    t1 = time.perf_counter()
    sin = next((r.result for r in rows if r.family == "sinusoidal" and not r.isolated
                and r.result is not None and r.result.success), None)
    try:
        res = freeform_optimum(design, ob, sinusoid=sin, motion=motion)
    except InfeasibleDesignError as exc:
        return TradeRow("freeform", False, "freeform",
                        infeasibility=getattr(exc, "infeasibility", None),
                        unavailable=str(exc), time=time.perf_counter() - t1)
    b = budget(design, res.law) if budget else ob.breakdown(res.law)
    return TradeRow("freeform", False, "freeform", res, b, time=time.perf_counter() - t1)

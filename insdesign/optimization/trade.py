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

from ..errors import AnalysisUnavailableError, DesignError, InfeasibleDesignError
from ..objective import NavigationObjective
from ..turntable import design_motion
from .families import FAMILIES
from .problem import RotationProblem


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
    """

    family: str
    isolated: bool
    label: str
    result: object = None
    budget: dict = field(default_factory=dict)
    infeasibility: object = None
    unavailable: str = ""
    time: float = 0.0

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
    """

    rows: list
    objective_kind: str
    objective_window: float
    design_law_objective: float | None = None
    time: float = 0.0

    def plot(self, ax=None):
        """The trade chart: each family's optimum against the objective, ranked, with the
        limits that bind, and the families with no optimum shown as such
        (:func:`insdesign.presentation.plotting.plot_trade`).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from ..presentation.plotting import plot_trade
        return plot_trade(self, ax=ax)

    def best(self) -> TradeRow | None:
        """The row with the lowest objective among the successful optima."""
        ok = [r for r in self.rows if r.result is not None and r.result.success]
        return min(ok, key=lambda r: r.objective) if ok else None


def trade_table(design, families=FAMILIES, isolation: bool = True, certify: bool = True,
                objective: NavigationObjective | None = None,
                budget: Callable | None = None) -> TradeTable:
    """The optimum of every family on ``design`` (``insdesign optimize --family all``).

    Parameters
    ----------
    families : sequence of str
        Default every family of :data:`~insdesign.optimization.FAMILIES`.
    isolation : bool
        Also solve the heading-isolated variant of every family on the inner axis (when
        the mission changes heading).
    certify : bool
        Each optimum's certificate (the dense grid on the same objective).
    objective : NavigationObjective, optional
        One objective for all (built from the design when omitted).
    budget : callable, optional
        ``budget(design, law) -> dict`` (error source -> sigma [m]); default the
        objective's breakdown.
    """
    t0 = time.perf_counter()
    ob = objective or NavigationObjective(design)
    motion = design_motion(design)
    turns = _turns(design)
    rows = []
    for fam in families:
        for iso in ((False, True) if isolation and turns else (False,)):
            label = fam + (" (heading-isolated)" if iso else "")
            t1 = time.perf_counter()
            try:
                prob = RotationProblem(design, fam, ob, isolated=iso, motion=motion)
            except (AnalysisUnavailableError, DesignError) as exc:
                if iso:
                    continue            # the family does not drive the inner axis
                rows.append(TradeRow(fam, iso, label, unavailable=str(exc)))
                continue
            try:
                res = prob.solve(certify=certify)
            except InfeasibleDesignError as exc:
                rows.append(TradeRow(fam, iso, prob.fam.label,
                                     infeasibility=getattr(exc, "infeasibility", None),
                                     unavailable=str(exc),
                                     time=time.perf_counter() - t1))
                continue
            b = {}
            if res.law is not None:
                b = budget(design, res.law) if budget else ob.breakdown(res.law)
            rows.append(TradeRow(fam, iso, res.label, res, b,
                                 time=time.perf_counter() - t1))
    try:
        from ..rotation import law_from_design
        own = ob.sigma(law_from_design(design))
    except (AnalysisUnavailableError, DesignError):
        own = None
    return TradeTable(rows, ob.kind, ob.window, own, time.perf_counter() - t0)


def _turns(design) -> bool:
    """Whether the mission changes heading (so that heading isolation can matter)."""
    if design.mission.profile == "stationary":
        return False
    from ..rotation.isolation import HeadingHistory
    from ..trajectory import build_trajectory
    h = HeadingHistory(build_trajectory(design))
    t = np.linspace(0.0, h.duration, 2000)
    return bool(np.ptp(h(t)[0]) > 1e-6)

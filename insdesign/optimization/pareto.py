"""Pareto curves: the best objective of a law family against one turntable parameter.

The points are solved in the direction that relaxes the turntable (a rising torque,
rate or power limit or cable range; a falling inertia or friction). The most relaxed
point and the first one get the whole search (global stage, IPOPT); where the most
relaxed optimum meets the limits it is the optimum (the feasible sets are nested), and
elsewhere IPOPT starts from the previous point's optimum, which stays feasible: if it
ends worse, the point keeps the previous optimum (``kept``). So the curve can only
improve as the limit is relaxed.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from insdesign.analyses.objective import NavigationObjective
from insdesign.core.errors import ArgumentError, InfeasibleDesignError
from insdesign.core.tables import Tabular
from insdesign.optimization import result as st
from insdesign.optimization.problem import RotationProblem

#: Turntable parameters a curve can sweep, and their SI units.
PARAMETERS = {"max_torque": "N*m", "max_rate": "rad/s", "max_power": "W",
              "angle_range": "rad", "inertia": "kg*m^2", "viscous_friction": "N*m*s/rad",
              "coulomb_friction": "N*m"}
#: Parameters whose rise relaxes the turntable (the others relax as they fall).
RELAXING = ("max_torque", "max_rate", "max_power", "angle_range")


@dataclass
class ParetoCurve(Tabular):
    """Best objective against one turntable parameter, for one law family.

    A :class:`~insdesign.core.tables.Tabular`: one row per parameter value (``.to_pandas()``
    is indexed by the parameter), ``.export(path)`` and ``.plot()``.

    Attributes
    ----------
    family, parameter : str
    label : str
        The family with its option and isolation.
    values : ndarray (K,)
        Parameter values [SI, :data:`PARAMETERS`].
    objective : ndarray (K,)
        Best objective [m] (NaN where infeasible or not converged); never worse than
        at a less relaxed value.
    x : list of dict
        Optimal variables per point (SI; empty where infeasible).
    status : ndarray of int (K,)
        :class:`~insdesign.optimization.RotationOptimum` status code of each point, or
        :data:`~insdesign.optimization.INFEASIBLE`.
    solver_status : list of str
        IPOPT's return status of each point (``""`` where IPOPT did not run).
    infeasibility : list of Infeasibility or None
        Why no law meets the limits, at the infeasible points.
    kept : ndarray of bool (K,)
        The point keeps the previous (less relaxed) point's optimum, which its own solve
        did not beat.
    peak_torque : ndarray (K,)
        [N*m]
    active : list of list of str
        Active constraints per point.
    time : float
        Wall time [s].
    """

    family: str
    parameter: str
    values: np.ndarray
    objective: np.ndarray
    x: list
    status: np.ndarray
    solver_status: list
    infeasibility: list
    peak_torque: np.ndarray
    active: list
    kept: np.ndarray
    label: str = ""
    time: float = 0.0

    @property
    def _index(self) -> str:
        return self.parameter

    def _columns(self) -> tuple[dict, dict]:
        from insdesign.core.display import VARIABLE_UNITS, si_unit
        cols = {self.parameter: self.values, "objective": self.objective,
                "status": self.status,
                "solver_status": np.array(self.solver_status, dtype=object).astype(str),
                "peak_torque": self.peak_torque}
        units = {self.parameter: PARAMETERS[self.parameter], "objective": "m",
                 "peak_torque": "N*m"}
        for k in sorted({k for x in self.x for k in x}):
            cols[k] = np.array([x.get(k, np.nan) for x in self.x], float)
            units[k] = si_unit(VARIABLE_UNITS.get(k, "1"))
        cols["active_constraints"] = np.array([";".join(a) for a in self.active])
        return cols, units

    def plot(self, axes=None):
        """The best objective against the parameter, in display units (points where no law
        of the family fits the limits, or the solver failed, are gaps).

        Parameters
        ----------
        axes : sequence of 1 matplotlib Axes, optional

        Returns
        -------
        matplotlib.figure.Figure
        """
        from insdesign.core.figures import Panel, Series, plot_panels
        bad = int(np.sum(~np.isfinite(self.objective)))
        return plot_panels(self.values, PARAMETERS[self.parameter],
                           f"turntable {self.parameter.replace('_', ' ')}", [
            Panel("best horizontal position sigma", "m", [
                Series(self.family, self.objective, {"marker": "o", "ms": 3.5})],
                title=None if not bad else f"{bad} of {len(self.values)} points "
                                           f"infeasible or not converged")],
            title=f"Pareto curve of the {self.family} law", axes=axes)

    def to_dict(self) -> dict:
        """JSON-ready values (SI) with units."""
        return {"family": self.family, "label": self.label, "parameter": self.parameter,
                "values": self.values, "objective": self.objective, "x": self.x,
                "status": self.status, "solver_status": self.solver_status,
                "infeasibility": [None if r is None else dataclasses.asdict(r)
                                  for r in self.infeasibility],
                "kept": self.kept, "peak_torque": self.peak_torque,
                "active_constraints": self.active,
                "units": {"values": PARAMETERS[self.parameter], "objective": "m",
                          "peak_torque": "N*m"}}


def pareto_curve(design, parameter: str = "max_torque", values=None,
                 family: str | None = None, objective: NavigationObjective | None = None,
                 problem: RotationProblem | None = None, executor=None) -> ParetoCurve:
    """Best objective against a turntable parameter (``max_torque``, ``inertia``, ...).

    Each point re-solves the family's problem with the parameter changed (a scalar on
    every axis the family drives), in the relaxing direction, starting also from the
    previous point's optimum and keeping it when the solve ends worse (see the module
    docstring). Points where no law is feasible get NaN and status
    :data:`~insdesign.optimization.INFEASIBLE` with the reason in ``infeasibility``.

    Parameters
    ----------
    design : insdesign.design.Design
        Not read when ``problem`` is given.
    parameter : str
        A key of :data:`PARAMETERS`.
    values : array_like, optional
        Its values [SI]; default 20 values from 0.05 to 4 times the design's.
    family : str, optional
        Law family (when ``problem`` is not given); default the design's own.
    objective : NavigationObjective, optional
    problem : RotationProblem, optional
        A built problem to re-solve.
    executor : insdesign.runtime.executor.Executor, optional
        Solve the points the most relaxed optimum does not settle as independent items
        on this executor (a local pool, a dask cluster;
        :func:`insdesign.optimization.parallel.pareto_points`), each worker building the
        design's problem, then make the curve monotone in one serial pass: the same
        curve on every executor. Default: the warm-started sequential sweep above.
    """
    if parameter not in PARAMETERS:
        raise ArgumentError(f"parameter must be one of {', '.join(PARAMETERS)}, got "
                            f"{parameter!r}")
    if executor is not None:
        if objective is not None:
            raise ArgumentError("with an executor each worker builds the design's own "
                                "objective; pass objective=None")
        from insdesign.optimization.parallel import pareto_points
        prob = problem or RotationProblem(design, family)
        base = prob.tt.axis(prob.axes[0])[parameter]
        vals = base * np.geomspace(0.05, 4.0, 20) if values is None else values
        return ParetoCurve(**pareto_points(design, parameter, vals, family, executor,
                                           problem=prob,
                                           relaxing=parameter in RELAXING))
    t0 = time.perf_counter()
    prob = problem or RotationProblem(design, family, objective)
    base = prob.tt.axis(prob.axes[0])[parameter]
    if values is None:
        values = base * np.geomspace(0.05, 4.0, 20)
    values = np.asarray(values, float)
    order = np.argsort(values if parameter in RELAXING else -values, kind="stable")
    n = values.size
    pts = st.CurvePoints(n)
    # the most relaxed point first, by the whole search: where its optimum meets the
    # limit, it is the optimum there too (the feasible sets are nested)
    free = None
    try:
        free = prob.solve(**{parameter: float(values[order[-1]])})
    except InfeasibleDesignError:
        pass
    prev = None                        # the last optimum (a RotationOptimum)
    for i in order:
        v = float(values[i])
        r = None
        try:
            if free is not None and free.success and prob.feasible_at(free, **{parameter: v}):
                r = free
            elif prev is None:
                r = prob.solve(**{parameter: v})            # the whole search
            else:
                r = prob.resolve(prev, **{parameter: v})   # IPOPT from the last optimum
        except InfeasibleDesignError as exc:
            pts.why[i] = getattr(exc, "infeasibility", None)
            if prev is None:
                continue
        if prev is not None and prev.success and (r is None or not r.success
                                                  or r.objective > prev.objective):
            # the previous optimum is still feasible here: keep it
            r, pts.kept[i] = prev, True
            pts.why[i] = None
        if r is None:
            continue
        if r.success:
            prev = r
        pts.put(i, r)
    return ParetoCurve(prob.family, parameter, values, **pts.fields(), label=prob.fam.label,
                       time=time.perf_counter() - t0)


def pareto_curves(design, parameter: str = "max_torque", values=None,
                  families=None, objective: NavigationObjective | None = None
                  ) -> dict[str, ParetoCurve]:
    """:func:`pareto_curve` of several families on one objective: one curve each.

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose objective and turntable every curve shares.
    parameter : str
        The turntable parameter swept, a key of :data:`PARAMETERS` (default
        ``"max_torque"`` [N*m]).
    values : array_like, optional
        Its values [SI, :data:`PARAMETERS`]; default, per family, 20 values from 0.05
        to 4 times the design's value on the family's first axis.
    families : sequence of str, optional
        Default :data:`~insdesign.optimization.FAMILIES`; families the turntable cannot carry
        at any value give curves of NaN.
    objective : NavigationObjective, optional
        One objective for all the curves; default built from the design.

    Returns
    -------
    dict of str to ParetoCurve
        Family -> its curve.
    """
    from insdesign.optimization.families import FAMILIES
    ob = objective or NavigationObjective(design)
    out = {}
    for fam in families or FAMILIES:
        out[fam] = pareto_curve(design, parameter, values, fam, ob)
    return out

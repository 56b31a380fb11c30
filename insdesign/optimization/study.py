"""One optimisation of a design, as ``insdesign optimize`` and the report both run it.

The command line and the design-review report must give the same optimum for the same
design: both call :func:`optimize_design`, on one objective built by
:func:`design_problem` at one effort (:func:`search_effort`, stated in the CLI's text and
JSON and in the report):

* the objective runs at the design's ``analysis.covariance_step``, unless the mission
  would then have more than :data:`OBJECTIVE_STEPS` steps: a longer mission gets the
  coarser step ``duration / OBJECTIVE_STEPS`` (72 h: 3 s), and the optimiser then
  searches sinusoid periods of at least :data:`STEPS_PER_PERIOD` such steps, and turns
  and ramps of at least 8 (the objective's resolution);
* the search is the global scan, its zoom and IPOPT (:mod:`.problem`), with the design's
  own law as a candidate; the dense check grid only on request (``check_grid``);
* what relaxing each active limit buys is re-solved at the limit plus its presentation
  step (at most 10% of the limit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from insdesign.analyses.objective import NavigationObjective
    from insdesign.optimization.problem import RotationProblem

__all__ = ["OBJECTIVE_STEPS", "STEPS_PER_PERIOD", "SearchEffort", "search_effort",
           "design_problem", "DesignOptimum", "optimize_design"]

#: Most steps of the optimiser's objective (72 h at 3 s; the default 3-h flight at 1 s is
#: far below). The search evaluates it a few hundred times per family.
OBJECTIVE_STEPS = 86_400
#: Objective steps per period of the shortest sinusoid the optimiser may choose on a
#: coarsened objective.
STEPS_PER_PERIOD = 30


@dataclass(frozen=True)
class SearchEffort:
    """The effort of an optimisation (numbers; worded by the presentation).

    Attributes
    ----------
    design_step : float
        The design's ``analysis.covariance_step`` [s].
    step : float
        The objective's step [s] (the design's, or coarser for a long mission).
    min_period : float or None
        The shortest period searched [s] when the step is coarser, else None.
    reduced : bool
        Whether the step is coarser than the design's.
    """

    design_step: float
    step: float
    min_period: float | None = None
    reduced: bool = False

    def to_dict(self) -> dict:
        return {"design_step": self.design_step, "step": self.step,
                "min_period": self.min_period, "reduced": self.reduced,
                "max_steps": OBJECTIVE_STEPS,
                "units": {"design_step": "s", "step": "s", "min_period": "s",
                          "max_steps": "1"}}


def search_effort(design) -> SearchEffort:
    """The objective step of the optimisation of ``design`` (see the module docstring).

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose ``mission.duration`` [s] and ``analysis.covariance_step`` [s]
        set the step.

    Returns
    -------
    SearchEffort
        The design's step, or ``duration / OBJECTIVE_STEPS`` with the shortest period
        searched when the mission would have more than :data:`OBJECTIVE_STEPS` steps.
    """
    T = float(design.mission.duration)
    step = float(design.analysis.covariance_step)
    if T / step > OBJECTIVE_STEPS:
        coarse = T / OBJECTIVE_STEPS
        return SearchEffort(step, coarse, STEPS_PER_PERIOD * coarse, True)
    return SearchEffort(step, step)


def design_problem(design, family: str | None = None, motion=None,
                   isolated: bool | None = None,
                   objective: "NavigationObjective | None" = None) -> "RotationProblem":
    """The :class:`RotationProblem` of ``family`` (default the design's own) at the
    effort of :func:`search_effort`, for the CLI and the report alike.

    Parameters
    ----------
    design : insdesign.design.Design
        The design to optimise.
    family : str, optional
        One of :data:`~insdesign.optimization.FAMILIES`; default the design's own
        (:func:`~insdesign.optimization.families.design_family`).
    motion : VehicleMotion, optional
        The vehicle's manoeuvres; default
        :func:`insdesign.models.turntable.design_motion` of the design.
    isolated : bool, optional
        Heading isolation; default ``rotation.heading_isolation``.
    objective : NavigationObjective, optional
        A built objective to reuse; default one at the step of :func:`search_effort`.

    Returns
    -------
    RotationProblem
        On a coarsened objective its box keeps sinusoid periods of at least
        ``SearchEffort.min_period`` [s] and rates of at most ``2 pi / min_period``
        [rad/s].
    """
    from insdesign.analyses.objective import NavigationObjective
    from insdesign.models.turntable import Turntable
    from insdesign.optimization.families import design_family, make_family
    from insdesign.optimization.problem import RotationProblem
    eff = search_effort(design)
    ob = objective or NavigationObjective(design, dt=eff.step)
    bounds = None
    if eff.reduced:
        name = family or design_family(design)[0]
        fam = make_family(name, design, Turntable.from_design(design), step=eff.step)
        lo, hi = fam.default_bounds()
        bounds = {}
        for i, v in enumerate(fam.variables):
            if v in ("period", "outer_period"):          # a sinusoid the step resolves
                bounds[v] = (max(lo[i], eff.min_period), hi[i])
            elif v == "rate":                            # a turn the step resolves
                bounds[v] = (lo[i], min(hi[i], 2 * math.pi / eff.min_period))
        bounds = bounds or None
    return RotationProblem(design, family, ob, bounds=bounds, motion=motion,
                           isolated=isolated)


@dataclass
class DesignOptimum:
    """What :func:`optimize_design` computed.

    Attributes
    ----------
    problem : RotationProblem
    result : RotationOptimum
    relaxed : list of dict
        :func:`~insdesign.optimization.relaxed_solve` of each active limit.
    effort : SearchEffort
    """

    problem: "RotationProblem"
    result: object
    relaxed: list = field(default_factory=list)
    effort: SearchEffort | None = None


def _relax_step(limit: float, step: float) -> float:
    """The step of a relaxed limit [SI]: the presentation's step, at most 10% of it."""
    return min(step, 0.1 * limit) if math.isfinite(limit) and limit > 0 else step


def optimize_design(design, family: str | None = None, check_grid: bool = False,
                    motion=None, problem: "RotationProblem | None" = None,
                    relax: bool = True) -> DesignOptimum:
    """The optimum of ``family`` (default the design's own) on the design, as the CLI
    and the report give it (see the module docstring).

    Parameters
    ----------
    design : insdesign.design.Design
        The design to optimise.
    family : str, optional
        One of :data:`~insdesign.optimization.FAMILIES`; default the design's own.
    check_grid : bool, optional
        Also scan the family's dense check grid (``RotationProblem.solve(certify=True)``;
        a check, not a bound). Default off.
    motion : VehicleMotion, optional
        The vehicle's manoeuvres; default those of the design.
    problem : RotationProblem, optional
        A built problem to solve (then ``family`` and ``motion`` are not read); default
        :func:`design_problem`.
    relax : bool, optional
        Re-solve each active limit relaxed by its presentation step (at most 10% of the
        limit; :func:`~insdesign.optimization.relaxed_solve`). Default on.

    Returns
    -------
    DesignOptimum

    Raises
    ------
    InfeasibleDesignError
        When no law of the family, nor the design's own, meets the limits.
    """
    from insdesign.models.limits import LIMITS
    from insdesign.optimization.problem import relaxed_solve
    prob = problem or design_problem(design, family, motion)
    r = prob.solve(certify=check_grid)
    relaxed = []
    if relax and r.success and r.family == prob.family:
        for name in r.active_constraints:
            base, _, axis = name.partition(":")
            if base in LIMITS and name in r.sensitivity:
                lim = LIMITS[base]
                value = float(getattr(prob.tt, lim.attribute)[
                    0 if (axis or prob.axes[0]) == "z" else 1])
                relaxed.append(relaxed_solve(prob, r, name,
                                             _relax_step(value, lim.step * lim.scale)))
    return DesignOptimum(prob, r, relaxed, search_effort(design))

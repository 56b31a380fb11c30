"""Optimum of the rotation law under turntable limits: every family, globally, certified.

The paper fixes the amplitude of the sinusoidal law (12) from the constant-bias condition
(11) alone, ``J0(phi_m) = 0``, i.e. 137.79 deg ("138 deg"), and leaves the rate open. Here
each law family's parameters minimise the navigation-error objective of
:class:`insdesign.analyses.objective.NavigationObjective` (a statistic of the horizontal position
sigma over the mission, from the error model; ``analysis.objective``) subject to the
turntable's torque, rate, power and angle-range limits, with the vehicle's manoeuvres
(:mod:`insdesign.models.turntable`), for each family of :mod:`~insdesign.optimization.families`
on its own terms (``sinusoidal``, ``sinusoidal-dual``, ``continuous``,
``trapezoidal-reversing``, ``indexing``, ``indexing-dual``), optionally heading-isolated.

The search is global with a certificate (:mod:`~insdesign.optimization.problem`): a coarse
scan, IPOPT from its best basins, and a dense grid on the same objective whose gap is
reported. Every constraint is written as ``peak / limit <= 1``, so its multiplier ``mu``
converts to the objective change per unit of the limit, ``d sigma* / d limit = -mu
sigma_ref / (G limit)`` (:attr:`RotationOptimum.sensitivity`, ``G`` the objective's
gain in the NLP); what relaxing a limit buys
over a step is computed by re-solving at the relaxed value (:func:`relaxed_solve`).

Results are numbers, in the style of :class:`scipy.optimize.OptimizeResult`: an integer
``status`` (:data:`STATUS_MESSAGES`: :data:`OPTIMAL` 0, :data:`ACCEPTABLE` 1,
:data:`STALLED` 2, :data:`LOCAL` 3, :data:`LAW_INDEPENDENT` 4; failures
:data:`NOT_CONVERGED` -1, :data:`NOT_IMPROVED` -2, :data:`INVALID_LAW` -3,
:data:`INFEASIBLE` -4), ``success`` (``status >= 0``), the solver's ``message`` and IPOPT's
``solver_status``. What relaxing a limit buys, and why a limit is infeasible, are worded
by :mod:`insdesign.presentation` from ``sensitivity`` and :class:`Infeasibility`.

An objective that does not depend on the law (every error source of the IMU zero) is
not handed to IPOPT: every feasible law is optimal, and the result says so with status
:data:`LAW_INDEPENDENT`.

Modules: :mod:`~insdesign.optimization.registry` (the families: the variants of the
rotation laws), :mod:`~insdesign.optimization.families` (the parametrisations),
:mod:`~insdesign.optimization.problem` (:class:`RotationProblem`, :func:`optimize_rotation`;
its IPOPT runs in :mod:`~insdesign.optimization.nlp`, its grids in
:mod:`~insdesign.optimization.scan`),
:mod:`~insdesign.optimization.trade` (:func:`trade_table`),
:mod:`~insdesign.optimization.pareto` (:func:`pareto_curve`, :func:`pareto_curves`),
:mod:`~insdesign.optimization.freeform` (:func:`freeform_law`, the error-optimal free-form
periodic law, a direct transcription in CasADi on
:mod:`~insdesign.optimization.freeform_ocp`), :mod:`~insdesign.optimization.result` (result
types and status codes).
"""

import importlib

#: Public name -> the submodule that defines it (imported on first use: the command
#: line's parser and the design parser do not pull in CasADi).
_EXPORTS = {
    **dict.fromkeys(("J0_ZERO", "design_family", "family_options", "make_family"),
                    "families"),
    **dict.fromkeys(("table_axes", "design_x"), "design_law"),
    **dict.fromkeys(("FAMILIES", "FREEFORM", "FAMILY_MODULES", "family_axes",
                     "family_name"), "registry"),
    **dict.fromkeys(("FreeformResult", "freeform_law", "freeform_optimum"), "freeform"),
    **dict.fromkeys(("PARAMETERS", "ParetoCurve", "pareto_curve", "pareto_curves"),
                    "pareto"),
    **dict.fromkeys(("CERTIFICATE_TOLERANCE", "RotationProblem", "optimize_rotation",
                     "relaxed_solve"), "problem"),
    **dict.fromkeys(("ACCEPTABLE", "BEST_POINT", "DESIGN_LAW", "INFEASIBLE",
                     "INVALID_LAW", "LAW_INDEPENDENT", "LOCAL", "NOT_CONVERGED",
                     "NOT_IMPROVED", "OPTIMAL", "STALLED", "STATUS_MESSAGES",
                     "Infeasibility", "RotationOptimum"), "result"),
    **dict.fromkeys(("TradeRow", "TradeTable", "trade_table"), "trade"),
    **dict.fromkeys(("OBJECTIVE_STEPS", "SearchEffort", "search_effort",
                     "design_problem", "DesignOptimum", "optimize_design"), "study"),
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    mod = _EXPORTS.get(name)
    if mod is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{mod}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))

"""The design's own law in the optimiser's terms: the turntable's axes it implies, its
parameters as a family's decision variables, its objective and feasibility on a problem,
and it as a result (:mod:`insdesign.optimization.problem` makes it a candidate of every
solve and reports it beside the optimum)."""

from __future__ import annotations

import math

import numpy as np

from insdesign.core.errors import AnalysisUnavailableError, DesignError
from insdesign.models.rotation import LAWS, scheme_axes
from insdesign.models.turntable import Turntable


def table_axes(design) -> int:
    """How many axes the design's turntable has: ``turntable.axes``, or, unset, those
    the design's own law turns (a dual-axis law implies 2).

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose ``turntable.axes``, else ``[rotation]`` law, is read.

    Returns
    -------
    int
        1 or 2 (1 also for a law that cannot be built).
    """
    n = getattr(design.turntable, "axes", None)
    if n is not None:
        return int(n)
    r = design.rotation
    if r.law == "sinusoidal":
        return 2 if (r.outer_amplitude or 0.0) > 0 else 1
    if r.law == "indexing" and not r.positions:
        return len(scheme_axes(r.scheme))
    try:
        law = LAWS[r.law].from_design(design)
    except (KeyError, DesignError):
        return 1
    return 2 if "x" in law.axes else 1


def design_x(family, design) -> np.ndarray | None:
    """The design's own law as decision variables of ``family`` (SI), or None when the
    design's law is not a law of this family and option (or leaves one of the keys the
    family tunes unset).

    Parameters
    ----------
    family : Family
        The family (one option, isolated or not) whose variables are wanted.
    design : insdesign.design.Design
        The design whose ``[rotation]`` keys are read.

    Returns
    -------
    ndarray or None
        ``x`` in the order of ``family.variables`` [SI], or None.
    """
    from insdesign.optimization.families import design_family
    try:
        name, option = design_family(design)
    except AnalysisUnavailableError:
        return None
    if name != family.name or (option or None) != (family.option or None) \
            or family.isolated != (getattr(design.rotation, "heading_isolation", "off")
                                   == "on"):
        return None
    values = {k: getattr(design.rotation, k) for k in family.variant.keys}
    if any(v is None for v in values.values()):
        return None
    return family.x_of_keys(values)


def own_law(problem, tt: Turntable | None = None) -> dict:
    """The design's own law on the objective and turntable of a problem (a candidate of
    every solve).

    Parameters
    ----------
    problem : RotationProblem
        The problem (:class:`~insdesign.optimization.problem.RotationProblem`): its
        design, objective, motion, heading and limits.
    tt : Turntable, optional
        The turntable (default the problem's).

    Returns
    -------
    dict
        ``label`` (the law in words), ``family`` and ``option`` (None for a law no
        family optimises), ``x`` (its parameters, SI, when it is a law of this
        problem's family), ``objective`` [m] (NaN when the law cannot be built),
        ``feasible`` (it meets the limits: the family's closed forms for a law of a
        family, else the sampled load) and ``why`` (why not, in words).
    """
    from insdesign.models.rotation.from_design import isolate_heading
    from insdesign.models.turntable_load import turntable_load
    from insdesign.optimization.families import design_family, make_family
    tt = problem.tt if tt is None else tt
    d = problem.design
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
    out["objective"] = float(problem.objective.sigma(law))
    try:
        name, option = design_family(d)
    except AnalysisUnavailableError:
        name, option = None, None
    out["family"], out["option"] = name, option
    fam = None
    if name is not None:
        fam = make_family(name, d, tt, problem.motion, None, problem.heading if
                          getattr(r, "heading_isolation", "off") == "on" else None,
                          option, problem.step)
        out["label"] = fam.label
        x = design_x(fam, d)
        if x is None:
            fam = None
        else:
            out["x"] = fam.report(x)
            out["x_vector"] = x
    if fam is not None:
        out["feasible"] = bool(fam.feasible(out["x_vector"], problem.limits(tt, fam)))
        if not out["feasible"]:
            out["why"] = "it exceeds a turntable limit (the optimiser's closed-form " \
                         "peaks with the vehicle's manoeuvres)"
    else:
        load = turntable_load(law, tt, motion=problem.motion)
        bad = [m for m in load.margins if m.margin < -1e-9]
        out["feasible"] = not bad
        if bad:
            out["why"] = "it exceeds " + ", ".join(sorted({m.name for m in bad}))
    if out["feasible"] and problem.table_axes < 2 and "x" in law.axes:
        out["feasible"] = False
        out["why"] = "it turns the outer axis of a single-axis turntable"
    return out


def design_result(problem, own: dict, tt: Turntable):
    """The design's own law as a result of a problem, when it is a law of a family.

    Parameters
    ----------
    problem : RotationProblem
        The problem (:class:`~insdesign.optimization.problem.RotationProblem`).
    own : dict
        The design's law on it (:func:`own_law`).
    tt : Turntable
        The turntable of the solve.

    Returns
    -------
    RotationOptimum or None
        Of status :data:`~insdesign.optimization.result.DESIGN_LAW`; None for a law of no
        family (or a heading-isolated one the problem does not isolate).
    """
    from insdesign.optimization import result as st
    from insdesign.optimization.families import make_family
    from insdesign.optimization.nlp import optimum
    if own.get("x_vector") is None:
        return None
    iso = problem.heading if getattr(problem.design.rotation, "heading_isolation",
                                     "off") == "on" else None
    if iso is None and own["family"] and \
            getattr(problem.design.rotation, "heading_isolation", "off") == "on":
        return None
    fam = make_family(own["family"], problem.design, tt, problem.motion, None, iso,
                      own["option"], problem.step)
    x = own["x_vector"]
    res = optimum(fam, tt, problem.limits(tt, fam), problem.objective, problem.motion, x,
                  own["objective"], own["objective"], st.DESIGN_LAW, "",
                  {"iter_count": 0}, None, {}, None)
    res.x0, res.starts = x, []
    return res

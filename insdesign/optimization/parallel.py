"""Pareto points on an executor: each point solved on its own, then made monotone.

:func:`pareto_points` is what :func:`insdesign.optimization.pareto_curve` runs when it is
given an ``executor`` (:mod:`insdesign.runtime.executor`: a local process pool or a dask
cluster). The sequential sweep of :func:`~insdesign.optimization.pareto_curve` starts each
point from the previous optimum; here the most relaxed point is solved first (in this
process), the points whose limits its optimum meets take it, and every other point is
an independent item: a worker builds the design's :class:`RotationProblem` once (cached
per process) and runs the whole search at that point. A serial pass then walks the
points in the direction that relaxes the turntable; a point that came out worse than
its predecessor is re-solved by IPOPT from the predecessor's optimum (which stays
feasible), and keeps the predecessor's optimum if that is still better (``kept``), so
the curve can only improve as the limit is relaxed. Each step is deterministic, so the
curve is the same whatever the executor or the number of workers.
"""

from __future__ import annotations

import time

import numpy as np

from insdesign.core.errors import InfeasibleDesignError
from insdesign.optimization import result as st
from insdesign.optimization.problem import RotationProblem

__all__ = ["pareto_points"]

_PROBLEMS: dict = {}


def _problem(design, family: str | None) -> RotationProblem:
    """The design's problem for ``family``, built once per worker process."""
    key = (design.digest(), family)
    prob = _PROBLEMS.get(key)
    if prob is None:
        _PROBLEMS.clear()
        prob = _PROBLEMS[key] = RotationProblem(design, family)
    return prob


def _solve_item(item: tuple):
    """An executor item ``(design, family, parameter, value)``: the optimum there (a
    :class:`~insdesign.optimization.RotationOptimum`), or the reason no law is feasible."""
    design, family, parameter, value = item
    try:
        return _problem(design, family).solve(**{parameter: float(value)})
    except InfeasibleDesignError as exc:
        return getattr(exc, "infeasibility", None)


def pareto_points(design, parameter: str, values, family: str | None, executor,
                  problem: RotationProblem | None = None, relaxing: bool = True):
    """The Pareto curve of ``family`` against ``parameter`` with its points on
    ``executor`` (see the module docstring).

    Parameters
    ----------
    design : Design
    parameter : str
        A turntable parameter of :data:`insdesign.optimization.pareto.PARAMETERS`.
    values : ndarray (K,)
        Its values [SI].
    family : str or None
        The law family (None: the design's own).
    executor : insdesign.runtime.executor.Executor
    problem : RotationProblem, optional
        The problem for the most relaxed point and the monotone pass in this process
        (built when not given).
    relaxing : bool
        Whether a larger value relaxes the turntable (a limit) or tightens it (inertia,
        friction).

    Returns
    -------
    dict
        The fields of a :class:`~insdesign.optimization.ParetoCurve`, for
        :func:`~insdesign.optimization.pareto_curve` to make it.
    """
    t0 = time.perf_counter()
    values = np.asarray(values, float)
    order = np.argsort(values if relaxing else -values, kind="stable")
    prob = problem or RotationProblem(design, family)
    n = values.size
    free = None
    try:
        free = prob.solve(**{parameter: float(values[order[-1]])})
    except InfeasibleDesignError:
        pass
    settled = {int(i) for i in order if free is not None and free.success
               and prob.feasible_at(free, **{parameter: float(values[i])})}
    todo = [int(i) for i in order if int(i) not in settled]
    got = executor.map(_solve_item, [(design, family, parameter, float(values[i]))
                                     for i in todo], label="pareto points")
    rs = dict(zip(todo, got))
    pts = st.CurvePoints(n)
    prev = None
    for i in order:
        i = int(i)
        v = float(values[i])
        r = free if i in settled else rs[i]
        if not isinstance(r, st.RotationOptimum):
            pts.why[i], r = r, None
        if prev is not None and (r is None or not r.success or r.objective > prev.objective):
            try:
                q = prob.resolve(prev, **{parameter: v})
            except InfeasibleDesignError:
                q = None
            if q is not None and q.success and (r is None or not r.success
                                                or q.objective < r.objective):
                r = q
            if r is None or not r.success or r.objective > prev.objective:
                r, pts.kept[i], pts.why[i] = prev, True, None
        if r is None:
            continue
        if r.success:
            prev = r
        pts.put(i, r)
    return dict(family=prob.family, parameter=parameter, values=values, **pts.fields(),
                label=prob.fam.label, time=time.perf_counter() - t0)

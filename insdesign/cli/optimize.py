"""``insdesign optimize [DESIGN] [--family NAME|all|freeform] [--write-design PATH]``: the
optimum law under the turntable's limits (adapter: design -> :mod:`insdesign.optimization`
-> :mod:`insdesign.presentation.optimum`)."""

from __future__ import annotations

import contextlib

from insdesign.cli.result import CommandResult, is_quiet
from insdesign.core.errors import AnalysisUnavailableError, DesignError
from insdesign.presentation import optimum as popt


def optimize(design, args) -> CommandResult:
    """``insdesign optimize``: the best law of the design's own law family (or
    ``--family NAME``) beside the design's own law, with the failed sub-solves, what the
    search evaluated and what relaxing each active limit buys (re-solved); ``--family
    all``: the trade table of every family. The report runs the same computation
    (:func:`insdesign.optimization.optimize_design`). Exit 1 when the result is not a
    success."""
    from insdesign.optimization import optimize_design, search_effort, trade_table
    family = getattr(args, "family", None)
    check = bool(getattr(args, "check_grid", False))
    out_path = getattr(args, "write_design", None)
    if family == "all":
        # (its progress: the executor's bar of the rows, "trade table rows")
        table = trade_table(design, certify=check, executor=_executor(design, args),
                            freeform=True)
        best = table.best()
        data = popt.trade_json(table, search_effort(design))
        files = []
        if out_path and best is not None:
            files.append(_write_design(design, best.result, out_path, data))
        return CommandResult(data, popt.trade_text(table, search_effort(design)),
                             0 if best is not None else 1, files=files)
    if family == "freeform" or (family is None and design.rotation.law == "tabulated"):
        from insdesign.optimization.trade import _objective
        return _freeform(design, _objective(design), out_path)
    from insdesign.optimization.study import design_problem
    from insdesign.optimization.trade import _objective
    # the objective of the estimate (built once per process, as the trade table's)
    ob = _objective(design)
    with _counting(ob, args, "optimize"):
        out = optimize_design(design, family, check_grid=check,
                              problem=design_problem(design, family, objective=ob))
    res = out.result
    ob = out.problem.objective
    breakdown = ob.breakdown(res.law) if res.law else {}
    phases = (ob.phase_offsets(res.law), ob.phase_values(res.law)) if res.law else (None,
                                                                                    None)
    data = popt.optimize_json(res, res.paper_amplitude, out.effort, breakdown, out.relaxed,
                              ob.settings(), *phases)
    files = _write_if(design, res, out_path, data)
    return CommandResult(
        data,
        popt.optimize_text(res, res.paper_amplitude, out.effort, out.relaxed, ob.settings(),
                           phases[1]),
        0 if res.success else 1, files=files)


@contextlib.contextmanager
def _counting(objective, args, label: str):
    """Progress of the search in objective evaluations, against the estimate's count
    (``args.estimate``, :func:`insdesign.cli.estimate.optimize_estimate`), with an ETA: the
    objective's ``sigmas`` counted on this instance for the block (the search itself is
    unchanged). ``--family all`` shows the executor's own bar of its rows instead
    (``trade table rows``)."""
    from insdesign.core.files import Progress
    est = getattr(args, "estimate", None)
    total = getattr(est, "evaluations", 0)
    if not total:
        yield
        return
    import os
    main = os.getpid()
    with Progress(total, label, is_quiet(args, False)) as bar:
        inner = objective.sigmas

        def sigmas(laws, *a, **kw):
            out = inner(laws, *a, **kw)
            if os.getpid() == main:        # a forked worker's copy counts nothing
                bar.update(min(len(laws), max(total - bar.done, 0)))
            return out
        objective.sigmas = sigmas
        try:
            yield
        finally:
            del objective.sigmas


def _freeform(design, ob, out_path) -> CommandResult:
    """``insdesign optimize --family freeform``: the error-optimal free-form law
    (:func:`insdesign.optimization.freeform.freeform_optimum`), beside the best sinusoid."""
    from insdesign.models.rotation import law_from_design
    from insdesign.optimization.freeform import freeform_optimum
    res = freeform_optimum(design, ob)
    try:
        current = ob.sigma(law_from_design(design))
    except (AnalysisUnavailableError, DesignError):
        current = None
    data = popt.optimize_json(res, res.paper_amplitude, None, ob.breakdown(res.law),
                              None, ob.settings())
    data["design_law_objective"] = current
    extra = popt.freeform_json(res)
    data["units"].update(extra.pop("units"))
    data.update(extra)
    files = _write_if(design, res, out_path, data)
    return CommandResult(data, popt.optimize_text(res, res.paper_amplitude, None, None,
                                                  ob.settings()) + "\n"
                         + popt.freeform_text(res), 0 if res.success else 1, files=files)


def _write_if(design, res, path, data: dict) -> list[str]:
    """``--write-design``: the design with the optimum's law, only for a success
    (``written_design`` is None otherwise: nothing is written)."""
    if not path:
        return []
    if not res.success:
        data["written_design"] = None
        return []
    return [_write_design(design, res, path, data)]


def _write_design(design, res, path, data: dict) -> str:
    """Write the design with the optimum's law (``--write-design``); records the path
    in ``data["written_design"]``."""
    from insdesign.optimization.export import write_design
    write_design(design, res, path)
    data["written_design"] = str(path)
    return str(path)


def _executor(design, args):
    """The executor of ``--workers``/``--scheduler`` (default: one worker per core)."""
    from insdesign.runtime.executor import executor_for
    return executor_for(design, getattr(args, "workers", None),
                        getattr(args, "scheduler", None))

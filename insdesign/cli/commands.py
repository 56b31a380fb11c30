"""One adapter per CLI command: design -> analysis -> presentation.

Each adapter takes the validated :class:`~insdesign.design.Design` and the parsed
arguments, runs the analysis, and returns a :class:`CommandResult` whose JSON object and
text are made by :mod:`insdesign.presentation`. The adapters hold no wording and no
formatting of their own.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from typing import Any

from insdesign.core.errors import AnalysisUnavailableError, DesignError
from insdesign.presentation import covariance as pcov
from insdesign.presentation import design as pdesign
from insdesign.presentation import modulation as pmod
from insdesign.presentation import optimum as popt
from insdesign.presentation import report_command as prep
from insdesign.presentation import simulation as psim
from insdesign.presentation.envelope import warning


@dataclass
class CommandResult:
    """What a CLI command produced.

    Attributes
    ----------
    data : dict
        JSON-ready results: SI values, with a ``units`` entry naming the unit of each.
    text : str
        The same results as a readable table with units, for the terminal.
    exit_code : int
        0 for success; 1 when a ``--strict`` check failed or an analysis did not finish.
    files : list of str
        Files the command wrote.
    result : object, optional
        The analysis result (for ``--timeseries``: a :class:`~insdesign.core.tables.Tabular`).
    warnings : list of dict
        What the reader must know about the results (entries of
        :func:`insdesign.presentation.envelope.warning`: the JSON ``warnings`` and
        stderr), e.g. a covariance beyond the linear model's small-angle range.
    """

    data: dict[str, Any]
    text: str
    exit_code: int = 0
    files: list[str] = field(default_factory=list)
    result: Any = None
    warnings: list = field(default_factory=list)


def _quiet(args, default: bool = True) -> bool:
    return bool(getattr(args, "quiet", default))


def check(design, args) -> CommandResult:
    """``insdesign check``: the normalised design, once its route is known to be flyable."""
    from insdesign.models.trajectory import build_trajectory
    build_trajectory(design)  # the route must be flyable (bank, climb, poles)
    from insdesign.design import SCHEMA
    from insdesign.models.imu.allan import imu_allan
    from insdesign.models.imu.spec import ImuSpec
    noise = imu_allan(ImuSpec.from_design(design))      # the sensor noise, Allan terms
    return CommandResult(pdesign.check_json(design, SCHEMA, noise),
                         pdesign.check_text(design, noise))


def modulation(design, args) -> CommandResult:
    """``insdesign modulation``: the modulation analysis of the design's law, with the
    body level at the mission's initial heading."""
    import math

    from insdesign.analyses.modulation import analyze, modulation_metrics
    from insdesign.core.frames import dcm_from_euler
    from insdesign.models.rotation import law_from_design
    from insdesign.models.trajectory import build_trajectory
    heading = design.mission.heading or 0.0
    law = law_from_design(design)
    res = analyze(law, C_nb=dcm_from_euler(heading, 0.0, 0.0),
                  angle_range=design.turntable.angle_range)
    metrics = None
    if math.isfinite(law.period):
        m = design.mission
        metrics = modulation_metrics(law, m.latitude, m.altitude, design,
                                     build_trajectory(design))
    notes = ([warning("resonance", w) for w in pmod.resonance_warnings(metrics)]
             + [warning("schuler_cycle", w) for w in pmod.schuler_cycle_lines(metrics)]
             if metrics else [])
    return CommandResult(pmod.modulation_json(res, design, heading, metrics),
                         pmod.modulation_text(res, design, heading, metrics),
                         warnings=notes)


def covariance(design, args) -> CommandResult:
    """``insdesign covariance``: covariance analysis (8) and modal periods of the design."""
    from insdesign.analyses.covariance import covariance_analysis
    from insdesign.analyses.modal import modal_analysis
    res = covariance_analysis(design, quiet=_quiet(args))
    m = design.mission
    periods = modal_analysis(m.latitude, m.altitude).periods()
    return CommandResult(pcov.covariance_json(res, periods),
                         pcov.covariance_text(res, periods, m.latitude), result=res,
                         warnings=pcov.validity_notes(res.settings))


def simulate(design, args) -> CommandResult:
    """``insdesign simulate``: one nonlinear run of the design with its sensor spec."""
    from insdesign.analyses.simulation import simulate as run
    res = run(design, errors="spec", quiet=_quiet(args, False))
    return CommandResult(psim.simulation_json(res), psim.simulation_text(res, design.name),
                         result=res)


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
    with Progress(total, label, _quiet(args, False)) as bar:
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


def report(design, args) -> CommandResult:
    """``insdesign report``: write the PDF and JSON; exit 1 under ``--strict`` if a
    requirement is not met or the design's law is infeasible on its turntable, and exit
    1 if an analysis failed unexpectedly. An invalid design, or an output path that
    cannot be written, raises :class:`~insdesign.core.errors.DesignError` (exit 2) before
    anything is written."""
    from insdesign.reporting import write_report
    from insdesign.reporting.requirements import PASSED
    res = write_report(design, getattr(args, "output", None), quiet=_quiet(args, False))
    strict = bool(getattr(args, "strict", False))
    not_met = [v for v in res.verdicts if v.status != PASSED]
    bad_law = not res.data.get("law_feasible", True)
    code = 1 if (strict and (not_met or bad_law)) or res.failures else 0
    files = [str(res.pdf), str(res.json)]
    return CommandResult(prep.report_json(res),
                         prep.report_text(res, design.name, not_met, strict), code,
                         files=files)

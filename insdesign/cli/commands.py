"""One adapter per CLI command: design -> analysis -> presentation.

Each adapter takes the validated :class:`~insdesign.design.Design` and the parsed
arguments, runs the analysis, and returns a :class:`CommandResult` whose JSON object and
text are made by :mod:`insdesign.presentation`. The adapters hold no wording and no
formatting of their own.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..errors import AnalysisUnavailableError, DesignError
from ..presentation import covariance as pcov
from ..presentation import design as pdesign
from ..presentation import modulation as pmod
from ..presentation import optimum as popt
from ..presentation import report as prep
from ..presentation import simulation as psim
from ..presentation.envelope import warning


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
        The analysis result (for ``--timeseries``: a :class:`~insdesign.results.Tabular`).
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
    from ..trajectory import build_trajectory
    build_trajectory(design)  # the route must be flyable (bank, climb, poles)
    from ..design import SCHEMA
    return CommandResult(pdesign.check_json(design, SCHEMA), pdesign.check_text(design))


def modulation(design, args) -> CommandResult:
    """``insdesign modulation``: the modulation analysis of the design's law, with the
    body level at the mission's initial heading."""
    from ..frames import dcm_from_euler
    from ..modulation import analyze
    from ..rotation import law_from_design
    import math

    from ..modulation import modulation_metrics
    from ..trajectory import build_trajectory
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
             if metrics else [])
    return CommandResult(pmod.modulation_json(res, design, heading, metrics),
                         pmod.modulation_text(res, design, heading, metrics),
                         warnings=notes)


def covariance(design, args) -> CommandResult:
    """``insdesign covariance``: covariance analysis (8) and modal periods of the design."""
    from ..covariance_analysis import covariance_analysis
    from ..modal import modal_analysis
    res = covariance_analysis(design, quiet=_quiet(args))
    m = design.mission
    periods = modal_analysis(m.latitude, m.altitude).periods()
    return CommandResult(pcov.covariance_json(res, periods),
                         pcov.covariance_text(res, periods, m.latitude), result=res,
                         warnings=pcov.validity_notes(res.settings))


def simulate(design, args) -> CommandResult:
    """``insdesign simulate``: one nonlinear run of the design with its sensor spec."""
    from ..simulation import simulate as run
    res = run(design, errors="spec", quiet=_quiet(args, False))
    return CommandResult(psim.simulation_json(res), psim.simulation_text(res, design.name),
                         result=res)


def optimize(design, args) -> CommandResult:
    """``insdesign optimize``: the optimum of the design's own law family (or
    ``--family NAME``), with its certificate, what relaxing each active limit buys
    (re-solved), and the design's own law on the same objective; ``--family all``: the
    trade table of every family. Exit 1 when the optimum is not a success."""
    from ..objective import NavigationObjective
    from ..optimization import RotationProblem, relaxed_solve, trade_table
    from ..presentation.limits import LIMITS
    from ..rotation import law_from_design
    family = getattr(args, "family", None)
    certify = not getattr(args, "no_certify", False)
    out_path = getattr(args, "write_design", None)
    ob = NavigationObjective(design)
    if family == "all":
        table = trade_table(design, certify=certify, objective=ob, freeform=True)
        best = table.best()
        data, text, files = popt.trade_json(table), popt.trade_text(table), []
        if out_path and best is not None:
            files.append(_write_design(design, best.result, out_path, data))
        return CommandResult(data, text, 0 if best is not None else 1, files=files)
    if family == "freeform" or (family is None and design.rotation.law == "tabulated"):
        return _freeform(design, ob, out_path)
    prob = RotationProblem(design, family, ob)
    res = prob.solve(certify=certify)
    relaxed = []
    if res.success:
        for name in res.active_constraints:
            base = name.partition(":")[0]
            if base in LIMITS and name in res.sensitivity:
                lim = LIMITS[base]
                relaxed.append(relaxed_solve(prob, res, name, lim.step * lim.scale))
    try:
        current = ob.sigma(law_from_design(design))
    except (AnalysisUnavailableError, DesignError):
        current = None
    breakdown = ob.breakdown(res.law) if res.law else {}
    data = popt.optimize_json(res, res.paper_amplitude, current, breakdown, relaxed)
    files = _write_if(design, res, out_path, data)
    return CommandResult(data, popt.optimize_text(res, res.paper_amplitude, current, relaxed),
                         0 if res.success else 1, files=files)


def _freeform(design, ob, out_path) -> CommandResult:
    """``insdesign optimize --family freeform``: the error-optimal free-form law
    (:func:`insdesign.optimization.freeform.freeform_optimum`), beside the best sinusoid."""
    from ..optimization.freeform import freeform_optimum
    from ..rotation import law_from_design
    res = freeform_optimum(design, ob)
    try:
        current = ob.sigma(law_from_design(design))
    except (AnalysisUnavailableError, DesignError):
        current = None
    data = popt.optimize_json(res, res.paper_amplitude, current, ob.breakdown(res.law))
    extra = popt.freeform_json(res)
    data["units"].update(extra.pop("units"))
    data.update(extra)
    files = _write_if(design, res, out_path, data)
    return CommandResult(data, popt.optimize_text(res, res.paper_amplitude, current) + "\n"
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
    from ..optimization.export import write_design
    write_design(design, res, path)
    data["written_design"] = str(path)
    return str(path)


def report(design, args) -> CommandResult:
    """``insdesign report``: write the PDF and JSON; exit 1 under ``--strict`` if a
    requirement is not met or the design's law is infeasible on its turntable, and exit
    1 if an analysis failed unexpectedly. An invalid design, or an output path that
    cannot be written, raises :class:`~insdesign.errors.DesignError` (exit 2) before
    anything is written."""
    from ..reporting import write_report
    from ..reporting.requirements import PASSED
    res = write_report(design, getattr(args, "output", None), quiet=_quiet(args, False))
    strict = bool(getattr(args, "strict", False))
    not_met = [v for v in res.verdicts if v.status != PASSED]
    bad_law = not res.data.get("law_feasible", True)
    code = 1 if (strict and (not_met or bad_law)) or res.failures else 0
    files = [str(res.pdf), str(res.json)]
    return CommandResult(prep.report_json(res),
                         prep.report_text(res, design.name, not_met, strict), code,
                         files=files)

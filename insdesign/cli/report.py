"""``insdesign report [DESIGN] [-o PATH] [--strict]``: the PDF design-review report and its
JSON (adapter: design -> :func:`insdesign.reporting.write_report` ->
:mod:`insdesign.presentation.report_command`)."""

from __future__ import annotations

from insdesign.cli.result import CommandResult, is_quiet
from insdesign.presentation import report_command as prep


def report(design, args) -> CommandResult:
    """``insdesign report``: write the PDF and JSON; exit 1 under ``--strict`` if a
    requirement is not met or the design's law is infeasible on its turntable, and exit
    1 if an analysis failed unexpectedly. An invalid design, or an output path that
    cannot be written, raises :class:`~insdesign.core.errors.DesignError` (exit 2) before
    anything is written."""
    from insdesign.reporting import write_report
    from insdesign.reporting.requirements import PASSED
    res = write_report(design, getattr(args, "output", None), quiet=is_quiet(args, False))
    strict = bool(getattr(args, "strict", False))
    not_met = [v for v in res.verdicts if v.status != PASSED]
    bad_law = not res.data.get("law_feasible", True)
    code = 1 if (strict and (not_met or bad_law)) or res.failures else 0
    files = [str(res.pdf), str(res.json)]
    return CommandResult(prep.report_json(res),
                         prep.report_text(res, design.name, not_met, strict), code,
                         files=files)

"""``insdesign covariance [DESIGN]``: the covariance analysis (8) and the modal periods
(adapter: design -> :mod:`insdesign.analyses.covariance` ->
:mod:`insdesign.presentation.covariance`)."""

from __future__ import annotations

from insdesign.cli.result import CommandResult, is_quiet
from insdesign.presentation import covariance as pcov


def covariance(design, args) -> CommandResult:
    """``insdesign covariance``: covariance analysis (8) and modal periods of the design."""
    from insdesign.analyses.covariance import covariance_analysis
    from insdesign.analyses.modal import modal_analysis
    res = covariance_analysis(design, quiet=is_quiet(args))
    m = design.mission
    periods = modal_analysis(m.latitude, m.altitude).periods()
    return CommandResult(pcov.covariance_json(res, periods),
                         pcov.covariance_text(res, periods, m.latitude), result=res,
                         warnings=pcov.validity_notes(res.settings))

"""``insdesign budget [DESIGN]``: the error budget of the design (adapter: design ->
:func:`insdesign.analyses.budget.error_budget` -> :mod:`insdesign.presentation.budget`)."""

from __future__ import annotations

from insdesign.cli.result import CommandResult, is_quiet
from insdesign.presentation import budget as pbud
from insdesign.presentation.covariance import validity_notes

__all__ = ["budget"]


def budget(design, args) -> CommandResult:
    """``insdesign budget``: what each error source contributes, by source and by sensor
    axis, at the mission end (``--json``: also every term and the settings)."""
    from insdesign.analyses.budget import error_budget
    res = error_budget(design, quiet=is_quiet(args, False))
    return CommandResult(pbud.budget_json(res), pbud.budget_text(res, design.name),
                         result=res, warnings=validity_notes(res.settings))

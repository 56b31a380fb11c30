"""What a command's adapter returns (:class:`CommandResult`), the one shape the main loop
of :mod:`insdesign.cli` wraps in the JSON envelope."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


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


def is_quiet(args, default: bool = True) -> bool:
    """Whether ``--quiet`` (``-q``) was given; ``default`` when the command has no such
    flag."""
    return bool(getattr(args, "quiet", default))

"""``insdesign montecarlo [DESIGN] --runs N [--workers N] [--scheduler ADDRESS]``: the
nonlinear Monte Carlo (adapter: design ->
:func:`insdesign.analyses.montecarlo.nonlinear_monte_carlo`
-> :mod:`insdesign.presentation.montecarlo`)."""

from __future__ import annotations

import argparse

from insdesign.cli.commands import CommandResult, _quiet
from insdesign.presentation import montecarlo as pmc

__all__ = ["montecarlo", "add_arguments"]


def _positive(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return n


def _runs(text: str) -> int:
    """``--runs``: 1 to the cap of ``analysis.monte_carlo_runs``."""
    from insdesign.design.document import _ANALYSIS_REQUIREMENTS
    hi = int(_ANALYSIS_REQUIREMENTS["analysis.monte_carlo_runs"].hi)
    n = _positive(text)
    if n > hi:
        raise argparse.ArgumentTypeError(
            f"at most {hi} runs (the limit of analysis.monte_carlo_runs), got {text!r}")
    return n


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The command's own flags."""
    parser.add_argument("--runs", type=_runs, metavar="N",
                        help="number of runs, 1-100000 (default: "
                             "analysis.monte_carlo_runs); work estimated beyond a day, or "
                             "beyond half the available memory, is refused")
    parser.add_argument("--workers", type=_positive, metavar="N",
                        help="worker processes (default: one per core)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="a dask scheduler, e.g. tcp://host:8786 (needs the dask "
                             "extra)")


def montecarlo(design, args) -> CommandResult:
    """``insdesign montecarlo``: percentiles of the final and maximum horizontal error
    of the nonlinear SINS over seeded runs, with confidence intervals, against the
    covariance."""
    from insdesign.analyses.montecarlo import nonlinear_monte_carlo
    res = nonlinear_monte_carlo(design, getattr(args, "runs", None),
                                workers=getattr(args, "workers", None),
                                scheduler=getattr(args, "scheduler", None),
                                quiet=_quiet(args, False))
    return CommandResult(pmc.montecarlo_json(res), pmc.montecarlo_text(res, design.name),
                         result=res)


montecarlo.add_arguments = add_arguments

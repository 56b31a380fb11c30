"""Command-line interface: ``insdesign COMMAND [DESIGN] [--set KEY=VALUE ...] [--json]``.

Every command takes the same optional design file and ``--set`` overrides, and prints a
table with units, or with ``--json`` one JSON object of one shape for every command: the
envelope of :mod:`insdesign.presentation.envelope` (``schema_version``, ``command``,
``insdesign_version``, the ``design`` block ``name``/``source``/``digest``/``overrides``, a
``units`` map and ``warnings``) around the command's own keys, SI values. This main loop
applies the envelope to whatever a command's adapter returns, so a command added to
:data:`COMMANDS` gets it by construction.

Exit codes (:data:`EXIT_CODES`): 0 success; 1 a ``--strict`` requirement of the report
failed or an analysis could not finish; 2 an invalid design or command line, or with
``--strict`` a rotation law the turntable cannot carry (a one-paragraph message, never a
traceback); 3 an analysis that does not handle this design
(:class:`~insdesign.core.errors.AnalysisUnavailableError`, e.g. the optimiser on a two-axis
scheme); 130 interrupted by SIGINT (Ctrl-C), 143 by SIGTERM: the work stops within 2 s,
every worker process is ended and no partial file is left (:mod:`insdesign.core.interrupt`).

A rotation law the turntable cannot carry (:func:`insdesign.api.law_problem`):
``check``, ``modulation``, ``covariance`` and ``simulate`` are kinematic or what-if
analyses, so they compute as if the table followed the law, print a warning on stderr and
list it in the JSON ``warnings`` (code ``infeasible_law``); ``--strict`` makes it an error
(exit 2) before anything is computed. ``optimize`` looks for a law that fits, so the
design's own law does not matter to it. ``report`` states it on its title page and
summary, warns the same way, and under ``--strict`` exits 1 once the report is written.
The top-level API behaves the same (:func:`insdesign.api.check_law`).

The commands of :data:`PARALLEL` take ``--workers N`` (a local pool of N processes; the
default is one per core) and ``--scheduler ADDRESS`` (a ``dask.distributed`` cluster, checked
before any analysis) for their independent work (:mod:`insdesign.runtime.executor`); the results do
not depend on them.

``simulate`` and ``covariance`` take ``--timeseries PATH`` (``.csv``, or ``.parquet`` with
the ``pandas`` extra): the result's time series (:meth:`insdesign.core.tables.Tabular.export`),
written whole or not at all.

Output paths (``report -o``, ``--timeseries``) are checked before any analysis: a path
that is a directory, under a file or a broken link, or in a folder where no file can be
created is an error (exit 2) naming the problem. A folder on the way that does not exist
is created when the file is written, and the command says so first (``insdesign: note:
the folder 'out' does not exist; it is created when the report is written``; not with
``-q``); a report that cannot be written removes the folders it made. Progress goes to
stderr on a terminal, never with ``-q``.

The commands are adapters, one module per command (:mod:`insdesign.cli.check`,
``modulation``, ``covariance``, ``simulate``, ``budget``, ``montecarlo``, ``optimize``,
``report``), each returning a :class:`~insdesign.cli.result.CommandResult`: design ->
analysis -> presentation (:mod:`insdesign.presentation`). A new command is a module here
with its adapter, added to :data:`COMMANDS`. An import error of insdesign's own modules
is a bug and shows as one; it is never turned into a notice.
"""

from __future__ import annotations

import argparse
import os
import sys
import textwrap
from typing import Sequence

from insdesign import __version__
from insdesign.cli.budget import budget as _budget
from insdesign.cli.check import check as _check
from insdesign.cli.covariance import covariance as _covariance
from insdesign.cli.modulation import modulation as _modulation
from insdesign.cli.montecarlo import montecarlo as _montecarlo
from insdesign.cli.optimize import optimize as _optimize
from insdesign.cli.report import report as _report
from insdesign.cli.result import CommandResult
from insdesign.cli.simulate import simulate as _simulate
from insdesign.core.errors import (
    AnalysisUnavailableError,
    ClusterError,
    DesignError,
    InfeasibleDesignError,
    InsDesignError,
    OptionalDependencyError,
)

__all__ = ["main", "COMMANDS", "EXIT_CODES", "CommandResult"]

#: Exit code -> meaning.
EXIT_CODES = {0: "success",
              1: "a --strict requirement failed or an analysis could not finish",
              2: "an invalid design or command line, or an infeasible law under --strict",
              3: "an analysis that does not handle this design",
              130: "interrupted by SIGINT (Ctrl-C)",
              143: "terminated by SIGTERM"}

#: Commands that compute on any law (kinematic or what-if): an infeasible law is a
#: warning, and an error with --strict.
WHAT_IF = ("check", "modulation", "covariance", "simulate", "budget", "montecarlo")
#: Commands that run independent work through insdesign.runtime.executor: --workers and
#: --scheduler (the design keys analysis.workers, analysis.scheduler). ``montecarlo``
#: declares the two flags itself (:mod:`insdesign.cli.montecarlo`).
PARALLEL = ("report", "optimize")
#: Commands whose time series --timeseries writes.
TIMESERIES = ("simulate", "covariance", "budget", "montecarlo")

#: command -> (adapter, one-line help)
COMMANDS = {
    "check": (_check, "validate a design and print it normalised, with units"),
    "modulation": (_modulation,
                   "residual fractions, rates and swing of the design's rotation law"),
    "covariance": (_covariance,
                   "covariance analysis (8) of the linear error model over the mission"),
    "simulate": (_simulate,
                 "nonlinear SINS simulation (1)-(4) of the mission with the rotating block"),
    "budget": (_budget, "error budget: what each error source contributes to the "
                        "navigation error"),
    "montecarlo": (_montecarlo, "nonlinear Monte Carlo: percentiles of the horizontal "
                                "error with confidence intervals, against the covariance"),
    "optimize": (_optimize,
                 "best law of the design's law family (or --family NAME, or all) under "
                 "the turntable limits, beside the design's own law"),
    "report": (_report, "write the PDF design-review report and its JSON"),
}


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="insdesign",
        description="Design toolbox for rotation-modulated strapdown INS.",
        epilog="Quantities carry units: --set rotation.amplitude=\"140 deg\".")
    p.add_argument("--version", action="version", version=f"insdesign {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    for name, (_, help_) in COMMANDS.items():
        s = sub.add_parser(name, help=help_, description=help_)
        s.add_argument("design", nargs="?", metavar="DESIGN",
                       help="TOML design file (default: the built-in default design)")
        s.add_argument("--set", dest="overrides", action="append", default=[],
                       metavar="KEY=VALUE",
                       help="override a design key, e.g. --set mission.duration=\"2 h\"")
        s.add_argument("--json", action="store_true",
                       help="print one JSON object (SI values, with their units)")
        s.add_argument("-q", "--quiet", action="store_true", help="no progress output")
        if name == "optimize":
            from insdesign.optimization.registry import FAMILIES
            s.add_argument("--family", metavar="NAME",
                           help=f"law family: {', '.join(FAMILIES)}, freeform (the "
                                f"error-optimal periodic law of the design's axis), or "
                                f"'all' for the trade table (default: the design's own)")
            s.add_argument("--write-design", metavar="PATH",
                           help="also write the design with the optimum's law to PATH "
                                "(TOML; a free-form law as a tabulated law)")
            s.add_argument("--check-grid", action="store_true",
                           help="also scan the family's dense grid on the same objective "
                                "(a check at a finer spacing, not a bound; slower)")
            s.add_argument("--no-certify", action="store_true", help=argparse.SUPPRESS)
        if name in PARALLEL:
            s.add_argument("--workers", type=int, metavar="N",
                           help="run independent work (Monte Carlo runs, sweeps, Pareto "
                                "points, the report's analyses) on N local processes "
                                "(default: analysis.workers, else one per core)")
            s.add_argument("--scheduler", metavar="ADDRESS",
                           help="send that work to the dask.distributed scheduler at "
                                "ADDRESS, e.g. tcp://10.0.0.5:8786 (needs the dask "
                                "extra; default: analysis.scheduler)")
        if name in WHAT_IF:
            s.add_argument("--strict", action="store_true",
                           help="a rotation law the turntable cannot carry is an error "
                                "(exit 2), not a warning")
        if name in TIMESERIES:
            s.add_argument("--timeseries", metavar="PATH",
                           help="also write the time series to PATH (.csv, or .parquet "
                                "with the pandas extra), SI values with their units; "
                                "missing folders are created (the command says so)")
        adapter = COMMANDS[name][0]
        if hasattr(adapter, "add_arguments"):   # a command with flags of its own
            adapter.add_arguments(s)
        if name == "report":
            s.add_argument("-o", "--output", metavar="PATH",
                           help="PDF path (default: reports/<design name>.pdf); missing "
                                "folders are created (the command says so)")
            s.add_argument("--strict", action="store_true",
                           help="exit 1 if any requirement fails or the rotation law is "
                                "infeasible on the turntable")
    return p


def _say(kind: str, msg: str) -> None:
    text = textwrap.fill(msg, width=88, break_long_words=False, break_on_hyphens=False)
    print(f"insdesign: {kind}: {text}", file=sys.stderr)


def _error(msg: str, code: int) -> int:
    _say("error", msg)
    return code


def _check_timeseries(path: str) -> list:
    """Refuse, before any analysis, a --timeseries path that cannot be written; the
    folders that writing it will create."""
    from pathlib import Path

    from insdesign.core.files import check_writable
    p = Path(path)
    hint = "give --timeseries a .csv or .parquet path in a folder you can write to"
    if p.is_dir():
        raise DesignError(f"{path!r} is a directory; {hint}", "--timeseries")
    if p.suffix.lower() not in (".csv", ".parquet"):
        raise DesignError(f"the file name must end in .csv or .parquet, got {path!r}",
                          "--timeseries")
    if p.suffix.lower() == ".parquet":
        from insdesign.core.optional import require
        require("pyarrow", "--timeseries to a .parquet file")
    return check_writable(p, "--timeseries", "the time series", hint)


def _say_created(folders: list, what: str, args) -> None:
    """The policy for a folder that does not exist: it is made when the file is written,
    and the command says so beforehand (not with -q)."""
    if folders and not args.quiet:
        _say("note", f"the folder {str(folders[-1])!r} does not exist; it is created "
                     f"when {what} is written")


#: Seconds that --scheduler waits for the scheduler to answer, and for a first worker.
SCHEDULER_TIMEOUT = 5.0


def _check_scheduler(address: str) -> None:
    """Refuse, before any analysis, a --scheduler that cannot take the work: malformed,
    unreachable, silent, not dask, or without a worker, each within
    :data:`SCHEDULER_TIMEOUT` s (:mod:`insdesign.runtime.cluster`)."""
    from insdesign.core.errors import ArgumentError, ClusterError
    from insdesign.runtime.executor import DaskExecutor
    try:
        DaskExecutor(address, timeout=SCHEDULER_TIMEOUT).close()
    except (ArgumentError, ClusterError) as exc:
        raise DesignError(str(exc), "--scheduler") from None


def _estimate(design, args):
    """The up-front estimate of ``montecarlo``, ``report`` and ``optimize``
    (:mod:`insdesign.cli.estimate`): refused beyond reason (the Monte Carlo's), else said on
    a terminal before the work (not with -q). The optimize estimate builds the design's
    objective (once per process), which the command then reuses."""
    from insdesign.cli import estimate as E
    if args.command == "montecarlo":
        est = E.montecarlo_estimate(design, getattr(args, "runs", None),
                                    getattr(args, "workers", None))
        key = "--runs" if getattr(args, "runs", None) else "analysis.monte_carlo_runs"
    elif args.command == "report":
        from insdesign.reporting.effort import report_effort
        eff = report_effort(design)
        est = E.report_estimate(design, eff.monte_carlo_rate, eff.output_step)
        key = "analysis.monte_carlo_runs"
    elif args.command == "optimize":
        try:
            est = E.optimize_estimate(design, getattr(args, "family", None),
                                      getattr(args, "workers", None))
        except InsDesignError:
            return None          # the command itself says what is wrong, as it would
        args.estimate = est          # the total of the search's progress
        if not args.quiet and sys.stderr.isatty():
            print(f"insdesign: {est.sentence()}", file=sys.stderr, flush=True)
        return est
    else:
        return None
    E.check(est, key)
    if not args.quiet and sys.stderr.isatty():
        print(f"insdesign: {est.sentence()}", file=sys.stderr, flush=True)
    return est


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (:data:`EXIT_CODES`).

    SIGINT and SIGTERM stop the command under the policy of :mod:`insdesign.core.interrupt`
    (exit 130 / 143, every worker process ended, no partial file). Run as the program
    (``argv`` None), an interrupted command ends the process at once
    (:func:`insdesign.core.interrupt.leave`), without the interpreter's finalisation.

    Parameters
    ----------
    argv : sequence of str, optional
        The command line without the program name (``["simulate", "design.toml"]``).
        None (the program, ``insdesign ...``): ``sys.argv[1:]``, insdesign's warnings
        shown as the CLI's own one-line messages, and an interrupt ends the process.

    Returns
    -------
    int
        The exit code (:data:`EXIT_CODES`; 0 success, 130 / 143 interrupted).
    """
    import warnings

    from insdesign.core import interrupt
    from insdesign.core.errors import InsDesignWarning
    shown = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, InsDesignWarning):     # one line, as the CLI's own
            _say("warning", str(message))
        else:
            shown(message, category, filename, lineno, file, line)
    if argv is None:     # the program: insdesign's warnings as its own lines
        warnings.showwarning = show
    with interrupt.handling():
        try:
            return _main(argv)
        except KeyboardInterrupt:
            code = _interrupted()
        except Exception:
            if interrupt.received() is None:
                raise          # a bug: shown as one
            code = _interrupted()   # the error an interrupted kernel left behind
        finally:
            warnings.showwarning = shown
        if argv is None:
            interrupt.leave(code)
        return code


def _interrupted() -> int:
    """Say so, end every descendant process still alive, and give the exit code."""
    import signal as _signal

    from insdesign.core import interrupt
    sig = interrupt.received()
    interrupt.kill_descendants()
    name = _signal.Signals(sig).name if sig is not None else "SIGINT"
    return _error(f"interrupted ({name}); no output file was written or changed",
                  interrupt.exit_code(130))


def _main(argv: Sequence[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    from insdesign.api import law_problem, law_warning_text, load_design
    from insdesign.core.files import dumps
    from insdesign.presentation.envelope import envelope, warning
    notes = []
    try:
        if getattr(args, "timeseries", None):
            _say_created(_check_timeseries(args.timeseries), "the time series", args)
        # optimize searches for a law that fits: the swing of the law the design holds
        # does not refuse it
        design = load_design(args.design, args.overrides,
                             law_swing=args.command != "optimize")
        if args.command == "report":     # -o checked before any analysis, as above
            from pathlib import Path

            from insdesign.reporting.writer import check_output, default_path
            pdf = Path(args.output) if args.output else default_path(design)
            if pdf.suffix.lower() == ".pdf":   # (the writer words a wrong suffix)
                _say_created(check_output(pdf), "the report", args)
        if getattr(args, "scheduler", None) is not None:   # "" too: it is an error
            _check_scheduler(args.scheduler)
        elif hasattr(args, "scheduler") and design.values.get("analysis.scheduler"):
            _check_scheduler(design.values["analysis.scheduler"])   # the design's own
        if getattr(args, "workers", None) is not None or getattr(args, "scheduler", None):
            design = design.with_execution(args.workers, args.scheduler)
        est = _estimate(design, args)       # refused or said before any analysis
        problem = law_problem(design) if args.command != "optimize" else None
        if problem is not None:
            if args.command in WHAT_IF and args.strict:
                raise problem
            _say("warning", law_warning_text(problem))
            notes.append(warning("infeasible_law", law_warning_text(problem)))
        result = COMMANDS[args.command][0](design, args)
        if est is not None and isinstance(result.data, dict):
            result.data["estimate"] = est.as_dict()
            result.data.setdefault("units", {})["estimate"] = dict(est.UNITS)
        for w in result.warnings:            # what the analysis itself warns about
            _say("warning", w["message"])
            notes.append(w)
        if getattr(args, "timeseries", None):
            try:
                result.files.append(str(result.result.export(args.timeseries)))
            except OSError as exc:
                raise DesignError(f"cannot write {args.timeseries!r}: "
                                  f"{exc.strerror or exc}; nothing was written",
                                  "--timeseries") from None
    except AnalysisUnavailableError as exc:
        return _error(str(exc), 3)
    except ClusterError as exc:       # the cluster failed during the work
        return _error(f"cluster error: {exc}", 1)
    except InfeasibleDesignError as exc:
        return _error(f"infeasible design: {exc}", 2)
    except OptionalDependencyError as exc:
        return _error(f"missing optional package: {exc}", 2)
    except InsDesignError as exc:
        key = getattr(exc, "key", None) or ""
        what = "invalid command line" if key.startswith("--") else "invalid design"
        return _error(f"{what}: {exc}", 2)
    try:
        if args.json:
            data = envelope(args.command, design, result.data, notes, version=__version__)
            print(dumps(data, indent=2))
        else:
            print(result.text)
        sys.stdout.flush()
    except BrokenPipeError:  # e.g. `insdesign check | head`: the reader left early
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return result.exit_code

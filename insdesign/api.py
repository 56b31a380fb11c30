"""The top-level API: ``insdesign.load_design``, ``simulate``, ``covariance``, ``budget``,
``monte_carlo``, ``optimize`` and ``report``, reached from the package as
``control.forced_response`` is from control.

>>> import insdesign
>>> design = insdesign.load_design()            # the paper's case (the built-in default)
>>> design.name
'paper-default'

Each function takes a design: a :class:`~insdesign.design.Design`, the path of a TOML
design file, or None for the built-in default design; ``overrides`` (``["rotation.period=60
s"]``) are applied on top, as ``--set`` does on the command line. Each returns the result
object of its analysis, whose numbers are SI and which has ``.to_pandas()``,
``.export(path)`` (CSV or Parquet) and ``.plot()`` (display units), see
:mod:`insdesign.core.tables`.

The names and the modules
-------------------------
No module of the package has the name of a top-level function: the modules behind
them are :mod:`insdesign.design`, :mod:`insdesign.analyses.simulation`,
:mod:`insdesign.analyses.covariance`, :mod:`insdesign.analyses.budget`,
:mod:`insdesign.analyses.montecarlo`, :mod:`insdesign.optimization` and
:mod:`insdesign.reporting`, so ``insdesign.covariance`` is always this module's function,
whatever was imported before.

A law the turntable cannot carry
--------------------------------
The kinematic and what-if analyses compute on a design whose rotation law the turntable
cannot carry (they assume the table follows the law): :func:`simulate` and
:func:`covariance` warn with an :class:`~insdesign.core.errors.InfeasibleLawWarning` that names
the exceeded limits, and ``strict=True`` makes it an
:class:`~insdesign.core.errors.InfeasibleDesignError` before anything is computed. The CLI does
the same (a warning on stderr and in the JSON ``warnings``; ``--strict`` exits 2), through
:func:`check_law`. :func:`optimize` looks for a law that fits, so the design's own law does
not matter to it; :func:`report` states the infeasible law on its title page and summary.
The building blocks (:func:`insdesign.analyses.covariance.covariance_analysis`,
:func:`insdesign.analyses.simulation.simulate`,
:func:`insdesign.analyses.modulation.analyze`) never consult
the turntable: they compute what they are given, as the CLI does.

Importing :mod:`insdesign` stays fast: these functions, and the modules behind them, are
imported when first used (PEP 562).
"""

from __future__ import annotations

import os
import warnings
from typing import Any, Sequence

from insdesign.core.errors import ArgumentError, InfeasibleDesignError, InfeasibleLawWarning
from insdesign.design import Design
from insdesign.design import load_design as _load_fields

__all__ = ["load_design", "simulate", "covariance", "budget", "monte_carlo", "optimize",
           "report", "as_design", "check_law", "law_problem", "law_warning_text"]


def load_design(path: str | os.PathLike | None = None, overrides: Sequence[str] = (), *,
                law_swing: bool = True) -> Design:
    """A design read, checked key by key and checked against its models.

    :func:`insdesign.design.load_design` (every key, and the checks of several keys that
    need no model), then :func:`insdesign.models.check.check_design` (the law built from
    its parameters, its swing on the cable, the turntable's axes).

    Parameters
    ----------
    path : str, path-like or None
        A TOML design file, or the name of a built-in example (``"ship"``); None gives the
        built-in default design (the paper's case).
    overrides : str, mapping or sequence of str
        ``KEY=VALUE`` strings (``"rotation.period=60 s"``), as ``--set`` takes them.
    law_swing : bool
        Check the swing of the design's law against ``turntable.angle_range`` (default);
        ``insdesign optimize`` loads with False, since finding a law that fits is its job.

    Returns
    -------
    Design

    Raises
    ------
    DesignError
        For anything wrong with the file or an override; the message names the key.

    Examples
    --------
    >>> import insdesign
    >>> d = insdesign.load_design(None, ["rotation.period=60 s"])
    >>> d.rotation.law, d.rotation.period                 # SI inside: s
    ('sinusoidal', 60.0)
    """
    from insdesign.models.check import check_design
    design = _load_fields(path, overrides)
    check_design(design, law_swing)
    return design


def as_design(design: Design | str | os.PathLike | None = None,
              overrides: Sequence[str] = ()) -> Design:
    """The design an API function was given, with ``overrides`` applied.

    Parameters
    ----------
    design : Design, str, path-like or None
        A loaded design, the path of a TOML design file, or None for the built-in
        default design.
    overrides : str, mapping or sequence of str
        ``KEY=VALUE`` strings (``"rotation.period=60 s"``), as ``--set`` takes them: one
        string, a list of them, or a mapping ``{"rotation.period": "60 s"}``; a row of a
        list of tables by its index (``"mission.segments[1].duration=5 s"``).

    Returns
    -------
    Design

    Raises
    ------
    DesignError
        For anything wrong with the file or an override.
    ArgumentError
        If ``design`` is none of these.
    """
    if isinstance(design, Design):
        if not overrides:
            return design
        from insdesign.models.check import check_design
        derived = design.with_overrides(overrides)
        check_design(derived)
        return derived
    if design is None or isinstance(design, (str, os.PathLike)):
        return load_design(design, overrides)
    raise ArgumentError(f"design must be a Design (from insdesign.load_design), the path "
                        f"of a TOML design file, or None for the default design; got a "
                        f"{type(design).__name__}")


def law_problem(design: Design) -> InfeasibleDesignError | None:
    """Why the turntable cannot carry the design's own rotation law, or None if it can.

    Parameters
    ----------
    design : Design
        The design whose own ``[rotation]`` law is loaded on its ``[turntable]``: peak
        torque [N*m], rate [rad/s] and power [W] with the vehicle's manoeuvres
        (:func:`insdesign.models.turntable_load.check_feasible`).

    Returns
    -------
    InfeasibleDesignError or None
        Its message names each exceeded limit (``turntable.max_torque`` ...), the peak the
        law needs, the limit, and when in the period it is exceeded.
    """
    from insdesign.models.turntable_load import check_feasible
    try:
        check_feasible(design)
    except InfeasibleDesignError as exc:
        return exc
    return None


def law_warning_text(problem: InfeasibleDesignError) -> str:
    """The warning of an analysis that runs on a law the turntable cannot carry.

    Parameters
    ----------
    problem : InfeasibleDesignError
        Why the turntable cannot carry the law (:func:`law_problem`); its message is
        quoted.

    Returns
    -------
    str
        The warning's text, ending with the error's message.
    """
    return (f"the turntable cannot carry this design's rotation law; the results assume "
            f"that it does: {problem}")


def check_law(design: Design, strict: bool = False, stacklevel: int = 2
              ) -> InfeasibleDesignError | None:
    """Whether the turntable can carry the design's own rotation law: the one policy of the
    API and the CLI for the analyses that compute on any law.

    Parameters
    ----------
    design : Design
    strict : bool
        Raise instead of warning.
    stacklevel : int
        Of the warning (2: the caller's caller).

    Returns
    -------
    InfeasibleDesignError or None
        The error that ``strict`` would raise (its message names each exceeded limit, the
        peak the law needs and the limit), after warning with it; None if the law fits.

    Raises
    ------
    InfeasibleDesignError
        With ``strict``, if the law does not fit.
    """
    problem = law_problem(design)
    if problem is not None:
        if strict:
            raise problem
        warnings.warn(InfeasibleLawWarning(law_warning_text(problem)),
                      stacklevel=stacklevel + 1)
    return problem


def simulate(design: Design | str | os.PathLike | None = None,
             overrides: Sequence[str] = (), *, errors: Any = "spec",
             seed: int | None = None, strict: bool = False, quiet: bool = True,
             **options: Any):
    """Fly the design's mission with the nonlinear SINS (1)-(4) and the rotating block.

    Parameters
    ----------
    design : Design, str, path-like or None
        A design, a design file, or None for the built-in default (the paper's case).
    overrides : sequence of str
        ``KEY=VALUE`` strings applied on top (``"imu.rate=50 Hz"``).
    errors : {'spec', 'none'}, ImuErrors or dict
        ``'spec'`` draws one realisation of the design's sensor errors (seeded);
        ``'none'`` is an error-free IMU; an :class:`~insdesign.models.imu.errors.ImuErrors` injects
        given errors.
    seed : int, optional
        Seed of every random draw; default ``analysis.seed``. Recorded in the result.
    strict : bool
        A rotation law the turntable cannot carry is an error, not a warning.
    quiet : bool
        No progress on the terminal.
    **options
        ``law``, ``vertical``, ``rate`` of :func:`insdesign.analyses.simulation.simulate`.

    Returns
    -------
    insdesign.analyses.simulation.SimulationResult
        Errors at ``analysis.output_step`` [SI]; ``.to_pandas()``, ``.export(path)``,
        ``.plot()``, ``.to_timeresponse()``.

    Warns
    -----
    InfeasibleLawWarning
        If the turntable cannot carry the design's law (the run assumes it does).

    Examples
    --------
    An hour at rest at 20 Hz with a north gyro bias of 0.01 deg/h, with the design's
    sinusoidal law and without rotation:

    >>> import insdesign
    >>> from insdesign.models.imu.errors import ImuErrors
    >>> from insdesign.models.rotation import NoRotation
    >>> from insdesign.core.units import DEG_PER_H
    >>> short = ["mission.profile=stationary", "mission.segments=[]",
    ...          "mission.duration=1 h", "imu.rate=20 Hz"]
    >>> bias = ImuErrors.constant(gyro_bias_s=(0.0, 0.01 * DEG_PER_H, 0.0))
    >>> res = insdesign.simulate(None, short, errors=bias)
    >>> fixed = insdesign.simulate(None, short, errors=bias, law=NoRotation("z"))
    >>> float(res.t[-1])                                  # s
    3600.0
    >>> print(f"{fixed.final_horizontal_error:.0f} m without rotation, "
    ...       f"{res.final_horizontal_error:.1f} m with it")
    1353 m without rotation, 8.7 m with it
    """
    from insdesign.analyses.simulation import simulate as run
    d = as_design(design, overrides)
    check_law(d, strict)
    return run(d, errors, seed, quiet, **options)


def covariance(design: Design | str | os.PathLike | None = None,
               overrides: Sequence[str] = (), *, strict: bool = False, quiet: bool = True,
               **options: Any):
    """Covariance analysis (8) of the linear error model over the design's mission.

    Parameters
    ----------
    design : Design, str, path-like or None
        A design, a design file, or None for the built-in default (the paper's case).
    overrides : sequence of str
        ``KEY=VALUE`` strings applied on top (or one string, or a mapping; see
        :func:`as_design`).
    strict : bool
        A rotation law the turntable cannot carry is an error, not a warning.
    quiet : bool
        No progress on the terminal.
    **options
        ``trajectory``, ``law``, ``terms``, ``step``, ``output_step``,
        ``initial_attitude_sigma``, ``duration`` of
        :func:`insdesign.analyses.covariance.covariance_analysis`.

    Returns
    -------
    insdesign.analyses.covariance.CovarianceResult
        Sigmas of every navigation state, horizontal sigma and CEP [SI];
        ``.to_pandas()``, ``.export(path)``, ``.plot()``, ``.to_timeresponse()``.

    Warns
    -----
    InfeasibleLawWarning
        If the turntable cannot carry the design's law (the analysis assumes it does).

    Examples
    --------
    >>> import insdesign
    >>> res = insdesign.covariance(None, ["mission.profile=stationary",
    ...                                   "mission.segments=[]", "mission.duration=1 h"])
    >>> res.state_names[:3]
    ('dE', 'dN', 'dU')
    >>> bool(res.final_cep < res.final_horizontal_sigma)   # m: CEP ~ 1.18 sigma / sqrt(2)
    True
    """
    from insdesign.analyses.covariance import covariance_analysis
    d = as_design(design, overrides)
    check_law(d, strict)
    return covariance_analysis(d, quiet=quiet, **options)


def budget(design: Design | str | os.PathLike | None = None,
           overrides: Sequence[str] = (), *, strict: bool = False, quiet: bool = True,
           **options: Any):
    """The error budget: each error source's and sensor axis' contribution to the
    covariance (8), whose variances add exactly to the total.

    Parameters
    ----------
    design : Design, str, path-like or None
        A design, a design file, or None for the built-in default (the paper's case).
    overrides : sequence of str
        ``KEY=VALUE`` strings applied on top (or one string, or a mapping; see
        :func:`as_design`).
    strict : bool
        A rotation law the turntable cannot carry is an error, not a warning.
    quiet : bool
        No progress on the terminal.
    **options
        ``trajectory``, ``law``, ``terms``, ``step``, ``output_step``, ``duration``,
        ``alignment``, ``full`` of :func:`insdesign.analyses.budget.error_budget`.

    Returns
    -------
    insdesign.analyses.budget_result.BudgetResult
        Contributions over time [SI]; ``.shares()``, ``.dominant()``, ``.table()``,
        ``.to_pandas()``, ``.export(path)``, ``.plot()`` (stacked, display units).

    Warns
    -----
    InfeasibleLawWarning
        If the turntable cannot carry the design's law (the analysis assumes it does).

    Examples
    --------
    >>> import insdesign
    >>> b = insdesign.budget(None, ["mission.profile=stationary", "mission.segments=[]",
    ...                             "mission.duration=1 h"])
    >>> shares = b.shares("horizontal", "source")          # of the final variance
    >>> bool(abs(sum(shares.values()) - 1.0) < 1e-9)
    True
    >>> b.dominant("source")[0] in shares
    True
    """
    from insdesign.analyses.budget import error_budget
    d = as_design(design, overrides)
    check_law(d, strict)
    return error_budget(d, quiet=quiet, **options)


def monte_carlo(design: Design | str | os.PathLike | None = None,
                overrides: Sequence[str] = (), *, runs: int | None = None,
                strict: bool = False, quiet: bool = True, **options: Any):
    """Monte Carlo of the nonlinear SINS (1)-(4) over independent seeded draws of the
    sensor errors and the initial alignment, in parallel worker processes.

    Run ``i`` is seeded from ``(analysis.seed, i)``, so the ensemble is the same on any
    number of workers, locally or on a dask cluster.

    Parameters
    ----------
    design : Design, str, path-like or None
        A design, a design file, or None for the built-in default (the paper's case).
    overrides : sequence of str
        ``KEY=VALUE`` strings applied on top (or one string, or a mapping; see
        :func:`as_design`).
    runs : int, optional
        Default ``analysis.monte_carlo_runs``.
    strict : bool
        A rotation law the turntable cannot carry is an error, not a warning.
    quiet : bool
        No progress on the terminal.
    **options
        ``seed``, ``workers``, ``scheduler``, ``executor``, ``law``, ``covariance``,
        ``rate``, ``output_step`` of :func:`insdesign.analyses.montecarlo.nonlinear_monte_carlo`.

    Returns
    -------
    insdesign.analyses.montecarlo.NonlinearMonteCarloResult
        The runs' horizontal errors [m]; ``.statistics()`` (CEP50/CEP95 of the final and
        maximum error with order-statistic confidence intervals, against the
        covariance), ``.to_pandas()``, ``.export(path)``, ``.plot()``.

    Warns
    -----
    InfeasibleLawWarning
        If the turntable cannot carry the design's law (the runs assume it does).

    Examples
    --------
    >>> import insdesign
    >>> mc = insdesign.monte_carlo(None, ["mission.profile=stationary",
    ...                                   "mission.segments=[]", "mission.duration=10 min",
    ...                                   "imu.rate=20 Hz"], runs=8, workers=1)
    >>> mc.runs, mc.east.shape[0]
    (8, 8)
    >>> st = mc.statistics()
    >>> bool(st["final"]["cep50"]["low"] <= st["final"]["cep50"]["value"])
    True
    """
    from insdesign.analyses.montecarlo import nonlinear_monte_carlo
    d = as_design(design, overrides)
    check_law(d, strict)
    return nonlinear_monte_carlo(d, runs, quiet=quiet, **options)


def optimize(design: Design | str | os.PathLike | None = None,
             overrides: Sequence[str] = (), *, family: str | None = None, **options: Any):
    """The rotation law of a family that minimises the navigation error within the
    turntable's torque, rate, power and angle limits (CasADi + IPOPT).

    Parameters
    ----------
    design : Design, str, path-like or None
        A design, a design file, or None for the built-in default (the paper's case).
        Its own law does not matter: the optimiser looks for one that fits.
    overrides : sequence of str
        ``KEY=VALUE`` strings applied on top (or one string, or a mapping; see
        :func:`as_design`).
    family : str, optional
        The law family (:data:`insdesign.optimization.FAMILIES`), or ``"freeform"`` (the
        error-optimal free-form law, :func:`insdesign.optimization.freeform.
        freeform_optimum`, whose ``options`` are its own); default the design's own (a
        law no family optimises is refused).
    **options
        ``objective``, ``bounds``, ``certify``, ``scheme``, ``isolated`` and turntable
        changes (``max_torque=0.2``) of :func:`insdesign.optimization.optimize_rotation`.

    Returns
    -------
    insdesign.optimization.RotationOptimum
        An :class:`scipy.optimize.OptimizeResult`: ``x`` (SI), ``objective`` [m], integer
        ``status``, ``success``, ``message``, active constraints and their sensitivities;
        ``.to_pandas()``, ``.export(path)``, ``.plot()``.

    Raises
    ------
    InfeasibleDesignError
        If no law of the family meets the turntable's limits.

    Examples
    --------
    >>> import insdesign
    >>> opt = insdesign.optimize(None, ["mission.profile=stationary", "mission.segments=[]",
    ...                                 "mission.duration=30 min"])
    >>> bool(opt.success), opt.family
    (True, 'sinusoidal')
    >>> sorted(opt.x)
    ['amplitude', 'period']
    """
    d = as_design(design, overrides)
    if family == "freeform":        # the error-optimal free-form law, its own NLP
        from insdesign.optimization.freeform import freeform_optimum
        return freeform_optimum(d, **options)
    from insdesign.optimization import optimize_rotation
    return optimize_rotation(d, family, **options)


def report(design: Design | str | os.PathLike | None = None,
           overrides: Sequence[str] = (), *, path: str | os.PathLike | None = None,
           quiet: bool = True):
    """Write the PDF design-review report of the design, and the JSON of its numbers.

    Parameters
    ----------
    design : Design, str, path-like or None
        A design, a design file, or None for the built-in default (the paper's case).
    overrides : sequence of str
        ``KEY=VALUE`` strings applied on top (or one string, or a mapping; see
        :func:`as_design`).
    path : path-like, optional
        The PDF; default ``reports/<design name>.pdf``. The JSON goes beside it.
    quiet : bool
        No progress on the terminal.

    Returns
    -------
    insdesign.reporting.ReportResult
        The paths written, the page count, a verdict per requirement, and the JSON
        content (``data``). A rotation law the turntable cannot carry is stated in the
        report (``data["law_feasible"]``).

    Raises
    ------
    DesignError
        An invalid design, or a path that cannot be written (checked first: nothing is
        written then).

    Examples
    --------
    >>> import insdesign, pathlib, tempfile
    >>> folder = tempfile.TemporaryDirectory()
    >>> out = pathlib.Path(folder.name) / "short.pdf"
    >>> res = insdesign.report(None, ["mission.profile=stationary", "mission.segments=[]",
    ...                               "mission.duration=20 min", "imu.rate=20 Hz",
    ...                               "analysis.monte_carlo_runs=4"], path=out)
    >>> res.pdf == out and res.json.exists() and res.pages > 5
    True
    >>> folder.cleanup()
    """
    from insdesign.reporting import write_report
    return write_report(as_design(design, overrides), path, quiet=quiet,
                        command=_command("report", design, overrides, path))


def _command(name: str, design: Any, overrides: Sequence[str], path: Any) -> str:
    """The call, for the report's reproducibility page."""
    src = design.source if isinstance(design, Design) else design
    args = [repr(str(src)) if src is not None else "None"]
    if overrides:
        args.append(repr(list(overrides)))
    if path is not None:
        args.append(f"path={str(path)!r}")
    return f"insdesign.{name}({', '.join(args)})"

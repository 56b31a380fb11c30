"""The report's parallel work: the analyses that do not need the optimiser run on the
design's executor (:mod:`insdesign.runtime.executor`) while the main process builds and
solves the optimisation (the long pole).

:func:`start` submits the design's covariance, nonlinear simulation and Monte Carlo runs,
its budget and alignment, then the covariance of every comparison law
(:data:`BACKGROUND`, :func:`insdesign.reporting.providers.comparison.law_overrides`); each
lands in ``ctx.background`` as a :class:`~insdesign.runtime.executor.Job`, which
:meth:`ReportContext.get <insdesign.reporting.context.ReportContext.get>` waits for, or
takes back (:meth:`~insdesign.runtime.executor.Job.claim`) and computes itself when no
worker has started it yet. :func:`stop` must follow, also when :func:`start` raises (e.g.
``KeyboardInterrupt``). Where the work runs never changes its result.

* **Locally** (the default): a :class:`~insdesign.runtime.executor.LocalExecutor` of
  ``analysis.workers - 1`` processes (default one per core, less the main process: one
  worker on two cores) whose workers are forked with the report's context
  (``inherit=ctx``: the law and the effort computed once, before the fork), so that a
  worker runs the very providers the main process would.
* **On a dask cluster** (``analysis.scheduler``, ``--scheduler``): each analysis is a
  self-contained job of the design, the law and the report's effort
  (:mod:`insdesign.reporting.effort`), sent by value.
* **Serially** with one worker (``--workers 1``, ``analysis.workers = 1``: the executor's
  serial mode) or without ``fork``: nothing starts, and each analysis runs in the main
  process when a section asks for it.

Ctrl-C: the local workers are forked with SIGINT and SIGTERM blocked in the forking thread
(:class:`insdesign.runtime.processes.signals_blocked`), so that a Ctrl-C in that instant
cannot reach one before :func:`insdesign.core.interrupt.worker_init` has made it ignore
SIGINT; in the main process the signal is delivered once unblocked, and :func:`stop`
terminates the workers that still have work.
"""

from __future__ import annotations

import os
import time

from insdesign.reporting.context import ReportContext, Timed
from insdesign.reporting.effort import ReportEffort
from insdesign.reporting.providers.comparison import law_overrides, variant_covariance
from insdesign.reporting.providers.navigation import (
    covariance_view,
    montecarlo_view,
    simulation_view,
)
from insdesign.runtime.executor import LocalExecutor, executor_for
from insdesign.runtime.processes import can_fork, inherited

__all__ = ["BACKGROUND", "FOREGROUND_FIRST", "start", "stop"]

#: Analyses that run in the worker process (they do not need the optimiser). The
#: nonlinear Monte Carlo, the longest, comes last and runs its own pool of processes
#: forked from the worker (single-threaded, so that they fork safely); the comparison's
#: jobs queued after it are taken back by the main process when it gets to them first.
BACKGROUND = ("covariance", "simulation", "montecarlo", "budget", "alignment",
              "nonlinear_montecarlo")


#: Analyses the main process runs first while the worker is busy (the optimiser).
FOREGROUND_FIRST = ("motion", "rotation_problem", "optimum", "pareto", "modal",
                    "residual_sweep")


def _run_provider(name: str) -> Timed:
    """Run analysis ``name`` in a worker, on the context it inherited; its result with the
    wall time it took there."""
    ctx = inherited()
    value = ctx.get(name)
    return Timed(value, ctx.timings.get(name, float("nan")))


def _timed(fn, *args) -> Timed:
    """``fn(*args)`` with its wall time, for a job on the executor's cluster."""
    t0 = time.perf_counter()
    value = fn(*args)
    return Timed(value, time.perf_counter() - t0)


def start(ctx: ReportContext) -> None:
    """Start the analyses that do not need the optimiser on the design's executor (see the
    module docstring); their jobs go to ``ctx.background``, the executor to
    ``ctx.executor``."""
    try:
        ctx.get("law")           # computed once, before the fork
        eff = ctx.get("effort")
    except Exception:  # noqa: BLE001 - the sections will say why
        return
    if ctx.design.values.get("analysis.scheduler"):
        _start_on_cluster(ctx, eff)
        return
    workers = ctx.design.values.get("analysis.workers") or (os.cpu_count() or 1)
    if workers < 2 or not can_fork():
        return
    ex = LocalExecutor(workers - 1, inherit=ctx)    # the workers fork at the first submit
    try:
        ex.start()
    except OSError:   # no shared memory or semaphores here (no /dev/shm): compute serially
        return
    ctx.executor = ex
    jobs = [(name, _run_provider, (name,)) for name in BACKGROUND]
    jobs += [(f"comparison:{name}", variant_covariance, (ctx.design, ov, name == "optimum"))
             for name, ov in law_overrides(ctx.design).items()]
    for key, fn, args in jobs:
        ctx.background[key] = ex.submit(fn, *args)


def _start_on_cluster(ctx: ReportContext, eff: ReportEffort) -> None:
    """The independent analyses as jobs on the design's dask cluster."""
    ex = executor_for(ctx.design)
    ctx.executor = ex
    d, lw = ctx.design, ctx.get("law")
    jobs = [("covariance", covariance_view, (d, lw, eff)),
            ("simulation", simulation_view, (d, lw, eff)),
            ("montecarlo", montecarlo_view, (d, lw, eff))]
    jobs += [(f"comparison:{name}", variant_covariance, (d, ov, name == "optimum"))
             for name, ov in law_overrides(d).items()]
    for key, fn, args in jobs:
        # the comparison reads a bare value; the analyses come with their wall time
        job = ex.submit(fn, *args) if key.startswith("comparison:") else \
            ex.submit(_timed, fn, *args)
        ctx.background[key] = job


def stop(ctx: ReportContext) -> None:
    """Stop the worker processes (or the cluster's jobs) and wait until they and the
    pool's thread are gone.

    Results that are still pending or running are no longer wanted (the report is
    written, or it stopped): the jobs not started are taken back, and workers that still
    have work are terminated (:meth:`insdesign.runtime.executor.LocalExecutor.close`).
    """
    ex, ctx.executor = ctx.executor, None
    jobs, ctx.background = list(ctx.background.values()), {}
    if ex is None:
        return
    ex.cancel([job for job in jobs if not job.done()])
    ex.close()

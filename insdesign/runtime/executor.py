"""One executor interface for independent work: Monte Carlo runs, sweeps, Pareto points.

Work that splits into independent items goes through an :class:`Executor` from
:func:`get_executor`:

========================  ============================================================
:class:`SerialExecutor`   in this process (``workers=1``)
:class:`LocalExecutor`    a local process pool (``workers=N``, the default: one per core)
:class:`DaskExecutor`     a ``dask.distributed`` cluster (``scheduler="tcp://host:8786"``;
                          needs the optional extra ``pip install "insdesign[dask]"``)
========================  ============================================================

All three run ``fn(item)`` for each item and return the results **in item order**, with
progress on a terminal (silent when ``quiet``). A result never depends on where it ran:
each item must carry everything it needs, and a random draw takes its seed from
:func:`run_seed` ``(design seed, run index)``, never from worker state, so a Monte Carlo
run gives the same numbers bit for bit serially, on the local pool and on a cluster.

``fn`` and the items must be picklable (a module-level function and plain data) for the
process pool and for dask.

Work that overlaps with the caller's own
----------------------------------------
:meth:`Executor.submit` starts one call and returns its :class:`Job` at once, for work the
caller does not wait for yet (the report's analyses run on the workers while its main
process runs the optimiser). Two things serve such work on the local pool:

* **Jobs taken back.** :meth:`Job.claim` takes back a job that no worker has started: the
  worker will skip it (its result is None), and the caller computes it itself, rather
  than wait behind the workers' queue. A claim is a flag in memory shared with the
  workers, never a future cancelled by the caller (on Python 3.11 a pool whose worker is
  terminated with one pending dies of an ``InvalidStateError``).
* **State the workers inherit.** ``LocalExecutor(inherit=obj)`` forks its workers (POSIX
  ``fork``), and each finds ``obj`` as :func:`insdesign.runtime.processes.inherited`
  without pickling it: a large read-only value, or one that cannot be pickled (the report's
  context, with its providers), computed once before the fork.

Serial work is ``workers=1`` (:class:`SerialExecutor`; ``--workers 1`` or
``analysis.workers = 1`` on the command line): every call runs in this process.

Pointing it at a real cluster
-----------------------------
On one machine start a scheduler, ``dask scheduler`` (it prints its address, e.g.
``tcp://10.0.0.5:8786``); on each machine that should work, with insdesign installed in the
same version, start ``dask worker tcp://10.0.0.5:8786 --nthreads 1 --nworkers N``; then
``insdesign report design.toml --scheduler tcp://10.0.0.5:8786`` (or
``analysis.scheduler`` in the design file) sends the work there. ``--workers N`` (or
``analysis.workers``) sets the size of the local pool instead. :func:`executor_for` reads
these keys; the analyses that take ``executor=``
(:func:`insdesign.analyses.montecarlo.monte_carlo`,
:func:`insdesign.analyses.sweeps.amplitude_sweep`,
:func:`insdesign.analyses.sweeps.period_sweep`,
:func:`insdesign.optimization.pareto_curve`) default to it.

Examples
--------
>>> from insdesign.runtime.executor import get_executor, run_seed
>>> with get_executor(workers=1) as ex:
...     ex.map(abs, [-1, 2, -3])
[1, 2, 3]
>>> run_seed(20261213, 0) == run_seed(20261213, 0) != run_seed(20261213, 1)
True
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, Callable, Iterable

import numpy as np

from insdesign.core.errors import ArgumentError, ClusterError
from insdesign.core.files import Progress
from insdesign.runtime import processes

__all__ = ["Executor", "SerialExecutor", "LocalExecutor", "DaskExecutor", "Job",
           "get_executor", "executor_for", "run_seed", "split"]


def run_seed(seed: int, index: int) -> int:
    """The seed of run ``index`` of a study whose seed is ``seed``.

    A pure function of the two integers (numpy's :class:`~numpy.random.SeedSequence` of
    ``[seed, index]``), so that a run's random draws depend on nothing else: not on the
    worker, the number of workers or the order of completion.

    Parameters
    ----------
    seed : int
        The design seed (``analysis.seed``), >= 0.
    index : int
        The run index, >= 0.

    Returns
    -------
    int
        A seed in ``[0, 2**63)``.
    """
    if isinstance(seed, bool) or isinstance(index, bool) or int(seed) != seed \
            or int(index) != index or seed < 0 or index < 0:
        raise ArgumentError(f"seed and index must be whole numbers >= 0, got seed={seed!r}, "
                            f"index={index!r}")
    state = np.random.SeedSequence([int(seed), int(index)]).generate_state(2, np.uint32)
    return int((int(state[0]) << 31) ^ int(state[1])) & (2 ** 63 - 1)


class Job:
    """A call started by :meth:`Executor.submit`, with its result on its way.

    Attributes
    ----------
    future : Future
        The underlying future (``concurrent.futures`` or ``distributed``).
    """

    def __init__(self, future: Any, claim: Callable[[], bool] | None = None):
        self.future = future
        self._claim = claim
        self.claimed = False

    def claim(self) -> bool:
        """Take the job back if no worker has started it.

        Returns
        -------
        bool
            True: the workers will skip it (its :meth:`result` is None) and the caller
            computes it itself. False: it runs or has run (wait for :meth:`result`); always
            so on the serial executor (the call ran at once) and on a cluster. A job
            claimed in the instant a worker takes it may run there too; its result is
            then not wanted.
        """
        if self._claim is None or self.claimed:
            return self.claimed
        self.claimed = bool(self._claim())
        return self.claimed

    def result(self, timeout: float | None = None) -> Any:
        """The call's value (None for a job taken back); re-raises its exception."""
        return self.future.result(timeout)

    def done(self) -> bool:
        """Whether the call has finished (or was cancelled)."""
        return bool(self.future.done())

    def running(self) -> bool:
        """Whether a worker has it (or it is queued to the worker's process)."""
        running = getattr(self.future, "running", None)
        return bool(running()) if running is not None else False


class Executor:
    """Runs independent items; see the module docstring.

    Attributes
    ----------
    kind : str
        ``"serial"``, ``"processes"`` or ``"dask"``.
    workers : int
        How many items can run at once.
    """

    kind = "base"
    workers = 1

    def map(self, fn: Callable[[Any], Any], items: Iterable[Any], *, label: str = "work",
            quiet: bool = True) -> list:
        """``[fn(item) for item in items]``, in item order.

        Parameters
        ----------
        fn : callable
            A picklable function of one item.
        items : iterable
            The items (picklable).
        label : str
            What the progress line says.
        quiet : bool
            No progress output.

        Raises
        ------
        Exception
            The first exception an item raised (the others are cancelled).
        """
        raise NotImplementedError

    def submit(self, fn: Callable, *args: Any) -> Job:
        """Start ``fn(*args)`` and return its :class:`Job` at once, for work that overlaps
        with the caller's own (the report's analyses).

        Parameters
        ----------
        fn : callable
            A picklable function (on a pool or a cluster).
        *args
            Its arguments (picklable).

        Returns
        -------
        Job
        """
        raise NotImplementedError

    def cancel(self, jobs: Iterable[Job]) -> None:
        """Take back the jobs of :meth:`submit` that have not started (:meth:`Job.claim`)."""
        for job in jobs:
            job.claim()

    def describe(self) -> dict:
        """``{"kind": ..., "workers": ...}`` for results and reports."""
        return {"kind": self.kind, "workers": int(self.workers)}

    def close(self) -> None:
        """Release the workers (a no-op for the serial executor)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class SerialExecutor(Executor):
    """Runs every item in this process, one after another."""

    kind = "serial"

    def map(self, fn, items, *, label="work", quiet=True):
        items = list(items)
        out = []
        with Progress(len(items), label, quiet) as prog:
            for item in items:
                out.append(fn(item))
                prog.update()
        return out

    def submit(self, fn, *args):
        f: Future = Future()
        try:
            f.set_result(fn(*args))
        except Exception as exc:  # noqa: BLE001 - the future carries it
            f.set_exception(exc)
        return Job(f)


class LocalExecutor(Executor):
    """A pool of worker processes on this machine.

    Parameters
    ----------
    workers : int, optional
        Pool size; default one per core (``os.cpu_count()``). The pool starts at the first
        :meth:`map` with at most as many processes as there are items.
    inherit : object, optional
        State the workers inherit (:func:`insdesign.runtime.processes.inherited` in a
        worker): they are forked, and see it as it was at the first :meth:`submit` (or
        :meth:`map`), without pickling. Needs ``fork``
        (:func:`insdesign.runtime.processes.can_fork`).

    Notes
    -----
    :meth:`submit` starts a pool of ``workers`` processes that stays up until
    :meth:`close`; its jobs can be taken back (:meth:`Job.claim`, :meth:`cancel`). How
    the workers start and stop: :mod:`insdesign.runtime.processes`.
    """

    kind = "processes"

    def __init__(self, workers: int | None = None, *, inherit: Any = None):
        n = (os.cpu_count() or 1) if workers is None else workers
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ArgumentError(f"workers must be a whole number >= 1, got {workers!r}")
        if inherit is not None and not processes.can_fork():
            raise ArgumentError("workers that inherit state need the 'fork' start method, "
                                "which this platform does not have")
        self.workers = int(n)
        self.inherit = inherit
        self._pool: ProcessPoolExecutor | None = None
        self._claimed = None           # the claim flags of the pool of submit()
        self._jobs: list[Job] = []

    def map(self, fn, items, *, label="work", quiet=True):
        items = list(items)
        if not items:
            return []
        n = min(self.workers, len(items))
        out: list = [None] * len(items)
        pool = processes.new_pool(n, self.inherit)
        try:
            with Progress(len(items), label, quiet) as prog:
                with processes.signals_blocked():   # the workers start at the submits
                    futures = {pool.submit(fn, item): i for i, item in enumerate(items)}
                pending = set(futures)
                while pending:
                    # each completed item moves the bar; the first error stops the rest
                    done, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for f in sorted(done, key=futures.get):
                        out[futures[f]] = f.result()   # re-raises an item's exception
                        prog.update()
        except BaseException:        # an item's error, or Ctrl-C: stop at once
            processes.stop(pool)
            raise
        pool.shutdown(wait=True)
        return out

    def start(self) -> "LocalExecutor":
        """Create the pool of :meth:`submit` now (else its first call does); its workers
        start at the first :meth:`submit`.

        Raises
        ------
        OSError
            Where processes cannot share memory or semaphores (e.g. no ``/dev/shm``).
        """
        if self._pool is None:
            self._claimed = processes.claim_flags(self.inherit)   # zeros: none taken back
            self._pool = processes.new_pool(self.workers, self.inherit, self._claimed)
            self._jobs = []
        return self

    def submit(self, fn, *args):
        self.start()
        index = len(self._jobs)
        with processes.signals_blocked():   # the workers start at the first submit
            future = self._pool.submit(processes.run_unless_claimed, index, fn, *args)
        job = Job(future, lambda: self._claim(future, index))
        self._jobs.append(job)
        return job

    def _claim(self, future, index: int) -> bool:
        if index >= processes.CLAIMABLE or future.running() or future.done():
            return False
        self._claimed[index] = 1
        return True

    def close(self) -> None:
        """Release the workers: at once when a job is still wanted and unfinished (its
        workers are terminated: :func:`insdesign.runtime.processes.stop`), else after they
        have skipped the jobs taken back. The pool and its manager thread are gone when
        this returns (a manager thread that outlived it could write to its closed wake-up
        pipe at interpreter exit, before CPython 3.12.8: gh-125451)."""
        pool, self._pool = self._pool, None
        jobs, self._jobs = self._jobs, []
        if pool is None:
            return
        if all(job.done() or job.claimed for job in jobs):
            pool.shutdown(wait=True)
        else:
            processes.stop(pool)


class DaskExecutor(Executor):
    """Items run on a ``dask.distributed`` cluster.

    The address is checked and the scheduler probed first
    (:func:`insdesign.runtime.cluster.probe`), so that every fault is a
    :class:`~insdesign.core.errors.ClusterError` within ``timeout`` seconds: a malformed
    address, nothing there, a silent peer, a peer that is not dask, a scheduler without
    a worker (waited for ``timeout`` s), and during :meth:`map` the scheduler lost. A
    lost worker is not an error: dask runs its items again on the others, and the
    result is the same (:func:`run_seed`).

    Parameters
    ----------
    scheduler : str or distributed.Client
        The scheduler's address (``"tcp://host:8786"``), or a connected client (for
        example of a ``LocalCluster``), which stays open after :meth:`close`.
    timeout : float
        Seconds to wait for the scheduler to answer, and again for a first worker [s].
    """

    kind = "dask"

    def __init__(self, scheduler: Any, timeout: float = 10.0):
        from insdesign.core.optional import require
        distributed = require("distributed", "running work on a dask.distributed cluster")
        from insdesign.runtime.cluster import probe, scheduler_address
        if isinstance(scheduler, distributed.Client):
            self.client, self._own = scheduler, False
        else:
            if not isinstance(scheduler, str):
                raise ArgumentError(f"scheduler must be an address such as "
                                    f"'tcp://host:8786', got {scheduler!r}")
            address = scheduler_address(scheduler)
            probe(address, timeout)
            try:
                self.client = distributed.Client(address, timeout=f"{timeout:g}s")
            except (OSError, TimeoutError) as exc:
                raise ClusterError(f"cannot reach the dask scheduler at {address!r}: "
                                   f"{exc}") from None
            self._own = True
        self._distributed = distributed
        self.address = self.client.scheduler.address
        self.timeout = float(timeout)
        info = self.client.scheduler_info()
        if not info["workers"]:
            try:
                self.client.wait_for_workers(1, timeout=timeout)
            except (TimeoutError, OSError):
                self.close()
                raise ClusterError(
                    f"the dask scheduler at {self.address!r} has no workers (waited "
                    f"{timeout:g} s); start some with 'dask worker {self.address}'"
                    ) from None
            info = self.client.scheduler_info()
        self.workers = max(1, sum(w.get("nthreads", 1) for w in info["workers"].values()))

    def _lost(self, label: str, done: int, total: int) -> ClusterError:
        return ClusterError(f"the dask scheduler at {self.address!r} was lost during the "
                            f"{label} after {done} of {total} items (the cluster stopped "
                            f"or the network failed); nothing was written")

    def map(self, fn, items, *, label="work", quiet=True):
        items = list(items)
        if not items:
            return []
        out: list = [None] * len(items)
        futures = [self.client.submit(fn, item, pure=False) for item in items]
        index = {f.key: i for i, f in enumerate(futures)}
        done = 0
        try:
            with Progress(len(items), label, quiet) as prog:
                for f in self._distributed.as_completed(futures):
                    if f.status != "finished" and f.status != "error":
                        raise self._lost(label, done, len(items))
                    out[index[f.key]] = f.result()   # an item's own error, as it is
                    done += 1
                    prog.update()
        except BaseException as exc:
            self._cancel_soon(futures)
            lost = isinstance(exc, Exception) and not isinstance(exc, ClusterError) and (
                self.client.status != "running" or type(exc).__name__ in (
                    "CancelledError", "FutureCancelledError", "CommClosedError"))
            if lost:      # the cluster's fault, not an item's own error
                raise self._lost(label, done, len(items)) from None
            raise
        return out

    def _cancel_soon(self, futures) -> None:
        """Cancel ``futures`` on the cluster, waiting 1 s at most (a lost scheduler does
        not answer)."""
        t = threading.Thread(target=lambda: self.client.cancel(futures), daemon=True)
        t.start()
        t.join(1.0)

    def submit(self, fn, *args):
        return Job(self.client.submit(fn, *args, pure=False))

    def cancel(self, jobs):
        futures = [job.future for job in jobs]
        if futures:
            self._cancel_soon(futures)

    def describe(self) -> dict:
        return {"kind": self.kind, "workers": int(self.workers),
                "scheduler": str(self.address)}

    def close(self) -> None:
        if self._own:
            t = threading.Thread(target=lambda: self.client.close(timeout=2), daemon=True)
            t.start()
            t.join(3.0)


def executor_for(design=None, workers: int | None = None, scheduler: Any = None
                 ) -> Executor:
    """The executor on which an analysis of ``design`` runs its independent work.

    ``scheduler`` (else the design's ``analysis.scheduler``) sends the work to that
    ``dask.distributed`` cluster; otherwise a local pool of ``workers`` processes (else
    ``analysis.workers``, else one per core; 1 runs serially). The CLI's ``--workers``
    and ``--scheduler`` set the two design keys. They change where the work runs, never
    its result (:func:`run_seed`), so they are not part of the design's digest.

    Parameters
    ----------
    design : Design, optional
    workers : int, optional
    scheduler : str or distributed.Client, optional

    Returns
    -------
    Executor
    """
    if scheduler is None and workers is None and design is not None:
        scheduler = design.values.get("analysis.scheduler")
        workers = design.values.get("analysis.workers")
    return get_executor(workers=workers, scheduler=scheduler)


def split(n: int, parts: int) -> list[range]:
    """``range(n)`` cut into at most ``parts`` consecutive, nearly equal ranges (none
    empty): the batches of ``n`` runs for ``parts`` workers."""
    parts = max(1, min(int(parts), int(n)))
    edges = np.linspace(0, int(n), parts + 1).round().astype(int)
    return [range(a, b) for a, b in zip(edges[:-1], edges[1:]) if b > a]


def get_executor(workers: int | None = None, scheduler: Any = None) -> Executor:
    """The executor for ``workers`` processes, or for a dask cluster.

    Parameters
    ----------
    workers : int, optional
        1 runs serially in this process; N > 1 a local pool of N processes; None one
        process per core (serial on a one-core machine). Ignored with ``scheduler``.
    scheduler : str or distributed.Client, optional
        A dask scheduler address or client: the work goes to that cluster.

    Returns
    -------
    Executor
    """
    if scheduler is not None and scheduler != "":
        return DaskExecutor(scheduler)
    if workers is None:
        workers = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) \
            or workers < 1:
        raise ArgumentError(f"workers must be a whole number >= 1, got {workers!r}")
    return SerialExecutor() if workers == 1 else LocalExecutor(int(workers))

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

import multiprocessing as mp
import os
import signal
import threading
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any, Callable, Iterable

import numpy as np

from insdesign.core.errors import ArgumentError, ClusterError
from insdesign.core.files import Progress
from insdesign.core.interrupt import worker_init

__all__ = ["Executor", "SerialExecutor", "LocalExecutor", "DaskExecutor", "get_executor",
           "executor_for", "run_seed", "split"]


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

    def submit(self, fn: Callable, *args: Any):
        """Start ``fn(*args)`` and return its future at once (``result()``, ``done()``),
        for work that overlaps with the caller's own (the report's analyses)."""
        raise NotImplementedError

    def cancel(self, futures: Iterable[Any]) -> None:
        """Cancel futures of :meth:`submit` that have not started."""
        for f in futures:
            f.cancel()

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
        from concurrent.futures import Future
        f: Future = Future()
        try:
            f.set_result(fn(*args))
        except Exception as exc:  # noqa: BLE001 - the future carries it
            f.set_exception(exc)
        return f


_SIGNALS = {signal.SIGINT, signal.SIGTERM}


class _sigint_blocked:
    """Block SIGINT and SIGTERM in this thread while workers are started (they inherit
    the mask, and unblock both in :func:`insdesign.core.interrupt.worker_init` once SIGINT is
    ignored and SIGTERM is at its default): no signal reaches a worker in between."""

    def __enter__(self):
        self._ok = hasattr(signal, "pthread_sigmask") and \
            threading.current_thread() is threading.main_thread()
        if self._ok:
            self._old = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)

    def __exit__(self, *exc):
        if self._ok:
            signal.pthread_sigmask(signal.SIG_SETMASK, self._old)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: cancel what has not started, end the running workers (SIGTERM,
    then SIGKILL for one still alive after 0.5 s) and reap them."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(0.5)
        if p.is_alive():
            p.kill()
            p.join(1.0)
    pool.shutdown(wait=True)


def _context():
    """``fork`` where it is safe (POSIX, no other thread alive), else ``spawn``."""
    if "fork" in mp.get_all_start_methods() and threading.active_count() == 1:
        return mp.get_context("fork")
    return mp.get_context("spawn")


class LocalExecutor(Executor):
    """A pool of worker processes on this machine.

    Parameters
    ----------
    workers : int, optional
        Pool size; default one per core (``os.cpu_count()``). The pool starts at the first
        :meth:`map` with at most as many processes as there are items.
    """

    kind = "processes"

    def __init__(self, workers: int | None = None):
        n = (os.cpu_count() or 1) if workers is None else workers
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ArgumentError(f"workers must be a whole number >= 1, got {workers!r}")
        self.workers = int(n)

    def map(self, fn, items, *, label="work", quiet=True):
        items = list(items)
        if not items:
            return []
        n = min(self.workers, len(items))
        out: list = [None] * len(items)
        pool = ProcessPoolExecutor(max_workers=n, mp_context=_context(),
                                   initializer=worker_init)
        try:
            with Progress(len(items), label, quiet) as prog:
                with _sigint_blocked():   # the workers start at the submits
                    futures = {pool.submit(fn, item): i for i, item in enumerate(items)}
                pending = set(futures)
                while pending:
                    # each completed item moves the bar; the first error stops the rest
                    done, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for f in sorted(done, key=futures.get):
                        out[futures[f]] = f.result()   # re-raises an item's exception
                        prog.update()
        except BaseException:        # an item's error, or Ctrl-C: stop at once
            _stop(pool)
            raise
        pool.shutdown(wait=True)
        return out

    def submit(self, fn, *args):
        if getattr(self, "_pool", None) is None:
            self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=_context(),
                                             initializer=worker_init)
        with _sigint_blocked():
            return self._pool.submit(fn, *args)

    def close(self) -> None:
        pool, self._pool = getattr(self, "_pool", None), None
        if pool is not None:
            _stop(pool)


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
        return self.client.submit(fn, *args, pure=False)

    def cancel(self, futures):
        futures = list(futures)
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

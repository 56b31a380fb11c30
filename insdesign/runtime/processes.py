"""The worker processes of a local pool (:class:`insdesign.runtime.executor.LocalExecutor`):
how they start, what they inherit, how a job is taken back from them, how they stop.

* **Start.** ``fork`` where it is safe (POSIX, no other thread alive), else ``spawn``;
  always ``fork`` for workers that inherit state. Each worker starts with the signal policy
  of :func:`insdesign.core.interrupt.worker_init` (SIGINT ignored, SIGTERM at its default,
  killed with its parent), and the parent starts workers with SIGINT and SIGTERM blocked
  (:class:`signals_blocked`), so that no Ctrl-C reaches a worker before it ignores it.
* **Inherited state.** A pool's ``inherit`` object reaches its forked workers as
  :func:`inherited` by the fork itself (copy-on-write memory, never pickled): a large
  read-only value, or one that cannot be pickled, computed once in the parent.
* **Jobs taken back.** Each job of :meth:`~insdesign.runtime.executor.LocalExecutor.submit`
  has a flag (:data:`CLAIMABLE` of them, one byte each) in memory shared with the
  workers; a worker skips a job whose flag the parent has set (:func:`run_unless_claimed`).
  The parent never cancels a queued future itself: on Python 3.11 a pool whose worker is
  terminated with a future cancelled that way dies of an ``InvalidStateError`` in its
  manager thread.
* **Stop.** :func:`stop` ends a pool at once (an item's error, Ctrl-C, work no longer
  wanted): its workers are terminated (SIGTERM, then SIGKILL), the pool fails what had not
  finished, and its manager thread is joined before :func:`stop` returns.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
import threading
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Callable

from insdesign.core.interrupt import worker_init

__all__ = ["CLAIMABLE", "can_fork", "inherited", "new_pool", "claim_flags",
           "run_unless_claimed", "signals_blocked", "stop"]

#: Jobs of one pool that can be taken back: one flag (byte) each in memory shared with the
#: workers; the later ones always run.
CLAIMABLE = 4096

_SIGNALS = {signal.SIGINT, signal.SIGTERM}

#: In a worker process: what it inherited, and its pool's claim flags.
_worker: dict[str, Any] = {"inherited": None, "claimed": None}


def can_fork() -> bool:
    """Whether worker processes can be forked here (POSIX): the condition of a pool whose
    workers inherit state."""
    return "fork" in mp.get_all_start_methods()


def _context():
    """``fork`` where it is safe (POSIX, no other thread alive), else ``spawn``."""
    if can_fork() and threading.active_count() == 1:
        return mp.get_context("fork")
    return mp.get_context("spawn")


def _start_context(inherit: Any):
    """The start method of a pool: ``fork`` always when its workers inherit state."""
    return mp.get_context("fork") if inherit is not None else _context()


def new_pool(workers: int, inherit: Any = None, claimed: Any = None) -> ProcessPoolExecutor:
    """A process pool of ``workers`` workers that start with :func:`_start_worker`.

    Parameters
    ----------
    workers : int
        Pool size.
    inherit : object, optional
        What the workers find as :func:`inherited` (they are forked).
    claimed : ctypes array, optional
        The claim flags of :func:`claim_flags`, for :func:`run_unless_claimed`.

    Returns
    -------
    ProcessPoolExecutor
    """
    return ProcessPoolExecutor(max_workers=workers, mp_context=_start_context(inherit),
                               initializer=_start_worker, initargs=(inherit, claimed))


def claim_flags(inherit: Any = None):
    """:data:`CLAIMABLE` zero bytes in memory shared with the workers of a pool made with
    the same ``inherit`` (for :func:`new_pool`).

    Raises
    ------
    OSError
        Where processes cannot share memory (e.g. no ``/dev/shm``).
    """
    return _start_context(inherit).RawArray("b", CLAIMABLE)


def _start_worker(inherit: Any, claimed: Any) -> None:  # pragma: no cover - in the workers
    """Initializer of a pool's workers: the signal policy
    (:func:`insdesign.core.interrupt.worker_init`), then the pool's state (passed by fork
    with ``inherit``, never pickled then)."""
    worker_init()
    _worker["inherited"], _worker["claimed"] = inherit, claimed


def inherited() -> Any:
    """In a worker of ``LocalExecutor(inherit=obj)``: ``obj``, as it was when the workers
    were forked (its copy in this process). None elsewhere."""
    return _worker["inherited"]


def run_unless_claimed(index: int, fn: Callable, *args: Any) -> Any:
    """``fn(*args)`` in a worker, unless the parent took job ``index`` back (then None)."""
    claimed = _worker["claimed"]
    if 0 <= index < CLAIMABLE and claimed is not None and claimed[index]:
        return None
    return fn(*args)


class signals_blocked:
    """Block SIGINT and SIGTERM in this thread while workers are started (they inherit
    the mask, and unblock both in :func:`insdesign.core.interrupt.worker_init` once SIGINT is
    ignored and SIGTERM is at its default): no signal reaches a worker in between. A
    signal that arrives meanwhile is delivered on exit. Outside the main thread it does
    nothing."""

    def __enter__(self):
        self._ok = hasattr(signal, "pthread_sigmask") and \
            threading.current_thread() is threading.main_thread()
        if self._ok:
            self._old = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)

    def __exit__(self, *exc):
        if self._ok:
            signal.pthread_sigmask(signal.SIG_SETMASK, self._old)


def stop(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: end its workers (SIGTERM, then SIGKILL for one still alive after
    0.5 s) and reap them; the pool then fails what had not finished
    (``BrokenProcessPool``), and its manager thread is joined.

    The one shutdown waits (``wait=True``): a manager thread that outlived this call could
    write to its wake-up pipe while it was being closed at interpreter exit (an unlocked
    check-then-write in CPython's ``_ThreadWakeup.wakeup``, fixed in 3.12.8 / 3.13.1,
    gh-125451: the ``Exception ignored ... OSError: [Errno 9] Bad file descriptor`` that
    about one report in 15 ended with). A worker's own pool (the nonlinear Monte Carlo's,
    in a report's worker) dies with it (:func:`insdesign.core.interrupt.worker_init`).
    Python 3.14 has ``ProcessPoolExecutor.terminate_workers`` for this; before it, the
    processes are the pool's ``_processes``.
    """
    procs = list((getattr(pool, "_processes", None) or {}).values())
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(0.5)
        if p.is_alive():
            p.kill()
            p.join(1.0)
    pool.shutdown(wait=True, cancel_futures=True)

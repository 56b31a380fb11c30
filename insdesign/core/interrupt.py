"""The one signal policy of insdesign: SIGINT and SIGTERM stop the work, the workers
and the process, within :data:`GRACE` + 0.5 s, and leave no partial file.

The command line (:func:`insdesign.cli.main`) installs it with :func:`handling`:

1. The first SIGINT (Ctrl-C) or SIGTERM is recorded (:func:`received`) and raised as
   ``KeyboardInterrupt`` in the main thread. Every executor (:mod:`insdesign.runtime.executor`)
   and the report's worker stop their worker processes on it, the atomic writers
   (:func:`insdesign.core.files.atomic_path`) remove their temporary files, and the command
   exits 130 (SIGINT) or 143 (SIGTERM), 128 + the signal number.
2. An error that an interrupted compiled kernel leaves behind (numba's
   ``SystemError: ... returned a result with an exception set``) or an analysis that
   caught the ``KeyboardInterrupt`` is never taken for an analysis failure:
   :func:`check` re-raises the interrupt once one was received, whatever was caught.
3. A watchdog thread started by the first signal ends the process :data:`GRACE` seconds
   later if the cooperative stop has not (a kernel that holds on, a pool that
   deadlocks while it shuts down, a cluster that does not answer): it removes the
   temporary files of the atomic writers, kills every descendant process (found in
   ``/proc``) and exits with the same code.

Worker processes start with :func:`worker_init`: SIGINT ignored (Ctrl-C reaches the
whole foreground process group; the parent stops the workers), SIGTERM at its default
(the parent terminates a worker with it), and on Linux ``PR_SET_PDEATHSIG`` so that a
worker is killed when its parent dies however it dies: no worker outlives its parent.

Outside the command line (the Python API) no handler is installed: ``KeyboardInterrupt``
behaves as Python's own, and the executors still stop their workers on it.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
import threading
from typing import Iterator

__all__ = ["GRACE", "handling", "received", "exit_code", "check", "worker_init", "leave",
           "descendants", "kill_descendants", "track", "untrack"]

#: Seconds from the first signal to the forced exit [s].
GRACE = 1.5

_received: int | None = None
_finished = threading.Event()     # set when the block of handling() ends
_temporary: set[str] = set()
_lock = threading.Lock()


def received() -> int | None:
    """The number of the first SIGINT/SIGTERM received under :func:`handling`, or None."""
    return _received


def exit_code(default: int = 130) -> int:
    """128 + the signal received (130 for SIGINT, 143 for SIGTERM), else ``default``."""
    return 128 + _received if _received is not None else default


def check(exc: BaseException | None = None) -> None:
    """Raise ``KeyboardInterrupt`` when a signal was received, or when ``exc`` was caused
    by a ``KeyboardInterrupt`` (numba's ``SystemError`` of an interrupted kernel has it
    as its cause): see the module docstring, point 2. Call it where an ``except
    Exception`` could swallow an interrupt."""
    if _received is not None:
        raise KeyboardInterrupt
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            raise KeyboardInterrupt
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__


def track(path: str | os.PathLike) -> None:
    """Register a temporary file for removal by the forced exit."""
    with _lock:
        _temporary.add(os.fspath(path))


def untrack(path: str | os.PathLike) -> None:
    """Forget a temporary file of :func:`track` (renamed into place or removed)."""
    with _lock:
        _temporary.discard(os.fspath(path))


def _children_map() -> dict[int, list[int]]:
    kids: dict[int, list[int]] = {}
    try:
        names = os.listdir("/proc")
    except OSError:
        return kids
    for name in names:
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/stat", "rb") as f:
                stat = f.read()
        except OSError:
            continue
        fields = stat[stat.rfind(b")") + 2:].split()
        if len(fields) > 1 and fields[0] != b"Z":   # a zombie is dead already
            kids.setdefault(int(fields[1]), []).append(int(name))
    return kids


def descendants(pid: int | None = None) -> list[int]:
    """The live (not zombie) descendant processes of ``pid`` (default this process),
    from ``/proc``; empty where there is no ``/proc``."""
    kids = _children_map()
    out, todo = [], [os.getpid() if pid is None else pid]
    while todo:
        for c in kids.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


def kill_descendants(sig: int = signal.SIGKILL) -> int:
    """Send ``sig`` to every descendant of this process; the number signalled."""
    pids = descendants()
    for p in pids:
        with contextlib.suppress(OSError):
            os.kill(p, sig)
    return len(pids)


def _force_exit(code: int, finished: threading.Event) -> None:
    """The watchdog's end of the process (see the module docstring, point 3), unless the
    block of :func:`handling` ended within :data:`GRACE` s (the cooperative stop)."""
    if finished.wait(GRACE):
        return
    with _lock:
        for path in list(_temporary):
            with contextlib.suppress(OSError):
                os.unlink(path)
    kill_descendants()
    with contextlib.suppress(Exception):
        sys.stderr.write("insdesign: error: interrupted (the work did not stop within "
                         f"{GRACE:g} s; its processes were killed)\n")
        sys.stderr.flush()
    os._exit(code)


def _handler(signum, frame) -> None:
    global _received
    if _received is not None:      # stopping already; the watchdog sees to the end
        return
    _received = signum
    threading.Thread(target=_force_exit, args=(128 + signum, _finished), daemon=True,
                     name="insdesign-interrupt-watchdog").start()
    raise KeyboardInterrupt


@contextlib.contextmanager
def handling() -> Iterator[None]:
    """Install the policy for the block (main thread only; a no-op elsewhere), and put
    the previous handlers back after it."""
    global _received, _finished
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _received = None
    _finished = threading.Event()
    old = {s: signal.signal(s, _handler) for s in (signal.SIGINT, signal.SIGTERM)}
    hook = sys.unraisablehook

    def quiet_hook(unraisable):   # an interrupt raised in a finaliser says nothing
        if not (_received is not None and isinstance(unraisable.exc_value,
                                                     KeyboardInterrupt)):
            hook(unraisable)
    sys.unraisablehook = quiet_hook
    try:
        yield
    finally:
        _finished.set()        # the watchdog stands down: the stop was cooperative
        sys.unraisablehook = hook
        for s, h in old.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)


def leave(code: int) -> None:
    """End this process now with ``code``, after flushing stdout and stderr, without the
    interpreter's finalisation (seconds with casadi, numba and matplotlib loaded, during
    which the watchdog thread cannot run): the end of an interrupted command line, whose
    workers and temporary files are gone already."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(code)


def _parent_death_signal() -> None:
    """On Linux, ask the kernel to SIGKILL this process when its parent dies."""
    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(OSError, AttributeError):
        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)


def worker_init() -> None:  # pragma: no cover - runs in the worker processes
    """Initializer of every worker process (see the module docstring).

    The parent starts workers with SIGINT blocked, so that no Ctrl-C reaches one before
    it ignores SIGINT; it is unblocked here.
    """
    parent = os.getppid()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _parent_death_signal()
    if os.getppid() != parent:      # the parent died before the line above
        os._exit(1)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})

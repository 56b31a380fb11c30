"""Output plumbing shared by the analyses and the report: strict JSON, atomic files,
progress on a terminal.

The analysis modules never print or parse arguments themselves, and they never import
:mod:`insdesign.cli` (whose commands build their JSON objects and text with
:mod:`insdesign.presentation`).
"""

from __future__ import annotations

import contextlib
import errno
import functools
import io
import json
import math
import os
import secrets
import sys
import threading
from pathlib import Path
from typing import Any, Iterator

import numpy as np


def to_jsonable(obj: Any) -> Any:
    """Convert numpy scalars and arrays, and non-finite floats, for ``json.dumps``.

    ``inf`` becomes the string ``"inf"`` and NaN the string ``"nan"``, so the output is
    strict JSON.
    """
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return x
    return obj


def dumps(obj: Any, **kw) -> str:
    """Strict JSON text of ``obj`` (see :func:`to_jsonable`)."""
    return json.dumps(to_jsonable(obj), allow_nan=False, **kw)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it into place only on success.

    A failure inside the block (``KeyboardInterrupt`` too) removes the temporary file,
    and so does the forced exit of :mod:`insdesign.core.interrupt`, so ``path`` is either
    written whole or left as it was. The file gets the mode that the umask gives a new
    file (0644 under the usual umask 022), as ``open`` would, not ``mkstemp``'s 0600.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for _ in range(100):   # a name nobody else has, created with the umask's mode
        tmp = path.parent / f".{path.name}.{secrets.token_hex(4)}.part"
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            break
        except FileExistsError:
            continue
    else:
        raise FileExistsError(errno.EEXIST, "no unused temporary name", str(tmp))
    os.close(fd)
    from insdesign.core.interrupt import track, untrack
    track(tmp)      # removed by a forced exit on a signal (insdesign.core.interrupt)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    finally:
        untrack(tmp)


def missing_folders(path: str | os.PathLike) -> list[Path]:
    """The folders on the way to ``path`` that do not exist yet (outermost last), which
    :func:`atomic_path` creates when the file is written."""
    parent = Path(path).parent
    return [d for d in [parent, *parent.parents] if not d.exists() and not d.is_symlink()]


def check_writable(path: str | os.PathLike, key: str, what: str,
                   hint: str = "give a path in a folder you can write to") -> list[Path]:
    """Check, before any analysis, that a file can be written at ``path``.

    ``path`` must not be a directory; the nearest existing folder on the way to it must
    be a folder (not a file, not a broken link) in which a file can be created (this is
    tried, and the trial file removed). Missing folders are not created here: they are
    returned, and made only when the file is written (the policy of the command line:
    it says so, see :mod:`insdesign.cli`).

    Parameters
    ----------
    path : path-like
    key : str
        The flag or design key the path came from (``"--timeseries"``).
    what : str
        What is written, for the message (``"the time series"``).
    hint : str
        What would do, at the end of the message.

    Returns
    -------
    list of Path
        The folders that writing will create (empty when the parent exists).

    Raises
    ------
    DesignError
        With ``key``, naming the path and what is wrong with it.
    """
    import tempfile

    from insdesign.core.errors import DesignError
    p = Path(path)
    head = f"cannot write {what} to {str(p)!r}"
    if p.is_dir():
        raise DesignError(f"{head}: it is a directory; {hint}", key)
    ancestor = p.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        if ancestor.is_symlink():
            raise DesignError(f"{head}: {str(ancestor)!r} is a broken symbolic link; "
                              f"{hint}", key)
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise DesignError(f"{head}: {str(ancestor)!r} is a file, not a folder; {hint}", key)
    try:
        fd, tmp = tempfile.mkstemp(prefix=".insdesign-write-check.", dir=ancestor)
    except OSError as exc:
        why = exc.strerror or str(exc)
        where = ("its folder" if ancestor == p.parent
                 else f"the folder {str(ancestor)!r}, where {str(p.parent)!r} would be made")
        raise DesignError(f"{head}: no file can be created in {where} ({why}); {hint}",
                          key) from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(tmp)
    return missing_folders(p)


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


@functools.lru_cache(maxsize=None)
def _bar_class():
    """tqdm without its monitor thread (it only tunes ``miniters``, which is fixed here)."""
    from tqdm import tqdm

    class _Bar(tqdm):
        monitor_interval = 0
    return _Bar


def _width(stream) -> int:
    """The width of the terminal ``stream`` writes to, 0 if it cannot tell."""
    try:
        return os.get_terminal_size(stream.fileno()).columns
    except (AttributeError, OSError, ValueError, io.UnsupportedOperation):
        return 0


class Progress:
    """Progress of long work on stderr: named stages, a bar, the elapsed time and an ETA.

    Silent when ``quiet`` or when the stream is not a terminal (a pipe, a log file, CI).
    Drawn by tqdm, which measures the rate, smooths the ETA, fits the terminal's width and
    redraws cleanly when a message is written with :meth:`write`. With ``refresh > 0`` a
    clock thread redraws it every ``refresh`` seconds, so that the elapsed time keeps
    moving during a long step that reports nothing (a report section waiting for its
    analysis). Without it the bar starts no thread (tqdm's monitor thread is off too), so
    that a process pool started under it may still fork
    (:func:`insdesign.runtime.executor.LocalExecutor` forks only when no other thread runs): open
    a bar with a clock only after the processes it outlives are forked, as the report does.

    Parameters
    ----------
    total : float
        Work units in all (e.g. steps, or the summed weights of the stages).
    label : str
        What is being done (``"report"``).
    quiet : bool
        Print nothing at all.
    file : file-like, optional
        The stream (default ``sys.stderr``).
    refresh : float
        Seconds between redraws of a bar that is not updated [s]; 0 (the default): no
        clock thread.

    Examples
    --------
    >>> with Progress(10, "covariance", quiet=True) as bar:
    ...     bar.stage("discretise")
    ...     bar.update(4)
    ...     bar.stage("propagate")
    ...     bar.update(6)
    >>> bar.done
    10
    """

    def __init__(self, total: float, label: str, quiet: bool = False, *, file=None,
                 refresh: float = 0.0):
        self.total = max(total, 1)
        self.label = label
        self.done = 0
        self._stage = ""
        self.file = sys.stderr if file is None else file
        isatty = getattr(self.file, "isatty", None)
        self.enabled = not quiet and bool(isatty and isatty())
        self._bar = None
        self._stop = threading.Event()
        self._clock = None
        if self.enabled:
            sized = _width(self.file) > 0   # a terminal that knows its size (a bare pty not)
            self._bar = _bar_class()(total=self.total, desc=label, file=self.file, leave=True,
                             dynamic_ncols=sized, ncols=None if sized else 80,
                             nrows=None if sized else 24,
                             mininterval=0.1, unit="",
                             bar_format="{desc}: {percentage:3.0f}%|{bar}| "
                                        "[{elapsed}<{remaining}]")
            if refresh > 0:
                self._clock = threading.Thread(target=self._tick, args=(refresh,),
                                               daemon=True, name="insdesign-progress")
                self._clock.start()

    def _tick(self, every: float) -> None:
        while not self._stop.wait(every):
            bar = self._bar
            if bar is not None:
                bar.refresh()

    def stage(self, name: str) -> None:
        """Start the stage ``name``: it is shown after the label (``report: mission``)."""
        self._stage = name
        if self._bar is not None:
            self._bar.set_description_str(f"{self.label}: {name}")

    def update(self, n: float = 1) -> None:
        """Count ``n`` units of work done (``0``: just redraw)."""
        self.done += n
        if self._bar is not None:
            self._bar.update(n) if n else self._bar.refresh()

    def write(self, message: str) -> None:
        """A line of text above the bar (or plainly, when the bar is off)."""
        if self._bar is not None:
            self._bar.write(message, file=self.file)
        elif self.enabled:
            print(message, file=self.file)

    def close(self) -> None:
        self._stop.set()
        if self._clock is not None:
            self._clock.join()
            self._clock = None
        if self._bar is not None:
            if self._stage:
                self._bar.set_description_str(self.label, refresh=False)
            self._bar.close()
            self._bar = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

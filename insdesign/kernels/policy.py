"""The one numba policy of insdesign: :func:`jit`, its checked on-disk cache, and
:func:`interruptible`.

Policy
------
numba is a hard dependency. Every compiled function in the package is made with
:func:`jit` (``numba.njit(cache=True, nogil=True)``): compiled on first use, cached on
disk beside its module, and free of the GIL (the gyrocompass filter's dot products also
with reordered sums: ``jit(reassociate=True)``). There is no environment switch, no size
threshold and no pure-Python fallback; a numba failure is a bug to report, not a path to
take silently.

Interrupts
----------
The long loops are called through :func:`interruptible`: a signal received under the
command line's policy (:mod:`insdesign.core.interrupt`) stops the next call before it
starts, and the ``SystemError`` that numba's dispatcher raises when a
``KeyboardInterrupt`` arrives while it prepares a call is the interrupt again, never an
analysis failure.

Damaged cache files
-------------------
A damaged cache file (a ``*.nbi`` index or ``*.nbc`` data file that cannot be read, e.g.
after a write cut short) is a cache miss: an :class:`~insdesign.core.errors.InsDesignWarning`
names the file, which is removed, and the kernel is compiled again.

numba's on-disk cache of a loop does not notice a change of an inlined function in
another file: after editing a formula in :mod:`insdesign.core.earth` or
:mod:`insdesign.core.frames` (or a scalar kernel of :mod:`insdesign.kernels.earth` or
:mod:`insdesign.kernels.quaternion`), delete the ``*.nbi`` / ``*.nbc`` files in
``insdesign/kernels/__pycache__``.
"""

from __future__ import annotations

import contextlib
import functools
import os
from typing import Callable

import numba
from numba.core.caching import FunctionCache, IndexDataCacheFile

__all__ = ["jit", "interruptible", "REASSOCIATE"]


#: The fast-math flags of ``jit(reassociate=True)``: reordered sums and fused
#: multiply-adds, nothing that changes the handling of NaN, infinity or signed zeros.
REASSOCIATE = ("reassoc", "contract")


def jit(fn: Callable | None = None, *, inline: bool = False, reassociate: bool = False):
    """Compile ``fn`` with the package's numba policy.

    Parameters
    ----------
    fn : callable, optional
        The function to compile; without it, returns a decorator.
    inline : bool
        Inline the function into its compiled callers (``inline="always"``), for small
        scalar helpers called inside hot loops.
    reassociate : bool
        Let the compiler reorder sums and fuse multiply-adds (LLVM ``reassoc``,
        ``contract``: :data:`REASSOCIATE`), so that dot-product loops vectorise. The
        results change by rounding only (a few 1e-15 relative); no assumption about
        NaN or infinity is made. For the linear-algebra loops of the objective only.

    Returns
    -------
    numba dispatcher (or a decorator)
    """
    opts = dict(cache=True, nogil=True)
    if reassociate:
        opts["fastmath"] = set(REASSOCIATE)
    if inline:
        opts["inline"] = "always"
    if fn is None:
        return lambda f: _checked_cache(numba.njit(**opts)(f))
    return _checked_cache(numba.njit(**opts)(fn))


class _CheckedCacheFile(IndexDataCacheFile):
    """numba's cache index and data files, where a damaged file is a cache miss: a
    warning, the file removed, and the kernel compiled again (which writes a new index).
    Without it an unreadable ``*.nbi`` / ``*.nbc`` (a write cut short, a full disk) is an
    ``UnpicklingError`` or ``EOFError`` on every call until someone deletes it."""

    def _load_index(self):
        try:
            return super()._load_index()
        except Exception as exc:  # noqa: BLE001 - whatever the damage, it is a miss
            _damaged(self._index_path, exc)
            return {}

    def _load_data(self, name):
        try:
            return super()._load_data(name)
        except OSError:
            raise              # numba's own "removed meanwhile": a miss already
        except Exception as exc:  # noqa: BLE001
            _damaged(self._data_path(name), exc)
            raise OSError(f"damaged cache file {name}") from None


class _CheckedCache(FunctionCache):
    """A function's cache whose entry that cannot be rebuilt is a miss (see
    :class:`_CheckedCacheFile`)."""

    def load_overload(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception as exc:  # noqa: BLE001
            _damaged(self._cache_path, exc)
            return None


def _damaged(path: str, exc: BaseException) -> None:
    import warnings

    from insdesign.core.errors import InsDesignWarning
    with contextlib.suppress(OSError):
        if os.path.isfile(path):
            os.unlink(path)
    warnings.warn(f"the compiled-kernel cache file {path} was damaged "
                  f"({type(exc).__name__}: {str(exc)[:80]}); it is compiled again and "
                  f"the cache rebuilt", InsDesignWarning, stacklevel=2)


def _checked_cache(dispatcher):
    """Give ``dispatcher``'s on-disk cache the checks of :class:`_CheckedCacheFile`."""
    cache = getattr(dispatcher, "_cache", None)
    if type(cache) is FunctionCache:
        cache.__class__ = _CheckedCache
        if type(getattr(cache, "_cache_file", None)) is IndexDataCacheFile:
            cache._cache_file.__class__ = _CheckedCacheFile
    return dispatcher


def interruptible(kernel):
    """``kernel`` (a compiled loop) behind a Python call that honours interrupts (see
    the module docstring): :func:`insdesign.core.interrupt.check` before the call, and after
    a ``SystemError`` of the dispatcher. The compiled dispatcher is ``.compiled``."""
    from insdesign.core import interrupt

    @functools.wraps(kernel.py_func)
    def call(*args):
        interrupt.check()
        try:
            return kernel(*args)
        except SystemError as exc:
            interrupt.check(exc)
            raise
    call.compiled = kernel
    return call

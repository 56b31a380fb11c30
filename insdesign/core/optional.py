"""Optional dependencies, checked in one place.

insdesign's core needs control, casadi, numpy, scipy, matplotlib and numba. A few features
need more: ``.to_pandas()`` needs pandas, scale-out needs dask.distributed, the docs need
Sphinx. Each such feature calls :func:`require` where it needs the package, and gets the
module or a clear :class:`~insdesign.core.errors.OptionalDependencyError` naming the pip extra.
insdesign's own modules are never imported through here.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from insdesign.core.errors import OptionalDependencyError

#: import name -> (pip extra of insdesign that installs it, what needs it)
OPTIONAL = {
    "pandas": ("pandas", "tables of results (.to_pandas())"),
    "pyarrow": ("pandas", "Parquet export"),
    "distributed": ("dask", "running work on a dask.distributed cluster"),
    "dask": ("dask", "running work on a dask.distributed cluster"),
    "sphinx": ("docs", "building the documentation (docs/)"),
    "numpydoc": ("docs", "building the documentation (docs/)"),
}


def require(name: str, feature: str | None = None) -> ModuleType:
    """Import the optional package ``name``, or raise a clear error.

    Parameters
    ----------
    name : str
        Import name, a key of :data:`OPTIONAL`.
    feature : str, optional
        What the caller wanted, for the message (default: from :data:`OPTIONAL`).

    Returns
    -------
    module

    Raises
    ------
    OptionalDependencyError
        If the package is not installed; the message names ``pip install <name>`` and
        the extra of insdesign that installs it.
    """
    extra, what = OPTIONAL.get(name, (name, name))
    try:
        return importlib.import_module(name)
    except ImportError:
        raise OptionalDependencyError(
            f"{feature or what} needs the optional package {name!r}, which is not "
            f"installed; install it with: pip install {name} (or with insdesign's "
            f"'{extra}' extra: pip install \".[{extra}]\" in a clone of insdesign, pip "
            f"install \"insdesign[{extra}]\" from a package index)") from None


def available(name: str) -> bool:
    """Whether the optional package ``name`` can be imported."""
    try:
        importlib.import_module(name)
    except ImportError:
        return False
    return True

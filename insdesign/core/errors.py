"""Typed exceptions of insdesign.

Every exception that a user can provoke with a design file, a CLI flag or a function
argument derives from :class:`InsDesignError`, and from the built-in exception that
fits (``ValueError``), so that ``except ValueError`` still works for library users.
The CLI turns an :class:`InsDesignError` into a one-paragraph message and exit code 2.
"""

from __future__ import annotations


class InsDesignError(Exception):
    """Base class of all insdesign errors."""


class UnitError(InsDesignError, ValueError):
    """A quantity string could not be parsed or has the wrong dimension."""


class DesignError(InsDesignError, ValueError):
    """A design file (or an override) is invalid.

    Parameters
    ----------
    message : str
        What is wrong and what would be accepted.
    key : str, optional
        The dotted key of the offending field, e.g. ``"turntable.inertia"``.
    """

    def __init__(self, message: str, key: str | None = None):
        self.key = key
        super().__init__(f"{key}: {message}" if key else message)


class ArgumentError(InsDesignError, ValueError):
    """An argument of a library function is invalid (its type, shape, range or unit).

    The message names the argument, what it got and what would be accepted, e.g.
    "dtheta and dv must both have shape (N, 3), got (10, 2) and (10, 3)".
    """


class OptionalDependencyError(InsDesignError, ImportError):
    """A feature needs an optional package that is not installed (see
    :mod:`insdesign.core.optional`); the message names the package and the pip extra."""


class InfeasibleDesignError(InsDesignError, ValueError):
    """A design cannot be realised, e.g. a law that needs more torque than the motor has."""


class AnalysisUnavailableError(InsDesignError, RuntimeError):
    """An analysis that this version of insdesign does not provide yet."""


class InsDesignWarning(UserWarning):
    """Base class of the warnings of insdesign."""


class InfeasibleLawWarning(InsDesignWarning):
    """An analysis ran on a rotation law that the turntable cannot carry, assuming that it
    does (see :func:`insdesign.api.check_law`); the message names the exceeded limits."""


class ClusterError(InsDesignError, RuntimeError):
    """The dask cluster of ``--scheduler`` / ``analysis.scheduler`` cannot take the work:
    a malformed address, nothing or something else than a dask scheduler there, no
    worker, or the scheduler lost during the work (:mod:`insdesign.runtime.cluster`)."""

"""The shared context of one report run: the design, its law, and memoised analyses.

Every section asks the context for the analyses it needs (``ctx.get("covariance")``), so
that an analysis used by three sections runs once. An analysis that this version of
insdesign cannot do for this design (it raises
:class:`~insdesign.core.errors.AnalysisUnavailableError`, e.g. the optimiser on a dual-axis
scheme) raises :class:`Unavailable` with the reason, and the section says it is "not
available in this version"; one that the design does not ask for (zero Monte Carlo runs)
says "not computed". An analysis that ran and failed says "could not be computed" (and,
when the failure was unexpected, :class:`AnalysisFailed`, the report exits non-zero); an
optimisation that no law can satisfy says "infeasible on this turntable".
:meth:`ReportContext.try_get` returns the reason as a :class:`Reason`, a string that
knows which of these it is. The analysis modules themselves are imported directly
(:mod:`insdesign.reporting.providers`): an import error is a bug and stops the report.

A :class:`~insdesign.core.errors.DesignError` raised by an analysis is about the design itself
(a route that reaches a pole, a segment that cannot be flown): it is never turned into a
section note, it propagates, and the report is not written, as for any invalid design.
"""

from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable

from insdesign.core.errors import (
    AnalysisUnavailableError,
    DesignError,
    InfeasibleDesignError,
    InsDesignError,
)

#: kinds of :class:`Reason`
UNAVAILABLE, NOT_REQUESTED, NOT_COMPUTED, INFEASIBLE = (
    "unavailable", "not requested", "not computed", "infeasible")

#: how the report words each kind of reason, before the reason itself
WORDING = {UNAVAILABLE: "not available in this version",
           NOT_REQUESTED: "not computed",
           NOT_COMPUTED: "could not be computed",
           INFEASIBLE: "infeasible on this turntable"}

#: analyses whose InfeasibleDesignError means "no law meets the turntable's limits"
TURNTABLE_ANALYSES = ("rotation_problem", "optimum", "pareto", "turntable")


class Reason(str):
    """Why an analysis gave no result: the message, with its :attr:`kind`.

    ``kind`` is one of :data:`UNAVAILABLE` (this version cannot do the analysis for
    this design), :data:`NOT_REQUESTED` (the design asks for none, e.g. zero Monte Carlo
    runs), :data:`NOT_COMPUTED` (it ran and failed) or :data:`INFEASIBLE` (the
    optimiser found that no law meets the turntable's limits). A plain ``str`` compares
    equal to it.
    """

    kind: str

    def __new__(cls, text: str, kind: str = NOT_COMPUTED):
        obj = super().__new__(cls, text)
        obj.kind = kind if kind in WORDING else NOT_COMPUTED
        return obj

    def phrase(self) -> str:
        """E.g. ``'could not be computed: <reason>'``."""
        return f"{WORDING[self.kind]}: {self}"


def reason_phrase(reason: str) -> str:
    """The wording of ``reason`` (a plain ``str`` counts as 'could not be computed')."""
    return reason.phrase() if isinstance(reason, Reason) else Reason(reason).phrase()


class Unavailable(Exception):
    """An analysis gives no result by design: this version cannot do it for this design,
    or the design does not ask for it; ``str(exc)`` says why.

    ``kind`` is :data:`UNAVAILABLE` unless given (:data:`NOT_REQUESTED` for an analysis
    the design asks to skip).
    """

    def __init__(self, message: str = "", kind: str = UNAVAILABLE):
        super().__init__(message)
        self.kind = kind

    def __reduce__(self):   # keep the kind across the worker process
        return (type(self), (str(self), self.kind))


class AnalysisFailed(Exception):
    """An analysis raised an unexpected error; ``str(exc)`` names it."""


@dataclass
class Timed:
    """A result computed in the worker process, with its wall time there [s]."""

    value: Any
    seconds: float


@dataclass
class ReportContext:
    """State shared by the sections of one report.

    Attributes
    ----------
    design : Design
        The validated design.
    seeds : dict
        Every seed used, by analysis (recorded on the reproducibility page).
    timings : dict
        Wall time of each analysis [s], where it was computed (a result that was
        ready when asked for is not timed as a wait).
    where : dict
        Analysis name -> ``"main process"`` or ``"worker process"``.
    failures : dict
        Analysis name -> message of an unexpected failure.
    background : dict
        Analysis name -> its :class:`~insdesign.runtime.executor.Job` on the executor
        (``claim()``, ``result()``; see :func:`insdesign.reporting.background.start`).
    executor : Executor or None
        The executor those jobs run on, while they run.
    """

    design: Any
    seeds: dict[str, int] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    where: dict[str, str] = field(default_factory=dict)
    failures: dict[str, str] = field(default_factory=dict)
    background: dict[str, Any] = field(default_factory=dict)
    executor: Any = None
    _cache: dict[str, Any] = field(default_factory=dict)
    _providers: dict[str, Callable] = field(default_factory=dict)

    def register(self, name: str, provider: Callable[["ReportContext"], Any]) -> None:
        """Register how to compute analysis ``name`` (a function of the context)."""
        self._providers[name] = provider

    def get(self, name: str) -> Any:
        """The result of analysis ``name``, computed once.

        Raises
        ------
        Unavailable
            This version cannot do the analysis for this design, or the design does
            not ask for it (the reason is the message).
        AnalysisFailed
            The analysis raised an unexpected error.
        DesignError
            The design itself is invalid (e.g. its route reaches a pole): the report
            must not be written.
        InfeasibleDesignError, InsDesignError
            Re-raised as they are, for the section to show (e.g. an infeasible law).
        """
        if name in self._cache:
            kind, value = self._cache[name]
            if kind == "ok":
                return value
            raise value
        t0 = time.perf_counter()
        timed = False
        try:
            fut = self.background.pop(name, None)
            value = None
            if fut is not None and fut.claim():   # not started in the worker: run it here
                fut = None
            if fut is not None:
                try:
                    value = fut.result()
                except (Unavailable, AnalysisFailed, InsDesignError):
                    timed = True      # the time in the worker is not known
                    raise
                except Exception:  # noqa: BLE001 - a lost worker: run it here instead
                    fut = None
                if isinstance(value, Timed):
                    self.timings[name] = value.seconds
                    self.where[name] = "worker process"
                    value, timed = value.value, True
            if fut is None:
                value = self._providers[name](self)
            if isinstance(value, dict) and isinstance(value.get("seeds"), dict):
                self.seeds.update(value["seeds"])
        except (Unavailable, AnalysisFailed) as exc:
            self._cache[name] = ("err", exc)
            if isinstance(exc, AnalysisFailed):
                self.failures[name] = str(exc)
            raise
        except AnalysisUnavailableError as exc:
            err = Unavailable(str(exc))
            self._cache[name] = ("err", err)
            raise err from None
        except InsDesignError as exc:
            self._cache[name] = ("err", exc)
            raise
        except Exception as exc:
            last = traceback.extract_tb(exc.__traceback__)[-1]
            msg = (f"{name} analysis failed: {type(exc).__name__}: {exc} "
                   f"(at {last.filename.rsplit('/', 1)[-1]}:{last.lineno})")
            err = AnalysisFailed(msg)
            self.failures[name] = msg
            self._cache[name] = ("err", err)
            raise err from None
        finally:
            if not timed:
                self.timings[name] = time.perf_counter() - t0
                self.where[name] = "main process"
        self._cache[name] = ("ok", value)
        return value

    def try_get(self, name: str) -> tuple[Any, Reason | None]:
        """``(result, None)``, or ``(None, reason)`` when the analysis gave no result.

        The reason is a :class:`Reason`: not available in this version, not requested,
        could not be computed, or infeasible on this turntable.

        Raises
        ------
        DesignError
            The analysis found the design itself invalid; the report must stop.
        """
        try:
            return self.get(name), None
        except DesignError:
            raise
        except Unavailable as exc:
            return None, Reason(str(exc), exc.kind)
        except InfeasibleDesignError as exc:
            return None, Reason(str(exc), INFEASIBLE if name in TURNTABLE_ANALYSES
                                else NOT_COMPUTED)
        except (AnalysisFailed, InsDesignError) as exc:
            return None, Reason(str(exc), NOT_COMPUTED)

"""Adapters from the analysis modules to the report: one provider per analysis.

Each provider takes the :class:`~insdesign.reporting.context.ReportContext` and returns a
plain dict in SI units (the 'view' that the sections read), so that the sections do not
depend on the result classes of the analysis modules. The analysis modules are imported
directly: an import error is a bug, never an "unavailable" notice. A provider raises
:class:`~insdesign.reporting.context.Unavailable` only for an analysis that the design does
not ask for (zero Monte Carlo runs); an analysis that cannot handle this design raises
:class:`~insdesign.core.errors.AnalysisUnavailableError`, which the context words alike.

The providers, by the analysis they call:

* :mod:`insdesign.reporting.providers.law`: the law, the manoeuvres, the turntable's load,
  the modulation and its metrics;
* :mod:`insdesign.reporting.providers.navigation`: the error model's modes, the covariance,
  the simulation, the Monte Carlo runs, the error budget, the alignment;
* :mod:`insdesign.reporting.providers.optimum`: the optimisation problem, the optimum, the
  Pareto curve;
* :mod:`insdesign.reporting.providers.comparison`: the comparison of rotation laws.

:func:`register_all` registers them on a context; :mod:`insdesign.reporting.background`
runs the independent ones in worker processes.
"""

from __future__ import annotations

from insdesign.core.interrupt import check as check_interrupt
from insdesign.reporting.context import ReportContext
from insdesign.reporting.providers import comparison, law, navigation, optimum

__all__ = ["register_all"]


def _guarded(fn):
    """``fn`` such that an error left by an interrupt (a ``KeyboardInterrupt`` caught on
    the way, numba's ``SystemError`` of an interrupted kernel) is the interrupt again,
    never an analysis failure (:func:`insdesign.core.interrupt.check`)."""
    def provider(ctx):
        try:
            return fn(ctx)
        except Exception as exc:
            check_interrupt(exc)
            raise
    provider.__name__ = getattr(fn, "__name__", "provider")
    provider.__doc__ = fn.__doc__
    return provider


def register_all(ctx: ReportContext) -> None:
    """Register every provider on ``ctx``.

    Parameters
    ----------
    ctx : ReportContext
        The report's shared context; each provider is registered under the name the
        sections ask it by (``ctx.get("covariance")`` ...), and runs when first asked.
    """
    for name, fn in {"law": law.law, "effort": navigation.effort, "motion": law.motion,
                     "metrics": law.metrics, "turntable": law.turntable,
                     "modulation": law.modulation, "residual_sweep": law.residual_sweep,
                     "comparison": comparison.comparison, "modal": navigation.modal,
                     "covariance": navigation.covariance,
                     "simulation": navigation.simulation,
                     "montecarlo": navigation.montecarlo, "optimum": optimum.optimum,
                     "nonlinear_montecarlo": navigation.nonlinear_montecarlo,
                     "budget": navigation.budget, "alignment": navigation.alignment,
                     "rotation_problem": optimum.rotation_problem,
                     "pareto": optimum.pareto}.items():
        ctx.register(name, _guarded(fn))

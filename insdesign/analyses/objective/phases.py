"""The law's phase relative to the mission: start offsets, for a robust objective.

A law whose period is tuned so that its turns fall just so against the turns of one
flight plan is not a design anyone can fly: the time from the end of the alignment to
the first manoeuvre (taxi, hold, take-off) is not known to the second. The robust
objective (``analysis.objective_phases`` = P > 1) therefore evaluates the law started
at ``P`` equally spaced offsets over its period, ``law(t + p T / P)``, p = 0 .. P-1,
and combines the P values (``analysis.objective_phase_statistic``): ``"mean"`` (the
default) ``sqrt(mean_p v_p^2)``, i.e. the statistic with the phase as one more uniform
random variable of the mission; ``"worst"`` ``max_p v_p``. The alignment is the same
for every offset: the block turns by the law from its phase 0 during the alignment (or
is held, ``alignment.rotation = "none"``), and the mission begins at an unknown phase of
the law (offset 0 is the mission of
:func:`insdesign.analyses.covariance.covariance_analysis`, which restarts the law at
the mission start). An offset therefore also changes the block's angle at the mission
start relative to its angle during the alignment, which matters where the alignment's
errors cancel the sensor errors (a held gyrocompass): on a 20-min stationary mission
with a 45-s sinusoid the four phases of the optimum spread by 10%, on the 3-h default
flight by 0.4%.
"""

from __future__ import annotations

import math

import numpy as np

from insdesign.core.errors import DesignError
from insdesign.models.rotation.base import RotationLaw

__all__ = ["PhaseShifted", "shifted", "phase_offsets", "PHASE_STATISTICS"]

#: How the values at the P phases are combined (``analysis.objective_phase_statistic``).
PHASE_STATISTICS = ("mean", "worst")


class PhaseShifted(RotationLaw):
    """``law`` started ``offset`` seconds into its cycle: angles ``law(t + offset)``.

    Parameters
    ----------
    law : RotationLaw
        The law to shift (:mod:`insdesign.models.rotation`).
    offset : float
        Start offset [s].
    """

    def __init__(self, law: RotationLaw, offset: float):
        self.base = law
        self.offset = float(offset)
        self.name = law.name
        self.key = law.key
        self.axes = tuple(law.axes)
        self.period = law.period
        self.impulsive = law.impulsive

    @classmethod
    def from_design(cls, design):  # pragma: no cover - not registered
        raise NotImplementedError("built by insdesign.analyses.objective.phases.shifted")

    def _evaluate(self, t):
        return self.base.evaluate(np.asarray(t, float) + self.offset)

    def breakpoints(self):
        if not math.isfinite(self.period):
            return self.base.breakpoints()
        b = np.mod(np.asarray(self.base.breakpoints(), float) - self.offset, self.period)
        return np.union1d(b, [0.0, self.period])

    def swing(self):
        return self.base.swing()

    def describe(self) -> str:
        return f"{self.base.describe()}, started {self.offset:.6g} s into its cycle"


def shifted(law: RotationLaw, offset: float) -> RotationLaw:
    """``law`` with a start offset [s] (``law`` itself for a zero offset). A heading-
    isolated law shifts its commanded law; the vehicle's heading stays on mission time.

    Parameters
    ----------
    law : RotationLaw
        A rotation law (:mod:`insdesign.models.rotation`), heading-isolated or not.
    offset : float
        Start offset [s]: the returned law's angles at ``t`` are ``law``'s at
        ``t + offset`` (for a heading-isolated law, those of its commanded law).

    Returns
    -------
    RotationLaw
        ``law`` for a zero offset, else a :class:`PhaseShifted` law (wrapped again in
        :class:`~insdesign.models.rotation.isolation.HeadingIsolated`, with the same
        heading history, for a heading-isolated one).
    """
    if offset == 0.0:
        return law
    if getattr(law, "follows_vehicle", False):
        from insdesign.models.rotation.isolation import HeadingIsolated
        return HeadingIsolated(shifted(law.base, offset), law.heading)
    return PhaseShifted(law, offset)


def phase_offsets(law: RotationLaw, phases: int) -> np.ndarray:
    """The ``phases`` start offsets [s] of ``law``: ``p T / P`` over its period ``T``
    (one offset, 0, for a law that never repeats, such as no rotation).

    Parameters
    ----------
    law : RotationLaw
        A rotation law (:mod:`insdesign.models.rotation`); its ``period`` [s] is read.
    phases : int
        ``P``, the number of offsets (``analysis.objective_phases``); 1 or fewer gives
        the one offset 0.

    Returns
    -------
    ndarray (P,)
        ``p T / P`` [s], ``p = 0 .. P-1``; ``[0]`` without a finite positive period.
    """
    T = float(getattr(law, "period", math.inf))
    if phases <= 1 or not (math.isfinite(T) and T > 0):
        return np.zeros(1)
    return np.arange(int(phases)) * (T / int(phases))


def check_phases(phases, statistic) -> tuple[int, str]:
    """The phase settings, or a DesignError naming the key."""
    if int(phases) != phases or phases < 1:
        raise DesignError(f"must be a whole number of phases >= 1 (1: off), got {phases!r}",
                          "analysis.objective_phases")
    if statistic not in PHASE_STATISTICS:
        raise DesignError(f"unknown phase statistic {statistic!r}; choose one of "
                          f"{', '.join(PHASE_STATISTICS)}",
                          "analysis.objective_phase_statistic")
    return int(phases), str(statistic)

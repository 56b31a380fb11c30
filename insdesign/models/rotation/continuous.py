"""The laws without reversal: the block at rest, and continuous rotation."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from insdesign.core.errors import DesignError
from insdesign.design.law_keys import LAW_KEYS
from insdesign.models.rotation.base import _D, _DEG, RotationLaw, _axis, _finite, register_law

if TYPE_CHECKING:  # pragma: no cover
    from insdesign.design import Design

__all__ = ["NoRotation", "Continuous"]


@register_law
class NoRotation(RotationLaw):
    """The sensor block does not turn (a classical strapdown INS).

    Parameters
    ----------
    axis : {'z', 'x'}
        The turntable axis the law nominally drives (``rotation.axis``); its angle,
        rate and acceleration are zero at all times. Default ``"z"``, the inner axis.
    """

    name = "none"
    fields = LAW_KEYS["none"].fields
    untuned = "the design does not rotate"

    def __init__(self, axis: str = "z"):
        self.axes = (_axis(axis),)

    @classmethod
    def from_design(cls, design: "Design") -> "NoRotation":
        return cls(design.rotation.axis)

    def _evaluate(self, t):
        z = np.zeros((1, t.size))
        return z, z.copy(), z.copy()

    def breakpoints(self):
        return np.array([0.0, 1.0])

    def describe(self) -> str:
        return "none (the block does not turn)"


@register_law
class Continuous(RotationLaw):
    """Continuous rotation ``phi(t) = rate * t``; period ``2 pi / |rate|``.

    Parameters
    ----------
    rate : float
        Rate [rad/s], non-zero (its sign sets the direction).
    axis : {'z', 'x'}
        The turntable axis.

    Notes
    -----
    The angle grows without bound, so a real table needs slip rings.
    """

    name = "continuous"
    key = "rotation.law"
    fields = LAW_KEYS["continuous"].fields
    required = LAW_KEYS["continuous"].required
    variants = LAW_KEYS["continuous"].variants

    def __init__(self, rate: float, axis: str = "z"):
        rate = _finite("rotation.rate", rate, "deg/s", _DEG)
        if rate == 0:
            raise DesignError("must be non-zero (use law = \"none\" for no rotation)",
                              "rotation.rate")
        self.rate = rate
        self.axes = (_axis(axis),)
        self.period = 2 * math.pi / abs(rate)

    def time_scales(self):
        return [("rotation.rate", self.period, "cycle")]     # one turn of 360 deg

    @classmethod
    def from_design(cls, design: "Design") -> "Continuous":
        r = design.rotation
        return cls(r.rate, r.axis)

    def _evaluate(self, t):
        z = np.zeros((1, t.size))
        return (self.rate * t)[None], np.full((1, t.size), self.rate), z

    def swing(self):
        return np.array([[-math.inf, math.inf]])

    def describe(self) -> str:
        return f"continuous, {_D(self.rate):.4g} deg/s about {self.axes[0]}"

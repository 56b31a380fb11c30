"""The paper's sinusoidal law ``phi_m sin(2 pi t / T)`` (eq. 12)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from insdesign.core.errors import DesignError
from insdesign.core.units import DEG
from insdesign.design.law_keys import LAW_KEYS
from insdesign.design.schema import quantity
from insdesign.models.rotation.base import (
    _D,
    _DEG,
    RotationLaw,
    _axis,
    _finite,
    _positive,
    register_law,
)

if TYPE_CHECKING:  # pragma: no cover
    from insdesign.design import Design

__all__ = ["Sinusoidal"]


#: ``rotation.outer_amplitude`` and ``rotation.outer_period``: the outer axis of a
#: dual-axis sinusoid.
OUTER_AMPLITUDE = quantity("deg", "0 deg", lo=0.0, hi=3600 * DEG,
                           doc="amplitude of the outer-axis (x) sinusoid of a dual-axis "
                               "sinusoidal law (0: single-axis)")


@register_law
class Sinusoidal(RotationLaw):
    """The paper's sinusoidal law ``phi(t) = phi_m sin(2 pi t / T)`` (eq. 12), on one
    axis, or on both axes of a dual-axis table.

    The dual-axis law turns the inner axis by ``phi_m sin(2 pi t / T)`` and the outer
    axis by ``phi_x sin(2 pi t / T_x)`` at the same time (``C_bs = R_x(beta) R_z(alpha)``,
    eq. 9): the outer swing modulates the bias of the vertical (z) sensor, whose mean
    projection is ``J0(phi_x)`` (eq. 13 for the outer axis). The period is ``T`` when
    ``T_x = T``, else the least common multiple of the two (to 1e-9), or ``inf``.

    Evaluated in numpy, whose vectorised sin and cos are as fast as a compiled loop.

    Parameters
    ----------
    amplitude : float
        ``phi_m`` [rad], non-negative.
    period : float
        ``T`` [s], positive.
    axis : {'z', 'x'}
        The turntable axis of a single-axis law (``'z'`` for a dual-axis one).
    outer_amplitude : float
        ``phi_x`` [rad] of the outer axis; 0 for a single-axis law.
    outer_period : float, optional
        ``T_x`` [s]; default ``period``.
    """

    name = "sinusoidal"
    key = "rotation.amplitude"
    fields = LAW_KEYS["sinusoidal"].fields
    required = LAW_KEYS["sinusoidal"].required
    variants = LAW_KEYS["sinusoidal"].variants

    def __init__(self, amplitude: float, period: float, axis: str = "z",
                 outer_amplitude: float = 0.0, outer_period: float | None = None):
        self.amplitude = _finite("rotation.amplitude", amplitude, "deg", _DEG,
                                 nonnegative=True)
        self.inner_period = _positive("rotation.period", period, "s")
        self.outer_amplitude = _finite("rotation.outer_amplitude", outer_amplitude, "deg",
                                       _DEG, nonnegative=True)
        self.outer_period = (self.inner_period if outer_period is None else
                             _positive("rotation.outer_period", outer_period, "s"))
        axis = _axis(axis)
        if self.outer_amplitude > 0:
            if axis != "z":
                raise DesignError("a dual-axis sinusoid (rotation.outer_amplitude > 0) "
                                  "turns the inner axis by rotation.amplitude: set "
                                  "rotation.axis = 'z'", "rotation.axis")
            self.axes = ("z", "x")
            self.period = _common_period(self.inner_period, self.outer_period)
        else:
            self.axes = (axis,)
            self.period = self.inner_period


    @classmethod
    def from_design(cls, design: "Design") -> "Sinusoidal":
        r = design.rotation
        return cls(r.amplitude, r.period, r.axis, r.outer_amplitude or 0.0, r.outer_period)

    @classmethod
    def variant(cls, design: "Design") -> tuple[str, None]:
        """``sinusoidal-dual`` for a design with an outer sinusoid
        (``rotation.outer_amplitude > 0``), else ``sinusoidal``."""
        single, dual = (v.name for v in cls.variants)
        return (dual if (design.rotation.outer_amplitude or 0.0) > 0 else single), None

    @staticmethod
    def _one(a, T, t):
        w = 2.0 * math.pi / T
        s, c = np.sin(w * t), np.cos(w * t)
        return a * s, a * w * c, -a * w * w * s

    def _evaluate(self, t):
        parts = [self._one(self.amplitude, self.inner_period, t)]
        if len(self.axes) == 2:
            parts.append(self._one(self.outer_amplitude, self.outer_period, t))
        return tuple(np.stack([p[k] for p in parts]) for k in range(3))

    def breakpoints(self):
        if len(self.axes) == 2:
            return np.array([0.0, self.period])
        # smooth throughout; the rate's zeros split the period so that mean |rate| is
        # integrated exactly too
        return np.array([0.0, 0.25, 0.75, 1.0]) * self.period

    def swing(self):
        sw = [[-self.amplitude, self.amplitude]]
        if len(self.axes) == 2:
            sw.append([-self.outer_amplitude, self.outer_amplitude])
        return np.array(sw)

    def time_scales(self):
        out = [("rotation.period", self.inner_period, "cycle")]
        if self.outer_amplitude > 0:
            out.append(("rotation.outer_period", self.outer_period, "cycle"))
        return out

    def describe(self) -> str:
        one = (f"sinusoidal, amplitude {_D(self.amplitude):.4g} deg, "
               f"period {self.inner_period:.4g} s")
        if len(self.axes) == 2:
            return (f"dual-axis {one} (inner z); outer x amplitude "
                    f"{_D(self.outer_amplitude):.4g} deg, period {self.outer_period:.4g} s")
        return f"{one}, axis {self.axes[0]}"


def _common_period(a: float, b: float) -> float:
    """The least common multiple of two periods [s] (to 1e-9 relative), or ``inf``."""
    if abs(a - b) <= 1e-12 * max(a, b):
        return a
    from fractions import Fraction
    r = Fraction(a / b).limit_denominator(64)
    if abs(float(r) - a / b) > 1e-9 * (a / b):
        return math.inf
    return float(a * r.denominator)

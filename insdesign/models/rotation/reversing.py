"""The reversing laws: the paper's uniform law, ideal and with a rate lag, and the
trapezoidal-rate law with a finite acceleration (paper section 2).

The lagged and trapezoidal laws are evaluated by compiled kernels (one implementation
each, in :mod:`insdesign.kernels.rotation`); the ideal law is a triangle wave in numpy.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from insdesign.core.errors import DesignError
from insdesign.design.law_keys import LAW_KEYS
from insdesign.kernels.rotation import lagged_law, trapezoid_law
from insdesign.models.rotation.base import (
    _D,
    _DEG,
    RotationLaw,
    _axis,
    _positive,
    register_law,
    run_kernel,
)

if TYPE_CHECKING:  # pragma: no cover
    from insdesign.design import Design

__all__ = ["Reversing", "LaggedReversing", "TrapezoidalReversing"]


# ------------------------------------------------------------------ the laws

@register_law
class Reversing(RotationLaw):
    """The paper's ideal uniform law: 0 -> sweep at +rate, then back at -rate.

    A triangle wave of period ``2 sweep / rate``. The rate jumps at each reversal
    (:attr:`impulsive`), which a real table cannot do; see :class:`LaggedReversing`
    and :class:`TrapezoidalReversing`.

    Parameters
    ----------
    rate : float
        Rate [rad/s], positive.
    sweep : float
        Angle swept between reversals [rad], positive (the paper's 360 deg).
    axis : {'z', 'x'}
        The turntable axis (``rotation.axis``): ``"z"`` the inner, ``"x"`` the outer;
        default ``"z"``.
    """

    name = "reversing"
    untuned = "the ideal reversing law needs an infinite torque at each reversal"
    impulsive = True
    key = "rotation.sweep"
    fields = LAW_KEYS["reversing"].fields
    required = LAW_KEYS["reversing"].required

    def __init__(self, rate: float, sweep: float = 2 * math.pi, axis: str = "z"):
        self.rate = _positive("rotation.rate", rate, "deg/s", _DEG)
        self.sweep = _positive("rotation.sweep", sweep, "deg", _DEG)
        self.axes = (_axis(axis),)
        self.half = self.sweep / self.rate
        self.period = 2 * self.half

    @classmethod
    def from_design(cls, design: "Design") -> "Reversing":
        r = design.rotation
        return cls(r.rate, r.sweep, r.axis)

    def _evaluate(self, t):
        x = t / self.period
        x -= np.floor(x)                       # phase in [0, 1)
        up = x < 0.5
        x *= 2.0
        x -= 1.0                               # in [-1, 1): up while negative
        ang = self.sweep * (1.0 - np.abs(x))
        rate = np.where(up, self.rate, -self.rate)
        return ang[None], rate[None], np.zeros((1, t.size))

    def breakpoints(self):
        return np.array([0.0, self.half, self.period])

    def time_scales(self):
        return [("rotation.rate", self.half, "cycle")]       # one sweep between reversals

    def swing(self):
        return np.array([[0.0, self.sweep]])

    def describe(self) -> str:
        return (f"ideal reversing, {_D(self.rate):.4g} deg/s over 0..{_D(self.sweep):.4g} "
                f"deg about {self.axes[0]} (instant reversal), period {self.period:.4g} s")


@register_law
class LaggedReversing(RotationLaw):
    """The paper's real uniform law: reversing, with a first-order lag of the rate.

    The commanded rate ``c = +-rate`` switches sign at each reversal instant ``t_n`` and
    the real rate follows it with the time constant ``tau``::

        phi'(t) = c - (c - phi'(t_n)) exp(-(t - t_n) / tau)
        phi(t)  = phi(t_n) + c (t - t_n) - (c - phi'(t_n)) tau (1 - exp(-(t - t_n) / tau))

    The law is the periodic steady state, evaluated exactly (closed-form exponentials).
    By symmetry the rate at each reversal is ``-+rho`` with ``rho = rate tanh(h / 2 tau)``,
    ``h`` the half-period, and the angle moves by
    ``Delta = rate h - 2 rate tau tanh(h / 2 tau)`` between reversals.

    Parameters
    ----------
    rate : float
        Commanded rate [rad/s], positive (the paper: 6 deg/s).
    sweep : float
        Angle limits 0 and ``sweep`` [rad] of the ``"angle"`` trigger (paper: 360 deg).
    tau : float
        Lag time constant [s] (paper: 10 s).
    reversal : {'angle', 'timer'}
        ``"angle"`` (default): reversal is commanded when the angle reaches ``sweep``
        (moving up) or 0 (moving down); ``h`` is the root of ``Delta(h) = sweep``, and the
        lag carries the block past the limits (overshoot). ``"timer"``: reversal every
        ``reversal_interval`` seconds (``h = reversal_interval``); the steady state is the
        one reached from rest at angle 0, whose reversals are at ``rho tau`` and
        ``rho tau + Delta``.
    reversal_interval : float, optional
        Time between reversals [s] for the timer trigger; default ``sweep / rate``.
    axis : {'z', 'x'}
        The turntable axis (``rotation.axis``): ``"z"`` the inner, ``"x"`` the outer;
        default ``"z"``.
    """

    name = "lagged-reversing"
    untuned = "the lagged reversing law is the paper's fixed real law"
    key = "rotation.sweep"
    fields = LAW_KEYS["lagged-reversing"].fields
    required = LAW_KEYS["lagged-reversing"].required

    def __init__(self, rate: float, sweep: float = 2 * math.pi, tau: float = 10.0,
                 reversal: str = "angle", reversal_interval: float | None = None,
                 axis: str = "z"):
        self.rate = w = _positive("rotation.rate", rate, "deg/s", _DEG)
        self.sweep = _positive("rotation.sweep", sweep, "deg", _DEG)
        self.tau = tau = _positive("rotation.tau", tau, "s")
        self.axes = (_axis(axis),)
        if reversal not in ("angle", "timer"):
            raise DesignError(f"must be 'angle' or 'timer', got {reversal!r}",
                              "rotation.reversal")
        self.reversal = reversal
        if reversal == "angle":
            from scipy.optimize import brentq
            # Delta(h) = w h - 2 w tau tanh(h / 2 tau) is increasing, Delta(0) = 0
            f = lambda h: w * h - 2 * w * tau * math.tanh(h / (2 * tau)) - self.sweep
            lo, hi = self.sweep / w, self.sweep / w + 3 * tau   # root <= sweep/w + 2 tau
            self.half = brentq(f, lo, hi, xtol=1e-14, rtol=4 * np.finfo(float).eps)
            self.reversal_interval = self.half
            self.low = 0.0
        else:
            if reversal_interval is None:
                reversal_interval = self.sweep / w
            self.half = _positive("rotation.reversal_interval", reversal_interval, "s")
            self.reversal_interval = self.half
        self.rho = w * math.tanh(self.half / (2 * tau))
        self.delta = w * self.half - 2 * w * tau * math.tanh(self.half / (2 * tau))
        if reversal == "timer":
            self.low = self.rho * tau
        self.period = 2 * self.half


    @classmethod
    def from_design(cls, design: "Design") -> "LaggedReversing":
        r = design.rotation
        return cls(r.rate, r.sweep, r.tau, r.reversal, r.reversal_interval, r.axis)

    def _evaluate(self, t):
        return run_kernel(lagged_law, t, 1, self.half, self.rate, self.tau, self.rho,
                          float(self.low), self.delta)

    def breakpoints(self):
        return np.array([0.0, self.half, self.period])

    def swing(self):
        # the rate crosses zero at s* = tau ln(1 + rho / w) after each reversal
        w, tau, rho = self.rate, self.tau, self.rho
        over = tau * (rho - w * math.log1p(rho / w))
        return np.array([[self.low - over, self.low + self.delta + over]])

    def time_scales(self):
        key = "rotation.reversal_interval" if self.reversal == "timer" else "rotation.rate"
        return [(key, self.half, "cycle"), ("rotation.tau", self.tau, "cycle")]

    def describe(self) -> str:
        trig = ("reversal on reaching the angle limits 0 / "
                f"{_D(self.sweep):.4g} deg" if self.reversal == "angle" else
                f"reversal on a timer every {self.half:.4g} s")
        return (f"lagged reversing, {_D(self.rate):.4g} deg/s commanded, tau "
                f"{self.tau:.4g} s, {trig}; half-period {self.half:.4g} s, swing "
                f"{_D(self.swing()[0, 0]):.4g}..{_D(self.swing()[0, 1]):.4g} deg "
                f"about {self.axes[0]}")


@register_law
class TrapezoidalReversing(RotationLaw):
    """Reversing with a finite acceleration: a trapezoidal rate profile.

    Each half-cycle turns from 0 to ``sweep`` (then back), starting and ending at rest:
    it accelerates at ``acceleration`` to the peak rate ``v = min(rate,
    sqrt(acceleration * sweep))``, cruises, and decelerates. Half-period
    ``h = sweep / v + v / acceleration``. The angle stays within ``[0, sweep]``.

    Parameters
    ----------
    rate : float
        Cruise rate [rad/s], positive.
    sweep : float
        Angle between reversals [rad], positive.
    acceleration : float
        Angular acceleration limit [rad/s^2], positive.
    axis : {'z', 'x'}
        The turntable axis (``rotation.axis``): ``"z"`` the inner, ``"x"`` the outer;
        default ``"z"``.
    """

    name = "trapezoidal-reversing"
    key = "rotation.sweep"
    fields = LAW_KEYS["trapezoidal-reversing"].fields
    required = LAW_KEYS["trapezoidal-reversing"].required
    variants = LAW_KEYS["trapezoidal-reversing"].variants

    def __init__(self, rate: float, sweep: float, acceleration: float, axis: str = "z"):
        self.rate = _positive("rotation.rate", rate, "deg/s", _DEG)
        self.sweep = _positive("rotation.sweep", sweep, "deg", _DEG)
        self.acceleration = _positive("rotation.acceleration", acceleration, "deg/s^2",
                                      _DEG)
        self.axes = (_axis(axis),)
        self.peak = min(self.rate, math.sqrt(self.acceleration * self.sweep))
        self.t_acc = self.peak / self.acceleration
        self.half = self.sweep / self.peak + self.t_acc
        self.period = 2 * self.half

    @classmethod
    def from_design(cls, design: "Design") -> "TrapezoidalReversing":
        r = design.rotation
        return cls(r.rate, r.sweep, r.acceleration, r.axis)

    def _evaluate(self, t):
        return run_kernel(trapezoid_law, t, 1, self.half, self.acceleration, self.peak,
                          self.sweep, self.t_acc)

    def breakpoints(self):
        h, ta = self.half, self.t_acc
        if h - 2 * ta <= 1e-12 * h:           # triangular: no cruise
            return np.array([0.0, ta, h, h + ta, 2 * h])
        return np.array([0.0, ta, h - ta, h, h + ta, 2 * h - ta, 2 * h])

    def swing(self):
        return np.array([[0.0, self.sweep]])

    def time_scales(self):
        return [("rotation.rate", self.half, "cycle")]       # one sweep between reversals

    def describe(self) -> str:
        return (f"trapezoidal reversing, {_D(self.peak):.4g} deg/s peak, "
                f"{_D(self.acceleration):.4g} deg/s^2 over 0..{_D(self.sweep):.4g} deg "
                f"about {self.axes[0]}, period {self.period:.4g} s")

"""Tabulated laws: samples of phi(t) over one period through a periodic cubic spline.

The law is evaluated by one compiled kernel (:func:`insdesign.kernels.rotation.spline_law`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np
from numpy.typing import ArrayLike

from insdesign.core.errors import DesignError
from insdesign.design.law_keys import LAW_KEYS
from insdesign.kernels.rotation import spline_law
from insdesign.models.rotation.base import (
    _D,
    RotationLaw,
    _axis,
    _positive,
    register_law,
    run_kernel,
)

if TYPE_CHECKING:  # pragma: no cover
    from insdesign.design import Design

__all__ = ["Tabulated"]


@register_law
class Tabulated(RotationLaw):
    """Samples of phi(t) over one period through a periodic cubic spline.

    Use it for a law computed elsewhere, e.g. an optimiser's collocation result.

    Parameters
    ----------
    times : array_like, shape (n,)
        Strictly increasing sample times [s].
    angles : array_like, shape (n,) or (n, len(axes))
        Angles [rad] at the sample times.
    period : float, optional
        Period [s]. If given, the samples must lie in ``[times[0], times[0] + period]``;
        a closing sample (angle of the first) is appended when the last time is
        earlier. If omitted, the samples must close: ``angles[-1] == angles[0]``, and the
        period is ``times[-1] - times[0]``.
    axes : tuple of str
        The axes of the columns of ``angles``.

    Notes
    -----
    :class:`scipy.interpolate.CubicSpline` with ``bc_type="periodic"`` gives an angle
    with continuous rate and acceleration; the law is evaluated by a compiled kernel that
    finds each time's piece (directly for uniform samples, by bisection otherwise) and
    applies Horner's rule to the spline coefficients.
    """

    name = "tabulated"
    untuned = "a tabulated law has no parameters to tune"
    key = "rotation.sample_angles"
    fields = LAW_KEYS["tabulated"].fields
    required = LAW_KEYS["tabulated"].required

    def __init__(self, times: ArrayLike, angles: ArrayLike, period: float | None = None,
                 axes: Sequence[str] = ("z",)):
        from scipy.interpolate import CubicSpline
        self.axes = tuple(_axis(a) for a in axes)
        t = np.asarray(times, float).ravel()
        y = np.asarray(angles, float)
        y = y.reshape(len(y), -1) if y.ndim else y.reshape(1, 1)
        if y.shape[0] != t.size or y.shape[1] != len(self.axes):
            raise DesignError(f"{y.shape[0]} samples of {y.shape[1]} axes for {t.size} "
                              f"sample times and axes {self.axes}", "rotation.sample_angles")
        if t.size < 3:
            raise DesignError(f"a tabulated law needs at least 3 samples, got {t.size}",
                              "rotation.sample_times")
        if not np.all(np.isfinite(t)):
            raise DesignError("sample times must be finite numbers of s",
                              "rotation.sample_times")
        if not np.all(np.isfinite(y)):
            raise DesignError("sample angles must be finite numbers of deg",
                              "rotation.sample_angles")
        if np.any(np.diff(t) <= 0):
            i = int(np.argmax(np.diff(t) <= 0))
            raise DesignError(f"sample times must increase strictly; sample {i + 1} "
                              f"({t[i + 1]:g} s) follows {t[i]:g} s", "rotation.sample_times")
        if period is not None:
            period = _positive("rotation.period", period, "s")
            end = t[0] + period
            if t[-1] > end * (1 + 1e-12) + 1e-12:
                raise DesignError(f"the last sample time {t[-1]:g} s lies beyond one period "
                                  f"({end:g} s)", "rotation.sample_times")
            if t[-1] < end - 1e-9 * max(1.0, period):
                t = np.append(t, end)
                y = np.vstack([y, y[:1]])
            else:
                t[-1] = end
        gap = np.abs(y[-1] - y[0])
        if np.any(gap > 1e-9 * max(1.0, float(np.abs(y).max()))):
            raise DesignError(
                f"the samples must close (a periodic law): first angle "
                f"{_D(y[0, 0]):.6g} deg, last {_D(y[-1, 0]):.6g} deg; add the closing sample "
                f"or set rotation.period", "rotation.sample_angles")
        y[-1] = y[0]
        self.period = float(t[-1] - t[0])
        self.times, self.samples = t, y
        self._t_start = float(t[0])
        self._spline = CubicSpline(t, y, bc_type="periodic", axis=0)
        self._c = np.ascontiguousarray(self._spline.c)   # (4, n-1, k): highest power first
        dt = np.diff(t)
        self._step = float(dt[0]) if np.allclose(dt, dt[0], rtol=1e-12, atol=0) else 0.0


    @classmethod
    def from_design(cls, design: "Design") -> "Tabulated":
        r = design.rotation
        return cls(r.sample_times, r.sample_angles, r.period, (r.axis,))

    def _evaluate(self, t):
        return run_kernel(spline_law, t, len(self.axes), self.times, self._c,
                          self._t_start, self.period, self._step)

    def breakpoints(self):
        return self.times - self._t_start

    def swing(self):
        # extremes: knots, and the zeros of the derivative inside each cubic piece
        c3, c2, c1 = 3 * self._c[0], 2 * self._c[1], self._c[2]
        h = np.diff(self.times)[:, None]
        cand = [np.zeros_like(c1), np.broadcast_to(h, c1.shape)]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            # roots of c3 d^2 + c2 d + c1, in the cancellation-free form
            disc = np.sqrt(np.maximum(c2 * c2 - 4 * c3 * c1, 0.0))
            q = -0.5 * (c2 + np.where(c2 >= 0, disc, -disc))
            for r in (q / c3, c1 / q):
                cand.append(np.clip(np.nan_to_num(r, nan=0.0, posinf=0.0, neginf=0.0),
                                    0.0, h))
        vals = [((self._c[0] * d + self._c[1]) * d + self._c[2]) * d + self._c[3]
                for d in cand]
        v = np.stack(vals)                         # (4, n-1, k)
        return np.stack([v.min(axis=(0, 1)), v.max(axis=(0, 1))], axis=1)

    def time_scales(self):
        # the period, and each spline piece between samples (at least a step and a sample)
        return [("rotation.period", self.period, "cycle"),
                ("rotation.sample_times", float(np.min(np.diff(self.times))), "dwell")]

    def describe(self) -> str:
        sw = self.swing()
        return (f"tabulated, {len(self.times)} samples (periodic cubic spline), period "
                f"{self.period:.4g} s, swing " + ", ".join(
                    f"{a} {_D(lo):.4g}..{_D(hi):.4g} deg" for a, (lo, hi) in
                    zip(self.axes, sw)))

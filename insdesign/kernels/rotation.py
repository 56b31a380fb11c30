"""The compiled rotation laws: the piecewise laws of :mod:`insdesign.models.rotation`
evaluated at each time, one implementation per law (the laws and their formulas are
stated with their classes).

Each kernel ``kernel(t, *params, angle, rate, acceleration)`` fills the three output
arrays ``(n_axes, t.size)``; :func:`insdesign.models.rotation.base.run_kernel` calls it.
"""

from __future__ import annotations

import math

from insdesign.kernels.policy import jit

__all__ = ["lagged_law", "trapezoid_law", "indexing_law", "indexing_ramp_law", "spline_law"]


# ------------------------------------------------------------------ reversing laws

@jit
def lagged_law(t, half, w, tau, rho, low, delta, ang, rate, acc):  # pragma: no cover
    """The lagged law's periodic steady state at each time (see
    :class:`insdesign.models.rotation.reversing.LaggedReversing`)."""
    g = w + rho
    for i in range(t.size):
        k = math.floor(t[i] / half)
        s = t[i] - k * half
        sign = 1.0 - 2.0 * (k - 2.0 * math.floor(0.5 * k))
        e = math.exp(-s / tau)
        start = low + delta if sign < 0 else low
        ang[0, i] = start + sign * (w * s - g * tau * (1.0 - e))
        rate[0, i] = sign * (w - g * e)
        acc[0, i] = sign * (g / tau) * e


@jit
def trapezoid_law(t, half, a, v, S, ta, ang, rate, acc):  # pragma: no cover - compiled
    """The trapezoidal-rate law at each time (see
    :class:`insdesign.models.rotation.reversing.TrapezoidalReversing`)."""
    for i in range(t.size):
        k = math.floor(t[i] / half)
        s = t[i] - k * half
        sign = 1.0 - 2.0 * (k - 2.0 * math.floor(0.5 * k))
        r = half - s
        if s < ta:
            p, q, c = 0.5 * a * s * s, a * s, a
        elif r < ta:
            p, q, c = S - 0.5 * a * r * r, a * r, -a
        else:
            p, q, c = 0.5 * v * ta + v * (s - ta), v, 0.0
        ang[0, i] = p if sign > 0 else S - p
        rate[0, i] = sign * q
        acc[0, i] = sign * c



# ------------------------------------------------------------------ indexing

@jit
def indexing_law(t, P, t0, trot, turn, axk, start, net, ang, rate, acc):  # pragma: no cover
    """The indexing law at each time (see
    :class:`insdesign.models.rotation.indexing.Indexing`)."""
    n = t0.size
    nax = start.shape[1]
    for i in range(t.size):
        cyc = math.floor(t[i] / P)
        tau = t[i] - cyc * P
        lo, hi = 0, n                      # last row with t0 <= tau
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if t0[mid] <= tau:
                lo = mid
            else:
                hi = mid
        k = lo
        s = tau - t0[k]
        for a in range(nax):
            ang[a, i] = start[k, a] + cyc * net[a]
            rate[a, i] = 0.0
            acc[a, i] = 0.0
        a = axk[k]
        if s < trot[k]:
            u = s / trot[k]
            th = 2.0 * math.pi * u
            ang[a, i] += turn[k] * (u - math.sin(th) / (2.0 * math.pi))
            rate[a, i] = turn[k] / trot[k] * (1.0 - math.cos(th))
            acc[a, i] = turn[k] / (trot[k] * trot[k]) * 2.0 * math.pi * math.sin(th)
        else:
            ang[a, i] += turn[k]


@jit
def indexing_ramp_law(t, P, t0, trot, turn, axk, start, net, dur, tau, ang, rate,
                      acc):  # pragma: no cover
    """The indexing law with constant-rate turns smoothed by a zero-phase first-order
    filter of time constant ``tau`` (see
    :class:`insdesign.models.rotation.indexing.Indexing`)."""
    n = t0.size
    nax = start.shape[1]
    for i in range(t.size):
        cyc = math.floor(t[i] / P)
        tt = t[i] - cyc * P
        lo, hi = 0, n
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if t0[mid] <= tt:
                lo = mid
            else:
                hi = mid
        k = lo
        s = tt - t0[k]
        for a in range(nax):
            ang[a, i] = start[k, a] + cyc * net[a]
            rate[a, i] = 0.0
            acc[a, i] = 0.0
        # this row's turn: W [R(s) - R(s - T)], R the ramp filtered by the kernel
        # exp(-|u|/tau)/(2 tau): R(x) = x + tau/2 e^(-x/tau) (x >= 0), tau/2 e^(x/tau)
        a = axk[k]
        w = turn[k] / trot[k]
        for j in range(2):
            x = s - j * trot[k]
            sg = 1.0 - 2.0 * j
            if x >= 0.0:
                e = math.exp(-x / tau)
                ang[a, i] += sg * w * (x + 0.5 * tau * e)
                rate[a, i] += sg * w * (1.0 - 0.5 * e)
            else:
                e = math.exp(x / tau)
                ang[a, i] += sg * w * 0.5 * tau * e
                rate[a, i] += sg * w * 0.5 * e
            acc[a, i] += sg * w * e / (2.0 * tau)
        # the next row's turn begins before its start (the filter is zero-phase)
        kn = (k + 1) % n
        x = s - dur[k]
        e = math.exp(x / tau)
        wn = turn[kn] / trot[kn]
        b = axk[kn]
        ang[b, i] += wn * 0.5 * tau * e
        rate[b, i] += wn * 0.5 * e
        acc[b, i] += wn * e / (2.0 * tau)



# ------------------------------------------------------------------ tabulated

@jit
def spline_law(t, x, c, t_start, P, step, ang, rate, acc):  # pragma: no cover - compiled
    """Horner's rule on the periodic spline's piece at each time (see
    :class:`insdesign.models.rotation.tabulated.Tabulated`)."""
    n = x.size
    nax = c.shape[2]
    for i in range(t.size):
        tau = t[i] - t_start
        tau = t_start + (tau - math.floor(tau / P) * P)
        if step > 0.0:                     # uniform knots: the interval directly
            lo = min(max(int((tau - t_start) / step), 0), n - 2)
            if x[lo] > tau and lo > 0:
                lo -= 1
            elif lo < n - 2 and x[lo + 1] <= tau:
                lo += 1
        else:
            lo, hi = 0, n - 1
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if x[mid] <= tau:
                    lo = mid
                else:
                    hi = mid
        d = tau - x[lo]
        for a in range(nax):
            c3, c2, c1, c0 = c[0, lo, a], c[1, lo, a], c[2, lo, a], c[3, lo, a]
            ang[a, i] = ((c3 * d + c2) * d + c1) * d + c0
            rate[a, i] = (3.0 * c3 * d + 2.0 * c2) * d + c1
            acc[a, i] = 6.0 * c3 * d + 2.0 * c2

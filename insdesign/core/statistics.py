"""Statistics of position errors: radii of 2-D Gaussians (CEP) and intervals of samples.

Pure functions of numpy arrays (numpy and scipy only), in SI units; the analyses
(:mod:`insdesign.analyses.covariance`, :mod:`insdesign.analyses.budget`,
:mod:`insdesign.analyses.montecarlo`, the optimiser's objective) call them.

Radius of a zero-mean 2-D Gaussian
----------------------------------
With ``s1 >= s2`` the principal sigmas of the horizontal covariance (the square roots of
its eigenvalues), the probability inside the radius ``R`` is the one-dimensional integral

``P(|r| <= R) = int_{-pi/2}^{pi/2} phi(R sin v / s1) / s1 erf(R cos v / (s2 sqrt 2))
R cos v dv``

(condition on the component along the major axis, ``x1 = R sin v``: the minor one must
then lie within ``+-R cos v``; ``phi`` is the standard normal density). It is the
elliptical-normal coverage of Harter (1960), evaluated here by 64-point Gauss-Legendre
quadrature, and the radius with ``P = p`` is found by bisection (:func:`_cep_exact`).
The closed forms at the two ends bracket it:

* circular (``s1 = s2 = sigma``, a Rayleigh radius): ``R = sigma sqrt(-2 ln(1 - p))``;
  the CEP (``p = 1/2``) is ``sigma sqrt(2 ln 2) = 1.17741 sigma``;
* degenerate (``s2 = 0``, a 1-D normal): ``R = s1 Phi^-1((1 + p) / 2)``; the CEP is
  ``s1 Phi^-1(3/4) = 0.67449 s1``.

The CEP is this radius at ``p = 1/2``, computed exactly (not by the ``0.59 (s1 + s2)``
rule of thumb): :func:`cep_from_covariance` tabulates it once against ``s2 / s1`` and
interpolates (relative error below 1e-6); :func:`radius_of_probability` solves any ``p``.

Intervals of a sample
---------------------
:func:`percentile_interval`: the ``p``-percentile of ``n`` independent samples and its
distribution-free confidence interval ``[x_(r), x_(s)]`` between two order statistics:
the number ``K`` of samples below the true percentile is ``Binomial(n, p)``, so
``P(x_(r) <= x_p < x_(s)) = P(r <= K <= s - 1)`` whatever the distribution (the classical
order-statistic interval of a quantile, e.g. Conover, *Practical Nonparametric
Statistics*). :func:`rms_interval`: the root mean square and the normal-approximation
interval of the mean of ``x^2``, ``mean +- z se`` with ``z = Phi^-1(1/2 + confidence/2)``
and ``se`` the sample standard error.

References
----------
H. L. Harter, "Circular error probabilities", *Journal of the American Statistical
Association* 55 (292), 723-731, 1960.
W. J. Conover, *Practical Nonparametric Statistics*, 3rd ed., Wiley, 1999.

Examples
--------
>>> import numpy as np
>>> from insdesign.core.statistics import cep_from_covariance
>>> round(float(cep_from_covariance(np.eye(2))), 5)     # sqrt(2 ln 2)
1.17741
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import erf

from insdesign.core.errors import ArgumentError

__all__ = ["cep_from_covariance", "radius_of_probability", "percentile_interval",
           "rms_interval", "CONFIDENCE"]

#: Default confidence of the intervals of sample statistics (the nonlinear Monte Carlo's).
CONFIDENCE = 0.95


# ============================================================== radii of 2-D Gaussians

def cep_from_covariance(P2: ArrayLike, exact: bool = False) -> NDArray:
    """Circular error probable [m] of zero-mean 2-D Gaussians.

    ``CEP = s1 c(s2 / s1)`` with ``s1 >= s2`` the principal sigmas; ``c`` is computed exactly
    (:func:`_cep_exact`) on a grid of 2001 ratios once and interpolated (relative error below
    1e-6; ``exact=True`` solves every case directly).

    Parameters
    ----------
    P2 : array_like (..., 2, 2)
        Horizontal covariances [m^2].
    exact : bool
        Solve every covariance by quadrature and bisection instead of interpolating.

    Returns
    -------
    ndarray (...)
        The radius ``R`` with ``P(|r| <= R) = 0.5``. Limits: ``1.17741 sigma`` for a
        circular distribution, ``0.67449 sigma_1`` for a degenerate (1-D) one.
    """
    P2 = np.asarray(P2, float)
    ev = np.linalg.eigvalsh(0.5 * (P2 + np.swapaxes(P2, -1, -2)))
    s1 = np.sqrt(np.maximum(ev[..., 1], 0.0))
    s2 = np.sqrt(np.maximum(ev[..., 0], 0.0))
    if exact:
        return _cep_exact(s1, s2)
    rho_grid, c_grid = _cep_table()
    rho = np.where(s1 > 0, s2 / np.where(s1 > 0, s1, 1.0), 0.0)
    return s1 * np.interp(rho, rho_grid, c_grid)


@functools.lru_cache(maxsize=1)
def _cep_table() -> tuple[NDArray, NDArray]:
    """The CEP of unit major sigma at 2001 ratios ``s2 / s1`` in [0, 1]."""
    rho = np.linspace(0.0, 1.0, 2001)
    return rho, _cep_exact(np.ones_like(rho), rho, tol=1e-12)


def radius_of_probability(P2: ArrayLike, p: float) -> NDArray:
    """The radius [m] that holds probability ``p`` of zero-mean 2-D Gaussians (``p = 0.5``:
    the CEP; ``0.95``: the 95 % circle), exactly (:func:`_cep_exact`).

    Parameters
    ----------
    P2 : array_like (..., 2, 2)
        Horizontal covariances [m^2].
    p : float
        Probability, in (0, 1).

    Returns
    -------
    ndarray (...)
        The radius ``R`` with ``P(|r| <= R) = p``.
    """
    if not 0.0 < p < 1.0:
        raise ArgumentError(f"p must be a probability in (0, 1), got {p!r}")
    P2 = np.asarray(P2, float)
    ev = np.linalg.eigvalsh(0.5 * (P2 + np.swapaxes(P2, -1, -2)))
    return _cep_exact(np.sqrt(np.maximum(ev[..., 1], 0.0)),
                      np.sqrt(np.maximum(ev[..., 0], 0.0)), p=p)


def _cep_exact(s1: NDArray, s2: NDArray, nodes: int = 64, tol: float = 1e-10,
               p: float = 0.5) -> NDArray:
    """CEP by quadrature and bisection for principal sigmas ``s1 >= s2 >= 0`` (the
    integral of the module docstring).

    Parameters
    ----------
    s1, s2 : ndarray
        Principal sigmas [m].
    nodes : int
        Gauss-Legendre nodes of the quadrature.
    tol : float
        Relative width at which the bisection stops.
    p : float
        The probability the radius holds (0.5 for the CEP).

    Returns
    -------
    ndarray (...)
        The radius ``R`` with ``P(|r| <= R) = p``. Limits (``p = 0.5``): ``1.17741 sigma``
        for a circular distribution, ``0.67449 sigma_1`` for a degenerate (1-D) one; in
        general ``sigma sqrt(-2 ln(1 - p))`` and ``sigma_1 Phi^-1((1 + p) / 2)``, which
        bracket the bisection.
    """
    s1 = np.asarray(s1, float)
    s2 = np.asarray(s2, float)
    x, w = np.polynomial.legendre.leggauss(nodes)
    v = 0.5 * math.pi * x
    w = 0.5 * math.pi * w
    sv, cv = np.sin(v), np.cos(v)
    safe1 = np.where(s1 > 0, s1, 1.0)[..., None]
    safe2 = np.where(s2 > 0, s2, 1.0)[..., None]

    def prob(R):
        Rr = R[..., None]
        g = np.exp(-0.5 * (Rr * sv / safe1) ** 2) / (math.sqrt(2 * math.pi) * safe1)
        e = np.where(s2[..., None] > 0, erf(Rr * cv / (safe2 * math.sqrt(2))), 1.0)
        return np.sum(w * g * e * Rr * cv, axis=-1)

    if p == 0.5:
        lo, hi = 0.67 * s1, 1.18 * s1 + 1e-300
    else:
        from scipy.special import ndtri
        lo = 0.999 * float(ndtri(0.5 * (1.0 + p))) * s1
        hi = 1.001 * math.sqrt(-2.0 * math.log1p(-p)) * s1 + 1e-300
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        below = prob(mid) < p
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
        if np.all(hi - lo <= tol * np.maximum(hi, 1e-300)):
            break
    return np.where(s1 > 0, 0.5 * (lo + hi), 0.0)


# ============================================================== intervals of a sample

def percentile_interval(x: ArrayLike, p: float, confidence: float = CONFIDENCE
                        ) -> dict:
    """The ``p``-percentile of a sample and its distribution-free confidence interval.

    The interval is ``[x_(r), x_(s)]`` (order statistics, 1-based) with ``r`` the largest
    and ``s`` the smallest index such that ``P(r <= K <= s - 1) >= confidence`` for
    ``K ~ Binomial(n, p)``, split evenly between the tails; an end that the sample cannot
    reach is infinite (too few runs).

    Parameters
    ----------
    x : array_like
        The sample (any shape; flattened).
    p : float
        The percentile, in (0, 1).
    confidence : float
        The interval's confidence.

    Returns
    -------
    dict
        ``value`` (the sample percentile, linear interpolation), ``low``, ``high``,
        ``coverage`` (the interval's exact coverage), ``p``, ``n``, ``confidence``.
    """
    from scipy.stats import binom
    x = np.sort(np.asarray(x, float).ravel())
    n = x.size
    if n < 1:
        raise ArgumentError("percentile_interval needs at least one sample")
    a = 1.0 - confidence
    r = int(binom.ppf(a / 2, n, p))              # F(r - 1) < a/2
    s = int(binom.ppf(1 - a / 2, n, p)) + 1      # F(s - 1) >= 1 - a/2
    low = x[r - 1] if r >= 1 else -math.inf
    high = x[s - 1] if s <= n else math.inf
    cover = float(binom.cdf(min(s, n + 1) - 1, n, p) - binom.cdf(max(r, 1) - 1, n, p)) \
        if r >= 1 else float(binom.cdf(min(s, n + 1) - 1, n, p))
    return {"value": float(np.quantile(x, p)), "low": float(low), "high": float(high),
            "coverage": cover, "p": p, "n": n, "confidence": confidence}


def rms_interval(x: ArrayLike, confidence: float = CONFIDENCE) -> dict:
    """The root mean square of a sample and its normal-approximation interval.

    ``sqrt(m)`` with ``m`` the mean of ``x^2``, and the interval
    ``[sqrt(max(m - z se, 0)), sqrt(m + z se)]`` with ``se`` the standard error of that
    mean (infinite for one sample) and ``z = Phi^-1(1/2 + confidence / 2)``.

    Parameters
    ----------
    x : array_like
        The sample, e.g. the final horizontal errors of Monte Carlo runs [m].
    confidence : float
        The interval's confidence.

    Returns
    -------
    dict
        ``value``, ``low``, ``high`` (in the unit of ``x``) and ``confidence``.
    """
    from scipy.special import ndtri
    r2 = np.asarray(x, float) ** 2
    z = float(ndtri(0.5 + confidence / 2))
    m, se = float(r2.mean()), float(r2.std(ddof=1) / math.sqrt(r2.size)) \
        if r2.size > 1 else math.inf
    return {"value": math.sqrt(m), "low": math.sqrt(max(m - z * se, 0.0)),
            "high": math.sqrt(m + z * se), "confidence": confidence}

"""Allan deviation of the sensor-noise model, and the datasheet relations (IEEE Std 952).

A gyro or accelerometer datasheet gives its noise as points of the Allan deviation
``sigma_A(tau)`` of the sensor's output (a rate [rad/s] or a specific force [m/s^2])
averaged over ``tau``. The terms of the model of :mod:`insdesign.models.imu.spec` have closed-form
Allan variances (IEEE Std 952-1997, annex C; the founding paper does not model them), which
add because the terms are independent::

    white noise (ARW / VRW) N     sigma_A^2 = N^2 / tau                        slope -1/2
    rate random walk K            sigma_A^2 = K^2 tau / 3                      slope +1/2
    Gauss-Markov (sigma, T)       sigma_A^2 = (2 sigma^2 T / tau)
                                              [1 - T / (2 tau) (3 - 4 e^{-tau/T} + e^{-2 tau/T})]
    flicker (bias instability) B  sigma_A^2 = (2 ln 2 / pi) B^2                slope 0

So ``N`` is ``sigma_A`` read at ``tau = 1`` (in ``deg/sqrt(h)``: at ``tau = 1 h``, in
``deg/h``) on the -1/2 line, and ``K`` is ``sigma_A`` read at ``tau = 3`` on the +1/2 line.

Bias instability: the convention of this package
------------------------------------------------
A datasheet's "bias instability" is the **floor** (minimum) of its Allan deviation, at the
averaging time ``tau_floor`` where it is reached; for the flicker-noise model of IEEE Std 952
the floor is ``sqrt(2 ln 2 / pi) B = 0.6643 B`` (:data:`FLICKER_FLOOR`, a datasheet that
quotes ``B`` itself has a floor of ``0.664 B``). The error model has no flicker noise (it
is not a finite-state process); it represents the bias instability by a first-order
Gauss-Markov bias whose own Allan deviation peaks at the floor: a Gauss-Markov
``(sigma, T)`` has its maximum ``0.6174 sigma`` (:data:`GM_PEAK`) at ``tau = 1.8926 T``
(:data:`GM_PEAK_TAU`), so (:func:`gauss_markov_from_floor`)::

    T = tau_floor / 1.8926,     sigma = floor / 0.6174

and back (:func:`floor_of_gauss_markov`). Near the floor the Gauss-Markov and the flicker
curves agree; far from it the Gauss-Markov curve falls as ``tau^-1/2`` (long ``tau``) and
as ``tau^+1/2`` (short ``tau``), where a real flicker floor stays flat. The model curve of a
spec (:func:`triad_allan`) is the sum of its white, Gauss-Markov and rate-random-walk terms.

The plot of the model curves is :func:`insdesign.presentation.allan.plot_allan`. The
estimator (:func:`overlapping_adev`) is the overlapping Allan deviation of rate
samples; the tests check it against ``allantools`` and the closed forms against the
product's own simulated sensor output (:mod:`insdesign.models.imu.errors`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core.errors import ArgumentError

__all__ = ["FLICKER_FLOOR", "GM_PEAK", "GM_PEAK_TAU", "avar_white", "avar_rate_random_walk",
           "avar_gauss_markov", "gauss_markov_from_floor", "floor_of_gauss_markov",
           "TriadAllan", "triad_allan", "imu_allan", "overlapping_adev"]

#: Allan floor of flicker (bias-instability) noise per unit of its coefficient ``B``:
#: ``sqrt(2 ln 2 / pi)`` (IEEE Std 952).
FLICKER_FLOOR = math.sqrt(2.0 * math.log(2.0) / math.pi)
#: Averaging time of the maximum of a Gauss-Markov Allan deviation, in correlation times.
GM_PEAK_TAU = 1.8926178354517893
#: That maximum, in units of the Gauss-Markov sigma.
GM_PEAK = 0.6173642831444415


def avar_white(N: ArrayLike, tau: ArrayLike) -> NDArray:
    """Allan variance of white rate noise of density ``N`` (ARW [rad/sqrt(s)], VRW
    [m/s/sqrt(s)]) at averaging times ``tau`` [s]: ``N^2 / tau``."""
    return np.asarray(N, float) ** 2 / np.asarray(tau, float)


def avar_rate_random_walk(K: ArrayLike, tau: ArrayLike) -> NDArray:
    """Allan variance of a rate random walk of density ``K`` [rad/s/sqrt(s) or
    m/s^2/sqrt(s)] at ``tau`` [s]: ``K^2 tau / 3``."""
    return np.asarray(K, float) ** 2 * np.asarray(tau, float) / 3.0


def avar_gauss_markov(sigma: ArrayLike, T: ArrayLike, tau: ArrayLike) -> NDArray:
    """Allan variance of a first-order Gauss-Markov bias of standard deviation ``sigma``
    and correlation time ``T`` [s] at ``tau`` [s] (IEEE Std 952, annex C)::

        (2 sigma^2 T / tau) [1 - T / (2 tau) (3 - 4 e^{-tau/T} + e^{-2 tau/T})]

    (a series for ``tau << T``, where it is ``(2 sigma^2 / T) tau / 3``: a random walk).
    """
    sigma, T, tau = np.broadcast_arrays(np.asarray(sigma, float), np.asarray(T, float),
                                        np.asarray(tau, float))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        x = tau / T
        # 1 - (3 - 4 e^-x + e^-2x) / (2x) with the cancellation avoided for small x
        big = 1.0 + (4.0 * np.expm1(-x) - np.expm1(-2.0 * x)) / (2.0 * x)
        small = x ** 2 / 3.0 - x ** 3 / 4.0 + 7.0 * x ** 4 / 60.0
        br = np.where(x < 1e-3, small, big)
        out = 2.0 * sigma ** 2 * T / tau * br
    return np.where((sigma == 0) | ~np.isfinite(T), 0.0, out)


def gauss_markov_from_floor(floor: ArrayLike, tau_floor: ArrayLike
                            ) -> tuple[NDArray, NDArray]:
    """The Gauss-Markov bias ``(sigma, T)`` whose Allan deviation peaks at a datasheet
    bias instability: ``floor`` [rad/s or m/s^2] at ``tau_floor`` [s].

    ``T = tau_floor / GM_PEAK_TAU``, ``sigma = floor / GM_PEAK`` (see the module
    docstring). A zero floor gives ``sigma = 0``.
    """
    floor = np.asarray(floor, float)
    tau_floor = np.asarray(tau_floor, float)
    if np.any(floor < 0) or not np.all(np.isfinite(floor)):
        raise ArgumentError(f"an Allan floor must be >= 0 and finite, got {floor}")
    if np.any(tau_floor <= 0) or not np.all(np.isfinite(tau_floor)):
        raise ArgumentError(f"the averaging time of an Allan floor must be > 0 s and "
                            f"finite, got {tau_floor} s")
    return floor / GM_PEAK, tau_floor / GM_PEAK_TAU


def floor_of_gauss_markov(sigma: ArrayLike, T: ArrayLike) -> tuple[NDArray, NDArray]:
    """The Allan peak ``(value, tau)`` of a Gauss-Markov bias ``(sigma, T)``: the
    datasheet bias instability it stands for (the inverse of
    :func:`gauss_markov_from_floor`)."""
    return np.asarray(sigma, float) * GM_PEAK, np.asarray(T, float) * GM_PEAK_TAU


@dataclass(frozen=True)
class TriadAllan:
    """The noise terms of one sensor triad that shape its Allan deviation, SI, per axis.

    Attributes
    ----------
    sensor : str
        ``"gyro"`` (rates, rad/s) or ``"accel"`` (specific force, m/s^2).
    white : ndarray (3,)
        White-noise density ``N`` (ARW [rad/sqrt(s)] or VRW [m/s/sqrt(s)]).
    gm_sigma, gm_tau : ndarray (3,)
        Gauss-Markov bias sigma and correlation time [s].
    rrw : ndarray (3,)
        Rate random walk density ``K``.
    """

    sensor: str
    white: NDArray
    gm_sigma: NDArray
    gm_tau: NDArray
    rrw: NDArray

    def avar(self, tau: ArrayLike) -> NDArray:
        """Allan variance (3, len(tau)) of each axis at ``tau`` [s]: the sum of the terms."""
        tau = np.atleast_1d(np.asarray(tau, float))
        if np.any(tau <= 0):
            raise ArgumentError(f"averaging times tau must be > 0 s, got {tau.min():g} s")
        col = lambda v: np.asarray(v, float)[:, None]  # noqa: E731
        return (avar_white(col(self.white), tau) + avar_rate_random_walk(col(self.rrw), tau)
                + avar_gauss_markov(col(self.gm_sigma), col(self.gm_tau), tau))

    def adev(self, tau: ArrayLike) -> NDArray:
        """Allan deviation (3, len(tau)) at ``tau`` [s] (SI)."""
        return np.sqrt(self.avar(tau))

    def asymptotes(self, tau: ArrayLike) -> dict[str, NDArray]:
        """Each term's own Allan deviation (3, len(tau)): ``"white"`` (``N /
        sqrt(tau)``), ``"gauss-markov"`` and ``"rrw"`` (``K sqrt(tau / 3)``)."""
        tau = np.atleast_1d(np.asarray(tau, float))
        col = lambda v: np.asarray(v, float)[:, None]  # noqa: E731
        return {"white": np.sqrt(avar_white(col(self.white), tau)),
                "gauss-markov": np.sqrt(avar_gauss_markov(col(self.gm_sigma),
                                                          col(self.gm_tau), tau)),
                "rrw": np.sqrt(avar_rate_random_walk(col(self.rrw), tau))}

    def floor(self) -> tuple[NDArray, NDArray]:
        """The Gauss-Markov peak ``(value, tau)`` (3,) of each axis: the datasheet bias
        instability the model stands for (:func:`floor_of_gauss_markov`)."""
        return floor_of_gauss_markov(self.gm_sigma, self.gm_tau)

    def minimum(self, tau: ArrayLike | None = None) -> tuple[NDArray, NDArray]:
        """The minimum ``(value, tau)`` (3,) of the whole model curve of each axis, on a
        log grid of ``tau`` (default 0.01 s .. 1e7 s, 50 points a decade)."""
        tau = np.logspace(-2, 7, 451) if tau is None else np.asarray(tau, float)
        a = self.adev(tau)
        i = np.argmin(a, axis=1)
        return a[np.arange(3), i], tau[i]




def triad_allan(spec, sensor: str) -> TriadAllan:
    """The :class:`TriadAllan` of ``spec.gyro`` or ``spec.accel`` of an
    :class:`~insdesign.models.imu.spec.ImuSpec` (``sensor`` ``"gyro"`` or ``"accel"``)."""
    if sensor not in ("gyro", "accel"):
        raise ArgumentError(f"sensor must be 'gyro' or 'accel', got {sensor!r}")
    t = getattr(spec, sensor)
    return TriadAllan(sensor, np.asarray(t.noise_density, float),
                      np.asarray(t.bias_instability, float),
                      np.asarray(t.bias_correlation_time, float),
                      np.asarray(t.rate_random_walk, float))


def imu_allan(spec) -> dict[str, TriadAllan]:
    """Both triads of an :class:`~insdesign.models.imu.spec.ImuSpec`:
    ``{"gyro": ..., "accel": ...}``."""
    return {s: triad_allan(spec, s) for s in ("gyro", "accel")}


def overlapping_adev(rate: ArrayLike, dt: float, m: ArrayLike) -> NDArray:
    """Overlapping Allan deviation of rate samples at ``tau = m dt``.

    ``sigma^2(m) = sum_k (X_{k+2m} - 2 X_{k+m} + X_k)^2 / (2 tau^2 (n - 2m))`` with
    ``X`` the running integral (phase) of ``rate`` (IEEE Std 952, the overlapping
    estimator), for samples ``rate`` (n,) or (n, k) of step ``dt`` [s].

    Returns
    -------
    ndarray (len(m),) or (len(m), k)
    """
    y = np.asarray(rate, float)
    X = np.concatenate([np.zeros((1,) + y.shape[1:]), np.cumsum(y, axis=0) * dt])
    n = y.shape[0]
    out = []
    for mi in np.atleast_1d(np.asarray(m, int)):
        if mi < 1 or 2 * mi >= n:
            raise ArgumentError(f"averaging factor m must be in 1..{(n - 1) // 2}, got {mi}")
        d = X[2 * mi:] - 2.0 * X[mi:-mi] + X[:-2 * mi]
        tau = mi * dt
        out.append(np.sqrt(np.sum(d * d, axis=0) / (2.0 * tau * tau * d.shape[0])))
    return np.array(out)

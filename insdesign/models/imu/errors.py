"""Sensor-error injection: one realisation of the IMU's and the angle sensor's errors
(:class:`ImuErrors`), added to the error-free increments of
:mod:`insdesign.models.imu.synthesis`.

Errors (:class:`ImuErrors`)
---------------------------
Each triad's measured increment (the model of :mod:`insdesign.models.imu.spec`) is::

    y = (I + diag(k) + M) x + diag(k_a) |x| + h (b + b_gm + b_rw) + w

with ``b_gm`` a first-order Gauss-Markov process (exact discrete AR(1) on a grid of
``min(GM_STEP, tau / 100)``, linear in between: its change over a grid step is below
15 % of sigma), ``b_rw`` a rate random walk of density ``K`` (exact Gaussian increments
``K sqrt(step)`` on the same grid, linear in between, from ``b_rw(0)``; the linear
interpolation leaves out the Brownian bridge between grid points, whose Allan variance at
``tau`` of one grid step is below ``K^2 tau / 3``, the term's own), and ``w`` white
noise of variance ``density^2 h`` (standard normals drawn
as float32). Both are drawn in bounded chunks that continue one generator per process
(:class:`ErrorStream`), so a seed gives the same draws whatever the chunk size. The
turntable angle sensor reads ``angle + bias + noise``; the mechanisation uses it only in
``D = A C`` (eq. 3).

The row-by-row arithmetic is compiled: :func:`insdesign.kernels.imu.apply_errors` and the
AR(1) recursion :func:`insdesign.kernels.imu.ar1_continue`.

Streaming
---------
:class:`ErrorStream` takes a mission in consecutive chunks
(:func:`insdesign.analyses.simulation.simulate` feeds it
:data:`insdesign.analyses.simulation.CHUNK_STEPS` steps at a time), so that memory does not
grow with the mission; its measurements are bit for bit those of :meth:`ImuErrors.apply`
on the whole mission at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core.errors import ArgumentError
from insdesign.kernels.imu import apply_errors, ar1_continue

#: Longest grid step of the Gauss-Markov bias processes [s] (also at most tau / 100);
#: the bias is linear between grid points.
GM_STEP = 1.0


def _vec3(x, name):
    a = np.broadcast_to(np.asarray(x, float), (3,)).copy()
    if not np.all(np.isfinite(a)):
        raise ArgumentError(f"{name} must be finite, got {a}")
    return a


@dataclass
class ImuErrors:
    """One realisation of the IMU and angle-sensor errors, SI units, sensor axes x y z.

    Constant terms are given values (for example from :meth:`from_spec`, drawn once);
    random-process terms are intensities, drawn step by step by :meth:`apply`.

    Attributes
    ----------
    gyro_bias : (3,) [rad/s];  accel_bias : (3,) [m/s^2]
    gyro_scale_factor, accel_scale_factor : (3,) [-]
    gyro_asymmetry : (3,) [-]  scale-factor asymmetry ``k_a |x|``
    gyro_misalignment, accel_misalignment : (3, 3) [rad], off-diagonal part ``M``
    gyro_noise, accel_noise : (3,) white-noise density [rad/sqrt(s)], [m/s/sqrt(s)]
    gyro_gm_sigma, accel_gm_sigma : (3,) Gauss-Markov sigma [rad/s], [m/s^2]
    gyro_gm_tau, accel_gm_tau : (3,) correlation times [s]
    gyro_rrw, accel_rrw : (3,) rate random walk density [rad/s/sqrt(s)], [m/s^2/sqrt(s)]
    angle_bias, angle_noise : (2,) angle-sensor bias and per-sample noise (inner, outer)
        [rad]
    gyro_gm_initial, accel_gm_initial : (3,) or None
        Value of the Gauss-Markov biases at t = 0 [rad/s], [m/s^2]; None draws it from
        the stationary distribution (as the rest of the process). An initial alignment
        that is correlated with the sensor errors needs it given.
    gyro_rw_initial, accel_rw_initial : (3,) or None
        Value of the rate random walks at t = 0 [rad/s], [m/s^2]; None is zero (the walk
        starts at switch-on; after an alignment it has walked for the alignment's time).
    seed : int or None
        Seed of the random draws (recorded in every output).
    """

    gyro_bias: NDArray = field(default_factory=lambda: np.zeros(3))
    accel_bias: NDArray = field(default_factory=lambda: np.zeros(3))
    gyro_scale_factor: NDArray = field(default_factory=lambda: np.zeros(3))
    accel_scale_factor: NDArray = field(default_factory=lambda: np.zeros(3))
    gyro_asymmetry: NDArray = field(default_factory=lambda: np.zeros(3))
    gyro_misalignment: NDArray = field(default_factory=lambda: np.zeros((3, 3)))
    accel_misalignment: NDArray = field(default_factory=lambda: np.zeros((3, 3)))
    gyro_noise: NDArray = field(default_factory=lambda: np.zeros(3))
    accel_noise: NDArray = field(default_factory=lambda: np.zeros(3))
    gyro_gm_sigma: NDArray = field(default_factory=lambda: np.zeros(3))
    accel_gm_sigma: NDArray = field(default_factory=lambda: np.zeros(3))
    gyro_gm_tau: NDArray = field(default_factory=lambda: np.full(3, 3600.0))
    accel_gm_tau: NDArray = field(default_factory=lambda: np.full(3, 3600.0))
    angle_bias: NDArray = field(default_factory=lambda: np.zeros(2))
    angle_noise: NDArray = field(default_factory=lambda: np.zeros(2))
    seed: int | None = None
    gyro_gm_initial: NDArray | None = None
    accel_gm_initial: NDArray | None = None
    gyro_rrw: NDArray = field(default_factory=lambda: np.zeros(3))
    accel_rrw: NDArray = field(default_factory=lambda: np.zeros(3))
    gyro_rw_initial: NDArray | None = None
    accel_rw_initial: NDArray | None = None

    def __post_init__(self):
        for f in fields(self):
            if f.name == "seed" or (f.name.endswith("_initial")
                                    and getattr(self, f.name) is None):
                continue
            v = np.asarray(getattr(self, f.name), float)
            shape = {"gyro_misalignment": (3, 3), "accel_misalignment": (3, 3),
                     "angle_bias": (2,), "angle_noise": (2,)}.get(f.name, (3,))
            try:
                v = np.broadcast_to(v, shape).astype(float).copy()
            except ValueError:
                raise ArgumentError(f"ImuErrors.{f.name} must have shape {shape} (or be a "
                                    f"scalar), got shape {v.shape}") from None
            if not np.all(np.isfinite(v)):
                raise ArgumentError(f"ImuErrors.{f.name} must be finite, got {v}")
            if f.name in ("gyro_misalignment", "accel_misalignment"):
                np.fill_diagonal(v, 0.0)
            if f.name.endswith(("noise", "sigma", "rrw")) and np.any(v < 0):
                raise ArgumentError(f"ImuErrors.{f.name} is a standard deviation/density and "
                                    f"must be >= 0, got {v}")
            if f.name.endswith("tau") and np.any(v <= 0):
                raise ArgumentError(f"ImuErrors.{f.name} is a correlation time in s and must be "
                                    f"> 0, got {v}")
            setattr(self, f.name, v)

    # ------------------------------------------------------------ constructors
    @classmethod
    def none(cls) -> "ImuErrors":
        """No errors at all."""
        return cls()

    @classmethod
    def constant(cls, gyro_bias_s: ArrayLike = (0, 0, 0),
                 accel_bias_s: ArrayLike = (0, 0, 0), **kw) -> "ImuErrors":
        """Given deterministic errors, e.g. ``ImuErrors.constant(gyro_bias_s=(b, 0, 0))``.

        Parameters
        ----------
        gyro_bias_s : (3,) [rad/s]
        accel_bias_s : (3,) [m/s^2]
        **kw
            Any other field of :class:`ImuErrors`.
        """
        return cls(gyro_bias=_vec3(gyro_bias_s, "gyro_bias_s"),
                   accel_bias=_vec3(accel_bias_s, "accel_bias_s"), **kw)

    @classmethod
    def from_spec(cls, spec, seed: int) -> "ImuErrors":
        """Draw one realisation of the constant errors of an :class:`ImuSpec` (1-sigma).

        Bias, scale factor, asymmetry, misalignment and the angle-sensor bias are drawn
        from zero-mean normal distributions with the spec's sigmas (misalignment: the
        two off-diagonal angles of each sensor's row, with that sensor's sigma); noise,
        Gauss-Markov and rate-random-walk intensities are copied. ``seed`` seeds
        ``numpy.random.default_rng``; :meth:`apply` continues from a generator derived
        from the same seed (streams ``[seed, 10 + i]`` white noise, ``[seed, 20 + i]``
        Gauss-Markov and ``[seed, 30 + i]`` rate random walk, i = 0 gyros, 1
        accelerometers; ``[seed, 2]`` angle sensor).
        """
        rng = np.random.default_rng([int(seed), 0])
        g, a = spec.gyro, spec.accel
        n3 = lambda s: rng.standard_normal(3) * s  # noqa: E731
        mis = lambda s: rng.standard_normal((3, 3)) * np.asarray(s)[:, None]  # noqa: E731
        return cls(gyro_bias=n3(g.bias), accel_bias=n3(a.bias),
                   gyro_scale_factor=n3(g.scale_factor),
                   accel_scale_factor=n3(a.scale_factor),
                   gyro_asymmetry=n3(g.scale_factor_asymmetry),
                   gyro_misalignment=mis(g.misalignment),
                   accel_misalignment=mis(a.misalignment),
                   gyro_noise=g.noise_density, accel_noise=a.noise_density,
                   gyro_gm_sigma=g.bias_instability, accel_gm_sigma=a.bias_instability,
                   gyro_gm_tau=g.bias_correlation_time, accel_gm_tau=a.bias_correlation_time,
                   angle_bias=rng.standard_normal(2) * spec.angle_sensor.bias,
                   angle_noise=spec.angle_sensor.noise, seed=int(seed),
                   gyro_rrw=g.rate_random_walk, accel_rrw=a.rate_random_walk)

    @classmethod
    def nominal(cls, spec, seed: int | None = None) -> "ImuErrors":
        """The nominal (signed, deterministic) constant errors of an :class:`ImuSpec`.

        For ``analysis.error_scenario = "nominal"``: bias, scale factor, asymmetry,
        misalignment and angle-sensor bias are taken as given, with their signs
        (``ImuSpec.from_design(design, signed=True)``); a misalignment value ``m_i`` of
        axis ``i`` is used for both of its angles (``M[i, j] = m_i``, ``j != i``). The
        random-process terms (ARW, VRW, RRW, Gauss-Markov, angle-sensor noise) have no sign
        and stay random processes of the given intensity, drawn with ``seed`` (needed
        only when one of them is non-zero).
        """
        g, a = spec.gyro, spec.accel
        mis = lambda m: np.repeat(np.asarray(m, float)[:, None], 3, axis=1)  # noqa: E731
        return cls(gyro_bias=g.bias, accel_bias=a.bias, gyro_scale_factor=g.scale_factor,
                   accel_scale_factor=a.scale_factor,
                   gyro_asymmetry=g.scale_factor_asymmetry,
                   gyro_misalignment=mis(g.misalignment),
                   accel_misalignment=mis(a.misalignment),
                   gyro_noise=g.noise_density, accel_noise=a.noise_density,
                   gyro_gm_sigma=g.bias_instability, accel_gm_sigma=a.bias_instability,
                   gyro_gm_tau=g.bias_correlation_time, accel_gm_tau=a.bias_correlation_time,
                   angle_bias=spec.angle_sensor.bias, angle_noise=spec.angle_sensor.noise,
                   seed=None if seed is None else int(seed),
                   gyro_rrw=g.rate_random_walk, accel_rrw=a.rate_random_walk)

    def with_seed(self, seed: int | None) -> "ImuErrors":
        return replace(self, seed=seed)

    # ------------------------------------------------------------ use
    @property
    def random(self) -> bool:
        """True if :meth:`apply` draws random numbers (noise, Gauss-Markov or rate random
        walk terms)."""
        return bool(np.any(self.gyro_noise) or np.any(self.accel_noise)
                    or np.any(self.gyro_gm_sigma) or np.any(self.accel_gm_sigma)
                    or np.any(self.gyro_rrw) or np.any(self.accel_rrw)
                    or np.any(self.angle_noise))

    def apply(self, dtheta: NDArray, dv: NDArray, dt: float
              ) -> tuple[NDArray, NDArray]:
        """Measured increments from the error-free ones (see the module docstring).

        The whole mission at once; :meth:`stream` gives the same measurements chunk by
        chunk.

        Parameters
        ----------
        dtheta, dv : ndarray (N, 3)
            Error-free increments [rad], [m/s].
        dt : float
            IMU step [s].
        """
        return self.stream(len(dtheta), dt).apply(dtheta, dv)

    def stream(self, n_steps: int, dt: float) -> "ErrorStream":
        """An :class:`ErrorStream` that injects these errors into a mission of ``n_steps``
        IMU steps of ``dt`` [s], fed in consecutive chunks."""
        if self.seed is None and self.random:
            raise ArgumentError("ImuErrors with noise, Gauss-Markov or rate random walk terms "
                                "needs a seed "
                                "(an int); set ImuErrors.seed or pass seed= to simulate()")
        return ErrorStream(self, int(n_steps), float(dt))

    def angle_readings(self, inner: NDArray, outer: NDArray | None, n_draw_seed: int = 2
                       ) -> tuple[NDArray, NDArray | None]:
        """Angle-sensor readings [rad] of the turntable angles (bias plus white noise)."""
        rng = None
        if np.any(self.angle_noise):
            if self.seed is None:
                raise ArgumentError("angle-sensor noise needs a seed (an int); set ImuErrors.seed")
            rng = np.random.default_rng([int(self.seed), n_draw_seed])
        res = []
        for i, a in enumerate((inner, outer)):
            if a is None:
                res.append(None)
                continue
            a = np.asarray(a, float) + self.angle_bias[i]
            if rng is not None and self.angle_noise[i] > 0:
                a = a + rng.standard_normal(a.shape) * self.angle_noise[i]
            res.append(a)
        return res[0], res[1]

    def summary(self) -> dict:
        """The realisation as a JSON-ready dict (SI)."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in d.items()}


class ErrorStream:
    """Sensor errors injected into a mission's increments, chunk by chunk.

    Made by :meth:`ImuErrors.stream`. Consecutive calls of :meth:`apply` take
    consecutive chunks of the mission's steps; the random draws continue from one chunk
    to the next (white noise: one generator per triad, ``default_rng([seed, 10 + i])``,
    drawn as float32 standard normals row by row; Gauss-Markov: see
    :class:`_GaussMarkovStream`), so that the measurements do not depend on the chunk
    size: they are bit for bit those of :meth:`ImuErrors.apply` on the whole mission.

    Parameters
    ----------
    errors : ImuErrors
    n_steps : int
        IMU steps of the whole mission (the Gauss-Markov grid spans them).
    dt : float
        IMU step [s].
    """

    def __init__(self, errors: ImuErrors, n_steps: int, dt: float):
        self.dt = dt
        self.k = 0                       # global index of the next step
        self.n_steps = n_steps
        e = errors
        self._triads = []
        for stream, (bias, sf, asym, mis, noise, gs, gt, g0, K, r0) in enumerate((
                (e.gyro_bias, e.gyro_scale_factor, e.gyro_asymmetry, e.gyro_misalignment,
                 e.gyro_noise, e.gyro_gm_sigma, e.gyro_gm_tau, e.gyro_gm_initial,
                 e.gyro_rrw, e.gyro_rw_initial),
                (e.accel_bias, e.accel_scale_factor, np.zeros(3), e.accel_misalignment,
                 e.accel_noise, e.accel_gm_sigma, e.accel_gm_tau, e.accel_gm_initial,
                 e.accel_rrw, e.accel_rw_initial))):
            white = None
            if np.any(noise):
                white = np.random.default_rng([int(e.seed), 10 + stream])
            # Gauss-Markov (exact AR(1)) and rate random walk (exact increments) on one
            # coarse grid of m steps, linear in between
            step = min(GM_STEP, float(np.min(gt)) / 100.0) if np.any(gs) else GM_STEP
            m = max(1, int(step / dt)) if (np.any(gs) or np.any(K)) else 1
            grids = []
            if np.any(gs):
                grids.append(_GaussMarkovStream(n_steps // m + 2, m * dt, gs, gt,
                                                [int(e.seed), 20 + stream], x0=g0))
            if np.any(K):
                grids.append(_RandomWalkStream(n_steps // m + 2, m * dt, K,
                                               [int(e.seed), 30 + stream], x0=r0))
            self._triads.append((mis + np.diag(sf), asym, bias * dt, noise * math.sqrt(dt),
                                 white, m, grids))

    def apply(self, dtheta: NDArray, dv: NDArray) -> tuple[NDArray, NDArray]:
        """Measured increments of the next ``len(dtheta)`` steps.

        Parameters
        ----------
        dtheta, dv : ndarray (m, 3)
            Error-free increments [rad], [m/s] of the next steps.
        """
        n = len(dtheta)
        k0 = self.k
        if k0 + n > self.n_steps:
            raise ArgumentError(f"the error stream was made for {self.n_steps} steps; "
                                f"steps {k0} to {k0 + n - 1} go beyond it")
        out = []
        for x, (T, asym, bdt, nscale, white, m, grids) in zip((dtheta, dv), self._triads):
            w = _NO_WHITE
            if white is not None:
                w = white.standard_normal((n, 3), dtype=np.float32)
            g, g0 = _NO_GM, 0
            if grids:
                g0 = k0 // m
                g = sum(gr.rows(g0, (k0 + n - 1) // m + 1) for gr in grids)
            out.append(apply_errors(np.ascontiguousarray(x, float), T, asym, bdt, nscale,
                                    w, g, m, self.dt, k0, g0))
        self.k = k0 + n
        return out[0], out[1]


_NO_WHITE = np.zeros((0, 3), np.float32)
_NO_GM = np.zeros((0, 3))


#: Rows of random draws made at once by the streams (bounds their memory).
DRAW_ROWS = 1 << 16


class _GaussMarkovStream:
    """The samples of :func:`gauss_markov` for ``default_rng(key)``, row by row.

    :func:`gauss_markov` draws the ``n`` driving normals first and the stationary start
    ``x_0`` after them; to give exactly its samples in bounded memory, the stream first
    draws (and drops) the ``n`` rows to reach ``x_0``, then draws them again from a
    second generator of the same key as the rows are asked for.
    """

    def __init__(self, n: int, dt: float, sigma: ArrayLike, tau: ArrayLike, key,
                 x0: ArrayLike | None = None):
        self.n = int(n)
        self.sigma = np.broadcast_to(np.asarray(sigma, float), (3,))
        tau = np.broadcast_to(np.asarray(tau, float), (3,))
        self.a = np.exp(-dt / tau)
        self.scale = self.sigma * np.sqrt(1.0 - self.a * self.a)
        skip = np.random.default_rng(key)
        for i0 in range(0, self.n, DRAW_ROWS):
            skip.standard_normal((min(DRAW_ROWS, self.n - i0), 3))
        x0 = skip.standard_normal(3) * self.sigma if x0 is None else np.asarray(x0, float)
        self._rng = np.random.default_rng(key)
        self._buf = np.empty((0, 3))     # rows _b0 .. _b0 + len - 1
        self._b0 = 0
        self._next = 0                   # next row to draw
        self._last = x0                  # the row before _next (x_0 for the first)

    def rows(self, i0: int, i1: int) -> NDArray:
        """Rows ``i0 .. i1`` (inclusive) of the samples; ``i0`` never decreases."""
        if i1 >= self.n:
            raise ArgumentError(f"Gauss-Markov row {i1} beyond the grid of {self.n} rows")
        start = min(max(i0, self._b0), self._next)     # the buffer spans [_b0, _next)
        parts = [self._buf[start - self._b0:]]
        self._b0 = start
        while self._next <= i1:
            c = min(DRAW_ROWS, self.n - self._next, max(i1 + 1 - self._next, 1))
            w = self._rng.standard_normal((c, 3)) * self.scale
            x = ar1_continue(w, self.a, self._last, self._next == 0)
            self._last = x[-1].copy()
            self._next += c
            parts.append(x)
        self._buf = np.concatenate(parts) if len(parts) > 1 else parts[0]
        return self._buf[i0 - self._b0:i1 - self._b0 + 1]


class _RandomWalkStream:
    """A rate random walk on a grid of step ``dt`` [s], row by row:
    ``x_0 = x0`` (zero by default), ``x_k = x_{k-1} + K sqrt(dt) w_k`` with the normals
    of ``default_rng(key)`` (the same interface as :class:`_GaussMarkovStream`)."""

    def __init__(self, n: int, dt: float, K: ArrayLike, key, x0: ArrayLike | None = None):
        self.n = int(n)
        self.scale = np.broadcast_to(np.asarray(K, float), (3,)) * math.sqrt(dt)
        self._rng = np.random.default_rng(key)
        self._buf = np.empty((0, 3))
        self._b0 = 0
        self._next = 0
        self._last = np.zeros(3) if x0 is None else np.asarray(x0, float)

    def rows(self, i0: int, i1: int) -> NDArray:
        """Rows ``i0 .. i1`` (inclusive) of the walk; ``i0`` never decreases."""
        if i1 >= self.n:
            raise ArgumentError(f"rate random walk row {i1} beyond the grid of {self.n} "
                                f"rows")
        start = min(max(i0, self._b0), self._next)
        parts = [self._buf[start - self._b0:]]
        self._b0 = start
        while self._next <= i1:
            c = min(DRAW_ROWS, self.n - self._next, max(i1 + 1 - self._next, 1))
            w = self._rng.standard_normal((c, 3)) * self.scale
            x = ar1_continue(w, np.ones(3), self._last, self._next == 0)
            self._last = x[-1].copy()
            self._next += c
            parts.append(x)
        self._buf = np.concatenate(parts) if len(parts) > 1 else parts[0]
        return self._buf[i0 - self._b0:i1 - self._b0 + 1]


def gauss_markov(n: int, dt: float, sigma: ArrayLike, tau: ArrayLike, rng,
                 x0: ArrayLike | None = None) -> NDArray:
    """First-order Gauss-Markov samples (n, 3) [units of sigma], stationary from the start.

    ``x_k = e^{-dt/tau} x_{k-1} + sigma sqrt(1 - e^{-2 dt/tau}) w_k``, ``x_0 ~ N(0, sigma^2)``
    (the exact discretisation of ``x' = -x / tau + noise``), or ``x_0`` as given. The ``n``
    driving normals are drawn first, then ``x_0`` (drawn, and not used, when given).
    """
    sigma = np.broadcast_to(np.asarray(sigma, float), (3,))
    tau = np.broadcast_to(np.asarray(tau, float), (3,))
    a = np.exp(-dt / tau)
    w = rng.standard_normal((n, 3)) * (sigma * np.sqrt(1.0 - a * a))
    x0 = rng.standard_normal(3) * sigma if x0 is None else np.asarray(x0, float)
    return ar1_continue(w, a, x0, True)

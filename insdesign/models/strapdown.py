"""Strapdown mechanisation of a SINS with a rotating sensor block, eqs. (1)-(4).

One compiled kernel (:func:`insdesign.kernels.strapdown.mechanize_chunk`) runs the whole
step loop, with the scalar WGS-84 and quaternion kernels of :mod:`insdesign.kernels.earth`
and :mod:`insdesign.kernels.quaternion` inlined;
the first call in a process loads it from numba's on-disk cache, so sweeps never compile
twice, and threads may run kernels in parallel (the GIL is released).

The algorithm (one step ``k-1 -> k`` of length ``h``, increments ``dtheta_k``, ``dv_k`` of
the block gyros and accelerometers in ``s``)
-------------------------------------------------------------------------------------
* coning: ``phi_k = dtheta_k + dtheta_{k-1} x dtheta_k / 12`` (two-sample);
* sculling and rotation compensation:
  ``u_k = dv_k + dtheta_k x dv_k / 2 + (dtheta_{k-1} x dv_k + dv_{k-1} x dtheta_k) / 12``;
* velocity (eq. 1, second line), with ``A = C_ns`` from the quaternion at ``k-1``:
  ``V_k = V_{k-1} + (I - [zeta_v x] / 2) A_{k-1} u_k + h G_mid``,
  ``G = g_n - (2 omega_ie_n + omega_en_n) x V_n`` and ``zeta_v = h omega_in_n``, both
  extrapolated to mid-step from ``k-1`` and ``k-2``;
* position (eq. 1, first line): ``B_k = C(xi)^T B_{k-1}`` with ``xi = h omega_en_n`` at
  mid-step (from the mean velocity) and ``C(xi)`` the DCM of the rotation vector ``xi``;
  latitude, longitude and wander angle from ``B`` by eq. (2); altitude
  ``h_k = h_{k-1} + h (v_U,{k-1} + v_U,k) / 2``;
* attitude (eq. 1, third line, Rodrigues-Hamilton parameters ``lambda = q_ns``):
  ``q_k = conj(q(zeta)) * q_{k-1} * q(phi_k)`` with ``zeta = h (omega_in_n,{k-1} +
  omega_in_n,k) / 2``;
* vertical channel (the options of :mod:`insdesign.models.error_model.pinson`): ``"free"``;
  ``"baro-damped"``, a second-order loop on ``dh = h - h_baro`` (error-free baro
  altitude): ``h' -= K1 dh``, ``v_U' -= K2 dh``
  (:func:`insdesign.kernels.strapdown.baro_loop`), with the gains of the error model,
  :func:`insdesign.models.error_model.pinson.baro_gains` (``K1 = 2 zeta w_v``,
  ``K2 = w_v^2 - dg/dh``, closed loop ``s^2 + 2 zeta w_v s + w_v^2``): one loop for the
  linear and the nonlinear model; or ``"none"``, altitude and vertical velocity held at
  the reference (truth).

The kernel runs a mission in chunks (:class:`Mechanizer`), carrying its state from one
chunk to the next and keeping only the output instants, so that memory does not grow with
the mission's length; the outputs do not depend on the chunk size.

The aircraft attitude ``D = A C`` (eq. 3) and its Euler angles (eq. 4) are formed at the
output instants by :func:`insdesign.analyses.simulation.simulate` from the kernel's quaternion and
the angle-sensor reading of ``C``.

:func:`insdesign.models.imu.synthesis.synthesize_increments` inverts exactly these formulas,
so an error-free IMU reproduces the truth up to the O(h^3) terms of the mid-step estimates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from insdesign.core.errors import ArgumentError
from insdesign.kernels.strapdown import initial_state, mechanize_chunk, write_output
from insdesign.models.error_model.pinson import VERTICAL_CHANNELS, baro_gains

#: Vertical channel modes of the kernel: the options of
#: :data:`insdesign.models.error_model.pinson.VERTICAL_CHANNELS`, numbered in their order.
VERTICAL_MODES = {name: i for i, name in enumerate(VERTICAL_CHANNELS)}


@dataclass
class NavigationOutput:
    """Computed navigation states at the output instants (every ``every`` IMU steps).

    Attributes
    ----------
    t : (M,) [s]; lat, lon, alpha : (M,) [rad] (eq. 2); alt : (M,) [m]
    V_n : (M, 3) [m/s], ENU
    q_ns : (M, 4) block attitude (Rodrigues-Hamilton parameters, eq. 1)
    """

    t: NDArray
    lat: NDArray
    lon: NDArray
    alpha: NDArray
    alt: NDArray
    V_n: NDArray
    q_ns: NDArray


class Mechanizer:
    """The mechanisation of one mission, fed its increments chunk by chunk.

    Consecutive calls of :meth:`run` take consecutive chunks of the increments; the
    kernel's state (attitude, velocity, position, the slow terms of the last two
    instants, the previous increments, the output countdown) carries from one chunk to
    the next, so the outputs do not depend on the chunk size: they are bit for bit those
    of :func:`mechanize` on the whole mission. Only the output instants are kept, so
    memory is O(outputs).

    Parameters
    ----------
    dt : float
        IMU sampling interval [s].
    n_steps : int
        IMU steps of the whole mission (outputs: every ``every`` steps and the last).
    q_ns0, V_n0, C_ne0, alt0, vertical, every, t0
        As for :func:`mechanize`.
    """

    def __init__(self, dt: float, n_steps: int, q_ns0: NDArray, V_n0: NDArray,
                 C_ne0: NDArray, alt0: float, *, vertical: str = "baro-damped",
                 every: int = 1, t0: float = 0.0):
        if vertical not in VERTICAL_MODES:
            raise ArgumentError(f"vertical must be one of {sorted(VERTICAL_MODES)}, "
                                f"got {vertical!r}")
        n = int(n_steps)
        if n < 0:
            raise ArgumentError(f"n_steps must be a whole number >= 0, got {n_steps!r}")
        self.dt, self.n_steps, self.t0 = float(dt), n, float(t0)
        self.vertical, self.mode = vertical, VERTICAL_MODES[vertical]
        self.every = max(int(every), 1)
        B0 = np.ascontiguousarray(C_ne0, float)
        lat0 = float(np.arctan2(B0[2, 2], np.hypot(B0[0, 2], B0[1, 2])))
        self.k1, self.k2 = (float(k) for k in baro_gains(lat0, float(alt0)))
        self.state = initial_state(np.asarray(q_ns0, float), np.asarray(V_n0, float), B0,
                                   float(alt0))
        e = self.every
        n_out = n // e + 1 + (1 if n % e else 0)   # the last step is always output
        self._pos = np.empty((n_out, 4))           # lat, lon, alpha, alt
        self._V = np.empty((n_out, 3))
        self._q = np.empty((n_out, 4))
        write_output(0, self.state, self._pos, self._V, self._q)
        self._j = 0
        self._countdown = e
        self.k = 0                                  # steps done

    def run(self, dtheta: NDArray, dv: NDArray, alt_ref: NDArray | None = None,
            vu_ref: NDArray | None = None) -> None:
        """Integrate the next ``m = len(dtheta)`` steps.

        Parameters
        ----------
        dtheta, dv : ndarray (m, 3)
            Gyro and accelerometer increments [rad], [m/s] of the block.
        alt_ref, vu_ref : ndarray (m+1,), optional
            Reference altitude [m] and vertical velocity [m/s] at the chunk's ``m + 1``
            instants (see :func:`mechanize`).
        """
        dtheta, dv, alt_ref, vu_ref = _checked(dtheta, dv, alt_ref, vu_ref, self.vertical)
        m = dtheta.shape[0]
        if self.k + m > self.n_steps:
            raise ArgumentError(f"the mechanisation was made for {self.n_steps} steps; "
                                f"steps {self.k} to {self.k + m - 1} go beyond it")
        if m == 0:
            return
        self.k += m
        self._j, self._countdown = mechanize_chunk(
            dtheta, dv, self.dt, self.state, alt_ref, vu_ref, self.mode, self.k1, self.k2,
            self.every, self._countdown, self.k == self.n_steps, self._pos, self._V,
            self._q, self._j)

    def result(self) -> NavigationOutput:
        """The outputs so far (all of them once every step has run)."""
        j = self._j + 1
        t = self.t0 + self.dt * np.minimum(self.every * np.arange(j), self.n_steps)
        pos = self._pos[:j]
        return NavigationOutput(t, pos[:, 0], pos[:, 1], pos[:, 2], pos[:, 3],
                                self._V[:j], self._q[:j])


_ZEROS = np.zeros(1)


def _checked(dtheta, dv, alt_ref, vu_ref, vertical):
    """The increments and references of a chunk as contiguous arrays, checked."""
    if vertical not in VERTICAL_MODES:
        raise ArgumentError(f"vertical must be one of {sorted(VERTICAL_MODES)}, "
                            f"got {vertical!r}")
    mode = VERTICAL_MODES[vertical]
    dtheta = np.ascontiguousarray(dtheta, dtype=float)
    dv = np.ascontiguousarray(dv, dtype=float)
    m = dtheta.shape[0] if dtheta.ndim else 0
    if dtheta.shape != (m, 3) or dv.shape != (m, 3):
        raise ArgumentError(f"dtheta and dv must both have shape (N, 3), got "
                            f"{dtheta.shape} and {dv.shape}")
    if mode > 0 and (alt_ref is None or len(alt_ref) != m + 1):
        raise ArgumentError(f"vertical={vertical!r} needs alt_ref with N+1 = {m + 1} values")
    if mode == 2 and (vu_ref is None or len(vu_ref) != m + 1):
        raise ArgumentError(f"vertical='none' needs vu_ref with N+1 = {m + 1} values")
    alt_ref = _ZEROS if alt_ref is None else np.ascontiguousarray(alt_ref, float)
    vu_ref = _ZEROS if vu_ref is None else np.ascontiguousarray(vu_ref, float)
    return dtheta, dv, alt_ref, vu_ref


def mechanize(dtheta: NDArray, dv: NDArray, dt: float, q_ns0: NDArray, V_n0: NDArray,
              C_ne0: NDArray, alt0: float, *, vertical: str = "baro-damped",
              alt_ref: NDArray | None = None, vu_ref: NDArray | None = None,
              every: int = 1, t0: float = 0.0) -> NavigationOutput:
    """Integrate eqs. (1)-(2) over all increments with the compiled kernel.

    The whole mission at once; :class:`Mechanizer` gives the same outputs chunk by
    chunk, in bounded memory.

    Parameters
    ----------
    dtheta, dv : ndarray (N, 3)
        Gyro angle increments [rad] and accelerometer velocity increments [m/s] of the
        sensor block ``s``.
    dt : float
        IMU sampling interval [s].
    q_ns0 : ndarray (4,)
        Initial block attitude (``lambda``).
    V_n0 : ndarray (3,)
        Initial velocity [m/s], ENU.
    C_ne0 : ndarray (3, 3)
        Initial ``B``.
    alt0 : float
        Initial altitude [m].
    vertical : {'baro-damped', 'free', 'none'}
        Vertical channel (see the module docstring).
    alt_ref, vu_ref : ndarray (N+1,), optional
        Reference altitude [m] (baro, for 'baro-damped' and 'none') and vertical velocity
        [m/s] (for 'none') at every IMU instant.
    every : int
        Output every ``every`` steps, and after the last step.

    Returns
    -------
    NavigationOutput
    """
    dtheta, dv, alt_ref, vu_ref = _checked(dtheta, dv, alt_ref, vu_ref, vertical)
    mech = Mechanizer(dt, dtheta.shape[0], q_ns0, V_n0, C_ne0, alt0, vertical=vertical,
                      every=every, t0=t0)
    mech.run(dtheta, dv, alt_ref, vu_ref)
    return mech.result()

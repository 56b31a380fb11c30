"""IMU synthesis for a rotating sensor block: the error-free increments of its gyros and
accelerometers along a trajectory and a turntable law.

Synthesis (:func:`synthesize_increments`)
-----------------------------------------
The block attitude relative to inertial space is the chain (package conventions)::

    q_is = q_z(RATE t + lon + pi/2) q_x(pi/2 - lat) q_z(-psi) q_x(pitch) q_y(roll)
           q_x(outer) q_z(inner)

(``q_ie``, ``q_en`` of eq. 2, ``q_nb`` of eq. 4, ``q_bs`` of eq. 9). Its exact
rotation over a step, ``phi_k = rotvec(conj(q_is,{k-1}) q_is,k)``, is what the gyros'
coning-corrected increments must reproduce, so the gyro increments are
``dtheta_k = (I + [dtheta_{k-1} x] / 12)^-1 phi_k`` (the exact inverse of the two-sample
coning formula of :mod:`insdesign.models.strapdown`). The specific-force velocity increment in
``n`` over a step is ``V_k - V_{k-1} - h (G_{k-1} + G_k) / 2`` with
``G = g_n - (2 omega_ie_n + omega_en_n) x V_n`` (eq. 1), and the accelerometer
increments are the exact inverse of the mechanisation's rotation, sculling and
navigation-frame-rotation formulas. So the gyros measure ``omega_is_s = C_sb omega_ib_b +
omega_bs_s`` (body plus table rate) and the accelerometers ``f_s = C_sb f_b``, to
O(h^3) per step, and an error-free IMU closes. An optional lever arm ``r_s`` adds
``h (omega' x r + omega x (omega x r))`` to the accelerometer increments (it is not
compensated by the mechanisation).

The compiled loops are :func:`insdesign.kernels.imu.body_terms_kernel` (the part that does
not depend on the rotation law) and :func:`insdesign.kernels.imu.block_increments`; the
sensor errors are added by :mod:`insdesign.models.imu.errors`.

Streaming
---------
:class:`IncrementStream` takes a mission in consecutive chunks
(:func:`insdesign.analyses.simulation.simulate` feeds it
:data:`insdesign.analyses.simulation.CHUNK_STEPS` steps at a time), so that memory does not
grow with the mission; its increments are bit for bit those of
:func:`synthesize_increments` on the whole mission at once.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core.errors import ArgumentError
from insdesign.kernels.imu import block_increments, body_terms_kernel

__all__ = ["body_terms", "synthesize_increments", "IncrementStream"]


def body_terms(truth, h: float | None = None) -> tuple[NDArray, NDArray, NDArray]:
    """The part of the synthesis that does not depend on the rotation law.

    Computed once per trajectory and IMU rate (``insdesign.analyses.simulation`` caches it with
    the truth), so that sweeps over rotation laws only redo :func:`synthesize_increments`'s
    block part.

    Parameters
    ----------
    truth : TrajectoryState
        The true state at uniformly spaced IMU instants.
    h : float, optional
        The IMU step [s]; default ``truth.t[1] - truth.t[0]`` (give it for a stretch of a
        mission that does not start at 0: the difference of two later instants is not
        exactly the step).

    Returns
    -------
    q_ib : (N+1, 4); q_nb : (N+1, 4); y_n : (N, 3) [m/s]
        See the module docstring.
    """
    t = np.asarray(truth.t, float)
    if t.size < 2:
        raise ArgumentError(f"truth must hold at least two IMU instants (truth.t), got {t.size}")
    c = lambda x: np.ascontiguousarray(x, float)  # noqa: E731
    h = float(t[1] - t[0]) if h is None else float(h)
    return body_terms_kernel(h, c(t), c(truth.lat), c(truth.lon), c(truth.alt),
                             c(truth.V_n), c(truth.heading), c(truth.pitch), c(truth.roll))


def synthesize_increments(truth, inner: ArrayLike, outer: ArrayLike | None = None,
                          lever_arm_s: ArrayLike | None = None, terms=None
                          ) -> tuple[NDArray, NDArray, NDArray]:
    """Error-free gyro and accelerometer increments of the sensor block.

    The whole mission at once; :class:`IncrementStream` gives the same increments chunk
    by chunk, in bounded memory.

    Parameters
    ----------
    truth : TrajectoryState
        The true state at the IMU instants ``t_0 .. t_N`` (uniform step ``h``).
    inner, outer : array_like (N+1,)
        Turntable angles [rad] at the same instants (outer None: single axis).
    lever_arm_s : array_like (3,), optional
        Accelerometer position relative to the navigation point, in ``s`` [m].
    terms : tuple, optional
        :func:`body_terms` of ``truth``, if already computed.

    Returns
    -------
    dtheta : ndarray (N, 3) [rad]
    dv : ndarray (N, 3) [m/s]
    q_ns : ndarray (N+1, 4)
        The true block attitude at the instants.
    """
    t = np.asarray(truth.t, float)
    if t.size < 2:
        raise ArgumentError(f"truth must hold at least two IMU instants (truth.t), got {t.size}")
    h = float(t[1] - t[0])
    stream = IncrementStream(h, lever_arm_s)
    return stream.increments(truth, inner, outer, final=True, terms=terms)


class IncrementStream:
    """Error-free increments of a mission fed chunk by chunk (bounded memory).

    Consecutive calls of :meth:`increments` take consecutive stretches of the truth that
    overlap by one instant (a chunk of steps ``k0 .. k1 - 1`` needs the instants
    ``k0 .. k1``); the stream carries the previous step's increments from one chunk to
    the next, so that the increments do not depend on the chunk size: they are bit for
    bit those of one call of :func:`synthesize_increments` on the whole mission.

    With a lever arm the accelerometer term needs the block's angular acceleration,
    ``(omega_{k+1} - omega_{k-1}) / 2h`` from the neighbouring steps' gyro increments
    (one-sided at the ends of the mission, as :func:`numpy.gradient`): a chunk that is
    not the last one then takes one more instant, ``k0 .. k1 + 1``.

    Parameters
    ----------
    h : float
        IMU step [s].
    lever_arm_s : array_like (3,), optional
        Accelerometer position relative to the navigation point, in ``s`` [m].
    """

    def __init__(self, h: float, lever_arm_s: ArrayLike | None = None):
        self.h = float(h)
        r = None if lever_arm_s is None else np.asarray(lever_arm_s, float)
        self.lever = r if r is not None and np.any(r != 0) else None
        self._prev = np.zeros(6)         # dtheta, dv of the step before the chunk
        self._w_prev = None              # block rate of that step (lever arm)

    @property
    def lookahead(self) -> int:
        """Instants beyond ``k1`` that a chunk other than the last one needs (0 or 1)."""
        return 0 if self.lever is None else 1

    def increments(self, truth, inner: ArrayLike, outer: ArrayLike | None = None, *,
                   final: bool = True, terms=None) -> tuple[NDArray, NDArray, NDArray]:
        """The increments of the steps of one chunk.

        Parameters
        ----------
        truth : TrajectoryState
            The true state at the instants ``k0 .. k1`` (``k0 .. k1 + lookahead`` unless
            ``final``).
        inner, outer : array_like
            Turntable angles [rad] at the same instants (outer None: single axis).
        final : bool
            This chunk ends the mission.
        terms : tuple, optional
            :func:`body_terms` of ``truth``, if already computed.

        Returns
        -------
        dtheta, dv : ndarray (m, 3)
            Increments of the steps ``k0 .. k1 - 1`` [rad], [m/s].
        q_ns : ndarray (m + 1, 4)
            True block attitude at the instants ``k0 .. k1``.
        """
        if terms is None:
            terms = body_terms(truth, self.h)
        q_ib, q_nb, y_n = terms
        inner = np.ascontiguousarray(inner, float)
        outer = np.zeros_like(inner) if outer is None else np.ascontiguousarray(outer, float)
        dth, dvs, q_ns = block_increments(q_ib, q_nb, y_n, inner, outer, self._prev)
        m = dth.shape[0] - (0 if final else self.lookahead)
        if m < 1:
            raise ArgumentError(f"a chunk must hold at least one step beyond its lookahead, "
                                f"got {dth.shape[0]} steps")
        self._prev = np.concatenate([dth[m - 1], dvs[m - 1]])
        if self.lever is not None:
            h = self.h
            w = dth / h
            # the rate of the step before the chunk, the chunk's, and one after (unless
            # final): central differences inside, one-sided at the mission's ends
            ext = w if self._w_prev is None else np.vstack([self._w_prev[None], w])
            wd = np.empty((ext.shape[0], 3))
            if ext.shape[0] > 2:
                wd[1:-1] = (ext[2:] - ext[:-2]) / (2.0 * h)
            if self._w_prev is None:
                wd[0] = (ext[1] - ext[0]) / h
            if final:
                wd[-1] = (ext[-1] - ext[-2]) / h
            if self._w_prev is not None:
                wd = wd[1:]
            wd, wm = wd[:m], w[:m]
            self._w_prev = w[m - 1].copy()
            r = self.lever
            dvs = dvs[:m] + h * (np.cross(wd, r) + np.cross(wm, np.cross(wm, r)))
        return dth[:m], dvs[:m], q_ns[:m + 1]

"""Strapdown mechanisation of a SINS with a rotating sensor block, eqs. (1)-(4).

One compiled kernel (:func:`insdesign.kernels.jit`) runs the whole step loop, with the
scalar WGS-84 and quaternion kernels of :mod:`insdesign.kernels` inlined;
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
  altitude): ``h' -= K1 dh``, ``v_U' -= K2 dh`` (:func:`insdesign.kernels.baro_loop`), with
  the gains of the error model, :func:`insdesign.models.error_model.pinson.baro_gains`
  (``K1 = 2 zeta w_v``, ``K2 = w_v^2 - dg/dh``, closed loop ``s^2 + 2 zeta w_v s +
  w_v^2``): one loop for the linear and the nonlinear model; or ``"none"``, altitude and
  vertical velocity held at the reference (truth).

The kernel runs a mission in chunks (:class:`Mechanizer`), carrying its state from one
chunk to the next and keeping only the output instants, so that memory does not grow with
the mission's length; the outputs do not depend on the chunk size.

The aircraft attitude ``D = A C`` (eq. 3) and its Euler angles (eq. 4) are formed at the
output instants by :func:`insdesign.analyses.simulation.simulate` from the kernel's quaternion and
the angle-sensor reading of ``C``.

:func:`insdesign.models.imu.errors.synthesize_increments` inverts exactly these formulas, so an
error-free IMU reproduces the truth up to the O(h^3) terms of the mid-step estimates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from insdesign.core.errors import ArgumentError
from insdesign.kernels import baro_loop, jit, nav_terms, q_rotate, qmul, qrotvec, radii
from insdesign.models.error_model.pinson import VERTICAL_CHANNELS, baro_gains

#: Vertical channel modes of the kernel: the options of
#: :data:`insdesign.models.error_model.pinson.VERTICAL_CHANNELS`, numbered in their order.
VERTICAL_MODES = {name: i for i, name in enumerate(VERTICAL_CHANNELS)}


# ---------------------------------------------------------------- the kernel

#: Layout of the kernel's state vector (:class:`Mechanizer`): the block attitude
#: quaternion, the velocity, ``B`` row by row, the altitude, the slow terms at the last
#: two instants (``omega_in_n``, ``G``) and the previous increments.
STATE = {"q": slice(0, 4), "V": slice(4, 7), "B": slice(7, 16), "alt": 16,
         "c_w": slice(17, 20), "c_g": slice(20, 23), "p_w": slice(23, 26),
         "p_g": slice(26, 29), "dtheta": slice(29, 32), "dv": slice(32, 35)}
STATE_SIZE = 35


@jit
def _initial_state(q_init, V_init, B_init, alt_init):
    """The kernel state at the start (slow terms at k-1 and k-2 both those at t0)."""
    st = np.zeros(STATE_SIZE)
    st[0:4] = q_init
    st[4:7] = V_init
    for i in range(3):
        for c in range(3):
            st[7 + 3 * i + c] = B_init[i, c]
    st[16] = alt_init
    sl = B_init[2, 2]
    cl = math.sqrt(B_init[0, 2] * B_init[0, 2] + B_init[1, 2] * B_init[1, 2])
    wie_y, wie_z, wen_x, wen_y, wen_z, gx, gy, gz, rm, rn = nav_terms(
        sl, cl, alt_init, V_init[0], V_init[1], V_init[2])
    st[17], st[18], st[19] = wen_x, wie_y + wen_y, wie_z + wen_z
    st[20], st[21], st[22] = gx, gy, gz
    st[23:26] = st[17:20]
    st[26:29] = st[20:23]
    return st


@jit
def _write_output(j, st, out_pos, out_V, out_q):
    b02, b12, b20, b21, b22 = st[9], st[12], st[13], st[14], st[15]
    out_pos[j, 0] = math.atan2(b22, math.sqrt(b02 * b02 + b12 * b12))
    out_pos[j, 1] = math.atan2(b21, b20)
    out_pos[j, 2] = math.atan2(b02, b12)
    out_pos[j, 3] = st[16]
    out_V[j, 0], out_V[j, 1], out_V[j, 2] = st[4], st[5], st[6]
    out_q[j, 0], out_q[j, 1], out_q[j, 2], out_q[j, 3] = st[0], st[1], st[2], st[3]


@jit
def _mechanize(dtheta, dv, h, st, alt_ref, vu_ref, mode, k1, k2, every, countdown, last,
               out_pos, out_V, out_q, j):
    """Steps of one chunk from the state ``st`` (updated in place).

    ``alt_ref`` and ``vu_ref`` hold the chunk's instants (``n + 1`` values); an output is
    written to row ``j + 1, j + 2, ...`` every ``every`` steps (``countdown`` steps left
    before the next one) and after the chunk's last step when ``last``. Returns the last
    row written and the countdown.
    """
    n = dtheta.shape[0]
    q0, q1, q2, q3 = st[0], st[1], st[2], st[3]
    ve, vn, vu = st[4], st[5], st[6]
    b00, b01, b02, b10, b11, b12, b20, b21, b22 = (st[7], st[8], st[9], st[10], st[11],
                                                   st[12], st[13], st[14], st[15])
    alt = st[16]
    # slow terms at k-1 (c_) and k-2 (p_)
    c_wx, c_wy, c_wz = st[17], st[18], st[19]
    c_gx, c_gy, c_gz = st[20], st[21], st[22]
    p_wx, p_wy, p_wz = st[23], st[24], st[25]
    p_gx, p_gy, p_gz = st[26], st[27], st[28]
    pdt0, pdt1, pdt2 = st[29], st[30], st[31]
    pdv0, pdv1, pdv2 = st[32], st[33], st[34]
    # sl, cl and rm of the last slow-term evaluation (a function of B, alt and V)
    sl = b22
    cl = math.sqrt(b02 * b02 + b12 * b12)
    rm = radii(sl, alt)[0]
    for k in range(n):
        dt0, dt1, dt2 = dtheta[k, 0], dtheta[k, 1], dtheta[k, 2]
        dv0, dv1, dv2 = dv[k, 0], dv[k, 1], dv[k, 2]
        # ---- coning
        f0 = dt0 + (pdt1 * dt2 - pdt2 * dt1) / 12.0
        f1 = dt1 + (pdt2 * dt0 - pdt0 * dt2) / 12.0
        f2 = dt2 + (pdt0 * dt1 - pdt1 * dt0) / 12.0
        # ---- rotation compensation and sculling
        u0 = (dv0 + 0.5 * (dt1 * dv2 - dt2 * dv1)
              + ((pdt1 * dv2 - pdt2 * dv1) + (pdv1 * dt2 - pdv2 * dt1)) / 12.0)
        u1 = (dv1 + 0.5 * (dt2 * dv0 - dt0 * dv2)
              + ((pdt2 * dv0 - pdt0 * dv2) + (pdv2 * dt0 - pdv0 * dt2)) / 12.0)
        u2 = (dv2 + 0.5 * (dt0 * dv1 - dt1 * dv0)
              + ((pdt0 * dv1 - pdt1 * dv0) + (pdv0 * dt1 - pdv1 * dt0)) / 12.0)
        # ---- velocity: mid-step slow terms extrapolated from k-1, k-2
        zx = h * (1.5 * c_wx - 0.5 * p_wx)
        zy = h * (1.5 * c_wy - 0.5 * p_wy)
        zz = h * (1.5 * c_wz - 0.5 * p_wz)
        Gx = 1.5 * c_gx - 0.5 * p_gx
        Gy = 1.5 * c_gy - 0.5 * p_gy
        Gz = 1.5 * c_gz - 0.5 * p_gz
        # A u with A = C_ns(q)
        a0, a1, a2 = q_rotate(q0, q1, q2, q3, u0, u1, u2)
        # (I - [zeta x]/2) a
        ve_n = ve + a0 - 0.5 * (zy * a2 - zz * a1) + h * Gx
        vn_n = vn + a1 - 0.5 * (zz * a0 - zx * a2) + h * Gy
        vu_n = vu + a2 - 0.5 * (zx * a1 - zy * a0) + h * Gz
        dalt_baro, dvu_baro = baro_loop(alt - alt_ref[k], h, k1, k2)
        if mode == 1:
            vu_n -= dvu_baro
        elif mode == 2:
            vu_n = vu_ref[k + 1]
        # ---- position: B <- C(xi)^T B, xi = h omega_en_n at mid-step
        vem = 0.5 * (ve + ve_n)
        vnm = 0.5 * (vn + vn_n)
        vum = 0.5 * (vu + vu_n)
        # sl, cl, rm (at k-1) are those of the last slow-term evaluation
        dl = 0.5 * h * vnm / rm          # half-step latitude change (tiny)
        cd = 1.0 - 0.5 * dl * dl
        sd = dl - dl * dl * dl / 6.0
        slm = sl * cd + cl * sd
        clm = cl * cd - sl * sd
        altm = alt + 0.5 * h * vum
        rmm, rnm = radii(slm, altm)
        xx = -h * vnm / rmm
        xy = h * vem / rnm
        xz = h * vem * slm / (clm * rnm)
        x2 = xx * xx + xy * xy + xz * xz
        if x2 > 1e-4:
            xa = math.sqrt(x2)
            ca = math.sin(xa) / xa
            cb = (1.0 - math.cos(xa)) / x2
        else:
            ca = 1.0 - x2 / 6.0 + x2 * x2 / 120.0
            cb = 0.5 - x2 / 24.0 + x2 * x2 / 720.0
        # S = C(xi) = I + ca [xi x] + cb [xi x]^2
        s00 = 1.0 - cb * (xy * xy + xz * xz)
        s11 = 1.0 - cb * (xx * xx + xz * xz)
        s22 = 1.0 - cb * (xx * xx + xy * xy)
        s01 = -ca * xz + cb * xx * xy
        s10 = ca * xz + cb * xx * xy
        s02 = ca * xy + cb * xx * xz
        s20 = -ca * xy + cb * xx * xz
        s12 = -ca * xx + cb * xy * xz
        s21 = ca * xx + cb * xy * xz
        n00 = s00 * b00 + s10 * b10 + s20 * b20
        n01 = s00 * b01 + s10 * b11 + s20 * b21
        n02 = s00 * b02 + s10 * b12 + s20 * b22
        n10 = s01 * b00 + s11 * b10 + s21 * b20
        n11 = s01 * b01 + s11 * b11 + s21 * b21
        n12 = s01 * b02 + s11 * b12 + s21 * b22
        n20 = s02 * b00 + s12 * b10 + s22 * b20
        n21 = s02 * b01 + s12 * b11 + s22 * b21
        n22 = s02 * b02 + s12 * b12 + s22 * b22
        b00, b01, b02, b10, b11, b12, b20, b21, b22 = n00, n01, n02, n10, n11, n12, n20, n21, n22
        if mode == 2:
            alt_n = alt_ref[k + 1]
        else:
            alt_n = alt + h * vum
            if mode == 1:
                alt_n -= dalt_baro
        ve, vn, vu, alt = ve_n, vn_n, vu_n, alt_n
        # ---- slow terms at k
        sl = b22
        cl = math.sqrt(b02 * b02 + b12 * b12)
        wie_y, wie_z, wen_x, wen_y, wen_z, gx, gy, gz, rm, rn = nav_terms(sl, cl, alt, ve,
                                                                          vn, vu)
        n_wx, n_wy, n_wz = wen_x, wie_y + wen_y, wie_z + wen_z
        # ---- attitude: q <- conj(q(zeta)) q q(phi)
        zx = 0.5 * h * (c_wx + n_wx)
        zy = 0.5 * h * (c_wy + n_wy)
        zz = 0.5 * h * (c_wz + n_wz)
        e0, e1, e2, e3 = qrotvec(-zx, -zy, -zz)
        r0, r1, r2, r3 = qrotvec(f0, f1, f2)
        t0, t1, t2, t3 = qmul(q0, q1, q2, q3, r0, r1, r2, r3)
        q0, q1, q2, q3 = qmul(e0, e1, e2, e3, t0, t1, t2, t3)
        nq = 1.0 / math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
        q0 *= nq
        q1 *= nq
        q2 *= nq
        q3 *= nq
        # ---- shift
        p_wx, p_wy, p_wz = c_wx, c_wy, c_wz
        c_wx, c_wy, c_wz = n_wx, n_wy, n_wz
        p_gx, p_gy, p_gz = c_gx, c_gy, c_gz
        c_gx, c_gy, c_gz = gx, gy, gz
        pdt0, pdt1, pdt2 = dt0, dt1, dt2
        pdv0, pdv1, pdv2 = dv0, dv1, dv2
        countdown -= 1
        if countdown == 0 or (last and k == n - 1):
            countdown = every
            j += 1
            out_pos[j, 0] = math.atan2(sl, cl)
            out_pos[j, 1] = math.atan2(b21, b20)
            out_pos[j, 2] = math.atan2(b02, b12)
            out_pos[j, 3] = alt
            out_V[j, 0], out_V[j, 1], out_V[j, 2] = ve, vn, vu
            out_q[j, 0], out_q[j, 1], out_q[j, 2], out_q[j, 3] = q0, q1, q2, q3
    st[0], st[1], st[2], st[3] = q0, q1, q2, q3
    st[4], st[5], st[6] = ve, vn, vu
    st[7], st[8], st[9], st[10], st[11], st[12], st[13], st[14], st[15] = (
        b00, b01, b02, b10, b11, b12, b20, b21, b22)
    st[16] = alt
    st[17], st[18], st[19] = c_wx, c_wy, c_wz
    st[20], st[21], st[22] = c_gx, c_gy, c_gz
    st[23], st[24], st[25] = p_wx, p_wy, p_wz
    st[26], st[27], st[28] = p_gx, p_gy, p_gz
    st[29], st[30], st[31] = pdt0, pdt1, pdt2
    st[32], st[33], st[34] = pdv0, pdv1, pdv2
    return j, countdown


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
        self.state = _initial_state(np.asarray(q_ns0, float), np.asarray(V_n0, float), B0,
                                    float(alt0))
        e = self.every
        n_out = n // e + 1 + (1 if n % e else 0)   # the last step is always output
        self._pos = np.empty((n_out, 4))           # lat, lon, alpha, alt
        self._V = np.empty((n_out, 3))
        self._q = np.empty((n_out, 4))
        _write_output(0, self.state, self._pos, self._V, self._q)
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
        self._j, self._countdown = _mechanize(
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

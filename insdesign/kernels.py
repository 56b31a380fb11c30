"""Compiled scalar kernels, and the one numba policy of insdesign.

Policy
------
numba is a hard dependency. Every compiled function in the package is made with
:func:`jit` (``numba.njit(cache=True, nogil=True)``): compiled on first use, cached on
disk beside its module, and free of the GIL (the gyrocompass filter's dot products also
with reordered sums: ``jit(reassociate=True)``). There is no environment switch, no size
threshold and no pure-Python fallback; a numba failure is a bug to report, not a path to
take silently.

Scalar kernels
--------------
Scalar physics that both the compiled loops and the numpy code need is written once, in
plain arithmetic that works on floats and arrays alike, in the module that owns it, and
compiled here with ``jit(inline=True)`` so that the loops of :mod:`insdesign.models.strapdown`,
:mod:`insdesign.models.imu.errors` and :mod:`insdesign.models.trajectory` inline it:

* WGS-84 (:mod:`insdesign.core.earth`): :func:`radii`, :func:`gravity`, :func:`earth_rate`,
  :func:`transport_rate`, and :func:`nav_terms` built from them;
* quaternions (:mod:`insdesign.core.frames`): :func:`qmul`, :func:`q_rotate`,
  :func:`q_rotate_t`, plus the scalar-only :func:`qrotvec`, :func:`q_axis`,
  :func:`qmul_axis` and :func:`inv_i_plus_skew`;
* the baro loop (gains from :func:`insdesign.models.error_model.pinson.baro_gains`):
  :func:`baro_loop`.

Loops
-----
The objective's pass over the grid (:func:`objective_sums`), its backward sweep of
the transition matrices (:func:`segment_sweep`) and the gyrocompass of a candidate law
(:func:`gyrocompass_filter`), for :class:`insdesign.analyses.objective.NavigationObjective`.

Interrupts
----------
The loops are called through :func:`interruptible`: a signal received under the command
line's policy (:mod:`insdesign.core.interrupt`) stops the next call before it starts, and the
``SystemError`` that numba's dispatcher raises when a ``KeyboardInterrupt`` arrives while
it prepares a call is the interrupt again, never an analysis failure.

A damaged cache file (a ``*.nbi`` index or ``*.nbc`` data file that cannot be read, e.g.
after a write cut short) is a cache miss: an :class:`~insdesign.core.errors.InsDesignWarning`
names the file, which is removed, and the kernel is compiled again.

numba's on-disk cache of a loop does not notice a change of an inlined function in
another file: after editing a formula in ``earth`` or ``frames``, delete the ``*.nbi`` /
``*.nbc`` files in ``insdesign/__pycache__``.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
from typing import Callable

import numba
import numpy as np
from numba.core.caching import FunctionCache, IndexDataCacheFile

from insdesign.core import earth, frames

__all__ = ["jit", "radii", "gravity", "earth_rate", "transport_rate", "nav_terms", "qmul",
           "q_rotate", "q_rotate_t", "qrotvec", "q_axis", "qmul_axis", "inv_i_plus_skew",
           "baro_loop", "segment_sweep", "objective_sums", "gyrocompass_filter"]


#: The fast-math flags of ``jit(reassociate=True)``: reordered sums and fused
#: multiply-adds, nothing that changes the handling of NaN, infinity or signed zeros.
REASSOCIATE = ("reassoc", "contract")


def jit(fn: Callable | None = None, *, inline: bool = False, reassociate: bool = False):
    """Compile ``fn`` with the package's numba policy.

    Parameters
    ----------
    fn : callable, optional
        The function to compile; without it, returns a decorator.
    inline : bool
        Inline the function into its compiled callers (``inline="always"``), for small
        scalar helpers called inside hot loops.
    reassociate : bool
        Let the compiler reorder sums and fuse multiply-adds (LLVM ``reassoc``,
        ``contract``: :data:`REASSOCIATE`), so that dot-product loops vectorise. The
        results change by rounding only (a few 1e-15 relative); no assumption about
        NaN or infinity is made. For the linear-algebra loops of the objective only.

    Returns
    -------
    numba dispatcher (or a decorator)
    """
    opts = dict(cache=True, nogil=True)
    if reassociate:
        opts["fastmath"] = set(REASSOCIATE)
    if inline:
        opts["inline"] = "always"
    if fn is None:
        return lambda f: _checked_cache(numba.njit(**opts)(f))
    return _checked_cache(numba.njit(**opts)(fn))


class _CheckedCacheFile(IndexDataCacheFile):
    """numba's cache index and data files, where a damaged file is a cache miss: a
    warning, the file removed, and the kernel compiled again (which writes a new index).
    Without it an unreadable ``*.nbi`` / ``*.nbc`` (a write cut short, a full disk) is an
    ``UnpicklingError`` or ``EOFError`` on every call until someone deletes it."""

    def _load_index(self):
        try:
            return super()._load_index()
        except Exception as exc:  # noqa: BLE001 - whatever the damage, it is a miss
            _damaged(self._index_path, exc)
            return {}

    def _load_data(self, name):
        try:
            return super()._load_data(name)
        except OSError:
            raise              # numba's own "removed meanwhile": a miss already
        except Exception as exc:  # noqa: BLE001
            _damaged(self._data_path(name), exc)
            raise OSError(f"damaged cache file {name}") from None


class _CheckedCache(FunctionCache):
    """A function's cache whose entry that cannot be rebuilt is a miss (see
    :class:`_CheckedCacheFile`)."""

    def load_overload(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception as exc:  # noqa: BLE001
            _damaged(self._cache_path, exc)
            return None


def _damaged(path: str, exc: BaseException) -> None:
    import warnings

    from insdesign.core.errors import InsDesignWarning
    with contextlib.suppress(OSError):
        if os.path.isfile(path):
            os.unlink(path)
    warnings.warn(f"the compiled-kernel cache file {path} was damaged "
                  f"({type(exc).__name__}: {str(exc)[:80]}); it is compiled again and "
                  f"the cache rebuilt", InsDesignWarning, stacklevel=2)


def _checked_cache(dispatcher):
    """Give ``dispatcher``'s on-disk cache the checks of :class:`_CheckedCacheFile`."""
    cache = getattr(dispatcher, "_cache", None)
    if type(cache) is FunctionCache:
        cache.__class__ = _CheckedCache
        if type(getattr(cache, "_cache_file", None)) is IndexDataCacheFile:
            cache._cache_file.__class__ = _CheckedCacheFile
    return dispatcher


# ---------------------------------------------------------------- WGS-84 (earth's text)

#: ``(M + h, N + h)`` [m] from ``sin lat`` and altitude: :func:`insdesign.core.earth.radii_sinlat`.
radii = jit(earth.radii_sinlat, inline=True)
#: Normal gravity [m/s^2]: :func:`insdesign.core.earth.gravity_sinlat`.
gravity = jit(earth.gravity_sinlat, inline=True)
#: ``(north, up)`` Earth rate [rad/s]: :func:`insdesign.core.earth.earth_rate_sinlat`.
earth_rate = jit(earth.earth_rate_sinlat, inline=True)
#: Transport rate ``omega_en_n`` [rad/s]: :func:`insdesign.core.earth.transport_rate_sinlat`.
transport_rate = jit(earth.transport_rate_sinlat, inline=True)


@jit(inline=True)
def nav_terms(sl, cl, alt, ve, vn, vu):
    """Earth rate, transport rate and ``G = g_n - (2 w_ie + w_en) x V`` in ENU (eq. 1).

    Returns ``(wie_y, wie_z, wen_x, wen_y, wen_z, G_x, G_y, G_z, M + h, N + h)``
    (``wie_x = 0``) from ``sin lat``, ``cos lat``, altitude [m] and velocity [m/s].
    """
    rm, rn = radii(sl, alt)
    wie_y, wie_z = earth_rate(sl, cl)
    wen_x, wen_y, wen_z = transport_rate(sl, cl, rm, rn, ve, vn)
    ax = wen_x
    ay = 2.0 * wie_y + wen_y
    az = 2.0 * wie_z + wen_z
    g = gravity(sl, alt)
    gx = -(ay * vu - az * vn)
    gy = -(az * ve - ax * vu)
    gz = -g - (ax * vn - ay * ve)
    return wie_y, wie_z, wen_x, wen_y, wen_z, gx, gy, gz, rm, rn


# ---------------------------------------------------------------- quaternions

#: Hamilton product of two scalar-first quaternions given as components:
#: :func:`insdesign.core.frames.quat_product`.
qmul = jit(frames.quat_product, inline=True)
_dcm = jit(frames.quat_dcm_elements, inline=True)


@jit(inline=True)
def q_rotate(q0, q1, q2, q3, x, y, z):
    """``C_ab v`` for the unit quaternion ``q_ab`` and ``v = (x, y, z)`` in ``b``."""
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = _dcm(q0, q1, q2, q3)
    return (c00 * x + c01 * y + c02 * z, c10 * x + c11 * y + c12 * z,
            c20 * x + c21 * y + c22 * z)


@jit(inline=True)
def q_rotate_t(q0, q1, q2, q3, x, y, z):
    """``C_ab^T v = C_ba v`` for the unit quaternion ``q_ab`` and ``v = (x, y, z)`` in ``a``."""
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = _dcm(q0, q1, q2, q3)
    return (c00 * x + c10 * y + c20 * z, c01 * x + c11 * y + c21 * z,
            c02 * x + c12 * y + c22 * z)


@jit(inline=True)
def qrotvec(x, y, z):
    """Quaternion of the rotation vector ``(x, y, z)`` [rad]."""
    a2 = x * x + y * y + z * z
    if a2 < 1e-2:   # series, truncation below 1e-19 (|angle| < 0.1 rad)
        c = 1.0 - a2 * (1.0 / 8.0 - a2 * (1.0 / 384.0 - a2 * (1.0 / 46080.0
                                                               - a2 / 10321920.0)))
        k = 0.5 - a2 * (1.0 / 48.0 - a2 * (1.0 / 3840.0 - a2 * (1.0 / 645120.0
                                                                - a2 / 185794560.0)))
    else:
        a = math.sqrt(a2)
        c = math.cos(0.5 * a)
        k = math.sin(0.5 * a) / a
    return c, k * x, k * y, k * z


@jit(inline=True)
def q_axis(axis, angle):
    """Quaternion of a rotation by ``angle`` [rad] about the coordinate axis ``axis``
    (0, 1, 2 for x, y, z)."""
    c = math.cos(0.5 * angle)
    s = math.sin(0.5 * angle)
    if axis == 0:
        return c, s, 0.0, 0.0
    if axis == 1:
        return c, 0.0, s, 0.0
    return c, 0.0, 0.0, s


@jit(inline=True)
def qmul_axis(a, axis, angle):
    """``a * q_axis(axis, angle)`` for a quaternion tuple ``a``, skipped for a zero angle."""
    if angle == 0.0:
        return a
    b = q_axis(axis, angle)
    return qmul(a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3])


@jit(inline=True)
def inv_i_plus_skew(ax, ay, az, x, y, z):
    """``(I + [a x])^-1 x``, exactly: ``(I + S)^-1 = I + (S^2 - S) / (1 + |a|^2)``."""
    # S x = a x x
    sx = ay * z - az * y
    sy = az * x - ax * z
    sz = ax * y - ay * x
    # S^2 x = a x (a x x)
    ssx = ay * sz - az * sy
    ssy = az * sx - ax * sz
    ssz = ax * sy - ay * sx
    d = 1.0 + ax * ax + ay * ay + az * az
    return x + (ssx - sx) / d, y + (ssy - sy) / d, z + (ssz - sz) / d


# ---------------------------------------------------------------- the baro loop

@jit(inline=True)
def baro_loop(dalt, h, k1, k2):
    """One step ``h`` [s] of the baro-damped vertical loop on ``dalt = h - h_baro`` [m]:
    the decrements ``(h K1 dalt, h K2 dalt)`` of the altitude [m] and the vertical
    velocity [m/s] (``h' -= K1 dalt``, ``v_U' -= K2 dalt``; gains from
    :func:`insdesign.models.error_model.pinson.baro_gains`)."""
    return h * k1 * dalt, h * (k2 * dalt)


# ---------------------------------------------------------------- the objective's loops
# The objective (:mod:`insdesign.analyses.objective`) factors its kernels through the 9 error
# states at the end times: for step k in segment s (``seg_end[s-1] <= k < seg_end[s]``,
# the segments ending at the end times), ``W_jk = P_s[j] Z_k``, with ``Z_k = Phi(t_e,
# t_k+1) Gamma_k B C_nb,k`` (9 x 3, ``t_e = seg_end[s] dt``) and ``P_s`` the weighted
# horizontal rows of ``Phi(t_j, t_e)``. A pass over the grid then accumulates 9-vectors,
# mapped to the R rows only at the ends of the segments.

@jit
def segment_sweep(Phi, seg_end):
    """``Lam_k = Phi(t_e, t_k+1)`` (K, 9, 9) for every step before the last segment end,
    by one backward sweep: ``Lam = I`` at the last step of each segment, then
    ``Lam_k = Lam_k+1 Phi_k+1``.

    Parameters
    ----------
    Phi : ndarray (K, n, n)
        Step transition matrices ``expm(F_k dt)``.
    seg_end : ndarray of int (S,)
        Increasing segment ends (step counts, at most K).
    """
    K, n, _ = Phi.shape
    lam = np.zeros((K, n, n))
    L = np.zeros((n, n))
    T = np.zeros((n, n))
    s = seg_end.size - 1
    for k in range(seg_end[s] - 1, -1, -1):
        if s >= 0 and k + 1 == seg_end[s]:
            L[:, :] = 0.0
            for i in range(n):
                L[i, i] = 1.0
            s -= 1
        else:                                   # L <- L Phi_k+1
            for i in range(n):
                for j in range(n):
                    acc = 0.0
                    for m in range(n):
                        acc += L[i, m] * Phi[k + 1, m, j]
                    T[i, j] = acc
            L[:, :] = T
        lam[k] = L
    return lam


@jit
def objective_sums(Z, P, seg_end, V, ca, sa, dalpha, cb, sb, dbeta, has_alpha, has_beta,
                   sub_w, eps, gm_block, gm_rho, gm_rate, white_on):
    """The kernel vectors and quadratic forms of
    :class:`insdesign.analyses.objective.NavigationObjective` for a batch of laws, in one pass
    over the grid.

    For each law ``n``, step ``k`` and node ``s`` (weight ``w_s``):
    ``C_bs = R_x(beta) R_z(alpha)`` (eq. 9), the sensed signals ``sig = C_sb v_b +
    omega_bs_s`` (gyro, ``v_b = omega_ib_b``) or ``C_sb f_b`` (accel), and the kernel of
    sensor axis ``i``, ``E_i = sum_m Z_k[:, m] C_mi`` (9). The R rows are ``E, N`` at
    each end time ``j`` (row ``2 j``, ``2 j + 1``). Per triad ``t`` and axis ``i``:

    * ``dp[t, n, 3 u + i, r] = sum_ks w_s (P E_i)_r u`` for ``u`` = 1, ``sig_0``,
      ``sig_1``, ``sig_2``, ``sqrt(sig_i^2 + eps_i^2)`` (``u`` = 0-4; the last for the
      gyros only): the horizontal error at each end time per unit random constant;
    * ``dg[t, n, i, r]``: the same for ``u = 1`` weighted by ``exp(-t / tau)`` at the
      middle of each Gauss-Markov block (the response to the Gauss-Markov state's
      initial value);
    * ``white[t, n, i, j, :] = sum_ks w_s (a^T E_i)(b^T E_i)`` for the row pairs
      ``(a, b)`` = (E, E), (N, N), (E, N) of end ``j`` (only where ``white_on[t]``);
    * ``gm[t, n, i, j, :] = sum_ab x_a y_b rho^|a-b|`` over the block sums of ``w_s P
      E_i`` over ``gm_block[t, i]`` steps (``rho = gm_rho[t, i]``) for the same row
      pairs, by the recursion of :func:`insdesign.analyses.objective.gm_quadratic`.

    Parameters
    ----------
    Z : ndarray (2, K, 3, 9)
        Factored kernels of the gyro and accel errors per body axis.
    P : ndarray (S, R, 9)
        Rows of each segment, ``R = 2 M``.
    seg_end : ndarray of int (S,)
        Segment ends [steps], one per end time.
    V : ndarray (2, K, 3)
        Body rate [rad/s] and specific force [m/s^2].
    ca, sa, dalpha, cb, sb, dbeta : ndarray (K, S, N)
        cos, sin and rate [rad/s] of the inner and outer angles (read only where
        ``has_alpha`` / ``has_beta``).
    sub_w : ndarray (S,)
        Node weights (summing to 1).
    eps : ndarray (3,)
        Smoothing of ``|sig_i|`` [rad/s] per gyro axis.
    gm_block : ndarray of int (2, 3)
        Gauss-Markov block length [steps] per triad and axis.
    gm_rho : ndarray (2, 3)
        Correlation of consecutive blocks.
    gm_rate : ndarray (2, 3)
        ``dt / tau`` per triad and axis.
    white_on : ndarray of bool (2,)
        Whether to form the white-noise sums of each triad.

    Returns
    -------
    dp : ndarray (2, N, 15, R)
    dg : ndarray (2, N, 3, R)
    white, gm : ndarray (2, N, 3, M, 3)
    """
    nseg, R, _ = P.shape
    M = R // 2
    S = sub_w.size
    N = ca.shape[2] if has_alpha else (cb.shape[2] if has_beta else 1)
    last = seg_end[nseg - 1]
    # 9-state sums of the current segment: rows 0-2 the block sums of w E_i, then
    # E_i u for u = sig_0 (3-5), sig_1 (6-8), sig_2 (9-11), |sig_i| (12-14)
    acc = np.zeros((2, N, 15, 9))
    X = np.zeros((2, N, 3, 9, 9))           # sum w E_i E_i^T of the segment (upper part)
    dp = np.zeros((2, N, 15, R))            # rows 0-2: the bias sums
    dg = np.zeros((2, N, 3, R))
    blk = np.zeros((2, N, 3, R))
    gS = np.zeros((2, N, 3, R))
    blk0 = np.zeros((2, 3), dtype=np.int64)
    gm = np.zeros((2, N, 3, M, 3))
    white = np.zeros((2, N, 3, M, 3))
    y = np.zeros((R, 9))
    E = np.zeros((4, 27))                  # E_i of the (1, 2 or 4) steps, (i, r)
    cu = np.zeros((4, 4))                   # their w, w sig_0, w sig_1, w sig_2
    ab = np.zeros((4, 3))                   # and w |sig_i|
    Cc = np.zeros((4, 9))                   # C_bs, row-major
    rt = np.zeros((4, 3))                   # omega_bs_s
    A = acc.reshape(2, N, 5, 27)         # the same, (u, i) rows of 27 = 3 x 9
    seg = 0
    k = 0
    while k < last:
        # up to four steps at once (one pass over the accumulators), the last of them
        # the only one that may end a segment or a Gauss-Markov block
        nk = 0
        while nk < 4:
            kk = k + nk
            nk += 1
            ends = kk + 1 == last or kk + 1 == seg_end[seg]
            for t in range(2):
                for i in range(3):
                    ends = ends or (kk + 1) % gm_block[t, i] == 0
            if ends:
                break
        if nk == 3:
            nk = 2
        for s in range(S):
            ws = sub_w[s]
            for n in range(N):
                for h in range(nk):
                    kk = k + h
                    c_a, s_a, c_b, s_b = 1.0, 0.0, 1.0, 0.0
                    r0, r1, r2 = 0.0, 0.0, 0.0
                    if has_alpha:
                        c_a, s_a = ca[kk, s, n], sa[kk, s, n]
                        r2 = dalpha[kk, s, n]
                    if has_beta:
                        c_b, s_b = cb[kk, s, n], sb[kk, s, n]
                        db = dbeta[kk, s, n]
                        r0, r1 = db * c_a, db * -s_a
                    Cc[h, 0], Cc[h, 1], Cc[h, 2] = c_a, -s_a, 0.0
                    Cc[h, 3], Cc[h, 4], Cc[h, 5] = c_b * s_a, c_b * c_a, -s_b
                    Cc[h, 6], Cc[h, 7], Cc[h, 8] = s_b * s_a, s_b * c_a, c_b
                    rt[h, 0], rt[h, 1], rt[h, 2] = r0, r1, r2
                for t in range(2):
                    for h in range(nk):
                        kk = k + h
                        c00, c01, c02 = Cc[h, 0], Cc[h, 1], Cc[h, 2]
                        c10, c11, c12 = Cc[h, 3], Cc[h, 4], Cc[h, 5]
                        c20, c21, c22 = Cc[h, 6], Cc[h, 7], Cc[h, 8]
                        v0, v1, v2 = V[t, kk, 0], V[t, kk, 1], V[t, kk, 2]
                        s0 = c00 * v0 + c10 * v1 + c20 * v2
                        s1 = c01 * v0 + c11 * v1 + c21 * v2
                        s2 = c02 * v0 + c12 * v1 + c22 * v2
                        if t == 0:
                            s0 += rt[h, 0]
                            s1 += rt[h, 1]
                            s2 += rt[h, 2]
                            ab[h, 0] = ws * math.sqrt(s0 * s0 + eps[0] * eps[0])
                            ab[h, 1] = ws * math.sqrt(s1 * s1 + eps[1] * eps[1])
                            ab[h, 2] = ws * math.sqrt(s2 * s2 + eps[2] * eps[2])
                        cu[h, 0], cu[h, 1], cu[h, 2], cu[h, 3] = ws, ws * s0, ws * s1, ws * s2
                        if has_beta:
                            for r in range(9):
                                d0, d1, d2 = Z[t, kk, 0, r], Z[t, kk, 1, r], Z[t, kk, 2, r]
                                E[h, r] = d0 * c00 + d1 * c10 + d2 * c20
                                E[h, 9 + r] = d0 * c01 + d1 * c11 + d2 * c21
                                E[h, 18 + r] = d0 * c02 + d1 * c12 + d2 * c22
                        else:                      # C_bs = R_z(alpha)
                            for r in range(9):
                                d0, d1 = Z[t, kk, 0, r], Z[t, kk, 1, r]
                                E[h, r] = d0 * c00 + d1 * c10
                                E[h, 9 + r] = d0 * c01 + d1 * c11
                                E[h, 18 + r] = Z[t, kk, 2, r]
                        if white_on[t]:
                            for i in range(3):
                                for a in range(9):
                                    ea = ws * E[h, 9 * i + a]
                                    for b in range(a, 9):
                                        X[t, n, i, a, b] += ea * E[h, 9 * i + b]
                    if nk == 4:                    # rows (u, i): E_i u, four steps
                        for u in range(4):
                            x0, x1, x2, x3 = cu[0, u], cu[1, u], cu[2, u], cu[3, u]
                            for j in range(27):
                                A[t, n, u, j] += ((x0 * E[0, j] + x1 * E[1, j])
                                                  + (x2 * E[2, j] + x3 * E[3, j]))
                        if t == 0:                 # |sig_i|: the gyros' asymmetry
                            for i in range(3):
                                x0, x1, x2, x3 = ab[0, i], ab[1, i], ab[2, i], ab[3, i]
                                for r in range(9):
                                    j = 9 * i + r
                                    A[t, n, 4, j] += ((x0 * E[0, j] + x1 * E[1, j])
                                                      + (x2 * E[2, j] + x3 * E[3, j]))
                    elif nk == 2:                  # both steps
                        for u in range(4):
                            x0, x1 = cu[0, u], cu[1, u]
                            for j in range(27):
                                A[t, n, u, j] += x0 * E[0, j] + x1 * E[1, j]
                        if t == 0:                 # |sig_i|: the gyros' asymmetry
                            for i in range(3):
                                x0, x1 = ab[0, i], ab[1, i]
                                for r in range(9):
                                    A[t, n, 4, 9 * i + r] += (x0 * E[0, 9 * i + r]
                                                              + x1 * E[1, 9 * i + r])
                    else:
                        for u in range(4):
                            x0 = cu[0, u]
                            for j in range(27):
                                A[t, n, u, j] += x0 * E[0, j]
                        if t == 0:
                            for i in range(3):
                                x0 = ab[0, i]
                                for r in range(9):
                                    A[t, n, 4, 9 * i + r] += x0 * E[0, 9 * i + r]
        k += nk - 1                         # the last step of the group
        seg_done = k + 1 == seg_end[seg]
        r0 = 2 * seg                        # the rows of the ends not passed yet
        for t in range(2):
            for i in range(3):
                blk_done = (k + 1) % gm_block[t, i] == 0 or k == last - 1
                if not (seg_done or blk_done):
                    continue
                for n in range(N):             # this segment's part of the block sums
                    for r in range(r0, R):
                        x = 0.0
                        for j in range(9):
                            x += P[seg, r, j] * acc[t, n, i, j]
                        blk[t, n, i, r] += x
                    for j in range(9):
                        acc[t, n, i, j] = 0.0
                if not blk_done:
                    continue
                rho = gm_rho[t, i]
                decay = math.exp(-gm_rate[t, i] * 0.5 * (blk0[t, i] + k + 1))
                blk0[t, i] = k + 1
                for n in range(N):
                    for j in range(M):
                        bE, bN = blk[t, n, i, 2 * j], blk[t, n, i, 2 * j + 1]
                        sE, sN = gS[t, n, i, 2 * j], gS[t, n, i, 2 * j + 1]
                        gm[t, n, i, j, 0] += bE * bE + 2.0 * bE * sE
                        gm[t, n, i, j, 1] += bN * bN + 2.0 * bN * sN
                        gm[t, n, i, j, 2] += bE * bN + bE * sN + bN * sE
                    for r in range(R):
                        b = blk[t, n, i, r]
                        gS[t, n, i, r] = rho * (gS[t, n, i, r] + b)
                        dp[t, n, i, r] += b
                        dg[t, n, i, r] += decay * b
                        blk[t, n, i, r] = 0.0
        if seg_done:
            for t in range(2):
                for n in range(N):
                    for q in range(3, 15):
                        for r in range(r0, R):
                            x = 0.0
                            for j in range(9):
                                x += P[seg, r, j] * acc[t, n, q, j]
                            dp[t, n, q, r] += x
                        for j in range(9):
                            acc[t, n, q, j] = 0.0
                    if not white_on[t]:
                        continue
                    for i in range(3):
                        for a in range(9):           # symmetric: the lower part
                            for b in range(a):
                                X[t, n, i, a, b] = X[t, n, i, b, a]
                        for r in range(r0, R):
                            for a in range(9):
                                x = 0.0
                                for b in range(9):
                                    x += X[t, n, i, a, b] * P[seg, r, b]
                                y[r, a] = x
                        for j in range(seg, M):
                            eE, eN, eC = 0.0, 0.0, 0.0
                            for a in range(9):
                                eE += P[seg, 2 * j, a] * y[2 * j, a]
                                eN += P[seg, 2 * j + 1, a] * y[2 * j + 1, a]
                                eC += P[seg, 2 * j, a] * y[2 * j + 1, a]
                            white[t, n, i, j, 0] += eE
                            white[t, n, i, j, 1] += eN
                            white[t, n, i, j, 2] += eC
                        for a in range(9):
                            for b in range(9):
                                X[t, n, i, a, b] = 0.0
            seg += 1
        k += 1
    return dp, dg, white, gm


@jit(reassociate=True)
def gyrocompass_filter(A, Bz, Qnn, Qnz, d, qzz, Pnn, Pnz, Pzz, iv, hv, r):
    """The covariance of a stationary alignment filter (the gyrocompass of
    :mod:`insdesign.analyses.objective.gyrocompass`), on its blocks.

    Per step ``k``: ``P <- Phi P Phi^T + Q`` with ``Phi = [[A, Bz_k], [0, diag d]]``,
    ``Q = [[Qnn_k, Qnz_k], [Qnz_k^T, diag qzz]]``, then the update with the measurement
    ``y = hv * x[iv] + v`` (``cov v = r I``): ``P <- P - U S^-1 U^T``, ``U = P[:, iv]
    diag(hv)``, ``S = diag(hv) P[iv, iv] diag(hv) + r I``.

    Parameters
    ----------
    A : ndarray (nn, nn)
    Bz : ndarray (N, nn, nz)
    Qnn : ndarray (N or 1, nn, nn)
    Qnz : ndarray (N or 1, nn, nz)
    d, qzz : ndarray (nz,)
    Pnn, Pnz, Pzz : ndarray
        The prior blocks (updated in place).
    iv : ndarray of int (3,)
        Measured states.
    hv : ndarray (3,)
        Their measurement scale.
    r : float
        Measurement noise variance.

    Returns
    -------
    Pnn, Pnz : ndarray
        The final navigation block and cross block.
    """
    N, nn, nz = Bz.shape
    nm = iv.size
    T = np.empty((nn, nn))
    M = np.empty((nn, nz))
    Un = np.empty((nn, nm))
    Uz = np.empty((nz, nm))
    Wn = np.empty((nn, nm))
    Wz = np.empty((nz, nm))
    S = np.empty((nm, nm))
    Si = np.empty((nm, nm))
    for k in range(N):
        kq = 0 if Qnn.shape[0] == 1 else k
        kz = 0 if Qnz.shape[0] == 1 else k
        # M = A Pnz + B Pzz ; T = A Pnn + B Pzn (Pnn, Pzz symmetric: rows read, so
        # that every inner loop runs along contiguous memory)
        for i in range(nn):
            for c in range(nz):
                acc = 0.0
                for b in range(nz):
                    acc += Bz[k, i, b] * Pzz[c, b]
                M[i, c] = acc
            for b in range(nn):
                aib = A[i, b]
                for c in range(nz):
                    M[i, c] += aib * Pnz[b, c]
            for j in range(nn):
                acc = 0.0
                for b in range(nn):
                    acc += A[i, b] * Pnn[j, b]
                for b in range(nz):
                    acc += Bz[k, i, b] * Pnz[j, b]
                T[i, j] = acc
        for i in range(nn):
            for j in range(i, nn):
                acc = Qnn[kq, i, j]
                for b in range(nn):
                    acc += T[i, b] * A[j, b]
                for b in range(nz):
                    acc += M[i, b] * Bz[k, j, b]
                Pnn[i, j] = acc
                Pnn[j, i] = acc
            for c in range(nz):
                Pnz[i, c] = M[i, c] * d[c] + Qnz[kz, i, c]
        for a in range(nz):
            for c in range(a, nz):
                x = d[a] * Pzz[a, c] * d[c]
                if a == c:
                    x += qzz[a]
                Pzz[a, c] = x
                Pzz[c, a] = x
        # the update
        for m in range(nm):
            v = iv[m]
            for i in range(nn):
                Un[i, m] = Pnn[i, v] * hv[m]
            for c in range(nz):
                Uz[c, m] = Pnz[v, c] * hv[m]
        for m in range(nm):
            for m2 in range(nm):
                S[m, m2] = Un[iv[m], m2] * hv[m]      # hv_m P[v_m, v_m2] hv_m2
            S[m, m] += r
        if nm == 3:                    # the zero-velocity update: the 3 x 3 inverse by
            s00, s01, s02 = S[0, 0], S[0, 1], S[0, 2]      # cofactors (no LAPACK call)
            s10, s11, s12 = S[1, 0], S[1, 1], S[1, 2]
            s20, s21, s22 = S[2, 0], S[2, 1], S[2, 2]
            c00 = s11 * s22 - s12 * s21
            c01 = s12 * s20 - s10 * s22
            c02 = s10 * s21 - s11 * s20
            det = 1.0 / (s00 * c00 + s01 * c01 + s02 * c02)
            Si[0, 0], Si[1, 0], Si[2, 0] = c00 * det, c01 * det, c02 * det
            Si[0, 1] = (s02 * s21 - s01 * s22) * det
            Si[1, 1] = (s00 * s22 - s02 * s20) * det
            Si[2, 1] = (s01 * s20 - s00 * s21) * det
            Si[0, 2] = (s01 * s12 - s02 * s11) * det
            Si[1, 2] = (s02 * s10 - s00 * s12) * det
            Si[2, 2] = (s00 * s11 - s01 * s10) * det
        else:
            Si[:, :] = np.linalg.inv(S)
        for i in range(nn):
            for m in range(nm):
                acc = 0.0
                for m2 in range(nm):
                    acc += Un[i, m2] * Si[m2, m]
                Wn[i, m] = acc
        for c in range(nz):
            for m in range(nm):
                acc = 0.0
                for m2 in range(nm):
                    acc += Uz[c, m2] * Si[m2, m]
                Wz[c, m] = acc
        for i in range(nn):
            for j in range(i, nn):
                acc = 0.0
                for m in range(nm):
                    acc += Wn[i, m] * Un[j, m]
                Pnn[i, j] -= acc
                if j != i:
                    Pnn[j, i] -= acc
            for c in range(nz):
                acc = 0.0
                for m in range(nm):
                    acc += Wn[i, m] * Uz[c, m]
                Pnz[i, c] -= acc
        for a in range(nz):
            for c in range(a, nz):
                acc = 0.0
                for m in range(nm):
                    acc += Wz[a, m] * Uz[c, m]
                Pzz[a, c] -= acc
                if c != a:
                    Pzz[c, a] -= acc
    return Pnn, Pnz


def interruptible(kernel):
    """``kernel`` (a compiled loop) behind a Python call that honours interrupts (see
    the module docstring): :func:`insdesign.core.interrupt.check` before the call, and after
    a ``SystemError`` of the dispatcher. The compiled dispatcher is ``.compiled``."""
    from insdesign.core import interrupt

    @functools.wraps(kernel.py_func)
    def call(*args):
        interrupt.check()
        try:
            return kernel(*args)
        except SystemError as exc:
            interrupt.check(exc)
            raise
    call.compiled = kernel
    return call


segment_sweep = interruptible(segment_sweep)
objective_sums = interruptible(objective_sums)
gyrocompass_filter = interruptible(gyrocompass_filter)

"""The objective's source terms: each error source's contribution to the horizontal
covariance, from the compiled pass's sums.

Each source term (:data:`SOURCE_TERMS`) is one function of the sums (:class:`Sums`)
that returns its contribution to the 2 x 2 horizontal covariance at every end time,
``(N, M, 2, 2)`` [m^2]; a new source is one such function and one registry entry here.
:class:`~insdesign.analyses.objective.evaluation.NavigationObjective` adds them up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from numpy.typing import NDArray

from insdesign.analyses.objective.initial import (
    SENSOR_SOURCE,
    sensor_kernel_index,
)

__all__ = ["SOURCES", "SOURCE_TERMS", "Sums", "gm_quadratic"]


@dataclass
class Sums:
    """The compiled pass's sums for a batch of N laws
    (:func:`insdesign.kernels.objective.objective_sums`), rows ``E, N`` of the M end times.

    Attributes
    ----------
    dp : ndarray (2, N, 15, 2M)
        Horizontal error per unit random constant (triad, law, ``3 u + axis``, row).
    dg : ndarray (2, N, 3, 2M)
        Per unit initial value of each Gauss-Markov state.
    white, gm : ndarray (2, N, 3, M, 3)
        White-noise and Gauss-Markov forms (EE, NN, EN) per unit density / sigma^2.
    initial : list
        The :class:`~insdesign.analyses.objective.initial.InitialState` of each law.
    walk : dict
        The rate-random-walk covariances ``"<triad>.rrw" -> (N, M, 2, 2)``
        (:mod:`insdesign.analyses.objective.bias_walk`).
    """

    dp: NDArray
    dg: NDArray
    white: NDArray
    gm: NDArray
    initial: list
    walk: dict = field(default_factory=dict)


def _outer(v: NDArray) -> NDArray:
    """(N, 2M) rows -> (N, M, 2, 2) outer products per end time."""
    v = v.reshape(v.shape[0], -1, 2)
    return v[..., :, None] * v[..., None, :]


def _pairs(x: NDArray) -> NDArray:
    """(N, M, 3) (EE, NN, EN) -> (N, M, 2, 2)."""
    out = np.empty(x.shape[:-1] + (2, 2))
    out[..., 0, 0], out[..., 1, 1] = x[..., 0], x[..., 1]
    out[..., 0, 1] = out[..., 1, 0] = x[..., 2]
    return out


def triad(ob, t: int):
    """The sensor triad ``t`` (0 gyro, 1 accelerometer) of an objective's IMU spec."""
    return ob.spec.gyro if t == 0 else ob.spec.accel


# ----------------------------------------------------------------- source terms

def bias_term(ob, s: Sums, t: int) -> NDArray:
    """Turn-on bias ``b_i`` (a random constant, signal 1)."""
    tri = triad(ob, t)
    return sum(tri.bias[i] ** 2 * _outer(s.dp[t, :, i]) for i in range(3))


def scale_factor_term(ob, s: Sums, t: int) -> NDArray:
    """Scale factor ``k_i``: signal ``sig_i`` (the sensed rate or specific force)."""
    tri = triad(ob, t)
    return sum(tri.scale_factor[i] ** 2 * _outer(s.dp[t, :, 3 * (1 + i) + i])
               for i in range(3))


def misalignment_term(ob, s: Sums, t: int) -> NDArray:
    """Misalignment ``m_ij`` (axis ``i`` senses ``sig_j``), each a random constant."""
    tri = triad(ob, t)
    return sum(tri.misalignment[i] ** 2 * _outer(s.dp[t, :, 3 * (1 + j) + i])
               for i in range(3) for j in range(3) if j != i)


def asymmetry_term(ob, s: Sums, t: int) -> NDArray:
    """Gyro scale-factor asymmetry: signal ``|sig_i|`` (rounded, ``abs_smoothing``)."""
    tri = triad(ob, t)
    return sum(tri.scale_factor_asymmetry[i] ** 2 * _outer(s.dp[t, :, 12 + i])
               for i in range(3))


def white_term(ob, s: Sums, t: int) -> NDArray:
    """White noise (ARW, VRW) of density ``n_i``: ``(n_i^2 / dt)`` times its form."""
    tri = triad(ob, t)
    w = s.white[t] if ob._white_law[t] else np.broadcast_to(
        ob._white_const[t], s.white[t].shape)
    return sum(tri.noise_density[i] ** 2 / ob.dt * _pairs(w[:, i]) for i in range(3))


def gauss_markov_term(ob, s: Sums, t: int) -> NDArray:
    """Gauss-Markov bias instability (stationary, sigma and tau), on blocks of
    ``L <= tau / 100`` steps."""
    tri = triad(ob, t)
    return sum(tri.bias_instability[i] ** 2 * _pairs(s.gm[t, :, i]) for i in range(3))


def walk_term(ob, s: Sums, t: int) -> NDArray:
    """Rate random walk (a bias that walks from zero at the mission start)."""
    return s.walk["gyro.rrw" if t == 0 else "accel.rrw"]


def alignment_term(ob, s: Sums, t: int | None = None) -> NDArray:
    """The initial state (:mod:`insdesign.analyses.objective.initial`): ``Y P_nn Y^T`` and the
    correlation of the alignment with the sensor errors of the included sources."""
    N = s.dp.shape[1]
    Y = ob._Y                                                     # (M, 2, 9)
    M = Y.shape[0]
    out = np.zeros((N, M, 2, 2))
    for n, st in enumerate(s.initial):
        if st.zero:
            continue
        key = ("YPY", id(ob))                 # shared by the phases of one law
        ypy = st.cache.get(key)
        if ypy is None:
            ypy = st.cache[key] = np.einsum("mai,ij,mbj->mab", Y, st.P_nn, Y,
                                            optimize=True)
        out[n] = ypy
        g = _gather(ob, st)
        if g is None:
            continue
        cols, isdp, tt, q, yc = g
        k = np.where(isdp[:, None], s.dp[tt, n, q], s.dg[tt, n, np.minimum(q, 2)])
        cross = np.einsum("mac,cmb->mab", yc, k.reshape(-1, M, 2))
        out[n] += cross + np.swapaxes(cross, 1, 2)
    return out


def _gather(ob, st):
    """Where the response of each correlated sensor state of ``st`` is kept, and
    ``Y P_nz`` of those states (cached on the state)."""
    key = ("gather", id(ob))
    hit = st.cache.get(key)
    if hit is not None or key in st.cache:
        return hit
    rows = []
    for c, name in enumerate(st.sensor_names):
        where = sensor_kernel_index(name)
        if where is None or SENSOR_SOURCE[name.partition("_")[0]] not in ob.sources \
                or not np.any(st.P_nz[:, c]):
            continue
        rows.append((c, where[0] == "dp", where[1], where[2]))
    out = None
    if rows:
        cols, isdp, tt, q = (np.array(x) for x in zip(*rows))
        out = (cols, isdp.astype(bool), tt.astype(int), q.astype(int),
               ob._Y @ st.P_nz[:, cols])                          # (M, 2, nc)
    st.cache[key] = out
    return out


#: Source group -> (term function, triad: 0 gyro, 1 accel, None). The groups, in this
#: order, are :data:`SOURCES`.
SOURCE_TERMS: dict[str, tuple[Callable, int | None]] = {
    "gyro.bias": (bias_term, 0),
    "gyro.bias_instability": (gauss_markov_term, 0),
    "gyro.arw": (white_term, 0),
    "gyro.scale_factor": (scale_factor_term, 0),
    "gyro.scale_factor_asymmetry": (asymmetry_term, 0),
    "gyro.misalignment": (misalignment_term, 0),
    "accel.bias": (bias_term, 1),
    "accel.bias_instability": (gauss_markov_term, 1),
    "accel.vrw": (white_term, 1),
    "accel.scale_factor": (scale_factor_term, 1),
    "accel.misalignment": (misalignment_term, 1),
    "gyro.rrw": (walk_term, 0),
    "accel.rrw": (walk_term, 1),
    "alignment": (alignment_term, None),
}

#: All error-source groups the objective knows: ``"<triad>.<term>"`` and
#: ``"alignment"`` (the initial state the design's alignment leaves, with its
#: correlation with the included sensor errors).
SOURCES = tuple(SOURCE_TERMS)

#: The spec field of each sensor source group (whether it is non-zero).
SPEC_FIELD = {"bias": "bias", "bias_instability": "bias_instability",
               "arw": "noise_density", "vrw": "noise_density",
               "scale_factor": "scale_factor",
               "scale_factor_asymmetry": "scale_factor_asymmetry",
               "misalignment": "misalignment", "rrw": "rate_random_walk"}


def gm_quadratic(a: NDArray, ratio: float, axis: int = 0) -> NDArray:
    """``sum_jk a_j a_k exp(-ratio |j - k|)`` along ``axis``, in O(K) (the Gauss-Markov
    form of the compiled pass, for reference computations).

    ``S_k = rho (S_{k-1} + a_{k-1}) = sum_{j<k} rho^(k-j) a_j`` by a first-order
    recursion (:func:`scipy.signal.lfilter`); the form is ``sum a^2 + 2 sum a S``.

    Parameters
    ----------
    a : ndarray
        The responses ``a_j`` per step (any unit), ``j`` along ``axis``; other axes are
        independent forms.
    ratio : float
        ``dt / tau`` [-]: the step (or block) over the Gauss-Markov correlation time,
        so that the correlation between steps ``j`` and ``k`` is ``rho^|j - k|``,
        ``rho = exp(-ratio)``.
    axis : int
        The axis of ``a`` along the steps; default 0.

    Returns
    -------
    ndarray
        The form, of the shape of ``a`` without ``axis`` (unit of ``a`` squared).
    """
    from scipy.signal import lfilter
    a = np.asarray(a, float)
    rho = math.exp(-ratio)
    S = lfilter([0.0, rho], [1.0, -rho], a, axis=axis)
    return np.sum(a * a, axis=axis) + 2.0 * np.sum(a * S, axis=axis)

"""The rate-random-walk term of the navigation objective: the horizontal position variance
that a bias random walk of each sensor axis leaves, through the per-step error kernels.

A bias ``b_i`` that walks from zero at the mission start (density ``K_i``, sampled at the
step midpoints: the first increment over ``dt / 2``, the others over ``dt``) enters the
objective's weighted horizontal error as ``sum_k a_k b_i(t_k)``, with ``a_k =
sum_m D_m[:, k] C_bs[m, i](t_k)`` the error per unit bias held over step ``k`` (the
kernel rows ``D_m`` of :func:`insdesign.objective.horizontal_kernel`, weighted by the end
times). Summing the increments instead of the values::

    var = K_i^2 dt (|S_0|^2 / 2 + sum_{m >= 1} |S_m|^2),   S_m = sum_{k >= m} a_k

(:func:`walk_variance`). :func:`term` builds the kernels for an objective whose sources
include ``gyro.rrw`` or ``accel.rrw``; it is evaluated the same way by both of the
objective's engines. Checked against the covariance analysis in ``tests/test_allan.py``.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from numpy.typing import NDArray

__all__ = ["walk_variance", "term"]

#: Kernel entries (rows x steps x laws) formed at once (bounds the memory).
MAX_ENTRIES = 1 << 22


def walk_variance(a: NDArray, q: float, dt: float) -> NDArray:
    """``q dt (|S_0|^2 / 2 + sum_{m >= 1} |S_m|^2)`` with ``S_m = sum_{k >= m} a_k``.

    Parameters
    ----------
    a : ndarray (R, K, N)
        Error rows per unit bias held over each of ``K`` steps, for ``N`` laws.
    q : float
        Walk density squared ``K^2`` [unit^2 / s].
    dt : float
        Step [s].

    Returns
    -------
    ndarray (N,)
    """
    S = np.cumsum(a[:, ::-1], axis=1)[:, ::-1]
    S2 = np.sum(S * S, axis=0)
    return q * dt * (S2[1:].sum(axis=0) + 0.5 * S2[0])


def term(objective, kernel: Callable, F: NDArray, C_bs: Callable) -> Callable | None:
    """The rate-random-walk terms of a
    :class:`~insdesign.objective.NavigationObjective` with error dynamics ``F``, as a
    function ``(alpha, beta) -> {"gyro.rrw": (N,), "accel.rrw": (N,)}`` of the table
    angles (K, N) (None for an absent axis); None when no walk is among its terms.
    ``kernel`` is :func:`insdesign.objective.horizontal_kernel` and ``C_bs`` the
    objective's lazy ``C_bs`` entries (passed in: this module does not import the
    objective)."""
    names = [s for s in objective.term_names if s.endswith(".rrw")]
    if not names:
        return None
    K = objective.t.size
    Wg, Wa = kernel(objective.path, F, objective.ends.index)
    root = np.sqrt(objective.ends.weights)[None, :, None, None]
    R = 2 * objective.ends.index.size
    D = {t: [np.ascontiguousarray((W * root)[:, :, :, m].reshape(K, R).T) for m in range(3)]
         for t, W in (("gyro", Wg), ("accel", Wa))}

    def evaluate(alpha, beta) -> dict[str, NDArray]:
        C = C_bs(alpha, beta)
        n = next((a.shape[-1] for a in (alpha, beta) if a is not None), 1)
        step = max(1, MAX_ENTRIES // (R * K))
        out = {}
        for name in names:
            triad = name.split(".")[0]
            rrw = getattr(objective.spec, triad).rate_random_walk
            total = np.zeros(n)
            for i in range(3):
                if rrw[i] == 0:
                    continue
                cols = [C[m][i] if isinstance(C[m][i], float) else
                        np.broadcast_to(objective._mean_step(C[m][i]).reshape(K, -1), (K, n))
                        for m in range(3)]
                for j0 in range(0, n, step):
                    j1 = min(n, j0 + step)
                    a = np.zeros((R, K, j1 - j0))
                    for m, c in enumerate(cols):
                        if not (isinstance(c, float) and c == 0.0):
                            a += (D[triad][m] * c)[:, :, None] if isinstance(c, float) \
                                else D[triad][m][:, :, None] * c[None, :, j0:j1]
                    total[j0:j1] += walk_variance(a, float(rrw[i]) ** 2, objective.dt)
            out[name] = total
        return out
    return evaluate

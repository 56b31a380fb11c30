"""The rate-random-walk term of the navigation objective: the horizontal position
covariance that a bias random walk of each sensor axis leaves, through the per-step error
kernels.

A bias ``b_i`` that walks from zero at the mission start (density ``K_i``, sampled at the
step midpoints: the first increment over ``dt / 2``, the others over ``dt``) enters the
horizontal error at end time ``t_j`` as ``sum_k a_jk b_i(t_k)``, with ``a_jk = sum_m
W_jk[:, m] C_bs[m, i](t_k)`` the error per unit bias held over step ``k`` (the kernel
``W`` of :func:`insdesign.analyses.objective.horizontal_kernel`). Summing the increments instead of
the values::

    cov_j = K_i^2 dt (S_0 S_0^T / 2 + sum_{m >= 1} S_m S_m^T),   S_m = sum_{k >= m} a_jk

(:func:`walk_covariance`). The walk's value at the mission start (what it walked during
the alignment) and its correlation with the alignment's errors are not in this term; it is
of order ``K^2 T_align`` against the mission's ``K^2 T``. Checked against the covariance
analysis in ``tests/models/test_allan.py``.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from numpy.typing import NDArray

from insdesign.analyses.objective.path import horizontal_kernel
from insdesign.models.rotation.geometry import C_bs_from_angles

__all__ = ["walk_covariance", "walk_terms"]

#: Kernel entries (steps x end times x 2 x laws) formed at once (bounds the memory).
MAX_ENTRIES = 1 << 23


def walk_covariance(a: NDArray, q: float, dt: float) -> NDArray:
    """``q dt (S_0 S_0^T / 2 + sum_{m >= 1} S_m S_m^T)``, ``S_m = sum_{k >= m} a_k``.

    Parameters
    ----------
    a : ndarray (K, M, 2, N)
        Horizontal error [m] per unit bias held over each of ``K`` steps, at ``M`` end
        times, for ``N`` laws.
    q : float
        Walk density squared ``K^2`` [unit^2 / s].
    dt : float
        Step [s].

    Returns
    -------
    ndarray (N, M, 2, 2)
    """
    S = np.cumsum(a[::-1], axis=0)[::-1]
    cov = np.einsum("kman,kmbn->nmab", S, S) - 0.5 * np.einsum("man,mbn->nmab", S[0], S[0])
    return q * dt * cov


def walk_terms(objective, F: NDArray) -> Callable | None:
    """The rate-random-walk terms of a :class:`~insdesign.analyses.objective.NavigationObjective`
    with error dynamics ``F``: a function ``(alpha, beta) -> {"gyro.rrw": (N, M, 2, 2),
    "accel.rrw": ...}`` of the table angles (K, N) (None for an absent axis); None when no
    walk is among its terms."""
    names = [s for s in objective.term_names if s.endswith(".rrw")]
    if not names:
        return None
    Wg, Wa = horizontal_kernel(objective.path, F, objective.ends.index)   # (K, M, 2, 3)
    W = {"gyro": Wg, "accel": Wa}
    K, M = Wg.shape[0], Wg.shape[1]

    def evaluate(alpha, beta) -> dict[str, NDArray]:
        ref = alpha if alpha is not None else beta
        n = ref.shape[-1]
        sub = objective.substeps > 1

        def part(x, j0, j1):
            return None if x is None else x[..., j0:j1]

        def dcm(j0, j1):
            al, be = part(alpha, j0, j1), part(beta, j0, j1)
            C = C_bs_from_angles(np.zeros_like(be) if al is None else al, be)
            if sub:                                # the step mean of C over its nodes
                C = np.tensordot(objective._sub_w, C, axes=([0], [1]))
            return C                                # (K, n, 3, 3)
        out = {}
        step = max(1, MAX_ENTRIES // (K * M * 2))
        for name in names:
            triad = name.split(".")[0]
            rrw = getattr(objective.spec, triad).rate_random_walk
            total = np.zeros((n, M, 2, 2))
            for j0 in range(0, n, step):
                j1 = min(n, j0 + step)
                C = dcm(j0, j1)
                for i in range(3):
                    if rrw[i] == 0:
                        continue
                    a = np.einsum("kmcd,knd->kmcn", W[triad], C[..., i])
                    total[j0:j1] += walk_covariance(a, float(rrw[i]) ** 2, objective.dt)
            out[name] = total
        return out
    return evaluate

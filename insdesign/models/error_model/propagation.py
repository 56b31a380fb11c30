"""Deterministic propagation of the discretised error model: the one recursion
``x[k+1] = A x[k] + drive`` (:func:`propagate`) and its use on a
:class:`~insdesign.models.error_model.engine.Discretization` (:func:`propagate_states`).

:mod:`insdesign.analyses.covariance` propagates the covariance (8) and
:mod:`insdesign.analyses.montecarlo` sampled errors on the same step matrices.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.models.error_model.engine import Discretization

__all__ = ["propagate", "propagate_states"]


def propagate(A: NDArray, drive: NDArray, x0: ArrayLike, index: ArrayLike,
              record: ArrayLike | None = None) -> NDArray:
    """The recursion ``x[k+1] = A[k] x[k] + drive[index[k]]`` over ``len(index)`` steps,
    vectorised over the leading batch dimensions of ``x0``.

    Parameters
    ----------
    A : ndarray (N or 1, nn, nn)
        Transition matrices (one when it does not vary), e.g. :attr:`Discretization.A`.
    drive : ndarray (P, ..., nn)
        Input of each distinct step, in the units of ``x``; ``index`` maps step ``k`` to
        its row (e.g. :attr:`Discretization.index` for a periodic problem).
    x0 : array_like (..., nn)
        Initial state.
    index : array_like (N,) of int
        Row of ``drive`` used by each step ``k``; its length sets the number of steps.
    record : array_like of int, optional
        States to keep in the output (default: all), to save memory on long batches.

    Returns
    -------
    ndarray (N+1, ..., nr)
        The (recorded) states at the grid points, ``nr = len(record)``.
    """
    index = np.asarray(index)
    N = index.size
    x = np.array(x0, float)
    sel = slice(None) if record is None else np.asarray(record)
    first = x[..., sel]
    out = np.empty((N + 1,) + first.shape)
    out[0] = first
    AT = np.swapaxes(A, -1, -2)
    single = AT.shape[0] == 1
    for k in range(N):
        x = x @ (AT[0] if single else AT[k]) + drive[index[k]]
        out[k + 1] = x[..., sel]
    return out


def propagate_states(disc: Discretization, x0: NDArray, z0: NDArray | None = None,
                     u: NDArray | None = None) -> NDArray:
    """Deterministic propagation on the grid, vectorised over leading batch dimensions.

    ``x[k+1] = A[k] x[k] + Bz[k] z[k] + Gam[k] u`` and ``z[k+1] = d z[k]``
    (:class:`Discretization`), by :func:`propagate`.

    Parameters
    ----------
    disc : Discretization
        The step matrices (:func:`~insdesign.models.error_model.engine.discretize`) on the
        grid ``disc.t`` of ``N + 1`` points.
    x0 : ndarray (..., nn)
        Initial navigation errors, in the units of ``disc.layout`` (m, m/s, rad).
    z0 : ndarray (..., nz), optional
        Initial sensor states (constant biases etc.), in the order and units of the
        layout's sensor states; default none (zero).
    u : ndarray (6,) or (..., 6), optional
        Constant additional sensor-frame errors
        (:data:`~insdesign.models.error_model.pinson.SENSOR_INPUTS`: [m/s^2], then
        [rad/s]); default none.

    Returns
    -------
    ndarray (N+1, ..., nn)
        The navigation errors at the grid points.
    """
    N = disc.t.size - 1
    x = np.array(x0, float)
    Gu = None if u is None else np.einsum("kab,...b->k...a", disc.Gam, np.asarray(u, float))
    if z0 is None:
        drive, index = (np.zeros((1,) + x.shape), np.zeros(N, int)) if Gu is None else \
            (Gu, disc.index)
        return propagate(disc.A, drive, x, index)
    drive = np.zeros((N,) + x.shape)
    zk = np.array(z0, float)
    for k in range(N):  # sensor states: diagonal, cheap
        drive[k] = zk @ disc.Bz[disc.index[k]].T
        zk = zk * disc.d
    if Gu is not None:
        drive += Gu[disc.index]
    return propagate(disc.A, drive, x, np.arange(N))

"""The engine: exact discretisation of the time-varying error model (its step matrices).

:func:`discretize` is the fast engine of the linear model (5)-(7) along a trajectory and a
rotation law: per step ``Phi_nn = expm(F_n h)`` (``F_n`` frozen at mid-step; constant and
computed once when stationary), and the rotating input and sensor-state couplings
integrated over the step by Gauss-Legendre quadrature (:data:`QUADRATURE_NODES` nodes),
which is exact to ``O((w h)^8)`` against the rotation. The per-step work (along a flight:
the Taylor series of ``expm`` at the step and at every node, sharing the powers of ``F_n``;
then the node sums) runs in compiled loops (:mod:`insdesign.kernels.discretization`) on a
fixed :data:`~insdesign.kernels.discretization.NAV_BLOCK`-state navigation block.
:func:`expm_steps` is the one matrix exponential, for the stationary and the flight cases
alike. Stationary, ``F_n`` is constant and the engine agrees with python-control's
simulation (DOP853, ``max_step`` 1 s) to 1e-12 relative with bias states and 3e-8 with the
rate-coupled scale-factor, asymmetry and misalignment states; with a periodic law whose
period is a whole number of steps only one period of step matrices is computed (exact).
Along a flight, freezing ``F_n`` at mid-step is a second-order scheme: measured against
python-control 2.2e-7 relative at a 1 s step in straight flight, and through a 30 s turn
3.5e-4 at 1 s, 3.6e-5 at 0.5 s and 8.9e-6 at 0.25 s (``tests/models/test_error_model.py``, slow).

The block's motion at the nodes comes from :mod:`insdesign.models.error_model.block`;
:mod:`insdesign.models.error_model.propagation` propagates the states on the step
matrices, :mod:`insdesign.analyses.covariance` the covariance (8) and
:mod:`insdesign.analyses.montecarlo` sampled errors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core.errors import ArgumentError
from insdesign.kernels.discretization import NAV_BLOCK, expm_kernel, step_integrals_kernel
from insdesign.models.error_model.block import block_attitude, block_state, resolve_trajectory
from insdesign.models.error_model.layout import ErrorStateLayout
from insdesign.models.error_model.pinson import nav_indices, nav_matrix

__all__ = ["QUADRATURE_NODES", "NAV_BLOCK", "Discretization", "discretize",
           "discretize_windows", "noise_densities", "gauss_nodes", "expm_steps", "embed_nav"]

#: Gauss-Legendre nodes per step of the discretisation engine.
QUADRATURE_NODES = 4


def expm_steps(F: ArrayLike, svals: ArrayLike, tol: float = 1e-17, max_order: int = 24
               ) -> NDArray:
    """``expm(F[k] s)`` for a stack of matrices and several scalars ``s`` at once.

    The one matrix exponential of the engine (compiled,
    :func:`insdesign.kernels.discretization.expm_kernel`): a Taylor series that shares the
    powers of ``F[k]`` between the scalars (the step and the quadrature nodes of
    :func:`discretize`), with scaling and squaring for the matrices whose series converges
    slowly. Checked against ``scipy.linalg.expm`` in the tests.

    Parameters
    ----------
    F : array_like (m, n, n)
        Matrices [1/s], ``n`` at most :data:`NAV_BLOCK` (smaller ones are padded with zeros,
        which is exact).
    svals : array_like (ns,)
        Times [s].
    tol : float
        The series stops when its next term (max-abs entry, at the largest ``|s|``) is
        below ``tol`` times the largest term so far (after at least 4 terms); default
        1e-17, i.e. to rounding.
    max_order : int
        The most Taylor terms a matrix may take; one that needs more (a long step) is
        computed by scaling and squaring instead. Default 24.

    Returns
    -------
    ndarray (m, ns, n, n)
        ``out[k, i] = expm(F[k] svals[i])`` [-].

    Raises
    ------
    ArgumentError
        If ``F`` is not a stack of square matrices of at most :data:`NAV_BLOCK` states.
    """
    F = np.asarray(F, dtype=float)
    n = F.shape[-1]
    if F.ndim != 3 or F.shape[1] != n or n > NAV_BLOCK:
        raise ArgumentError(f"F must be a stack of square matrices of at most {NAV_BLOCK} "
                            f"states, shape (m, n, n); got {F.shape}")
    svals = np.ascontiguousarray(np.atleast_1d(svals), dtype=float)
    if n == NAV_BLOCK:
        Fp = np.ascontiguousarray(F)
    else:
        Fp = np.zeros((F.shape[0], NAV_BLOCK, NAV_BLOCK))
        Fp[:, :n, :n] = F
    out = np.empty((F.shape[0], svals.size, NAV_BLOCK, NAV_BLOCK))
    expm_kernel(Fp, svals, tol, max_order, out)
    return out if n == NAV_BLOCK else out[..., :n, :n]


def embed_nav(x: NDArray, keep: NDArray, axes: tuple) -> NDArray:
    """Copy of ``x`` whose navigation ``axes`` (the states ``keep`` of
    :data:`~insdesign.models.error_model.pinson.NAV_STATES`, see :func:`nav_indices`) are embedded
    in the :data:`NAV_BLOCK` states, the others zero.

    The compiled loops run on the 9-state block; a 7-state model (``vertical='none'``)
    embedded in it is exact, because its zero rows and columns do not couple.

    Parameters
    ----------
    x : ndarray
        An array whose ``axes`` run over the ``len(keep)`` navigation states of a model.
    keep : ndarray of int
        Indices into :data:`~insdesign.models.error_model.pinson.NAV_STATES` of those
        states (:func:`nav_indices` of the model's vertical channel).
    axes : tuple of int
        The axes of ``x`` to embed (negative ones count from the end), e.g. ``(1, 2)``
        for a stack of matrices (m, nn, nn).

    Returns
    -------
    ndarray
        ``x`` with each of ``axes`` grown to :data:`NAV_BLOCK`, its entries at ``keep``
        and zeros elsewhere; the other axes as in ``x``.
    """
    nd = x.ndim
    axes = tuple(a % nd for a in axes)
    y = np.zeros([NAV_BLOCK if i in axes else x.shape[i] for i in range(nd)])
    y[np.ix_(*[keep if i in axes else np.arange(x.shape[i]) for i in range(nd)])] = x
    return y


def _in_block(F: NDArray, keep: NDArray) -> NDArray:
    """Stack of navigation matrices (m, nn, nn) on the 9-state block (:func:`embed_nav`)."""
    return F if keep.size == NAV_BLOCK else embed_nav(F, keep, (1, 2))


def _of_block(E: NDArray, keep: NDArray) -> NDArray:
    """The ``keep`` states of a stack (m, 9, 9) on the 9-state block."""
    return E if keep.size == NAV_BLOCK else E[:, keep][:, :, keep]


def _step_integrals(E9: NDArray, C: NDArray, vals: NDArray, rows: NDArray, ez: NDArray,
                    w: NDArray, h: float, keep: NDArray, qw: NDArray, qgm1: NDArray,
                    qgm2: NDArray, noise: bool, white: bool, gm: bool, Gam: NDArray,
                    Bz: NDArray, Qnn: NDArray, Qnz: NDArray, Qw: NDArray | None = None
                    ) -> None:
    """:func:`insdesign.kernels.discretization.step_integrals_kernel` for ``len(keep)``
    navigation states (indices ``keep`` into :data:`NAV_STATES`); ``E9`` is on the
    :data:`NAV_BLOCK` states (:func:`embed_nav`), and the results are taken back to the
    ``keep`` states. ``Qw`` (m, 6, nn, nn), if given, receives the white noise of each
    input separately."""
    args = [np.ascontiguousarray(C), np.ascontiguousarray(vals),
            np.ascontiguousarray(rows, dtype=np.int64), ez, w, h, qw, qgm1, qgm2, noise,
            white, gm]
    split = Qw is not None and noise and white
    if keep.size == NAV_BLOCK:
        step_integrals_kernel(E9, *args, Gam, Bz, Qnn, Qnz,
                              Qw if split else np.zeros((1, 1, 1, 1)), split)
        return
    m = Gam.shape[0]
    Gam9, Bz9 = np.empty((m, NAV_BLOCK, 6)), np.empty((m, NAV_BLOCK, Bz.shape[2]))
    Qnn9, Qnz9 = Qnn, Qnz
    if noise:
        Qnn9 = np.zeros((m, NAV_BLOCK, NAV_BLOCK))
        if not white and gm:
            Qnn9 = embed_nav(Qnn, keep, (1, 2))
        if gm:
            Qnz9 = np.empty((m, NAV_BLOCK, Qnz.shape[2]))
    Qw9 = np.zeros((m, 6, NAV_BLOCK, NAV_BLOCK)) if split else np.zeros((1, 1, 1, 1))
    step_integrals_kernel(E9, *args, Gam9, Bz9, Qnn9, Qnz9, Qw9, split)
    if split:
        Qw[...] = Qw9[:, :, keep][:, :, :, keep]
    Gam[...] = Gam9[:, keep]
    Bz[...] = Bz9[:, keep]
    if noise and (white or gm):
        Qnn[...] = Qnn9[:, keep][:, :, keep]
    if noise and gm:
        Qnz[...] = Qnz9[:, keep]


@dataclass
class Discretization:
    """The error model discretised on a uniform grid (see :func:`discretize`).

    ``x_nav[k+1] = A[k] x_nav[k] + Bz[k] z[k] + Gam[k] u[k]`` and
    ``z[k+1] = d * z[k]``, where ``u[k]`` is a sensor-frame error held constant over step
    ``k``. Noise: ``Qnn[k]`` (white ARW/VRW, Gauss-Markov and rate-random-walk driving,
    navigation block; one matrix when it does not vary), ``Qnz[k]``, ``Qzz`` (diagonal).

    When the IMU is stationary and the law periodic with a period that is a whole number
    ``P`` of steps, only the ``P`` distinct steps are stored: step ``k`` uses row
    ``index[k] = k mod P`` of ``Bz``, ``Gam``, ``Qnn``, ``Qnz`` (exact, not an approximation).

    Attributes
    ----------
    t : ndarray (N+1,)
        Grid [s].
    A : ndarray (N or 1, nn, nn)
        Navigation transition (one matrix when the navigation state is constant).
    Bz : ndarray (P, nn, nz)
        Coupling of the sensor states into the navigation errors over a step, ``P`` the
        number of distinct steps (``N`` unless periodic; see :attr:`index`).
    Gam : ndarray (P, nn, 6)
        Response of the navigation errors to a sensor-frame error ``u[k]``
        (:data:`~insdesign.models.error_model.pinson.SENSOR_INPUTS`) held over a step.
    d : ndarray (nz,)
        Step transition ``exp(F_z h)`` of the sensor states (diagonal; ``exp(-h/tau)``
        for a Gauss-Markov bias, 1 for the others).
    layout : ErrorStateLayout
        The augmented state the matrices are of (``nn = layout.n_nav``,
        ``nz = layout.n_sensor``).
    C_ns : ndarray (N+1, 3, 3) or None
        Block attitude at the grid points (None with ``discretize(attitude=False)``).
    J : ndarray (N+1, 3, 2) or None
        Angle-error map at the grid points (likewise).
    Qw : ndarray (P or 1, 6, nn, nn) or None
        With ``discretize(split_noise=True)``: the white-noise part of ``Qnn`` of each
        sensor-frame input (:data:`~insdesign.models.error_model.pinson.SENSOR_INPUTS`: VRW x, y,
        z, then ARW x, y, z) separately; they sum to the white part of ``Qnn``.
    gm_weight : ndarray (nz,) or None
        With ``split_noise``: the driving noise of sensor state ``c`` (Gauss-Markov, rate
        random walk) adds ``gm_weight[c] Qnz[k][:, c] Qnz[k][:, c]^T`` to ``Qnn[k]`` (see
        :meth:`gm_noise`); zero for the other states.
    Qnn : ndarray (P or 1, nn, nn), optional
        Process noise of the navigation errors over a step (white ARW/VRW, and the
        in-step effect of the Gauss-Markov and rate-random-walk driving noise); one
        matrix when it does not vary (stationary, isotropic white noise, no driven
        states). None without ``discretize(noise=...)``.
    Qnz : ndarray (P, nn, nz), optional
        Cross covariance over a step of the navigation errors with the driving noise of
        the sensor states; None without noise or when no driven (Gauss-Markov,
        rate-random-walk) state has a non-zero driving density.
    Qzz : ndarray (nz,), optional
        Diagonal of the sensor states' process noise over a step (``sigma^2 (1 -
        d^2)`` for a Gauss-Markov bias, ``K^2 h`` for a rate random walk, zero for the
        random constants); None without noise.
    stationary : bool
        True when the navigation state is constant along the grid (a stationary
        trajectory): ``A`` is then one matrix. Default False.
    index : ndarray (N,) of int, optional
        Row of :attr:`Bz`, :attr:`Gam`, :attr:`Qnn`, :attr:`Qnz` used by step ``k``
        (``k mod P`` when periodic); default (None) ``arange(N)``.
    """

    t: NDArray
    A: NDArray
    Bz: NDArray
    Gam: NDArray
    d: NDArray
    layout: ErrorStateLayout
    C_ns: NDArray
    J: NDArray
    Qnn: NDArray | None = None
    Qnz: NDArray | None = None
    Qzz: NDArray | None = None
    stationary: bool = False
    index: NDArray | None = None
    Qw: NDArray | None = None
    gm_weight: NDArray | None = None

    def __post_init__(self):
        if self.index is None:
            self.index = np.arange(self.t.size - 1)

    def gm_noise(self, c: int) -> NDArray:
        """The navigation part of ``Qnn`` (P, nn, nn) from the Gauss-Markov driving noise
        of sensor state ``c`` alone (needs ``discretize(split_noise=True)``).

        In the step integral both the cross term ``Qnz[:, c] = Bm_c I1 q_c`` and the
        navigation term ``Bm_c Bm_c^T I2 q_c`` come from the step mean ``Bm_c`` of
        ``G H``, so the latter is ``Qnz_c Qnz_c^T I2 / (I1^2 q_c)``.

        Parameters
        ----------
        c : int
            Index of the sensor state among the ``nz`` sensor states (a column of
            :attr:`Qnz`; ``layout.index(name) - layout.n_nav``), a Gauss-Markov or
            rate-random-walk state (zero for the others).

        Returns
        -------
        ndarray (P, nn, nn)
            Its share of :attr:`Qnn` at each stored step.

        Raises
        ------
        ArgumentError
            Without ``split_noise`` or without driven sensor states.
        """
        if self.gm_weight is None or self.Qnz is None:
            raise ArgumentError("gm_noise needs a discretisation with split_noise=True and "
                                "Gauss-Markov states")
        q = self.Qnz[:, :, c]
        return self.gm_weight[c] * np.einsum("ki,kj->kij", q, q)

    @property
    def periodic_steps(self) -> int:
        """Number of distinct steps stored (``N`` unless the problem is periodic)."""
        return self.Bz.shape[0]


def _gm_step_integrals(tau: NDArray, h: float) -> tuple[NDArray, NDArray]:
    """``I1 = int_0^h g(u) exp(-u/tau) du`` and ``I2 = int_0^h g(u)^2 du`` with
    ``g(u) = tau (1 - exp(-u/tau))``: the in-step effect of Gauss-Markov driving noise on
    the navigation errors (cross and navigation terms of ``Q_d``). Series for ``h << tau``.
    """
    tau = np.asarray(tau, float)
    x = h / tau
    small = x < 1e-3
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        e1 = -np.expm1(-x)
        e2 = -np.expm1(-2 * x)
        I1c = tau * (tau * e1 - 0.5 * tau * e2)
        I2c = tau ** 2 * (h - 2 * tau * e1 + 0.5 * tau * e2)
        I1s = h ** 2 / 2 - h ** 3 / (2 * tau) + 7 * h ** 4 / (24 * tau ** 2)
        I2s = h ** 3 / 3 - h ** 4 / (4 * tau) + 7 * h ** 5 / (60 * tau ** 2)
    return np.where(small, I1s, I1c), np.where(small, I2s, I2c)


def gauss_nodes(h: float, nq: int):
    """Gauss-Legendre nodes and weights on a step ``[0, h]``.

    Parameters
    ----------
    h : float
        Step [s].
    nq : int
        Number of nodes (the rule integrates polynomials of degree ``2 nq - 1`` exactly).

    Returns
    -------
    tau : ndarray (nq,)
        Nodes in ``(0, h)`` [s], increasing.
    w : ndarray (nq,)
        Weights [s], summing to ``h``.
    """
    x, w = np.polynomial.legendre.leggauss(nq)
    return 0.5 * h * (x + 1.0), 0.5 * h * w


def _law_repeats(law, t: NDArray, h: float, nodes: int, P: int) -> bool:
    """Whether the law's ``C_bs`` and rates at every quadrature node of the grid ``t``
    (step ``h``) equal those of the first period of ``P`` steps.

    The tolerance grows with the number of periods: a law evaluated at ``t`` rounds its
    phase to about ``eps 2 pi t / T``, so at ``t = 30 d`` and ``T = 120 s`` the same angle
    differs by some 1e-11 between periods; a law that does not repeat differs by far more.
    """
    N = t.size - 1
    per = P * h
    tol = 1e-12 * max(1.0, float(np.max(np.abs(t))) / per)
    tq, _ = gauss_nodes(h, nodes)
    tn_all = (t[:-1, None] + tq[None, :]).ravel()
    idx_try = (np.arange(N) + int(round(t[0] / h))) % P
    tn_one = (np.arange(P)[:, None] * h + tq[None, :]).ravel()
    sel = (idx_try[:, None] * nodes + np.arange(nodes)[None, :]).ravel()
    rates_one = law.rates(tn_one)
    return bool(np.allclose(law.C_bs(tn_all), law.C_bs(tn_one)[sel], rtol=0, atol=tol)
                and np.allclose(law.rates(tn_all), rates_one[:, sel], rtol=0,
                                atol=tol * max(1.0, float(np.max(np.abs(rates_one))))))


def discretize_windows(t: ArrayLike, law, trajectory=None, *, window: int = 4096,
                       nodes: int = QUADRATURE_NODES, **kw):
    """:func:`discretize` of a long grid, window by window, in bounded memory.

    Yields ``(a, b, disc)`` for consecutive windows of at most ``window`` steps, the
    grid points ``a .. b`` of ``t`` (``b`` of one window is ``a`` of the next), so that a
    propagation chains them and keeps only the samples it needs. A stationary IMU with a
    periodic law (see :func:`discretize`) is discretised once, for one period, and every
    window reuses those step matrices with its own phase (the law is checked to repeat
    over the first and the last window).

    Parameters
    ----------
    t : array_like (N+1,)
        Uniform time grid [s].
    law, trajectory
        As for :func:`discretize`.
    window : int
        Steps per window.
    nodes, **kw
        As for :func:`discretize` (``layout``, ``noise``, ``attitude``, ``lat``, ...).
    """
    t, h = _uniform_grid(t)
    N = t.size - 1
    window = max(int(window), 1)
    bounds = list(range(0, N, window)) + [N]
    periodic = None
    for i, (a, b) in enumerate(zip(bounds[:-1], bounds[1:])):
        if periodic is not None:
            P = periodic.periodic_steps
            phase = int(round(t[a] / h))
            if b == N and len(bounds) > 2 and not _law_repeats(law, t[a:b + 1], h, nodes, P):
                raise ArgumentError(f"the rotation law {law.describe()!r} declares a period "
                                    f"of {law.period:g} s but does not repeat at the end "
                                    f"of the grid (t = {t[a]:g} s)")
            yield a, b, replace(periodic, t=t[a:b + 1],
                                index=(np.arange(b - a) + phase) % P)
            continue
        disc = discretize(t[a:b + 1], law, trajectory, nodes=nodes, **kw)
        if i == 0 and disc.stationary and disc.C_ns is None and \
                disc.periodic_steps < b - a:
            periodic = disc
        yield a, b, disc


def _uniform_grid(t: ArrayLike) -> tuple[NDArray, float]:
    t = np.asarray(t, float)
    if t.ndim != 1 or t.size < 2:
        raise ArgumentError(f"t must be a 1-D time grid of at least 2 points [s], got shape "
                            f"{t.shape}")
    h = np.diff(t)
    if np.any(h <= 0) or np.ptp(h) > 1e-9 * max(abs(h[0]), 1.0):
        raise ArgumentError(f"the time grid t must be uniform and increasing, got steps from "
                            f"{h.min():g} to {h.max():g} s")
    return t, float(h.mean())


def discretize(t: ArrayLike, law, trajectory=None, *, lat: float | None = None,
               alt: float = 0.0, layout: ErrorStateLayout | None = None,
               vertical: str = "baro-damped", noise=None, nodes: int = QUADRATURE_NODES,
               chunk: int = 4096, attitude: bool = True,
               split_noise: bool = False) -> Discretization:
    """Exact discretisation of the time-varying error model on a uniform grid.

    Per step ``[t_k, t_k + h]``: ``A_k = expm(F_n(t_k + h/2) h)`` (exact when the
    navigation state is constant: stationary case, computed once);
    ``Gam_k = int_0^h expm(F_n (h - tau)) G(t_k + tau) dtau`` and
    ``Bz_k = int_0^h expm(F_n (h - tau)) G H (t_k + tau) exp(F_z tau) dtau`` by
    ``nodes``-point Gauss-Legendre quadrature against the rotation; with ``noise`` (a dict
    of continuous white-noise densities, see :func:`noise_densities`) also
    ``Qnn_k = int expm(F_n s) G Q_w G^T expm(F_n s)^T`` by the same quadrature (van Loan's
    integral, evaluated with the rotating ``G``), and the small terms of the Gauss-Markov
    and rate-random-walk states (``F_z = 0``, density ``K^2``: ``tau = inf`` in
    :func:`_gm_step_integrals`, ``I1 = h^2 / 2``, ``I2 = h^3 / 3``).

    Parameters
    ----------
    t : array_like (N+1,)
        Uniform time grid [s].
    law : RotationLaw
        The rotation law of the block (:mod:`insdesign.models.rotation`): ``C_bs(t)``
        (eq. 9) and the table rate.
    trajectory : Trajectory, optional
        Default: stationary at ``lat`` [rad], ``alt`` [m], heading north.
    lat : float, optional
        Latitude [rad] of the stationary IMU; needed when ``trajectory`` is None.
    alt : float
        Altitude [m] of the stationary IMU; default 0.
    layout : ErrorStateLayout, optional
        Default: navigation states plus constant biases.
    vertical : {'baro-damped', 'free', 'none'}
        Vertical channel of the default layout (ignored when ``layout`` is given);
        default ``"baro-damped"``.
    noise : dict, optional
        Continuous white-noise densities (SI) of :func:`noise_densities`: ``"vrw"`` (3,)
        [m/s/sqrt(s)], ``"arw"`` (3,) [rad/sqrt(s)], ``"gm_sigma_a"``, ``"gm_sigma_g"``
        (3,) the Gauss-Markov sigmas [m/s^2, rad/s] (read when the layout has
        Gauss-Markov states), ``"rrw_a"``, ``"rrw_g"`` (3,) the rate random walks
        [m/s^2/sqrt(s), rad/s/sqrt(s)] (optional). None (the default): no process
        noise (``Qnn``, ``Qnz``, ``Qzz`` None).
    nodes : int
        Gauss-Legendre nodes per step (default :data:`QUADRATURE_NODES`).
    chunk : int
        Steps evaluated at once (bounds the memory of the block quantities at the
        nodes); default 4096. It does not change the result.
    attitude : bool
        Also sample the block attitude at the grid points (:attr:`Discretization.C_ns`,
        ``.J``; None otherwise). A caller that needs it at a few times only can skip it
        and use :func:`block_attitude` there.
    split_noise : bool
        With ``noise``: also keep the process noise of each input apart
        (:attr:`Discretization.Qw`, :meth:`Discretization.gm_noise`), for an error budget.

    Returns
    -------
    Discretization
        The step matrices on the grid; with a stationary IMU and a law whose period is a
        whole number ``P`` of steps, only ``P`` of them (:attr:`Discretization.index`).

    Raises
    ------
    ArgumentError
        If ``t`` is not a uniform increasing grid of at least 2 points, or neither
        ``trajectory`` nor ``lat`` is given.
    """
    t, h = _uniform_grid(t)
    if layout is None:
        layout = ErrorStateLayout(terms=("bias",), vertical=vertical)
    traj = resolve_trajectory(trajectory, lat, alt, duration=float(t[-1]))
    N_all = t.size - 1
    t_all = t
    index = np.arange(N_all)
    if traj.stationary:
        # stationary: the step matrices repeat with the law's period (exactly, when the
        # period is a whole number of steps), so only one period is computed
        P = 1 if getattr(law, "name", "") == "none" else None
        per = float(getattr(law, "period", math.inf))
        if P is None and math.isfinite(per) and per > 0:
            q = per / h
            if abs(q - round(q)) < 1e-9 * max(q, 1.0) and round(q) >= 1 and \
                    abs(t[0] / h - round(t[0] / h)) < 1e-9 * max(1.0, abs(t[0] / h)):
                P = int(round(q))
        if P is not None and 1 < P < N_all and not _law_repeats(law, t, h, nodes, P):
            P = None
        if P is not None and P < N_all:
            index = (np.arange(N_all) + int(round(t[0] / h))) % P
            t = np.arange(P + 1) * h
    N = t.size - 1
    nn, nz = layout.n_nav, layout.n_sensor
    tau, w = gauss_nodes(h, nodes)
    Fz = layout.sensor_dynamics()
    ez = np.exp(Fz[None, :] * tau[:, None])                     # (nq, nz)
    d = np.exp(Fz * h)
    stationary = traj.stationary
    s0 = traj.sample(np.array([t_all[0]])) if stationary else None
    C_grid, J_grid = block_attitude(law, traj, t_all) if attitude else (None, None)
    keep = nav_indices(layout.vertical)
    svals = np.r_[h, h - tau]                                   # step and nodes
    if stationary:
        Fn = nav_matrix(s0.lat[0], s0.alt[0], s0.V_n[0], s0.f_n[0], layout.vertical)
        E = expm_steps(_in_block(Fn[None], keep), svals)       # (1, 1 + nq, 9, 9)
        A = _of_block(E[:, 0], keep)                            # (1, nn, nn)
        Ej = _of_block(E[0, 1:], keep)                          # (nq, nn, nn)
    else:
        A = np.empty((N, nn, nn))
    Bz = np.empty((N, nn, nz))
    Gam = np.empty((N, nn, 6))
    Qnn = Qnz = Qzz = None
    qw = None
    if noise is not None:
        Qnn = np.empty((N, nn, nn))
        qw = np.concatenate([noise["vrw"], noise["arw"]]) ** 2   # (6,) densities^2
        qgm = np.zeros(nz)
        if "gm_a" in layout.slices:
            o = nn
            qgm[layout.slices["gm_a"].start - o:layout.slices["gm_a"].stop - o] = \
                2 * noise["gm_sigma_a"] ** 2 / layout.gm_tau_accel
            qgm[layout.slices["gm_g"].start - o:layout.slices["gm_g"].stop - o] = \
                2 * noise["gm_sigma_g"] ** 2 / layout.gm_tau_gyro
        for key, sl in layout.slices.items():      # rate random walks: density K^2
            if key in ("rw_a", "rw_g"):
                qgm[sl.start - nn:sl.stop - nn] = np.asarray(noise.get("r" + key, 0.0), float) ** 2
        Qzz = np.where(Fz < 0, qgm * (1 - d ** 2) / np.where(Fz < 0, -2 * Fz, 1.0), qgm * h)
        Qnz = np.zeros((N, nn, nz)) if np.any(qgm) else None
        I1, I2 = _gm_step_integrals(np.where(Fz < 0, -1.0 / np.where(Fz < 0, Fz, -1.0), np.inf), h)
    iso = noise is not None and np.ptp(qw[:3]) == 0 and np.ptp(qw[3:]) == 0
    if noise is not None and stationary and iso:
        # G Q_w G^T = blockdiag(q_a C C^T, q_g C C^T) does not depend on the rotation
        GQG = np.diag(np.concatenate([np.zeros(3), qw]))[:9, :9]
        GQG = GQG[np.ix_(keep, keep)]
        Qnn = np.einsum("j,jab,bc,jdc->ad", w, Ej, GQG, Ej)[None]      # (1, nn, nn)
        if Qnz is not None:
            Qnn = np.repeat(Qnn, N, axis=0)
    white = noise is not None and not (stationary and iso)
    gm = Qnz is not None
    Qw = gm_weight = None
    if split_noise and noise is not None:
        if white:
            Qw = np.zeros((N, 6, nn, nn))
        else:      # the stationary isotropic case above, one input at a time
            Qw = np.empty((1, 6, nn, nn))
            for c in range(6):
                GQG = np.zeros((9, 9))
                GQG[3 + c, 3 + c] = qw[c]
                Qw[0, c] = np.einsum("j,jab,bc,jdc->ad", w, Ej, GQG[np.ix_(keep, keep)], Ej)
        with np.errstate(divide="ignore", invalid="ignore"):
            gm_weight = np.where(qgm > 0, I2 / (I1 ** 2 * np.where(qgm > 0, qgm, 1.0)), 0.0)
    if noise is None:
        qw = qgm1 = qgm2 = np.zeros(6)
        Qnn_k = Qnz_k = np.zeros((1, 1, 1))
    else:
        qgm1, qgm2 = qgm * I1, qgm * I2
        Qnz_k = np.zeros((1, 1, 1)) if Qnz is None else Qnz
    for k0 in range(0, N, chunk):
        k1 = min(N, k0 + chunk)
        m = k1 - k0
        tn = (t[k0:k1, None] + tau[None, :]).ravel()
        b = block_state(law, traj, tn, s0)
        rows, vals = layout.sensor_coupling_sparse(b.f_s, b.omega_is_s)
        if not stationary:
            sm = traj.sample(t[k0:k1] + 0.5 * h)
            Fn = nav_matrix(sm.lat, sm.alt, sm.V_n, sm.f_n, layout.vertical)
            E = expm_steps(_in_block(Fn, keep), svals)          # (m, 1 + nq, 9, 9)
            A[k0:k1] = _of_block(E[:, 0], keep)
        if noise is not None:
            Qnn_k = Qnn[k0:k1]
            if gm:
                Qnz_k = Qnz[k0:k1]
        # Gauss-Markov driving noise within the step (gm), with the step mean of G H: the
        # exact integrals of the decaying bias (I1, I2), navigation transition over the
        # step taken as the identity (an O(h |F_n|) relative effect)
        _step_integrals(E, b.C_ns.reshape(m, nodes, 3, 3), vals.reshape(m, nodes, nz), rows,
                        ez, w, h, keep, qw, qgm1, qgm2, noise is not None, white, gm,
                        Gam[k0:k1], Bz[k0:k1], Qnn_k, Qnz_k,
                        Qw[k0:k1] if (Qw is not None and white) else None)
    return Discretization(t_all, A, Bz, Gam, d, layout, C_grid, J_grid, Qnn, Qnz, Qzz,
                          stationary, index, Qw, gm_weight)


def noise_densities(spec) -> dict:
    """Continuous white-noise densities of an :class:`ImuSpec` for :func:`discretize`:
    ``vrw``, ``arw``, Gauss-Markov sigmas ``gm_sigma_a/_g``, rate random walks ``rrw_a/_g``.

    Parameters
    ----------
    spec : ImuSpec
        The sensor errors (:class:`insdesign.models.imu.spec.ImuSpec`, SI).

    Returns
    -------
    dict of str to ndarray (3,)
        ``"vrw"`` [m/s/sqrt(s)] and ``"arw"`` [rad/sqrt(s)] (the triads'
        ``noise_density``), ``"gm_sigma_a"`` [m/s^2], ``"gm_sigma_g"`` [rad/s]
        (``bias_instability``), ``"rrw_a"`` [m/s^2/sqrt(s)], ``"rrw_g"``
        [rad/s/sqrt(s)] (``rate_random_walk``).
    """
    return {"vrw": np.asarray(spec.accel.noise_density, float),
            "arw": np.asarray(spec.gyro.noise_density, float),
            "gm_sigma_a": np.asarray(spec.accel.bias_instability, float),
            "gm_sigma_g": np.asarray(spec.gyro.bias_instability, float),
            "rrw_a": np.asarray(spec.accel.rate_random_walk, float),
            "rrw_g": np.asarray(spec.gyro.rate_random_walk, float)}

"""Covariance analysis (8) of the linear error model over a mission.

``P' = F P + P F^T + G Q G^T`` (8) is propagated in its exact discrete form
``P[k+1] = Phi[k] P[k] Phi[k]^T + Q_d[k]`` on the engine of
:func:`insdesign.models.error_model.discretize` (the rotating ``G(t)`` integrated over each step).

Notes
-----
The assumptions, stated once and recorded in :attr:`CovarianceResult.settings`:

* Process noise from the IMU spec: gyro ARW and accelerometer VRW as white noise in the
  sensor frame (densities ``q = ARW^2``, ``VRW^2``), and the Gauss-Markov driving noise
  ``2 sigma^2 / tau``.
* Initial covariance: the sensor states from the spec's constant terms (turn-on bias,
  scale factor, asymmetry, misalignment, angle-sensor bias: random constants with the
  spec's 1 sigma; Gauss-Markov biases at their stationary sigma), all independent.
* **Initial alignment** from the design's ``[alignment]`` (:mod:`insdesign.analyses.alignment`):
  by default a stationary gyrocompass, whose final covariance gives the initial
  navigation covariance *and* its cross covariance with the sensor errors (levelling
  leaves a tilt of about ``-b_a / g``, gyrocompassing a heading error of about
  ``eps_E / (Omega cos L)``: both cancel the sensor errors while the block does not
  turn); ``"perfect"`` (zero initial error, the paper's case) or ``"given"`` sigmas;
  or an independent attitude sigma (``initial_attitude_sigma``).
* Horizontal sigma ``sigma_h = sqrt(P_EE + P_NN)`` [m].
* **CEP** (circular error probable) is computed *exactly* for the 2x2 horizontal
  covariance (not by the ``0.59 (s1 + s2)`` rule): ``P(r <= R) = 1/2`` with
  ``P(r <= R) = int_{-pi/2}^{pi/2} phi(R sin v / s1) / s1 erf(R cos v / (s2 sqrt 2))
  R cos v dv`` (s1 >= s2 the principal sigmas), by 64-point Gauss-Legendre quadrature
  and bisection, tabulated once against ``s2/s1`` and interpolated (1e-6 relative);
  see :func:`cep_from_covariance`.
* **Growth of the position sigma** ``horizontal_sigma_growth`` [m/s]: the least-squares
  slope of a straight line fitted to ``sigma_h(t)`` over the whole mission (the quantity of
  the paper's figures 1-2, applied to the sigma).

Examples
--------
>>> from insdesign.design import load_design
>>> from insdesign.analyses.covariance import covariance_analysis
>>> res = covariance_analysis(load_design(None, ["mission.profile=stationary"]))
>>> res.final_horizontal_sigma, res.final_cep, res.horizontal_sigma_growth  # m, m, m/s
... # doctest: +SKIP
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import erf

from insdesign.core.errors import ArgumentError, DesignError
from insdesign.core.files import Progress
from insdesign.core.tables import TimeSeries
from insdesign.core.units import to_unit
from insdesign.kernels.covariance import covariance_kernel
from insdesign.kernels.discretization import NAV_BLOCK
from insdesign.models.error_model.block import block_attitude
from insdesign.models.error_model.engine import discretize_windows, embed_nav, noise_densities
from insdesign.models.error_model.layout import ErrorStateLayout
from insdesign.models.error_model.pinson import nav_indices
from insdesign.models.error_model.responses import fitted_slope
from insdesign.models.imu.spec import ImuSpec
from insdesign.models.trajectory import build_trajectory

__all__ = ["CovarianceResult", "covariance_analysis", "cep_from_covariance",
           "propagate_covariance", "mission_setup", "SMALL_ANGLE_LIMIT", "linear_validity",
           "angle_sensor_attitude", "radius_of_probability"]


# ============================================================== CEP

def cep_from_covariance(P2: ArrayLike, exact: bool = False) -> NDArray:
    """Circular error probable [m] of zero-mean 2-D Gaussians.

    ``CEP = s1 c(s2 / s1)`` with ``s1 >= s2`` the principal sigmas; ``c`` is computed exactly
    (:func:`_cep_exact`) on a grid of 2001 ratios once and interpolated (relative error below
    1e-6; ``exact=True`` solves every case directly).

    Parameters
    ----------
    P2 : array_like (..., 2, 2)
        Horizontal covariances [m^2].

    Returns
    -------
    ndarray (...)
        The radius ``R`` with ``P(|r| <= R) = 0.5``. Limits: ``1.17741 sigma`` for a
        circular distribution, ``0.67449 sigma_1`` for a degenerate (1-D) one.
    """
    P2 = np.asarray(P2, float)
    ev = np.linalg.eigvalsh(0.5 * (P2 + np.swapaxes(P2, -1, -2)))
    s1 = np.sqrt(np.maximum(ev[..., 1], 0.0))
    s2 = np.sqrt(np.maximum(ev[..., 0], 0.0))
    if exact:
        return _cep_exact(s1, s2)
    rho_grid, c_grid = _cep_table()
    rho = np.where(s1 > 0, s2 / np.where(s1 > 0, s1, 1.0), 0.0)
    return s1 * np.interp(rho, rho_grid, c_grid)


@functools.lru_cache(maxsize=1)
def _cep_table() -> tuple[NDArray, NDArray]:
    rho = np.linspace(0.0, 1.0, 2001)
    return rho, _cep_exact(np.ones_like(rho), rho, tol=1e-12)


def radius_of_probability(P2: ArrayLike, p: float) -> NDArray:
    """The radius [m] that holds probability ``p`` of zero-mean 2-D Gaussians (``p = 0.5``:
    the CEP; ``0.95``: the 95 % circle), exactly (:func:`_cep_exact`).

    Parameters
    ----------
    P2 : array_like (..., 2, 2)
        Horizontal covariances [m^2].
    p : float
        Probability, in (0, 1).
    """
    if not 0.0 < p < 1.0:
        raise ArgumentError(f"p must be a probability in (0, 1), got {p!r}")
    P2 = np.asarray(P2, float)
    ev = np.linalg.eigvalsh(0.5 * (P2 + np.swapaxes(P2, -1, -2)))
    return _cep_exact(np.sqrt(np.maximum(ev[..., 1], 0.0)),
                      np.sqrt(np.maximum(ev[..., 0], 0.0)), p=p)


def _cep_exact(s1: NDArray, s2: NDArray, nodes: int = 64, tol: float = 1e-10,
               p: float = 0.5) -> NDArray:
    """CEP by quadrature and bisection for principal sigmas ``s1 >= s2 >= 0``.

    Parameters
    ----------
    s1, s2 : ndarray
        Principal sigmas [m].
    p : float
        The probability the radius holds (0.5 for the CEP).

    Returns
    -------
    ndarray (...)
        The radius ``R`` with ``P(|r| <= R) = p``. Limits (``p = 0.5``): ``1.17741 sigma``
        for a circular distribution, ``0.67449 sigma_1`` for a degenerate (1-D) one; in
        general ``sigma sqrt(-2 ln(1 - p))`` and ``sigma_1 Phi^-1((1 + p) / 2)``, which
        bracket the bisection.
    """
    s1 = np.asarray(s1, float)
    s2 = np.asarray(s2, float)
    x, w = np.polynomial.legendre.leggauss(nodes)
    v = 0.5 * math.pi * x
    w = 0.5 * math.pi * w
    sv, cv = np.sin(v), np.cos(v)
    safe1 = np.where(s1 > 0, s1, 1.0)[..., None]
    safe2 = np.where(s2 > 0, s2, 1.0)[..., None]

    def prob(R):
        Rr = R[..., None]
        g = np.exp(-0.5 * (Rr * sv / safe1) ** 2) / (math.sqrt(2 * math.pi) * safe1)
        e = np.where(s2[..., None] > 0, erf(Rr * cv / (safe2 * math.sqrt(2))), 1.0)
        return np.sum(w * g * e * Rr * cv, axis=-1)

    if p == 0.5:
        lo, hi = 0.67 * s1, 1.18 * s1 + 1e-300
    else:
        from scipy.special import ndtri
        lo = 0.999 * float(ndtri(0.5 * (1.0 + p))) * s1
        hi = 1.001 * math.sqrt(-2.0 * math.log1p(-p)) * s1 + 1e-300
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        below = prob(mid) < p
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
        if np.all(hi - lo <= tol * np.maximum(hi, 1e-300)):
            break
    return np.where(s1 > 0, 0.5 * (lo + hi), 0.0)


# ============================================================== propagation

def propagate_covariance(disc, P0_nav: NDArray, sigma_z0: NDArray,
                         Pnz0: NDArray | None = None, return_state: bool = False,
                         cross_out: NDArray | None = None,
                         record: ArrayLike | None = None):
    """Propagate (8) on a :class:`~insdesign.models.error_model.Discretization` with noise.

    Parameters
    ----------
    disc : Discretization
        From :func:`discretize` with ``noise=`` given.
    P0_nav : ndarray (nn, nn)
        Initial navigation covariance (SI).
    sigma_z0 : ndarray (nz,)
        Initial 1-sigma of the (independent) sensor states.
    Pnz0 : ndarray (nn, nz), optional
        Initial navigation-sensor cross covariance (zero by default); with
        ``return_state`` this chains windows of a long mission.
    return_state : bool
        Also return the final ``(Pnn, Pnz, sigma_z)``.
    cross_out : ndarray (len(record), nn, nz), optional
        Filled with the navigation-sensor cross covariance ``P_nz`` at the recorded grid
        points (for an error budget: with independent random constants, the contribution
        of constant ``j`` is ``P_nz[:, j] P_nz[:, j]^T / sigma_j^2``).
    record : array_like of int, optional
        Grid points (0 .. N, increasing) at which to keep ``P_nav``; default all. Memory
        is that of the points kept.

    Returns
    -------
    P_nav : ndarray (len(record), nn, nn)
        Navigation covariance at the recorded grid points (every point by default).
    sigma_z : ndarray (nz,)
        Sensor-state sigma at the end.
    state : tuple, only with ``return_state``
    """
    N = disc.t.size - 1
    nn, nz = disc.layout.n_nav, disc.layout.n_sensor
    rec_pts = np.arange(N + 1) if record is None else np.asarray(record, dtype=np.int64)
    if rec_pts.ndim != 1 or np.any(rec_pts < 0) or np.any(rec_pts > N) or \
            np.any(np.diff(rec_pts) <= 0):
        raise ArgumentError(f"record must be increasing grid points in 0..{N}, got "
                            f"{record!r}"[:200])
    rec = np.full(N + 1, -1, dtype=np.int64)
    rec[rec_pts] = np.arange(rec_pts.size)
    out = np.empty((rec_pts.size, nn, nn))
    if rec_pts.size and rec_pts[0] == 0:
        out[0] = P0_nav
    A = np.ascontiguousarray(disc.A)
    Bz = np.ascontiguousarray(disc.Bz)
    Qnz = np.zeros((1, nn, nz)) if disc.Qnz is None else np.ascontiguousarray(disc.Qnz)
    qzz = np.zeros(nz) if disc.Qzz is None else np.asarray(disc.Qzz, float)
    Qnn = np.zeros((1, nn, nn)) if disc.Qnn is None else np.ascontiguousarray(disc.Qnn)
    Pnz = np.zeros((nn, nz)) if Pnz0 is None else np.array(Pnz0, float)
    Pnn = np.array(P0_nav, float)
    keep = nav_indices(disc.layout.vertical)
    if cross_out is not None:
        if rec_pts.size and rec_pts[0] == 0:
            cross_out[0] = Pnz
    if nn < NAV_BLOCK:
        # extra states that stay exactly zero (zero rows and columns of A, Bz, Q)
        A, Qnn, Pnn = (embed_nav(x, keep, (-2, -1)) for x in (A, Qnn, Pnn))
        Bz, Qnz, Pnz = (embed_nav(x, keep, (-2,)) for x in (Bz, Qnz, Pnz))
        work = np.empty((rec_pts.size, NAV_BLOCK, NAV_BLOCK))
        work_nz = np.empty((rec_pts.size if cross_out is not None else 0, NAV_BLOCK, nz))
    else:
        work = out
        work_nz = cross_out if cross_out is not None else np.empty((0, nn, nz))
    Pnz, pz = covariance_kernel(A, Bz, np.asarray(disc.d, float), Qnn, Qnz, qzz, Pnn, Pnz,
                                np.asarray(sigma_z0, float) ** 2, work, work_nz,
                                np.ascontiguousarray(disc.index, dtype=np.int64), rec)
    if work is not out:
        later = rec_pts > 0
        out[later] = work[later][:, keep][:, :, keep]
        Pnn = Pnn[keep][:, keep]
        Pnz = Pnz[keep]
        if cross_out is not None:
            cross_out[later] = work_nz[later][:, keep]
    if return_state:
        return out, np.sqrt(pz), (Pnn.copy(), Pnz, np.sqrt(pz))
    return out, np.sqrt(pz)


#: Steps per window when a long mission is discretised piecewise
#: (:func:`insdesign.models.error_model.discretize_windows`).
WINDOW_STEPS = 4096
#: Output samples post-processed at once (sigmas, CEP, body attitude).
OUTPUT_CHUNK = 1 << 15
#: Most output instants of a covariance whose ``analysis.output_step`` the design does not set:
#: beyond it the default output step grows to ``duration / MAX_DEFAULT_OUTPUTS``, so that the
#: stored covariances stay bounded (50 000 x 9 x 9 floats is 32 MB) on missions of weeks.
MAX_DEFAULT_OUTPUTS = 50_000


#: Largest attitude sigma [rad] for which the small-angle error model (5)-(7) is trusted
#: (3 deg: the neglected second-order terms are then below about 0.2 % of the first
#: order ones, and below V phi^2 / 2 = 0.3 m/s at 220 m/s). A covariance beyond it is
#: flagged (``settings["linear_model"]``) and worded as a warning by
#: :func:`insdesign.presentation.covariance.validity_warnings`.
SMALL_ANGLE_LIMIT = math.radians(3.0)


# ============================================================== result

@dataclass
class CovarianceResult(TimeSeries):
    """Result of :func:`covariance_analysis`. All values SI unless a name says otherwise.

    A :class:`~insdesign.core.tables.TimeSeries` of sigmas: ``.to_pandas()`` (indexed by
    ``t`` [s]; columns ``sigma_<state>``, ``horizontal_sigma``, ``cep``,
    ``sigma_psiE/N/U``), ``.export(path)`` (CSV or Parquet), ``.to_timeresponse()`` and
    ``.plot()``.

    Attributes
    ----------
    t : ndarray (M,)
        Output times [s] (every ``analysis.output_step``, plus the final time).
    state_names, state_units : tuple of str
        Navigation states and their SI units.
    sigma : ndarray (M, nn)
        1-sigma of each navigation state.
    P_nav : ndarray (M, nn, nn)
        Navigation covariance.
    horizontal_sigma : ndarray (M,)
        ``sqrt(P_EE + P_NN)`` [m].
    cep : ndarray (M,)
        Exact CEP [m].
    body_attitude_sigma : ndarray (M, 3)
        1-sigma of the body attitude output ``D = A C`` error (``psiE, psiN, psiU``)
        [rad], including the turntable angle-sensor error.
    final_horizontal_sigma, final_cep : float
        [m] at the mission end.
    horizontal_sigma_growth : float
        Least-squares slope of ``horizontal_sigma`` over the mission [m/s].
    sensor_names : tuple; sensor_sigma_final : ndarray
        Sensor states and their final sigma (SI).
    settings : dict
        Step, states, trajectory, law, digest, and the assumptions as codes
        (worded by :func:`insdesign.presentation.covariance.covariance_settings`):
        ``initial_alignment`` ``"perfect"`` (zero initial position, velocity and
        attitude error), ``"gyrocompass"`` (from the stationary alignment filter of
        :mod:`insdesign.analyses.alignment`, correlated with the sensor errors), ``"given"``
        (independent sigmas of ``[alignment]``) or ``"attitude"`` (attitude sigma
        ``initial_attitude_sigma`` [rad] E, N, U, zero position and velocity), with
        ``alignment`` (the alignment's settings) and ``initial_sigma`` (the initial
        sigma of each navigation state); ``process_noise``
        ``"arw-vrw-gauss-markov"`` (gyro ARW and accel VRW white in the sensor frame,
        Gauss-Markov driving noise); ``cep`` ``"exact"`` (for the 2x2 horizontal
        covariance); ``growth`` ``"least-squares"`` (slope of ``sigma_h(t)`` over the
        whole mission); ``linear_model`` ``{"max_attitude_sigma", "limit",
        "small_angle"}`` (whether the attitude sigma stays below
        :data:`SMALL_ANGLE_LIMIT`).
    alignment : AlignmentResult or None
        The initial alignment the mission started from (None for ``"attitude"``).
    """

    t: NDArray
    state_names: tuple
    state_units: tuple
    sigma: NDArray
    P_nav: NDArray
    horizontal_sigma: NDArray
    cep: NDArray
    body_attitude_sigma: NDArray
    final_horizontal_sigma: float
    final_cep: float
    horizontal_sigma_growth: float
    sensor_names: tuple
    sensor_sigma_final: NDArray
    settings: dict = field(default_factory=dict)
    alignment: object = None

    _sysname = "insdesign.covariance"

    def _columns(self) -> tuple[dict[str, NDArray], dict[str, str]]:
        cols, units = {"t": self.t}, {"t": "s"}
        for i, (name, unit) in enumerate(zip(self.state_names, self.state_units)):
            cols[f"sigma_{name}"], units[f"sigma_{name}"] = self.sigma[:, i], unit
        cols["horizontal_sigma"], cols["cep"] = self.horizontal_sigma, self.cep
        units["horizontal_sigma"] = units["cep"] = "m"
        for i, c in enumerate("ENU"):
            cols[f"sigma_psi{c}"] = self.body_attitude_sigma[:, i]
            units[f"sigma_psi{c}"] = "rad"
        return cols, units

    def plot(self, axes=None):
        """The 1-sigma envelopes against time, in display units: horizontal sigma and
        CEP, position, velocity and attitude sigmas (block phi and aircraft psi).

        Parameters
        ----------
        axes : sequence of 4 matplotlib Axes, optional
            Draw on these instead of a new figure.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from insdesign.core.figures import Panel, Series, plot_panels

        def group(names, prefix=""):
            return [Series(f"{prefix}{n}", self.sigma[:, self.state_names.index(n)])
                    for n in names if n in self.state_names]
        att = group(("phiE", "phiN", "phiU")) + [
            Series(f"psi{c}", self.body_attitude_sigma[:, i], {"ls": "--"})
            for i, c in enumerate("ENU")]
        return plot_panels(self.t, "s", "time", [
            Panel("horizontal 1-sigma and CEP", "m", [
                Series("horizontal sigma", self.horizontal_sigma, {"color": "k"}),
                Series("CEP", self.cep, {"color": "C2"})]),
            Panel("position 1-sigma", "m", group(("dE", "dN", "dU"))),
            Panel("velocity 1-sigma", "m/s", group(("dVE", "dVN", "dVU"))),
            Panel("attitude 1-sigma", "rad", att)],
            title=f"covariance analysis (8): {self.settings.get('rotation_law', '')}",
            axes=axes)

    def sigma_of(self, name: str, unit: str | None = None) -> NDArray:
        """Sigma history of one state, in SI or in ``unit``."""
        if name not in self.state_names:
            raise ArgumentError(f"no state {name!r}; states are "
                                f"{', '.join(self.state_names)}")
        s = self.sigma[:, self.state_names.index(name)]
        return s if unit is None else np.asarray(to_unit(s, unit))


# ============================================================== analysis

def mission_setup(design, trajectory=None, *, law=None, terms=None,
                  step: float | None = None, output_step: float | None = None,
                  initial_attitude_sigma: ArrayLike = 0.0, duration: float | None = None,
                  alignment=None) -> SimpleNamespace:
    """What a covariance analysis of the design's mission starts from (shared with
    :func:`insdesign.analyses.budget.error_budget`).

    Returns a namespace: ``spec``, ``law``, ``traj``, ``t`` (the step grid [s]),
    ``idx`` (output indices into ``t``), ``bounds`` (window limits: one window when
    stationary, :data:`WINDOW_STEPS` steps along a flight), ``layout``, ``noise`` (the
    densities of :func:`~insdesign.models.error_model.engine.noise_densities`), ``P0``,
    ``Pnz0``, ``sz0`` (initial navigation covariance, its cross covariance with the
    sensor states, and their sigma), ``alignment`` (an
    :class:`~insdesign.analyses.alignment.AlignmentResult` or None), ``attitude`` (the
    ``initial_attitude_sigma`` [rad], E, N, U), ``vertical``, ``step``,
    ``output_step``, ``stationary``. The arguments are those of
    :func:`covariance_analysis`.
    """
    from insdesign.analyses.alignment import align
    from insdesign.models.rotation import law_from_design
    spec = ImuSpec.from_design(design)
    law = law_from_design(design) if law is None else law
    traj = build_trajectory(design) if trajectory is None else trajectory
    duration = float(design.mission.duration if duration is None else duration)
    step = float(design.analysis.covariance_step if step is None else step)
    auto = output_step is None and "analysis.output_step" not in design.explicit
    output_step = float(design.analysis.output_step if output_step is None else output_step)
    if not (step > 0 and math.isfinite(step)):
        raise DesignError(f"must be positive, got {step!r} s", "analysis.covariance_step")
    n_steps = max(1, int(round(duration / step)))
    t = np.arange(n_steps + 1) * step
    vertical = design.analysis.vertical_channel or "baro-damped"
    layout = ErrorStateLayout.from_spec(spec, terms, vertical,
                                        angle_axes=2 if "x" in law.axes else 1)
    nn = layout.n_nav
    att = np.broadcast_to(np.asarray(initial_attitude_sigma, float), (3,))
    sz0 = layout.initial_sigma(spec)
    if np.any(att):
        P0 = np.zeros((nn, nn))
        k = layout.names.index("phiE")
        P0[k:k + 3, k:k + 3] = np.diag(att ** 2)
        Pnz0, alignment = None, None
    else:
        if alignment is None:
            alignment = align(design, layout=layout, law=law, spec=spec, step=step)
        elif tuple(alignment.sensor_names) != tuple(layout.names[nn:]) or \
                tuple(alignment.state_names) != tuple(layout.names[:nn]):
            raise ArgumentError("alignment was computed for other error states than this "
                                "analysis; compute it with "
                                "insdesign.analyses.alignment.align(design, layout=...) on "
                                "the same layout")
        P0 = np.array(alignment.P_nav, float)
        Pnz0 = np.array(alignment.P_nz, float) if np.any(alignment.P_nz) else None
        sz0 = np.asarray(alignment.sensor_sigma, float)   # rate random walks: K sqrt(T)
    every = max(1, int(round(output_step / step)))
    if auto:       # a long mission's default outputs are bounded (MAX_DEFAULT_OUTPUTS)
        every = max(every, math.ceil(n_steps / MAX_DEFAULT_OUTPUTS))
    idx = np.unique(np.r_[np.arange(0, n_steps + 1, every), n_steps])
    # a stationary mission compacts to one law period; a flight is discretised and
    # propagated in windows, so that memory stays bounded for long missions
    stationary = bool(getattr(traj, "stationary", False))
    bounds = [0, n_steps] if stationary else \
        list(range(0, n_steps, WINDOW_STEPS)) + [n_steps]
    return SimpleNamespace(spec=spec, law=law, traj=traj, t=t, idx=idx, bounds=bounds,
                           layout=layout, noise=noise_densities(spec), P0=P0, Pnz0=Pnz0,
                           sz0=sz0, alignment=alignment, attitude=att, vertical=vertical,
                           step=step, output_step=every * step, stationary=stationary)


def angle_sensor_attitude(layout, spec, C_ns: NDArray, J: NDArray,
                          axis: int | None = None) -> NDArray:
    """Covariance (M, 3, 3) that the turntable angle sensor adds to the body attitude
    output ``D = A C`` (eq. 3): ``psi = phi - C_ns J eps`` with the angle errors ``eps``
    independent of the navigation errors (bias and noise, per axis); zeros without an
    angle-sensor term. ``axis`` (0 inner, 1 outer) keeps that axis' part alone."""
    out = np.zeros(C_ns.shape[:-2] + (3, 3))
    if "angle" in layout.slices:
        na = layout.slices["angle"].stop - layout.slices["angle"].start
        var = spec.angle_sensor.bias[:na] ** 2 + spec.angle_sensor.noise[:na] ** 2
        if axis is not None:
            var = np.where(np.arange(na) == axis, var, 0.0)
        CJ = C_ns @ J[:, :, :na]
        out = np.einsum("kab,b,kcb->kac", CJ, var, CJ)
    return out


def linear_validity(P_att: NDArray) -> dict:
    """``{"max_attitude_sigma", "limit", "small_angle"}`` of attitude covariances
    (..., 3, 3) [rad^2] against :data:`SMALL_ANGLE_LIMIT`."""
    s = float(np.sqrt(np.max(np.diagonal(P_att, axis1=-2, axis2=-1), initial=0.0)))
    return {"max_attitude_sigma": s, "limit": SMALL_ANGLE_LIMIT,
            "small_angle": bool(s <= SMALL_ANGLE_LIMIT)}


def alignment_settings(setup) -> dict:
    """The settings entries that record where the mission started (codes and numbers)."""
    al = setup.alignment
    nn = setup.layout.n_nav
    init = {n: float(math.sqrt(max(setup.P0[i, i], 0.0)))
            for i, n in enumerate(setup.layout.names[:nn])}
    if al is None:
        return {"initial_alignment": "attitude",
                "initial_attitude_sigma": setup.attitude.tolist(), "initial_sigma": init}
    return {"initial_alignment": al.mode, "initial_attitude_sigma": [0.0, 0.0, 0.0],
            "alignment": dict(al.settings), "initial_sigma": init}


def covariance_analysis(design, trajectory=None, quiet: bool = True, *, law=None,
                        terms=None, step: float | None = None,
                        output_step: float | None = None,
                        initial_attitude_sigma: ArrayLike = 0.0,
                        duration: float | None = None, alignment=None) -> CovarianceResult:
    """Covariance analysis (8) of a design over its mission.

    Parameters
    ----------
    design : Design
        From :func:`insdesign.design.load_design`.
    trajectory : Trajectory, optional
        Default :func:`insdesign.models.trajectory.build_trajectory` (the flight profile, or
        stationary).
    quiet : bool
        No progress output.
    law : RotationLaw, optional
        Default :func:`insdesign.models.rotation.law_from_design`.
    terms : sequence of str, optional
        Sensor-error terms (:data:`insdesign.models.error_model.TERMS`); default all whose sigma is
        non-zero in the spec.
    step : float, optional
        Covariance step [s]; default ``analysis.covariance_step``.
    output_step : float, optional
        Output interval [s]; default ``analysis.output_step``. When the design does not set
        it either, a mission longer than :data:`MAX_DEFAULT_OUTPUTS` outputs (about 5.8 days
        at 10 s) gets the output step ``duration / MAX_DEFAULT_OUTPUTS`` instead, rounded
        to the covariance step; the step used is ``settings["output_step_s"]``.
    initial_attitude_sigma : float or array_like (3,)
        Initial attitude error sigma (E, N, U) [rad], independent of everything else,
        with zero position and velocity error; default 0: the design's ``[alignment]``.
    duration : float, optional
        Mission duration [s]; default ``mission.duration``.
    alignment : AlignmentResult, optional
        The initial alignment (:func:`insdesign.analyses.alignment.align` on the same error
        states); default the design's. The mission starts from its joint covariance of
        the navigation and the sensor errors.

    Returns
    -------
    CovarianceResult
    """
    with Progress(3, "covariance", quiet) as prog:
        su = mission_setup(design, trajectory, law=law, terms=terms, step=step,
                           output_step=output_step,
                           initial_attitude_sigma=initial_attitude_sigma,
                           duration=duration, alignment=alignment)
        layout, t, idx = su.layout, su.t, su.idx
        nn = layout.n_nav
        k = layout.names.index("phiE")
        Pk = np.empty((idx.size, nn, nn))
        Pk[0] = su.P0
        state = (su.P0, su.Pnz0, su.sz0)
        prog.stage("discretise and propagate")
        n_steps = t.size - 1
        # the mission in windows (a stationary IMU with a periodic law: one period of step
        # matrices for all of them), keeping P only at the output steps: memory is
        # O(outputs), whatever the mission's length
        for a, b, disc in discretize_windows(t, su.law, su.traj, window=WINDOW_STEPS,
                                             layout=layout, noise=su.noise, attitude=False):
            sel = np.flatnonzero((idx > a) & (idx <= b))
            P, _, state = propagate_covariance(disc, state[0], state[2], Pnz0=state[1],
                                               return_state=True, record=idx[sel] - a)
            Pk[sel] = P
            prog.update(2.0 * (b - a) / n_steps)
        prog.stage("attitude outputs")
        sz = state[2]
        iE, iN = layout.index("dE"), layout.index("dN")
        sig = np.empty((idx.size, nn))
        sh = np.empty(idx.size)
        cep = np.empty(idx.size)
        body = np.empty((idx.size, 3))
        for i0 in range(0, idx.size, OUTPUT_CHUNK):   # bounded work arrays
            s_ = slice(i0, min(idx.size, i0 + OUTPUT_CHUNK))
            Pc = Pk[s_]
            sig[s_] = np.sqrt(np.maximum(np.diagonal(Pc, axis1=1, axis2=2), 0.0))
            P2 = Pc[:, [iE, iN]][:, :, [iE, iN]]
            sh[s_] = np.sqrt(np.maximum(P2[:, 0, 0] + P2[:, 1, 1], 0.0))
            cep[s_] = cep_from_covariance(P2)
            # body attitude output D = A C: psi = phi - C_ns J eps (angle sensor, eq. 3)
            Patt = Pc[:, k:k + 3, k:k + 3].copy()
            if "angle" in layout.slices:
                C_rec, J_rec = block_attitude(su.law, su.traj, t[idx[s_]])
                Patt = Patt + angle_sensor_attitude(layout, su.spec, C_rec, J_rec)
            body[s_] = np.sqrt(np.maximum(np.diagonal(Patt, axis1=1, axis2=2), 0.0))
        prog.update()
    growth = float(fitted_slope(t[idx], sh))
    settings = {
        "step_s": su.step, "output_step_s": su.output_step, "duration_s": float(t[-1]),
        "n_states": layout.n, "states": list(layout.names), "terms": list(layout.terms),
        "vertical_channel": su.vertical,
        **alignment_settings(su),
        "trajectory": getattr(su.traj, "profile", "stationary" if su.stationary
                              else "flight"),
        "rotation_law": su.law.describe(),
        "process_noise": "arw-vrw-gauss-markov",
        "cep": "exact",
        "growth": "least-squares",
        "linear_model": linear_validity(Pk[:, k:k + 3, k:k + 3]),
        "design_digest": design.digest(),
    }
    return CovarianceResult(t[idx], tuple(layout.names[:nn]), tuple(layout.units[:nn]), sig,
                            Pk, sh, cep, body, float(sh[-1]), float(cep[-1]), growth,
                            tuple(layout.names[nn:]), sz, settings, su.alignment)

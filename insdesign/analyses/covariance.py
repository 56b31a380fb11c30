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
  covariance (not by the ``0.59 (s1 + s2)`` rule), by quadrature and bisection, tabulated
  once against ``s2/s1`` and interpolated (1e-6 relative): see
  :func:`insdesign.core.statistics.cep_from_covariance`.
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

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.analyses.mission import alignment_settings, mission_setup
from insdesign.core.errors import ArgumentError
from insdesign.core.files import Progress
from insdesign.core.statistics import cep_from_covariance
from insdesign.core.tables import TimeSeries
from insdesign.core.units import to_unit
from insdesign.kernels.covariance import covariance_kernel
from insdesign.kernels.discretization import NAV_BLOCK
from insdesign.models.error_model.block import block_attitude
from insdesign.models.error_model.engine import discretize_windows, embed_nav
from insdesign.models.error_model.pinson import nav_indices
from insdesign.models.error_model.responses import fitted_slope

__all__ = ["CovarianceResult", "covariance_analysis", "propagate_covariance",
           "SMALL_ANGLE_LIMIT", "linear_validity", "angle_sensor_attitude"]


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


#: Output samples post-processed at once (sigmas, CEP, body attitude).
OUTPUT_CHUNK = 1 << 15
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
        it either, a mission longer than
        :data:`insdesign.analyses.mission.MAX_DEFAULT_OUTPUTS` outputs (about 5.8 days at
        10 s) gets the output step ``duration / MAX_DEFAULT_OUTPUTS`` instead, rounded to
        the covariance step; the step used is ``settings["output_step_s"]``.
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
        for a, b, disc in discretize_windows(t, su.law, su.traj, window=su.window,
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

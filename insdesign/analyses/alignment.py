"""Initial alignment: the navigation errors at the start of the mission, and how they are
correlated with the sensor errors.

The design's ``[alignment]`` section (:data:`ALIGNMENT_FIELDS`) chooses a mode:

``"gyrocompass"`` (the default)
    A stationary alignment of ``alignment.duration`` at the mission's start position and
    heading: a Kalman filter on the design's augmented error model (the navigation errors
    of (5) and every sensor-error state of the IMU spec, the same
    :class:`~insdesign.models.error_model.ErrorStateLayout` as the mission), propagated on the
    engine's exact discretisation (:func:`~insdesign.models.error_model.discretize`, with the
    process noise of the spec) and updated at every ``analysis.covariance_step`` with a
    zero-velocity measurement (the computed velocity, ``alignment.velocity_noise`` 1 sigma
    per axis). ``alignment.rotation`` says what the block does meanwhile: ``"law"`` turns it
    by the design's rotation law, as a rotating INS aligns; ``"none"`` holds it at zero
    angle; ``"auto"`` (the default, :func:`resolve_rotation`) means ``"law"`` when the law
    turns (``rotation.law`` is not ``"none"``) and ``"none"`` when it does not. A held
    gyrocompass leaves the heading error ``eps_E / (Omega cos L)`` that cancels the east
    gyro bias of a held block; a block that turns afterwards modulates the bias away and
    keeps the heading error, so a rotating design aligned with its block held navigates
    worse than without rotation. Aligning with the law averages the gyro bias out of the
    heading as well.
    Priors: position ``alignment.position`` (the surveyed start point), velocity
    ``alignment.velocity_noise``, tilt ``alignment.prior_tilt`` and heading
    ``alignment.prior_heading`` (what a coarse alignment leaves), sensor states at the
    spec's 1 sigma.
``"given"``
    Independent tilt, heading, velocity and position sigmas (``alignment.tilt``, ...).
``"perfect"``
    No initial error (the founding paper's case).

Assumption (stated in the report)
---------------------------------
The alignment resets the navigation state to the filter's estimate and does **not** feed
the sensor-error estimates back (the IMU is not recalibrated). The mission then starts from
the joint covariance of the navigation error and the *true* sensor errors::

    [[P_nn, P_nz], [P_zn, P_zz]] = [[P_nn(T), P_nz(T)], [P_zn(T), prior]]

with ``P_nn(T)``, ``P_nz(T)`` the navigation block and the navigation-sensor cross block of
the filter's final error covariance. (The residual navigation error is ``-e_x`` with ``e_x``
the filter's estimation error; ``cov(e_x, z) = cov(e_x, z - z_hat)`` because the error of
the optimal estimate is uncorrelated with every estimate, ``z_hat`` included.) This keeps
the cancellations a real alignment makes: levelling leaves the tilt at about ``-b_a / g``
and gyrocompassing the heading at about ``eps_E / (Omega cos L)``, so that a block that
does not turn sees those sensor errors cancelled by the alignment errors.

Closed forms (tests)
--------------------
Stationary, level, sensor axes along E, N, U (heading 0), a long enough alignment:

* levelling: ``phi_E = b_N / g``, ``phi_N = -b_E / g`` (accelerometer biases);
* gyrocompassing: ``phi_U = eps_E / (Omega cos L) + tan(L) phi_N`` (east gyro bias);
* angle random walk ``N`` on the level gyros, with the tilt observed exactly: the heading
  is the Kalman-Bucy estimate of ``u = phi_U`` from ``d phi_E = -a u dt + N dW_E``,
  ``du = a phi_E dt + N dW_U`` (``a = Omega cos L``), whose Riccati equation
  ``p' = N^2 - a^2 p^2 / N^2`` gives ``p(T) = (N^2 / a) coth(a T + acoth(a p_0 / N^2))``;
  for ``a T << 1`` and a diffuse prior, ``sigma_psi = N / (Omega cos L sqrt(T))``
  (:func:`gyrocompass_heading_sigma`).

The alignment is a stationary phase before the mission; the taxi and take-off between
them are not modelled (the mission starts where the alignment ended).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core import earth
from insdesign.core.errors import ArgumentError
from insdesign.core.tables import Tabular
from insdesign.design.alignment_keys import (
    ALIGNMENT_FIELDS,
    MODES,
    ROTATIONS,
    check_design,
    resolve_auto,
)

__all__ = ["ALIGNMENT_FIELDS", "MODES", "ROTATIONS", "PRIOR_TERMS", "WHITE_TERMS",
           "AlignmentResult", "AlignmentSources", "align", "alignment_sources",
           "check_design", "split_prior", "gyrocompass_heading_sigma", "resolve_auto",
           "resolve_rotation", "sensor_states"]

_DEG = math.pi / 180.0

def resolve_rotation(design, law=None) -> str:
    """What the block does during the design's gyrocompass: ``"law"`` or ``"none"``.

    ``alignment.rotation`` as set in the design; when it is left to ``"auto"`` (not in
    ``design.explicit``), ``"law"`` if ``law`` (default: the design's) turns the block and
    ``"none"`` if it is :class:`~insdesign.models.rotation.NoRotation`, so that a law passed in
    (an optimiser's candidate) is aligned with as the design's own law would be.
    """
    if "alignment.rotation" in design.explicit and design.alignment.rotation != "auto":
        return design.alignment.rotation
    if law is None:
        return "none" if design.rotation.law == "none" else "law"
    return "none" if getattr(law, "name", None) == "none" else "law"


def gyrocompass_heading_sigma(arw: float, latitude: float, duration: float,
                              prior: float = math.inf) -> float:
    """Heading sigma [rad] of a gyrocompass limited by the level gyros' angle random walk.

    The Kalman-Bucy solution of the module docstring,
    ``p(T) = (N^2 / a) coth(a T + acoth(a p_0 / N^2))``, ``a = Omega cos L``: exact for
    a tilt that is observed exactly (no accelerometer noise, exact zero-velocity
    measurements) and no other error; ``N / (Omega cos L sqrt(T))`` for ``a T << 1``
    and a diffuse prior.

    Parameters
    ----------
    arw : float
        Angle random walk ``N`` of the level gyros [rad/sqrt(s)].
    latitude : float
        [rad].
    duration : float
        ``T`` [s].
    prior : float
        Heading sigma at the start [rad] (default: diffuse).
    """
    a = earth.RATE * math.cos(latitude)
    q = arw ** 2
    c = 0.0 if math.isinf(prior) else math.atanh(q / (a * prior ** 2))
    return math.sqrt(q / a / math.tanh(a * duration + c))


@dataclass
class AlignmentResult(Tabular):
    """The initial alignment: its covariance history and the mission's initial covariance.

    Attributes
    ----------
    mode : str
        ``"gyrocompass"``, ``"given"`` or ``"perfect"``.
    t : ndarray (M,)
        Times of the alignment [s] (from its start; one point for ``given`` and
        ``perfect``).
    state_names, state_units : tuple of str
        Navigation states and their SI units.
    sigma : ndarray (M, nn)
        1-sigma of the navigation errors during the alignment (after each update).
    P_nav : ndarray (nn, nn)
        Navigation covariance at the end: the mission's initial ``P_nn``.
    P_nz : ndarray (nn, nz)
        Its cross covariance with the true sensor errors: the mission's initial ``P_nz``.
    sensor_names : tuple of str
        Sensor states (the mission's layout).
    sensor_sigma : ndarray (nz,)
        Their 1 sigma at the end of the alignment, where the mission starts (the spec's:
        the alignment does not recalibrate the IMU; a rate random walk has walked for the
        alignment's duration, ``K sqrt(T)``).
    settings : dict
        Codes and numbers: ``mode``, ``duration_s``, ``step_s``, ``rotation`` (``"none"``
        or ``"law"``, resolved), ``rotation_setting`` (``"auto"`` when the design leaves
        it to :func:`resolve_rotation`, else ``"set"``), ``law`` (its description),
        ``velocity_noise``, ``prior_tilt``, ``prior_heading``, ``position_sigma`` (SI),
        ``feedback`` ``"navigation-reset"`` (the navigation state is reset, the sensor
        estimates are not fed back), ``measurement`` ``"zero-velocity"``.
    """

    mode: str
    t: NDArray
    state_names: tuple
    state_units: tuple
    sigma: NDArray
    P_nav: NDArray
    P_nz: NDArray
    sensor_names: tuple
    sensor_sigma: NDArray
    settings: dict = field(default_factory=dict)

    # ------------------------------------------------------------------ numbers
    def final_sigma(self, name: str) -> float:
        """1 sigma of one navigation state at the end of the alignment (SI)."""
        if name not in self.state_names:
            raise ArgumentError(f"no state {name!r}; states are "
                                f"{', '.join(self.state_names)}")
        i = self.state_names.index(name)
        return float(math.sqrt(max(self.P_nav[i, i], 0.0)))

    @property
    def tilt_sigma(self) -> NDArray:
        """Final tilt sigma about east and north [rad]."""
        return np.array([self.final_sigma("phiE"), self.final_sigma("phiN")])

    @property
    def heading_sigma(self) -> float:
        """Final sigma of the azimuth error ``phi_U`` [rad]."""
        return self.final_sigma("phiU")

    def regression(self) -> NDArray:
        """``A = P_nz diag(sigma_z)^-2`` (nn, nz): the part of the initial navigation error
        that is a linear function of the sensor errors, ``x0 = A z + e`` (zero columns for
        sensor states of zero sigma)."""
        s2 = self.sensor_sigma ** 2
        return np.where(s2 > 0, self.P_nz / np.where(s2 > 0, s2, 1.0), 0.0)

    def independent_covariance(self) -> NDArray:
        """Covariance (nn, nn) of ``e``: what the alignment leaves independent of the
        mission's sensor errors (its measurement noise, the prior, and the white and
        Gauss-Markov driving noise during the alignment), ``P_nn - A diag(sigma^2) A^T``."""
        A = self.regression()
        P = self.P_nav - (A * self.sensor_sigma ** 2) @ A.T
        return 0.5 * (P + P.T)

    def draw(self, z: ArrayLike, rng) -> NDArray:
        """Initial navigation errors ``x0 = A z + e`` (nn,) for given sensor errors ``z``
        (in :attr:`sensor_names` order, SI), ``e`` drawn from ``rng``.

        For jointly Gaussian errors this is the exact conditional distribution of the
        initial navigation error given the sensor errors.
        """
        z = np.asarray(z, float)
        if z.shape != (len(self.sensor_names),):
            raise ArgumentError(f"z must hold one value per sensor state "
                                f"({len(self.sensor_names)}), got shape {z.shape}")
        w, V = np.linalg.eigh(self.independent_covariance())
        e = V @ (np.sqrt(np.maximum(w, 0.0)) * rng.standard_normal(w.size))
        return self.regression() @ z + e

    # ------------------------------------------------------------------ tables
    def _columns(self):
        cols = {"t": self.t}
        units = {"t": "s"}
        for i, (n, u) in enumerate(zip(self.state_names, self.state_units)):
            cols[f"sigma_{n}"] = self.sigma[:, i]
            units[f"sigma_{n}"] = u
        return cols, units

    def plot(self, axes=None):
        """Tilt and heading sigma during the alignment, in display units, against time.

        Parameters
        ----------
        axes : sequence of 1 matplotlib Axes, optional

        Returns
        -------
        matplotlib.figure.Figure
        """
        from insdesign.core.figures import Panel, Series, plot_panels
        series = [Series(label, self.sigma[:, self.state_names.index(n)])
                  for n, label in (("phiE", "tilt about east"), ("phiN", "tilt about north"),
                                   ("phiU", "heading (phi_U)"))]
        fig = plot_panels(self.t, "s", "time in the alignment",
                          [Panel("1 sigma", "rad", series, unit="arcmin")], axes=axes,
                          title=None if axes is not None else
                          f"initial alignment: {self.mode}")
        ax = list(np.ravel(axes))[0] if axes is not None else fig.axes[0]
        if np.all(self.sigma[:, [self.state_names.index(n) for n in ("phiE", "phiN",
                                                                    "phiU")]] > 0):
            ax.set_yscale("log")       # tilt and heading differ by orders of magnitude
        return fig


def sensor_states(sensor_names, errors) -> NDArray:
    """The sensor-state vector (in the order of ``sensor_names``, the layout's names) of an
    :class:`~insdesign.models.imu.errors.ImuErrors` realisation (SI).

    The Gauss-Markov states take ``errors.*_gm_initial`` (zero when not given).
    """
    ax = {"x": 0, "y": 1, "z": 2}
    z = np.zeros(len(sensor_names))
    for c, n in enumerate(sensor_names):
        kind, _, sub = n.partition("_")
        if kind in ("ba", "bg"):
            v = (errors.accel_bias if kind == "ba" else errors.gyro_bias)[ax[sub]]
        elif kind in ("gma", "gmg"):
            g0 = errors.accel_gm_initial if kind == "gma" else errors.gyro_gm_initial
            v = 0.0 if g0 is None else g0[ax[sub]]
        elif kind in ("rwa", "rwg"):
            r0 = errors.accel_rw_initial if kind == "rwa" else errors.gyro_rw_initial
            v = 0.0 if r0 is None else r0[ax[sub]]
        elif kind in ("sfa", "sfg"):
            v = (errors.accel_scale_factor if kind == "sfa"
                 else errors.gyro_scale_factor)[ax[sub]]
        elif kind == "asg":
            v = errors.gyro_asymmetry[ax[sub]]
        elif kind in ("ma", "mg"):
            M = errors.accel_misalignment if kind == "ma" else errors.gyro_misalignment
            v = M[ax[sub[0]], ax[sub[1]]]
        elif kind == "ang":
            v = errors.angle_bias[0 if sub == "inner" else 1]
        else:  # pragma: no cover - a layout state this mapping does not know
            raise ArgumentError(f"no sensor error for state {n!r}")
        z[c] = v
    return z


#: Navigation state -> the budget term of its prior (``alignment.position``, ...).
PRIOR_TERMS = {"dE": "prior_position", "dN": "prior_position", "dU": "prior_position",
               "dVE": "prior_velocity", "dVN": "prior_velocity", "dVU": "prior_velocity",
               "phiE": "prior_tilt", "phiN": "prior_tilt", "phiU": "prior_heading"}

#: The engine's sensor-frame white-noise inputs (VRW x, y, z, then ARW x, y, z).
WHITE_TERMS = ("vrw_x", "vrw_y", "vrw_z", "arw_x", "arw_y", "arw_z")


@dataclass
class AlignmentSources:
    """The mission's initial joint covariance split exactly by independent source
    (:func:`alignment_sources`); the parts sum to the alignment's
    ``P_nav``, ``P_nz`` and the sensor variances.

    Attributes
    ----------
    names : tuple of str
        Terms: ``prior_position``, ``prior_velocity``, ``prior_tilt``, ``prior_heading``
        (the prior the alignment starts from), a sensor state (``bg_x``: its value at the
        alignment's start and, for a driven state such as a Gauss-Markov bias, its driving
        noise during the alignment), a white-noise input during the alignment (``arw_x``,
        ``vrw_z``), ``zupt`` (the zero-velocity measurement noise).
    state_names, sensor_names : tuple of str
    P_nav : ndarray (ns, nn, nn)
        Each term's part of the navigation covariance at the mission's start (SI).
    P_nz : ndarray (ns, nn, nz)
        Its part of the cross covariance with the true sensor errors.
    var_z : ndarray (ns, nz)
        Its part of the sensor states' variance (a term moves at most one sensor state).
    """

    names: tuple
    state_names: tuple
    sensor_names: tuple
    P_nav: NDArray
    P_nz: NDArray
    var_z: NDArray

    def get(self, name: str):
        """``(P_nav, P_nz, var_z)`` of a term, or None if it has none."""
        if name not in self.names:
            return None
        i = self.names.index(name)
        return self.P_nav[i], self.P_nz[i], self.var_z[i]


def split_prior(P0: NDArray, state_names) -> dict[str, NDArray]:
    """An initial navigation covariance (nn, nn) split into the :data:`PRIOR_TERMS` (the
    blocks of each group of states; the cross blocks between groups must be zero, as for
    ``given`` sigmas or an attitude sigma); zero terms are left out."""
    P0 = np.asarray(P0, float)
    terms = [PRIOR_TERMS[n] for n in state_names]
    out = {}
    for term in dict.fromkeys(terms):
        m = np.array([x == term for x in terms])
        part = np.where(m[:, None] & m[None, :], P0, 0.0)
        if np.any(part):
            out[term] = part
    rest = P0 - sum(out.values()) if out else P0
    if np.any(np.abs(rest) > 1e-12 * max(float(np.abs(P0).max()), 1e-300)):
        raise ArgumentError("the initial covariance correlates position, velocity, tilt "
                            "and heading: it cannot be split into prior terms")
    return out


def alignment_sources(design, *, layout=None, law=None, spec=None,
                      step: float | None = None) -> AlignmentSources:
    """The design's alignment (:func:`align`, the same arguments) split by source.

    With the gyrocompass filter's gains fixed by the full model, the estimation error and
    the true sensor errors at the alignment's end are a linear function of independent
    sources: the prior of each state, the white noise of each sensor input, the driving
    noise of each driven sensor state (a Gauss-Markov bias), the zero-velocity
    measurement noise. Their covariances add exactly to the filter's. (The filter's
    ``P_nz`` is ``cov(e_nav, e_z)``; the split gives ``cov(e_nav, z)``, equal for the
    optimal filter, see the module docstring.) With ``given`` sigmas the whole initial
    covariance is the prior; ``perfect`` has no term.

    Returns
    -------
    AlignmentSources
    """
    from insdesign.models.error_model.layout import ErrorStateLayout
    from insdesign.models.imu.spec import ImuSpec
    from insdesign.models.rotation import law_from_design
    spec = ImuSpec.from_design(design) if spec is None else spec
    law = law_from_design(design) if law is None else law
    if layout is None:
        layout = ErrorStateLayout.from_spec(spec, None, design.analysis.vertical_channel,
                                            angle_axes=2 if "x" in law.axes else 1)
    nn, nz = layout.n_nav, layout.n_sensor
    state_names, sensor_names = tuple(layout.names[:nn]), tuple(layout.names[nn:])
    acc: dict[str, list] = {}

    def add(term, Pn, Pnz, vz):
        if term in acc:
            acc[term] = [acc[term][0] + Pn, acc[term][1] + Pnz, acc[term][2] + vz]
        else:
            acc[term] = [Pn, Pnz, vz]
    if design.alignment.mode == "gyrocompass":
        step = float(design.analysis.covariance_step if step is None else step)
        _, _, _, split = _gyrocompass(design, spec, layout, law, step,
                                      resolve_rotation(design, law), sources=True)
        for (kind, i), Pn, Pnz, vz in split.parts():
            if kind == "prior":
                term = PRIOR_TERMS[state_names[i]] if i < nn else sensor_names[i - nn]
            elif kind == "white":
                term = WHITE_TERMS[i]
            elif kind == "driven":
                term = sensor_names[i]
            else:
                term = "zupt"
            add(term, Pn, Pnz, vz)
    elif design.alignment.mode == "given":
        P = align(design, layout=layout, law=law, spec=spec, step=step).P_nav
        for term, part in split_prior(P, state_names).items():
            add(term, part, np.zeros((nn, nz)), np.zeros(nz))
    names = tuple(acc)
    if not names:
        return AlignmentSources((), state_names, sensor_names, np.zeros((0, nn, nn)),
                                np.zeros((0, nn, nz)), np.zeros((0, nz)))
    return AlignmentSources(names, state_names, sensor_names,
                            np.stack([acc[k][0] for k in names]),
                            np.stack([acc[k][1] for k in names]),
                            np.stack([acc[k][2] for k in names]))


# ====================================================================== the alignment

def align(design, *, layout=None, law=None, spec=None, step: float | None = None
          ) -> AlignmentResult:
    """The initial alignment of a design (``[alignment]``): see the module docstring.

    Parameters
    ----------
    design : Design
    layout : ErrorStateLayout, optional
        The mission's error-state layout (default: as
        :func:`insdesign.analyses.covariance.covariance_analysis` builds it).
    law : RotationLaw, optional
        The design's law (turned during a gyrocompass with ``alignment.rotation =
        "law"``); default :func:`insdesign.models.rotation.law_from_design`.
    spec : ImuSpec, optional
        Default ``ImuSpec.from_design(design)`` (1-sigma statistics).
    step : float, optional
        Filter step and measurement interval [s]; default ``analysis.covariance_step``.

    Returns
    -------
    AlignmentResult
    """
    from insdesign.models.error_model.layout import ErrorStateLayout
    from insdesign.models.error_model.pinson import NAV_STATES, NAV_UNITS
    from insdesign.models.imu.spec import ImuSpec
    from insdesign.models.rotation import law_from_design
    spec = ImuSpec.from_design(design) if spec is None else spec
    law = law_from_design(design) if law is None else law
    if layout is None:
        layout = ErrorStateLayout.from_spec(spec, None, design.analysis.vertical_channel,
                                            angle_axes=2 if "x" in law.axes else 1)
    nn = layout.n_nav
    names = tuple(layout.names[:nn])
    units = tuple(NAV_UNITS[NAV_STATES.index(n)] for n in names)
    sz = layout.initial_sigma(spec)
    a = design.alignment
    mode = a.mode
    settings = {"mode": mode, "feedback": "navigation-reset"}
    if mode == "gyrocompass":
        step = float(design.analysis.covariance_step if step is None else step)
        rotation = resolve_rotation(design, law)
        t, sig, P, _ = _gyrocompass(design, spec, layout, law, step, rotation)
        explicit = "alignment.rotation" in design.explicit and a.rotation != "auto"
        settings.update(duration_s=float(t[-1]), step_s=step, rotation=rotation,
                        rotation_setting="set" if explicit else "auto",
                        law=(law.describe() if rotation == "law" else "held at zero "
                             "angle"),
                        measurement="zero-velocity", velocity_noise=float(a.velocity_noise),
                        prior_tilt=float(a.prior_tilt), prior_heading=float(a.prior_heading),
                        position_sigma=float(a.position))
        # the rate random walks have walked for the alignment's duration
        sz_end = layout.sigma_after(spec, float(t[-1]))
        return AlignmentResult(mode, t, names, units, sig, P[:nn, :nn], P[:nn, nn:],
                               tuple(layout.names[nn:]), sz_end, settings)
    P = np.zeros((nn, nn))
    if mode == "given":
        diag = {"dE": a.position, "dN": a.position, "dU": a.position,
                "dVE": a.velocity, "dVN": a.velocity, "dVU": a.velocity,
                "phiE": a.tilt, "phiN": a.tilt, "phiU": a.heading}
        P = np.diag([float(diag[n]) ** 2 for n in names])
        settings.update(tilt=float(a.tilt), heading=float(a.heading),
                        velocity=float(a.velocity), position=float(a.position))
    sig = np.sqrt(np.diag(P))[None]
    return AlignmentResult(mode, np.zeros(1), names, units, sig, P,
                           np.zeros((nn, layout.n_sensor)), tuple(layout.names[nn:]), sz,
                           settings)


def _gyrocompass(design, spec, layout, law, step, rotation, sources: bool = False):
    """The alignment filter: times (M,), navigation sigma (M, nn), final covariance (n, n)
    and, with ``sources``, the split of its end state by source (:func:`_split_sources`'s
    raw parts, else None).

    ``P`` is propagated as ``Phi P Phi^T + Q_d`` with the engine's step matrices of the
    augmented model and updated by each zero-velocity measurement (Joseph form), in
    coordinates scaled by the prior sigmas so that every variance is of order one.
    """
    from insdesign.models.error_model.engine import discretize, noise_densities
    from insdesign.models.rotation import NoRotation
    from insdesign.models.trajectory import stationary_trajectory
    a, m = design.alignment, design.mission
    n_steps = max(1, int(round(float(a.duration) / step)))
    t = np.arange(n_steps + 1) * step
    traj = stationary_trajectory(float(m.latitude), float(m.altitude), float(t[-1]),
                                 float(m.heading), float(m.longitude))
    law_a = law if rotation == "law" else NoRotation(law.axes[0])
    disc = discretize(t, law_a, traj, layout=layout, noise=noise_densities(spec),
                      attitude=False, split_noise=sources)
    nn, nz = layout.n_nav, layout.n_sensor
    n = nn + nz
    names = layout.names
    prior = np.zeros(n)
    nav = {"dE": a.position, "dN": a.position, "dU": a.position,
           "dVE": a.velocity_noise, "dVN": a.velocity_noise, "dVU": a.velocity_noise,
           "phiE": a.prior_tilt, "phiN": a.prior_tilt, "phiU": a.prior_heading}
    for i in range(nn):
        prior[i] = float(nav[names[i]])
    prior[nn:] = layout.initial_sigma(spec)
    iv = [names.index(v) for v in ("dVE", "dVN", "dVU") if v in names]
    # scale: the prior sigma, or 1 (SI) for a state that starts exactly known
    D = np.where(prior > 0, prior, 1.0)
    Dinv = 1.0 / D
    P = np.diag((prior * Dinv) ** 2)
    H = np.zeros((len(iv), n))
    H[np.arange(len(iv)), iv] = D[iv]
    R = np.eye(len(iv)) * float(a.velocity_noise) ** 2
    # step matrices of each distinct step, scaled
    rows = disc.Bz.shape[0]
    A0 = disc.A[0]
    Phi = np.zeros((rows, n, n))
    Phi[:, :nn, :nn] = A0                    # stationary: one navigation transition
    Phi[:, :nn, nn:] = disc.Bz
    Phi[:, nn:, nn:] = np.diag(disc.d)
    Q = np.zeros((rows, n, n))
    Q[:, :nn, :nn] = disc.Qnn if disc.Qnn.shape[0] == rows else disc.Qnn[0]
    if disc.Qnz is not None:
        Q[:, :nn, nn:] = disc.Qnz
        Q[:, nn:, :nn] = np.swapaxes(disc.Qnz, 1, 2)
    Q[:, nn:, nn:] = np.diag(disc.Qzz)
    Phi = Dinv[None, :, None] * Phi * D[None, None, :]
    Q = Dinv[None, :, None] * Q * Dinv[None, None, :]
    split = _SourceSplit(disc, prior, D, R, rows) if sources else None
    eye = np.eye(n)
    sig = np.empty((n_steps + 1, nn))
    sig[0] = np.sqrt(np.diag(P)[:nn]) * D[:nn]
    for k in range(n_steps):
        r = disc.index[k]
        P = Phi[r] @ P @ Phi[r].T + Q[r]
        S = H @ P @ H.T + R
        K = np.linalg.solve(S, H @ P).T
        IKH = eye - K @ H
        P = IKH @ P @ IKH.T + K @ R @ K.T
        P = 0.5 * (P + P.T)
        sig[k + 1] = np.sqrt(np.maximum(np.diag(P)[:nn], 0.0)) * D[:nn]
        if split is not None:
            split.step(Phi[r], IKH, K, r)
    return t, sig, D[:, None] * P * D[None, :], split


class _SourceSplit:
    """The alignment's end state split exactly by independent source, with the filter's
    gains (those of the full model) held: the joint of the estimation error ``e`` (n) and
    the true sensor errors ``z`` (nz), ``y = (e, z)``, evolves as
    ``e <- (I - K H)(Phi e + w) - K v``, ``z <- d z + w_z``, linear in the prior
    (``e_0 = (x_nav0, z_0)``, ``z = z_0``), the process noise ``w`` and the measurement
    noise ``v``. Rank-one sources (each prior state) are carried as vectors ``Y``, the
    noise sources (each white input, each driven sensor state, the measurement noise) as
    covariances; all in the filter's scaled coordinates."""

    def __init__(self, disc, prior, D, R, rows):
        nn, nz = disc.layout.n_nav, disc.layout.n_sensor
        n = nn + nz
        self.nn, self.nz, self.D, self.R = nn, nz, D, R
        self.d = np.asarray(disc.d, float)
        live = np.flatnonzero(prior > 0)
        self.rank1 = live                                   # prior states with a sigma
        self.Ye = np.zeros((n, live.size))
        self.Ye[live, np.arange(live.size)] = 1.0           # scaled: prior / D = 1
        self.Yz = np.zeros((nz, live.size))
        for c, i in enumerate(live):
            if i >= nn:
                self.Yz[i - nn, c] = 1.0
        Dinv = 1.0 / D
        qw = disc.Qw                                        # (P or 1, 6, nn, nn)
        noise, Qs = [], []
        for i in range(qw.shape[1]):
            if np.any(qw[:, i]):
                q = np.zeros((qw.shape[0], n, n))
                q[:, :nn, :nn] = qw[:, i]
                noise.append(("white", i))
                Qs.append(np.broadcast_to(q, (rows, n, n)))
        qzz = np.zeros(nz) if disc.Qzz is None else np.asarray(disc.Qzz, float)
        for c in np.flatnonzero(qzz > 0):
            q = np.zeros((rows, n, n))
            if disc.Qnz is not None and disc.gm_weight is not None:
                q[:, :nn, :nn] = disc.gm_noise(c)
                q[:, :nn, nn + c] = disc.Qnz[:, :, c]
                q[:, nn + c, :nn] = disc.Qnz[:, :, c]
            q[:, nn + c, nn + c] = qzz[c]
            noise.append(("driven", int(c)))
            Qs.append(q)
        self.noise = noise
        m = len(noise)
        self.Qs = (np.stack(Qs, axis=1) if m else np.zeros((rows, 0, n, n))) \
            * Dinv[None, None, :, None] * Dinv[None, None, None, :]
        self.Pee = np.zeros((m + 1, n, n))                  # the last: measurement noise
        self.Pez = np.zeros((m + 1, n, nz))
        self.pzz = np.zeros((m + 1, nz))

    def step(self, Phi, IKH, K, r):
        nn = self.nn
        F = IKH @ Phi
        self.Ye = F @ self.Ye
        self.Yz = self.d[:, None] * self.Yz
        Qs = self.Qs[r]
        m = Qs.shape[0]
        Pee = F @ self.Pee @ F.T
        Pez = (F @ self.Pez) * self.d[None, None, :]
        pzz = self.d ** 2 * self.pzz
        if m:
            Pee[:m] += IKH @ Qs @ IKH.T
            Pez[:m] += IKH @ Qs[:, :, nn:]
            pzz[:m] += np.diagonal(Qs[:, nn:, nn:], axis1=1, axis2=2)
        Pee[m] += K @ self.R @ K.T
        self.Pee, self.Pez, self.pzz = 0.5 * (Pee + np.swapaxes(Pee, 1, 2)), Pez, pzz

    def parts(self):
        """``(label, P_nav (nn, nn), P_nz (nn, nz), var_z (nz,))`` of each raw source in SI:
        ``("prior", i)`` each prior state, ``("white", i)``, ``("driven", c)``,
        ``("zupt", 0)``."""
        nn, D = self.nn, self.D
        Dn, Dz = D[:nn], D[nn:]
        out = []
        for c, i in enumerate(self.rank1):
            v = Dn * self.Ye[:nn, c]
            u = Dz * self.Yz[:, c]
            out.append((("prior", int(i)), np.outer(v, v), np.outer(v, u), u ** 2))
        for k, lab in enumerate(self.noise + [("zupt", 0)]):
            out.append((lab, Dn[:, None] * self.Pee[k, :nn, :nn] * Dn[None, :],
                        Dn[:, None] * self.Pez[k, :nn] * Dz[None, :], Dz ** 2 * self.pzz[k]))
        return out

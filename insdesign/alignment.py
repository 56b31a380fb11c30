"""Initial alignment: the navigation errors at the start of the mission, and how they are
correlated with the sensor errors.

The design's ``[alignment]`` section (:data:`ALIGNMENT_FIELDS`) chooses a mode:

``"gyrocompass"`` (the default)
    A stationary alignment of ``alignment.duration`` at the mission's start position and
    heading: a Kalman filter on the design's augmented error model (the navigation errors
    of (5) and every sensor-error state of the IMU spec, the same
    :class:`~insdesign.error_model.ErrorStateLayout` as the mission), propagated on the
    engine's exact discretisation (:func:`~insdesign.error_model.discretize`, with the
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

from . import earth
from .errors import ArgumentError, DesignError
from .results import Tabular
from .schema import NONNEGATIVE, POSITIVE, Field, quantity

__all__ = ["ALIGNMENT_FIELDS", "MODES", "ROTATIONS", "AlignmentResult", "align",
           "check_design", "gyrocompass_heading_sigma", "resolve_auto", "resolve_rotation",
           "sensor_states"]

_DEG = math.pi / 180.0

#: Alignment modes (``alignment.mode``).
MODES = ("gyrocompass", "perfect", "given")

#: What the block does during a gyrocompass (``alignment.rotation``).
ROTATIONS = ("auto", "law", "none")

#: The design keys of the ``[alignment]`` section: dotted key -> field.
ALIGNMENT_FIELDS: dict[str, Field] = {
    "alignment.mode": Field("choice", default="gyrocompass", choices=MODES,
                            doc="initial alignment: a stationary gyrocompass, perfect, or "
                                "given sigmas"),
    "alignment.duration": quantity("min", "10 min", **POSITIVE, hi=24 * 3600.0,
                                   doc="length of the stationary gyrocompass"),
    "alignment.rotation": Field("choice", default="auto", choices=ROTATIONS,
                                doc="'law': the block turns by the design's rotation law "
                                    "during the gyrocompass; 'none': it is held; 'auto': "
                                    "'law' when the law turns, 'none' when it does not"),
    "alignment.velocity_noise": quantity("m/s", "0.01 m/s", **POSITIVE, hi=10.0,
                                         doc="1-sigma noise of each zero-velocity "
                                             "measurement (one per covariance step)"),
    "alignment.prior_tilt": quantity("deg", "1 deg", **POSITIVE, hi=10 * _DEG,
                                     doc="tilt sigma at the start of the gyrocompass"),
    "alignment.prior_heading": quantity("deg", "5 deg", **POSITIVE, hi=30 * _DEG,
                                        doc="heading sigma at the start of the gyrocompass"),
    "alignment.tilt": quantity("arcmin", **NONNEGATIVE, hi=10 * _DEG,
                               doc="given: tilt sigma about each level axis"),
    "alignment.heading": quantity("arcmin", **NONNEGATIVE, hi=30 * _DEG,
                                  doc="given: heading sigma"),
    "alignment.velocity": quantity("m/s", "0 m/s", **NONNEGATIVE, hi=100.0,
                                   doc="given: velocity sigma per axis"),
    "alignment.position": quantity("m", "0 m", **NONNEGATIVE, hi=1e5,
                                   doc="position sigma per axis at the start (given; the "
                                       "surveyed point of a gyrocompass)"),
}


def check_design(design) -> None:
    """Checks of the ``[alignment]`` keys that involve more than one key."""
    a = design.alignment
    if a.mode == "given":
        for k in ("tilt", "heading"):
            if getattr(a, k) is None:
                unit = ALIGNMENT_FIELDS[f"alignment.{k}"].unit
                raise DesignError(f"alignment.mode = \"given\" needs alignment.{k} (a "
                                  f"1-sigma angle in {unit!r}, e.g. \"1 {unit}\")",
                                  f"alignment.{k}")


def resolve_auto(values: dict) -> bool:
    """Resolve ``alignment.rotation = "auto"`` in a design's SI values (in place), so that
    the normalised design (``insdesign check``, the JSON's ``design``) shows what the
    alignment does: ``"law"`` when ``rotation.law`` turns the block, ``"none"`` when it is
    ``"none"``. Returns True when it resolved an ``"auto"`` (the key then counts as not
    set, so that a design derived with another law resolves again)."""
    if values.get("alignment.rotation", "auto") != "auto":
        return False
    values["alignment.rotation"] = "none" if values.get("rotation.law") == "none" \
        else "law"
    return True


def resolve_rotation(design, law=None) -> str:
    """What the block does during the design's gyrocompass: ``"law"`` or ``"none"``.

    ``alignment.rotation`` as set in the design; when it is left to ``"auto"`` (not in
    ``design.explicit``), ``"law"`` if ``law`` (default: the design's) turns the block and
    ``"none"`` if it is :class:`~insdesign.rotation.NoRotation`, so that a law passed in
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
        Their 1 sigma (the spec's; the alignment does not recalibrate the IMU).
    settings : dict
        Codes and numbers: ``mode``, ``duration_s``, ``step_s``, ``rotation`` (``"none"``
        or ``"law"``, resolved), ``rotation_setting`` (``"auto"`` when the design leaves
        it to :func:`resolve_rotation`, else ``"set"``), ``law`` (its description),
        ``velocity_noise``, ``prior_tilt``, ``prior_heading``, ``position_sigma`` (SI),
        ``feedback`` ``"navigation-reset"`` (the navigation state is reset, the sensor estimates are not fed back),
        ``measurement`` ``"zero-velocity"``.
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
        from .presentation.plotting import Panel, Series, plot_panels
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
    :class:`~insdesign.imu.ImuErrors` realisation (SI).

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


# ====================================================================== the alignment

def align(design, *, layout=None, law=None, spec=None, step: float | None = None
          ) -> AlignmentResult:
    """The initial alignment of a design (``[alignment]``): see the module docstring.

    Parameters
    ----------
    design : Design
    layout : ErrorStateLayout, optional
        The mission's error-state layout (default: as
        :func:`insdesign.covariance_analysis.covariance_analysis` builds it).
    law : RotationLaw, optional
        The design's law (turned during a gyrocompass with ``alignment.rotation =
        "law"``); default :func:`insdesign.rotation.law_from_design`.
    spec : ImuSpec, optional
        Default ``ImuSpec.from_design(design)`` (1-sigma statistics).
    step : float, optional
        Filter step and measurement interval [s]; default ``analysis.covariance_step``.

    Returns
    -------
    AlignmentResult
    """
    from .error_model.layout import ErrorStateLayout
    from .error_model.pinson import NAV_STATES, NAV_UNITS
    from .rotation import law_from_design
    from .sensors import ImuSpec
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
        t, sig, P = _gyrocompass(design, spec, layout, law, step, rotation)
        explicit = "alignment.rotation" in design.explicit and a.rotation != "auto"
        settings.update(duration_s=float(t[-1]), step_s=step, rotation=rotation,
                        rotation_setting="set" if explicit else "auto",
                        law=(law.describe() if rotation == "law" else "held at zero "
                             "angle"),
                        measurement="zero-velocity", velocity_noise=float(a.velocity_noise),
                        prior_tilt=float(a.prior_tilt), prior_heading=float(a.prior_heading),
                        position_sigma=float(a.position))
        return AlignmentResult(mode, t, names, units, sig, P[:nn, :nn], P[:nn, nn:],
                               tuple(layout.names[nn:]), sz, settings)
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


def _gyrocompass(design, spec, layout, law, step, rotation):
    """The alignment filter: times (M,), navigation sigma (M, nn), final covariance (n, n).

    ``P`` is propagated as ``Phi P Phi^T + Q_d`` with the engine's step matrices of the
    augmented model and updated by each zero-velocity measurement (Joseph form), in
    coordinates scaled by the prior sigmas so that every variance is of order one.
    """
    from .error_model.engine import discretize, noise_densities
    from .rotation import NoRotation
    from .trajectory import stationary_trajectory
    a, m = design.alignment, design.mission
    n_steps = max(1, int(round(float(a.duration) / step)))
    t = np.arange(n_steps + 1) * step
    traj = stationary_trajectory(float(m.latitude), float(m.altitude), float(t[-1]),
                                 float(m.heading), float(m.longitude))
    law_a = law if rotation == "law" else NoRotation(law.axes[0])
    disc = discretize(t, law_a, traj, layout=layout, noise=noise_densities(spec),
                      attitude=False)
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
    return t, sig, D[:, None] * P * D[None, :]

"""Layout of the augmented error state: the navigation errors, then the sensor errors.

:class:`ErrorStateLayout` appends sensor-error states to the navigation errors of
:mod:`insdesign.models.error_model.pinson` (sensor frame, random constants unless stated):
turn-on biases ``ba_*, bg_*``; first-order Gauss-Markov biases ``gma_*, gmg_*``
(``-1/tau``); rate-random-walk biases ``rwa_*, rwg_*`` (``z' = K n(t)``: zero dynamics,
driven by white noise of density ``K``, zero at switch-on); scale factors ``sfa_*, sfg_*``
(coupled through ``f_s`` and ``omega_is_s``);
gyro scale-factor asymmetry ``asg_*`` (through ``|omega_is_s|``); misalignments ``ma_ij,
mg_ij`` (error ``M_ij`` of axis ``i`` sensing the input about axis ``j``); and the turntable
angle-sensor errors ``ang_inner, ang_outer`` (the error of C in eq. 3). The sensed rate is
``omega_is_s = C_bs^T omega_ib_b + omega_bs_s``: the table rate enters the scale-factor,
asymmetry and misalignment terms. The angle-sensor error does **not** affect navigation
(position, velocity and ``C_ns`` come from eqs. (1) alone); it only corrupts the body
attitude output ``D = A C`` (3): ``psi = phi - C_ns eps_s`` with ``eps_s = [cos i, -sin i,
0] d_outer + [0, 0, 1] d_inner`` (outputs ``psiE, psiN, psiU`` of
:func:`insdesign.models.error_model.systems.augmented_error_model`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.core.errors import ArgumentError, DesignError
from insdesign.models.error_model.pinson import (
    NAV_STATES,
    NAV_UNITS,
    check_vertical,
    nav_state_names,
)

__all__ = ["TERMS", "DRIVEN_SLICES", "ErrorStateLayout"]

#: Sensor-error terms of the augmented model.
TERMS = ("bias", "gauss-markov", "rate-random-walk", "scale-factor", "asymmetry",
         "misalignment", "angle-sensor")

#: Slices of the driven (random-process) bias states: Gauss-Markov and rate random walk.
DRIVEN_SLICES = ("gm_a", "gm_g", "rw_a", "rw_g")


@dataclass
class ErrorStateLayout:
    """Sensor-error states appended to the navigation errors.

    Parameters
    ----------
    terms : sequence of str
        Subset of :data:`TERMS` (default all of them); kept in the order of
        :data:`TERMS`, whatever the order given.
    vertical : str
        Vertical-channel option of the navigation part
        (:data:`~insdesign.models.error_model.pinson.VERTICAL_CHANNELS`); default
        ``"baro-damped"``.
    gm_tau_gyro, gm_tau_accel : array_like (3,)
        Gauss-Markov correlation times [s] (needed with ``"gauss-markov"``); positive;
        a scalar applies to the three axes. Default 3600 s.
    angle_axes : int
        1 (inner only) or 2 (inner and outer, the default) angle-sensor states.

    Attributes
    ----------
    names : tuple of str
        All state names, navigation first.
    units : tuple of str
        The unit of each state of :attr:`names` (``"-"`` for the scale factors).
    n_nav : int
        Number of navigation states (9 or 7).
    """

    terms: Sequence[str] = TERMS
    vertical: str = "baro-damped"
    gm_tau_gyro: ArrayLike = (3600.0, 3600.0, 3600.0)
    gm_tau_accel: ArrayLike = (3600.0, 3600.0, 3600.0)
    angle_axes: int = 2
    names: tuple = field(init=False)
    units: tuple = field(init=False)

    def __post_init__(self):
        check_vertical(self.vertical)
        bad = [t for t in self.terms if t not in TERMS]
        if bad:
            raise ArgumentError(f"unknown error term(s) {bad} in terms; accepted: "
                                f"{', '.join(TERMS)}")
        self.terms = tuple(t for t in TERMS if t in self.terms)
        self.gm_tau_gyro = np.broadcast_to(np.asarray(self.gm_tau_gyro, float), (3,)).copy()
        self.gm_tau_accel = np.broadcast_to(np.asarray(self.gm_tau_accel, float), (3,)).copy()
        if "gauss-markov" in self.terms:
            for key, tau in (("imu.gyro.bias_correlation_time", self.gm_tau_gyro),
                             ("imu.accel.bias_correlation_time", self.gm_tau_accel)):
                if not np.all(np.isfinite(tau)) or np.any(tau <= 0):
                    raise DesignError(f"Gauss-Markov correlation time must be positive "
                                      f"and finite, got {tau.tolist()} s", key)
        nav = nav_state_names(self.vertical)
        names, units = list(nav), [NAV_UNITS[NAV_STATES.index(s)] for s in nav]
        self.slices = {}
        ax = "xyz"
        pairs = [(i, j) for i in range(3) for j in range(3) if i != j]

        def add(term, new, unit):
            self.slices[term] = slice(len(names), len(names) + len(new))
            names.extend(new)
            units.extend([unit] * len(new))

        for t in self.terms:
            if t == "bias":
                add("bias_a", [f"ba_{a}" for a in ax], "m/s^2")
                add("bias_g", [f"bg_{a}" for a in ax], "rad/s")
            elif t == "gauss-markov":
                add("gm_a", [f"gma_{a}" for a in ax], "m/s^2")
                add("gm_g", [f"gmg_{a}" for a in ax], "rad/s")
            elif t == "rate-random-walk":
                add("rw_a", [f"rwa_{a}" for a in ax], "m/s^2")
                add("rw_g", [f"rwg_{a}" for a in ax], "rad/s")
            elif t == "scale-factor":
                add("sf_a", [f"sfa_{a}" for a in ax], "-")
                add("sf_g", [f"sfg_{a}" for a in ax], "-")
            elif t == "asymmetry":
                add("as_g", [f"asg_{a}" for a in ax], "-")
            elif t == "misalignment":
                add("m_a", [f"ma_{ax[i]}{ax[j]}" for i, j in pairs], "rad")
                add("m_g", [f"mg_{ax[i]}{ax[j]}" for i, j in pairs], "rad")
            elif t == "angle-sensor":
                add("angle", ["ang_inner", "ang_outer"][:self.angle_axes], "rad")
        self.names = tuple(names)
        self.units = tuple(units)
        self.n_nav = len(nav)
        self._pairs = pairs

    @property
    def n(self) -> int:
        """Total number of states."""
        return len(self.names)

    @property
    def n_sensor(self) -> int:
        """Number of sensor-error states."""
        return self.n - self.n_nav

    def index(self, name: str) -> int:
        """Index of a state by name.

        Parameters
        ----------
        name : str
            A name of :attr:`names` (e.g. ``"dN"``, ``"bg_x"``, ``"mg_xy"``).

        Returns
        -------
        int
            Its position in the state vector.

        Raises
        ------
        ArgumentError
            If the layout has no state of that name.
        """
        try:
            return self.names.index(name)
        except ValueError:
            raise ArgumentError(f"no state {name!r}; states are {', '.join(self.names)}"
                                ) from None

    def sensor_dynamics(self) -> NDArray:
        """Diagonal of the sensor-state dynamics ``F_z`` [1/s]: ``-1/tau`` for Gauss-Markov,
        zero for the others (constants, and the rate random walks)."""
        d = np.zeros(self.n_sensor)
        if "gm_a" in self.slices:
            o = self.n_nav
            d[self.slices["gm_a"].start - o:self.slices["gm_a"].stop - o] = -1 / self.gm_tau_accel
            d[self.slices["gm_g"].start - o:self.slices["gm_g"].stop - o] = -1 / self.gm_tau_gyro
        return d

    def sensor_coupling(self, f_s: NDArray, omega_is_s: NDArray) -> NDArray:
        """``H`` mapping sensor states to the sensor-frame errors ``r = [da_s; dw_s]``.

        Parameters
        ----------
        f_s : ndarray (..., 3)
            Specific force in the sensor frame [m/s^2].
        omega_is_s : ndarray (..., 3)
            Sensed angular rate of the block [rad/s], including the table rate.

        Returns
        -------
        ndarray (..., 6, n_sensor)
        """
        rows, vals = self.sensor_coupling_sparse(f_s, omega_is_s)
        H = np.zeros(vals.shape[:-1] + (6, self.n_sensor))
        H[..., rows, np.arange(self.n_sensor)] = vals
        return H

    def sensor_coupling_sparse(self, f_s: NDArray, omega_is_s: NDArray
                               ) -> tuple[NDArray, NDArray]:
        """``H`` of :meth:`sensor_coupling` in its sparse form (the one implementation): every
        column of ``H`` has one non-zero.

        Parameters
        ----------
        f_s : ndarray (..., 3)
            Specific force in the sensor frame [m/s^2].
        omega_is_s : ndarray (..., 3)
            Sensed angular rate of the block [rad/s], including the table rate.

        Returns
        -------
        rows : ndarray (n_sensor,) of int
            Row (0-5 of ``r = [da_s; dw_s]``) of each column's non-zero.
        vals : ndarray (..., n_sensor)
            Its value (1, ``f_j``, ``omega_j`` or ``|omega_i|``).
        """
        f_s = np.asarray(f_s, float)
        w = np.asarray(omega_is_s, float)
        rows = np.zeros(self.n_sensor, int)
        vals = np.zeros(f_s.shape[:-1] + (self.n_sensor,))
        o = self.n_nav
        for key, sl in self.slices.items():
            c = np.arange(sl.start - o, sl.stop - o)
            if key in ("bias_a", "gm_a", "rw_a", "bias_g", "gm_g", "rw_g"):
                rows[c] = np.arange(3) + (3 if key[-1] == "g" else 0)
                vals[..., c] = 1.0
            elif key in ("sf_a", "sf_g", "as_g"):
                x = f_s if key == "sf_a" else (w if key == "sf_g" else np.abs(w))
                rows[c] = np.arange(3) + (0 if key == "sf_a" else 3)
                vals[..., c] = x
            elif key in ("m_a", "m_g"):
                x, row0 = (f_s, 0) if key == "m_a" else (w, 3)
                for k, (i, j) in enumerate(self._pairs):
                    rows[c[k]] = row0 + i
                    vals[..., c[k]] = x[..., j]
            elif key == "angle":
                rows[c] = 0
                vals[..., c] = 0.0
        return rows, vals

    def driving_density(self, spec) -> NDArray:
        """Density ``q`` (nz,) of the white noise that drives each sensor state (SI,
        state unit^2 / s): ``2 sigma^2 / tau`` for a Gauss-Markov bias, ``K^2`` for a rate
        random walk, zero for the random constants.

        Parameters
        ----------
        spec : ImuSpec
            The sensor errors (:class:`insdesign.models.imu.spec.ImuSpec`, SI): its
            ``bias_instability`` ``sigma`` [m/s^2, rad/s] and ``rate_random_walk`` ``K``
            [m/s^2/sqrt(s), rad/s/sqrt(s)] per triad; ``tau`` is the layout's.

        Returns
        -------
        q : ndarray, shape (n_sensor,)
            One density per sensor state, in the order of :attr:`names`.
        """
        q = np.zeros(self.n_sensor)
        o = self.n_nav
        src = {"gm_a": 2 * np.asarray(spec.accel.bias_instability, float) ** 2
               / self.gm_tau_accel,
               "gm_g": 2 * np.asarray(spec.gyro.bias_instability, float) ** 2
               / self.gm_tau_gyro,
               "rw_a": np.asarray(spec.accel.rate_random_walk, float) ** 2,
               "rw_g": np.asarray(spec.gyro.rate_random_walk, float) ** 2}
        for key, v in src.items():
            if key in self.slices:
                sl = self.slices[key]
                q[sl.start - o:sl.stop - o] = v
        return q

    def initial_sigma(self, spec) -> NDArray:
        """1-sigma of each sensor state at t = 0 from an :class:`ImuSpec` (SI); zero for
        the rate random walks (they start at switch-on, their value then being part of the
        turn-on bias).

        Parameters
        ----------
        spec : ImuSpec
            The sensor errors (:class:`insdesign.models.imu.spec.ImuSpec`, SI): the
            turn-on bias, bias instability, scale factor and asymmetry, misalignment (one
            sigma per sensor axis, for both of its angles) and the angle-sensor bias.

        Returns
        -------
        ndarray, shape (n_sensor,)
            One sigma per sensor state, in the state's unit (:attr:`units`).
        """
        s = np.zeros(self.n_sensor)
        o = self.n_nav
        src = {"bias_a": spec.accel.bias, "bias_g": spec.gyro.bias,
               "gm_a": spec.accel.bias_instability, "gm_g": spec.gyro.bias_instability,
               "rw_a": np.zeros(3), "rw_g": np.zeros(3),
               "sf_a": spec.accel.scale_factor, "sf_g": spec.gyro.scale_factor,
               "as_g": spec.gyro.scale_factor_asymmetry,
               "m_a": np.repeat(spec.accel.misalignment, 2),
               "m_g": np.repeat(spec.gyro.misalignment, 2),
               "angle": spec.angle_sensor.bias[:self.angle_axes]}
        for key, sl in self.slices.items():
            s[sl.start - o:sl.stop - o] = np.asarray(src[key], float)
        return s

    def sigma_after(self, spec, duration: float) -> NDArray:
        """1-sigma of each sensor state ``duration`` [s] after switch-on (SI): that of
        :meth:`initial_sigma`, and ``K sqrt(duration)`` for the rate random walks (a
        stationary Gauss-Markov bias keeps its sigma). The sensor sigma at the end of a
        gyrocompass alignment of that duration, where the mission starts.

        Parameters
        ----------
        spec : ImuSpec
            The sensor errors (:class:`insdesign.models.imu.spec.ImuSpec`, SI).
        duration : float
            Time since switch-on [s]; a negative one counts as 0.

        Returns
        -------
        ndarray, shape (n_sensor,)
            One sigma per sensor state, in the state's unit (:attr:`units`).
        """
        s = self.initial_sigma(spec)
        walk = np.zeros(self.n_sensor, bool)
        for key in ("rw_a", "rw_g"):
            if key in self.slices:
                sl = self.slices[key]
                walk[sl.start - self.n_nav:sl.stop - self.n_nav] = True
        q = self.driving_density(spec)
        return np.where(walk, np.sqrt(s ** 2 + q * max(float(duration), 0.0)), s)

    @classmethod
    def from_spec(cls, spec, terms: Sequence[str] | None = None,
                  vertical: str = "baro-damped", angle_axes: int = 2,
                  drop_zero: bool = True) -> "ErrorStateLayout":
        """Layout for an :class:`ImuSpec`; terms whose sigma is zero are dropped.

        Parameters
        ----------
        spec : ImuSpec
            The sensor errors (:class:`insdesign.models.imu.spec.ImuSpec`, SI); its
            Gauss-Markov correlation times are the layout's.
        terms : sequence of str, optional
            Subset of :data:`TERMS`; all of them by default.
        vertical : str
            Vertical-channel option of the navigation part; default ``"baro-damped"``.
        angle_axes : int
            1 or 2 (the default) angle-sensor states.
        drop_zero : bool
            Drop the terms whose sigmas (and, for the angle sensor, noise) are all zero
            (default True).

        Returns
        -------
        ErrorStateLayout
        """
        terms = TERMS if terms is None else tuple(terms)
        if drop_zero:
            zero = {"bias": not (np.any(spec.gyro.bias) or np.any(spec.accel.bias)),
                    "gauss-markov": not (np.any(spec.gyro.bias_instability)
                                         or np.any(spec.accel.bias_instability)),
                    "rate-random-walk": not (np.any(spec.gyro.rate_random_walk)
                                             or np.any(spec.accel.rate_random_walk)),
                    "scale-factor": not (np.any(spec.gyro.scale_factor)
                                         or np.any(spec.accel.scale_factor)),
                    "asymmetry": not np.any(spec.gyro.scale_factor_asymmetry),
                    "misalignment": not (np.any(spec.gyro.misalignment)
                                         or np.any(spec.accel.misalignment)),
                    "angle-sensor": not (np.any(spec.angle_sensor.bias)
                                         or np.any(spec.angle_sensor.noise))}
            terms = tuple(t for t in terms if not zero[t])
        return cls(terms, vertical, spec.gyro.bias_correlation_time,
                   spec.accel.bias_correlation_time, angle_axes)

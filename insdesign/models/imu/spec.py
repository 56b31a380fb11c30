"""Sensor error specification of the gyro and accelerometer triads, and the IMU grades.

Every term is a 1-sigma statistic per sensor axis (x, y, z of the sensor block ``s``),
in SI units. The error model of one triad is::

    y = (I + diag(k) + diag(k_a) sign(x) + M) x + b + b_gm(t) + b_rw(t) + w(t)

with ``k`` the scale-factor error, ``k_a`` its asymmetry between positive and negative
inputs, ``M`` the off-diagonal misalignment (non-orthogonality) matrix, ``b`` the constant
(turn-on) bias, ``b_gm`` a first-order Gauss-Markov bias instability of standard deviation
``sigma`` and correlation time ``tau`` (``b_gm' = -b_gm / tau + sqrt(2 sigma^2 / tau)
n(t)``), ``b_rw`` a rate random walk of density ``K`` (``b_rw' = K n(t)``, starting at zero
when the IMU is switched on: its value then is part of ``b``), and ``w`` white noise of
density ``arw`` (gyros, rad/sqrt(s)) or ``vrw`` (accelerometers, m/s/sqrt(s)).

A datasheet entry
-----------------
The three noise terms of an Allan-deviation plot are entered as a datasheet gives them:
the angle (velocity) random walk ``N`` (``imu.gyro.arw``, ``imu.accel.vrw``) and the
rate random walk ``K`` (``imu.gyro.rrw``, ``imu.accel.rrw``) are the model's densities
themselves; the **bias instability** of a datasheet, the floor of its Allan deviation at an
averaging time, is entered as ``imu.gyro.datasheet.bias_instability`` with
``imu.gyro.datasheet.bias_instability_tau`` (likewise ``imu.accel.datasheet.*``) and
sets the Gauss-Markov bias whose own Allan deviation peaks there
(:func:`insdesign.models.imu.allan.gauss_markov_from_floor`: ``tau_c = tau_floor / 1.8926``,
``sigma = floor / 0.6174``). :mod:`insdesign.models.imu.allan` holds the relations (IEEE Std 952).

The ``[imu]`` keys of a design and the named IMU grades are the design layer's
(:mod:`insdesign.design.imu_keys`); this module builds the specification from them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np
from numpy.typing import NDArray

from insdesign.core.errors import DesignError
from insdesign.design.imu_keys import IMU_FIELDS, SIGNED_KEYS, grade_values
from insdesign.design.schema import parse_field

if TYPE_CHECKING:  # pragma: no cover
    from insdesign.design import Design

_DEG = math.pi / 180.0


def gauss_markov_of(values: Mapping[str, Any], triad: str) -> tuple[NDArray, NDArray]:
    """The Gauss-Markov ``(sigma, tau)`` (3,) of a triad (``"gyro"``, ``"accel"``) from
    dotted ``imu.*`` SI values: from the datasheet floor
    (``imu.<triad>.datasheet.bias_instability`` at ``..._tau``,
    :func:`insdesign.models.imu.allan.gauss_markov_from_floor`) when it is given, else
    ``imu.<triad>.bias_instability`` and ``bias_correlation_time`` as given."""
    from insdesign.models.imu.allan import gauss_markov_from_floor
    p = f"imu.{triad}."
    floor = values.get(p + "datasheet.bias_instability")
    if floor is None:
        return (np.asarray(values[p + "bias_instability"], float),
                np.asarray(values[p + "bias_correlation_time"], float))
    tau = values.get(p + "datasheet.bias_instability_tau")
    if tau is None:
        raise DesignError(f"a datasheet bias instability needs the averaging time of its "
                          f"Allan floor: set {p}datasheet.bias_instability_tau (in 's')",
                          p + "datasheet.bias_instability_tau")
    return gauss_markov_from_floor(np.asarray(floor, float), np.asarray(tau, float))


@dataclass(frozen=True)
class TriadSpec:
    """Error statistics of one sensor triad, per axis, SI units.

    Attributes
    ----------
    bias : ndarray (3,)
        Constant bias sigma [rad/s or m/s^2].
    bias_instability : ndarray (3,)
        Gauss-Markov sigma [rad/s or m/s^2].
    bias_correlation_time : ndarray (3,)
        Gauss-Markov correlation time [s].
    noise_density : ndarray (3,)
        White-noise density: ARW [rad/sqrt(s)] or VRW [m/s/sqrt(s)].
    scale_factor : ndarray (3,)
        Scale-factor error sigma [-].
    scale_factor_asymmetry : ndarray (3,)
        Scale-factor asymmetry sigma [-] (zero for accelerometers).
    misalignment : ndarray (3,)
        Sigma of each misalignment angle of the axis' sensor [rad].
    rate_random_walk : ndarray (3,)
        Rate random walk density ``K``: the bias drifts as ``K W(t)`` [rad/s/sqrt(s) or
        m/s^2/sqrt(s)].
    """

    bias: NDArray
    bias_instability: NDArray
    bias_correlation_time: NDArray
    noise_density: NDArray
    scale_factor: NDArray
    scale_factor_asymmetry: NDArray
    misalignment: NDArray
    rate_random_walk: NDArray = field(default_factory=lambda: np.zeros(3))

    @property
    def rrw(self) -> NDArray:
        """The rate random walk density (the design key's name): :attr:`rate_random_walk`."""
        return self.rate_random_walk


@dataclass(frozen=True)
class AngleSensorSpec:
    """Turntable angle-sensor error (the error of C in eq. 3), per axis (inner, outer).

    Attributes
    ----------
    bias : ndarray (2,)
        Constant angle error sigma [rad].
    noise : ndarray (2,)
        White noise per sample [rad].
    """

    bias: NDArray
    noise: NDArray


@dataclass(frozen=True)
class ImuSpec:
    """Error specification of the IMU: gyros, accelerometers and the angle sensor."""

    gyro: TriadSpec
    accel: TriadSpec
    angle_sensor: AngleSensorSpec
    rate: float  #: output rate [Hz]
    grade: str = ""

    @classmethod
    def _from_values(cls, v: Mapping[str, Any], signed: bool = False) -> "ImuSpec":
        """From dotted ``imu.*`` key -> SI value (a design's values); the
        :data:`SIGNED_KEYS` as given with ``signed``, else their magnitudes (1 sigma)."""
        def get(key):
            x = v[key]
            return x if signed or key not in SIGNED_KEYS else np.abs(x)

        def triad(name, noise, asymmetry):
            p = f"imu.{name}."
            sigma, tau = gauss_markov_of(v, name)
            rrw = v.get(p + "rrw")
            return TriadSpec(get(p + "bias"), sigma, tau, v[p + noise],
                             get(p + "scale_factor"), asymmetry(p), get(p + "misalignment"),
                             np.zeros(3) if rrw is None else np.asarray(rrw, float))
        gyro = triad("gyro", "arw", lambda p: get(p + "scale_factor_asymmetry"))
        accel = triad("accel", "vrw", lambda p: np.zeros(3))
        return cls(gyro, accel, AngleSensorSpec(get("imu.angle_sensor.bias"),
                                                v["imu.angle_sensor.noise"]),
                   float(v["imu.rate"]), v["imu.grade"])

    @classmethod
    def from_design(cls, design: "Design", signed: bool = False) -> "ImuSpec":
        """Build the specification from a design's ``[imu]`` section.

        Parameters
        ----------
        design : Design
        signed : bool
            Keep the signs of the :data:`SIGNED_KEYS` (the nominal values of
            ``analysis.error_scenario = "nominal"``, for
            :meth:`insdesign.models.imu.errors.ImuErrors.nominal`). By default their magnitudes are
            the
            1-sigma statistics that the covariance, the alignment filter and the random
            draws use (in the ``"random"`` scenario the values are never negative).
        """
        return cls._from_values(design.values, signed)

    @classmethod
    def from_grade(cls, name: str) -> "ImuSpec":
        """The specification of a named grade (see :data:`GRADE_NAMES`), with the
        defaults of the other ``imu`` keys (as the default design with that grade).

        Raises
        ------
        ArgumentError
            If ``name`` is not a built-in grade.
        """
        given = {"imu.grade": name, **grade_values(name)}
        values = {}
        for key, f in IMU_FIELDS.items():
            text = given.get(key, f.default)
            values[key] = None if text is None else parse_field(key, text, f)
        return cls._from_values(values)

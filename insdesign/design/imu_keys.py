"""The design keys of the ``[imu]`` section, the IMU grades, and their checks that need
no model.

:data:`IMU_FIELDS` is the schema of the section (every term a 1-sigma statistic per
sensor axis, SI inside; the error model they parameterise is :mod:`insdesign.models.imu`),
:data:`GRADES` the named grades read from ``data/grades.toml``, whose values fill in the
keys a design file does not give.
"""

from __future__ import annotations

import math
import sys
from importlib import resources
from typing import Any, Mapping

import numpy as np

from insdesign.core.errors import ArgumentError, DesignError
from insdesign.core.format import format_quantity
from insdesign.design.schema import (
    NONNEGATIVE,
    POSITIVE,
    Field,
    flatten,
    hint,
    parse_field,
    quantity,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

__all__ = ["IMU_FIELDS", "GRADES", "GRADE_NAMES", "SIGNED_KEYS", "check_signs",
           "check_datasheet", "grade_values", "grade_source"]

_DEG = math.pi / 180.0


def _read_grades() -> dict[str, dict]:
    text = resources.files("insdesign").joinpath("data/grades.toml").read_text()
    return tomllib.loads(text)


#: The built-in IMU grades of ``data/grades.toml``: name -> its table (the values as
#: written, with units, a ``description`` and a ``source``).
GRADES: dict[str, dict] = _read_grades()

#: Names of the built-in IMU grades.
GRADE_NAMES = tuple(GRADES)

#: The design keys of the ``[imu]`` section: dotted key -> field.
IMU_FIELDS: dict[str, Field] = {
    "imu.grade": Field("choice", default="medium-accuracy", choices=GRADE_NAMES,
                       doc="named IMU grade; other imu keys override it"),
    "imu.rate": quantity("Hz", "100 Hz", lo=1.0, hi=10000.0, doc="IMU output rate"),
    "imu.lever_arm": quantity("m", "0 m", lo=-10.0, hi=10.0, per_axis=3,
                              doc="accelerometer offset from the turntable centre, block "
                                  "axes"),
    "imu.gyro.bias": quantity("deg/h", per_axis=3, doc="gyro turn-on bias, 1 sigma"),
    "imu.gyro.bias_instability": quantity("deg/h", **NONNEGATIVE, per_axis=3,
                                          doc="gyro Gauss-Markov bias, 1 sigma (its Allan "
                                              "deviation peaks at 0.617 sigma at 1.89 "
                                              "correlation times; a datasheet floor goes "
                                              "in imu.gyro.datasheet.bias_instability)"),
    "imu.gyro.bias_correlation_time": quantity("s", **POSITIVE, per_axis=3,
                                               doc="gyro Gauss-Markov correlation time "
                                                   "(first-order: b' = -b / T + noise)"),
    "imu.gyro.arw": quantity("deg/sqrt(h)", **NONNEGATIVE, per_axis=3,
                             doc="gyro angle random walk"),
    "imu.gyro.rrw": quantity("deg/h/sqrt(h)", "0 deg/h/sqrt(h)", lo=0.0,
                             hi=10.0 * _DEG / 3600.0 / 60.0, per_axis=3,
                             doc="gyro rate random walk K (bias random walk: the Allan "
                                 "deviation's +1/2 slope, K sqrt(tau/3)); at most 10 "
                                 "deg/h/sqrt(h)"),
    "imu.gyro.datasheet.bias_instability": quantity(
        "deg/h", lo=0.0, hi=100.0 * _DEG / 3600.0, per_axis=3,
        doc="datasheet bias instability: the floor of the gyro Allan deviation (its "
            "minimum, as printed; an IEEE 952 flicker coefficient B is a floor of 0.664 B); "
            "sets the Gauss-Markov bias (replaces imu.gyro.bias_instability and "
            "bias_correlation_time); at most 100 deg/h"),
    "imu.gyro.datasheet.bias_instability_tau": quantity(
        "s", lo=0.0, lo_open=True, hi=1e6, per_axis=3,
        doc="averaging time at the gyro Allan floor (needed with "
            "imu.gyro.datasheet.bias_instability); at most 1e6 s"),
    "imu.gyro.scale_factor": quantity("ppm", lo=-0.1, hi=0.1, per_axis=3,
                                      doc="gyro scale-factor error, 1 sigma"),
    "imu.gyro.scale_factor_asymmetry": quantity(
        "ppm", lo=-0.1, hi=0.1, per_axis=3,
        doc="gyro scale-factor asymmetry (+/- rates), 1 sigma"),
    "imu.gyro.misalignment": quantity("arcsec", lo=-1 * _DEG, hi=1 * _DEG, per_axis=3,
                                      doc="gyro axis misalignment, 1 sigma per angle"),
    "imu.accel.bias": quantity("ug", per_axis=3, doc="accelerometer turn-on bias, 1 sigma"),
    "imu.accel.bias_instability": quantity("ug", **NONNEGATIVE, per_axis=3,
                                           doc="accelerometer Gauss-Markov bias, 1 sigma "
                                               "(Allan peak 0.617 sigma at 1.89 "
                                               "correlation times; a datasheet floor goes "
                                               "in imu.accel.datasheet.bias_instability)"),
    "imu.accel.bias_correlation_time": quantity(
        "s", **POSITIVE, per_axis=3, doc="accelerometer Gauss-Markov correlation time "
                                         "(first-order: b' = -b / T + noise)"),
    "imu.accel.vrw": quantity("m/s/sqrt(h)", **NONNEGATIVE, per_axis=3,
                              doc="accelerometer velocity random walk"),
    "imu.accel.rrw": quantity("ug/sqrt(h)", "0 ug/sqrt(h)", lo=0.0,
                              hi=10000.0 * 1e-6 * 9.80665 / 60.0, per_axis=3,
                              doc="accelerometer rate (acceleration) random walk K: bias "
                                  "random walk, the Allan deviation's +1/2 slope; at most "
                                  "10000 ug/sqrt(h)"),
    "imu.accel.datasheet.bias_instability": quantity(
        "ug", lo=0.0, hi=10000.0 * 1e-6 * 9.80665, per_axis=3,
        doc="datasheet bias instability: the floor of the accelerometer Allan deviation "
            "(its minimum, as printed); sets the Gauss-Markov bias (replaces "
            "imu.accel.bias_instability and bias_correlation_time); at most 10000 ug"),
    "imu.accel.datasheet.bias_instability_tau": quantity(
        "s", lo=0.0, lo_open=True, hi=1e6, per_axis=3,
        doc="averaging time at the accelerometer Allan floor (needed with "
            "imu.accel.datasheet.bias_instability); at most 1e6 s"),
    "imu.accel.scale_factor": quantity("ppm", lo=-0.1, hi=0.1, per_axis=3,
                                       doc="accelerometer scale-factor error, 1 sigma"),
    "imu.accel.misalignment": quantity("arcsec", lo=-1 * _DEG, hi=1 * _DEG, per_axis=3,
                                       doc="accelerometer axis misalignment, 1 sigma per "
                                           "angle"),
    "imu.angle_sensor.bias": quantity("arcsec", lo=-1 * _DEG, hi=1 * _DEG, per_axis=2,
                                      doc="turntable angle-sensor constant error (error of "
                                          "C)"),
    "imu.angle_sensor.noise": quantity("arcsec", **NONNEGATIVE, hi=1 * _DEG, per_axis=2,
                                       doc="turntable angle-sensor white noise per sample"),
}


#: The ``[imu]`` keys of constant errors, which ``analysis.error_scenario = "nominal"``
#: takes as signed values (in ``"random"`` they are 1-sigma statistics, never negative).
#: The random-process terms (ARW, VRW, RRW, Gauss-Markov, angle-sensor noise) are never
#: signed.
SIGNED_KEYS = ("imu.gyro.bias", "imu.gyro.scale_factor", "imu.gyro.scale_factor_asymmetry",
               "imu.gyro.misalignment", "imu.accel.bias", "imu.accel.scale_factor",
               "imu.accel.misalignment", "imu.angle_sensor.bias")


def check_signs(values: Mapping[str, Any], scenario: str) -> None:
    """Raise :class:`~insdesign.core.errors.DesignError` for a negative value of a
    :data:`SIGNED_KEYS` key unless ``scenario`` is ``"nominal"``."""
    if scenario == "nominal":
        return
    for key in SIGNED_KEYS:
        v = np.atleast_1d(np.asarray(values[key], float))
        if np.any(v < 0):
            unit = IMU_FIELDS[key].unit
            shown = ", ".join(format_quantity(float(x), unit) for x in v)
            raise DesignError(
                f"{shown}: a negative value is a signed error, which only "
                f"analysis.error_scenario = \"nominal\" accepts; in the \"random\" "
                f"scenario it is a 1-sigma statistic and must be >= 0 {unit}", key)


def check_datasheet(values: Mapping[str, Any], explicit) -> None:
    """Raise :class:`~insdesign.core.errors.DesignError` when a triad's datasheet bias
    instability is given together with the Gauss-Markov keys it sets (``explicit``: the
    keys the design file or overrides give), or without its averaging time."""
    for triad in ("gyro", "accel"):
        p = f"imu.{triad}."
        given = values.get(p + "datasheet.bias_instability") is not None
        if values.get(p + "datasheet.bias_instability_tau") is not None and not given:
            raise DesignError(f"{p}datasheet.bias_instability_tau is the averaging time "
                              f"of a datasheet bias instability: set "
                              f"{p}datasheet.bias_instability too (the Allan floor), or "
                              f"remove it", p + "datasheet.bias_instability_tau")
        if not given:
            continue
        grade = _grade_si(values.get("imu.grade"))
        for key in (p + "bias_instability", p + "bias_correlation_time"):
            # a key the grade gives (with the grade's value) is not the file's own
            own = key in explicit and (key not in grade or not np.array_equal(
                np.asarray(values[key], float), np.asarray(grade[key], float)))
            if own:
                raise DesignError(f"{key} is set from {p}datasheet.bias_instability (the "
                                  f"Allan floor) and its averaging time; give either the "
                                  f"datasheet values or the Gauss-Markov model, not both",
                                  key)
        if values.get(p + "datasheet.bias_instability_tau") is None:
            raise DesignError(f"a datasheet bias instability needs the averaging time of "
                              f"its Allan floor: set {p}datasheet.bias_instability_tau "
                              f"(in 's')", p + "datasheet.bias_instability_tau")


def _grade_si(name) -> dict[str, Any]:
    """The SI values of the keys a built-in grade gives (empty for an unknown name)."""
    if name not in GRADES:
        return {}
    return {k: parse_field(k, text, IMU_FIELDS[k]) for k, text in grade_values(name).items()}


def grade_values(name: str) -> dict[str, Any]:
    """The ``imu.*`` values of a built-in grade, as written (strings with units).

    Parameters
    ----------
    name : str
        One of :data:`GRADE_NAMES`.

    Returns
    -------
    dict
        Dotted key (``"imu.gyro.bias"``) -> value text.
    """
    table = {k: v for k, v in _grade(name).items() if k not in ("description", "source")}
    return flatten({"imu": table}, leaves=IMU_FIELDS)


def grade_source(name: str) -> str:
    """Where the values of a built-in grade come from."""
    return _grade(name)["source"]


def _grade(name: str) -> dict:
    if name not in GRADES:
        raise ArgumentError(f"unknown IMU grade {name!r}; the grades are "
                            f"{', '.join(GRADE_NAMES)}.{hint(str(name), GRADE_NAMES)}")
    return GRADES[name]

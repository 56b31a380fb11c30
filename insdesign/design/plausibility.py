"""Plausibility bounds of the sensor and turntable quantities: the magnitudes a real IMU
of each grade, and a real turntable, have.

A value outside every grade's band is, in practice, a unit slip (a gyro bias typed in
rad/s where deg/h was meant, an accelerometer bias in g where ug was meant): it passes the
schema's hard ranges and runs on to an attitude sigma of thousands of degrees. Design
validation (:mod:`insdesign.design`) therefore refuses it with a message naming the key,
the value, the plausible range and the likely slip, unless the design sets
``analysis.allow_implausible = true`` (``--set analysis.allow_implausible=true``).

:data:`SENSOR_BANDS` gives, for each ``imu`` key, the band of each grade of
``data/grades.toml`` (in the key's display unit); the error threshold is their union ("of
any grade"), because a design may give a tactical gyro with the medium-accuracy
grade's other values. :data:`TURNTABLE_BANDS` are the same for the turntable keys (not
per grade). A zero is always plausible: it leaves that error term (or friction) out.
"""

from __future__ import annotations

import math
import re
from typing import Any, Mapping

import numpy as np

from insdesign.core.errors import DesignError
from insdesign.core.format import fmt
from insdesign.core.units import parse_quantity, parse_unit, to_unit

__all__ = ["SENSOR_BANDS", "TURNTABLE_BANDS", "plausible_range", "check_plausible",
           "ALLOW_KEY"]

#: The design key that lets a design insist on an implausible value.
ALLOW_KEY = "analysis.allow_implausible"

_NAV, _MED, _TAC = "navigation-rlg", "medium-accuracy", "tactical"

#: ``imu`` key -> (display unit, {grade: (lo, hi)}) in the display unit: the magnitude
#: (of a non-zero value) that an IMU of that grade has. Centred on the grade's values in
#: ``data/grades.toml`` and wide (a factor of 10 to 100 each side), overlapping.
SENSOR_BANDS: dict[str, tuple[str, dict[str, tuple[float, float]]]] = {
    "imu.gyro.bias": ("deg/h", {_NAV: (1e-4, 0.01), _MED: (0.003, 0.5),
                                _TAC: (0.1, 100.0)}),
    "imu.gyro.bias_instability": ("deg/h", {_NAV: (1e-5, 0.01), _MED: (1e-4, 0.1),
                                            _TAC: (0.01, 100.0)}),
    "imu.gyro.bias_correlation_time": ("s", {_NAV: (10.0, 1e6), _MED: (10.0, 1e6),
                                             _TAC: (1.0, 1e5)}),
    "imu.gyro.arw": ("deg/sqrt(h)", {_NAV: (1e-4, 0.01), _MED: (5e-4, 0.05),
                                     _TAC: (0.01, 5.0)}),
    "imu.gyro.scale_factor": ("ppm", {_NAV: (0.1, 50.0), _MED: (1.0, 500.0),
                                      _TAC: (10.0, 1e4)}),
    "imu.gyro.scale_factor_asymmetry": ("ppm", {_NAV: (0.01, 20.0), _MED: (0.05, 100.0),
                                                _TAC: (1.0, 1e4)}),
    "imu.gyro.misalignment": ("arcsec", {_NAV: (0.1, 30.0), _MED: (0.5, 100.0),
                                         _TAC: (5.0, 1800.0)}),
    "imu.accel.bias": ("ug", {_NAV: (1.0, 100.0), _MED: (5.0, 1000.0),
                              _TAC: (100.0, 5e4)}),
    "imu.accel.bias_instability": ("ug", {_NAV: (0.1, 50.0), _MED: (0.5, 500.0),
                                          _TAC: (10.0, 5e4)}),
    "imu.accel.bias_correlation_time": ("s", {_NAV: (10.0, 1e6), _MED: (10.0, 1e6),
                                              _TAC: (1.0, 1e5)}),
    "imu.accel.vrw": ("m/s/sqrt(h)", {_NAV: (1e-4, 0.01), _MED: (5e-4, 0.1),
                                      _TAC: (0.005, 1.0)}),
    "imu.accel.scale_factor": ("ppm", {_NAV: (1.0, 500.0), _MED: (5.0, 1000.0),
                                       _TAC: (20.0, 1e4)}),
    "imu.accel.misalignment": ("arcsec", {_NAV: (0.1, 30.0), _MED: (0.5, 100.0),
                                          _TAC: (5.0, 1800.0)}),
    "imu.angle_sensor.bias": ("arcsec", {_NAV: (0.01, 60.0), _MED: (0.05, 300.0),
                                         _TAC: (0.1, 1800.0)}),
    "imu.angle_sensor.noise": ("arcsec", {_NAV: (0.01, 60.0), _MED: (0.05, 300.0),
                                          _TAC: (0.1, 1800.0)}),
}

#: Turntable key -> (display unit, (lo, hi)): what a turntable that carries a sensor
#: block has (from a bench table to a ship's gimbal; every grade alike).
TURNTABLE_BANDS: dict[str, tuple[str, tuple[float, float]]] = {
    "turntable.inertia": ("kg*m^2", (1e-5, 1000.0)),
    "turntable.block_inertia": ("kg*m^2", (1e-5, 1000.0)),
    "turntable.max_torque": ("N*m", (1e-3, 1000.0)),
    "turntable.max_rate": ("deg/s", (0.01, 1000.0)),
    "turntable.max_power": ("W", (1e-6, 1e5)),
    "turntable.angle_range": ("deg", (10.0, 7200.0)),
    "turntable.viscous_friction": ("N*m*s/rad", (1e-6, 10.0)),
    "turntable.coulomb_friction": ("N*m", (1e-6, 100.0)),
}

#: Units a person may have meant, by display unit, in the order they are proposed.
_MEANT = {
    "deg/h": ("deg/h", "deg/s", "rad/s", "mrad/s", "rad/h"),
    "deg/sqrt(h)": ("deg/sqrt(h)", "deg/sqrt(s)", "rad/sqrt(s)", "rad/sqrt(h)"),
    "ug": ("ug", "mg", "g", "m/s^2", "mm/s^2"),
    "m/s/sqrt(h)": ("m/s/sqrt(h)", "m/s/sqrt(s)", "ug/sqrt(Hz)"),
    "ppm": ("ppm", "1", "%"),
    "arcsec": ("arcsec", "arcmin", "deg", "mrad", "urad", "rad"),
    "s": ("s", "min", "h", "ms"),
    "kg*m^2": ("kg*m^2", "g*m^2", "kg*cm^2", "g*cm^2"),
    "N*m": ("N*m", "mN*m"),
    "deg/s": ("deg/s", "rad/s", "deg/h", "rpm"),
    "W": ("W", "kW", "mW"),
    "deg": ("deg", "rad"),
    "N*m*s/rad": ("N*m*s/rad", "mN*m*s/rad"),
}

_NUMBER = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$")


def plausible_range(key: str, grade: str | None = None) -> tuple[str, float, float] | None:
    """The plausible magnitude of a non-zero value of ``key``, in its display unit.

    Parameters
    ----------
    key : str
        A design key (``"imu.gyro.bias"``).
    grade : str, optional
        An IMU grade: its band; None: the union over every grade (the error threshold).

    Returns
    -------
    (unit, lo, hi) or None
        None for a key without plausibility bounds.
    """
    if key in TURNTABLE_BANDS:
        unit, (lo, hi) = TURNTABLE_BANDS[key]
        return unit, lo, hi
    if key not in SENSOR_BANDS:
        return None
    unit, bands = SENSOR_BANDS[key]
    if grade is not None:
        lo, hi = bands[grade]
        return unit, lo, hi
    return unit, min(b[0] for b in bands.values()), max(b[1] for b in bands.values())


def _g(x: float) -> str:
    return f"{x:g}"


def _meant(number: float, written: str, unit: str, lo: float, hi: float) -> str | None:
    """The first of the usual units of ``unit`` (not the one written) in which ``number``
    is plausible, as ``'0.01 deg/h'``."""
    for cand in _MEANT.get(unit, (unit,)):
        if cand.replace(" ", "") == written.replace(" ", ""):
            continue
        try:
            factor, _ = parse_unit(cand)
            shown = to_unit(abs(number) * factor, unit)
        except Exception:   # a candidate of another dimension: skip it
            continue
        if lo * (1 - 1e-9) <= shown <= hi * (1 + 1e-9):
            return f"{_g(number)} {cand}" if cand != "1" else _g(number)
    return None


def _one(key: str, text: Any, si: float, grade: str) -> None:
    if si == 0 or not math.isfinite(si):
        return
    unit, lo, hi = plausible_range(key)
    shown = abs(float(to_unit(si, unit)))
    if lo * (1 - 1e-9) <= shown <= hi * (1 + 1e-9):      # the unit conversion's rounding
        return
    number, written = None, ""
    if isinstance(text, str):
        m = _NUMBER.match(text)
        if m:
            number, written = float(m.group(1)), m.group(2)
    elif isinstance(text, (int, float)) and not isinstance(text, bool):
        number = float(text)
    given = text if isinstance(text, str) else _g(float(si))
    conv = "" if written.replace(" ", "") == unit.replace(" ", "") else \
        f" is {fmt(abs(si), unit, digits=4)}"
    side = "beyond" if shown > hi else "below"
    msg = (f"{given}{conv}, {side} the plausible {_g(lo)}..{_g(hi)} {unit}"
           f"{' of any grade' if key in SENSOR_BANDS else ' of a turntable'}")
    if key in SENSOR_BANDS and grade in SENSOR_BANDS[key][1]:
        _, glo, ghi = plausible_range(key, grade)
        msg += f" (the {grade} grade: {_g(glo)}..{_g(ghi)} {unit})"
    if number is not None:
        meant = _meant(number, written, unit, lo, hi)
        if meant:
            msg += f"; did you mean {meant}?"
    msg += f" Set {ALLOW_KEY} = true to insist"
    raise DesignError(msg, key)


def check_plausible(values: Mapping[str, Any], given: Mapping[str, Any], grade: str
                    ) -> None:
    """Refuse an implausible sensor or turntable value that the design gives.

    Parameters
    ----------
    values : mapping
        Dotted key -> SI value (a design's values).
    given : mapping
        Dotted key -> the value as written (a string with its unit, or a list of them),
        for the keys the file, the grade or an override sets; only these are checked
        (a schema default is plausible by construction).
    grade : str
        The design's ``imu.grade``, whose band the message quotes.

    Raises
    ------
    DesignError
        Naming the key (``key[i]`` for one axis of a list), the value, the plausible range
        of any grade (and of the design's grade) and the likely unit slip.
    """
    for key in (*SENSOR_BANDS, *TURNTABLE_BANDS):
        if key not in given or values.get(key) is None:
            continue
        text = given[key]
        si = np.atleast_1d(np.asarray(values[key], float))
        if isinstance(text, list):
            for i, t in enumerate(text):
                try:
                    _one(key, t, float(parse_quantity(t, plausible_range(key)[0])), grade)
                except DesignError as exc:
                    raise DesignError(str(exc).split(": ", 1)[1], f"{key}[{i}]") from None
        else:
            _one(key, text, float(si[0]), grade)

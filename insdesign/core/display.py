"""The units of display: which unit a person reads each kind of quantity in.

Results are SI; these tables pick the unit of the text tables and the report (the JSON
stays SI, with its ``units`` map).
"""

from __future__ import annotations

#: SI unit of a navigation state -> display unit (position m, attitude arcmin, drift
#: deg/h, accelerometer bias ug, scale factor ppm).
STATE_UNITS = {"m": "m", "m/s": "m/s", "rad": "arcmin", "rad/s": "deg/h",
               "m/s^2": "ug", "-": "ppm"}

#: Optimiser variable -> display unit (``"1"``: a ratio).
VARIABLE_UNITS = {"amplitude": "deg", "period": "s", "rate": "deg/s",
                  "acceleration": "deg/s^2", "sweep": "deg", "rotate_time": "s",
                  "dwell": "s", "accel_fraction": "1", "outer_amplitude": "deg",
                  "outer_period": "s"}

#: Peak of a law on the turntable -> display unit.
PEAK_UNITS = {"torque": "N*m", "rate": "deg/s", "power": "W", "swing": "deg",
              "mean_rate": "deg/s", "angle_range": "deg"}


def state_unit(si_unit: str) -> str:
    """Display unit of a state whose SI unit is ``si_unit`` (itself when not listed)."""
    return STATE_UNITS.get(si_unit, si_unit)


#: Dimension exponents (m, kg, s, rad) -> the SI unit people write for it.
_NAMED_SI = {(2, 1, -2, 0): "N*m", (2, 1, -3, 0): "W", (2, 1, -1, -1): "N*m*s/rad",
             (0, 0, -1, 0): "Hz"}


def si_unit(unit: str) -> str:
    """The SI unit of the dimension of ``unit``: ``"deg/h"`` -> ``"rad/s"``,
    ``"deg/sqrt(h)"`` -> ``"rad/sqrt(s)"``, ``"ug"`` -> ``"m/s^2"``, ``"N*m"`` ->
    ``"N*m"``, ``"ppm"`` -> ``"1"``.

    The result is a unit expression that :func:`insdesign.core.units.parse_unit` reads, with
    the factor 1.
    """
    from insdesign.core.units import parse_unit
    _, dim = parse_unit(unit)
    key = tuple(int(e) if e.denominator == 1 else None for e in dim)
    if key in _NAMED_SI:
        return _NAMED_SI[key]

    def power(base, e):
        e = abs(e)
        if e == 1:
            return base
        if e.denominator == 2 and e.numerator == 1:
            return f"sqrt({base})"
        return f"{base}^{float(e):g}"
    order = (1, 0, 3, 2)    # kg, m, rad, s
    names = ("m", "kg", "s", "rad")
    num = [power(names[i], dim[i]) for i in order if dim[i] > 0]
    den = [power(names[i], dim[i]) for i in order if dim[i] < 0]
    text = "*".join(num) or "1"
    if den:
        text += "/" + (den[0] if len(den) == 1 else "(" + "*".join(den) + ")")
    return text

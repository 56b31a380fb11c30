"""Quantities with units, at the boundary between people and the package.

Inside insdesign every number is SI (m, s, rad, kg). A person writes quantities as
strings, ``"0.01 deg/h"``, ``"0.002 deg/sqrt(h)"``, ``"100 ug"``, ``"50 ppm"``,
``"20 arcsec"``, ``"0.05 kg*m^2"``, ``"0.4 N*m"``, ``"6 deg/s"``, ``"3 h"``; this module
parses them and checks their dimension. The SI prefixes a person writes are accepted
with the units they fit (``"1 kHz"``, ``"2 us"``, ``"400 mN*m"``, ``"5 urad"``), and the
micro sign for ``u`` (``"100 \u00b5g"``).

The plane angle is kept as a base dimension (``rad``), so that a gyro bias written as
``"0.01 m/h"`` is caught. ``g``, ``mg`` and ``ug`` are multiples of standard gravity
(9.80665 m/s^2), as is usual for accelerometers; there is no gram.

Unit expressions use ``*``, ``/``, ``^`` (or ``**``), parentheses and ``sqrt(...)``;
``/`` binds left to right, so ``m/s/sqrt(h)`` is ``m s^-1 h^-1/2``.
"""

from __future__ import annotations

import math
import re
from fractions import Fraction

from insdesign.core.errors import UnitError

G0 = 9.80665  # standard gravity [m/s^2], also earth.G0

# dimension exponents over the base (m, kg, s, rad)
_Dim = tuple  # tuple[Fraction, Fraction, Fraction, Fraction]
_ZERO: _Dim = (Fraction(0),) * 4


def _d(m=0, kg=0, s=0, rad=0) -> _Dim:
    return (Fraction(m), Fraction(kg), Fraction(s), Fraction(rad))


_DEG = math.pi / 180.0
#: name -> (factor to SI, dimension)
_UNITS: dict[str, tuple[float, _Dim]] = {
    "1": (1.0, _ZERO),
    # length
    "m": (1.0, _d(m=1)), "km": (1e3, _d(m=1)), "cm": (1e-2, _d(m=1)),
    "mm": (1e-3, _d(m=1)), "ft": (0.3048, _d(m=1)), "nmi": (1852.0, _d(m=1)),
    # mass
    "kg": (1.0, _d(kg=1)),
    # time and frequency
    "s": (1.0, _d(s=1)), "ms": (1e-3, _d(s=1)), "min": (60.0, _d(s=1)),
    "h": (3600.0, _d(s=1)), "hr": (3600.0, _d(s=1)), "d": (86400.0, _d(s=1)),
    "day": (86400.0, _d(s=1)), "Hz": (1.0, _d(s=-1)),
    # speed: the knot, one nautical mile per hour
    "kn": (1852.0 / 3600.0, _d(m=1, s=-1)),
    # plane angle
    "rad": (1.0, _d(rad=1)), "mrad": (1e-3, _d(rad=1)), "urad": (1e-6, _d(rad=1)),
    "deg": (_DEG, _d(rad=1)), "arcmin": (_DEG / 60, _d(rad=1)),
    "arcsec": (_DEG / 3600, _d(rad=1)), "rev": (2 * math.pi, _d(rad=1)),
    "rpm": (2 * math.pi / 60, _d(s=-1, rad=1)),
    # acceleration as multiples of standard gravity
    "g": (G0, _d(m=1, s=-2)), "mg": (1e-3 * G0, _d(m=1, s=-2)),
    "ug": (1e-6 * G0, _d(m=1, s=-2)),
    # mechanics
    "N": (1.0, _d(m=1, kg=1, s=-2)), "W": (1.0, _d(m=2, kg=1, s=-3)),
    "J": (1.0, _d(m=2, kg=1, s=-2)),
    # dimensionless ratios
    "%": (1e-2, _ZERO), "ppm": (1e-6, _ZERO), "ppb": (1e-9, _ZERO),
}

#: The unit names above, without the SI prefixes added below (the 'did you mean' hints
#: are drawn from these, so that a typo is matched to a unit, not to a prefixed form).
_NAMED = tuple(_UNITS)

#: SI prefixes that a person writes with the units they fit: base unit -> prefixes.
#: (No prefixes on ``g``, which is standard gravity here: ``kg`` is the kilogram and
#: ``mg``/``ug`` are fixed above.)
_PREFIXES = {"n": 1e-9, "u": 1e-6, "m": 1e-3, "c": 1e-2, "k": 1e3, "M": 1e6, "G": 1e9}
_PREFIXED = {
    "m": "nucmk",          # nm, um, cm, mm, km
    "s": "num",            # ns, us, ms
    "Hz": "mkMG",          # mHz, kHz, MHz, GHz
    "rad": "num",          # nrad, urad, mrad
    "N": "umk",            # uN, mN, kN (uN*m, mN*m, kN*m)
    "W": "umk",            # uW, mW, kW
    "J": "mk",             # mJ, kJ
}
for _base, _ps in _PREFIXED.items():
    _f, _dim = _UNITS[_base]
    for _p in _ps:
        _UNITS.setdefault(_p + _base, (_PREFIXES[_p] * _f, _dim))
#: The micro sign (U+00B5) and the Greek mu (U+03BC) are read as the prefix ``u``.
_MICRO = ("\u00b5", "\u03bc")
for _name in [n for n in _UNITS if n.startswith("u") and len(n) > 1]:
    for _mu in _MICRO:
        _UNITS[_mu + _name[1:]] = _UNITS[_name]
del _base, _ps, _f, _dim, _p, _name, _mu

#: Names of common dimensions, for messages.
_DIM_NAMES = {
    _ZERO: "a dimensionless ratio (e.g. 'ppm', '%')",
    _d(m=1): "a length (e.g. 'm', 'km', 'nmi')",
    _d(s=1): "a time (e.g. 's', 'min', 'h')",
    _d(s=-1): "a frequency (e.g. 'Hz', '1/s')",
    _d(rad=1): "an angle (e.g. 'deg', 'arcsec', 'rad')",
    _d(s=-1, rad=1): "an angular rate (e.g. 'deg/h', 'deg/s', 'rad/s')",
    _d(s=-2, rad=1): "an angular acceleration (e.g. 'deg/s^2')",
    _d(s=Fraction(-1, 2), rad=1): "an angle random walk (e.g. 'deg/sqrt(h)')",
    _d(m=1, s=-1): "a speed (e.g. 'm/s', 'km/h')",
    _d(m=1, s=-2): "an acceleration (e.g. 'ug', 'mg', 'm/s^2')",
    _d(m=1, s=Fraction(-3, 2)): "a velocity random walk (e.g. 'm/s/sqrt(h)', 'ug/sqrt(Hz)')",
    _d(s=Fraction(-3, 2), rad=1): "a rate random walk (e.g. 'deg/h/sqrt(h)')",
    _d(m=1, s=Fraction(-5, 2)): "an acceleration random walk (e.g. 'ug/sqrt(h)', "
                                "'m/s^2/sqrt(s)')",
    _d(m=2, kg=1): "a moment of inertia (e.g. 'kg*m^2')",
    _d(m=2, kg=1, s=-2): "a torque (e.g. 'N*m')",
    _d(m=2, kg=1, s=-1, rad=-1): "a viscous friction coefficient (e.g. 'N*m*s/rad')",
    _d(m=2, kg=1, s=-3): "a power (e.g. 'W')",
}

_TOKEN = re.compile(r"\s*(sqrt\(|\*\*|[()*/^]|[A-Za-z%\u00b5\u03bc]+|[0-9]+(?:\.[0-9]*)?|-[0-9]+)")
_NUMBER = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$")


def _tokenize(expr: str) -> list[str]:
    tokens, pos = [], 0
    expr = expr.strip()
    while pos < len(expr):
        m = _TOKEN.match(expr, pos)
        if not m:
            raise UnitError(f"cannot read the unit {expr!r} at {expr[pos:]!r}")
        tokens.append(m.group(1))
        pos = m.end()
    return tokens


class _Parser:
    """Recursive-descent parser of unit expressions into (factor, dimension)."""

    def __init__(self, expr: str):
        self.expr = expr
        self.tokens = _tokenize(expr)
        self.i = 0

    def peek(self):
        return self.tokens[self.i] if self.i < len(self.tokens) else None

    def take(self):
        tok = self.peek()
        if tok is None:
            raise UnitError(f"the unit {self.expr!r} ends too early")
        self.i += 1
        return tok

    def parse(self):
        value = self.product()
        if self.peek() is not None:
            raise UnitError(f"unexpected {self.peek()!r} in the unit {self.expr!r}")
        return value

    def product(self):
        f, d = self.power()
        while self.peek() in ("*", "/"):
            op = self.take()
            f2, d2 = self.power()
            if op == "*":
                f, d = f * f2, tuple(a + b for a, b in zip(d, d2))
            else:
                f, d = f / f2, tuple(a - b for a, b in zip(d, d2))
        return f, d

    def power(self):
        f, d = self.atom()
        if self.peek() in ("^", "**"):
            self.take()
            tok = self.take()
            try:
                e = Fraction(tok)
            except ValueError:
                raise UnitError(f"the exponent {tok!r} in {self.expr!r} is not a number")
            f, d = f ** float(e), tuple(a * e for a in d)
        return f, d

    def atom(self):
        tok = self.take()
        if tok == "sqrt(":
            f, d = self.product()
            if self.take() != ")":
                raise UnitError(f"missing ')' in the unit {self.expr!r}")
            return math.sqrt(f), tuple(a / 2 for a in d)
        if tok == "(":
            value = self.product()
            if self.take() != ")":
                raise UnitError(f"missing ')' in the unit {self.expr!r}")
            return value
        if tok in _UNITS:
            return _UNITS[tok]
        if re.fullmatch(r"[0-9.]+", tok):
            return float(tok), _ZERO
        import difflib
        near = difflib.get_close_matches(tok, _NAMED, n=1)
        hint = f" Did you mean {near[0]!r}?" if near else ""
        raise UnitError(f"unknown unit {tok!r} in {self.expr!r}.{hint}")


def parse_unit(unit: str) -> tuple[float, _Dim]:
    """Factor to SI and dimension of a unit expression such as ``"deg/sqrt(h)"``."""
    if not unit.strip():
        return 1.0, _ZERO
    return _Parser(unit).parse()


def describe_dimension(dim: _Dim) -> str:
    """A readable name of a dimension, for messages."""
    if dim in _DIM_NAMES:
        return _DIM_NAMES[dim]
    parts = [f"{b}^{e}" if e != 1 else b
             for b, e in zip(("m", "kg", "s", "rad"), dim) if e != 0]
    return "[" + " ".join(parts) + "]"


def parse_quantity(text: str | float | int, unit: str, key: str | None = None) -> float:
    """Parse a quantity string into an SI float, checking its dimension.

    Parameters
    ----------
    text : str or number
        ``"0.01 deg/h"``. A bare number is accepted only for dimensionless quantities.
    unit : str
        An expected unit, e.g. ``"deg/h"``; only its dimension matters.
    key : str, optional
        The design key or flag that holds the value, named in error messages.

    Returns
    -------
    float
        The value in SI units (rad/s for ``"deg/h"``).

    Raises
    ------
    UnitError
        If the text cannot be read, the unit is unknown, or the dimension is wrong.
    """
    where = f"{key}: " if key else ""
    _, want = parse_unit(unit)
    if isinstance(text, bool):
        raise UnitError(f"{where}expected a quantity such as '1 {unit}', got {text!r}")
    if isinstance(text, (int, float)):
        if want != _ZERO and text != 0:
            raise UnitError(f"{where}{text!r} has no unit; write it with one, "
                            f"e.g. '{text} {unit}'")
        return float(text)
    if not isinstance(text, str):
        raise UnitError(f"{where}expected a quantity string such as '1 {unit}', "
                        f"got {type(text).__name__} {text!r}")
    s = text.strip().lower()
    if s in ("nan", "inf", "+inf", "-inf", "infinity") or s.split(" ")[0] in (
            "nan", "inf", "+inf", "-inf"):
        raise UnitError(f"{where}{text!r} is not a finite number")
    m = _NUMBER.match(text)
    if not m:
        raise UnitError(f"{where}cannot read {text!r} as a quantity; "
                        f"write a number and a unit, e.g. '1 {unit}'")
    value = float(m.group(1))
    ustr = m.group(2)
    try:
        factor, dim = parse_unit(ustr)
    except UnitError as exc:
        raise UnitError(f"{where}{exc}") from None
    if not ustr and want != _ZERO:
        raise UnitError(f"{where}{text!r} has no unit; write it with one, e.g. "
                        f"'{value:g} {unit}'")
    if dim != want:
        raise UnitError(f"{where}{text!r} is {describe_dimension(dim)}, but "
                        f"{describe_dimension(want)} is expected, in {unit!r} or a unit "
                        f"of the same kind")
    out = value * factor
    if not math.isfinite(out):
        raise UnitError(f"{where}{text!r} is not finite")
    return out


def to_unit(value: float, unit: str):
    """Convert an SI value (float or array) to ``unit``: ``to_unit(x, 'deg/h')``."""
    factor, _ = parse_unit(unit)
    return value / factor


#: Convenience factors, SI per unit.
DEG = _DEG  #: degree, rad
DEG_PER_H = _DEG / 3600.0  #: degree per hour, rad/s
ARW_DEG_PER_SQRT_H = _DEG / 60.0  #: deg/sqrt(h), rad/sqrt(s)
UG = 1e-6 * G0  #: micro-g, m/s^2
RRW_DEG_PER_H_SQRT_H = _DEG / 3600.0 / 60.0  #: deg/h/sqrt(h), rad/s/sqrt(s)
RRW_UG_PER_SQRT_H = 1e-6 * G0 / 60.0  #: ug/sqrt(h), m/s^2/sqrt(s)

"""Number formatting, done one way: every number a person reads passes through here.

A leaf module: it imports nothing from insdesign but :mod:`insdesign.core.units`, so that the
models may use it to word an exception message.

Conventions
-----------
* Values arrive in SI; ``unit`` names the display unit (``"nmi"``, ``"deg/h"``); ``"1"``
  or ``""`` is a plain ratio, shown without a unit.
* ``atol`` is the absolute precision of the computation that made the value, in the
  value's SI unit (results state it, e.g. ``ModulationResult.abserr``): a value with
  ``|value| <= atol`` is numerical noise and is shown as ``0``. The default ``atol = 0``
  shows every value as it is; there is no hidden threshold.
* ``None`` is shown as ``"-"`` (no value); an infinite value as ``inf`` text
  (``"unlimited"`` for a limit).

Functions
---------
:func:`fmt` (a quantity with ``digits`` significant digits and its unit, ``"1.234 nmi"``),
:func:`number` (a bare number in a fixed-width format spec, for text tables),
:func:`fmt_entry` (a matrix entry), :func:`fmt_pct` (a fraction as a percentage),
:func:`fmt_seconds` (a wall time), :func:`format_quantity` (the design-file syntax,
``"0.01 deg/h"``, which :func:`insdesign.core.units.parse_quantity` reads back) and
:func:`denoise` (the value, or 0 when it is below the precision).
"""

from __future__ import annotations

import math

from insdesign.core.units import to_unit

__all__ = ["fmt", "number", "fmt_entry", "fmt_pct", "fmt_seconds", "format_quantity",
           "denoise", "in_unit"]


def denoise(value: float, atol: float = 0.0) -> float:
    """``value``, or ``0.0`` when ``|value| <= atol`` (numerical noise); never ``-0.0``.

    Parameters
    ----------
    value : float
        SI value.
    atol : float
        Absolute precision of the computation that made ``value`` [same unit].
    """
    v = float(value)
    if abs(v) <= atol or v == 0.0:
        return 0.0
    return v


def in_unit(value: float, unit: str) -> float:
    """The SI ``value`` expressed in the display ``unit`` (``"1"`` and ``""``: as is)."""
    return float(value) if unit in ("1", "") else float(to_unit(float(value), unit))


def fmt(value: float | None, unit: str, digits: int = 4, inf: str = "unlimited",
        atol: float = 0.0) -> str:
    """An SI value shown in ``unit`` with ``digits`` significant digits: ``'1.234 nmi'``.

    Parameters
    ----------
    value : float or None
        SI value; None gives ``"-"``.
    unit : str
        Display unit (``"1"`` or ``""``: a ratio, shown without a unit).
    digits : int
        Significant digits. Integers up to 1e9 are written out (``12000``, not
        ``1.2e+04``).
    inf : str
        Text of an infinite value (``'unlimited'`` for a limit, ``'inf'`` for a period).
    atol : float
        Precision of the value [SI]; ``|value| <= atol`` is shown as ``0``.
    """
    if value is None:
        return "-"
    v = float(value)
    if math.isinf(v):
        return inf if v > 0 else "-" + inf
    if math.isnan(v):
        return "nan"
    x = in_unit(denoise(v, atol), unit)
    s = f"{x:.{digits}g}"
    if "e+" in s and abs(x) < 1e9:   # 12000, not 1.2e+04
        s = f"{x:.0f}"
    return s if unit in ("1", "") else f"{s} {unit}"


def number(value: float, spec: str, unit: str = "1", atol: float = 0.0) -> str:
    """A bare number for a text table: ``format(value in unit, spec)``.

    Parameters
    ----------
    value : float
        SI value.
    spec : str
        A format spec, e.g. ``"12.5g"`` or ``"+11.6f"``.
    unit : str
        Display unit the number is expressed in (not printed).
    atol : float
        Precision of the value [SI]: noise is printed as a zero in the same spec.
    """
    v = float(value)
    if math.isfinite(v):
        v = denoise(v, atol)
    return format(in_unit(v, unit) if math.isfinite(v) else v, spec)


def fmt_entry(x: float, atol: float = 0.0) -> str:
    """A matrix entry: ``'+0.1234'``, ``'+3.30e-05'``, or ``'0'`` for zero or noise.

    ``atol`` is the precision of the entry (e.g. ``ModulationResult.abserr['mean_C_ns']``).
    """
    x = denoise(x, atol)
    if x == 0.0:
        return "0"
    return f"{x:+.2e}" if abs(x) < 1e-3 else f"{x:+.4f}"


def fmt_pct(fraction: float | None, digits: int = 3, atol: float = 0.0) -> str:
    """A fraction shown as a percentage, ``'12.3 %'`` (None: ``'-'``)."""
    if fraction is None:
        return "-"
    x = 100 * denoise(fraction, atol)
    s = f"{x:.{digits}g}"
    if "e+" in s and abs(x) < 1e9:   # -9900 %, not -9.9e+03 %
        s = f"{x:.0f}"
    return f"{s} %"


def fmt_seconds(t: float | None) -> str:
    """A wall time: ``'12.3 s'``, ``'0.456 s'``, ``'< 1 ms'`` (None or NaN: ``'-'``)."""
    if t is None or not math.isfinite(float(t)):
        return "-"
    return "< 1 ms" if t < 1e-3 else fmt(t, "s", 3)


def format_quantity(value: float, unit: str, digits: int = 6) -> str:
    """An SI value in the design-file syntax: ``'0.01 deg/h'`` (read back by
    :func:`insdesign.core.units.parse_quantity`)."""
    return f"{to_unit(value, unit):.{digits}g} {unit}".rstrip()

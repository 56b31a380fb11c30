"""The design schema's field type and the validation of one value.

A design key (``rotation.amplitude``) is described by a :class:`Field`: its kind, the unit
in which a person writes it, its default, its bounds and a one-line doc. The modules that
own a concept declare the fields of their keys (the rotation laws theirs, the sensors the
``imu`` keys) and :mod:`insdesign.design` assembles them into the schema; this module
imports nothing from insdesign but :mod:`~insdesign.core.units` and :mod:`~insdesign.core.errors`,
so that every concept can declare fields without importing :mod:`insdesign.design`.

:func:`parse_field` validates one value (as a person writes it) against its field and
returns it in SI units; every problem raises :class:`~insdesign.core.errors.DesignError`
naming the key, the value and what would be accepted.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from typing import Any, Container, Iterable

import numpy as np

from insdesign.core.errors import DesignError, UnitError
from insdesign.core.format import format_quantity
from insdesign.core.units import parse_quantity

__all__ = ["Field", "quantity", "NONNEGATIVE", "POSITIVE", "parse_field", "hint", "flatten"]


@dataclass(frozen=True)
class Field:
    """One key of the design schema.

    Parameters
    ----------
    kind : str
        ``"quantity"``, ``"choice"``, ``"str"``, ``"int"``, ``"ratio"`` (a dimensionless
        number), ``"bool"`` (``true`` or ``false``), ``"quantity_list"`` or
        ``"table_list"``.
    unit : str
        The unit in which the value is shown (and whose dimension it must have).
    default : Any
        The default as a person writes it, or None for 'not set'.
    lo, hi : float, optional
        Bounds in SI units; ``lo_open`` makes the lower one strict (``> lo``).
    choices : tuple of str
        The accepted values of a ``"choice"``.
    per_axis : int
        0 for a scalar; 3 for a scalar or a list of three values (sensor axes);
        2 for a scalar or a list of one or two values (turntable axes, inner first).
    unlimited : bool
        Whether the string ``"unlimited"`` is accepted (stored as ``inf``).
    doc : str
        One line for ``insdesign check`` and the report.
    item_schema : dict of str to Field, optional
        The keys of each row of a ``"table_list"``.
    required : tuple of str
        The keys each row of a ``"table_list"`` must have.
    """

    kind: str
    unit: str = ""
    default: Any = None
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    choices: tuple = ()
    per_axis: int = 0
    unlimited: bool = False
    doc: str = ""
    item_schema: dict | None = None
    required: tuple = ()


def quantity(unit: str, default: str | None = None, lo: float | None = None,
             hi: float | None = None, lo_open: bool = False, per_axis: int = 0,
             unlimited: bool = False, doc: str = "") -> Field:
    """A ``"quantity"`` field: a number with a unit of the dimension of ``unit``.

    ``lo`` and ``hi`` are in SI units (rad for an angle written in deg).
    """
    return Field("quantity", unit, default, lo, hi, lo_open, (), per_axis, unlimited, doc)


#: Bounds of a non-negative quantity (``quantity(..., **NONNEGATIVE)``).
NONNEGATIVE = dict(lo=0.0)
#: Bounds of a strictly positive quantity.
POSITIVE = dict(lo=0.0, lo_open=True)


def flatten(raw: dict, prefix: str = "", leaves: Container[str] = ()) -> dict[str, Any]:
    """Flatten nested TOML tables into dotted keys (``{"gyro": {"bias": x}}`` ->
    ``{"gyro.bias": x}``), stopping at the keys in ``leaves`` (the schema's keys, so that
    a table given for a known key reaches that key's validation whole).

    An empty table is kept as a value, so that it is reported as an unknown key.
    """
    out: dict[str, Any] = {}
    for k, v in raw.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and key not in leaves:
            if not v:
                out[key] = v
            out.update(flatten(v, key + ".", leaves))
        else:
            out[key] = v
    return out


def hint(key: str, candidates: Iterable[str]) -> str:
    """A ``" Did you mean 'x'?"`` sentence for a misspelt ``key``, or ``""``.

    A dotted key is matched whole first, then by its last part alone (``rotation.amplitud``
    finds ``rotation.amplitude``; ``mission.duraton`` finds ``mission.duration``).
    """
    candidates = list(candidates)
    near = difflib.get_close_matches(key, candidates, n=1, cutoff=0.6)
    if not near:
        last = key.rsplit(".", 1)[-1]
        tails = {c.rsplit(".", 1)[-1]: c for c in candidates}
        m = difflib.get_close_matches(last, list(tails), n=1, cutoff=0.6)
        near = [tails[m[0]]] if m else []
    return f" Did you mean '{near[0]}'?" if near else ""


def _check_number(key: str, value: float, f: Field, text: Any) -> None:
    if isinstance(value, float) and math.isnan(value):
        raise DesignError(f"{text!r} is not a number (NaN)", key)
    if value == math.inf and f.unlimited:
        return
    if not math.isfinite(value):
        raise DesignError(f"{text!r} is not finite", key)

    def show(x):
        return format_quantity(x, f.unit) if f.unit else f"{x:g}"

    if f.lo is not None and (value < f.lo or (f.lo_open and value <= f.lo)):
        rel = "greater than" if f.lo_open else "at least"
        raise DesignError(f"{text!r} is out of range: it must be {rel} {show(f.lo)}", key)
    if f.hi is not None and value > f.hi:
        raise DesignError(f"{text!r} is out of range: it must be at most {show(f.hi)}", key)


def _parse_scalar(key: str, text: Any, f: Field) -> float:
    if f.unlimited and isinstance(text, str) and text.strip().lower() == "unlimited":
        return math.inf
    if isinstance(text, float) and not math.isfinite(text):
        raise DesignError(f"{text!r} is not a finite number", key)
    try:
        value = parse_quantity(text, f.unit, key=None)
    except UnitError as exc:
        extra = (" (or \"unlimited\")" if f.unlimited else "")
        raise DesignError(f"{exc}{extra}", key) from None
    _check_number(key, value, f, text)
    return value


def parse_field(key: str, text: Any, f: Field) -> Any:
    """Validate one value of the design key ``key`` and return it in SI units.

    Parameters
    ----------
    key : str
        The dotted key, named in error messages (``"rotation.amplitude"``).
    text : Any
        The value as TOML gives it (``"137.79 deg"``, a list, a table, a number).
    f : Field
        The key's field.

    Returns
    -------
    float, ndarray, str, int or list of dict
        A quantity in SI (an array of ``per_axis`` values for a per-axis field), a choice
        or string as given, or the rows of a table list with their quantities in SI.

    Raises
    ------
    DesignError
        Naming ``key`` (or ``key[i]`` for an element), the value and what is accepted.
    """
    if f.kind == "quantity":
        if f.per_axis and isinstance(text, list):
            n = f.per_axis
            if len(text) not in ((1, 2) if n == 2 else (n,)):
                want = "one or two values (inner, outer)" if n == 2 else f"{n} values (x, y, z)"
                raise DesignError(f"expected a single value or a list of {want}, got "
                                  f"{len(text)} values", key)
            vals = [_parse_scalar(f"{key}[{i}]", t, f) for i, t in enumerate(text)]
            return np.array(vals if n == 3 or len(vals) == 2 else vals * 2)
        if isinstance(text, (list, dict)):
            raise DesignError(f"expected a single quantity such as '1 {f.unit}', got "
                              f"a {'list' if isinstance(text, list) else 'table'}", key)
        v = _parse_scalar(key, text, f)
        return np.full(f.per_axis, v) if f.per_axis else v
    if f.kind == "choice":
        if not isinstance(text, str) or text not in f.choices:
            near = difflib.get_close_matches(str(text), f.choices, n=1)
            hint_ = f" Did you mean {near[0]!r}?" if near else ""
            raise DesignError(f"{text!r} is not one of {', '.join(map(repr, f.choices))}."
                              f"{hint_}", key)
        return text
    if f.kind == "str":
        if not isinstance(text, str) or not text.strip():
            raise DesignError(f"expected a non-empty string, got {text!r}", key)
        return text
    if f.kind == "bool":
        if isinstance(text, str) and text.strip().lower() in ("true", "false"):
            return text.strip().lower() == "true"
        if not isinstance(text, bool):
            raise DesignError(f"expected true or false, got {text!r}", key)
        return text
    if f.kind == "int":
        if isinstance(text, bool) or not isinstance(text, int):
            raise DesignError(f"expected a whole number, got {type(text).__name__} "
                              f"{text!r}", key)
        _check_number(key, text, f, text)
        return int(text)
    if f.kind == "ratio":
        if isinstance(text, bool):
            raise DesignError(f"expected a number, got {text!r}", key)
        if isinstance(text, str):
            v = _parse_scalar(key, text, f)
        elif isinstance(text, (int, float)):
            v = float(text)
            _check_number(key, v, f, text)
        else:
            raise DesignError(f"expected a number, got {type(text).__name__}", key)
        return v
    if f.kind == "quantity_list":
        if not isinstance(text, list) or not text:
            raise DesignError(f"expected a non-empty list of quantities in {f.unit!r}", key)
        return np.array([_parse_scalar(f"{key}[{i}]", t, f) for i, t in enumerate(text)])
    if f.kind == "table_list":
        if not isinstance(text, list) or not all(isinstance(t, dict) for t in text):
            raise DesignError("expected a list of tables, e.g. "
                              "[{ kind = \"straight\", duration = \"10 min\" }]", key)
        rows = []
        for i, row in enumerate(text):
            out = {}
            for k, v in row.items():
                sub = f"{key}[{i}].{k}"
                if k not in f.item_schema:
                    raise DesignError(f"unknown key '{k}'.{hint(k, f.item_schema)} "
                                      f"Accepted: {', '.join(f.item_schema)}", sub)
                out[k] = parse_field(sub, v, f.item_schema[k])
            missing = [k for k in f.required if k not in out]
            if missing:
                raise DesignError(f"each row needs {' and '.join(map(repr, f.required))}; "
                                  f"this one has no {', '.join(map(repr, missing))}",
                                  f"{key}[{i}]")
            rows.append(out)
        return rows
    raise AssertionError(f"unknown field kind {f.kind}")  # pragma: no cover

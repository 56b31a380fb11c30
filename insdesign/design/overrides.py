"""Overrides of a design's keys (``KEY=VALUE``, as ``--set`` gives them), and design values
written back as TOML text.

An override names a dotted key of :data:`insdesign.design.fields.SCHEMA`, or one field of a
row of a list of tables (``mission.segments[1].duration="2 min"``); its value is TOML
(a quantity is a string with its unit).
"""

from __future__ import annotations

import copy
import json
import re
import sys
from collections.abc import Mapping
from typing import Any, Sequence

import numpy as np

from insdesign.core.errors import DesignError
from insdesign.design.schema import (
    hint,
    parse_field,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib
from insdesign.design.fields import SCHEMA, SECTIONS


def toml_value(v: Any) -> str:
    """A value as TOML text (a string, bool, number, list or inline table).

    Parameters
    ----------
    v : str, bool, int, float, list, tuple or mapping
        The value, as a design file writes it (a quantity is a string with its unit,
        ``"140 deg"``); numpy scalars are accepted; lists and mappings are written
        element by element.

    Returns
    -------
    str
        Its TOML text: a string quoted (``'"140 deg"'``), ``true``/``false``, a number's
        ``repr``, ``[a, b]`` or ``{ k = v }``.

    Raises
    ------
    DesignError
        For a value of another type.
    """
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, float, np.integer, np.floating)):
        return repr(v.item() if hasattr(v, "item") else v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise DesignError(f"cannot write {type(v).__name__} {v!r} as a design value; give a "
                      f"string with its unit, a number, a list or a table")


def override_list(overrides: "str | Mapping[str, Any] | Sequence[str] | None") -> list[str]:
    """Overrides as a list of ``KEY=VALUE`` strings.

    Parameters
    ----------
    overrides : str, mapping or sequence of str, optional
        One ``"KEY=VALUE"`` string (``"rotation.amplitude=140 deg"``), a mapping of keys to
        values (``{"rotation.amplitude": "140 deg"}``, values as a design file writes them),
        or a sequence of ``KEY=VALUE`` strings (what ``--set`` gives); None for none.

    Raises
    ------
    DesignError
        For another type, naming what is accepted.
    """
    if overrides is None:
        return []
    if isinstance(overrides, str):
        return [overrides]
    if isinstance(overrides, Mapping):
        return [f"{k}={toml_value(v)}" for k, v in overrides.items()]
    if isinstance(overrides, (list, tuple)) and all(isinstance(o, str) for o in overrides):
        return list(overrides)
    raise DesignError(f"overrides must be a 'KEY=VALUE' string, a mapping of keys to "
                      f"values or a list of 'KEY=VALUE' strings, got "
                      f"{type(overrides).__name__} {overrides!r}"[:300], "overrides")


_INDEXED = re.compile(r"^(?P<base>[a-z_.]+)\[(?P<i>-?\d+)\]\.(?P<sub>[a-z_]+)$")


def override_positions(overrides: Sequence[str]) -> dict[str, int]:
    """Schema key -> the position of the last of ``overrides`` that sets it."""
    return {override_key(o): i for i, o in enumerate(overrides)}


def override_key(item: str) -> str:
    """The schema key an override sets (``mission.segments`` for
    ``mission.segments[1].duration=5 s``).

    Parameters
    ----------
    item : str
        One ``KEY=VALUE`` override (or a bare key).

    Returns
    -------
    str
        The key before ``=``, stripped; for a row of a list of tables, the list's key
        without the index and field.
    """
    key = item.split("=", 1)[0].strip()
    m = _INDEXED.match(key)
    return m.group("base") if m else key

def unflatten(flat: dict[str, Any]) -> dict:
    raw: dict = {}
    for key, v in flat.items():
        node = raw
        *parts, last = key.split(".")
        for p in parts:
            node = node.setdefault(p, {})
        node[last] = v
    return raw


def apply_overrides(raw: dict, overrides: "str | Mapping[str, Any] | Sequence[str]"
                    ) -> dict:
    """Apply ``KEY=VALUE`` overrides to a raw (nested) design dict, in place.

    The value is read as a TOML value if it is one (``3``, ``"140 deg"``,
    ``["1 deg/h", "2 deg/h", "0 deg/h"]``), and as a plain string otherwise
    (``140 deg``, as a shell leaves ``rotation.amplitude="140 deg"``). A key of one row
    of a list of tables is given with the row's index from 0:
    ``mission.segments[1].duration=5 s`` (``-1`` is the last row). ``overrides`` may be
    one string, a mapping or a list (:func:`override_list`).

    Parameters
    ----------
    raw : dict
        A design as TOML reads it: section -> key -> value (units in the strings),
        changed in place.
    overrides : str, mapping or sequence of str
        The overrides, applied in order (a later one wins).

    Returns
    -------
    dict
        ``raw`` itself, with the overrides applied (not yet validated: the values are
        checked when the design is built).

    Raises
    ------
    DesignError
        For an item without ``=`` or a key, a section or unknown key, an index into a key
        that is not a list of tables, or a row that does not exist; the message names
        the key.
    """
    for item in override_list(overrides):
        if "=" not in item:
            raise DesignError(f"override {item!r} is not of the form KEY=VALUE, "
                              f"e.g. rotation.amplitude=\"140 deg\"", "--set")
        key, text = (s.strip() for s in item.split("=", 1))
        if not key:
            raise DesignError(f"override {item!r} has no key before '='", "--set")
        if key in SECTIONS:
            raise DesignError(f"'{key}' is a section; set one of its keys, e.g. "
                              f"{next(k for k in SCHEMA if k.startswith(key + '.'))}=...",
                              key)
        indexed = _INDEXED.match(key)
        base = indexed.group("base") if indexed else key
        if base not in SCHEMA:
            raise DesignError(f"unknown key in --set {item!r}.{hint(base, SCHEMA)}", key)
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text
        node = raw
        *parts, last = base.split(".")
        for p in parts:
            nxt = node.setdefault(p, {})
            if not isinstance(nxt, dict):
                raise DesignError(f"cannot set {key}: {p} is not a table", key)
            node = nxt
        if indexed:
            _set_row(node, last, base, key, int(indexed.group("i")), indexed.group("sub"),
                     value)
        else:
            node[last] = value
    return raw


def _set_row(node: dict, last: str, base: str, key: str, i: int, sub: str,
             value: Any) -> None:
    """``node[last][i][sub] = value`` for an indexed override of a list of tables."""
    f = SCHEMA[base]
    if f.kind != "table_list":
        raise DesignError(f"{base} is not a list of tables; an index [i] is for "
                          f"mission.segments and rotation.positions", key)
    if sub not in f.item_schema:
        raise DesignError(f"unknown key '{sub}' of a row of {base}.{hint(sub, f.item_schema)} "
                          f"Accepted: {', '.join(f.item_schema)}", key)
    rows = node.get(last, copy.deepcopy(f.default) or [])
    if not isinstance(rows, list):
        raise DesignError(f"cannot set {key}: {base} is not a list of tables", key)
    if not -len(rows) <= i < len(rows):
        raise DesignError(f"there is no row {i}: {base} has {len(rows)} row"
                          f"{'' if len(rows) == 1 else 's'} (indices 0 to {len(rows) - 1}); "
                          f"set the whole list to add one", key)
    rows = [dict(r) for r in rows]
    rows[i][sub] = value
    node[last] = rows


def says_nothing_new(key: str, value: Any) -> bool:
    """Whether a value only says what an ignoring law or profile implies: an empty list
    of tables (no segments, no positions) or a zero speed (a stationary profile)."""
    if SCHEMA[key].kind == "table_list":
        return value == []
    if key == "mission.speed":
        try:
            return parse_field(key, value, SCHEMA[key]) == 0
        except DesignError:
            return False
    return False

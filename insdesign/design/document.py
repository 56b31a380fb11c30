"""Design files: the schema, strict validation, overrides and the built-in default design.

A design is a TOML file (UTF-8, a byte-order mark allowed) with the sections
``[mission]``, ``[imu]``, ``[rotation]``, ``[turntable]``, ``[alignment]``, ``[analysis]``
and ``[requirements]``. Quantities are strings with units (``latitude = "55 deg"``); every
key is checked against :data:`SCHEMA`, so a typo gets a 'did you mean' hint and a wrong
dimension names the key, the value and the expected unit. Inside the package a
:class:`Design` holds SI values only.

The schema is assembled here from the key tables of the design layer: the ``imu`` keys
of :mod:`insdesign.design.imu_keys`, the ``rotation`` keys of each law of
:mod:`insdesign.design.law_keys`, the ``alignment`` keys of
:mod:`insdesign.design.alignment_keys`, the rest below; the field type and the validation
of one value are :mod:`insdesign.design.schema`'s. This module imports no physical model:
:func:`load_design` checks every key and the checks of several keys that need none. The
law built from its parameters and its swing on the cable are checked by
:func:`insdesign.models.check.check_design` (which :func:`insdesign.load_design` and the
command line run); whether the turntable can carry the law is
:func:`insdesign.models.turntable.check_feasible`'s question.

Examples
--------
>>> from insdesign.design import load_design
>>> d = load_design(None, overrides=["rotation.amplitude=140 deg"])
>>> round(float(d.rotation.amplitude), 4)
2.4435
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from types import SimpleNamespace
from typing import Any, Sequence

import numpy as np

from insdesign.core.errors import DesignError
from insdesign.core.format import format_quantity
from insdesign.design.alignment_keys import ALIGNMENT_FIELDS
from insdesign.design.alignment_keys import check_design as check_alignment
from insdesign.design.alignment_keys import resolve_auto as resolve_alignment_auto
from insdesign.design.imu_keys import IMU_FIELDS, check_datasheet, check_signs, grade_values
from insdesign.design.law_keys import LAW_KEYS, check_law_keys, design_fields
from insdesign.design.plausibility import ALLOW_KEY, check_plausible
from insdesign.design.schema import (
    NONNEGATIVE,
    POSITIVE,
    Field,
    flatten,
    hint,
    parse_field,
    quantity,
)
from insdesign.design.scope import readers, reads, selector_of, what_it_reads

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

SECTIONS = ("mission", "imu", "rotation", "turntable", "alignment", "analysis",
            "requirements")

_DEG = math.pi / 180.0
#: Keys that say where independent work runs (:func:`insdesign.runtime.executor.executor_for`),
#: not what it computes: not part of :meth:`Design.digest`.
EXECUTION_KEYS = ("analysis.workers", "analysis.scheduler")
#: Longest mission a design may ask for [s] (30 days): the engines stream it in bounded
#: memory (O(output samples)).
MAX_DURATION = 30 * 86400.0

SEGMENT_SCHEMA: dict[str, Field] = {
    "kind": Field("choice", choices=("straight", "turn", "climb", "speed"),
                  doc="segment type"),
    "duration": quantity("s", **POSITIVE, doc="segment duration"),
    "heading_change": quantity("deg", doc="heading change of a turn (positive to the right)"),
    "altitude_change": quantity("m", doc="altitude change of a climb (negative: descent)"),
    "speed_change": quantity("m/s", doc="ground-speed change"),
}

_MISSION: dict[str, Field] = {
    "mission.name": Field("str", default="unnamed design", doc="design name"),
    "mission.profile": Field("choice", default="flight",
                             choices=("flight", "stationary", "ship"),
                             doc="flight profile, a stationary IMU, or a ship (legs plus "
                                 "sea-state motion)"),
    "mission.latitude": quantity("deg", "55 deg", lo=-90 * _DEG, hi=90 * _DEG,
                                 doc="initial geodetic latitude"),
    "mission.longitude": quantity("deg", "0 deg", lo=-180 * _DEG, hi=360 * _DEG,
                                  doc="initial longitude"),
    "mission.altitude": quantity("m", "0 m", lo=-500.0, hi=30000.0,
                                 doc="initial altitude above the ellipsoid"),
    "mission.duration": quantity("h", "3 h", lo=0.0, hi=MAX_DURATION, lo_open=True,
                                 doc="mission duration (at most 30 days)"),
    "mission.speed": quantity("m/s", "220 m/s", lo=0.0, hi=1000.0,
                              doc="initial ground speed (flight profile)"),
    "mission.heading": quantity("deg", "0 deg", lo=-360 * _DEG, hi=360 * _DEG,
                                doc="initial true heading, clockwise from north"),
    "mission.segments": Field("table_list", default=[], item_schema=SEGMENT_SCHEMA,
                              required=("kind", "duration"),
                              doc="flight segments in order; straight flight fills the rest"),
    # the ship profile's sea-state motion (insdesign.models.sea.SeaMotion)
    "mission.sea.state": Field("int", lo=0, hi=9,
                               doc="WMO sea-state code 0-9 (ship): waves from WMO code "
                                   "table 3700 and the NATO modal periods"),
    "mission.sea.roll_amplitude": quantity("deg", **NONNEGATIVE, hi=45 * _DEG,
                                           doc="roll amplitude of the hull (ship)"),
    "mission.sea.roll_period": quantity("s", lo=1.0, hi=600.0,
                                        doc="roll period (ship; the hull's natural roll)"),
    "mission.sea.pitch_amplitude": quantity("deg", **NONNEGATIVE, hi=20 * _DEG,
                                            doc="pitch amplitude of the hull (ship)"),
    "mission.sea.pitch_period": quantity("s", lo=1.0, hi=600.0, doc="pitch period (ship)"),
    "mission.sea.yaw_amplitude": quantity("deg", **NONNEGATIVE, hi=30 * _DEG,
                                          doc="yaw amplitude about the course (ship)"),
    "mission.sea.yaw_period": quantity("s", lo=1.0, hi=600.0, doc="yaw period (ship)"),
    "mission.sea.heave_amplitude": quantity("m", **NONNEGATIVE, hi=20.0,
                                            doc="heave amplitude (ship)"),
    "mission.sea.heave_period": quantity("s", lo=1.0, hi=600.0, doc="heave period (ship)"),
}

_TURNTABLE: dict[str, Field] = {
    "turntable.inertia": quantity("kg*m^2", "0.05 kg*m^2", **POSITIVE, hi=1e3, per_axis=2,
                                  doc="inertia about each axis (table plus sensor block)"),
    "turntable.max_torque": quantity("N*m", "0.4 N*m", **POSITIVE, hi=1e4, per_axis=2,
                                     doc="motor torque limit"),
    "turntable.max_rate": quantity("deg/s", "20 deg/s", **POSITIVE, hi=36000 * _DEG,
                                   per_axis=2, doc="rate limit"),
    "turntable.max_power": quantity("W", "unlimited", **POSITIVE, unlimited=True,
                                    per_axis=2, doc="motor mechanical power limit"),
    "turntable.angle_range": quantity("deg", "unlimited", **POSITIVE, unlimited=True,
                                      per_axis=2, doc="total swing allowed by the cable "
                                                      "('unlimited': slip rings)"),
    "turntable.viscous_friction": quantity("N*m*s/rad", "0 N*m*s/rad", **NONNEGATIVE,
                                           per_axis=2, doc="viscous friction coefficient"),
    "turntable.coulomb_friction": quantity("N*m", "0 N*m", **NONNEGATIVE, per_axis=2,
                                           doc="Coulomb (dry) friction torque"),
    "turntable.axes": Field("int", lo=1, hi=2,
                            doc="number of axes the turntable has: 1 (the inner, z) or 2 "
                                "(inner z and outer x); unset: those the design's law "
                                "turns"),
    "turntable.block_inertia": quantity("kg*m^2", **POSITIVE, hi=1e3, per_axis=3,
                                        doc="principal inertias x, y, z of the inner "
                                            "assembly (block and inner table); unset: "
                                            "isotropic"),
}

_ANALYSIS_REQUIREMENTS: dict[str, Field] = {
    "analysis.vertical_channel": Field("choice", default="baro-damped",
                                       choices=("baro-damped", "free", "none"),
                                       doc="vertical channel of the error model and simulation"),
    "analysis.objective": Field("choice", default="end-window",
                                choices=("end-window", "final", "mission-rms",
                                         "final-cep", "peak"),
                                doc="statistic of the horizontal error the optimiser "
                                    "minimises (from the design's alignment)"),
    "analysis.objective_window": Field("ratio", default=0.1, lo=0.01, hi=1.0,
                                       doc="fraction of the mission at its end over "
                                           "which 'end-window' averages"),
    "analysis.objective_phases": Field("int", default=4, lo=1, hi=64,
                                       doc="start offsets of the law over its period "
                                           "that the objective combines (1: off)"),
    "analysis.objective_phase_statistic": Field("choice", default="mean",
                                                choices=("mean", "worst"),
                                                doc="how the objective combines its "
                                                    "phases: root mean square or worst"),
    "analysis.covariance_step": quantity("s", "1 s", **POSITIVE, hi=600.0,
                                         doc="time step of the covariance analysis"),
    "analysis.output_step": quantity("s", "10 s", **POSITIVE, hi=3600.0,
                                     doc="output interval of simulations"),
    "analysis.monte_carlo_runs": Field("int", default=200, lo=0, hi=100000,
                                       doc="number of Monte Carlo runs"),
    "analysis.seed": Field("int", default=20261213, lo=0, hi=2 ** 63 - 1,
                           doc="seed of every random draw"),
    "analysis.error_scenario": Field("choice", default="random",
                                     choices=("random", "nominal"),
                                     doc="'random': sensor errors drawn from the imu "
                                         "1-sigma values; 'nominal': the constant errors "
                                         "as given, with their signs"),
    "analysis.allow_implausible": Field(
        "bool", doc="true: accept sensor and turntable values beyond the plausibility "
                    "bounds of every grade (see 'Plausibility bounds'); unset: refuse "
                    "them as a likely unit slip"),
    "analysis.workers": Field("int", lo=1, hi=4096,
                              doc="local worker processes for independent work (Monte "
                                  "Carlo runs, sweeps, Pareto points; default one per "
                                  "core); --workers"),
    "analysis.scheduler": Field("str", doc="dask.distributed scheduler address "
                                           "(tcp://host:8786) to send that work to; "
                                           "--scheduler"),
    "requirements.cep": quantity("nmi", **POSITIVE, doc="max CEP at mission end (covariance)"),
    "requirements.horizontal_error_growth": quantity("nmi/h", **POSITIVE,
                                                     doc="max growth of the horizontal sigma"),
    "requirements.max_horizontal_error": quantity("nmi", **POSITIVE,
                                                  doc="max horizontal error of the simulation"),
    "requirements.residual_fraction": Field("ratio", lo=0.0, hi=1.0,
                                            doc="max horizontal residual fraction of a bias"),
    "requirements.torque_margin": Field("ratio", lo=0.0, hi=1.0,
                                        doc="min torque margin, as a fraction of the limit"),
}


class _RegistryView(Mapping):
    """A read-only mapping rebuilt from the rotation laws' keys when they change.

    A law may be registered after this module is imported; the view below follows
    :data:`insdesign.design.law_keys.LAW_KEYS`.
    """

    def __init__(self, build):
        self._build, self._state, self._data = build, None, {}

    def _current(self) -> dict:
        state = tuple(LAW_KEYS.values())
        if state != self._state:
            self._data, self._state = self._build(), state
        return self._data

    def __getitem__(self, key):
        return self._current()[key]

    def __iter__(self):
        return iter(self._current())

    def __len__(self):
        return len(self._current())

    def __repr__(self):
        return repr(self._current())


#: The design schema: dotted key -> :class:`~insdesign.design.schema.Field`, in the order
#: ``insdesign check`` shows the keys. The ``imu`` keys come from
#: :data:`insdesign.design.imu_keys.IMU_FIELDS`, the ``rotation`` keys from the laws' keys
#: (:func:`insdesign.design.law_keys.design_fields`).
SCHEMA: Mapping[str, Field] = _RegistryView(
    lambda: {**_MISSION, **IMU_FIELDS, **design_fields(), **_TURNTABLE,
             **ALIGNMENT_FIELDS, **_ANALYSIS_REQUIREMENTS})

# ============================================================== the Design object

@dataclass
class Design:
    """A validated design, in SI units.

    Attribute access follows the sections: ``design.rotation.amplitude`` [rad],
    ``design.imu.gyro.bias`` (array of 3, rad/s), ``design.turntable.inertia`` (array of
    2, inner and outer axis, kg*m^2). Keys that are not set are ``None``.

    Attributes
    ----------
    values : dict
        Dotted key -> SI value.
    source : str
        The file it came from, or ``"<built-in default>"``.
    overrides : list of str
        The ``--set`` overrides applied, in order.
    explicit : set of str
        Keys set by the file, the grade or an override (not by a schema default).
    """

    values: dict[str, Any]
    source: str = "<built-in default>"
    overrides: list[str] = field(default_factory=list)
    explicit: set[str] = field(default_factory=set)

    def __post_init__(self):
        tree: dict = {}
        for key, v in self.values.items():
            node = tree
            *parts, last = key.split(".")
            for p in parts:
                node = node.setdefault(p, {})
            node[last] = v

        def ns(d):
            return SimpleNamespace(**{k: ns(v) if isinstance(v, dict) else v
                                      for k, v in d.items()})
        self._tree = ns(tree)

    def __getattr__(self, name):
        if name.startswith("_") or name not in SECTIONS:
            raise AttributeError(name)
        return getattr(self._tree, name)

    def __getitem__(self, key: str) -> Any:
        return self.values[key]

    @property
    def name(self) -> str:
        return self.values["mission.name"]

    def __repr__(self) -> str:
        extra = f", overrides {self.overrides}" if self.overrides else ""
        from insdesign.core.format import fmt
        dur = self.mission.duration
        return (f"<Design {self.name!r} from {self.source}{extra}: {self.mission.profile} "
                f"{fmt(dur, 'h' if dur >= 7200 else 'min')}, {self.imu.grade} IMU, "
                f"{self.rotation.law} law; sha256 {self.digest()[:16]}>")

    def _repr_html_(self) -> str:
        """The normalised design as an HTML table (key, value with its unit) for Jupyter."""
        import html as _html
        rows = []
        for section, body in self.normalized().items():
            flat = flatten(body, f"{section}.")
            if not flat:
                continue
            rows.append(f"<tr><th colspan='2' style='text-align:left'>[{section}]</th></tr>")
            rows += [f"<tr><td>{_html.escape(k)}</td><td>{_html.escape(str(v))}</td></tr>"
                     for k, v in flat.items()]
        return (f"<table><caption style='text-align:left'>{_html.escape(repr(self))}"
                f"</caption>{''.join(rows)}</table>")

    # ---------------------------------------------------------- presentation
    def display(self, key: str, digits: int = 6) -> Any:
        """The value of ``key`` as a person writes it (a string with units, ``digits``
        significant digits)."""
        f = SCHEMA[key]
        v = self.values[key]
        if v is None:
            return None
        if f.kind == "quantity":
            def one(x):
                return "unlimited" if x == math.inf else format_quantity(float(x), f.unit,
                                                                         digits)
            if f.per_axis:
                arr = np.asarray(v)
                return one(arr[0]) if np.all(arr == arr[0]) else [one(x) for x in arr]
            return one(v)
        if f.kind == "quantity_list":
            return [format_quantity(float(x), f.unit, digits) for x in v]
        if f.kind == "table_list":
            return [{k: (format_quantity(x, f.item_schema[k].unit, digits)
                         if f.item_schema[k].kind == "quantity" else x)
                     for k, x in row.items()} for row in v]
        return v

    def normalized(self, digits: int = 6) -> dict[str, dict[str, Any]]:
        """Nested dict of every set key, with values as strings with units (``digits``
        significant digits)."""
        out: dict[str, dict] = {s: {} for s in SECTIONS}
        for key in SCHEMA:
            if not reads(key, self.values):
                continue                  # a key the law, alignment mode or profile ignores
            shown = self.display(key, digits)
            if shown is None:
                continue
            node = out
            *parts, last = key.split(".")
            for p in parts:
                node = node.setdefault(p, {})
            node[last] = shown
        return out

    def si(self) -> dict[str, Any]:
        """Dotted key -> JSON-ready SI value (arrays as lists, inf as 'unlimited'), for
        the keys the design's law, alignment mode and profile read."""
        def conv(v):
            if isinstance(v, np.ndarray):
                return [conv(x) for x in v.tolist()]
            if isinstance(v, float) and v == math.inf:
                return "unlimited"
            if isinstance(v, list):
                return [conv(x) for x in v]
            if isinstance(v, dict):
                return {k: conv(x) for k, x in v.items()}
            return v
        return {k: conv(v) for k, v in self.values.items()
                if v is not None and reads(k, self.values)}

    def to_toml(self, digits: int = 6) -> str:
        """The normalised design as TOML text (it loads back to the same design, to
        ``digits`` significant digits of every quantity)."""
        lines = []
        val = toml_value

        def emit(prefix, d):
            for k, v in d.items():
                if isinstance(v, dict):
                    emit(f"{prefix}{k}.", v)
                elif isinstance(v, list) and v and isinstance(v[0], dict):
                    lines.append(f"{prefix}{k} = [")
                    lines.extend(f"  {val(row)}," for row in v)
                    lines.append("]")
                else:
                    lines.append(f"{prefix}{k} = {val(v)}")

        for section, body in self.normalized(digits).items():
            lines.append(f"[{section}]")
            emit("", body)
            lines.append("")
        return "\n".join(lines)

    def digest(self) -> str:
        """SHA-256 of the normalised design (hex), for report title pages.

        The keys that say where the work runs (:data:`EXECUTION_KEYS`) are left out: they
        do not change a result."""
        norm = self.normalized()
        for key in EXECUTION_KEYS:
            section, name = key.split(".")
            norm.get(section, {}).pop(name, None)
        text = json.dumps(norm, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    def with_execution(self, workers: int | None = None, scheduler: str | None = None
                       ) -> "Design":
        """A copy whose independent work runs on ``workers`` local processes, or on the
        dask cluster at ``scheduler`` (the CLI's ``--workers`` and ``--scheduler``).

        Only the :data:`EXECUTION_KEYS` change, so the digest does not; the values are
        validated as the design keys are (the error names the option).
        """
        values = dict(self.values)
        explicit = set(self.explicit)
        for key, flag, v in (("analysis.workers", "--workers", workers),
                             ("analysis.scheduler", "--scheduler", scheduler)):
            if v is None:
                continue
            try:
                values[key] = parse_field(key, v, SCHEMA[key])
            except DesignError as exc:
                raise DesignError(str(exc).split(": ", 1)[-1], flag) from None
            explicit.add(key)
        return Design(values, self.source, list(self.overrides), explicit)

    def with_overrides(self, overrides: "str | Mapping[str, Any] | Sequence[str]"
                       ) -> "Design":
        """A new design with overrides (as :func:`load_design` takes them) applied on top
        of this one."""
        overrides = override_list(overrides)
        raw = _unflatten({k: self.display(k) for k in self.explicit})
        apply_overrides(raw, overrides)
        return _build(raw, self.source, list(self.overrides) + overrides,
                      _positions(overrides))


# ============================================================== building a design

def toml_value(v: Any) -> str:
    """A value as TOML text (a string, bool, number, list or inline table)."""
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


def _positions(overrides: Sequence[str]) -> dict[str, int]:
    """Schema key -> the position of the last of ``overrides`` that sets it."""
    return {override_key(o): i for i, o in enumerate(overrides)}


def override_key(item: str) -> str:
    """The schema key an override sets (``mission.segments`` for
    ``mission.segments[1].duration=5 s``)."""
    key = item.split("=", 1)[0].strip()
    m = _INDEXED.match(key)
    return m.group("base") if m else key

def _unflatten(flat: dict[str, Any]) -> dict:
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


def _says_none(key: str, value: Any) -> bool:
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


def _scope(flat: dict, late: Mapping[str, int]) -> None:
    """Refuse a key that the design's law, alignment mode or profile does not read, in
    place; a key whose law, mode or profile a later override replaced is dropped
    (:mod:`insdesign.design.scope`). ``late``: key -> the position of the last override
    that sets it (a key of the file: absent)."""
    selected = {}
    for sel in ("rotation.law", "alignment.mode", "mission.profile"):
        selected[sel] = parse_field(sel, flat.get(sel, SCHEMA[sel].default), SCHEMA[sel])
    for key in list(flat):
        if reads(key, selected):
            continue
        sel = selector_of(key)
        if key.startswith("mission.sea."):
            continue                      # _cross_check names the sea state's profile
        if late.get(sel, -1) > late.get(key, -1):
            del flat[key]                 # a later override replaced the law/mode/profile
            continue
        if _says_none(key, flat[key]):
            del flat[key]                 # "no segments", "at rest": what is read anyway
            continue
        choice = selected[sel]
        what = [k for k in what_it_reads(sel, choice)]
        who = readers(key)
        word = {"rotation.law": "law", "alignment.mode": "mode",
                "mission.profile": "profile"}[sel]
        subject = (f"the {choice} law" if sel == "rotation.law" else
                   f"{sel} = {json.dumps(choice)}")
        does = (f"reads {', '.join(what)}" if what else
                f"reads no other {sel.split('.')[0]} key")
        fix = (f"or set {sel} to a {word} that reads it "
               f"({', '.join(json.dumps(w) for w in who)})" if who else "")
        raise DesignError(f"{subject} does not read {key} ({does}): it would be ignored; "
                          f"remove it{', ' + fix if fix else ''}", key)


def _build(raw: dict, source: str, overrides: list[str],
           late: Mapping[str, int] | None = None) -> Design:
    if not isinstance(raw, dict):
        raise DesignError("the design must be a TOML table")
    for section in raw:
        if section not in SECTIONS:
            raise DesignError(f"unknown section [{section}].{hint(section, SECTIONS)} "
                              f"The sections are {', '.join(SECTIONS)}", section)
        if not isinstance(raw[section], dict):
            raise DesignError(f"'{section}' must be a section (a TOML table), not a "
                              f"{type(raw[section]).__name__}", section)
    flat = flatten(raw, leaves=SCHEMA)
    for key, v in flat.items():
        if key not in SCHEMA:
            raise DesignError(f"unknown key.{hint(key, SCHEMA)}", key)
    _scope(flat, late or {})

    # the IMU grade fills in the imu keys the file does not give
    grade = flat.get("imu.grade", SCHEMA["imu.grade"].default)
    grade_name = parse_field("imu.grade", grade, SCHEMA["imu.grade"])
    merged = grade_values(grade_name)
    merged.update(flat)

    values: dict[str, Any] = {}
    for key, f in SCHEMA.items():
        text = merged.get(key, f.default)
        values[key] = None if text is None else parse_field(key, text, f)
    if not values[ALLOW_KEY]:
        check_plausible(values, merged, grade_name)
    explicit = set(merged)
    if resolve_alignment_auto(values):   # "auto" shown resolved; re-resolved when derived
        explicit.discard("alignment.rotation")
    design = Design(values, source, overrides, explicit=explicit)
    _cross_check(design)
    return design


def _cross_check(d: Design) -> None:
    """Checks that involve more than one key and no model (those that need one are
    :func:`insdesign.models.check.check_design`)."""
    check_law_keys(d)
    check_signs(d.values, d.analysis.error_scenario)
    check_datasheet(d.values, d.explicit)
    check_alignment(d)
    total = sum(s["duration"] for s in d.mission.segments)
    sea = sorted(k for k in d.explicit if k.startswith("mission.sea."))
    if sea and d.mission.profile != "ship":
        raise DesignError(f"sea-state motion ({', '.join(sea)}) is for mission.profile = "
                          f"\"ship\", and the profile is {d.mission.profile!r}; set the "
                          f"profile, or remove {'them' if len(sea) > 1 else 'it'}", sea[0])
    if d.mission.profile == "ship":
        for i, s in enumerate(d.mission.segments):
            if s["kind"] == "climb":
                raise DesignError("a ship does not climb: use straight, turn (course "
                                  "change) or speed segments", f"mission.segments[{i}]")
    if d.mission.profile in ("flight", "ship") and total > d.mission.duration * (1 + 1e-9):
        raise DesignError(f"the segments last {total / 3600:.4g} h, longer than "
                          f"mission.duration = {d.mission.duration / 3600:.4g} h",
                          "mission.segments")
    changes = {"turn": "heading_change", "climb": "altitude_change",
               "speed": "speed_change"}
    for i, s in enumerate(d.mission.segments):
        need = changes.get(s["kind"])
        if need and need not in s:
            raise DesignError(f"a '{s['kind']}' segment needs {need}",
                              f"mission.segments[{i}]")
        other = [k for k in changes.values() if k in s and k != need]
        if other:
            takes = f"only {need}" if need else "no change (only its duration)"
            raise DesignError(f"a '{s['kind']}' segment takes {takes}; {other[0]} would be "
                              f"ignored: remove it, or make the segment a "
                              f"'{next(k for k, v in changes.items() if v == other[0])}'",
                              f"mission.segments[{i}].{other[0]}")
        if need and s[need] == 0:
            unit = SEGMENT_SCHEMA[need].unit
            raise DesignError(f"a '{s['kind']}' of 0 {unit} changes nothing: give a non-zero "
                              f"{need}, or make it kind = \"straight\"",
                              f"mission.segments[{i}].{need}")
    if abs(d.mission.latitude) > 89.0 * _DEG:
        raise DesignError("the north-pointing ENU navigation frame cannot be used "
                          "within 1 deg of a pole (the transport rate is singular there); "
                          "choose |latitude| <= 89 deg", "mission.latitude")


def builtin_designs() -> dict[str, Any]:
    """The built-in example designs, by name (``"default"``, ``"ship"``, ...): the TOML
    files of ``insdesign/data/`` except the grade table. A name given to
    :func:`load_design` (or the CLI) that is not a file loads the example."""
    data = resources.files("insdesign").joinpath("data")
    return {f.name[:-5]: f for f in sorted(data.iterdir(), key=lambda f: f.name)
            if f.name.endswith(".toml") and f.name != "grades.toml"}


def load_design(path: str | Path | None = None,
                overrides: Sequence[str] = ()) -> Design:
    """Load, validate and normalise a design.

    Parameters
    ----------
    path : str or Path, optional
        A TOML design file, or the name of a built-in example (:func:`builtin_designs`,
        e.g. ``"ship"`` or ``"heavy-block"``) that is not a file. None gives the built-in
        default design (the paper's case).
    overrides : str, mapping or sequence of str
        Applied after the file, as ``--set`` does: one ``"KEY=VALUE"`` string, a mapping
        ``{"rotation.amplitude": "140 deg"}`` or a list of ``KEY=VALUE`` strings; a row of
        a list of tables by its index, ``"mission.segments[1].duration=5 s"``.
    Returns
    -------
    Design

    Raises
    ------
    DesignError
        For anything wrong with the file or an override; the message names the key.

    Examples
    --------
    >>> from insdesign import load_design
    >>> d = load_design(None, ["rotation.period=60 s"])   # the default, a shorter period
    >>> d.rotation.law, d.rotation.period                 # SI inside: s
    ('sinusoidal', 60.0)
    >>> d.display("rotation.amplitude")                   # units at the edge
    '137.79 deg'
    """
    if path is None:
        text = resources.files("insdesign").joinpath("data/default.toml").read_text()
        source = "<built-in default>"
    elif not Path(path).exists() and str(path) in builtin_designs():
        text = builtin_designs()[str(path)].read_text(encoding="utf-8")
        source = f"<built-in {path}>"
    else:
        p = Path(path)
        source = str(p)
        if p.is_dir():
            raise DesignError(f"{source!r} is a folder, not a design file")
        if not p.is_file():
            raise DesignError(f"design file {source!r} does not exist (the built-in "
                              f"examples are {', '.join(builtin_designs())})")
        try:
            text = p.read_text(encoding="utf-8-sig")   # a byte-order mark is allowed
        except UnicodeDecodeError:
            raise DesignError(f"design file {source!r} is not UTF-8 text") from None
        if not text.strip():
            raise DesignError(f"design file {source!r} is empty; start from "
                              f"'insdesign check > design.toml'")
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DesignError(f"design file {source!r} is not valid TOML: {exc}") from None
    raw = copy.deepcopy(raw)
    overrides = override_list(overrides)
    apply_overrides(raw, overrides)
    return _build(raw, source, overrides, _positions(overrides))


def default_design(overrides: Sequence[str] = ()) -> Design:
    """The built-in default design (see :func:`load_design`)."""
    return load_design(None, overrides)

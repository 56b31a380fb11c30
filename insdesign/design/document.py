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
:func:`insdesign.models.turntable_load.check_feasible`'s question.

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
from insdesign.core.units import DEG
from insdesign.design.alignment_keys import check_design as check_alignment
from insdesign.design.alignment_keys import resolve_auto as resolve_alignment_auto
from insdesign.design.fields import EXECUTION_KEYS, SCHEMA, SECTIONS, SEGMENT_SCHEMA
from insdesign.design.imu_keys import check_datasheet, check_signs, grade_values
from insdesign.design.law_keys import check_law_keys
from insdesign.design.overrides import (
    apply_overrides,
    override_list,
    override_positions,
    says_nothing_new,
    toml_value,
    unflatten,
)
from insdesign.design.plausibility import ALLOW_KEY, check_plausible
from insdesign.design.schema import (
    flatten,
    hint,
    parse_field,
)
from insdesign.design.scope import readers, reads, selector_of, what_it_reads

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib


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
        significant digits).

        Parameters
        ----------
        key : str
            A dotted key of :data:`~insdesign.design.fields.SCHEMA`
            (``"rotation.amplitude"``).
        digits : int
            Significant digits of each quantity; default 6.

        Returns
        -------
        str, list, or the stored value
            None when the key is not set. A quantity as a string in its display unit
            (``"137.79 deg"``; ``"unlimited"`` for ``inf``), a per-axis quantity as one
            string when its axes agree and a list of strings otherwise; a list of
            quantities as a list of strings; a list of tables as a list of dicts whose
            quantities are strings; any other value as stored.

        Raises
        ------
        KeyError
            If ``key`` is not a schema key.
        """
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
        significant digits).

        Only the keys the design's law, alignment mode and profile read are included.

        Parameters
        ----------
        digits : int
            Significant digits of each quantity (:meth:`display`); default 6.

        Returns
        -------
        dict of str to dict
            Section -> its keys (nested by the dots of the rest of the key) -> value as
            :meth:`display` gives it; every section of
            :data:`~insdesign.design.fields.SECTIONS` is present, possibly empty.
        """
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
        ``digits`` significant digits of every quantity).

        Parameters
        ----------
        digits : int
            Significant digits of each quantity (:meth:`normalized`); default 6.

        Returns
        -------
        str
            One ``[section]`` table per section, its keys dotted within it.
        """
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

        Parameters
        ----------
        workers : int, optional
            ``analysis.workers``: local worker processes (1 to 4096); None keeps the
            design's.
        scheduler : str, optional
            ``analysis.scheduler``: a dask.distributed scheduler address
            (``"tcp://host:8786"``); None keeps the design's.

        Returns
        -------
        Design
            A new design; this one is unchanged.

        Raises
        ------
        DesignError
            If a value is invalid, naming ``--workers`` or ``--scheduler``.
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
        of this one.

        The design's explicit keys (:attr:`explicit`) are written back as
        :meth:`display` gives them (quantities to 6 significant digits, so a value set
        more finely is rounded), the overrides applied, and the whole validated again.

        Parameters
        ----------
        overrides : str, mapping or sequence of str
            One ``"KEY=VALUE"`` string, a mapping ``{"rotation.amplitude": "140 deg"}`` or
            a list of ``KEY=VALUE`` strings (:func:`~insdesign.design.overrides.
            override_list`), applied in order after this design's own.

        Returns
        -------
        Design
            The new design; its :attr:`overrides` are this one's followed by these.

        Raises
        ------
        DesignError
            For an unknown key or an invalid value; the message names the key.
        """
        overrides = override_list(overrides)
        raw = unflatten({k: self.display(k) for k in self.explicit})
        apply_overrides(raw, overrides)
        return _build(raw, self.source, list(self.overrides) + overrides,
                      override_positions(overrides))


# ============================================================== building a design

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
        if says_nothing_new(key, flat[key]):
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
    if abs(d.mission.latitude) > 89.0 * DEG:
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
        a list of tables by its index, ``"mission.segments[1].duration=5 s"``. Default
        none.

    Returns
    -------
    Design
        The validated design, in SI units.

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
    return _build(raw, source, overrides, override_positions(overrides))


def default_design(overrides: Sequence[str] = ()) -> Design:
    """The built-in default design (see :func:`load_design`).

    Parameters
    ----------
    overrides : str, mapping or sequence of str
        Applied to it as :func:`load_design` applies them; default none.

    Returns
    -------
    Design
        ``load_design(None, overrides)``.
    """
    return load_design(None, overrides)

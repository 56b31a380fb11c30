"""The design keys of each rotation law, and their checks that need no model.

A law reads its ``rotation.*`` keys from a design: :data:`LAW_KEYS` maps each law's design
name (``rotation.law = "sinusoidal"``) to its :class:`LawKeys` (the
:class:`~insdesign.design.schema.Field` of each key, the keys a design must set, and the
checks that involve more than one key) and its :class:`Variant` list (the parametrisations
the optimiser tunes, each a law family of ``insdesign optimize --family``). The built-in
laws' keys are declared here, so that a design can be read and checked, and the families
listed, without the laws themselves; the law classes
(:mod:`insdesign.models.rotation`) take their ``fields`` from this table, and
:func:`insdesign.models.rotation.register_law` adds the keys of a law a user registers.
Keys that several laws read are declared once (:data:`AXIS`, :data:`PERIOD`, ...), so that
every law that reads a key declares the same field.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from insdesign.core.errors import ArgumentError, DesignError
from insdesign.core.units import DEG
from insdesign.design.schema import NONNEGATIVE, POSITIVE, Field, quantity
from insdesign.design.schemes import SCHEMES

__all__ = ["LawKeys", "Variant", "LAW_KEYS", "DEFAULT_LAW", "AXES", "AXIS", "PERIOD", "RATE",
           "SWEEP", "HEADING_ISOLATION", "PROFILES", "POSITION_FIELDS", "register_keys",
           "design_fields", "check_law_keys"]

#: The turntable axes: ``z`` the inner (vertical) one, ``x`` the outer one.
AXES = ("z", "x")

#: The law of the default design (``rotation.law``'s default).
DEFAULT_LAW = "sinusoidal"

# ------------------------------------------------------------------ shared design keys

#: ``rotation.axis``: the turntable axis of a single-axis law.
AXIS = Field("choice", default="z", choices=AXES,
             doc="turntable axis of a single-axis law (z: vertical, inner)")
#: ``rotation.period``: the period of a law given by its period.
PERIOD = quantity("s", "120 s", **POSITIVE, hi=86400.0, doc="period T of the law")
#: ``rotation.heading_isolation``: the inner axis commanded relative to the navigation
#: frame (:mod:`insdesign.models.rotation.isolation`) instead of the body.
HEADING_ISOLATION = Field("choice", default="off", choices=("off", "on"),
                          doc="inner axis commanded relative to the navigation frame (on: "
                              "the table takes out the vehicle's yaw) or the body (off)")
#: ``rotation.rate``: the commanded rate of the continuous and reversing laws.
RATE = quantity("deg/s", **POSITIVE, hi=3600 * DEG,
                doc="commanded rate of continuous and reversing laws")
#: ``rotation.sweep``: the angle between reversals, shared by the reversing laws.
SWEEP = quantity("deg", "360 deg", **POSITIVE, hi=3600 * DEG,
                 doc="angle swept between reversals")
#: ``rotation.outer_amplitude`` and ``rotation.outer_period``: the outer axis of a
#: dual-axis sinusoid.
OUTER_AMPLITUDE = quantity("deg", "0 deg", lo=0.0, hi=3600 * DEG,
                           doc="amplitude of the outer-axis (x) sinusoid of a dual-axis "
                               "sinusoidal law (0: single-axis)")
OUTER_PERIOD = quantity("s", lo=0.0, lo_open=True, hi=86400.0,
                        doc="period of the outer-axis sinusoid of a dual-axis law")

#: The turn profiles of the indexing law.
PROFILES = ("cycloidal", "constant-rate")

#: The keys of each row of ``rotation.positions``.
POSITION_FIELDS: dict[str, Field] = {
    "axis": Field("choice", choices=AXES, doc="turntable axis of this step"),
    "angle": quantity("deg", doc="angle to turn through in this step"),
    "rotate_time": quantity("s", **POSITIVE, doc="time to turn"),
    "dwell": quantity("s", **NONNEGATIVE, doc="dwell after the turn"),
}


@dataclass(frozen=True)
class Variant:
    """One parametrisation of a law that the optimiser tunes: a law family.

    Attributes
    ----------
    name : str
        The family's name (``insdesign optimize --family NAME``); the law's own name for
        its first variant.
    keys : tuple of str
        The law's design keys (without ``rotation.``) whose values the family tunes, in
        the order of the family's decision variables.
    axes : tuple of str
        The turntable axes its laws drive; empty for the design's ``rotation.axis``.
    """

    name: str
    keys: tuple[str, ...]
    axes: tuple[str, ...] = ()


@dataclass(frozen=True)
class LawKeys:
    """The design keys of one rotation law.

    Attributes
    ----------
    name : str
        The law's design name (``rotation.law``).
    fields : dict of str to Field
        The keys it reads, without the ``rotation.`` prefix, in the order
        ``insdesign check`` shows them.
    required : tuple of str
        The keys of :attr:`fields` a design must set (named when missing).
    check : callable or None
        ``check(design)``: the checks that involve more than one key, raising
        :class:`~insdesign.core.errors.DesignError` naming the key.
    variants : tuple of Variant
        The law's parametrisations that the optimiser tunes (none: it tunes no
        parameter of the law).
    """

    name: str
    fields: dict[str, Field]
    required: tuple[str, ...] = ()
    check: Callable[[Any], None] | None = field(default=None, compare=False)
    variants: tuple[Variant, ...] = ()


def _check_sinusoidal(design) -> None:
    r = design.rotation
    if (r.outer_amplitude or 0.0) > 0 and r.outer_period is None:
        raise DesignError("a dual-axis sinusoid needs rotation.outer_period (in 's')",
                          "rotation.outer_period")


def _check_lagged(design) -> None:
    r = design.rotation
    if r.reversal == "timer" and r.reversal_interval is None:
        raise DesignError("reversal = 'timer' needs rotation.reversal_interval",
                          "rotation.reversal_interval")


def _check_tabulated(design) -> None:
    r = design.rotation
    if len(r.sample_times) != len(r.sample_angles):
        raise DesignError(f"{len(r.sample_times)} sample times but "
                          f"{len(r.sample_angles)} sample angles", "rotation.sample_angles")


#: Design name -> :class:`LawKeys`, in the order of the ``rotation.law`` choices.
LAW_KEYS: dict[str, LawKeys] = {k.name: k for k in (
    LawKeys("none", {"axis": AXIS}),
    LawKeys("continuous", {"axis": AXIS, "rate": RATE}, ("rate",),
            variants=(Variant("continuous", ("rate",)),)),
    LawKeys("reversing", {"axis": AXIS, "rate": RATE, "sweep": SWEEP}, ("rate", "sweep")),
    LawKeys("lagged-reversing", {
        "axis": AXIS, "rate": RATE, "sweep": SWEEP,
        "tau": quantity("s", "10 s", **POSITIVE, hi=3600.0,
                        doc="first-order rate-lag time constant of the lagged law"),
        "reversal": Field("choice", default="angle", choices=("angle", "timer"),
                          doc="reversal trigger of the lagged law"),
        "reversal_interval": quantity("s", **POSITIVE, hi=86400.0,
                                      doc="time between reversals with reversal = 'timer'"),
    }, ("rate", "sweep", "tau", "reversal"), _check_lagged),
    LawKeys("trapezoidal-reversing", {
        "axis": AXIS, "rate": RATE, "sweep": SWEEP,
        "acceleration": quantity("deg/s^2", **POSITIVE,
                                 doc="angular-acceleration limit of the trapezoidal law")},
        ("rate", "sweep", "acceleration"),
        variants=(Variant("trapezoidal-reversing", ("rate", "sweep", "acceleration")),)),
    LawKeys("sinusoidal", {
        "axis": AXIS,
        "amplitude": quantity("deg", "137.79 deg", lo=0.0, hi=3600 * DEG,
                              doc="amplitude phi_m of the sinusoidal law (12)"),
        "period": PERIOD, "outer_amplitude": OUTER_AMPLITUDE, "outer_period": OUTER_PERIOD},
        ("amplitude", "period"), _check_sinusoidal, variants=(
            Variant("sinusoidal", ("amplitude", "period")),
            Variant("sinusoidal-dual", ("amplitude", "period", "outer_amplitude",
                                        "outer_period"), ("z", "x")))),
    LawKeys("indexing", {
        "scheme": Field("choice", default="4-position", choices=tuple(SCHEMES),
                        doc="built-in indexing scheme (when no positions are given)"),
        "positions": Field("table_list", default=[], item_schema=POSITION_FIELDS,
                           required=("axis", "angle"),
                           doc="indexing table: rows of axis, angle, rotate_time, dwell"),
        "dwell": quantity("s", "60 s", **NONNEGATIVE, hi=86400.0,
                          doc="indexing dwell per position"),
        "rotate_time": quantity("s", "20 s", **POSITIVE, hi=3600.0,
                                doc="indexing time per turn")},
        ("dwell", "rotate_time"), variants=(
            Variant("indexing", ("rotate_time", "dwell"), ("z",)),
            Variant("indexing-dual", ("rotate_time", "dwell"), ("z", "x")))),
    LawKeys("tabulated", {
        "axis": AXIS,
        "sample_times": Field("quantity_list", "s",
                              doc="tabulated law: sample times over one period"),
        "sample_angles": Field("quantity_list", "deg",
                               doc="tabulated law: angles at the sample times"),
        "period": PERIOD}, ("sample_times", "sample_angles"), _check_tabulated),
)}


def register_keys(keys: LawKeys) -> None:
    """Add (or confirm) the keys of a law.

    Called by :func:`insdesign.models.rotation.register_law` for every law it registers:
    a built-in law must declare exactly its keys (and variants) of :data:`LAW_KEYS`; a
    new law's keys are added.

    Parameters
    ----------
    keys : LawKeys
        The law's keys.

    Raises
    ------
    ArgumentError
        If a field is not a :class:`~insdesign.design.schema.Field`, a required key has
        no field, a key is declared unlike another law declares it, a variant tunes a key
        the law does not read or takes another law's variant's name, or the law's name
        is taken by other keys.
    """
    name = keys.name
    for key, f in keys.fields.items():
        if not isinstance(f, Field):
            raise ArgumentError(f"law {name!r}: fields[{key!r}] must be an "
                                f"insdesign.design.schema.Field, got {f!r}")
        if key == "law" or not key or "." in key:
            raise ArgumentError(f"law {name!r}: fields key {key!r} is not a key name "
                                f"(write 'amplitude' for rotation.amplitude; 'law' is "
                                f"reserved)")
        for other in LAW_KEYS.values():
            g = other.fields.get(key)
            if other.name != name and g is not None and g != f:
                raise ArgumentError(f"law {name!r} declares rotation.{key} unlike the "
                                    f"{other.name} law does; share one Field")
    missing = [k for k in keys.required if k not in keys.fields]
    if missing:
        raise ArgumentError(f"law {name!r}: required names keys without a field: "
                            f"{', '.join(missing)}")
    for v in keys.variants:
        if not isinstance(v, Variant) or any(k not in keys.fields for k in v.keys):
            raise ArgumentError(f"law {name!r}: variant {v!r} must be an "
                                f"insdesign.design.law_keys.Variant tuning keys of the "
                                f"law's fields")
        for other in LAW_KEYS.values():
            if other.name != name and v.name in {w.name for w in other.variants}:
                raise ArgumentError(f"law {name!r}: the variant name {v.name!r} is the "
                                    f"{other.name} law's; choose another name")
    have = LAW_KEYS.get(name)
    if have is not None and (have.fields != keys.fields or have.required != keys.required
                             or have.variants != keys.variants):
        raise ArgumentError(f"the rotation law name {name!r} has other keys already; "
                            f"choose another name")
    LAW_KEYS[name] = keys


def design_fields() -> dict[str, Field]:
    """The schema of a design's ``[rotation]`` section.

    ``rotation.law`` (its choices: the laws of :data:`LAW_KEYS`), then every key a law
    declares: the default law's keys first, then the others in order, each once.

    Returns
    -------
    dict of str to Field
        Dotted key (``"rotation.amplitude"``) -> field.
    """
    out = {"rotation.law": Field("choice", default=DEFAULT_LAW, choices=tuple(LAW_KEYS),
                                 doc="rotation law of the sensor block"),
           "rotation.heading_isolation": HEADING_ISOLATION}
    first = [LAW_KEYS[DEFAULT_LAW]] if DEFAULT_LAW in LAW_KEYS else []
    for k in first + [k for n, k in LAW_KEYS.items() if n != DEFAULT_LAW]:
        for key, f in k.fields.items():
            out.setdefault(f"rotation.{key}", f)
    return out


def check_law_keys(design) -> None:
    """The checks of a design's ``[rotation]`` keys that need no model: the law's
    required keys are set, and its checks of more than one key pass.

    Parameters
    ----------
    design : Design
        The design (its ``rotation`` section, SI).

    Raises
    ------
    DesignError
        Naming the missing or inconsistent key.
    """
    law = design.rotation.law
    keys = LAW_KEYS[law]
    for k in keys.required:
        if design.values[f"rotation.{k}"] is None:
            unit = keys.fields[k].unit
            raise DesignError(f"rotation law {law!r} needs rotation.{k} (in {unit!r})",
                              f"rotation.{k}")
    if keys.check is not None:
        keys.check(design)



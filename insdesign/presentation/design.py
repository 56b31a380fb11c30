"""A design for people: the text and ``--json`` object of ``insdesign check``."""

from __future__ import annotations

from typing import Any, Mapping

from insdesign.core.display import si_unit
from insdesign.presentation.allan import sensor_noise_json, sensor_noise_lines


def si_units(schema: Mapping[str, Any], keys) -> dict:
    """The SI unit of each design key's value in :meth:`Design.si` (a map of item keys
    for a table such as ``mission.segments``; "1" for ratios and counts, no entry for
    words and choices)."""
    out: dict = {}
    for key in keys:
        f = schema[key]
        if f.kind in ("quantity", "quantity_list"):
            out[key] = si_unit(f.unit)
        elif f.kind in ("ratio", "int"):
            out[key] = "1"
        elif f.kind == "table_list" and f.item_schema:
            out[key] = {k: si_unit(g.unit) for k, g in f.item_schema.items()
                        if g.kind == "quantity"}
    return out


def check_json(design: Any, schema: Mapping[str, Any], noise: dict | None = None) -> dict:
    """The body of ``insdesign check --json``: the normalised design as a person writes it
    (``normalized``, strings with units) and its SI values (``si``, dotted keys), with the
    SI unit of each in ``units["si"]`` (from the design ``schema``); with ``noise`` (the
    :func:`insdesign.models.imu.allan.imu_allan` models) also ``sensor_noise`` (SI, per axis) and
    ``units["sensor_noise"]``."""
    si = design.si()
    units = si_units(schema, si)
    # the person-facing values carry their unit in their text; the bare numbers among
    # them are the counts and ratios (dimensionless), nested as ``normalized`` nests them
    plain: dict = {}
    for key in si:
        if schema[key].kind in ("ratio", "int"):
            *parents, name = key.split(".")
            node = plain
            for p in parents:
                node = node.setdefault(p, {})
            node[name] = "1"
    out = {"normalized": design.normalized(), "si": si,
           "units": {"si": units, "normalized": plain}}
    if noise is not None:
        out["sensor_noise"], out["units"]["sensor_noise"] = sensor_noise_json(noise)
    return out


def check_text(design: Any, noise: dict | None = None) -> str:
    """The text of ``insdesign check``: a header (with ``noise``, the sensor noise in
    datasheet units as comment lines), then the normalised design as TOML (it loads back
    as is)."""
    noise = "" if noise is None else "".join(f"# sensor noise, {line}\n"
                                             for line in sensor_noise_lines(noise))
    return (f"# design {design.name!r} from {design.source}, valid\n"
            f"# normalised design (sha256 {design.digest()[:16]}); it loads back as is\n"
            + noise + design.to_toml())

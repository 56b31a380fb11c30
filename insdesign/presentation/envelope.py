"""The one JSON shape of every command: an envelope around each command's body.

Every ``insdesign COMMAND --json`` prints one object::

    {
      "schema_version": 1,
      "command": "covariance",
      "insdesign_version": "0.1.0",
      "design": {"name": "paper-default", "source": "<built-in default>",
                 "digest": "<sha256 of the normalised design>", "overrides": []},
      "units": {"final_horizontal_sigma": "m", ...},
      "warnings": [{"code": "infeasible_law", "message": "..."}],
      ... the command's own keys (its body), SI values ...
    }

* ``design`` identifies the design the same way for every command: its ``name``
  (``mission.name``), its ``source`` (a path, or ``"<built-in default>"``), its ``digest``
  (SHA-256 of the normalised design, as ``insdesign check`` prints it and the report's
  title page shows it) and the ``--set`` ``overrides`` applied.
* ``units`` maps a key of the body to the SI unit of its values (a unit expression that
  :func:`insdesign.core.units.parse_unit` reads, with an optional note in parentheses such as
  ``"m (ENU)"``), or to a map of the same kind for a nested object (a table's rows
  share one map; the report's requirement rows take the unit of their ``key``). Every
  number has a unit: ``"1"`` for the dimensionless ones (counts, probabilities, ratios,
  status codes, seeds); keys that hold words have none. ``tests/reporting/test_json_envelope.py``
  walks every command's JSON to hold this.
* ``warnings`` lists what the reader must know about the results, each with a stable
  ``code`` and the ``message`` printed on stderr (``infeasible_law``: the turntable cannot
  carry the design's law, and the results assume that it does).
* ``schema_version`` (:data:`SCHEMA_VERSION`) changes when a key of the envelope or of a
  body changes meaning or is removed; keys may be added without a change.

The body keys are the command's own (see each command's schema in :data:`BODIES`); they
never use the envelope's names (:data:`ENVELOPE_KEYS`). The CLI's main loop applies
:func:`envelope` to whatever a command returns, so a new command gets this shape by
construction; to document its body, add its JSON Schema to :data:`BODIES` (the test suite
validates every command's output against :func:`json_schema`).
"""

from __future__ import annotations

import copy
from typing import Any, Iterable, Mapping

__all__ = ["SCHEMA_VERSION", "ENVELOPE_KEYS", "ENVELOPE_SCHEMA", "BODIES", "design_block",
           "envelope", "json_schema", "warning"]

#: Version of the JSON shape (envelope and bodies).
SCHEMA_VERSION = 1

#: The keys of the envelope, which no body may use.
ENVELOPE_KEYS = ("schema_version", "command", "insdesign_version", "design", "units",
                 "warnings")

_UNITS = {"type": "object", "additionalProperties": {
    "anyOf": [{"type": "string"}, {"$ref": "#/$defs/units"}]}}

_NUMBER = {"anyOf": [{"type": "number"}, {"enum": ["inf", "-inf", "nan"]}]}
_VECTOR = {"type": "array", "items": _NUMBER}

#: The JSON Schema (draft 2020-12) of the envelope, common to every command.
ENVELOPE_SCHEMA: dict = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "insdesign --json output",
    "description": "The envelope common to every command's --json object; the command's "
                   "own keys sit beside it. Values are SI; 'units' names them.",
    "type": "object",
    "required": list(ENVELOPE_KEYS),
    "properties": {
        "schema_version": {"const": SCHEMA_VERSION},
        "command": {"type": "string"},
        "insdesign_version": {"type": "string"},
        "design": {
            "type": "object",
            "required": ["name", "source", "digest", "overrides"],
            "additionalProperties": False,
            "properties": {
                "name": {"type": "string", "description": "mission.name"},
                "source": {"type": "string",
                           "description": "the design file, or '<built-in default>'"},
                "digest": {"type": "string", "pattern": "^[0-9a-f]{64}$",
                           "description": "SHA-256 of the normalised design"},
                "overrides": {"type": "array", "items": {"type": "string"},
                              "description": "the --set KEY=VALUE overrides, in order"},
            },
        },
        "units": {"$ref": "#/$defs/units"},
        "warnings": {"type": "array", "items": {
            "type": "object", "required": ["code", "message"],
            "additionalProperties": False,
            "properties": {"code": {"type": "string"}, "message": {"type": "string"}}}},
    },
    "$defs": {"units": _UNITS, "number": _NUMBER},
}


def _body(required: dict, **optional: Any) -> dict:
    return {"type": "object", "required": list(required),
            "properties": {**required, **optional}}


_STR, _BOOL, _INT, _OBJ = ({"type": "string"}, {"type": "boolean"}, {"type": "integer"},
                           {"type": "object"})

_STR_OR_NULL = {"type": ["string", "null"]}
#: A statistic with its confidence interval [m] (an end the runs cannot reach is null).
_INTERVAL = _body({"value": _NUMBER, "low": _NUMBER, "high": _NUMBER,
                   "confidence": _NUMBER})

#: Command -> JSON Schema of its body (the keys beside the envelope).
BODIES: dict[str, dict] = {
    "check": _body({"normalized": _OBJ, "si": _OBJ}, sensor_noise=_OBJ),
    "modulation": _body({
        "law": _STR, "axes": {"type": "array", "items": _STR}, "period": _NUMBER,
        "horizontal_residual_fraction": _NUMBER, "vertical_residual_fraction": _NUMBER,
        "mean_C_ns": {"type": "array", "items": _VECTOR, "minItems": 3, "maxItems": 3},
        "residual_by_sensor_axis": _VECTOR, "mean_rate": _NUMBER, "peak_rate": _NUMBER,
        "swing": _NUMBER, "needs_slip_rings": _BOOL, "abserr": _OBJ, "heading": _NUMBER}),
    "covariance": _body({
        "final_horizontal_sigma": _NUMBER, "cep": _NUMBER,
        "horizontal_sigma_growth": _NUMBER, "duration": _NUMBER,
        "modal_periods": {"type": "object", "additionalProperties": _NUMBER},
        "final_sigma": {"type": "object", "additionalProperties": _NUMBER},
        "final_body_attitude_sigma": {"type": "object", "additionalProperties": _NUMBER},
        "settings": _OBJ}),
    "simulate": _body({
        "final_horizontal_error": _NUMBER, "max_horizontal_error": _NUMBER,
        "final_position_error_n": _VECTOR, "final_velocity_error_n": _VECTOR,
        "final_attitude_error_n": _VECTOR, "seed": {"type": ["integer", "null"]},
        "law": _STR, "imu_rate": _NUMBER, "steps": _INT, "duration": _NUMBER}),
    "budget": _body({
        "duration": _NUMBER, "final_horizontal_sigma": _NUMBER, "final_cep": _NUMBER,
        "dominant": _body({"source": _STR_OR_NULL, "share": _NUMBER,
                           "term": _STR_OR_NULL, "term_share": _NUMBER,
                           "horizontal_sigma": _NUMBER, "text": _STR}),
        "by_source": {"type": "array", "items": _OBJ},
        "by_axis": {"type": "array", "items": _OBJ},
        "by_term": {"type": "array", "items": _OBJ},
        "by_phase": {"type": "array", "items": _OBJ}, "labels": _OBJ, "settings": _OBJ}),
    "montecarlo": _body({
        "runs": _INT, "seed": _INT, "duration": _NUMBER, "statistics": _body({
            "final": _body({"cep50": _INTERVAL, "cep95": _INTERVAL, "rms": _INTERVAL}),
            "max": _body({"cep50": _INTERVAL, "cep95": _INTERVAL})},
            covariance={"type": "object", "additionalProperties": _NUMBER},
            agrees={"type": "object", "additionalProperties": _BOOL}),
        "agreement": _STR, "final_horizontal_error": _VECTOR,
        "max_horizontal_error": _VECTOR, "run_seeds": {"type": "array", "items": _INT},
        "settings": _OBJ}),
    "optimize": {"anyOf": [
        _body({"family": _STR, "label": _STR, "x": _OBJ, "objective": _NUMBER,
               "objective_kind": _STR, "status": _INT, "success": _BOOL,
               "message": _STR, "solver_status": _STR,
               "active_constraints": {"type": "array", "items": _STR},
               "sensitivity": {"type": "object", "additionalProperties": _NUMBER},
               "peaks": _OBJ, "buys": {"type": "array", "items": _STR},
               "certificate": {"type": ["object", "null"]},
               "design_law": _OBJ, "improvement": _OBJ, "search": _OBJ,
               "failures": {"type": "array", "items": _OBJ},
               "status_codes": {"type": "object", "additionalProperties": _STR}}),
        _body({"family": {"const": "all"}, "objective_kind": _STR,
               "rows": {"type": "array", "items": _OBJ},
               "best": {"type": ["string", "null"]}})]},
    "report": _body({
        "report": _OBJ, "provenance": _OBJ, "requirements": {"type": "array"},
        "all_requirements_passed": _BOOL, "law_feasible": _BOOL, "failures": _OBJ,
        "sections": _OBJ, "files": {"type": "array", "items": _STR}}),
}


def json_schema(command: str | None = None) -> dict:
    """The JSON Schema of ``insdesign COMMAND --json``.

    Parameters
    ----------
    command : str, optional
        A command with a body schema in :data:`BODIES`; None gives the envelope with
        every body, chosen by ``command``.

    Returns
    -------
    dict
        A JSON Schema (draft 2020-12).
    """
    schema = copy.deepcopy(ENVELOPE_SCHEMA)
    if command is not None:
        schema["properties"]["command"] = {"const": command}
        if command in BODIES:
            schema = {"allOf": [schema, BODIES[command]], "$defs": schema.pop("$defs"),
                      "$schema": schema.pop("$schema"), "title": f"insdesign {command} "
                                                                 f"--json"}
        return schema
    schema["allOf"] = [{"if": {"properties": {"command": {"const": name}}},
                        "then": body} for name, body in BODIES.items()]
    return schema


def design_block(design: Any) -> dict:
    """The design's identity, spelled one way: name, source, digest and overrides."""
    return {"name": design.name, "source": str(design.source), "digest": design.digest(),
            "overrides": [str(o) for o in design.overrides]}


def warning(code: str, message: str) -> dict:
    """One entry of ``warnings``."""
    return {"code": code, "message": message}


def envelope(command: str, design: Any, body: Mapping[str, Any],
             warnings: Iterable[Mapping[str, str]] = (), *, version: str) -> dict:
    """The ``--json`` object of ``command``: the envelope, then the body's own keys.

    Parameters
    ----------
    command : str
    design : insdesign.design.Design
    body : mapping
        The command's JSON object; its ``units`` (if any) become the envelope's.
    warnings : iterable of dict
        :func:`warning` entries.
    version : str
        ``insdesign.__version__`` (this layer imports nothing of the package's top).

    Returns
    -------
    dict
    """
    body = dict(body)
    units = body.pop("units", {})
    clash = set(body) & set(ENVELOPE_KEYS)
    if clash:  # pragma: no cover - a programming error in a command's body
        raise AssertionError(f"the body of {command!r} uses envelope keys {sorted(clash)}")
    return {"schema_version": SCHEMA_VERSION, "command": command,
            "insdesign_version": version, "design": design_block(design),
            "units": dict(units), "warnings": [dict(w) for w in warnings], **body}

"""Sphinx directives that generate reference pages from insdesign itself.

* ``.. insdesign-schema::`` - every design-file key from :data:`insdesign.design.SCHEMA`:
  its unit, default and range, and what it is (one table per section);
* ``.. insdesign-grades::`` - the values each IMU grade gives the ``imu`` keys;
* ``.. insdesign-plausibility::`` - the plausibility bounds of the sensor and turntable
  keys, per grade (:mod:`insdesign.design.plausibility`);
* ``.. insdesign-laws::`` - the rotation laws of the registry and the keys each needs;
* ``.. insdesign-cli::`` - ``insdesign COMMAND --help`` of every command;
* ``.. insdesign-json-schema::`` - the JSON Schema of every command's ``--json``;
* ``.. insdesign-studies::`` - each script of ``studies/`` with its docstring.

Each directive calls a function of this module that returns reStructuredText (so the
tests can read what the docs will say without building them).
"""

from __future__ import annotations

import ast
import json
import math
from pathlib import Path

from docutils.parsers.rst import Directive
from docutils.statemachine import StringList

ROOT = Path(__file__).resolve().parents[2]

_PER_AXIS = {3: "one value, or a list of 3 (sensor axes x, y, z)",
             2: "one value, or a list [inner, outer] (turntable axes)"}


def _lit(text) -> str:
    text = str(text)
    return f"``{text}``" if text else ""


def _quantity(value: float, unit: str) -> str:
    from insdesign.core.format import format_quantity
    return format_quantity(float(value), unit)


def _range(f) -> str:
    """The accepted values of a field, in its unit."""
    if f.kind == "choice":
        return ", ".join(_lit(c) for c in f.choices)
    parts = []
    if f.kind in ("quantity", "quantity_list"):
        show = (lambda v: _quantity(v, f.unit))
    elif f.kind in ("int", "ratio"):
        show = (lambda v: f"{v:g}" if isinstance(v, float) else str(v))
    else:
        return ""
    if f.lo is not None and f.hi is not None and not f.lo_open:
        parts.append(f"{_lit(show(f.lo))} to {_lit(show(f.hi))}")
    else:
        if f.lo is not None:
            parts.append(("> " if f.lo_open else ">= ") + _lit(show(f.lo)))
        if f.hi is not None and math.isfinite(f.hi):
            parts.append("<= " + _lit(show(f.hi)))
    if f.unlimited:
        parts.append(f"or {_lit('unlimited')}")
    return ", ".join(parts)


def _default(key: str, f) -> str:
    if f.default is None:
        if key.startswith("imu."):
            return "from ``imu.grade``"
        if key.startswith("requirements."):
            return "not set (no requirement)"
        return "not set"
    if isinstance(f.default, list):
        return "none" if not f.default else _lit(json.dumps(f.default))
    return _lit(f.default)


def _kind(f) -> str:
    what = {"quantity": "a quantity", "choice": "one of", "str": "text",
            "int": "an integer", "ratio": "a ratio (number)", "bool": "true or false",
            "quantity_list": "a list of quantities", "table_list": "a list of tables"}
    text = what.get(f.kind, f.kind)
    if f.per_axis:
        text += "; " + _PER_AXIS[f.per_axis]
    return text


def schema_keys() -> list[str]:
    """Every key of the design schema, as the reference lists them."""
    from insdesign.design import SCHEMA
    return list(SCHEMA)


def schema_rst() -> str:
    """The reference of every design-file key, one table per section."""
    from insdesign.design import SCHEMA, SECTIONS
    out = []
    for section in SECTIONS:
        keys = [k for k in SCHEMA if k.split(".")[0] == section]
        out += [f".. _schema-{section}:", "", f"``[{section}]``",
                "-" * (len(section) + 6), "",
                ".. list-table::", "   :header-rows: 1", "   :widths: 26 12 16 20 26", "",
                "   * - key", "     - unit", "     - default", "     - accepted",
                "     - what it is"]
        for key in keys:
            f = SCHEMA[key]
            out += [f"   * - ``{key}``", f"     - {_lit(f.unit) or '-'}",
                    f"     - {_default(key, f)}", f"     - {_range(f) or '-'}",
                    f"     - {f.doc}; {_kind(f)}"]
            for sub, g in (f.item_schema or {}).items():
                need = " (required)" if sub in f.required else ""
                out += [f"   * - ``{key}[].{sub}``", f"     - {_lit(g.unit) or '-'}",
                        "     - -", f"     - {_range(g) or '-'}",
                        f"     - {g.doc}{need}; {_kind(g)}"]
        out.append("")
    return "\n".join(out)


def grades_rst() -> str:
    """The values of each IMU grade."""
    from insdesign.design import SCHEMA
    from insdesign.design.imu_keys import GRADE_NAMES, grade_values
    grades = {g: grade_values(g) for g in GRADE_NAMES}
    keys = sorted({k for v in grades.values() for k in v}, key=list(SCHEMA).index)
    out = [".. list-table::", "   :header-rows: 1", "", "   * - key"]
    out += [f"     - ``{g}``" for g in GRADE_NAMES]
    for key in keys:
        out.append(f"   * - ``{key}``")
        for g in GRADE_NAMES:
            v = grades[g].get(key)
            out.append(f"     - {_lit(json.dumps(v) if isinstance(v, list) else v) or '-'}")
    return "\n".join(out) + "\n"


def plausibility_rst() -> str:
    """The plausibility bounds of each sensor key per grade, and of the turntable keys."""
    from insdesign.design.imu_keys import GRADE_NAMES
    from insdesign.design.plausibility import SENSOR_BANDS, TURNTABLE_BANDS, plausible_range
    out = [".. list-table::", "   :header-rows: 1", "", "   * - key", "     - unit"]
    out += [f"     - ``{g}``" for g in GRADE_NAMES] + ["     - any grade (refused beyond)"]
    for key in SENSOR_BANDS:
        unit = plausible_range(key)[0]
        out += [f"   * - ``{key}``", f"     - ``{unit}``"]
        for g in (*GRADE_NAMES, None):
            _, lo, hi = plausible_range(key, g)
            out.append(f"     - {lo:g} to {hi:g}")
    out += ["", ".. list-table::", "   :header-rows: 1", "", "   * - key", "     - unit",
            "     - plausible (refused beyond)"]
    for key in TURNTABLE_BANDS:
        unit, lo, hi = plausible_range(key)
        out += [f"   * - ``{key}``", f"     - ``{unit}``", f"     - {lo:g} to {hi:g}"]
    return "\n".join(out) + "\n"


def laws_rst() -> str:
    """Each registered rotation law and the rotation keys it needs and reads."""
    from insdesign.models.rotation import LAWS
    out = [".. list-table::", "   :header-rows: 1", "   :widths: 22 22 56", "",
           "   * - ``rotation.law``", "     - needs", "     - also reads"]
    for name, cls in LAWS.items():
        need = ", ".join(f"``{k}``" for k in cls.required) or "-"
        more = ", ".join(f"``{k}``" for k in cls.fields if k not in cls.required) or "-"
        out += [f"   * - ``{name}``", f"     - {need}", f"     - {more}"]
    return "\n".join(out) + "\n"


def cli_rst() -> str:
    """``insdesign --help`` and ``insdesign COMMAND --help`` of every command."""
    import argparse

    from insdesign import cli
    parser = cli._parser()
    out = ["``insdesign --help``:", "", ".. code-block:: text", ""]
    out += ["   " + ln for ln in parser.format_help().splitlines()] + [""]
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name in cli.COMMANDS:
        title = f"insdesign {name}"
        out += [title, "-" * len(title), "", ".. code-block:: text", ""]
        out += ["   " + ln for ln in sub.choices[name].format_help().splitlines()] + [""]
    return "\n".join(out)


def json_schema_rst() -> str:
    """The JSON Schema of every command's ``--json`` (envelope and bodies)."""
    from insdesign.presentation.envelope import json_schema
    text = json.dumps(json_schema(), indent=2)
    return "\n".join([".. code-block:: json", ""] + ["   " + ln for ln in
                                                      text.splitlines()]) + "\n"


def studies_rst() -> str:
    """Each study script: its docstring and how to run it."""
    out = []
    for path in sorted((ROOT / "studies").glob("*.py")):
        if path.name == "paths.py":
            continue
        doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
        doc = doc.replace("|", "\\|")            # plain text: |x| is not a substitution
        first, _, rest = doc.partition("\n")
        title = f"``studies/{path.name}``"
        out += [title, "~" * len(title), "", f"**{first.strip()}**", "", rest.strip(), "",
                "Run it with:", "", ".. code-block:: sh", "",
                f"   python studies/{path.name}", ""]
    return "\n".join(out)


class _Generated(Directive):
    has_content = False
    make = staticmethod(lambda: "")

    def run(self):
        from docutils import nodes
        from sphinx.util.nodes import nested_parse_with_titles
        node = nodes.container()
        lines = StringList(self.make().splitlines(), source="insdesign_docs")
        nested_parse_with_titles(self.state, lines, node)
        return node.children


def _directive(fn):
    return type(fn.__name__, (_Generated,), {"make": staticmethod(fn)})


def setup(app):
    for name, fn in (("insdesign-schema", schema_rst), ("insdesign-grades", grades_rst),
                     ("insdesign-laws", laws_rst),
                     ("insdesign-plausibility", plausibility_rst), ("insdesign-cli", cli_rst),
                     ("insdesign-json-schema", json_schema_rst),
                     ("insdesign-studies", studies_rst)):
        app.add_directive(name, _directive(fn))
    return {"parallel_read_safe": True, "parallel_write_safe": True}

"""The house as the import graph draws it (``docs/import_graph.py``): no cycle, one
direction of dependency, no fallbacks for insdesign's own modules, small modules.

Every import counts, at module level or inside a function, except under
``if TYPE_CHECKING:``.
"""

import ast
import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PKG = ROOT / "insdesign"
_spec = importlib.util.spec_from_file_location("import_graph", ROOT / "docs" / "import_graph.py")
import_graph = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(import_graph)

GRAPH = import_graph.graph()
PRES = "insdesign.presentation"
#: presentation modules a model may use to word an exception message, draw its .plot()
#: or render its notebook table and repr (html)
LEAVES = {f"{PRES}.format", f"{PRES}.limits", f"{PRES}.plotting", f"{PRES}.display",
          f"{PRES}.html"}
#: The lazy lookup of the top-level API, which is not a fallback (an import error
#: propagates): the package's PEP 562 __getattr__.
LAZY_API = {PKG / "__init__.py"}
UPPER = ("insdesign.presentation", "insdesign.cli", "insdesign.reporting", "insdesign.api",
         "insdesign.__main__")


def _is_upper(mod: str) -> bool:
    return mod == "insdesign" or any(mod == u or mod.startswith(u + ".") for u in UPPER)


def test_the_graph_sees_every_module_and_the_known_edges():
    """A check of the checker: it finds the modules and some edges known to exist."""
    assert {"insdesign.design", "insdesign.models.rotation.base", "insdesign.models.error_model.engine",
            "insdesign.analyses.covariance", "insdesign.cli.commands"} <= set(GRAPH)
    assert "insdesign.models.rotation" in GRAPH["insdesign.design"]
    assert "insdesign.models.error_model.engine" in GRAPH["insdesign.analyses.covariance"]
    # a function-level import is an edge too
    src = ast.parse("def f():\n    from .units import DEG\n")
    assert "insdesign.core.units" in import_graph._imports(src, "insdesign.x", False, set(GRAPH))


def test_no_import_cycle():
    assert import_graph.cycles(GRAPH) == []


def test_the_cycle_detector_finds_a_cycle():
    assert import_graph.cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) \
        == [["a", "b", "c"]]


def test_models_never_import_the_cli_or_the_report_and_presentation_only_its_leaves():
    for mod, deps in GRAPH.items():
        if _is_upper(mod):
            continue
        for dep in deps:
            assert not dep.startswith(("insdesign.cli", "insdesign.reporting",
                                       "insdesign.api")), (mod, dep)
            if dep.startswith(PRES):
                assert dep in LEAVES, (mod, dep)


def test_presentation_imports_no_model_and_its_leaves_only_units_and_errors():
    base = {"insdesign.core.units", "insdesign.core.errors"}
    for mod, deps in GRAPH.items():
        if not mod.startswith(PRES):
            continue
        for dep in deps:
            assert dep.startswith(PRES) or dep in base, (mod, dep)
            if mod in LEAVES:
                assert dep in LEAVES | base, (mod, dep)


def test_nothing_that_design_imports_imports_design():
    """design imports the rotation registry, the schema and the sensors; none of the
    modules it reaches imports it back, and it does not reach the turntable."""
    seen, todo = set(), ["insdesign.design"]
    while todo:
        m = todo.pop()
        if m not in seen:
            seen.add(m)
            todo.extend(GRAPH.get(m, ()))
    assert {"insdesign.models.rotation", "insdesign.design.schema", "insdesign.models.imu.spec"} <= seen
    assert "insdesign.models.turntable" not in seen
    assert all("insdesign.design" not in GRAPH[m] for m in seen - {"insdesign.design"})


def test_no_import_fallback_for_insdesign_modules():
    """An import bug must be a bug: no ``except ImportError`` around an insdesign import,
    and no importlib lookups of insdesign's own modules."""
    for path in PKG.rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Try):
                caught = {ast.unparse(h.type) for h in node.handlers if h.type is not None}
                if caught & {"ImportError", "ModuleNotFoundError"}:
                    body = ast.unparse(ast.Module(node.body, []))
                    assert not re.search(r"from \.|import insdesign", body), path
        text = path.read_text(encoding="utf-8")
        if path not in LAZY_API:
            assert not re.search(r"import_module\(\s*f?[\"']insdesign", text), path


@pytest.mark.parametrize("path", sorted(PKG.rglob("*.py")), ids=lambda p: str(p.relative_to(PKG)))
def test_modules_stay_small_or_say_why(path):
    """No module over about 800 lines, unless its docstring says it is one cohesive
    concept (and why)."""
    lines = path.read_text(encoding="utf-8").count("\n")
    if lines <= 850:
        return
    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
    assert re.search(r"one cohesive concept", doc, re.I), \
        f"{path.relative_to(ROOT)} has {lines} lines and no word on why"


def test_the_frames_are_stated_once_and_rendered_for_the_docs_and_the_report():
    """The package docstring and the report's assumptions both render
    insdesign.core.conventions.FRAMES (no copy of the text, no parsing of the docstring)."""
    import insdesign
    from insdesign.core.conventions import FRAMES, frames_text
    for sym, text in FRAMES:
        assert f"``{sym}``  " in insdesign.__doc__
        assert f"{sym} {text}" in frames_text()
    assert "{frames}" not in insdesign.__doc__
    src = (ROOT / "insdesign" / "reporting" / "sections" / "design.py").read_text()
    assert "__doc__" not in src

"""The house as the import graph draws it (``docs/import_graph.py``): the layers declared
once (``LAYERS``, bottom first) and enforced, no cycle, no fallbacks for insdesign's own
modules, compiled code in one place, small modules.

Every import counts: at module level, inside a function and under ``if TYPE_CHECKING:``.
"""

import ast
import importlib.util
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PKG = ROOT / "insdesign"
_spec = importlib.util.spec_from_file_location("import_graph", ROOT / "docs" / "import_graph.py")
import_graph = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(import_graph)

GRAPH = import_graph.graph()
#: The lazy lookup of the top-level API, which is not a fallback (an import error
#: propagates): the package's PEP 562 __getattr__.
LAZY_API = {PKG / "__init__.py"}


def _closure(start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        m = todo.pop()
        if m not in seen:
            seen.add(m)
            todo.extend(GRAPH.get(m, ()))
    return seen


def test_the_graph_sees_every_module_and_the_known_edges():
    """A check of the checker: it finds the modules and edges known to exist, including
    one inside a function and one under ``if TYPE_CHECKING:``."""
    assert {"insdesign.design", "insdesign.models.rotation.base",
            "insdesign.models.error_model.engine", "insdesign.analyses.covariance",
            "insdesign.cli"} <= set(GRAPH)
    assert "insdesign.models.error_model.engine" in GRAPH["insdesign.analyses.covariance"]
    assert "insdesign.design" in GRAPH["insdesign.models.rotation.base"]
    known = set(GRAPH)
    src = ast.parse("def f():\n    from ..core.units import DEG\n")
    assert "insdesign.core.units" in import_graph._imports(src, "insdesign.models.x", False, known)
    src = ast.parse("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                    "    from insdesign.analyses.covariance import CovarianceResult\n")
    assert import_graph._imports(src, "insdesign.models.x", False, known) \
        == {"insdesign.analyses.covariance"}


def test_every_module_is_in_a_declared_layer():
    for mod in GRAPH:
        import_graph.layer_of(mod)          # raises KeyError for a module in no layer
    names = [name for name, _ in import_graph.LAYERS]
    assert names[:2] == ["core", "design"] and names[-1] == "interfaces"


def test_no_module_imports_one_of_a_higher_layer():
    """The one rule of the layout, TYPE_CHECKING and function-level imports included."""
    assert import_graph.upward(GRAPH) == []


def test_the_layer_check_finds_an_upward_import():
    g = {"insdesign.core.units": {"insdesign.models.sea"}, "insdesign.models.sea": set(),
         "insdesign.analyses.modal": {"insdesign.models.sea"}}
    assert import_graph.upward(g) == [("insdesign.core.units", "insdesign.models.sea")]
    assert import_graph.layer_of("insdesign.models.rotation.base") \
        == [n for n, _ in import_graph.LAYERS].index("models")


def test_no_import_cycle():
    assert import_graph.cycles(GRAPH) == []


def test_the_cycle_detector_finds_a_cycle():
    assert import_graph.cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) \
        == [["a", "b", "c"]]


def test_the_design_is_the_ground_floor():
    """``insdesign.design`` reaches only the core and the design layer, by the graph (every
    import counted) and in a fresh interpreter: neither numba nor CasADi is loaded."""
    reached = _closure("insdesign.design")
    assert {"insdesign.design.schema", "insdesign.design.law_keys",
            "insdesign.design.imu_keys", "insdesign.design.alignment_keys"} <= reached
    allowed = {k for k, (name, _) in enumerate(import_graph.LAYERS) if name in ("core", "design")}
    assert {m for m in reached if import_graph.layer_of(m) not in allowed} == set()
    code = ("import sys, json, insdesign.design as d; d.load_design(); "
            "print(json.dumps(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('numba', 'casadi', 'control', 'matplotlib', 'insdesign'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT)
    loaded = json.loads(out.stdout)
    assert not [m for m in loaded if not m.startswith("insdesign")], loaded
    # the package itself is loaded first; its PEP 562 lookup imports nothing more
    assert {import_graph.layer_of(m) for m in loaded if m != "insdesign"} <= allowed


def test_compiled_code_lives_in_the_kernels_package_only():
    """Every numba-compiled function is in ``insdesign.kernels``: one place to look for
    compiled code, its cache and its numerics."""
    found = []
    for path in PKG.rglob("*.py"):
        rel = path.relative_to(PKG)
        if rel.parts[0] == "kernels":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.Import, ast.ImportFrom)):
                text = ast.unparse(node) if not isinstance(node, ast.FunctionDef) else \
                    " ".join(ast.unparse(d) for d in node.decorator_list)
                if re.search(r"\b(numba|n?jit|vectorize|guvectorize)\b", text):
                    found.append(f"{rel}: {text[:60]}")
    assert found == []


def test_tests_mirror_the_layers():
    """Each test module sits in the folder of the layer it tests."""
    layers = {name for name, _ in import_graph.LAYERS} | {"cli"}
    for path in (ROOT / "tests").rglob("test_*.py"):
        assert path.parent.name in layers, path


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
def test_modules_stay_well_under_the_cap(path):
    """No module over 700 lines: a module that grows past it is two concepts."""
    lines = path.read_text(encoding="utf-8").count("\n")
    assert lines <= 700, f"{path.relative_to(ROOT)} has {lines} lines"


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

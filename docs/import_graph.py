"""The house as the import graph draws it: insdesign's layers, and who imports whom.

``python docs/import_graph.py`` prints the declared layers (:data:`LAYERS`, bottom first),
each module with the insdesign modules it imports, every import that goes up a layer, and
any import cycle; ``--dot FILE`` writes a Graphviz graph. **Every** ``import`` counts: at
module level, inside a function, and under ``if TYPE_CHECKING:`` (an annotation is a
dependency too: a lower layer names a higher one's type through a protocol of its own).
``tests/core/test_architecture.py`` checks the same graph: no cycle, and no module imports
one of a layer above its own.
"""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "insdesign"


def module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


#: The layers, bottom first: a module may import its own layer and those below it, never
#: one above. Each layer is a set of package prefixes (``insdesign.core`` holds
#: ``insdesign.core.units``). The one declaration of the order, which the architecture
#: test enforces and this script prints.
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("core", ("insdesign.core", "insdesign._version")),
    ("design", ("insdesign.design",)),
    ("runtime", ("insdesign.runtime",)),
    ("kernels", ("insdesign.kernels",)),
    ("models", ("insdesign.models",)),
    ("analyses", ("insdesign.analyses",)),
    ("optimization", ("insdesign.optimization",)),
    ("presentation", ("insdesign.presentation",)),
    ("reporting", ("insdesign.reporting",)),
    ("interfaces", ("insdesign.cli", "insdesign.api", "insdesign.__main__", "insdesign")),
)


def layer_of(module: str) -> int:
    """The index in :data:`LAYERS` of a module (the longest matching prefix)."""
    best, where = -1, None
    for k, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > best:
                best, where = len(p), k
    if where is None:
        raise KeyError(f"{module} is in no layer of LAYERS")
    return where


def upward(g: dict[str, set[str]]) -> list[tuple[str, str]]:
    """Every import of a module from a layer above its own: ``(module, imported)``."""
    return sorted((m, d) for m, deps in g.items() for d in deps
                  if layer_of(d) > layer_of(m))


def _imports(tree: ast.AST, name: str, is_pkg: bool, known: set[str]) -> set[str]:
    out: set[str] = set()
    pkg = name if is_pkg else name.rsplit(".", 1)[0]

    def resolve(mod: str | None, level: int) -> str | None:
        if level == 0:
            return mod
        base = pkg.split(".")
        if level > 1:
            base = base[: len(base) - (level - 1)]
        return ".".join(base + ([mod] if mod else []))

    def visit(node):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.Import):
                for a in child.names:
                    if a.name.startswith("insdesign"):
                        out.add(a.name)
            elif isinstance(child, ast.ImportFrom):
                target = resolve(child.module, child.level)
                if target and target.startswith("insdesign"):
                    for a in child.names:   # 'from . import earth' names a module
                        sub = f"{target}.{a.name}"
                        out.add(sub if sub in known else target)
            visit(child)

    visit(tree)
    out.discard(name)
    return {m for m in out if m in known} | \
        {m.rsplit(".", 1)[0] for m in out if m not in known and m.rsplit(".", 1)[0] in known}


def graph() -> dict[str, set[str]]:
    """Module -> the insdesign modules it imports."""
    files = sorted(ROOT.rglob("*.py"))
    known = {module_name(f) for f in files}
    g = {}
    for f in files:
        name = module_name(f)
        tree = ast.parse(f.read_text(encoding="utf-8"), str(f))
        g[name] = _imports(tree, name, f.name == "__init__.py", known)
    return g


def cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]
    sys.setrecursionlimit(10000)

    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in g.get(v, ()):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(g):
        if v not in index:
            strong(v)
    return out


def layers(g: dict[str, set[str]]) -> list[list[str]]:
    """Modules by depth: layer 0 imports nothing of insdesign; layer k only layers < k.

    A package (``__init__``) that re-exports its submodules sits above them.
    """
    depth: dict[str, int] = {}

    def d(v, seen=()):
        if v in depth:
            return depth[v]
        if v in seen:          # a cycle: report it elsewhere
            return 0
        deps = [w for w in g.get(v, ()) if w != v]
        depth[v] = 0 if not deps else 1 + max(d(w, seen + (v,)) for w in deps)
        return depth[v]

    for v in g:
        d(v)
    out: list[list[str]] = [[] for _ in range(max(depth.values()) + 1)]
    for v, k in depth.items():
        out[k].append(v)
    return [sorted(x) for x in out]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dot", metavar="FILE", help="write a Graphviz graph")
    args = p.parse_args(argv)
    g = graph()
    for k, (name, _) in enumerate(LAYERS):
        mods = sorted(m for m in g if layer_of(m) == k)
        print(f"layer {k} ({name}): {len(mods)} modules")
        for m in mods:
            deps = ", ".join(sorted(x.replace("insdesign.", "") for x in g[m])) or "-"
            print(f"  {m.replace('insdesign.', '') if m != 'insdesign' else 'insdesign'}"
                  f"  <-  {deps}")
    up = upward(g)
    print("imports up a layer: " + ("none" if not up else
                                    "; ".join(f"{m} -> {d}" for m, d in up)))
    cyc = cycles(g)
    print("cycles (TYPE_CHECKING and function-level imports included): " +
          ("none" if not cyc else "; ".join(" <-> ".join(c) for c in cyc)))
    if args.dot:
        lines = ["digraph insdesign {", "  rankdir=BT; node [shape=box, fontsize=10];"]
        for m, deps in sorted(g.items()):
            for w in sorted(deps):
                lines.append(f'  "{m}" -> "{w}";')
        lines.append("}")
        Path(args.dot).write_text("\n".join(lines) + "\n")
    return 1 if cyc or up else 0


if __name__ == "__main__":
    sys.exit(main())

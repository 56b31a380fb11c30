"""Benchmark of the import cost: the design layer alone, and the whole package with one
simulation, each in a fresh interpreter (numba's on-disk cache warm).

Prints the median of ``--repeats`` fresh processes of:

design       ``import insdesign.design; insdesign.design.load_design()``: the ground
             floor (no numba, CasADi, python-control or matplotlib), and how many
             modules it loads
simulate     ``import insdesign; insdesign.simulate(None)`` on the default design
             (its 3-h flight at 100 Hz: imports, compiled kernels from the cache, one run)

``--tree PATH`` measures another checkout (an earlier commit, for a before/after)::

    python benchmarks/bench_import.py [--repeats 7] [--tree PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

DESIGN = ("import sys, time; t = time.perf_counter(); import insdesign.design as d; "
          "d.load_design(); dt = time.perf_counter() - t; "
          "heavy = sorted({m.split('.')[0] for m in sys.modules} & "
          "{'numba', 'casadi', 'control', 'matplotlib'}); "
          "n = sum(m.startswith('insdesign') for m in sys.modules); "
          "print(__import__('json').dumps([dt, n, heavy]))")
SIMULATE = ("import time; t = time.perf_counter(); import insdesign; "
            "insdesign.simulate(None); "
            "print(__import__('json').dumps([time.perf_counter() - t]))")


def run(code: str, tree: Path) -> list:
    env = dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND="Agg")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, cwd=tree, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--tree", type=Path, default=Path(__file__).resolve().parents[1])
    args = p.parse_args(argv)
    run(SIMULATE, args.tree)                          # warm numba's cache
    design = [run(DESIGN, args.tree) for _ in range(args.repeats)]
    sim = [run(SIMULATE, args.tree)[0] for _ in range(args.repeats)]
    print(f"tree {args.tree} ({time.strftime('%Y-%m-%d %H:%M')}, load "
          f"{os.getloadavg()[0]:.2f}, {args.repeats} fresh processes each)")
    print(f"design    median {statistics.median(d[0] for d in design):.3f} s, "
          f"{design[0][1]} insdesign modules, heavy libraries loaded: "
          f"{', '.join(design[0][2]) or 'none'}")
    print(f"simulate  median {statistics.median(sim):.3f} s (import insdesign + one "
          f"default simulate)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

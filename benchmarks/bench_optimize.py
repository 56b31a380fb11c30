"""Benchmarks of the rotation-law optimiser (issue 20). Prints medians of a few repeats.

Each case runs ``python -m insdesign optimize ...`` in a fresh process (imports
included) and reports the median of its CPU time (user + system of the child) and its
wall time, against the targets of issue 20 (CPU and wall, 2 cores):

=====================================  ========
case                                   target
=====================================  ========
default optimize                       3 s
``--family all`` on the default        30 s
the ship example (``optimize ship``)   60 s
``--family all`` on the 72-h ship      120 s
free-form law (in process)             30 s
=====================================  ========

The machine is shared, so absolute times are noisy: the load average is printed before
and after, and each figure also as a ratio to a baseline measured in the same run (a
fixed numpy workload, :func:`baseline`), which is comparable across runs.

    python benchmarks/bench_optimize.py [--repeats N] [--quick] [--profile]

``--quick`` runs the two default cases only; ``--profile`` prints where the default
optimize spends its time (cProfile, the ten largest) and the import time of the design
parser.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time

import numpy as np


def freeform() -> None:
    """The free-form law (issue 20, target 30 s), in this process: its own best sinusoid,
    the NLP and its checks, wall and CPU."""
    from insdesign import load_design
    from insdesign.optimization.freeform import freeform_optimum
    from insdesign.optimization.trade import _objective
    d = load_design()
    ob = _objective(d)
    c0, w0 = time.process_time(), time.perf_counter()
    ff = freeform_optimum(d, ob)
    print(f"free-form law (best sinusoid, NLP on {ff.freeform['knots']} knots, turntable "
          f"and half-step checks): {time.perf_counter() - w0:.1f} s wall, "
          f"{time.process_time() - c0:.1f} s CPU   [target 30 s]  "
          f"{ff.objective:.2f} m against the sinusoid's "
          f"{ff.freeform['sinusoid']['objective']:.2f} m, status {ff.status}")


CASES = (
    ("default optimize", ["optimize", "-q"], 3.0, True),
    ("--family all on the default", ["optimize", "-q", "--family", "all"], 30.0, True),
    ("ship optimize", ["optimize", "ship", "-q"], 60.0, False),
    ("--family all on the 72-h ship", ["optimize", "ship", "-q", "--family", "all"],
     120.0, False),
)


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def baseline() -> float:
    """CPU seconds of a fixed workload (a 400 x 400 matrix product, 40 times)."""
    a = np.random.default_rng(0).standard_normal((400, 400))
    t0 = time.process_time()
    for _ in range(40):
        a = a @ a
        a /= np.abs(a).max()
    return time.process_time() - t0


def run(argv: list[str]) -> tuple[float, float, int]:
    """CPU [s] (user + system of the child), wall [s] and the exit code of one CLI run."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "insdesign", *argv], capture_output=True,
                       text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, wall, p.returncode


def per_law(n: int) -> None:
    """The objective's cost per law (in this process): the design's objective, one phase,
    and the alignment turned by the law (recomputed for each distinct law)."""
    from insdesign import load_design
    from insdesign.analyses.objective import NavigationObjective
    from insdesign.models.rotation import Sinusoidal, law_from_design
    d = load_design()
    laws = [law_from_design(d)] * 8

    def med(fn):
        ts = []
        for _ in range(n):
            t0 = time.process_time()
            fn()
            ts.append(time.process_time() - t0)
        return statistics.median(ts)
    for name, o in (("design objective", NavigationObjective(d)),
                    ("one phase", NavigationObjective(d, phases=1)),
                    ("perfect alignment, one phase", NavigationObjective(
                        d.with_overrides(["alignment.mode=perfect"]), phases=1)),
                    ("held alignment", NavigationObjective(
                        d.with_overrides(["alignment.rotation=none"])))):
        o.sigmas(laws[:1])
        fresh = iter(range(10 ** 6))
        t8 = med(lambda: o.terms(laws))
        tn = med(lambda: o.terms([Sinusoidal(2.4, 120.0 + 1e-3 * next(fresh))
                                  for _ in range(8)]))
        print(f"objective per law, {name} ({o.phases} phases, alignment "
              f"{o.alignment.mode}/{o.alignment.rotation}): {1e3 * t8 / 8:.2f} ms CPU "
              f"(the same law, a batch of 8), {1e3 * tn / 8:.2f} ms per distinct law")


def profile() -> None:
    import cProfile
    import pstats

    from insdesign.cli import main
    pr = cProfile.Profile()
    pr.enable()
    main(["optimize", "-q"])
    pr.disable()
    pstats.Stats(pr).sort_stats("cumulative").print_stats(10)
    out = subprocess.run([sys.executable, "-X", "importtime", "-c",
                          "import insdesign.design"], capture_output=True, text=True)
    total = out.stderr.strip().splitlines()[-1]
    print(f"import insdesign.design: {total}; casadi imported: "
          f"{'casadi' in out.stderr}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="the default design only")
    ap.add_argument("--profile", action="store_true")
    args = ap.parse_args(argv)
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    print(f"load average {load()}, {os.cpu_count()} cores; medians of {args.repeats}")
    base = statistics.median(baseline() for _ in range(args.repeats))
    print(f"baseline workload: {base:.3f} s CPU")
    per_law(args.repeats)
    for name, cli, target, quick in CASES:
        if args.quick and not quick:
            continue
        runs = [run(cli) for _ in range(args.repeats)]
        cpu = statistics.median(r[0] for r in runs)
        wall = statistics.median(r[1] for r in runs)
        codes = sorted({r[2] for r in runs})
        print(f"{name:<32} CPU {cpu:7.2f} s  wall {wall:7.2f} s  (target {target:g} s; "
              f"{cpu / base:6.1f} x baseline CPU; exit {codes})")
    if not args.quick:
        freeform()
    if args.profile:
        profile()
    print(f"load average at the end {load()}")


if __name__ == "__main__":
    main()

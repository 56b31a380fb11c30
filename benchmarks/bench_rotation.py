"""Benchmark: evaluate each rotation law (angle, rate, acceleration) at 1,080,000 times
(3 h at 100 Hz). Prints the median of a few repeats per law, in ms, and the load average.

Target (issue 3): 50 ms or less for the closed-form laws. Each law has one
implementation: numpy for the sinusoid and the constant-rate laws, a compiled kernel
(:mod:`insdesign.kernels.rotation`) for the lagged, trapezoidal, indexing and tabulated laws.

Run: ``python benchmarks/bench_rotation.py [--repeats N]``
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time

import numpy as np

from insdesign.analyses.modulation import analyze
from insdesign.models.rotation import (
    Continuous,
    Indexing,
    LaggedReversing,
    NoRotation,
    Reversing,
    Sinusoidal,
    Tabulated,
    TrapezoidalReversing,
    scheme_positions,
)

D = math.pi / 180.0


def laws():
    t = np.linspace(0.0, 120.0, 241)
    return {
        "none": NoRotation(),
        "continuous": Continuous(6 * D),
        "reversing": Reversing(6 * D, 360 * D),
        "lagged-reversing": LaggedReversing(6 * D, 360 * D, 10.0),
        "trapezoidal-reversing": TrapezoidalReversing(6 * D, 360 * D, 1 * D),
        "sinusoidal": Sinusoidal(137.79 * D, 120.0),
        "indexing 4-position": Indexing(scheme_positions("4-position"), "4-position"),
        "indexing 16-position": Indexing(scheme_positions("16-position"), "16-position"),
        "tabulated (241 samples)": Tabulated(t, 2.4 * np.sin(2 * np.pi * t / 120.0)),
    }


def median_time(fn, repeats):
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return statistics.median(out)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=7)
    args = p.parse_args(argv)
    t = np.arange(1_080_000) * 0.01
    print(f"evaluate(t): angle, rate, acceleration at {t.size:,} times "
          f"(3 h at 100 Hz); median of {args.repeats} repeats")
    print("columns: evaluate, the first call (includes compiling or loading the cached "
          "kernel),\n  C_bs(t), and analyze(law)")
    print("load average before: %.2f %.2f %.2f" % os.getloadavg())
    print(f"{'law':26s} {'evaluate':>9s} {'1st call':>9s} {'C_bs':>8s} {'analyze':>8s}   [ms]")
    for name, law in laws().items():
        t0 = time.perf_counter()
        law.evaluate(t)
        first = time.perf_counter() - t0
        te = median_time(lambda: law.evaluate(t), args.repeats)
        tc = median_time(lambda: law.C_bs(t), max(3, args.repeats // 2))
        ta = median_time(lambda: analyze(law), args.repeats)
        print(f"{name:26s} {1e3 * te:9.1f} {1e3 * first:9.1f} {1e3 * tc:8.1f} "
              f"{1e3 * ta:8.2f}")
    print("load average after: %.2f %.2f %.2f" % os.getloadavg())


if __name__ == "__main__":
    main()

"""Benchmark of the error budget against one covariance analysis of the same design.

Run: ``python benchmarks/bench_budget.py [--repeats 7]``. Prints the median and minimum
wall time of ``covariance_analysis`` and ``error_budget`` (the full budget: every source
and axis, the exact split of the same covariance) after one warm-up run each, alternating
the two so that a change of the machine's load hits both, and the ratio of the medians.
Target (issue 10): the budget costs at most 2x one covariance analysis, on the default
design (the 3-h flight with its gyrocompass alignment); the stationary mission (whose
covariance is cheap: one law period of step matrices) is shown too. The machine is
shared: the load average is printed.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from insdesign.analyses.budget import error_budget
from insdesign.analyses.covariance import covariance_analysis
from insdesign.api import load_design


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=7)
    args = p.parse_args(argv)
    print(f"load average before: {os.getloadavg()}")
    for name, over in (("default design (3-h flight, gyrocompass)", []),
                       ("stationary 3 h", ["mission.profile=stationary"])):
        d = load_design(None, over)
        covariance_analysis(d)
        error_budget(d)                          # warm-up: numba loads its caches
        tc, tb = [], []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            covariance_analysis(d)
            tc.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            b = error_budget(d)
            tb.append(time.perf_counter() - t0)
        mc, mb = statistics.median(tc), statistics.median(tb)
        print(f"{name}: covariance {mc:.3f} s (min {min(tc):.3f}), budget {mb:.3f} s "
              f"(min {min(tb):.3f}), {len(b.names)} contributions; ratio {mb / mc:.2f} "
              f"(of the minima {min(tb) / min(tc):.2f}; target <= 2)")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()

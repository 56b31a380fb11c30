"""Benchmark of the nonlinear Monte Carlo: 200 runs of the default 3-h flight.

Run: ``python benchmarks/bench_montecarlo.py [--runs 200] [--workers 2]``. One warm-up
run first (numba loads its caches, the truth of the mission is built), then the timed
ensemble through :func:`insdesign.analyses.montecarlo.nonlinear_monte_carlo` in worker processes.
Prints the wall time, the time per run, the statistics with their confidence intervals
and whether the covariance lies within them. Target (issue 10): 200 runs in at most
120 s on a 2-core machine. The machine is shared: run it once, when ``uptime`` shows a
quiet machine; the load average is printed before and after.
"""

from __future__ import annotations

import argparse
import os
import time

from insdesign.analyses.montecarlo import nonlinear_monte_carlo
from insdesign.api import load_design
from insdesign.presentation.montecarlo import agreement_text, interval_text


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=200)
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    d = load_design(None)
    print(f"load average before: {os.getloadavg()}")
    nonlinear_monte_carlo(d, runs=1, workers=1, covariance=False)   # warm-up
    t0 = time.perf_counter()
    r = nonlinear_monte_carlo(d, runs=args.runs, workers=args.workers)
    wall = time.perf_counter() - t0
    print(f"{r.runs} nonlinear runs of the default {r.t[-1] / 3600:g}-h flight at "
          f"{r.settings['imu_rate']:g} Hz, {args.workers} workers, with the covariance "
          f"analysis for the comparison: {wall:.1f} s ({wall / r.runs:.3f} s per run; "
          f"target <= 120 s)")
    print(f"load average after: {os.getloadavg()}")
    st = r.statistics()
    for k in ("cep50", "cep95", "rms"):
        cv = st["covariance"]["sigma_h" if k == "rms" else k]
        print(f"final {k}: {interval_text(st['final'][k])}; covariance {cv / 1852:.4g} nmi")
    for k in ("cep50", "cep95"):
        print(f"max {k}: {interval_text(st['max'][k])}")
    print(agreement_text(st))


if __name__ == "__main__":
    main()

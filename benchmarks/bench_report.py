"""Benchmark: ``insdesign report`` on the default design, cold, in a fresh process.

Each repeat runs ``python -m insdesign report -q -o <tmp>/paper-default.pdf`` in a new
subprocess (imports, numba cache loads, every analysis, layout and PDF writing; the numba
on-disk cache is warm after the first run of any insdesign command, as on a user's
machine). Prints each wall time, the median, and the per-analysis times of the last run
from its JSON. Target: 60 s or less on the 2-core machine.

Usage: ``python benchmarks/bench_report.py [--repeats N] [--serial]``
(``--serial``: no worker process, ``insdesign report --workers 1``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--serial", action="store_true", help="no worker process")
    args = p.parse_args(argv)
    env = dict(os.environ, MPLBACKEND="Agg")
    serial = ["--workers", "1"] if args.serial else []
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        pdf = Path(tmp) / "paper-default.pdf"
        for i in range(args.repeats):
            t0 = time.perf_counter()
            r = subprocess.run([sys.executable, "-m", "insdesign", "report", "-q", *serial,
                                "-o", str(pdf)], capture_output=True, text=True, env=env)
            dt = time.perf_counter() - t0
            if r.returncode not in (0, 1):
                print(r.stderr, file=sys.stderr)
                return r.returncode
            times.append(dt)
            print(f"run {i + 1}: {dt:6.1f} s (exit {r.returncode})")
        data = json.loads(pdf.with_suffix(".json").read_text())
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float("nan")
    print(f"insdesign report, default design, fresh process: median {statistics.median(times):.1f} s"
          f" of {len(times)} (min {min(times):.1f} s, max {max(times):.1f} s); "
          f"{data['report']['pages']} pages; load average {load:.1f} on {os.cpu_count()} cores"
          + ("; serial" if args.serial else ""))
    print("analysis times of the last run (inclusive, as waited for) [s]:")
    for k, v in data["sections"]["reproducibility"]["numbers"]["timings"].items():
        print(f"  {k:<18} {v:7.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Benchmark of the nonlinear SINS simulator: 3 h at 100 Hz (1,080,000 steps).

Default design (the 3-h flight with turns, a climb and a speed change; sinusoidal law
137.79 deg / 120 s), the design's sensor spec (seeded). Prints the median of several
repeats of each stage and the command that gives it::

    python benchmarks/bench_strapdown.py [--repeats 5] [--sweep]

Stages
------
truth        the flight sampled at the 1,080,001 IMU instants, and the law-independent
             part of the synthesis (whole arrays; ``simulate`` streams them in chunks)
synthesis    rotation law + exact increments + error injection (bias, Gauss-Markov,
             noise, scale factor, asymmetry, misalignment), whole arrays
mechanism    the compiled mechanisation kernel (1)-(4), warm
simulate     a whole warm ``simulate()`` (streamed: truth, synthesis, errors and
             mechanisation in chunks of ``CHUNK_STEPS`` steps)
sweep        19 amplitudes 0..180 deg in one process, each a whole ``simulate()``
first call   a fresh Python process with numba's cache warm: import + first simulate(),
             and that process's peak memory (``VmHWM``)
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

import numpy as np


def _median(f, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times


FRESH = r"""
import time
t0 = time.perf_counter()
from insdesign.api import load_design
from insdesign.analyses.simulation import simulate
t1 = time.perf_counter()
r = simulate(load_design())
t2 = time.perf_counter()
# the peak resident set of this process image (VmHWM: ru_maxrss would carry over the
# parent's peak across fork and exec)
hwm = next(int(ln.split()[1]) for ln in open("/proc/self/status") if ln.startswith("VmHWM"))
print(f"{t1 - t0:.3f} {t2 - t1:.3f} {r.final_horizontal_error:.6g} {hwm / 1024:.0f}")
"""


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--no-sweep", action="store_true", help="skip the 19-amplitude sweep")
    args = p.parse_args(argv)
    from insdesign.analyses.simulation import clear_truth_cache, imu_truth, simulate
    from insdesign.api import load_design
    from insdesign.core.frames import C_ne_from_position
    from insdesign.models.imu.errors import ImuErrors
    from insdesign.models.imu.spec import ImuSpec
    from insdesign.models.imu.synthesis import body_terms, synthesize_increments
    from insdesign.models.rotation import Sinusoidal, law_from_design
    from insdesign.models.strapdown import mechanize

    d = load_design()
    cmd = "python benchmarks/bench_strapdown.py"
    print(f"# {cmd}  (median of {args.repeats}; 3 h at 100 Hz, default flight, "
          f"sinusoidal law, spec errors)")
    print(f"# load average at start: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    simulate(d)  # warm: numba cache loaded, truth cached

    def truth():
        clear_truth_cache()
        _, tr = imu_truth(d)
        body_terms(tr)
    m, _ = _median(truth, args.repeats)
    print(f"truth sampling + body terms            {m:7.3f} s")
    traj, tr = imu_truth(d)
    terms = body_terms(tr)
    law = law_from_design(d)
    err = ImuErrors.from_spec(ImuSpec.from_design(d), d.analysis.seed)

    out = {}

    def synth():
        inner = law.angles(tr.t)[0]
        dth, dv, q = synthesize_increments(tr, inner, None, terms=terms)
        out["imu"] = err.apply(dth, dv, 0.01) + (q,)
    m, ts = _median(synth, args.repeats)
    print(f"IMU synthesis + error injection         {m:7.3f} s   (min {min(ts):.3f}; "
          f"target <= 0.3 s)")
    dth, dv, q = out["imu"]

    def mech():
        mechanize(dth, dv, 0.01, q[0], tr.V_n[0], C_ne_from_position(tr.lat[0], tr.lon[0]),
                  tr.alt[0], vertical="baro-damped", alt_ref=tr.alt, every=1000)
    m, ts = _median(mech, args.repeats)
    print(f"mechanisation, warm                     {m:7.3f} s   (min {min(ts):.3f}; "
          f"target <= 0.3 s)")
    m, ts = _median(lambda: simulate(d), args.repeats)
    print(f"whole simulate(), warm (streamed)       {m:7.3f} s   (min {min(ts):.3f})")
    if not args.no_sweep:
        amps = np.radians(np.linspace(0, 180, 19))
        dd = d.with_overrides(['turntable.angle_range="unlimited"'])

        def sweep():
            for a in amps:
                simulate(dd, law=Sinusoidal(a, 120.0))
        m, ts = _median(sweep, max(1, min(args.repeats, 3)))
        print(f"sweep of 19 amplitudes (simulate each)  {m:7.3f} s   (min {min(ts):.3f}; "
              f"target <= 15 s)")
    fresh = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        res = subprocess.run([sys.executable, "-c", FRESH], capture_output=True, text=True,
                             check=True)
        wall = time.perf_counter() - t0
        imp, first, _, mb = res.stdout.split()
        fresh.append((wall, float(imp), float(first), float(mb)))
    wall = statistics.median(f[0] for f in fresh)
    imp = statistics.median(f[1] for f in fresh)
    first = statistics.median(f[2] for f in fresh)
    first_min = min(f[2] for f in fresh)
    mb = max(f[3] for f in fresh)
    print(f"fresh process, cache warm: first simulate() {first:6.3f} s (min {first_min:.3f}), "
          f"imports {imp:.3f} s, process wall {wall:.3f} s   (target <= 2 s); peak memory "
          f"{mb:.0f} MB (target <= 300 MB)")
    print(f"# load average at end: {os.getloadavg()[0]:.2f}")
    print(f"#   fresh-process command: {sys.executable} -c '<import insdesign.analyses.simulation; "
          f"simulate(load_design())>' (see FRESH in {__file__})")


if __name__ == "__main__":
    main()

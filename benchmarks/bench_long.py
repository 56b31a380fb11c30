"""Benchmarks of long missions, the ship report and the scale-out (issue 12).

Each case runs in a fresh Python process (imports, numba's on-disk cache loaded, the
work, nothing cached from an earlier case), timed from outside, its memory the peak
resident set of that process and of every process it started, sampled from ``/proc``
every 50 ms (the sum over the process tree at each instant, and the largest single
process, which is what ``/usr/bin/time -f %M`` reports). Run it when the machine is
quiet: the load average is printed before and after.

    python benchmarks/bench_long.py [CASE ...] [--repo PATH]

Cases (default: all)

=============  =============================================================  ==========
sim3h          ``simulate`` of the default 3-h flight at 100 Hz (1.08 M steps)  <= 300 MB
stat3h         ``simulate`` of a 3-h stationary mission at 100 Hz               (the base)
stat24h        ``simulate`` of a 24-h stationary mission at 100 Hz (8.64 M)    <= 400 MB,
                                                                               <= 8.5 x stat3h
cov30d         ``covariance_analysis`` of a 30-day stationary mission, 1 s      <= 15 s,
               step (2.59 M steps), outputs at the default step (52 s: at     <= 300 MB
               most 50 000 outputs), and every 10 s and 60 s
ship           ``insdesign report ship`` (72 h, 100 Hz, dual-axis indexing)     <= 3 min,
                                                                               <= 1 GB
speedup        1 and 2 workers: the linear Monte Carlo (200 runs, 3 h,
               stationary), and an amplitude sweep of the nonlinear SINS
               (6 amplitudes, the default 3-h flight at 100 Hz)
=============  =============================================================  ==========

``--repo PATH`` runs the cases against the insdesign of another checkout (``PATH`` first
on the path), for a before/after comparison.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import textwrap
import threading
import time
from pathlib import Path

CASES = {
    "sim3h": """
        from insdesign.api import load_design
        from insdesign.analyses.simulation import simulate
        r = simulate(load_design())
        print("final horizontal error", r.final_horizontal_error, "m")
    """,
    "stat3h": """
        from insdesign.api import load_design
        from insdesign.analyses.simulation import simulate
        r = simulate(load_design(None, ["mission.profile=stationary", 'mission.duration="3 h"']))
        print("final horizontal error", r.final_horizontal_error, "m")
    """,
    "stat24h": """
        from insdesign.api import load_design
        from insdesign.analyses.simulation import simulate
        r = simulate(load_design(None, ["mission.profile=stationary", 'mission.duration="24 h"']))
        print("final horizontal error", r.final_horizontal_error, "m")
    """,
    "cov30d": """
        from insdesign.api import load_design
        from insdesign.analyses.covariance import covariance_analysis
        import time
        d = load_design(None, ["mission.profile=stationary", 'mission.duration="720 h"']
                        + {output_step})
        t0 = time.perf_counter()
        r = covariance_analysis(d)
        print("analysis", round(time.perf_counter() - t0, 2), "s; final horizontal sigma",
              r.final_horizontal_sigma, "m;", r.t.size, "outputs")
    """,
}


def _rss_kb(pid: int) -> int:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        pass
    return 0


def _tree(pid: int) -> list[int]:
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        for task in Path(f"/proc/{p}/task").glob("*"):
            try:
                todo += [int(c) for c in (task / "children").read_text().split()]
            except (FileNotFoundError, ProcessLookupError):
                pass
    return out


def run(argv: list[str], env: dict) -> tuple[float, float, float, str, int]:
    """Wall time [s], peak tree RSS [MB], peak single-process RSS [MB], stdout, exit.

    The process runs in the folder of ``env["PYTHONPATH"]`` when it is set (``python -c``
    puts its working folder first on the path)."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env, cwd=env.get("PYTHONPATH"))
    peak = {"tree": 0, "one": 0}
    done = threading.Event()

    def sample():
        while not done.is_set():
            rss = [_rss_kb(p) for p in _tree(proc.pid)]
            peak["tree"] = max(peak["tree"], sum(rss))
            peak["one"] = max(peak["one"], max(rss, default=0))
            done.wait(0.05)

    th = threading.Thread(target=sample, daemon=True)
    th.start()
    out, err = proc.communicate()
    wall = time.perf_counter() - t0
    done.set()
    th.join()
    if proc.returncode not in (0, 1):
        print(err, file=sys.stderr)
    return wall, peak["tree"] / 1024, peak["one"] / 1024, out.strip(), proc.returncode


def _python(code: str, env: dict):
    return run([sys.executable, "-c", textwrap.dedent(code)], env)


def _load() -> str:
    return f"{os.getloadavg()[0]:.2f} (1 min), {os.getloadavg()[1]:.2f} (5 min)"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("cases", nargs="*", default=["sim3h", "stat3h", "stat24h", "cov30d",
                                                 "ship", "speedup"])
    p.add_argument("--repo", help="run against the insdesign of this checkout")
    args = p.parse_args(argv)
    env = dict(os.environ, MPLBACKEND="Agg")
    if args.repo:
        env["PYTHONPATH"] = str(Path(args.repo).resolve())
    print(f"# python benchmarks/bench_long.py {' '.join(args.cases)}"
          + (f" --repo {args.repo}" if args.repo else ""))
    print(f"# load average at start: {_load()} on {os.cpu_count()} cores")
    # warm numba's on-disk cache (a first run compiles)
    _python(CASES["stat3h"].replace('"3 h"', '"10 min"'), env)
    wall = {}
    for case in args.cases:
        if case in ("sim3h", "stat3h", "stat24h"):
            w, tree, one, out, _ = _python(CASES[case], env)
            wall[case] = w
            print(f"{case:8s} whole process {w:7.2f} s, peak memory {tree:6.0f} MB "
                  f"(largest process {one:.0f} MB); {out}")
        elif case == "cov30d":
            for step in ("default", "10 s", "60 s"):
                over = "[]" if step == "default" else f"['analysis.output_step=\"{step}\"']"
                w, tree, one, out, _ = _python(CASES[case].replace("{output_step}", over),
                                               env)
                print(f"cov30d   output step {step}: whole process {w:6.2f} s, peak "
                      f"memory {tree:6.0f} MB; {out}")
        elif case == "ship":
            with tempfile.TemporaryDirectory() as tmp:
                w, tree, one, out, rc = run([sys.executable, "-m", "insdesign", "report",
                                             "ship", "-q", "-o", f"{tmp}/ship.pdf"], env)
                tim = ""
                js = Path(tmp) / "ship.json"
                if js.exists():
                    import json
                    t = json.loads(js.read_text())["sections"]["reproducibility"]
                    t = t.get("numbers", t)["timings"]
                    tim = ", ".join(f"{k} {v:.1f}" for k, v in t.items() if v >= 0.5)
            print(f"ship     insdesign report ship: {w:6.1f} s (exit {rc}), peak memory "
                  f"{tree:6.0f} MB summed over its processes, largest process {one:.0f} MB;"
                  f" analyses [s]: {tim}")
        elif case == "speedup":
            for label, code in (
                    ("linear Monte Carlo, 200 runs, 3 h stationary", """
                        import time
                        from insdesign.api import load_design
                        from insdesign.runtime.executor import get_executor
                        from insdesign.analyses.montecarlo import monte_carlo
                        d = load_design(None, ["mission.profile=stationary"])
                        monte_carlo(d, runs=2, duration=600.0, executor=get_executor(1))
                        for n in (1, 2):
                            t0 = time.perf_counter()
                            r = monte_carlo(d, runs=200, executor=get_executor(n))
                            print(n, time.perf_counter() - t0, r.horizontal_sigma[-1])
                    """),
                    ("nonlinear amplitude sweep, 6 amplitudes, 3-h flight, 100 Hz", """
                        import time
                        import numpy as np
                        from insdesign.api import load_design
                        from insdesign.runtime.executor import get_executor
                        from insdesign.analyses.sweeps import amplitude_sweep
                        d = load_design(None, ['turntable.angle_range="unlimited"'])
                        amps = np.radians([0, 60, 90, 120, 137.79, 180])
                        for n in (1, 2):
                            t0 = time.perf_counter()
                            r = amplitude_sweep(d, amps, executor=get_executor(n))
                            print(n, time.perf_counter() - t0, r.final_horizontal_error[-2])
                    """)):
                w, tree, one, out, _ = _python(code, env)
                rows = [ln.split() for ln in out.splitlines()]
                t1, t2 = float(rows[0][1]), float(rows[1][1])
                same = rows[0][2] == rows[1][2]
                print(f"speedup  {label}: 1 worker {t1:.2f} s, 2 workers {t2:.2f} s, "
                      f"speed-up {t1 / t2:.2f}x; same result: {same}")
    if "stat3h" in wall and "stat24h" in wall:
        print(f"# 24 h / 3 h whole-process time ratio: {wall['stat24h'] / wall['stat3h']:.2f}"
              f" (target <= 8.5)")
    print(f"# load average at end: {_load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

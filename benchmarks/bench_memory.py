"""Peak memory against the mission length (issue 21): it should follow the outputs, not
the mission.

Each case runs in a fresh Python process, which reports its own peak resident set
(``VmHWM`` of ``/proc/self/status``) after the work; the baseline is that of the imports
alone. Missions are stationary (the default design, ``mission.profile = "stationary"``;
with ``--profile ship`` the ship design ``insdesign/data/ship.toml``, with its sea-state
motion) of 3 h, 1 d, 10 d and 30 d (a flight of the default design reaches the pole
after 10 h):

==============  ============================================================
feasibility     ``api.law_problem`` (the turntable check every command runs first:
                ``turntable_load.check_feasible``)
covariance      ``covariance_analysis`` at the default 1-s step and output step
simulate        ``simulate`` at ``imu.rate = 10 Hz`` (30 d: 25.9 M IMU steps; the
                rate keeps the benchmark within minutes on 2 cores)
==============  ============================================================

    python benchmarks/bench_memory.py [CASE ...] [--repo PATH] [--durations 3h,1d,...]

``--repo PATH`` runs the cases against the insdesign of another checkout, for a
before/after table (e.g. ``git archive main | tar -x -C /tmp/main`` first).

Measured (2 shared cores, load 3-10; imports alone 162 MB; a case's first run after a
change of its compiled kernels also compiles them: run twice):

===========================  ======  ======  ======  ======
peak [MB]                    3 h     1 d     10 d    30 d
===========================  ======  ======  ======  ======
simulate, before blocking     233     243     325     510
simulate, after               233     243     255     284
covariance (unchanged)        225     232     276     294
===========================  ======  ======  ======  ======

``--profile ship``: simulate 269 / 307 MB at 3 d / 10 d before, 269 / 301 MB after
(the rest is the trajectory's position grid, 56 bytes a node, at most
``trajectory.MAX_POSITION_NODES``). ``simulate`` before: the comparison with the truth
over every output at once (about 1 kB of work per output); now in blocks of
``simulation.COMPARE_OUTPUTS``. The covariance keeps ``P_nav`` (M, 9, 9) at every output
(32 MB at the 50 000-output cap): a public field, so left as it is.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import textwrap
from pathlib import Path

DURATIONS = {"3h": "3 h", "1d": "24 h", "3d": "72 h", "10d": "240 h", "30d": "720 h"}

SETUP = """
    import time
    from insdesign.api import load_design
    import insdesign
    from pathlib import Path
    if "{profile}" == "ship":
        d = load_design(Path(insdesign.__file__).parent / "data" / "ship.toml",
                        ['mission.duration="{duration}"', 'imu.rate="10 Hz"'])
    else:
        d = load_design(None, ["mission.profile=stationary",
                               'mission.duration="{duration}"', 'imu.rate="10 Hz"'])
    t0 = time.perf_counter()
"""

CASES = {
    "imports": """
        pass
    """,
    "feasibility": """
        from insdesign.api import law_problem
        law_problem(d)
    """,
    "covariance": """
        from insdesign.analyses.covariance import covariance_analysis
        r = covariance_analysis(d)
    """,
    "simulate": """
        from insdesign.analyses.simulation import simulate
        r = simulate(d)
    """,
}

REPORT = """
    dt = time.perf_counter() - t0
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            print("PEAK", int(line.split()[1]) // 1024, round(dt, 1))
"""


def run(case: str, duration: str, repo: Path, profile: str = "stationary"
        ) -> tuple[int, float]:
    """Peak resident set [MB] and wall time of the work [s] of one case."""
    code = textwrap.dedent(SETUP).format(duration=duration, profile=profile) + textwrap.dedent(CASES[case]) \
        + textwrap.dedent(REPORT)
    env = dict(os.environ, PYTHONPATH=str(repo), MPLBACKEND="Agg",
               OPENBLAS_NUM_THREADS="1")
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                       text=True, cwd=repo)
    for line in r.stdout.splitlines():
        if line.startswith("PEAK"):
            _, mb, dt = line.split()
            return int(mb), float(dt)
    raise RuntimeError(f"{case} {duration} failed:\n{r.stderr[-2000:]}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases", nargs="*", default=list(CASES))
    ap.add_argument("--repo", type=Path, default=Path(__file__).resolve().parents[1])
    ap.add_argument("--durations", default="3h,1d,10d,30d",
                    help="of 3h, 1d, 3d, 10d, 30d (a ship: 3d and longer)")
    ap.add_argument("--profile", default="stationary", choices=("stationary", "ship"),
                    help="the mission: the default design held still, or the ship "
                         "design (insdesign/data/ship.toml, sea-state motion)")
    args = ap.parse_args()
    durs = args.durations.split(",")
    print(f"insdesign at {args.repo}; {args.profile} missions; load average "
          f"{os.getloadavg()[0]:.1f}")
    print(f"{'case':<12}" + "".join(f"{d:>16}" for d in durs))
    for case in args.cases:
        cells = []
        for d in durs:
            mb, dt = run(case, DURATIONS[d], args.repo, args.profile)
            cells.append(f"{mb:>7d} MB {dt:>5.1f} s")
        print(f"{case:<12}" + "".join(f"{c:>16}" for c in cells), flush=True)
    print("peak resident set of a fresh process (VmHWM) and the wall time of the work")


if __name__ == "__main__":
    main()

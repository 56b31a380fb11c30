"""Benchmarks of the rotation-law optimiser (issue 11). Prints medians of a few repeats.

Targets: the default optimum cold (objective, global stage, IPOPT), within its
certificate (the gap to the dense grid at most 0.5%), in at most 1 s; ``--family all``
in at most 10 s; a 20-point Pareto curve in at most 5 s. Run it when the machine is
quiet (``uptime``); the load is printed with the figures.

    python benchmarks/bench_optimize.py [--repeats N] [--quick]

``--quick`` skips the certified trade table (minutes).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

import numpy as np

from insdesign.design import load_design
from insdesign.objective import NavigationObjective
from insdesign.optimization import RotationProblem, pareto_curve, trade_table
from insdesign.rotation import law_from_design


def timed(fn, repeats):
    out, times = None, []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return out, statistics.median(times), times


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="skip the certified trade table")
    args = ap.parse_args(argv)
    n = args.repeats
    d = load_design()
    print(f"default design, {d.mission.duration / 3600:g} h mission, objective step "
          f"{d.analysis.covariance_step:g} s, objective {d.analysis.objective}; medians of "
          f"{n}; load average {load()}; OPENBLAS_NUM_THREADS="
          f"{os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}")

    ob, t_ob, _ = timed(lambda: NavigationObjective(d), n)
    print(f"objective build (path, error model, kernels to {ob.ends.index.size} end times): "
          f"{t_ob:.3f} s")
    laws = [law_from_design(d)] * 8
    from insdesign.rotation import Sinusoidal
    for name, o in (("design objective", ob),
                    ("perfect alignment, one phase", NavigationObjective(
                        d.with_overrides(["alignment.mode=perfect"]), phases=1)),
                    ("one phase", NavigationObjective(d, phases=1)),
                    ("4 phases, alignment.rotation=none", NavigationObjective(
                        d.with_overrides(["alignment.mode=gyrocompass",
                                          "alignment.rotation=none"]), phases=4)),
                    ("one phase, alignment.rotation=law", NavigationObjective(
                        d.with_overrides(["alignment.rotation=law"]), phases=1)),
                    ("4 phases, alignment.rotation=law", NavigationObjective(
                        d.with_overrides(["alignment.rotation=law"]), phases=4))):
        o.sigmas(laws[:1])
        _, t1, _ = timed(lambda: o.terms(laws[:1]), n)
        _, t8, _ = timed(lambda: o.terms(laws), n)
        # distinct laws: a law-dependent alignment is recomputed for each (not cached)
        fresh = iter(range(10 ** 6))
        _, tn, _ = timed(lambda: o.terms([Sinusoidal(2.4, 120.0 + 1e-3 * next(fresh))
                                          for _ in range(8)]), n)
        print(f"objective evaluation, {name} ({o.phases} phases, alignment "
              f"{o.alignment.mode}/{o.alignment.rotation}): {1e3 * t1:.2f} ms for one law, "
              f"{1e3 * t8 / 8:.2f} ms per law in a batch of 8 (the same law), "
              f"{1e3 * tn / 8:.2f} ms per distinct law")
    prob, t_nlp, _ = timed(lambda: RotationProblem(d, None, ob), n)
    print(f"problem build (families, vehicle motion):                       {t_nlp:.3f} s")
    res, t_solve, _ = timed(lambda: prob.solve(), n)
    print(f"optimum, {res.label} (global stage of {res.global_stage['points']} points, "
          f"{len(res.starts)} IPOPT runs, {res.evaluations} evaluations in the last): "
          f"{t_solve:.3f} s -> A = {np.degrees(res.x['amplitude']):.3f} deg, "
          f"T = {res.x['period']:.2f} s, sigma = {res.objective:.1f} m, {res.solver_status}")

    def cold():
        o = NavigationObjective(d)
        return RotationProblem(d, None, o).solve()
    r_cold, t_cold, _ = timed(cold, n)
    print(f"optimum for the default design, cold (objective + problem + solve): "
          f"{t_cold:.3f} s   [target 1 s]")
    cert, t_cert, _ = timed(lambda: prob.solve(certify=True), 1)
    c = cert.certificate
    print(f"its certificate: dense grid of {c['points']} points in {c['time']:.2f} s, "
          f"best {c['best']:.1f} m; the cold optimum {r_cold.objective:.1f} m is "
          f"{100 * (r_cold.objective / c['best'] - 1):+.2f}% from it [target <= +0.5%]; "
          f"solve with the certificate {t_cert:.2f} s")
    t0 = time.perf_counter()
    cli = subprocess.run([sys.executable, "-m", "insdesign", "optimize", "-q",
                          "--no-certify"], capture_output=True, text=True)
    print(f"'insdesign optimize --no-certify' in a fresh process (imports included): "
          f"{time.perf_counter() - t0:.2f} s (exit {cli.returncode})")

    vals = prob.tt.axis("z")["max_torque"] * np.geomspace(0.05, 4.0, 20)
    pc, t_pc, _ = timed(lambda: pareto_curve(d, "max_torque", vals, problem=prob), 1)
    print(f"20-point Pareto curve, max_torque (problem reused): {t_pc:.2f} s   "
          f"[target 5 s]  ({int(np.isfinite(pc.objective).sum())} feasible points, "
          f"{int(pc.kept.sum())} kept)")

    tab, t_all, _ = timed(lambda: trade_table(d, certify=False, objective=ob), 1)
    print(f"--family all without certificates ({len(tab.rows)} rows): {t_all:.2f} s   "
          f"[target 10 s]")
    for r in tab.rows:
        print(f"    {r.label:<50} {r.time:6.2f} s  "
              + (f"{r.objective:9.1f} m" if r.result is not None else "infeasible"))
    if not args.quick:
        slip = load_design(overrides=["turntable.angle_range=unlimited"])
        tab, t_allc, _ = timed(lambda: trade_table(slip, certify=True), 1)
        print(f"--family all with certificates, on slip rings ({len(tab.rows)} rows): "
              f"{t_allc:.1f} s")
        for r in tab.rows:
            if r.result is None:
                print(f"    {r.label:<50} infeasible")
                continue
            g = r.result.certificate
            print(f"    {r.label:<50} {r.objective:9.1f} m  gap "
                  f"{100 * g['gap']:+.2f}% ({g['points']} points)  status "
                  f"{r.result.status}")
    print(f"load average at the end {load()}")


if __name__ == "__main__":
    main()

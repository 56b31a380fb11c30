"""Benchmarks of the covariance analysis (8) and the figure-1 sweep.

Run: ``python benchmarks/bench_covariance.py [--repeats 5]``. Prints the median (and the
minimum) wall time of each case over the repeats, after one warm-up run (numba compiles
or loads its cache there). Targets from issue 4: a 3-h covariance at a 1 s step with about
21 states in 0.2 s or less; the 3-h response to a constant bias for 181 sinusoidal
amplitudes in 2 s or less. The machine is shared: the load average is printed too.
The end-to-end flight figures include building the flight trajectory (about 0.02 s,
:mod:`insdesign.models.trajectory`); the "core" flight case builds it once, outside the timing.
The long cases (72 h, stationary and the built-in ship) show the windowed engine; the
30-day case and its memory are in ``bench_long.py`` (a fresh process per case).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from insdesign.analyses.covariance import covariance_analysis, propagate_covariance
from insdesign.api import load_design
from insdesign.models import error_model as em
from insdesign.models.imu.spec import ImuSpec
from insdesign.models.rotation import law_from_design
from insdesign.models.trajectory import build_trajectory

# the figure-1 sweep is the study's own function (studies/ is a folder of scripts)
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "studies"))
from fig12_growth_ratio import growth_ratio_vs_amplitude  # noqa: E402


def _time(fn, repeats):
    fn()  # warm-up
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), min(ts)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args(argv)
    r = args.repeats
    stat = load_design(None, ["mission.profile=stationary"])
    flight = load_design()
    ship = load_design("ship")
    spec = ImuSpec.from_design(stat)
    law = law_from_design(stat)
    traj = build_trajectory(stat)
    t = np.arange(10801.0)
    lay21 = em.ErrorStateLayout.from_spec(spec, ("bias", "gauss-markov"), "baro-damped", 1)

    def core21():
        disc = em.discretize(t, law, traj, layout=lay21, noise=em.noise_densities(spec))
        propagate_covariance(disc, np.zeros((9, 9)), lay21.initial_sigma(spec))

    ftraj = build_trajectory(flight)
    flaw = law_from_design(flight)

    def core21_flight():
        disc = em.discretize(t, flaw, ftraj, layout=lay21, noise=em.noise_densities(spec),
                             attitude=False)
        propagate_covariance(disc, np.zeros((9, 9)), lay21.initial_sigma(spec))

    amps = np.radians(np.arange(0.0, 181.0, 1.0))
    cases = [
        ("covariance 3 h, 1 s, 21 states (bias + Gauss-Markov), stationary, core "
         "(discretize + propagate)", core21),
        ("covariance_analysis 3 h, 1 s, 21 states, stationary, end to end",
         lambda: covariance_analysis(stat, terms=("bias", "gauss-markov"))),
        ("covariance_analysis 3 h, 1 s, 43 states (all terms), stationary",
         lambda: covariance_analysis(stat)),
        ("covariance 3 h, 1 s, 21 states, default flight profile, core (discretize + "
         "propagate; trajectory built once)", core21_flight),
        ("covariance_analysis 3 h, 1 s, 21 states, default flight profile",
         lambda: covariance_analysis(flight, terms=("bias", "gauss-markov"))),
        ("covariance_analysis 3 h, 1 s, 43 states, default flight profile",
         lambda: covariance_analysis(flight)),
        ("growth_ratio_vs_amplitude (studies/fig12_growth_ratio.py): 181 amplitudes x 3 h "
         "x 1 s (figure-1 sweep)", lambda: growth_ratio_vs_amplitude(amps)),
        ("covariance_analysis 72 h, 1 s, 43 states, stationary (windows reusing one "
         "period; P kept at the 10-s outputs)",
         lambda: covariance_analysis(stat, duration=72 * 3600.0)),
        ("covariance_analysis 72 h, 1 s, 44 states, the built-in ship (sea state 5, "
         "dual-axis indexing; outputs every 60 s)", lambda: covariance_analysis(ship)),
    ]
    print(f"# load average before: {os.getloadavg()[0]:.2f} (2 cores shared); "
          f"{r} repeats after one warm-up")
    for name, fn in cases:
        med, best = _time(fn, r)
        print(f"{name}: median {med:.3f} s (min {best:.3f} s)")
    print(f"# load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()

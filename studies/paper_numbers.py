"""Study 1: the founding paper's three numbers, computed by the library (never typed in).

1. **137.79 deg** - the first zero of J0 (eq. 13), the amplitude phi_m of the sinusoidal
   law (12) that cancels a constant horizontal bias; checked by numeric averaging of
   the law with :func:`insdesign.analyses.modulation.analyze`.
2. **22 %** - the residual of the paper's real uniform law: reversing at 6 deg/s with a
   first-order rate lag tau = 10 s, reversal commanded on reaching the angle limits
   0 / 360 deg (:class:`insdesign.models.rotation.LaggedReversing`, ``reversal="angle"``). The
   timer rule (a reversal every sweep / rate = 60 s) gives another number, shown too.
3. **0.765** (the "23 % lower" mean rate) - ``4 phi_m / 720 deg`` at phi_m = 137.79 deg,
   checked against the mean |rate| of the two laws at equal periods.

Figures: the sinusoidal residual against phi_m (numeric averaging next to J0), and the
lagged law's residual against the rate (several tau) and against tau (several rates).

Writes ``paper_numbers.json`` (every number, SI with units, and provenance),
``paper_numbers_j0.png`` and ``paper_numbers_lagged.png`` through
:func:`studies.paths.output`, atomically.

Usage: ``python studies/paper_numbers.py [--fast]`` (``--fast``: coarser curves, a few
seconds).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import matplotlib  # noqa: E402
import paths  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from insdesign import __version__  # noqa: E402
from insdesign.analyses.modulation import (
    J0_ZERO,
    analyze,
    compensating_amplitudes,
    mean_rate_ratio,
    sinusoidal_residual,
)
from insdesign.core.files import atomic_path, dumps  # noqa: E402
from insdesign.models.rotation import LaggedReversing, Reversing, Sinusoidal  # noqa: E402
from insdesign.reporting.provenance import git_commit  # noqa: E402

DEG = math.pi / 180.0
RATE = 6.0 * DEG        # the paper's uniform-law rate [rad/s]
TAU = 10.0              # the paper's rate-lag time constant [s]
SWEEP = 360.0 * DEG     # the uniform law's sweep [rad]
PERIOD = 120.0          # period of the sinusoidal law used for the numeric checks [s]


def compute(fast: bool) -> dict:
    """Every number of the study, SI, with its unit."""
    # 1. the compensating amplitude
    phi1 = J0_ZERO
    sin_law = Sinusoidal(phi1, PERIOD)
    sin_res = analyze(sin_law)
    # 2. the lagged uniform law, both reversal rules
    lag_angle = LaggedReversing(RATE, SWEEP, TAU, reversal="angle")
    lag_timer = LaggedReversing(RATE, SWEEP, TAU, reversal="timer",
                                reversal_interval=SWEEP / RATE)
    r_angle, r_timer = analyze(lag_angle), analyze(lag_timer)
    ideal = analyze(Reversing(RATE, SWEEP))
    # 3. the mean-rate ratio, closed form and numeric (equal periods)
    uni = Reversing(SWEEP / (PERIOD / 2), SWEEP)            # 0 -> 360 -> 0 in PERIOD
    ratio_numeric = float(sin_res.mean_rate[0] / analyze(uni).mean_rate[0])

    # curves
    amps = np.linspace(0.0, 360.0, 73 if fast else 721) * DEG
    num = np.array([analyze(Sinusoidal(a, PERIOD)).mean_C_ns[0, 0] for a in amps])
    rates = np.linspace(1.0, 20.0, 8 if fast else 39) * DEG
    taus_for_rate = [1.0, 5.0, 10.0, 20.0]
    by_rate = {tau: [analyze(LaggedReversing(w, SWEEP, tau)).horizontal_residual_fraction
                     for w in rates] for tau in taus_for_rate}
    taus = np.linspace(0.5, 30.0, 8 if fast else 60)
    rates_for_tau = [3.0 * DEG, 6.0 * DEG, 12.0 * DEG]
    by_tau = {w: [analyze(LaggedReversing(w, SWEEP, tau)).horizontal_residual_fraction
                  for tau in taus] for w in rates_for_tau}

    return {
        "compensating_amplitude": phi1,
        "compensating_amplitude_deg": phi1 / DEG,
        "compensating_amplitude_numeric_residual": sin_res.horizontal_residual_fraction,
        "sinusoidal_swing": 2 * phi1,
        "sinusoidal_needs_slip_rings": sin_res.needs_slip_rings,
        "lagged_residual": r_angle.horizontal_residual_fraction,
        "lagged_mean_cos": float(r_angle.mean_C_ns[0, 0]),
        "lagged_rule": lag_angle.describe(),
        "lagged_parameters": {"rate": RATE, "tau": TAU, "sweep": SWEEP,
                              "reversal": "angle"},
        "lagged_half_period": lag_angle.half,
        "lagged_swing": r_angle.swing[0],
        "lagged_timer_residual": r_timer.horizontal_residual_fraction,
        "lagged_timer_mean_cos": float(r_timer.mean_C_ns[0, 0]),
        "lagged_timer_rule": lag_timer.describe(),
        "lagged_timer_interval": lag_timer.half,
        "ideal_reversing_residual": ideal.horizontal_residual_fraction,
        "mean_rate_ratio": float(mean_rate_ratio(phi1)),
        "mean_rate_ratio_numeric": ratio_numeric,
        "mean_rate_reduction": 1.0 - float(mean_rate_ratio(phi1)),
        "curves": {
            "amplitude": amps, "sinusoidal_residual_numeric": num,
            "J0": sinusoidal_residual(amps),
            "max_abs_difference_to_J0": float(np.max(np.abs(num - sinusoidal_residual(amps)))),
            "lag_rate": rates,
            "lag_residual_vs_rate": {f"tau={t:g} s": v for t, v in by_rate.items()},
            "lag_tau": taus,
            "lag_residual_vs_tau": {f"rate={w / DEG:g} deg/s": v for w, v in by_tau.items()},
        },
        "units": {
            "compensating_amplitude": "rad", "compensating_amplitude_deg": "deg",
            "compensating_amplitude_numeric_residual": "1", "sinusoidal_swing": "rad",
            "lagged_residual": "1", "lagged_mean_cos": "1", "lagged_half_period": "s",
            "lagged_swing": "rad", "lagged_timer_residual": "1", "lagged_timer_mean_cos": "1",
            "lagged_timer_interval": "s", "ideal_reversing_residual": "1",
            "mean_rate_ratio": "1", "mean_rate_ratio_numeric": "1",
            "mean_rate_reduction": "1", "lagged_parameters": "rate rad/s, tau s, sweep rad",
            "curves": "amplitude rad, lag_rate rad/s, lag_tau s, residuals 1",
        },
    }


def _figures(res: dict) -> list[Path]:
    c = res["curves"]
    out = []
    fig, ax = plt.subplots(figsize=(7, 4.2))
    a = np.asarray(c["amplitude"]) / DEG
    ax.plot(a, c["J0"], "k-", lw=1.2, label="J0(phi_m), closed form (13)")
    ax.plot(a, c["sinusoidal_residual_numeric"], "o", ms=4, mfc="none", color="C0",
            markevery=max(1, len(a) // 72), label="mean cos(phi) by numeric averaging")
    for z in compensating_amplitudes(2) / DEG:
        ax.axvline(z, color="C3", lw=0.8, ls=":")
    ax.annotate(f"{res['compensating_amplitude_deg']:.2f} deg",
                (res["compensating_amplitude_deg"], 0.0), xytext=(10, 30),
                textcoords="offset points", arrowprops=dict(arrowstyle="->"))
    ax.axhline(0, color="0.6", lw=0.6)
    ax.set(xlabel="amplitude phi_m [deg]", ylabel="surviving fraction of a horizontal bias",
           title="Sinusoidal law (12): residual against amplitude")
    ax.legend(loc="upper right")
    fig.tight_layout()
    out.append(paths.save_figure(fig, "paper_numbers_j0.png"))

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2))
    for k, v in c["lag_residual_vs_rate"].items():
        a1.plot(np.asarray(c["lag_rate"]) / DEG, v, "-o", ms=3, label=k)
    a1.plot([RATE / DEG], [res["lagged_residual"]], "k*", ms=10,
            label=f"paper: {res['lagged_residual']:.3f}")
    a1.set(xlabel="commanded rate [deg/s]", ylabel="horizontal residual fraction",
           title="Lagged reversing (0/360 deg angle rule)")
    a1.legend()
    for k, v in c["lag_residual_vs_tau"].items():
        a2.plot(c["lag_tau"], v, "-o", ms=3, label=k)
    a2.plot([TAU], [res["lagged_residual"]], "k*", ms=10)
    a2.set(xlabel="rate-lag time constant tau [s]", ylabel="horizontal residual fraction",
           title="Lagged reversing: residual against tau")
    a2.legend()
    fig.tight_layout()
    out.append(paths.save_figure(fig, "paper_numbers_lagged.png"))
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="The paper's three numbers, from the library.")
    p.add_argument("--fast", action="store_true", help="coarser curves (a few seconds)")
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    res = compute(args.fast)
    res["provenance"] = {"insdesign": __version__, "commit": git_commit() or "unknown",
                         "date": _dt.datetime.now(_dt.timezone.utc).isoformat(
                             timespec="seconds"),
                         "fast": args.fast, "script": "studies/paper_numbers.py"}
    figs = _figures(res)
    res["provenance"]["seconds"] = time.perf_counter() - t0
    path = paths.output("paper_numbers.json")
    with atomic_path(path) as tmp:
        tmp.write_text(dumps(res, indent=2), encoding="utf-8")
    print(f"1. first compensating amplitude (zero of J0): "
          f"{res['compensating_amplitude_deg']:.2f} deg "
          f"(numeric residual {res['compensating_amplitude_numeric_residual']:.1e}); "
          f"swing {2 * res['compensating_amplitude_deg']:.1f} deg < 360: a cable will do")
    print(f"2. lagged uniform law, {res['lagged_rule']}:\n"
          f"   residual {res['lagged_residual']:.4f} = {100 * res['lagged_residual']:.1f} %"
          f" (mean cos {res['lagged_mean_cos']:.4f})")
    print(f"   timer rule instead ({res['lagged_timer_rule']}):\n"
          f"   residual {res['lagged_timer_residual']:.4f} "
          f"(mean cos {res['lagged_timer_mean_cos']:+.4f})")
    print(f"3. mean-rate ratio 4 phi_m / 720 deg = {res['mean_rate_ratio']:.4f} "
          f"({100 * res['mean_rate_reduction']:.1f} % lower; numeric "
          f"{res['mean_rate_ratio_numeric']:.6f})")
    print(f"   J0 curve: numeric averaging within "
          f"{res['curves']['max_abs_difference_to_J0']:.1e} of the closed form")
    print("wrote " + ", ".join(str(f) for f in [path, *figs]))
    return 0


if __name__ == "__main__":
    sys.exit(main())

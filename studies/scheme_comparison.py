"""Study 3: rotation schemes compared, single- and dual-axis.

For each scheme - none, continuous rotation, ideal reversing, lagged reversing (the
paper's real uniform law), the sinusoidal law at the first zero of J0, 4- and 8-position
indexing about the vertical, and the dual-axis 16-position scheme - the study computes

* from :mod:`insdesign.analyses.modulation`: the horizontal and vertical residual fractions of a
  constant sensor bias (eq. 11), the rectified drift per ppm of gyro scale factor and per
  urad of misalignment, the mean and peak rates and the swing (cable or slip rings);
* from :mod:`insdesign.models.turntable`: the peak torque on the default turntable;
* from the linear error model (:func:`insdesign.models.error_model.constant_error_response`):
  the horizontal position error of a stationary IMU at 55 deg after the mission, for a
  0.01 deg/h bias on both horizontal gyros, and for 0.01 deg/h on every gyro (which only
  a dual-axis scheme can cancel).

Writes ``scheme_comparison.json`` (every number, SI, with units), ``scheme_comparison.csv``
and ``scheme_comparison.pdf`` (figure) through :func:`studies.paths.output`.

Usage: ``python studies/scheme_comparison.py [--fast]``. The whole study takes a few
seconds, so ``--fast`` (the flag that CI passes to every study) changes only the output
step of the curves (60 s instead of 10 s); the numbers are the same.
"""

from __future__ import annotations

import argparse
import csv
import io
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

from insdesign.analyses.modulation import J0_ZERO, analyze, modulation_metrics  # noqa: E402
from insdesign.core.files import dumps, write_text_atomic  # noqa: E402
from insdesign.design import load_design  # noqa: E402
from insdesign.models import rotation as R  # noqa: E402
from insdesign.models.error_model import constant_error_response  # noqa: E402
from insdesign.models.trajectory import build_trajectory  # noqa: E402
from insdesign.models.turntable import Turntable  # noqa: E402
from insdesign.models.turntable_load import turntable_load  # noqa: E402

DEG = math.pi / 180.0
DEG_H = DEG / 3600.0
LAT = 55.0 * DEG
RATE = 6.0 * DEG          # the paper's uniform-law rate [rad/s]
BIAS = 0.01 * DEG_H       # gyro bias of the error cases [rad/s]


def schemes() -> list[tuple[str, str, R.RotationLaw]]:
    """(name, axes kind, law) of every scheme compared."""
    zero = J0_ZERO
    return [
        ("none", "-", R.NoRotation()),
        ("continuous", "single", R.Continuous(RATE, "z")),
        ("ideal reversing", "single", R.Reversing(RATE, 2 * math.pi, "z")),
        ("lagged reversing", "single",
         R.LaggedReversing(RATE, 2 * math.pi, 10.0, "angle", None, "z")),
        ("sinusoidal at the J0 zero", "single", R.Sinusoidal(zero, 120.0, "z")),
        ("4-position", "single",
         R.Indexing(R.scheme_positions("4-position", 60.0, 5.0), scheme="4-position")),
        ("8-position", "single",
         R.Indexing(R.scheme_positions("8-position", 60.0, 5.0), scheme="8-position")),
        ("8-position-dual", "dual",
         R.Indexing(R.scheme_positions("8-position-dual", 60.0, 5.0),
                    scheme="8-position-dual")),
        ("16-position", "dual",
         R.Indexing(R.scheme_positions("16-position", 60.0, 5.0), scheme="16-position")),
        ("16-position, 600 s dwell", "dual",
         R.Indexing(R.scheme_positions("16-position", 600.0, 5.0), scheme="16-position")),
    ]


def run(fast: bool = False) -> dict:
    t0 = time.perf_counter()
    duration = 3 * 3600.0
    t = np.arange(0.0, duration + 0.5, 1.0)
    every = 60 if fast else 10
    design = load_design(None, ['turntable.angle_range="unlimited"'])
    table = Turntable.from_design(design)
    rows, curves = [], {}
    flight = load_design(None, ['turntable.angle_range="unlimited"'])
    route = build_trajectory(flight)
    for name, kind, law in schemes():
        m = analyze(law)
        met = (modulation_metrics(law, LAT, 0.0, flight, route)
               if math.isfinite(law.period) else None)
        load = turntable_load(law, table)
        hor = constant_error_response(t, law, lat=LAT, gyro_bias_s=(BIAS, BIAS, 0.0))
        allg = constant_error_response(t, law, lat=LAT, gyro_bias_s=(BIAS, BIAS, BIAS))
        h_hor = np.hypot(hor.position_error_n[:, 0], hor.position_error_n[:, 1])
        h_all = np.hypot(allg.position_error_n[:, 0], allg.position_error_n[:, 1])
        curves[name] = (h_hor[::every], h_all[::every])
        rows.append({
            "scheme": name, "axes": kind, "law": law.describe(),
            "period": law.period,
            "horizontal_residual_fraction": m.horizontal_residual_fraction,
            "vertical_residual_fraction": m.vertical_residual_fraction,
            "scale_factor_rectified_drift_per_ppm": m.scale_factor_horizontal * 1e-6,
            "misalignment_rectified_drift_per_urad": m.misalignment_horizontal * 1e-6,
            "mean_rate": float(np.max(m.mean_rate)), "peak_rate": float(np.max(m.peak_rate)),
            "swing": float(np.max(m.swing_span)), "needs_slip_rings": m.needs_slip_rings,
            "peak_torque": max(load.margin("torque", a).peak for a in law.axes),
            "final_error_horizontal_bias": float(h_hor[-1]),
            "final_error_all_gyro_bias": float(h_all[-1]),
            # beyond the mean residual (insdesign.analyses.modulation.modulation_metrics)
            "resonances": [] if met is None else [
                f"{r.band}: harmonic {r.harmonic} ({r.period:.0f} s), "
                f"{100 * r.detuning:+.1f}%, amplitude {r.amplitude:.2f}"
                for r in met.resonances],
            "cycle_offset": math.nan if met is None else met.offset_horizontal,
            "cycle_residual_in_flight": math.nan if met is None else met.cycle_residual,
        })
    units = {"period": "s", "horizontal_residual_fraction": "1",
             "vertical_residual_fraction": "1",
             "scale_factor_rectified_drift_per_ppm": "rad/s",
             "misalignment_rectified_drift_per_urad": "rad/s", "mean_rate": "rad/s",
             "peak_rate": "rad/s", "swing": "rad", "peak_torque": "N*m",
             "final_error_horizontal_bias": "m", "final_error_all_gyro_bias": "m",
             "cycle_offset": "s", "cycle_residual_in_flight": "1"}
    data = {"study": "scheme_comparison", "fast": fast,
            "settings": {"latitude": LAT, "duration": duration, "step": 1.0,
                         "gyro_bias": BIAS, "uniform_rate": RATE, "lag_tau": 10.0,
                         "reversal": "angle", "indexing_dwell": 60.0,
                         "indexing_rotate_time": 5.0, "sinusoid_period": 120.0,
                         "turntable": "default design, slip rings",
                         "units": {"latitude": "rad", "duration": "s", "step": "s",
                                   "gyro_bias": "rad/s", "uniform_rate": "rad/s",
                                   "lag_tau": "s", "indexing_dwell": "s",
                                   "indexing_rotate_time": "s", "sinusoid_period": "s"}},
            "schemes": rows, "units": units, "seed": None,
            "note": "deterministic: no random draws",
            "wall_time": time.perf_counter() - t0}

    write_text_atomic(paths.output("scheme_comparison.json"), dumps(data, indent=1))
    buf = io.StringIO()
    cols = ["scheme", "axes", "horizontal_residual_fraction", "vertical_residual_fraction",
            "mean_rate_deg_s", "peak_rate_deg_s", "swing_deg", "peak_torque_N_m",
            "final_error_horizontal_bias_m", "final_error_all_gyro_bias_m"]
    w = csv.writer(buf)
    w.writerow(cols)
    for r in rows:
        w.writerow([r["scheme"], r["axes"], f"{r['horizontal_residual_fraction']:.6g}",
                    f"{r['vertical_residual_fraction']:.6g}", f"{r['mean_rate'] / DEG:.6g}",
                    f"{r['peak_rate'] / DEG:.6g}",
                    "inf" if not math.isfinite(r["swing"]) else f"{r['swing'] / DEG:.6g}",
                    f"{r['peak_torque']:.6g}", f"{r['final_error_horizontal_bias']:.6g}",
                    f"{r['final_error_all_gyro_bias']:.6g}"])
    write_text_atomic(paths.output("scheme_comparison.csv"), buf.getvalue())

    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    for name, (h_hor, h_all) in curves.items():
        axs[0].plot(t[::every] / 3600, h_hor / 1852, label=name)
        axs[1].plot(t[::every] / 3600, h_all / 1852, label=name)
    axs[0].set_title("0.01 deg/h on both horizontal gyros")
    axs[1].set_title("0.01 deg/h on every gyro")
    for ax in axs:
        ax.set_xlabel("time [h]")
        ax.set_yscale("symlog", linthresh=1e-3)
        ax.grid(alpha=0.4)
    axs[0].set_ylabel("horizontal position error [nmi]")
    axs[1].legend(fontsize=7, loc="upper left")
    fig.suptitle("Rotation schemes, stationary IMU at 55 deg, linear model (5)-(7)")
    fig.tight_layout()
    paths.save_figure(fig, "scheme_comparison.pdf")
    return data


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--fast", action="store_true", help="coarser curves (CI); same numbers")
    args = p.parse_args(argv)
    data = run(args.fast)
    print(f"# scheme comparison, stationary at 55 deg, {data['settings']['duration'] / 3600:g} h"
          f" ({data['wall_time']:.1f} s)")
    print(f"{'scheme':<27}{'hor.resid':>10}{'vert.resid':>11}{'mean rate':>11}{'swing':>9}"
          f"{'torque':>9}{'err hor.bias':>14}{'err all gyros':>15}")
    print(f"{'':<27}{'[-]':>10}{'[-]':>11}{'[deg/s]':>11}{'[deg]':>9}{'[N*m]':>9}"
          f"{'[m]':>14}{'[m]':>15}")
    for r in data["schemes"]:
        sw = "inf" if not math.isfinite(r["swing"]) else f"{r['swing'] / DEG:.1f}"
        print(f"{r['scheme']:<27}{r['horizontal_residual_fraction']:10.3g}"
              f"{r['vertical_residual_fraction']:11.3g}{r['mean_rate'] / DEG:11.3g}{sw:>9}"
              f"{r['peak_torque']:9.3g}{r['final_error_horizontal_bias']:14.4g}"
              f"{r['final_error_all_gyro_bias']:15.4g}")
    print("# beyond the mean residual: cycle-mean offset [s], largest residual over a cycle "
          "of the default flight, resonance warnings")
    for r in data["schemes"]:
        print(f"{r['scheme']:<27}{r['cycle_offset']:10.4g}{r['cycle_residual_in_flight']:11.3g}"
              f"  {'; '.join(r['resonances']) or '-'}")
    print(f"# wrote {paths.output('scheme_comparison.json')}, .csv, .pdf")
    return 0


if __name__ == "__main__":
    sys.exit(main())

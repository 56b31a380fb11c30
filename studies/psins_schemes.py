"""Study: the published PSINS rotation schemes, reproduced, and the Schuler-period trap.

The set-up of PSINS' ``demos/test_RSINS_2_axis.m`` and ``demos/test_RSINS_1_axis.m``
(Gongmin Yan, github WangShanpeng/PSINS): a gyro bias of 0.01 deg/h and an accelerometer
bias of 100 ug on every axis, nothing else, at 34 deg latitude, 24 h at rest, the vertical
channel held (PSINS' ``rsinsst`` resets height and vertical velocity each step:
``analysis.vertical_channel = "none"``), navigation started from the truth
(``alignment.mode = "perfect"``), 10 Hz IMU (``ts = 0.1 s``).

PSINS turns its block about its own y and z; this package's outer axis is the body x. The
frames are matched by a quarter turn about the vertical (:func:`insdesign.models.rotation.
indexing._gimbal_rows`): the body faces west (``mission.heading = 270 deg``) so that the
outer axis points north, as PSINS' y does, and the deterministic biases ``(e, e, e)`` on
PSINS' block axes are ``(e, -e, e)`` on this package's.

For each scheme (``psins-16``, the demo's "improved-16" ordering; ``psins-16-original``,
its table before the reordering; ``psins-1axis-4``; the package's own ``16-position`` at
the PSINS timing; no rotation; and ``psins-16`` stretched to 4 and compressed to 0.25
Schuler periods) the study gives the peak and 24-h horizontal error, as the
covariance sigma of random biases of that size and as the error of the deterministic
biases (the ``nominal`` scenario of the nonlinear simulation, the PSINS experiment).

Then the Schuler trap: the ``psins-16`` sequence stretched (every rotate time and dwell
times one factor) over cycle lengths ``P`` from 0.25 to 4.5 Schuler periods, with the
24-h peak horizontal sigma, against the warning of :func:`insdesign.analyses.modulation.
schuler_cycle_resonances` (the criterion is derived there): near each whole number of
Schuler periods the cycle lengths whose error exceeds half the resonance's peak, and
the warned ones.

Writes ``psins_schemes.json`` (every number, SI, with units), ``psins_schemes.csv`` (the
scheme table) and ``psins_schemes.pdf`` (the sweep).

Usage: ``python studies/psins_schemes.py [--fast]``; ``--fast`` (what CI runs) sweeps 14
cycle lengths around 2 and 4 Schuler periods instead of 86 over 0.25-4.5, and simulates
the nonlinear cases at a 5 Hz IMU, not 10 Hz.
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

from insdesign.analyses.covariance import covariance_analysis  # noqa: E402
from insdesign.analyses.modulation import modulation_metrics, schuler_cycle_warnings  # noqa: E402
from insdesign.analyses.simulation import simulate  # noqa: E402
from insdesign.core import earth  # noqa: E402
from insdesign.core.files import dumps, write_text_atomic  # noqa: E402
from insdesign.design import load_design  # noqa: E402
from insdesign.models.rotation import NoRotation, scheme_law  # noqa: E402

DEG = math.pi / 180.0
LAT = 34.0 * DEG

#: The PSINS set-up as design overrides (see the module docstring).
SETUP = [
    "mission.profile=stationary", "mission.latitude=34 deg", "mission.longitude=0 deg",
    "mission.altitude=0 m", "mission.duration=24 h", "mission.segments=[]",
    "mission.heading=270 deg", "mission.name=psins-setup",
    "imu.grade=medium-accuracy", "imu.rate=10 Hz",
    'imu.gyro.bias=["0.01 deg/h", "-0.01 deg/h", "0.01 deg/h"]',
    'imu.accel.bias=["100 ug", "-100 ug", "100 ug"]',
    "imu.gyro.bias_instability=0 deg/h", "imu.gyro.arw=0 deg/sqrt(h)",
    "imu.gyro.scale_factor=0 ppm", "imu.gyro.scale_factor_asymmetry=0 ppm",
    "imu.gyro.misalignment=0 arcsec", "imu.accel.bias_instability=0 ug",
    "imu.accel.vrw=0 m/s/sqrt(h)", "imu.accel.scale_factor=0 ppm",
    "imu.accel.misalignment=0 arcsec", "imu.angle_sensor.bias=0 arcsec",
    "imu.angle_sensor.noise=0 arcsec",
    "rotation.law=indexing", "rotation.scheme=psins-16",
    "turntable.angle_range=unlimited", "turntable.max_rate=60 deg/s",
    "turntable.max_torque=10 N*m",
    "alignment.mode=perfect", "analysis.vertical_channel=none",
    "analysis.error_scenario=nominal", "analysis.covariance_step=1 s",
    "analysis.output_step=60 s",
]

SCHEMES = ("psins-16", "psins-16-original", "psins-1axis-4", "16-position", "none",
           "psins-16 x 4 T_s", "psins-16 x 0.25 T_s")


def design_for(scheme: str, extra=()):
    """The PSINS set-up with ``scheme`` (``none``: no rotation)."""
    scheme = scheme.split(" x ")[0]
    if scheme == "none":
        return load_design(None, SETUP + ["rotation.law=none"] + list(extra))
    return load_design(None, SETUP + [f"rotation.scheme={scheme}"] + list(extra))


def law_for(scheme: str):
    """The law of a scheme at the PSINS timing (the package's own 16-position takes the
    psins-16 rotate time and dwell, with its cycloidal turns)."""
    if scheme == "none":
        return NoRotation()
    if " x " in scheme:                 # psins-16 stretched to a number of Schuler periods
        m = float(scheme.split(" x ")[1].split()[0])
        return stretched(m * float(earth.schuler_period(LAT))
                         / float(scheme_law("psins-16").period))
    if scheme == "16-position":
        return scheme_law("16-position", 315.6, 315.6)
    return scheme_law(scheme)


def horizontal_sigma(cov) -> np.ndarray:
    """Horizontal position sigma [m] over time of a CovarianceResult."""
    return np.hypot(cov.sigma_of("dE"), cov.sigma_of("dN"))


def scheme_table(rate: float) -> list[dict]:
    """One row per scheme: peak and 24-h horizontal error, covariance and nominal."""
    rows = []
    for name in SCHEMES:
        d = design_for(name)
        law = law_for(name)
        cov = covariance_analysis(d, law=law)
        hs = horizontal_sigma(cov)
        sim = simulate(d, law=law, rate=rate)
        he = np.asarray(sim.horizontal_error, float)
        P = float(law.period)
        warned = (math.isfinite(P) and
                  bool(schuler_cycle_warnings(modulation_metrics(law, LAT, design=d))))
        rows.append({"scheme": name, "period": P, "schuler_warning": warned,
                     "period_over_schuler": P / float(earth.schuler_period(LAT)),
                     "covariance_peak": float(hs.max()), "covariance_24h": float(hs[-1]),
                     "nominal_peak": float(he.max()), "nominal_24h": float(he[-1]),
                     "law": law.describe()})
    return rows


def stretched(factor: float):
    """The psins-16 sequence with every rotate time and dwell times ``factor``."""
    base = scheme_law("psins-16")
    return scheme_law("psins-16", factor * base.positions[0]["dwell"],
                      factor * base.positions[0]["rotate_time"])


def schuler_sweep(ratios) -> dict:
    """24-h peak horizontal sigma of the stretched psins-16 at cycle lengths ``ratios``
    (P / T_s), and whether the Schuler-cycle warning fires at each."""
    Ts = float(earth.schuler_period(LAT))
    P0 = float(scheme_law("psins-16").period)
    ratios = np.asarray(ratios, float)
    d = design_for("psins-16")
    peak, final, warn = [], [], []
    for r in ratios:
        law = stretched(r * Ts / P0)
        hs = horizontal_sigma(covariance_analysis(d, law=law))
        peak.append(float(hs.max()))
        final.append(float(hs[-1]))
        m = modulation_metrics(law, LAT, duration=86400.0)
        warn.append(bool(schuler_cycle_warnings(m)))
    return {"period_over_schuler": ratios, "peak": np.array(peak), "final": np.array(final),
            "warning": warn, "schuler_period": Ts}


def half_height_bands(sweep: dict) -> list[dict]:
    """For each whole number m of Schuler periods in the sweep, the cycle lengths whose
    error is at least half the largest within m +- 0.5 (the resonance's half height),
    with the warned ones."""
    x, y, w = (np.asarray(sweep["period_over_schuler"]), np.asarray(sweep["peak"]),
               np.asarray(sweep["warning"]))
    out = []
    for m in range(1, int(x.max() + 0.5) + 1):
        near = np.abs(x - m) < 0.5
        if not near.any():
            continue
        big = near & (y >= 0.5 * y[near].max())
        out.append({"m": m, "large": x[big].tolist(), "warned": x[near & w].tolist()})
    return out


def figure(sweep: dict, rows: list[dict]):
    fig, ax = plt.subplots(figsize=(7.5, 4.0))
    x = sweep["period_over_schuler"]
    ax.semilogy(x, sweep["peak"], "o-", label="peak horizontal sigma, 24 h")
    w = np.array(sweep["warning"])
    ax.semilogy(x[w], sweep["peak"][w], "rs", mfc="none", ms=10,
                label="Schuler-cycle warning")
    for r in rows:
        if r["scheme"] == "psins-16":
            ax.axvline(r["period_over_schuler"], color="0.6", ls="--",
                       label="psins-16 as published")
    ax.set_xlabel("cycle length P / Schuler period [1]")
    ax.set_ylabel("horizontal sigma [m]")
    ax.set_title("psins-16 sequence stretched: 0.01 deg/h, 100 ug, 34 deg, 24 h at rest")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fast", action="store_true", help="fewer sweep points, 5 Hz IMU")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    rate = 5.0 if args.fast else 10.0
    rows = scheme_table(rate)
    if args.fast:          # around 2 and 4 Schuler periods, 0.05 apart
        ratios = [m + 0.05 * j for m in (2, 4) for j in range(-3, 4)]
    else:
        ratios = np.round(np.arange(0.25, 4.5001, 0.05), 10)
    sweep = schuler_sweep(ratios)
    sweep["half_height_bands"] = half_height_bands(sweep)
    print("scheme                P/T_s   cov peak [m]  cov 24 h [m]  nominal peak [m]  "
          "nominal 24 h [m]  Schuler-cycle warning")
    for r in rows:
        print(f"{r['scheme']:20s} {r['period_over_schuler']:6.3f} {r['covariance_peak']:13.1f} "
              f"{r['covariance_24h']:13.1f} {r['nominal_peak']:17.1f} {r['nominal_24h']:17.1f}"
              f"  {'yes' if r['schuler_warning'] else 'no'}")
    print("\npsins-16 stretched: P/T_s, peak sigma [m], warning")
    for x, p, w in zip(sweep["period_over_schuler"], sweep["peak"], sweep["warning"]):
        print(f"  {x:6.3f} {p:12.1f}  {'WARNING' if w else ''}")
    for b in sweep["half_height_bands"]:
        print(f"  near {b['m']} T_s: error above half its peak at P/T_s "
              f"{', '.join(f'{v:.2f}' for v in b['large'])}; warned at "
              f"{', '.join(f'{v:.2f}' for v in b['warned']) or 'none'}")
    out = {"setup": SETUP, "imu_rate": rate, "schemes": rows, "sweep": sweep,
           "wall_time": time.perf_counter() - t0,
           "units": {"period": "s", "period_over_schuler": "1", "covariance_peak": "m",
                     "covariance_24h": "m", "nominal_peak": "m", "nominal_24h": "m",
                     "schuler_warning": "1",
                     "imu_rate": "Hz", "wall_time": "s",
                     "sweep": {"period_over_schuler": "1", "peak": "m", "final": "m",
                               "warning": "1", "schuler_period": "s",
                               "half_height_bands": {"m": "1", "large": "1",
                                                     "warned": "1"}}}}
    write_text_atomic(paths.output("psins_schemes.json"), dumps(out))
    buf = io.StringIO()
    wr = csv.DictWriter(buf, fieldnames=list(rows[0]))
    wr.writeheader()
    wr.writerows(rows)
    write_text_atomic(paths.output("psins_schemes.csv"), buf.getvalue())
    paths.save_figure(figure(sweep, rows), "psins_schemes.pdf")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Study 2: the paper's figures 1 and 2, error-growth ratio against the amplitude phi_m.

A stationary IMU at 55 deg latitude, with a constant 0.01 deg/h bias on both horizontal
gyros, turns about the vertical by the sinusoidal law (12), ``phi_m sin(2 pi t / T)``,
T = 120 s, for the paper's 3-hour flight. The *growth* of the latitude (north) and
longitude (east) position errors is the least-squares slope of a straight line fitted
over the mission; the figures plot the ratio of the growth with rotation to that without,
against phi_m, from two independent paths:

* the linear error model (5)-(7), :func:`growth_ratio_vs_amplitude` here, on the engine
  of :mod:`insdesign.models.error_model` (every amplitude from 0 to 180 deg, 1 deg apart;
  ``--fast``: 5 deg apart);
* the nonlinear SINS (1)-(4), :func:`insdesign.analyses.simulation.simulate`, at a few amplitudes
  (``--fast``: six amplitudes, IMU at 10 Hz instead of 100 Hz).

|J0(phi_m)| (eq. 13) is overlaid; it reaches zero at the first zero of J0, 137.79 deg,
where the growth ratio vanishes. The zero of each curve is located by linear
interpolation of the signed ratio between the grid amplitudes that bracket it.

Writes ``fig12_growth_ratio.json`` (every number, SI, with units), ``.csv`` and ``.pdf``.

Usage: ``python studies/fig12_growth_ratio.py [--fast]``.
"""

from __future__ import annotations

import argparse
import io
import math
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import matplotlib  # noqa: E402
import paths  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from scipy.special import j0  # noqa: E402

from insdesign.analyses.modulation import J0_ZERO  # noqa: E402
from insdesign.core.errors import ArgumentError  # noqa: E402
from insdesign.core.files import dumps, write_text_atomic  # noqa: E402
from insdesign.models.error_model import ErrorStateLayout, discretize, fitted_slope, propagate
from insdesign.models.rotation import NoRotation, Sinusoidal  # noqa: E402
from insdesign.models.trajectory import stationary_trajectory  # noqa: E402

DEG = math.pi / 180.0
LAT = 55.0 * DEG
PERIOD = 120.0
BIAS = 0.01 * DEG / 3600.0     # 0.01 deg/h [rad/s]


@dataclass
class GrowthRatioResult:
    """Result of :func:`growth_ratio_vs_amplitude`.

    Attributes
    ----------
    amplitudes : ndarray (A,)
        ``phi_m`` [rad].
    ratio_lat, ratio_lon : ndarray (A,)
        Signed ratio of the latitude (north, ``dN``) and longitude (east, ``dE``) error
        growth with rotation to that without (the paper's figures 1 and 2 plot the
        magnitude).
    growth_lat, growth_lon : ndarray (A,)
        The growths [m/s] (least-squares slopes over the mission).
    growth_lat_ref, growth_lon_ref : float
        The growths without rotation [m/s].
    j0 : ndarray (A,)
        ``J0(phi_m)``, the prediction of eq. (13).
    t : ndarray
        Time grid [s]; ``position_error_n`` (A, N+1, 2) holds ``dE, dN`` [m].
    settings : dict
        The inputs, SI.
    """

    amplitudes: np.ndarray
    ratio_lat: np.ndarray
    ratio_lon: np.ndarray
    growth_lat: np.ndarray
    growth_lon: np.ndarray
    growth_lat_ref: float
    growth_lon_ref: float
    j0: np.ndarray
    t: np.ndarray
    position_error_n: np.ndarray
    settings: dict


def growth_ratio_vs_amplitude(amplitudes, *, period: float = PERIOD, lat: float = LAT,
                              alt: float = 0.0, duration: float = 3 * 3600.0,
                              step: float = 1.0, gyro_bias_s=None,
                              accel_bias_s=(0.0, 0.0, 0.0), heading: float = 0.0,
                              axis: str = "z", vertical: str = "baro-damped"
                              ) -> GrowthRatioResult:
    """The paper's figures 1-2 from the linear model: error growth ratio against ``phi_m``.

    A stationary IMU at ``lat`` with constant sensor-frame errors turns by the sinusoidal
    law (12) ``phi_m sin(2 pi t / T)`` about ``axis``. For each amplitude the *growth* of
    the latitude (north, ``dN``) and longitude (east, ``dE``) position error is the
    least-squares slope of a straight line fitted over the whole mission. The slope is a
    linear functional of the error history and the model is linear, so the ratio to the
    non-rotating growth isolates the mean (secular) part of the modulated bias; by (13)
    it is ``J0(phi_m)``, up to the small ripple and start-up transient of the periodic part.

    Built on the engine: :func:`insdesign.models.error_model.discretize` gives each law's step
    matrices (stationary and periodic, so one period of ``T / step`` steps holds every
    distinct step, as in the engine's own periodic compaction), and
    :func:`insdesign.models.error_model.propagate` runs all amplitudes at once.

    Parameters
    ----------
    amplitudes : array_like (A,)
        ``phi_m`` [rad].
    period : float
        ``T`` [s], a whole number of steps.
    lat, alt : float
        [rad], [m].
    duration, step : float
        Mission length and step [s].
    gyro_bias_s : array_like (3,), optional
        Constant gyro errors [rad/s] in the sensor frame; default 0.01 deg/h on both
        horizontal gyros.
    accel_bias_s : array_like (3,)
        [m/s^2].
    heading : float
        Body heading [rad].
    axis : {'z', 'x'}
        Turntable axis.
    vertical : {'baro-damped', 'free', 'none'}

    Returns
    -------
    GrowthRatioResult
    """
    amps = np.atleast_1d(np.asarray(amplitudes, float))
    r_g = np.asarray((BIAS, BIAS, 0.0) if gyro_bias_s is None else gyro_bias_s, float)
    r_a = np.asarray(accel_bias_s, float)
    u = np.concatenate([r_a, r_g])
    n_steps = int(round(duration / step))
    t = np.arange(n_steps + 1) * step
    q = period / step
    if not (abs(q - round(q)) < 1e-9 * max(q, 1.0) and round(q) >= 1):
        raise ArgumentError(f"period = {period:g} s must be a whole number of steps of "
                            f"{step:g} s")
    P = min(int(round(q)), n_steps)
    layout = ErrorStateLayout(terms=(), vertical=vertical)
    traj = stationary_trajectory(lat, alt, duration, heading)
    laws = [NoRotation(axis)] + [Sinusoidal(a, period, axis) for a in amps]
    drive = np.empty((P, len(laws), layout.n_nav))       # Gam_k u over one period
    for i, law in enumerate(laws):
        disc = discretize(t[:P + 1], law, traj, layout=layout, attitude=False)
        drive[:, i] = (disc.Gam @ u)[disc.index]
    pos = propagate(disc.A, drive, np.zeros((len(laws), layout.n_nav)),
                    np.arange(n_steps) % P, record=[layout.index("dE"), layout.index("dN")])
    pos = np.moveaxis(pos, 0, 1)                                       # (1 + A, N+1, 2)
    slope = fitted_slope(t, pos, axis=1)                               # (1 + A, 2)
    ref = slope[0]
    return GrowthRatioResult(
        amps, slope[1:, 1] / ref[1], slope[1:, 0] / ref[0], slope[1:, 1], slope[1:, 0],
        float(ref[1]), float(ref[0]), j0(amps), t, pos[1:],
        {"period_s": period, "lat_rad": lat, "alt_m": alt, "duration_s": duration,
         "step_s": step, "gyro_bias_s_rad_s": r_g.tolist(),
         "accel_bias_s_m_s2": r_a.tolist(), "heading_rad": heading, "axis": axis,
         "vertical": vertical, "growth": "least-squares slope over the mission"})


def zero_crossing(amp: np.ndarray, ratio: np.ndarray) -> float | None:
    """First amplitude [rad] where the signed ``ratio`` changes sign (linear interpolation)."""
    r = np.asarray(ratio, float)
    idx = np.nonzero(np.sign(r[:-1]) * np.sign(r[1:]) <= 0)[0]
    if idx.size == 0:
        return None
    i = int(idx[0])
    if r[i] == r[i + 1]:
        return float(amp[i])
    return float(amp[i] + (amp[i + 1] - amp[i]) * r[i] / (r[i] - r[i + 1]))


def linear(amps: np.ndarray, duration: float) -> dict:
    r = growth_ratio_vs_amplitude(amps, period=PERIOD, lat=LAT, duration=duration,
                                  gyro_bias_s=(BIAS, BIAS, 0.0))
    return {"amplitude": r.amplitudes, "ratio_lat": r.ratio_lat, "ratio_lon": r.ratio_lon,
            "growth_lat": r.growth_lat, "growth_lon": r.growth_lon,
            "growth_lat_ref": r.growth_lat_ref, "growth_lon_ref": r.growth_lon_ref,
            "zero_lat": zero_crossing(r.amplitudes, r.ratio_lat),
            "zero_lon": zero_crossing(r.amplitudes, r.ratio_lon),
            "max_abs_dev_from_abs_j0": float(max(
                np.max(np.abs(np.abs(r.ratio_lat) - np.abs(r.j0))),
                np.max(np.abs(np.abs(r.ratio_lon) - np.abs(r.j0)))))}


def nonlinear(amps: np.ndarray, duration: float, rate: float) -> dict:
    """Growth ratios from the nonlinear simulation (1)-(4), constant horizontal gyro bias."""
    from insdesign.analyses.simulation import simulate
    from insdesign.api import load_design
    from insdesign.models.imu.errors import ImuErrors
    from insdesign.models.rotation import NoRotation, Sinusoidal
    d = load_design(None, ["mission.profile=stationary", "mission.segments=[]",
                           f'mission.duration="{duration:.0f} s"', 'mission.latitude="55 deg"',
                           'mission.altitude="0 m"', 'mission.heading="0 deg"',
                           'turntable.angle_range="unlimited"',
                           "analysis.vertical_channel=baro-damped",
                           'analysis.output_step="10 s"'])
    err = ImuErrors(gyro_bias=(BIAS, BIAS, 0.0))

    def growth(law):
        res = simulate(d, errors=err, law=law, rate=rate)
        return fitted_slope(res.t, res.position_error_n[:, :2], axis=0)   # (dE, dN)

    ref = growth(NoRotation("z"))
    out = np.array([growth(Sinusoidal(a, PERIOD, "z")) / ref for a in amps])
    return {"amplitude": amps, "ratio_lon": out[:, 0], "ratio_lat": out[:, 1],
            "growth_lat_ref": float(ref[1]), "growth_lon_ref": float(ref[0]),
            "zero_lat": zero_crossing(amps, out[:, 1]),
            "zero_lon": zero_crossing(amps, out[:, 0]), "imu_rate": rate,
            "max_abs_dev_from_abs_j0": float(max(np.max(np.abs(np.abs(out[:, 1]) - np.abs(j0(amps)))),
                                                 np.max(np.abs(np.abs(out[:, 0]) - np.abs(j0(amps))))))}


def run(fast: bool = False) -> dict:
    t0 = time.perf_counter()
    duration = 3 * 3600.0
    step_deg = 5.0 if fast else 1.0
    amps = np.arange(0.0, 180.0 + 1e-9, step_deg) * DEG
    lin = linear(amps, duration)
    nl_amps = (np.array([0.0, 90.0, 130.0, 137.79, 145.0, 180.0]) if fast else
               np.array([0.0, 30, 60, 90, 120, 130, 135, 137.79, 140, 145, 150, 180])) * DEG
    nl_duration = duration
    nl_rate = 10.0 if fast else 100.0
    nl = nonlinear(nl_amps, nl_duration, nl_rate)
    nl["duration"] = nl_duration
    j0_zero = J0_ZERO
    data = {
        "study": "fig12_growth_ratio", "fast": fast, "seed": None,
        "note": "deterministic: constant biases, no random draws",
        "settings": {"latitude": LAT, "period": PERIOD, "duration": duration,
                     "gyro_bias_x": BIAS, "gyro_bias_y": BIAS, "gyro_bias_z": 0.0,
                     "growth": "least-squares slope of the position error over the mission",
                     "zero": "linear interpolation of the signed ratio"},
        "j0_first_zero": j0_zero,
        "linear": lin, "nonlinear": nl,
        "units": {"latitude": "rad", "period": "s", "duration": "s", "gyro_bias_*": "rad/s",
                  "amplitude": "rad", "ratio_*": "1", "growth_*": "m/s", "zero_*": "rad",
                  "j0_first_zero": "rad", "max_abs_dev_from_abs_j0": "1",
                  "imu_rate": "Hz"},
    }
    data["wall_time"] = time.perf_counter() - t0
    write_text_atomic(paths.output("fig12_growth_ratio.json"), dumps(data, indent=1))

    buf = io.StringIO()
    buf.write("amplitude_deg,ratio_lat_linear,ratio_lon_linear,abs_j0\n")
    for a, rl, ro in zip(lin["amplitude"], lin["ratio_lat"], lin["ratio_lon"]):
        buf.write(f"{a / DEG:.6g},{rl:.8g},{ro:.8g},{abs(j0(a)):.8g}\n")
    write_text_atomic(paths.output("fig12_growth_ratio.csv"), buf.getvalue())

    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    a_fine = np.linspace(0, 180, 721) * DEG
    for ax, comp, title in ((axs[0], "lat", "Fig. 1: latitude error"),
                            (axs[1], "lon", "Fig. 2: longitude error")):
        ax.plot(a_fine / DEG, np.abs(j0(a_fine)), "k:", label="|J0(phi_m)|, eq. (13)")
        ax.plot(lin["amplitude"] / DEG, np.abs(lin[f"ratio_{comp}"]), "-",
                label="linear model (5)-(7)")
        ax.plot(nl["amplitude"] / DEG, np.abs(nl[f"ratio_{comp}"]), "o", mfc="none",
                label=f"nonlinear SINS (1)-(4), {nl['duration'] / 3600:g} h, "
                      f"{nl['imu_rate']:g} Hz")
        ax.axvline(j0_zero / DEG, color="r", lw=0.8, ls="--",
                   label=f"J0 zero {j0_zero / DEG:.2f} deg")
        ax.set_title(title)
        ax.set_xlabel("amplitude phi_m [deg]")
        ax.grid(alpha=0.4)
    axs[0].set_ylabel("growth ratio, with rotation / without [-]")
    axs[1].legend(fontsize=8)
    fig.suptitle("Error-growth ratio against amplitude, stationary at 55 deg, "
                 "0.01 deg/h horizontal gyro bias, 3 h", fontsize=9)
    fig.tight_layout()
    paths.save_figure(fig, "fig12_growth_ratio.pdf")
    return data


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--fast", action="store_true", help="coarser sweeps (CI)")
    args = p.parse_args(argv)
    try:
        data = run(args.fast)
    except Exception as exc:  # a study should say what failed, in one line
        traceback.print_exc()
        print(f"fig12_growth_ratio: failed: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    lin, nl = data["linear"], data["nonlinear"]
    z = data["j0_first_zero"] / DEG
    print(f"# figures 1-2: growth ratio vs phi_m ({data['wall_time']:.1f} s)")
    print(f"J0 first zero                         {z:9.4f} deg")
    print(f"linear model: latitude ratio zero at  {lin['zero_lat'] / DEG:9.4f} deg")
    print(f"linear model: longitude ratio zero at {lin['zero_lon'] / DEG:9.4f} deg")
    print(f"linear model: max | |ratio| - |J0| |  {lin['max_abs_dev_from_abs_j0']:9.4f}")
    for comp in ("lat", "lon"):
        zz = nl[f"zero_{comp}"]
        print(f"nonlinear: {comp} ratio zero at         "
              + (f"{zz / DEG:9.4f} deg" if zz is not None else "none in range"))
    print(f"nonlinear: max | |ratio| - |J0| |     {nl['max_abs_dev_from_abs_j0']:9.4f}")
    print(f"{'phi_m [deg]':>12}{'lat (nonlin.)':>15}{'lon (nonlin.)':>15}{'|J0|':>9}")
    for a, rl, ro in zip(nl["amplitude"], nl["ratio_lat"], nl["ratio_lon"]):
        print(f"{a / DEG:12.2f}{abs(rl):15.4f}{abs(ro):15.4f}{abs(j0(a)):9.4f}")
    print(f"# wrote {paths.output('fig12_growth_ratio.json')}, .csv, .pdf")
    return 0


if __name__ == "__main__":
    sys.exit(main())

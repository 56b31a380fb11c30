"""Nonlinear simulation of the SINS with a rotating sensor block (eqs. 1-4): orchestration.

:func:`simulate` flies the design's mission (:mod:`insdesign.models.trajectory`), turns the
block by the design's rotation law (:mod:`insdesign.models.rotation`), synthesises the IMU
increments and injects the sensor errors (:mod:`insdesign.models.imu.errors`), runs the compiled
mechanisation (:mod:`insdesign.models.strapdown`) from the initial errors that the design's
alignment leaves (:func:`initial_errors`; none for a perfect alignment), and compares the
result with the truth at ``analysis.output_step``.

The mission streams through these stages in chunks of :data:`CHUNK_STEPS` IMU steps
(:class:`insdesign.models.imu.synthesis.IncrementStream`,
:class:`insdesign.models.imu.errors.ErrorStream`,
:class:`insdesign.models.strapdown.Mechanizer`), and only the output instants are kept: memory
is O(outputs), whatever the mission's length or IMU rate, and the results do not depend
on the chunk size. The comparison with the truth runs in blocks of
:data:`COMPARE_OUTPUTS` output instants too (30-day stationary mission at 10 Hz and
10-s outputs: a peak resident set of about 284 MB, of which 162 MB are the imports;
``benchmarks/bench_memory.py``).

Error conventions (as in :mod:`insdesign.models.error_model`; all *computed minus true*)
----------------------------------------------------------------------------------------
``position_error_n`` = ``[dE, dN, dU]`` [m] (ENU):
``dE = (lon_c - lon)(N + h) cos lat``, ``dN = (lat_c - lat)(M + h)``, ``dU = h_c - h``.
``velocity_error_n`` [m/s], ENU. ``attitude_error_n`` = ``phi`` [rad] with
``C_ns(computed) = (I + [phi x]) C_ns(true)`` (sensor-block attitude, navigation only);
``body_attitude_error_n`` the same for ``D = A C`` (eq. 3), which also holds the
turntable angle-sensor error; ``heading_error``, ``pitch_error``, ``roll_error`` [rad]
from eq. (4) applied to the computed and true D (heading wrapped to (-pi, pi]).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from insdesign.core import earth
from insdesign.core.errors import ArgumentError, DesignError
from insdesign.core.frames import (
    C_ne_from_position,
    dcm_to_quat,
    euler_from_dcm,
    quat_from_rotvec,
    quat_mult,
    quat_to_dcm,
    quat_to_rotvec,
)
from insdesign.core.tables import TimeSeries
from insdesign.models.imu.errors import ImuErrors
from insdesign.models.imu.synthesis import IncrementStream
from insdesign.models.rotation import C_bs_from_angles, RotationLaw, law_from_design
from insdesign.models.strapdown import Mechanizer
from insdesign.models.trajectory import build_trajectory

#: Names of the output signals of :meth:`SimulationResult.to_timeresponse` (SI: m, m/s,
#: rad).
OUTPUT_NAMES = ("dE", "dN", "dU", "dVE", "dVN", "dVU", "phiE", "phiN", "phiU",
                "dheading", "dpitch", "droll")


@dataclass
class SimulationResult(TimeSeries):
    """Navigation errors of one nonlinear simulation, at the output instants (M).

    A :class:`~insdesign.core.tables.TimeSeries`: ``.to_pandas()`` (indexed by ``t`` [s],
    columns :data:`OUTPUT_NAMES`, SI), ``.export(path)`` (CSV or Parquet),
    ``.to_timeresponse()`` (outputs :data:`OUTPUT_NAMES`) and ``.plot()``.

    Attributes
    ----------
    t : (M,) [s]
    position_error_n : (M, 3) [m], ENU (dE, dN, dU)
    velocity_error_n : (M, 3) [m/s], ENU
    attitude_error_n : (M, 3) [rad], phi of the block attitude ``C_ns``
    body_attitude_error_n : (M, 3) [rad], the same for the aircraft attitude ``D = A C``
    heading_error, pitch_error, roll_error : (M,) [rad], from eq. (4)
    horizontal_error : (M,) [m], ``hypot(dE, dN)``
    lat, lon, alt : (M,) computed position [rad, rad, m]
    alpha : (M,) computed wander angle of eq. (2) [rad] (0 in exact arithmetic)
    seed : int or None
        Seed of the random error draws (None when nothing random was drawn).
    errors : ImuErrors
        The error realisation that was injected.
    info : dict
        Law, trajectory, IMU rate [Hz], vertical channel, design digest, timings [s],
        ``error_scenario`` (``"random"`` or ``"nominal"``), ``initial_alignment`` (the
        alignment mode the initial errors were drawn from: ``"perfect"``, the true
        initial attitude, velocity and position; ``"gyrocompass"`` or ``"given"``; or
        ``"given-errors"`` for errors passed in; worded by
        :func:`insdesign.presentation.simulation.simulation_info`), ``initial_errors``
        (the 9 initial navigation errors, SI) and ``alignment_seed``.
    """

    t: NDArray
    position_error_n: NDArray
    velocity_error_n: NDArray
    attitude_error_n: NDArray
    body_attitude_error_n: NDArray
    heading_error: NDArray
    pitch_error: NDArray
    roll_error: NDArray
    lat: NDArray
    lon: NDArray
    alt: NDArray
    alpha: NDArray
    seed: int | None
    errors: ImuErrors
    info: dict = field(default_factory=dict)

    _sysname = "insdesign.simulate"

    @property
    def horizontal_error(self) -> NDArray:
        return np.hypot(self.position_error_n[:, 0], self.position_error_n[:, 1])

    @property
    def final_horizontal_error(self) -> float:
        """Horizontal position error at the end [m]."""
        return float(self.horizontal_error[-1])

    @property
    def max_horizontal_error(self) -> float:
        """Largest horizontal position error over the run [m]."""
        return float(self.horizontal_error.max())

    def _columns(self) -> tuple[dict[str, NDArray], dict[str, str]]:
        p, v, a = self.position_error_n, self.velocity_error_n, self.attitude_error_n
        cols = {"t": self.t, "dE": p[:, 0], "dN": p[:, 1], "dU": p[:, 2],
                "dVE": v[:, 0], "dVN": v[:, 1], "dVU": v[:, 2],
                "phiE": a[:, 0], "phiN": a[:, 1], "phiU": a[:, 2],
                "dheading": self.heading_error, "dpitch": self.pitch_error,
                "droll": self.roll_error}
        return cols, dict(zip(cols, ["s"] + ["m"] * 3 + ["m/s"] * 3 + ["rad"] * 6))

    def plot(self, axes=None):
        """The navigation errors against time, in display units (m or nmi, m/s, arcsec,
        arcmin or deg; s, min or h): horizontal and vertical position, velocity,
        attitude of the block (phi) and of the aircraft (heading, pitch, roll).

        Parameters
        ----------
        axes : sequence of 5 matplotlib Axes, optional
            Draw on these instead of a new figure.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from insdesign.core.figures import Panel, Series, plot_panels
        p, v, a = self.position_error_n, self.velocity_error_n, self.attitude_error_n
        enu = ("E", "N", "U")
        return plot_panels(self.t, "s", "time", [
            Panel("horizontal position error", "m",
                  [Series("horizontal", self.horizontal_error, {"color": "k"}),
                   Series("dE", p[:, 0]), Series("dN", p[:, 1])]),
            Panel("vertical position error dU", "m", [Series("dU", p[:, 2])]),
            Panel("velocity error", "m/s", [Series(f"dV{c}", v[:, i])
                                            for i, c in enumerate(enu)]),
            Panel("block attitude error phi", "rad", [Series(f"phi{c}", a[:, i])
                                                      for i, c in enumerate(enu)]),
            Panel("aircraft attitude error", "rad", [
                Series("heading", self.heading_error), Series("pitch", self.pitch_error),
                Series("roll", self.roll_error)])],
            title=f"nonlinear SINS simulation: {self.info.get('law', '')}", axes=axes)

    def summary(self) -> dict[str, Any]:
        """Final and maximum errors, seed and units (JSON-ready, SI)."""
        p, v, a = self.position_error_n, self.velocity_error_n, self.attitude_error_n
        return {
            "final_horizontal_error": self.final_horizontal_error,
            "max_horizontal_error": self.max_horizontal_error,
            "final_position_error_n": p[-1],
            "final_vertical_error": float(p[-1, 2]),
            "final_velocity_error_n": v[-1],
            "max_horizontal_velocity_error": float(np.hypot(v[:, 0], v[:, 1]).max()),
            "final_attitude_error_n": a[-1],
            "final_heading_error": float(self.heading_error[-1]),
            "final_pitch_error": float(self.pitch_error[-1]),
            "final_roll_error": float(self.roll_error[-1]),
            "seed": self.seed,
            "units": {"final_horizontal_error": "m", "max_horizontal_error": "m",
                      "final_position_error_n": "m (ENU)", "final_vertical_error": "m",
                      "final_velocity_error_n": "m/s (ENU)",
                      "max_horizontal_velocity_error": "m/s",
                      "final_attitude_error_n": "rad (phi, ENU)",
                      "final_heading_error": "rad", "final_pitch_error": "rad",
                      "final_roll_error": "rad"},
        }


# ---------------------------------------------------------------- trajectory cache

#: IMU steps per chunk of the streaming simulation: the IMU synthesis, the error
#: injection and the mechanisation run this many steps at a time, so that memory does
#: not grow with the mission (about 200 bytes per step of a chunk, 13 MB).
CHUNK_STEPS = 1 << 16

_TRAJECTORY_CACHE: dict = {}


def _mission_key(design) -> str:
    si = design.si()
    return json.dumps({k: v for k, v in si.items() if k.startswith("mission.")
                       and k != "mission.name"}, sort_keys=True, default=str)


def mission_trajectory(design):
    """The design's trajectory (:func:`insdesign.models.trajectory.build_trajectory`), cached for
    the last mission, so that sweeps over laws or errors build it once."""
    key = _mission_key(design)
    traj = _TRAJECTORY_CACHE.get(key)
    if traj is None:
        traj = build_trajectory(design)
        _TRAJECTORY_CACHE.clear()
        _TRAJECTORY_CACHE[key] = traj
    return traj


def clear_truth_cache() -> None:
    """Forget the cached trajectory of :func:`mission_trajectory` (to time it)."""
    _TRAJECTORY_CACHE.clear()


def _steps(design, rate: float) -> int:
    duration = float(design.mission.duration)
    n = int(round(duration * rate))
    if n < 2:
        raise DesignError(f"mission.duration = {duration:g} s gives fewer than two "
                          f"IMU steps at imu.rate = {rate:g} Hz", "mission.duration")
    return n


def imu_truth(design, rate: float | None = None):
    """The trajectory and its state at every IMU instant ``t_k = k / rate`` [Hz].

    Memory grows with the mission (about 80 bytes per IMU instant): for inspecting short
    missions; :func:`simulate` streams the truth chunk by chunk instead.

    Returns
    -------
    trajectory : Trajectory
    truth : TrajectoryState
        ``full=False`` fields at ``t_k = k / rate``, k = 0..N.
    """
    rate = float(design.imu.rate if rate is None else rate)
    n = _steps(design, rate)
    traj = mission_trajectory(design)
    return traj, traj.sample(np.arange(n + 1) / rate, full=False)


def sensor_errors(design, errors: Any = "spec", seed: int | None = None) -> ImuErrors:
    """The sensor errors that a simulation of ``design`` injects.

    Parameters
    ----------
    design : Design
        Its IMU specification and ``analysis.seed`` / ``analysis.error_scenario``.
    errors : {"spec", "none"}, ImuErrors or dict
        ``"spec"``: drawn from the design's IMU specification (or its nominal signed
        values for the ``nominal`` scenario); ``"none"``: error free; an
        :class:`~insdesign.models.imu.errors.ImuErrors` or a dict of its fields as given.
    seed : int, optional
        Overrides the design's (and the given errors') seed.

    Returns
    -------
    ImuErrors
    """
    if isinstance(errors, ImuErrors):
        return errors if seed is None else errors.with_seed(int(seed))
    if isinstance(errors, dict):
        e = ImuErrors(**errors)
        return e if seed is None else e.with_seed(int(seed))
    if errors == "none" or errors is None:
        return ImuErrors.none()
    if errors == "spec":
        from insdesign.models.imu.spec import ImuSpec
        s = design.analysis.seed if seed is None else seed
        if design.analysis.error_scenario == "nominal":
            e = ImuErrors.nominal(ImuSpec.from_design(design, signed=True))
            return e.with_seed(int(s)) if e.random else e
        return ImuErrors.from_spec(ImuSpec.from_design(design), int(s))
    raise ArgumentError(f"errors must be 'spec', 'none', an ImuErrors or a dict of its fields, "
                        f"got {errors!r}")


#: Stream of ``numpy.random.default_rng([seed, stream])`` for the Gauss-Markov initial
#: values and for the alignment's independent error (see :func:`initial_errors`).
GM_INITIAL_STREAM, ALIGNMENT_STREAM = 30, 31


def initial_errors(design, err: ImuErrors, *, law: RotationLaw | None = None,
                   seed: int | None = None, alignment=None
                   ) -> tuple[NDArray, ImuErrors, int | None, str]:
    """The initial navigation errors the design's alignment leaves, for one realisation
    of the sensor errors.

    ``x0 = A z + e`` (:meth:`insdesign.analyses.alignment.AlignmentResult.draw`: the exact
    conditional draw of jointly Gaussian errors), with ``z`` the sensor errors of ``err``
    in the alignment's state order. The Gauss-Markov biases' values at t = 0 enter ``z``,
    so they are drawn here (stream :data:`GM_INITIAL_STREAM`) and set in the returned
    errors; ``e`` comes from stream :data:`ALIGNMENT_STREAM` of ``seed``.

    Returns
    -------
    x0 : ndarray (9,)
        ``[dE, dN, dU, dVE, dVN, dVU, phiE, phiN, phiU]`` [m, m/s, rad] (zero for a
        perfect alignment; the states of a 7-state model are placed in the 9).
    errors : ImuErrors
        ``err``, with the Gauss-Markov initial values when they were drawn.
    seed : int or None
        The seed of the draws (None when nothing was drawn).
    mode : str
        The alignment mode.
    """
    from insdesign.analyses.alignment import align, sensor_states
    from insdesign.models.error_model.pinson import NAV_STATES
    mode = design.alignment.mode if alignment is None else alignment.mode
    if mode == "perfect":
        return np.zeros(9), err, None, mode
    s = int(design.analysis.seed if seed is None else seed)
    al = align(design, law=law) if alignment is None else alignment
    rng = np.random.default_rng([s, GM_INITIAL_STREAM])
    if err.gyro_gm_initial is None and np.any(err.gyro_gm_sigma):
        err = replace(err, gyro_gm_initial=rng.standard_normal(3) * err.gyro_gm_sigma)
    if err.accel_gm_initial is None and np.any(err.accel_gm_sigma):
        err = replace(err, accel_gm_initial=rng.standard_normal(3) * err.accel_gm_sigma)
    # the rate random walks have walked for the alignment's duration (drawn after the
    # Gauss-Markov values, so that designs without them keep their draws)
    T_al = float(al.t[-1])
    if err.gyro_rw_initial is None and np.any(err.gyro_rrw):
        err = replace(err, gyro_rw_initial=rng.standard_normal(3) * err.gyro_rrw
                      * math.sqrt(T_al))
    if err.accel_rw_initial is None and np.any(err.accel_rrw):
        err = replace(err, accel_rw_initial=rng.standard_normal(3) * err.accel_rrw
                      * math.sqrt(T_al))
    x = al.draw(sensor_states(al.sensor_names, err),
                np.random.default_rng([s, ALIGNMENT_STREAM]))
    x0 = np.zeros(9)
    x0[[NAV_STATES.index(n) for n in al.state_names]] = x
    return x0, err, s, mode


#: Output instants per block of the comparison with the truth (:func:`_compare_with_truth`):
#: its work arrays (the full true state, the direction cosine matrices) take about
#: 1 kB per output, so the blocks keep them to about 2 MB whatever the number of outputs.
COMPARE_OUTPUTS = 1 << 11


def _wrap(x: NDArray) -> NDArray:
    return np.mod(x + np.pi, 2 * np.pi) - np.pi


def _compare_with_truth(traj, tt: NDArray, nav, q_out: NDArray, inner_m: NDArray,
                        outer_m: NDArray | None) -> dict[str, NDArray]:
    """The navigation errors (computed minus true, see the module docstring) at the output
    instants ``tt`` [s], in blocks of :data:`COMPARE_OUTPUTS` outputs.

    Every operation is per output instant, so the blocks give the errors bit for bit as
    one evaluation over all the outputs would, with work arrays bounded by the block.

    Parameters
    ----------
    traj : Trajectory
    tt : (M,) [s]
    nav : NavigationOutput
        The computed navigation at ``tt``.
    q_out : (M, 4)
        True ``C_ns`` (Rodrigues-Hamilton parameters) at ``tt``.
    inner_m, outer_m : (M,) [rad]
        Angle-sensor readings of the turntable (``outer_m`` None for one axis).
    """
    m = tt.shape[0]
    out = {k: np.empty((m, 3)) for k in ("position_error_n", "velocity_error_n",
                                         "attitude_error_n", "body_attitude_error_n")}
    out.update({k: np.empty(m) for k in ("heading_error", "pitch_error", "roll_error")})
    for j0 in range(0, m, COMPARE_OUTPUTS):
        s = slice(j0, min(m, j0 + COMPARE_OUTPUTS))
        ref = traj.sample(tt[s], full=True)
        rm, rn = earth.principal_radii(ref.lat, ref.alt)
        dlon = np.mod(nav.lon[s] - ref.lon + np.pi, 2 * np.pi) - np.pi
        out["position_error_n"][s] = np.stack(
            [dlon * rn * np.cos(ref.lat), (nav.lat[s] - ref.lat) * rm, nav.alt[s] - ref.alt],
            axis=-1)
        out["velocity_error_n"][s] = nav.V_n[s] - ref.V_n
        C_ns_c = quat_to_dcm(nav.q_ns[s])
        C_ns_t = quat_to_dcm(q_out[s])
        out["attitude_error_n"][s] = quat_to_rotvec(
            dcm_to_quat(C_ns_c @ np.swapaxes(C_ns_t, -1, -2)))
        D_c = C_ns_c @ np.swapaxes(
            C_bs_from_angles(inner_m[s], None if outer_m is None else outer_m[s]), -1, -2)
        out["body_attitude_error_n"][s] = quat_to_rotvec(
            dcm_to_quat(D_c @ np.swapaxes(ref.C_nb, -1, -2)))
        hc, pc, rc = euler_from_dcm(D_c)
        ht, pt, rt = euler_from_dcm(ref.C_nb)
        out["heading_error"][s] = _wrap(hc - ht)
        out["pitch_error"][s] = pc - pt
        out["roll_error"][s] = _wrap(rc - rt)
    return out


def simulate(design, errors: Any = "spec", seed: int | None = None, quiet: bool = True, *,
             law: RotationLaw | None = None, vertical: str | None = None,
             rate: float | None = None, output_step: float | None = None,
             initial: Any = None) -> SimulationResult:
    """Simulate the design's mission with the nonlinear SINS (1)-(4).

    Parameters
    ----------
    design : Design
    errors : {'spec', 'none'} or ImuErrors or dict
        ``'spec'``: the design's sensor errors, drawn from the 1-sigma spec (seed below)
        when ``analysis.error_scenario = "random"``, or the signed nominal values
        (:meth:`ImuErrors.nominal`) when it is ``"nominal"``; ``'none'`` is an error-free
        IMU; an :class:`ImuErrors` (for example
        ``ImuErrors.constant(gyro_bias_s=(0.01 * DEG_PER_H, 0, 0))``) injects given errors.
    seed : int, optional
        Seed of every random draw; default ``design.analysis.seed``. Recorded in the
        result.
    quiet : bool
        No progress output.
    law : RotationLaw, optional
        Overrides the design's rotation law (for sweeps).
    vertical : {'baro-damped', 'free', 'none'}, optional
        Overrides ``analysis.vertical_channel``.
    rate : float, optional
        Overrides ``imu.rate`` [Hz].
    initial : 'alignment', AlignmentResult or array_like (9,), optional
        Where the navigation starts. ``'alignment'`` (the default with
        ``errors='spec'``): initial errors drawn from the design's ``[alignment]`` jointly
        with the sensor errors (:func:`initial_errors`; zero for a perfect alignment); an
        :class:`~insdesign.analyses.alignment.AlignmentResult`: drawn from that alignment; or the
        initial navigation errors ``[dE, dN, dU, dVE, dVN, dVU, phiE, phiN, phiU]`` [m,
        m/s, rad] (``C_ns`` computed ``= (I + [phi x]) C_ns`` true). With errors given
        explicitly (an ImuErrors, a dict or ``'none'``) the default is no initial error,
        as a perfect alignment.
    output_step : float, optional
        Overrides ``analysis.output_step`` [s].

    Returns
    -------
    SimulationResult
    """
    from insdesign.core.files import Progress
    timings = {"truth": 0.0, "imu": 0.0, "mechanisation": 0.0}
    t0 = time.perf_counter()
    rate_hz = float(design.imu.rate if rate is None else rate)
    h = 1.0 / rate_hz
    n = _steps(design, rate_hz)
    traj = mission_trajectory(design)
    law = law_from_design(design) if law is None else law
    vertical = design.analysis.vertical_channel if vertical is None else vertical
    err = sensor_errors(design, errors, seed)
    if initial is None:
        initial = "alignment" if isinstance(errors, str) and errors == "spec" else np.zeros(9)
    if isinstance(initial, str) and initial == "alignment" or hasattr(initial, "draw"):
        x0, err, init_seed, init_mode = initial_errors(
            design, err, law=law, seed=seed,
            alignment=None if isinstance(initial, str) else initial)
        if init_mode == "perfect":
            init_seed = None
    elif isinstance(initial, str):
        raise ArgumentError(f"initial must be 'alignment', an AlignmentResult or 9 initial "
                            f"errors, got {initial!r}")
    else:
        x0 = np.asarray(initial, float)
        if x0.shape != (9,) or not np.all(np.isfinite(x0)):
            raise ArgumentError(f"initial must be 9 finite initial errors [dE, dN, dU, dVE, "
                                f"dVN, dVU, phiE, phiN, phiU] (m, m/s, rad), got {initial!r}")
        init_seed = None
        init_mode = "given-errors" if np.any(x0) else "perfect"
    lever = design.imu.lever_arm
    out_step = float(design.analysis.output_step if output_step is None else output_step)
    if not (math.isfinite(out_step) and out_step > 0):
        raise ArgumentError(f"output_step must be a positive time in s, got {output_step!r}")
    every = min(max(int(round(out_step * rate_hz)), 1), n)
    n_out = n // every + 1 + (1 if n % every else 0)
    idx = np.minimum(np.arange(n_out) * every, n)      # output instants
    chunk = max(int(CHUNK_STEPS), 2)
    bounds = list(range(0, n, chunk)) + [n]
    # ---- the mission in chunks: truth, IMU synthesis, errors, mechanisation; only the
    # output instants are kept
    incs = IncrementStream(h, lever)
    errs = err.stream(n, h)
    mech = None
    q_out = np.empty((n_out, 4))
    inner_out = np.empty(n_out)
    outer_out = None
    with Progress(len(bounds), "simulate", quiet=quiet) as prog:
        prog.stage("trajectory, IMU synthesis and mechanisation")
        for k0, k1 in zip(bounds[:-1], bounds[1:]):
            final = k1 == n
            ta = time.perf_counter()
            t = np.arange(k0, k1 + 1 + (0 if final else incs.lookahead)) / rate_hz
            truth = traj.sample(t, full=False)
            tb = time.perf_counter()
            inner, outer = law.inner_outer(t)
            dth, dv, q_ns = incs.increments(truth, inner, outer, final=final)
            dth, dv = errs.apply(dth, dv)
            tc = time.perf_counter()
            if mech is None:     # the start, with the alignment's initial errors x0
                rm0, rn0 = earth.principal_radii(truth.lat[0], truth.alt[0])
                lat0 = truth.lat[0] + x0[1] / rm0
                lon0 = truth.lon[0] + x0[0] / (rn0 * np.cos(truth.lat[0]))
                q0 = quat_mult(quat_from_rotvec(x0[6:9]), q_ns[0]) if np.any(x0[6:9]) \
                    else q_ns[0]
                mech = Mechanizer(h, n, q0, truth.V_n[0] + x0[3:6],
                                  C_ne_from_position(lat0, lon0), truth.alt[0] + x0[2],
                                  vertical=vertical, every=every)
            m = k1 - k0
            mech.run(dth, dv, truth.alt[:m + 1], truth.V_n[:m + 1, 2])
            sel = np.arange(np.searchsorted(idx, k0), np.searchsorted(idx, k1, "right"))
            q_out[sel] = q_ns[idx[sel] - k0]
            inner_out[sel] = inner[idx[sel] - k0]
            if outer is not None:
                if outer_out is None:
                    outer_out = np.empty(n_out)
                outer_out[sel] = outer[idx[sel] - k0]
            td = time.perf_counter()
            timings["truth"] += tb - ta
            timings["imu"] += tc - tb
            timings["mechanisation"] += td - tc
            prog.update()
        nav = mech.result()
        prog.stage("comparison with the truth")
        tt = idx / rate_hz
        inner_m, outer_m = err.angle_readings(inner_out, outer_out)
        # only the outputs stay (not the last chunk's work arrays)
        del idx, inner_out, outer_out, incs, errs, mech, t, truth, inner, outer, dth, dv, q_ns
        cmp = _compare_with_truth(traj, tt, nav, q_out, inner_m, outer_m)
        del q_out, inner_m, outer_m
        prog.update()
    timings["total"] = time.perf_counter() - t0
    info = {"law": law.describe(), "trajectory": repr(traj), "imu_rate": rate_hz,
            "steps": n, "output_step": every * h, "vertical_channel": vertical,
            "design_digest": design.digest(), "timings": timings,
            "initial_alignment": init_mode, "initial_errors": x0.tolist(),
            "alignment_seed": init_seed,
            "error_scenario": design.analysis.error_scenario,
            "lever_arm_s": np.asarray(lever, float).tolist()}
    return SimulationResult(t=tt, **cmp, lat=nav.lat, lon=nav.lon, alt=nav.alt,
                            alpha=nav.alpha, seed=err.seed, errors=err, info=info)

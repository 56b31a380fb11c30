"""Monte Carlo runs: of the nonlinear SINS (:func:`nonlinear_monte_carlo`, the statistics a
requirement can be judged on) and of the linear error model (5)-(7) (:func:`monte_carlo`).

Nonlinear Monte Carlo
---------------------
Each run flies the design's mission with the nonlinear SINS (1)-(4)
(:func:`insdesign.analyses.simulation.simulate`): its own draw of the sensor errors (the random
scenario: ``ImuErrors.from_spec``; the nominal one: the signed values, with the noise
terms drawn), starting from the initial errors its alignment leaves (drawn jointly with
those sensor errors, :func:`insdesign.analyses.simulation.initial_errors`). Run ``i`` takes every
draw from the seed :func:`insdesign.runtime.executor.run_seed` ``(analysis.seed, i)``, so the
ensemble is the same bit for bit whatever the number of worker processes (or a dask
cluster) that ran it. The truth of the mission and the error-free increments under the
law are computed once per process.

The statistics are distribution-free: the percentiles of the final and of the maximum
horizontal error (CEP50 and CEP95: the radii that hold 50 % and 95 % of the runs), each
with the order-statistic confidence interval ``[x_(r), x_(s)]``, ``P(r <= K < s) >=
confidence`` for ``K ~ Binomial(n, p)`` the number of runs below the true percentile (no
assumption on the distribution; :func:`insdesign.core.statistics.percentile_interval`).
The covariance analysis predicts the final ones exactly for a Gaussian linear model
(:func:`insdesign.core.statistics.radius_of_probability` of its horizontal covariance);
it **agrees** with the ensemble when its radius lies in the interval. The RMS horizontal
error is compared with the covariance's ``sigma_h`` through a normal-approximation
interval of the mean of ``r^2`` (its sample standard error;
:func:`insdesign.core.statistics.rms_interval`).

Linear Monte Carlo
------------------
Each run of :func:`monte_carlo` draws its sensor errors from the IMU spec: the random
constants (turn-on biases, scale factors, asymmetries, misalignments, angle-sensor
biases) once at t = 0, the Gauss-Markov biases as exact first-order AR(1) sequences
started from their stationary distribution, and the white noise (ARW, VRW) as the step
average of a white process, ``N(0, q / h)`` per axis and step, entering through the step
integral ``Gam[k]`` of the rotating ``G(t)``; the initial navigation errors are drawn
from the alignment jointly with the sensor errors. The runs are propagated by one compiled
loop over the steps and the runs on the engine's step matrices
(:func:`insdesign.models.error_model.discretize_windows`: bounded memory for long missions), in
batches of runs through :mod:`insdesign.runtime.executor`.

This is an independent path to the covariance (8) of :mod:`insdesign.analyses.covariance`: it
samples the errors instead of propagating ``P``, and its white noise enters through the
sampled step averages instead of the van Loan integral ``Q_d``.

Every run draws from its own generators, seeded from (design seed, run index) by
:func:`insdesign.runtime.executor.run_seed`, and the runs go in batches through
:mod:`insdesign.runtime.executor` (a local process pool, or a dask cluster): the result is the
same bit for bit wherever it ran. The seed is recorded in the result (default:
``analysis.seed`` of the design).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from insdesign.analyses.mission import mission_setup
from insdesign.core.errors import ArgumentError, DesignError
from insdesign.core.statistics import (
    CONFIDENCE,
    percentile_interval,
    radius_of_probability,
    rms_interval,
)
from insdesign.core.tables import Tabular
from insdesign.kernels.montecarlo import propagate_runs
from insdesign.models.error_model.engine import discretize_windows, noise_densities
from insdesign.models.error_model.layout import ErrorStateLayout
from insdesign.models.imu.spec import ImuSpec
from insdesign.models.trajectory import build_trajectory

__all__ = ["MonteCarloResult", "monte_carlo", "NonlinearMonteCarloResult",
           "nonlinear_monte_carlo", "PERCENTILES"]

#: The percentiles of the horizontal error it reports (CEP50, CEP95).
PERCENTILES = (0.5, 0.95)


@dataclass
class MonteCarloResult:
    """Result of :func:`monte_carlo`.

    Attributes
    ----------
    t : ndarray (M,)
        Recorded times [s].
    state_names, state_units : tuple of str
        Navigation states and their SI units.
    errors : ndarray (runs, M, nn)
        Navigation errors of every run at the recorded times (SI).
    sigma : ndarray (M, nn)
        Sample root-mean-square of each state over the runs (the true mean is zero).
    horizontal_sigma : ndarray (M,)
        ``sqrt(mean(dE^2 + dN^2))`` [m].
    seed : int
        The design seed; run ``i`` draws from ``default_rng([run_seed(seed, i), s])``.
    runs : int
    settings : dict
    """

    t: NDArray
    state_names: tuple
    state_units: tuple
    errors: NDArray
    sigma: NDArray
    horizontal_sigma: NDArray
    seed: int
    runs: int
    settings: dict = field(default_factory=dict)

    def sigma_of(self, name: str) -> NDArray:
        """Sample sigma history of one state (SI)."""
        return self.sigma[:, self.state_names.index(name)]


def monte_carlo(design, runs: int | None = None, seed: int | None = None, *,
                trajectory=None, law=None, terms=None, step: float | None = None,
                duration: float | None = None, record_times: ArrayLike | None = None,
                initial_attitude_sigma: ArrayLike = 0.0, chunk: int = 256,
                quiet: bool = True, executor=None, alignment=None) -> MonteCarloResult:
    """N seeded Monte Carlo runs of the linear error model over the design's mission.

    Each run ``i`` draws from its own generators, seeded from ``(seed, i)`` by
    :func:`insdesign.runtime.executor.run_seed` (``default_rng([run_seed(seed, i), s])``, stream
    ``s`` = 0 for the initial sensor and attitude errors, 1 for the white noise, 2 for the
    Gauss-Markov driving noise, 3 for the alignment's independent initial error), and is
    propagated by one compiled loop whose arithmetic
    does not depend on the other runs: so the result is bit for bit the same whatever the
    executor (serial, a local pool, a dask cluster), the number of workers, the batches
    or the chunk size.

    Parameters
    ----------
    design : Design
    runs : int, optional
        Number of runs; default ``analysis.monte_carlo_runs``.
    seed : int, optional
        Seed; default ``analysis.seed``.
    trajectory, law, terms, step, duration, initial_attitude_sigma, alignment
        As for :func:`insdesign.analyses.covariance.covariance_analysis` (same defaults: the runs
        start from the initial alignment's errors, drawn jointly with the sensor errors).
    record_times : array_like, optional
        Times [s] to record (rounded to the grid); default every ``analysis.output_step``.
    chunk : int
        Steps whose random numbers are drawn at once (memory ``chunk * runs * 12`` floats).
    executor : insdesign.runtime.executor.Executor, optional
        Where the batches of runs go (one batch per worker, each discretising the mission
        itself); default :func:`insdesign.runtime.executor.executor_for` of the design
        (``analysis.workers``, ``analysis.scheduler``).

    Returns
    -------
    MonteCarloResult
    """
    from insdesign.runtime.executor import executor_for, split
    runs = int(design.analysis.monte_carlo_runs if runs is None else runs)
    if runs < 1:
        raise DesignError(f"needs at least 1 run, got {runs}", "analysis.monte_carlo_runs")
    seed = int(design.analysis.seed if seed is None else seed)
    if seed < 0:
        raise DesignError(f"must be a non-negative integer, got {seed}", "analysis.seed")
    su = mission_setup(design, trajectory, law=law, terms=terms, step=step,
                       duration=duration, initial_attitude_sigma=initial_attitude_sigma,
                       alignment=alignment)
    layout, t, step = su.layout, su.t, su.step
    n_steps = t.size - 1
    if record_times is None:
        every = max(1, int(round(float(design.analysis.output_step) / step)))
        rec = np.unique(np.r_[np.arange(0, n_steps + 1, every), n_steps])
    else:
        rt = np.atleast_1d(np.asarray(record_times, float))
        if np.any(rt < 0) or np.any(rt > t[-1] + 1e-9):
            raise ArgumentError(f"record_times must lie in [0, {t[-1]:g}] s, got "
                                f"[{rt.min():g}, {rt.max():g}] s")
        rec = np.unique(np.rint(rt / step).astype(int))
    nn = layout.n_nav
    ex = executor_for(design) if executor is None else executor
    # the law and the trajectory go to the workers only when given: otherwise each
    # worker builds them from the design (cheaper to send than a trajectory's grid)
    items = [dict(design=design, law=law, trajectory=trajectory, terms=terms, step=step,
                  n_steps=n_steps, rec=rec, att=np.array(su.attitude, float),
                  alignment=su.alignment, runs=r, seed=seed, chunk=int(chunk),
                  window=su.window) for r in split(runs, ex.workers)]
    parts = ex.map(_run_batch, items, label="monte carlo", quiet=quiet)
    out = np.concatenate(parts, axis=0)
    traj = su.traj
    sigma = np.sqrt(np.mean(out ** 2, axis=0))
    iE, iN = layout.index("dE"), layout.index("dN")
    sh = np.sqrt(np.mean(out[:, :, iE] ** 2 + out[:, :, iN] ** 2, axis=0))
    settings = {"step_s": step, "duration_s": float(t[-1]), "n_states": layout.n,
                "states": list(layout.names), "vertical_channel": su.vertical,
                "rotation_law": su.law.describe(),
                "trajectory": getattr(traj, "profile", "stationary" if su.stationary
                                      else "flight"),
                "initial_alignment": "attitude" if su.alignment is None
                else su.alignment.mode,
                "white_noise": "step averages N(0, q/h) through the step integral of G(t)",
                "rng": "per run i: numpy.random.default_rng([run_seed(seed, i), stream]) "
                       "(PCG64)",
                "executor": ex.describe(),
                "design_digest": design.digest()}
    return MonteCarloResult(t[rec], tuple(layout.names[:nn]), tuple(layout.units[:nn]), out,
                            sigma, sh, seed, runs, settings)


# ====================================================================== nonlinear

@dataclass
class NonlinearMonteCarloResult(Tabular):
    """Result of :func:`nonlinear_monte_carlo`: the ensemble of nonlinear runs.

    Attributes
    ----------
    t : ndarray (M,)
        Output times [s].
    east, north : ndarray (runs, M)
        Horizontal position error of every run [m] (computed minus true, ENU).
    seed : int
        The design seed; run ``i`` used :func:`insdesign.runtime.executor.run_seed` ``(seed, i)``.
    run_seeds : ndarray (runs,) of int
    covariance_P2 : ndarray (M, 2, 2) or None
        The covariance analysis' horizontal covariance [m^2] at the same times (None in
        the nominal scenario, whose constants are not random).
    settings : dict
        ``law``, ``error_scenario``, ``initial_alignment``, ``executor`` (kind and
        workers), ``imu_rate`` [Hz], ``confidence``, ``wall_time`` [s].
    """

    t: NDArray
    east: NDArray
    north: NDArray
    seed: int
    run_seeds: NDArray
    covariance_P2: NDArray | None = None
    settings: dict = field(default_factory=dict)

    @property
    def runs(self) -> int:
        return int(self.east.shape[0])

    @property
    def horizontal(self) -> NDArray:
        """Horizontal error of every run (runs, M) [m]."""
        return np.hypot(self.east, self.north)

    @property
    def final_horizontal(self) -> NDArray:
        """Final horizontal error of every run (runs,) [m]."""
        return self.horizontal[:, -1]

    @property
    def max_horizontal(self) -> NDArray:
        """Largest horizontal error of every run over the mission (runs,) [m]."""
        return self.horizontal.max(axis=1)

    def statistics(self, confidence: float = CONFIDENCE) -> dict:
        """The percentiles with their intervals, and the covariance's predictions.

        Returns
        -------
        dict
            ``final`` and ``max``: ``{"cep50": ..., "cep95": ...}``, each from
            :func:`insdesign.core.statistics.percentile_interval` [m]; ``final`` also
            ``rms`` (``value``, ``low``, ``high`` [m]: the root of the mean of r^2 and of
            its normal-approximation interval, :func:`insdesign.core.statistics.
            rms_interval`). With a covariance: ``covariance`` ``{"cep50", "cep95",
            "sigma_h"}`` [m] at the mission end, and ``agrees`` ``{"cep50", "cep95",
            "sigma_h"}``: whether each lies in the ensemble's interval.
        """
        out = {}
        for key, x in (("final", self.final_horizontal), ("max", self.max_horizontal)):
            out[key] = {f"cep{round(100 * p)}": percentile_interval(x, p, confidence)
                        for p in PERCENTILES}
        out["final"]["rms"] = rms_interval(self.final_horizontal, confidence)
        if self.covariance_P2 is not None:
            P2 = self.covariance_P2[-1]
            cov = {f"cep{round(100 * p)}": float(radius_of_probability(P2, p))
                   for p in PERCENTILES}
            cov["sigma_h"] = float(math.sqrt(max(P2[0, 0] + P2[1, 1], 0.0)))
            out["covariance"] = cov
            f = out["final"]
            out["agrees"] = {
                "cep50": bool(f["cep50"]["low"] <= cov["cep50"] <= f["cep50"]["high"]),
                "cep95": bool(f["cep95"]["low"] <= cov["cep95"] <= f["cep95"]["high"]),
                "sigma_h": bool(f["rms"]["low"] <= cov["sigma_h"] <= f["rms"]["high"])}
        return out

    def band(self, p: float) -> NDArray:
        """The ``p``-percentile of the horizontal error over the runs at each time (M,)."""
        return np.quantile(self.horizontal, p, axis=0)

    def _columns(self):
        cols = {"t": self.t}
        units = {"t": "s"}
        for p in (0.05, 0.5, 0.95):
            k = f"horizontal_p{round(100 * p):02d}"
            cols[k], units[k] = self.band(p), "m"
        if self.covariance_P2 is not None:
            for p in PERCENTILES:
                k = f"covariance_r{round(100 * p)}"
                cols[k], units[k] = radius_of_probability(self.covariance_P2, p), "m"
        return cols, units

    def plot(self, axes=None, kind: str = "time"):
        """The ensemble, not one draw: the 5-95 % band and the median of the horizontal
        error over the runs, with the covariance's 50 % and 95 % radii, against time
        (``kind="time"``); or the final errors as a cloud with the covariance's 50 % and
        95 % ellipses and the CEP circles (``kind="cloud"``,
        :func:`insdesign.core.figures.plot_error_cloud`).

        Parameters
        ----------
        axes : sequence of 1 matplotlib Axes, optional
        kind : {"time", "cloud"}

        Returns
        -------
        matplotlib.figure.Figure
        """
        from insdesign.core.figures import Panel, Series, plot_error_cloud, plot_panels
        if kind == "cloud":
            P2 = None if self.covariance_P2 is None else self.covariance_P2[-1]
            cep = None if P2 is None else float(radius_of_probability(P2, 0.5))
            return plot_error_cloud(self.east[:, -1], self.north[:, -1], P2,
                                    covariance_cep=cep,
                                    ax=None if axes is None else np.ravel(axes)[0])
        if kind != "time":
            from insdesign.core.errors import ArgumentError
            raise ArgumentError(f"kind must be 'time' or 'cloud', got {kind!r}")
        series = [Series(f"{self.runs} nonlinear runs, 5-95 %", self.band(0.95),
                         lower=self.band(0.05)),
                  Series("median of the runs (CEP50)", self.band(0.5), {"color": "C0"}),
                  Series("95 % of the runs (CEP95)", self.band(0.95),
                         {"color": "C0", "lw": 0.8})]
        if self.covariance_P2 is not None:
            series += [Series("covariance CEP", radius_of_probability(self.covariance_P2, 0.5),
                              {"color": "k", "ls": "--"}),
                       Series("covariance 95 % radius",
                              radius_of_probability(self.covariance_P2, 0.95),
                              {"color": "k", "ls": ":"})]
        return plot_panels(self.t, "s", "time", [Panel("horizontal error", "m", series)],
                           axes=axes, title=None if axes is not None else
                           "nonlinear Monte Carlo against the covariance")


#: The law of the current ensemble in this process, by the ensemble's token: every item
#: arrives with its own unpickled copy of the law, and the simulation reuses the
#: error-free increments of the same law object only.
_ENSEMBLE_LAW: dict = {}


def _nonlinear_run(item) -> tuple[NDArray, NDArray, NDArray]:
    """One run (module level, so that the process pool and dask can call it): ``item`` is
    ``(token, design, law, alignment, seed, index, rate, output_step)``. Returns
    ``(t, east, north)``."""
    from insdesign.analyses.simulation import simulate
    from insdesign.models.imu.errors import ImuErrors
    from insdesign.models.imu.spec import ImuSpec
    from insdesign.runtime.executor import run_seed
    token, design, law, alignment, seed, index, rate, output_step = item
    if token not in _ENSEMBLE_LAW:
        _ENSEMBLE_LAW.clear()
        _ENSEMBLE_LAW[token] = law
    law = _ENSEMBLE_LAW[token]
    s = run_seed(seed, index)
    if design.analysis.error_scenario == "nominal":
        err = ImuErrors.nominal(ImuSpec.from_design(design, signed=True), s)
    else:
        err = ImuErrors.from_spec(ImuSpec.from_design(design), s)
    res = simulate(design, err, law=law, initial=alignment, seed=s, rate=rate,
                   output_step=output_step)
    return res.t, res.position_error_n[:, 0].copy(), res.position_error_n[:, 1].copy()


def nonlinear_monte_carlo(design, runs: int | None = None, seed: int | None = None, *,
                          workers: int | None = None, scheduler=None, executor=None,
                          law=None, covariance: bool = True, rate: float | None = None,
                          output_step: float | None = None,
                          quiet: bool = True) -> NonlinearMonteCarloResult:
    """Monte Carlo of the nonlinear SINS over independent seeded draws (see the module
    docstring), in parallel worker processes.

    Parameters
    ----------
    design : Design
    runs : int, optional
        Default ``analysis.monte_carlo_runs``.
    seed : int, optional
        Default ``analysis.seed``.
    workers : int, optional
        Worker processes (:func:`insdesign.runtime.executor.executor_for`: default
        ``analysis.workers``, else one per core;
        1 runs in this process).
    scheduler : str, optional
        A dask scheduler address: the runs go to that cluster.
    executor : Executor, optional
        An executor to use instead (it stays open).
    law : RotationLaw, optional
        Default the design's.
    rate, output_step : float, optional
        Override ``imu.rate`` [Hz] and ``analysis.output_step`` [s] of every run (as in
        :func:`insdesign.analyses.simulation.simulate`; a long mission's report lowers them).
    covariance : bool
        Also run the covariance analysis for the comparison (random scenario).
    quiet : bool
        No progress output.

    Returns
    -------
    NonlinearMonteCarloResult
    """
    from insdesign.analyses.alignment import align
    from insdesign.analyses.simulation import mission_trajectory
    from insdesign.models.rotation import law_from_design
    from insdesign.runtime.executor import executor_for, run_seed
    runs = int(design.analysis.monte_carlo_runs if runs is None else runs)
    if runs < 1:
        raise DesignError(f"needs at least 1 run, got {runs}", "analysis.monte_carlo_runs")
    seed = int(design.analysis.seed if seed is None else seed)
    law = law_from_design(design) if law is None else law
    t0 = time.perf_counter()
    al = None if design.alignment.mode == "perfect" else align(design, law=law)
    mission_trajectory(design)   # built once here: forked workers inherit it
    token = f"{os.getpid()}-{id(law)}-{time.time_ns()}"
    items = [(token, design, law, al, seed, i, rate, output_step) for i in range(runs)]
    own = executor is None
    ex = executor_for(design, workers, scheduler) if own else executor
    try:
        out = ex.map(_nonlinear_run, items, label="nonlinear monte carlo", quiet=quiet)
        where = ex.describe()
    finally:
        if own:
            ex.close()
    t = out[0][0]
    east = np.array([o[1] for o in out])
    north = np.array([o[2] for o in out])
    P2 = None
    if covariance and design.analysis.error_scenario == "random":
        from insdesign.analyses.covariance import covariance_analysis
        cov = covariance_analysis(design, law=law, alignment=None)
        iE, iN = cov.state_names.index("dE"), cov.state_names.index("dN")
        Pc = cov.P_nav[:, [iE, iN]][:, :, [iE, iN]]
        P2 = np.array([Pc[np.argmin(np.abs(cov.t - tk))] for tk in t])
    settings = {"law": law.describe(), "error_scenario": design.analysis.error_scenario,
                "initial_alignment": design.alignment.mode, "executor": where,
                "imu_rate": float(design.imu.rate if rate is None else rate),
                "confidence": CONFIDENCE,
                "statistics": "order-statistic", "wall_time": time.perf_counter() - t0,
                "design_digest": design.digest()}
    return NonlinearMonteCarloResult(np.asarray(t), east, north, seed,
                                     np.array([run_seed(seed, i) for i in range(runs)],
                                              dtype=np.int64), P2, settings)
def _run_batch(item: dict) -> NDArray:
    """The recorded errors (runs, len(rec), nn) of one batch of runs (an executor item)."""
    from insdesign.models.rotation import law_from_design
    from insdesign.runtime.executor import run_seed
    design = item["design"]
    spec = ImuSpec.from_design(design)
    law = law_from_design(design) if item["law"] is None else item["law"]
    traj = build_trajectory(design) if item["trajectory"] is None else item["trajectory"]
    vertical = design.analysis.vertical_channel or "baro-damped"
    layout = ErrorStateLayout.from_spec(spec, item["terms"], vertical,
                                        angle_axes=2 if "x" in law.axes else 1)
    noise = noise_densities(spec)
    nn, nz = layout.n_nav, layout.n_sensor
    step, n_steps, rec, chunk = item["step"], item["n_steps"], item["rec"], item["chunk"]
    runs = item["runs"]
    R = len(runs)
    seeds = [run_seed(item["seed"], i) for i in runs]
    z = np.empty((R, nz))
    x = np.zeros((R, nn))
    k_att = layout.names.index("phiE")
    al = item.get("alignment")
    # the sensor sigma where the mission starts (a rate random walk has walked for the
    # alignment's duration)
    sz0 = layout.initial_sigma(spec) if al is None else np.asarray(al.sensor_sigma, float)
    for r, ss in enumerate(seeds):
        g = np.random.default_rng([ss, 0])
        z[r] = g.standard_normal(nz) * sz0
        x[r, k_att:k_att + 3] = g.standard_normal(3) * item["att"]
    if al is not None and al.mode != "perfect":
        # the initial navigation errors the alignment leaves: x0 = A z + e (the exact
        # conditional draw of jointly Gaussian errors; e from stream 3 of the run)
        w, V = np.linalg.eigh(al.independent_covariance())
        sd = np.sqrt(np.maximum(w, 0.0))
        Ar = al.regression()
        for r, ss in enumerate(seeds):     # run by run: the same arithmetic in any batch
            e = np.random.default_rng([ss, 3]).standard_normal(nn) * sd
            x[r] = x[r] + Ar @ z[r] + V @ e
    white = [np.random.default_rng([ss, 1]) for ss in seeds]
    driving = [np.random.default_rng([ss, 2]) for ss in seeds]
    w_sd = np.sqrt(np.concatenate([noise["vrw"], noise["arw"]]) ** 2 / step)   # (6,)
    out = np.empty((R, rec.size, nn))
    row = np.full(n_steps + 1, -1, dtype=np.int64)
    row[rec] = np.arange(rec.size)
    if row[0] >= 0:
        out[:, row[0]] = x
    t = np.arange(n_steps + 1) * step
    for a, b, disc in discretize_windows(t, law, traj, window=item["window"],
                                         layout=layout, noise=noise, attitude=False):
        z_sd = np.sqrt(np.maximum(disc.Qzz, 0.0))
        gm = np.flatnonzero(z_sd > 0)
        A = np.ascontiguousarray(disc.A)
        Bz = np.ascontiguousarray(disc.Bz)
        Gam = np.ascontiguousarray(disc.Gam)
        idx = np.ascontiguousarray(disc.index, dtype=np.int64)
        for k0 in range(a, b, chunk):
            k1 = min(b, k0 + chunk)
            W = np.stack([g.standard_normal((k1 - k0, 6)) for g in white]) * w_sd
            Z = np.stack([g.standard_normal((k1 - k0, gm.size)) for g in driving]) \
                * z_sd[gm]
            propagate_runs(A, Bz, Gam, np.asarray(disc.d, float), idx, k0 - a, x, z, W,
                           np.ascontiguousarray(Z), gm, row[k0 + 1:k1 + 1], out)
    return out

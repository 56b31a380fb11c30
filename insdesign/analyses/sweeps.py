"""Sweeps of the nonlinear simulation over a rotation law's amplitude or period (the
paper's Figs. 1-2: the error with rotation relative to the error without, which for the
sinusoidal law is ``J0(phi_m)``, eq. 13).

Each point is one :func:`insdesign.analyses.simulation.simulate` of the design with the
swept law; the points run on an :mod:`insdesign.runtime.executor` (serial or a process
pool, the same numbers either way).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from insdesign.analyses.simulation import SimulationResult, sensor_errors, simulate
from insdesign.core.errors import ArgumentError
from insdesign.core.tables import Tabular


@dataclass
class AmplitudeSweep(Tabular):
    """Nonlinear runs of the sinusoidal law (12) over amplitudes (the paper's Figs. 1-2).

    A :class:`~insdesign.core.tables.Tabular`: one row per amplitude (``.to_pandas()`` is
    indexed by ``amplitude`` [rad]), ``.export(path)`` and ``.plot()``.

    Attributes
    ----------
    amplitude : (K,) [rad]
    final_position_error_n : (K, 3) [m], ENU, at the mission's end
    final_horizontal_error : (K,) [m]
    ratio : (K,) [-]
        Signed ratio of the final horizontal position error to that of the same run
        without rotation: ``dot(p, p0) / |p0|^2`` (horizontal parts). For constant
        horizontal sensor errors the linear theory gives ``J0(amplitude)`` (eq. 13).
    reference : SimulationResult
        The run without rotation.
    seed : int or None
    """

    amplitude: NDArray
    final_position_error_n: NDArray
    final_horizontal_error: NDArray
    ratio: NDArray
    reference: SimulationResult
    seed: int | None

    _index = "amplitude"

    def _columns(self) -> tuple[dict[str, NDArray], dict[str, str]]:
        p = self.final_position_error_n
        cols = {"amplitude": self.amplitude, "final_dE": p[:, 0], "final_dN": p[:, 1],
                "final_dU": p[:, 2], "final_horizontal_error": self.final_horizontal_error,
                "ratio": self.ratio}
        return cols, {"amplitude": "rad", "final_dE": "m", "final_dN": "m", "final_dU": "m",
                      "final_horizontal_error": "m", "ratio": "1"}

    def plot(self, axes=None):
        """The ratio to the run without rotation against the amplitude [deg], beside the
        closed form ``J0(phi_m)`` of eq. (13), and the final horizontal error.

        Parameters
        ----------
        axes : sequence of 2 matplotlib Axes, optional

        Returns
        -------
        matplotlib.figure.Figure
        """
        from scipy.special import j0

        from insdesign.core.figures import Panel, Series, plot_panels
        mark = {"marker": "o", "ls": "none", "mfc": "none"}
        fine = np.linspace(0.0, max(float(np.max(self.amplitude)), 1e-3), 400)
        return plot_panels(self.amplitude, "rad", "amplitude phi_m", [
            Panel("ratio to no rotation", "1", [
                Series("nonlinear SINS", self.ratio, mark),
                Series("J0(phi_m), eq. (13)", j0(fine), {"color": "k"}, x=fine)],
                limits=[(0.0, "")]),
            Panel("final horizontal error", "m", [
                Series("nonlinear SINS", self.final_horizontal_error, mark)],
                limits=[(self.reference.final_horizontal_error, "without rotation")])],
            x_unit="deg", title="sinusoidal law (12) over amplitudes", axes=axes)


def _sweep_run(item: tuple) -> Any:
    """One run of a law sweep (an executor item): ``(design, errors, law, full)`` -> the
    whole :class:`~insdesign.analyses.simulation.SimulationResult` (``full``) or its
    final position error [m] and final horizontal error [m]."""
    design, err, law, full = item
    r = simulate(design, err, law=law)
    return r if full else (r.position_error_n[-1], r.final_horizontal_error)


def _law_sweep(design, laws, axis, errors, seed, quiet, executor, label):
    """Runs of ``laws`` and of no rotation about ``axis`` through the executor: the
    reference run, the final position errors (K, 3), the final horizontal errors (K,),
    the signed ratios to the reference, and the error realisation."""
    from insdesign.models.rotation import NoRotation
    from insdesign.runtime.executor import executor_for
    err = sensor_errors(design, errors, seed)
    ex = executor_for(design) if executor is None else executor
    items = [(design, err, NoRotation(axis), True)] + [(design, err, lw, False)
                                                        for lw in laws]
    out = ex.map(_sweep_run, items, label=label, quiet=quiet)
    ref = out[0]
    pe = np.array([o[0] for o in out[1:]]).reshape(-1, 3)
    hor = np.array([o[1] for o in out[1:]])
    p0 = ref.position_error_n[-1, :2]
    ratio = pe[:, :2] @ p0 / float(p0 @ p0) if np.any(p0) else np.full(len(laws), np.nan)
    return ref, pe, hor, ratio, err


def amplitude_sweep(design, amplitudes, *, period: float | None = None,
                    axis: str | None = None, errors: Any = "spec", seed: int | None = None,
                    quiet: bool = True, executor=None) -> AmplitudeSweep:
    """Simulate the design with the sinusoidal law at each amplitude, and without rotation.

    The runs are independent and go through ``executor`` (each run streams its own
    mission; the same error realisation for every run), so the sweep gives the same
    numbers serially, on a local pool or on a dask cluster.

    Parameters
    ----------
    design : Design
    amplitudes : array_like (K,)
        ``phi_m`` [rad], each >= 0.
    period : float, optional
        ``T`` [s]; default ``rotation.period`` (or 120 s if unset).
    axis : {'z', 'x'}, optional
        Turntable axis; default ``rotation.axis``.
    errors, seed, quiet
        As in :func:`~insdesign.analyses.simulation.simulate` (the same error
        realisation for every run).
    executor : insdesign.runtime.executor.Executor, optional
        Default :func:`insdesign.runtime.executor.executor_for` of the design.
    """
    from insdesign.models.rotation import Sinusoidal
    amps = np.atleast_1d(np.asarray(amplitudes, float))
    if amps.ndim != 1 or not np.all(np.isfinite(amps)) or np.any(amps < 0):
        raise ArgumentError(f"amplitudes must be a 1-D array of finite angles >= 0 rad, got "
                            f"{amplitudes!r}")
    period = float(period or design.rotation.period or 120.0)
    axis = axis or design.rotation.axis or "z"
    ref, pe, hor, ratio, err = _law_sweep(
        design, [Sinusoidal(a, period, axis) for a in amps], axis, errors, seed, quiet,
        executor, "amplitude sweep")
    return AmplitudeSweep(amps, pe, hor, ratio, ref, err.seed)


@dataclass
class PeriodSweep(Tabular):
    """Nonlinear runs of the sinusoidal law (12) at one amplitude over periods.

    A :class:`~insdesign.core.tables.Tabular`: one row per period (``.to_pandas()`` is
    indexed by ``period`` [s]) and ``.export(path)``.

    Attributes
    ----------
    period : (K,) [s]
    amplitude : float [rad]
    final_position_error_n : (K, 3) [m], ENU, at the mission's end
    final_horizontal_error : (K,) [m]
    ratio : (K,) [-]
        Signed ratio of the final horizontal position error to that of the run without
        rotation (as :attr:`AmplitudeSweep.ratio`).
    reference : SimulationResult
        The run without rotation.
    seed : int or None
    """

    period: NDArray
    amplitude: float
    final_position_error_n: NDArray
    final_horizontal_error: NDArray
    ratio: NDArray
    reference: SimulationResult
    seed: int | None

    _index = "period"

    def _columns(self) -> tuple[dict[str, NDArray], dict[str, str]]:
        p = self.final_position_error_n
        cols = {"period": self.period, "final_dE": p[:, 0], "final_dN": p[:, 1],
                "final_dU": p[:, 2], "final_horizontal_error": self.final_horizontal_error,
                "ratio": self.ratio}
        return cols, {"period": "s", "final_dE": "m", "final_dN": "m", "final_dU": "m",
                      "final_horizontal_error": "m", "ratio": "1"}


def period_sweep(design, periods, *, amplitude: float | None = None,
                 axis: str | None = None, errors: Any = "spec", seed: int | None = None,
                 quiet: bool = True, executor=None) -> PeriodSweep:
    """Simulate the design with the sinusoidal law at each period, and without rotation.

    As :func:`amplitude_sweep`, over the period ``T`` at the amplitude ``phi_m``.

    Parameters
    ----------
    design : Design
    periods : array_like (K,)
        ``T`` [s], each > 0.
    amplitude : float, optional
        ``phi_m`` [rad]; default ``rotation.amplitude`` (or the J0 zero if unset).
    axis, errors, seed, quiet, executor
        As in :func:`amplitude_sweep`.
    """
    from insdesign.analyses.modulation import J0_ZERO
    from insdesign.models.rotation import Sinusoidal
    per = np.atleast_1d(np.asarray(periods, float))
    if per.ndim != 1 or not np.all(np.isfinite(per)) or np.any(per <= 0):
        raise ArgumentError(f"periods must be a 1-D array of finite times > 0 s, got "
                            f"{periods!r}")
    amp = design.rotation.amplitude if amplitude is None else amplitude
    amp = float(J0_ZERO if amp is None else amp)
    axis = axis or design.rotation.axis or "z"
    ref, pe, hor, ratio, err = _law_sweep(
        design, [Sinusoidal(amp, T, axis) for T in per], axis, errors, seed, quiet,
        executor, "period sweep")
    return PeriodSweep(per, amp, pe, hor, ratio, ref, err.seed)

"""What an analysis of the design's mission starts from: the step grid, the error states,
the process noise and the initial covariance of the alignment.

:func:`mission_setup` is shared by the analyses of the linear error model over the
mission: the covariance analysis (:func:`insdesign.analyses.covariance.covariance_analysis`),
its error budget (:func:`insdesign.analyses.budget.error_budget`) and the linear Monte Carlo
(:func:`insdesign.analyses.montecarlo.monte_carlo`). :func:`alignment_settings` records in
their settings where the mission started.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
from numpy.typing import ArrayLike

from insdesign.analyses.alignment import align
from insdesign.core.errors import ArgumentError, DesignError
from insdesign.models.error_model.engine import noise_densities
from insdesign.models.error_model.layout import ErrorStateLayout
from insdesign.models.imu.spec import ImuSpec
from insdesign.models.rotation import law_from_design
from insdesign.models.trajectory import build_trajectory

__all__ = ["mission_setup", "alignment_settings", "WINDOW_STEPS", "MAX_DEFAULT_OUTPUTS"]

#: Steps per window when a long mission is discretised piecewise
#: (:func:`insdesign.models.error_model.discretize_windows`); read by :func:`mission_setup`
#: (its ``window``).
WINDOW_STEPS = 4096

#: Most output instants of a covariance whose ``analysis.output_step`` the design does not set:
#: beyond it the default output step grows to ``duration / MAX_DEFAULT_OUTPUTS``, so that the
#: stored covariances stay bounded (50 000 x 9 x 9 floats is 32 MB) on missions of weeks.
MAX_DEFAULT_OUTPUTS = 50_000


def mission_setup(design, trajectory=None, *, law=None, terms=None,
                  step: float | None = None, output_step: float | None = None,
                  initial_attitude_sigma: ArrayLike = 0.0, duration: float | None = None,
                  alignment=None) -> SimpleNamespace:
    """What a covariance analysis of the design's mission starts from (shared with
    :func:`insdesign.analyses.budget.error_budget` and
    :func:`insdesign.analyses.montecarlo.monte_carlo`).

    Parameters
    ----------
    design : Design
        From :func:`insdesign.design.load_design`.
    trajectory : Trajectory, optional
        Default :func:`insdesign.models.trajectory.build_trajectory`.
    law : RotationLaw, optional
        Default :func:`insdesign.models.rotation.law_from_design`.
    terms : sequence of str, optional
        Sensor-error terms; default all whose sigma is non-zero in the spec.
    step : float, optional
        Covariance step [s]; default ``analysis.covariance_step``.
    output_step : float, optional
        Output interval [s]; default ``analysis.output_step`` (coarsened beyond
        :data:`MAX_DEFAULT_OUTPUTS` outputs when the design does not set it).
    initial_attitude_sigma : float or array_like (3,)
        Initial attitude error sigma (E, N, U) [rad]; 0: the design's ``[alignment]``.
    duration : float, optional
        Mission duration [s]; default ``mission.duration``.
    alignment : AlignmentResult, optional
        The initial alignment on the same error states; default the design's.

    Returns
    -------
    SimpleNamespace
        ``spec``, ``law``, ``traj``, ``t`` (the step grid [s]), ``idx`` (output indices
        into ``t``), ``window`` (steps per window of the piecewise discretisation:
        :data:`WINDOW_STEPS`), ``layout``, ``noise`` (the densities of
        :func:`~insdesign.models.error_model.engine.noise_densities`), ``P0``, ``Pnz0``,
        ``sz0`` (initial navigation covariance, its cross covariance with the sensor
        states, and their sigma), ``alignment`` (an
        :class:`~insdesign.analyses.alignment.AlignmentResult` or None), ``attitude``
        (the ``initial_attitude_sigma`` [rad], E, N, U), ``vertical``, ``step``,
        ``output_step``, ``stationary``. The arguments are those of
        :func:`insdesign.analyses.covariance.covariance_analysis`.
    """
    spec = ImuSpec.from_design(design)
    law = law_from_design(design) if law is None else law
    traj = build_trajectory(design) if trajectory is None else trajectory
    duration = float(design.mission.duration if duration is None else duration)
    step = float(design.analysis.covariance_step if step is None else step)
    auto = output_step is None and "analysis.output_step" not in design.explicit
    output_step = float(design.analysis.output_step if output_step is None else output_step)
    if not (step > 0 and math.isfinite(step)):
        raise DesignError(f"must be positive, got {step!r} s", "analysis.covariance_step")
    n_steps = max(1, int(round(duration / step)))
    t = np.arange(n_steps + 1) * step
    vertical = design.analysis.vertical_channel or "baro-damped"
    layout = ErrorStateLayout.from_spec(spec, terms, vertical,
                                        angle_axes=2 if "x" in law.axes else 1)
    nn = layout.n_nav
    att = np.broadcast_to(np.asarray(initial_attitude_sigma, float), (3,))
    sz0 = layout.initial_sigma(spec)
    if np.any(att):
        P0 = np.zeros((nn, nn))
        k = layout.names.index("phiE")
        P0[k:k + 3, k:k + 3] = np.diag(att ** 2)
        Pnz0, alignment = None, None
    else:
        if alignment is None:
            alignment = align(design, layout=layout, law=law, spec=spec, step=step)
        elif tuple(alignment.sensor_names) != tuple(layout.names[nn:]) or \
                tuple(alignment.state_names) != tuple(layout.names[:nn]):
            raise ArgumentError("alignment was computed for other error states than this "
                                "analysis; compute it with "
                                "insdesign.analyses.alignment.align(design, layout=...) on "
                                "the same layout")
        P0 = np.array(alignment.P_nav, float)
        Pnz0 = np.array(alignment.P_nz, float) if np.any(alignment.P_nz) else None
        sz0 = np.asarray(alignment.sensor_sigma, float)   # rate random walks: K sqrt(T)
    every = max(1, int(round(output_step / step)))
    if auto:       # a long mission's default outputs are bounded (MAX_DEFAULT_OUTPUTS)
        every = max(every, math.ceil(n_steps / MAX_DEFAULT_OUTPUTS))
    idx = np.unique(np.r_[np.arange(0, n_steps + 1, every), n_steps])
    # a stationary mission compacts to one law period; a flight is discretised and
    # propagated in windows, so that memory stays bounded for long missions
    stationary = bool(getattr(traj, "stationary", False))
    return SimpleNamespace(spec=spec, law=law, traj=traj, t=t, idx=idx, window=WINDOW_STEPS,
                           layout=layout, noise=noise_densities(spec), P0=P0, Pnz0=Pnz0,
                           sz0=sz0, alignment=alignment, attitude=att, vertical=vertical,
                           step=step, output_step=every * step, stationary=stationary)


def alignment_settings(setup: SimpleNamespace) -> dict:
    """The settings entries that record where the mission started (codes and numbers).

    Parameters
    ----------
    setup : SimpleNamespace
        From :func:`mission_setup`.

    Returns
    -------
    dict
        ``initial_alignment`` (``"attitude"`` or the alignment's mode),
        ``initial_attitude_sigma`` [rad], ``initial_sigma`` (the initial sigma of every
        navigation state, SI) and, after an alignment, its ``alignment`` settings.
    """
    al = setup.alignment
    nn = setup.layout.n_nav
    init = {n: float(math.sqrt(max(setup.P0[i, i], 0.0)))
            for i, n in enumerate(setup.layout.names[:nn])}
    if al is None:
        return {"initial_alignment": "attitude",
                "initial_attitude_sigma": setup.attitude.tolist(), "initial_sigma": init}
    return {"initial_alignment": al.mode, "initial_attitude_sigma": [0.0, 0.0, 0.0],
            "alignment": dict(al.settings), "initial_sigma": init}

"""Building a design's rotation law: the registry's lookup, heading isolation, the swing.

:func:`law_from_design` is the one place a design's ``[rotation]`` section becomes a
:class:`~insdesign.models.rotation.RotationLaw`: the class of ``rotation.law`` in the registry
(:mod:`insdesign.models.rotation.base`), wrapped by :func:`isolate_heading` when
``rotation.heading_isolation = "on"``, and its swing checked against the cable.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from insdesign.core.errors import DesignError
from insdesign.models.rotation.base import _D, LAWS, RotationLaw
from insdesign.models.rotation.isolation import HeadingHistory, HeadingIsolated

if TYPE_CHECKING:  # pragma: no cover
    from insdesign.design import Design

__all__ = ["law_from_design", "isolate_heading", "check_resolution", "MIN_STEPS",
           "MIN_SAMPLES"]

#: Covariance steps (``analysis.covariance_step``) that every interval of kind
#: ``"cycle"`` of a law (a period, a turn, a sweep between reversals, a rate lag) must
#: span. The engine integrates the rotating couplings over each step by 4-node
#: Gauss-Legendre quadrature: measured on the default design at rest for 1 h (final
#: horizontal sigma against a 0.05 s step), a sinusoid of 16 steps per period errs by
#: 8e-9, of 8 by 1.4e-7, of 4 by 3.1e-5, of 2 by 5.3 %, and of 1 step by a factor 650.
MIN_STEPS = 4
#: IMU samples (``imu.rate``) that every such interval must span: the strapdown
#: simulation integrates the sampled rates, and a turn of fewer samples is not a turn.
MIN_SAMPLES = 8


def _check_swing(law: RotationLaw, angle_range: ArrayLike) -> None:
    """Raise DesignError if the law's swing exceeds ``turntable.angle_range``."""
    if angle_range is None:
        return
    rng = np.broadcast_to(np.asarray(angle_range, float), (2,))
    sw = law.swing()
    for i, ax in enumerate(law.axes):
        limit = rng[0 if ax == "z" else 1]
        span = sw[i, 1] - sw[i, 0]
        if span > limit * (1 + 1e-9):
            what = "turns without end" if not math.isfinite(span) else \
                f"swings {_D(sw[i, 0]):.4g}..{_D(sw[i, 1]):.4g} deg (a span of " \
                f"{_D(span):.4g} deg)"
            raise DesignError(
                f"the {law.name} law {what} about the {ax} axis, more than "
                f"turntable.angle_range = {_D(limit):.4g} deg allows; reduce it, or set "
                f"turntable.angle_range = \"unlimited\" (slip rings)", law.key)


def law_from_design(design: "Design") -> RotationLaw:
    """Build the rotation law of a design's ``[rotation]`` section.

    A lookup of ``rotation.law`` in :data:`LAWS`, the class's
    :meth:`~RotationLaw.from_design`, and the check of the law's swing against
    ``turntable.angle_range`` (inner, outer; ``inf`` means slip rings); with
    ``rotation.heading_isolation = "on"`` the law is wrapped by :func:`isolate_heading`
    (its swing is then the mission's). Called during
    design validation, so every parameter problem raises
    :class:`~insdesign.core.errors.DesignError` naming the key (``rotation.<key>``).

    Also checks the law's resolution (:func:`check_resolution`) against
    ``analysis.covariance_step`` and ``imu.rate``.

    Parameters
    ----------
    design : Design
        A loaded design (:func:`insdesign.design.load_design`): its ``rotation``,
        ``turntable.angle_range``, ``analysis.covariance_step`` and ``imu.rate`` are
        read (SI); with heading isolation, its trajectory as well.

    Returns
    -------
    RotationLaw
        The law of ``rotation.law`` (a :class:`HeadingIsolated` wrapper of it with
        ``rotation.heading_isolation = "on"``).

    Raises
    ------
    DesignError
        If the law's parameters are invalid, the law needs more angle than
        ``turntable.angle_range`` allows, or it changes faster than the covariance step
        and the IMU rate resolve; the message names the key.
    """
    name = design.rotation.law
    if name not in LAWS:
        raise DesignError(f"unknown rotation law {name!r}", "rotation.law")
    law = LAWS[name].from_design(design)
    if getattr(design.rotation, "heading_isolation", "off") == "on":
        law = isolate_heading(law, design)
    _check_swing(law, design.turntable.angle_range)
    check_resolution(law, float(design.analysis.covariance_step), float(design.imu.rate))
    return law


def check_resolution(law: RotationLaw, step: float, imu_rate: float) -> None:
    """Raise DesignError if the law changes faster than the analyses can represent.

    The criterion: every interval of kind ``"cycle"`` of
    :meth:`~insdesign.models.rotation.RotationLaw.time_scales` spans at least :data:`MIN_STEPS`
    covariance steps and :data:`MIN_SAMPLES` IMU samples; every non-zero ``"dwell"`` at
    least one of each (a rest shorter than a step or a sample merges the turns around
    it). A zero dwell is allowed.

    Parameters
    ----------
    law : RotationLaw
        The law; its :meth:`~insdesign.models.rotation.RotationLaw.time_scales` are
        checked.
    step : float
        ``analysis.covariance_step`` [s].
    imu_rate : float
        ``imu.rate`` [Hz].

    Raises
    ------
    DesignError
        Naming the law's key, its value, the limit, and what would pass.
    """
    dt = 1.0 / imu_rate
    for key, value, kind in law.time_scales():
        if kind == "dwell" and value == 0:
            continue
        n_step, n_imu = (MIN_STEPS, MIN_SAMPLES) if kind == "cycle" else (1, 1)
        need = max(n_step * step, n_imu * dt)
        if value < need * (1 - 1e-9):
            what = {"cycle": "the law turns through a period, turn, sweep or lag of",
                    "dwell": "the law rests for"}[kind]
            limit = (f"at least {n_step} covariance step{'s' if n_step > 1 else ''} "
                     f"(analysis.covariance_step = {step:g} s) and {n_imu} IMU "
                     f"sample{'s' if n_imu > 1 else ''} (imu.rate = {imu_rate:g} Hz)")
            fix = (f"make it at least {need:g} s" if kind == "cycle" else
                   f"make it 0 or at least {need:g} s")
            raise DesignError(
                f"{what} {value:.6g} s here, faster than the analyses can represent: "
                f"each such interval needs {limit}, i.e. {need:g} s; {fix}, or set "
                f"analysis.covariance_step <= {value / n_step:.3g} s and imu.rate >= "
                f"{n_imu / value:.3g} Hz", key)


def isolate_heading(law: RotationLaw, design: "Design") -> RotationLaw:
    """``law`` with its inner axis commanded relative to the navigation frame along the
    design's trajectory (:class:`insdesign.models.rotation.isolation.HeadingIsolated`).

    Parameters
    ----------
    law : RotationLaw
        The commanded law, relative to the navigation frame (for its inner axis).
    design : Design
        The design whose trajectory (:func:`insdesign.models.trajectory.build_trajectory`)
        gives the vehicle's heading the inner axis takes out.

    Returns
    -------
    RotationLaw
        A :class:`~insdesign.models.rotation.isolation.HeadingIsolated` law: inner angle
        ``alpha_cmd(t) + cos(beta(t)) (psi(t) - psi(0))``, the outer axis as commanded.
    """
    from insdesign.models.trajectory import build_trajectory
    return HeadingIsolated(law, HeadingHistory(build_trajectory(design)))

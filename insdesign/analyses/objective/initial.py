"""The mission's initial state in the objective: the design's alignment and its response.

The mission starts from the joint covariance that :func:`insdesign.analyses.alignment.align`
leaves (the module docstring there states the model): the navigation error ``x0`` with
covariance ``P_nn`` and its cross covariance ``P_nz`` with the *true* sensor errors ``z``
(the IMU is not recalibrated). With ``Y_j = S Phi(t_j, 0)`` the horizontal rows of the
transition matrix to end time ``t_j`` and ``k_cj`` the horizontal error at ``t_j`` per
unit of sensor state ``c`` (a random constant, or the initial value of a Gauss-Markov
state, whose response decays as ``exp(-t / tau)``), the horizontal error is
``dp_j = Y_j x0 + sum_c k_cj z_c + (noise)``, so the initial state adds to its 2 x 2
covariance

    Y_j P_nn Y_j^T + sum_c (Y_j P_nz[:, c] k_cj^T + k_cj P_nz[:, c]^T Y_j^T),

the second sum being the correlation that lets a gyrocompass cancel the east gyro bias
and levelling the accelerometer biases while the block does not turn. The sensor
states' own terms (``sigma_c^2 k_cj k_cj^T``, the Gauss-Markov and white-noise forms)
are the other source terms of :mod:`insdesign.analyses.objective.evaluation`; together they are
the covariance (8) started from the alignment, exactly (the same model as
:func:`insdesign.analyses.covariance.covariance_analysis`).

Modes (``alignment.mode``): ``"perfect"`` adds nothing; ``"given"`` and a gyrocompass
with ``alignment.rotation = "none"`` do not depend on the law (computed once); with
``alignment.rotation = "law"`` the block turns by the candidate law during the
gyrocompass, so the alignment is recomputed for every law, by the compiled filter of
:func:`insdesign.kernels.gyrocompass.gyrocompass_filter` (:func:`fast_gyrocompass`), and
cached by the law's angles over the alignment.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from insdesign.models.error_model.layout import ErrorStateLayout
from insdesign.models.error_model.pinson import NAV_STATES, nav_indices

__all__ = ["InitialState", "InitialAlignment", "SENSOR_SOURCE", "sensor_kernel_index"]

#: Sensor-state prefix of :class:`~insdesign.models.error_model.ErrorStateLayout` -> the
#: objective's source group (:data:`insdesign.analyses.objective.SOURCES`).
SENSOR_SOURCE = {"ba": "accel.bias", "bg": "gyro.bias", "gma": "accel.bias_instability",
                 "gmg": "gyro.bias_instability", "sfa": "accel.scale_factor",
                 "sfg": "gyro.scale_factor", "asg": "gyro.scale_factor_asymmetry",
                 "ma": "accel.misalignment", "mg": "gyro.misalignment"}

#: Most alignments kept per objective for ``alignment.rotation = "law"``.
CACHE_SIZE = 256


def sensor_kernel_index(name: str) -> tuple[str, int, int] | None:
    """Where the compiled pass keeps the response of sensor state ``name``.

    Returns ``(array, triad, row)``: ``("dp", t, 3 u + i)`` for a random constant (``t``
    0 gyro, 1 accel; ``u`` 0 bias, 1-3 the signal ``sig_u-1``, 4 ``|sig_i|``; ``i`` the
    sensor axis), ``("dg", t, i)`` for a Gauss-Markov state, None for a state that does
    not reach the navigation solution (the turntable angle sensor).
    """
    kind, _, sub = name.partition("_")
    if kind not in SENSOR_SOURCE:
        return None
    ax = "xyz"
    t = 0 if kind.endswith("g") else 1
    if kind in ("ba", "bg"):
        return "dp", t, ax.index(sub)
    if kind in ("gma", "gmg"):
        return "dg", t, ax.index(sub)
    if kind in ("sfa", "sfg"):
        i = ax.index(sub)
        return "dp", t, 3 * (1 + i) + i
    if kind == "asg":
        return "dp", 0, 12 + ax.index(sub)
    i, j = ax.index(sub[0]), ax.index(sub[1])            # ma_ij, mg_ij
    return "dp", t, 3 * (1 + j) + i


@dataclass
class InitialState:
    """The joint covariance the mission starts from, on the 9 navigation states.

    Attributes
    ----------
    P_nn : ndarray (9, 9)
        Covariance of the initial navigation error (states :data:`NAV_STATES`, SI).
    P_nz : ndarray (9, nz)
        Its cross covariance with the true sensor errors.
    sensor_names : tuple of str
        The sensor states (the error-state layout's names).
    settings : dict
        The alignment's settings (:attr:`insdesign.analyses.alignment.AlignmentResult.settings`).
    """

    P_nn: NDArray
    P_nz: NDArray
    sensor_names: tuple
    settings: dict = field(default_factory=dict)
    cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def zero(self) -> bool:
        """True for a perfect alignment (nothing to add)."""
        z = self.cache.get("zero")
        if z is None:
            z = self.cache["zero"] = not (np.any(self.P_nn) or np.any(self.P_nz))
        return z


class InitialAlignment:
    """The design's alignment for each candidate law (cached).

    Parameters
    ----------
    design : Design
    spec : ImuSpec
    vertical : str
        The objective's vertical channel (``analysis.vertical_channel``).
    fast : bool
        For ``alignment.rotation = "law"``: the compiled filter
        (:func:`fast_gyrocompass`) instead of :func:`insdesign.analyses.alignment.align`.
    """

    def __init__(self, design, spec, vertical: str, fast: bool = True):
        self.design = design
        self.spec = spec
        self.vertical = vertical or "baro-damped"
        a = design.alignment
        self.mode = a.mode
        self.rotation = a.rotation if a.mode == "gyrocompass" else "none"
        self.law_dependent = self.mode == "gyrocompass" and self.rotation == "law"
        self.step = float(design.analysis.covariance_step)
        self.fast = bool(fast)
        self._fixed: InitialState | None = None
        self._cache: dict = {}
        self._keep = nav_indices(self.vertical)
        self._gc = None
        self._layouts: dict = {}

    def layout(self, law) -> ErrorStateLayout:
        """The mission's error-state layout for ``law`` (as the covariance builds it)."""
        n = 2 if "x" in law.axes else 1
        if n not in self._layouts:
            self._layouts[n] = ErrorStateLayout.from_spec(self.spec, None, self.vertical,
                                                          angle_axes=n)
        return self._layouts[n]

    def _embed(self, res) -> InitialState:
        nz = res.P_nz.shape[1]
        Pnn = np.zeros((9, 9))
        Pnz = np.zeros((9, nz))
        k = self._keep
        Pnn[np.ix_(k, k)] = res.P_nav
        Pnz[k] = res.P_nz
        return InitialState(Pnn, Pnz, tuple(res.sensor_names), dict(res.settings))

    def for_law(self, law) -> InitialState:
        """The initial state the mission starts from when it flies ``law``."""
        from insdesign.analyses.alignment import align
        if not self.law_dependent:
            if self._fixed is None:
                from insdesign.models.rotation import NoRotation
                ref = NoRotation(law.axes[0])
                self._fixed = self._embed(align(self.design, layout=self.layout(ref),
                                                law=ref, spec=self.spec, step=self.step))
            return self._fixed
        key = self._key(law)
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        if self.fast:
            from insdesign.analyses.objective.gyrocompass import FastGyrocompass
            if self._gc is None:
                self._gc = FastGyrocompass(self.design, self.spec, self.vertical, self.step)
            res = self._gc.align(law, self.layout(law))
        else:
            res = align(self.design, layout=self.layout(law), law=law, spec=self.spec,
                        step=self.step)
        st = self._embed(res)
        if len(self._cache) >= CACHE_SIZE:
            self._cache.clear()
        self._cache[key] = st
        return st

    def _key(self, law) -> str:
        """The law's angles and rates over the alignment, hashed (two laws that turn
        alike during the alignment share it)."""
        T = float(self.design.alignment.duration)
        t = np.linspace(0.0, T, 513)
        ang, rate, _ = law.evaluate(t)
        h = hashlib.sha1(np.ascontiguousarray(ang).tobytes())
        h.update(np.ascontiguousarray(rate).tobytes())
        h.update(repr(tuple(law.axes)).encode())
        return h.hexdigest()


def nav_names() -> tuple:
    """The 9 navigation states of :class:`InitialState` (:data:`NAV_STATES`)."""
    return tuple(NAV_STATES)

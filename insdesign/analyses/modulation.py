"""Modulation analysis of a rotation law: what a turning sensor block leaves behind.

Over one period ``T`` of a law, a constant error ``e_s`` of a sensor triad (gyro drift or
accelerometer bias, resolved in the block frame s) reaches the navigation frame as
``C_ns(t) e_s`` (eqs. 7, 10); its mean is ``mean(C_ns) e_s``, and the design condition
(11) asks for the horizontal rows of ``mean(C_ns)`` to vanish. The rotation itself
creates *rectified* errors: a scale-factor error ``k_j`` and a misalignment ``m_ij``
multiply the turntable rate ``omega_bs_s`` seen by the gyros, giving the navigation-frame
drift ``mean(C_ns[:, i] omega_j) E_ij`` with ``E`` the gyro error matrix (scale factors
on the diagonal, misalignments off it); a scale-factor asymmetry multiplies ``|omega_j|``.

What persists through the dwells
--------------------------------
A zero mean drift is not the whole story. Each turn of an indexing law leaves an attitude
error *step*: a scale-factor error ``k_j`` of the gyro about which the block turns
through ``Delta`` adds ``k_j Delta C_ns[:, j]`` to the attitude error ``phi`` (eq. 7,
``phi' = ... + C_ns dw_s``; during a turn about sensor axis j the column ``C_ns[:, j]``
is fixed), and the step persists through the dwell until the next turn. The steps of a
cycle may sum to zero (zero mean drift) while the staircase they build does not average
to zero: with ``f(t) = C_ns[n, i](t) omega_j(t)`` (the drift per unit ``E_ij``) and
``T = mean f`` its mean drift, the attitude error per unit error is ``phi(t) = T t + p(t)``
with ``p`` periodic, and the **cycle-mean attitude error** is::

    A[n, i, j] = mean_t p(t) = (1/P) int_0^P int_0^t (f - T) dtau dt
               = int_0^P (1 - tau / P) (f(tau) - T) dtau                        [rad]

(exchanging the order of integration). For instant turns ``A = sum_k s_k (1 - t_k / P)``
over the steps ``s_k`` at times ``t_k`` (for a cosine-rate turn symmetric about its
centre, ``t_k`` is the centre, exactly). ``A E_ij`` is an attitude error held for the
whole mission: a horizontal part is a tilt (a Schuler oscillation of amplitude about
``R |A_h| E_ij`` and, through the Earth rate, a slow heading drift) and a vertical part
a heading error, whose position error grows at about ``R Omega cos(L) |A_U| E_ij`` per
second. The asymmetry's offset takes ``|omega_j|`` for ``omega_j``. These are
:attr:`ModulationResult.rate_offset` and its summaries; the cycle-mean offset of a
constant bias (the same integral with ``f = C_ns``) is
:attr:`ModulationMetrics.offset`.

Averages are exact: a smooth periodic law is averaged by the periodic trapezoid rule
(spectrally accurate); a piecewise law by Gauss-Legendre quadrature on each smooth piece
between its :meth:`~insdesign.models.rotation.RotationLaw.breakpoints`.

Definitions of the summary fractions
------------------------------------
``horizontal_residual_fraction``
    The largest singular value of the 2x3 horizontal block ``mean(C_ns)[0:2, :]`` (rows
    East, North): the largest horizontal navigation-frame bias, per unit magnitude, left
    by a constant bias of any direction in the sensor block. 0 means every constant bias
    is cancelled horizontally; 1 means some bias survives whole.
``vertical_residual_fraction``
    The norm of the Up row ``mean(C_ns)[2, :]``: the largest vertical bias left by a
    unit constant bias of any direction.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass, field
from decimal import Decimal, localcontext
from functools import lru_cache
from typing import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import j0, jn_zeros

# metrics beyond the mean (insdesign.analyses.modulation_metrics), re-exported here
from insdesign.analyses.modulation_metrics import (
    BAND_WIDTH,
    HARMONIC_THRESHOLD,
    SCHULER_ENVELOPE,
    ModulationMetrics,
    Resonance,
    SchulerCycle,
    modulation_metrics,
    schuler_cycle_resonances,
    schuler_cycle_warnings,
)
from insdesign.core.errors import ArgumentError
from insdesign.core.tables import Tabular
from insdesign.models.rotation import RotationLaw

# ------------------------------------------------------------------ closed forms

def sinusoidal_residual(amplitude: ArrayLike) -> NDArray:
    """Mean of ``cos(phi_m sin theta)`` over a period: ``J0(phi_m)`` (eq. 13).

    Parameters
    ----------
    amplitude : array_like
        ``phi_m`` [rad].

    Returns
    -------
    ndarray
        The fraction of a constant horizontal bias that survives the sinusoidal law
        about the vertical (the mean of ``sin(phi_m sin theta)`` is zero).
    """
    return j0(np.asarray(amplitude, float))


def _j0_decimal(x: float) -> Decimal:
    """J0(x) by its power series (13) in 60-digit decimal arithmetic (x up to about 100)."""
    with localcontext() as ctx:
        ctx.prec = 60
        q = (Decimal(x) / 2) ** 2
        term = total = Decimal(1)
        k = 0
        while k <= q or abs(term) > Decimal("1e-45"):
            k += 1
            term = -term * q / (k * k)
            total += term
        return total


def compensating_amplitudes(k: int = 1) -> NDArray:
    """The first ``k`` amplitudes [rad] that cancel a constant horizontal bias: zeros of J0.

    The zeros of ``J0(phi_m)`` (eq. 13), each the double nearest the true zero: scipy's
    ``jn_zeros`` located, then the best of it and its two neighbouring doubles by the
    series (13) in 60-digit arithmetic (``jn_zeros(0, 1)`` is one ulp low). The first,
    :data:`J0_ZERO`, is 2.404826 rad = 137.79 deg (the paper's "138 deg").

    Parameters
    ----------
    k : int
        How many zeros, at least 1.

    Raises
    ------
    ArgumentError
        If ``k`` is not a positive whole number.
    """
    try:
        n = operator.index(k)
    except TypeError:
        raise ArgumentError(f"k must be a positive whole number of zeros, got {k!r}") from None
    if n < 1:
        raise ArgumentError(f"k must be a positive whole number of zeros, got {k!r}")
    out = []
    for x in jn_zeros(0, n):
        near = (np.nextafter(x, -np.inf), x, np.nextafter(x, np.inf))
        out.append(min(near, key=lambda y: abs(_j0_decimal(float(y)))))
    return np.array(out, dtype=float)


#: The first zero of J0 [rad] (2.404825557695773, 137.79 deg), the double nearest it: the
#: paper's amplitude of the sinusoidal law, eq. (13). The one home of this number; the
#: optimiser, the report and the studies take it from here.
J0_ZERO: float = float(compensating_amplitudes(1)[0])


def mean_rate_ratio(amplitude: ArrayLike) -> NDArray:
    """Mean-rate ratio of the sinusoidal law to the uniform law, ``4 phi_m / 720 deg``.

    Over one period the sinusoidal law turns through ``4 phi_m``, the uniform law
    (0 -> 360 -> 0 deg) through 720 deg; at equal periods the mean ``|rate|`` scales alike.
    At ``phi_m = 137.79 deg`` it is 0.7655 (the paper's "23% lower").
    """
    return 4.0 * np.asarray(amplitude, float) / (4.0 * math.pi)


# ------------------------------------------------------------------ quadrature

_GL_ORDER = 32


@lru_cache(maxsize=8)
def _leggauss(m: int) -> tuple[NDArray, NDArray]:
    x, w = np.polynomial.legendre.leggauss(m)
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w


def _nodes(law: RotationLaw, window: float, n_samples: int) -> tuple[NDArray, NDArray, str]:
    """Quadrature nodes and weights (summing to 1) over one averaging window."""
    if not math.isfinite(window):
        return np.zeros(1), np.ones(1), "constant"
    bp = np.asarray(law.breakpoints(), float)
    if math.isfinite(law.period) and window > law.period:     # repeat over the window
        reps = math.ceil(window / law.period)
        bp = (bp[None, :] + law.period * np.arange(reps)[:, None]).ravel()
    bp = np.unique(np.clip(bp, 0.0, window))
    if bp[0] > 0:
        bp = np.r_[0.0, bp]
    if bp[-1] < window:
        bp = np.r_[bp, window]
    if len(bp) == 2 and window == law.period:
        n = int(n_samples)
        t = np.arange(n) * (window / n)
        return t, np.full(n, 1.0 / n), f"periodic trapezoid, {n} nodes"
    # each smooth piece is split into sub-intervals of _GL_ORDER nodes, about in
    # proportion to its length, so that the whole window gets about n_samples nodes
    pieces = len(bp) - 1
    lengths = np.diff(bp)
    sub = np.maximum(1, np.ceil(n_samples * lengths / window / _GL_ORDER)).astype(int)
    edges = np.concatenate([np.linspace(bp[i], bp[i + 1], sub[i] + 1)[:-1]
                            for i in range(pieces)] + [[bp[-1]]])
    x, w = _leggauss(_GL_ORDER)
    a, b = edges[:-1, None], edges[1:, None]
    t = (0.5 * (b - a) * x + 0.5 * (b + a)).ravel()
    wt = (0.5 * (b - a) * w).ravel()
    wt /= wt.sum()                       # = window / window, without the rounding drift
    return t, wt, (f"Gauss-Legendre, {_GL_ORDER} nodes on each of {len(edges) - 1} "
                   f"sub-intervals of {pieces} smooth pieces")


def _wsum(w: NDArray, X: NDArray) -> NDArray:
    """``sum_k w[k] X[k]`` by pairwise summation (rounding error ~ log N, not N)."""
    Y = np.ascontiguousarray(np.moveaxis(w.reshape((-1,) + (1,) * (X.ndim - 1)) * X, 0, -1))
    return Y.sum(axis=-1)


# ------------------------------------------------------------------ the result

@dataclass
class ModulationResult(Tabular):
    """What a rotation law leaves of constant and rate-proportional sensor errors.

    A :class:`~insdesign.core.tables.Tabular` of one row per sensor axis (``x``, ``y``,
    ``z``): what survives of a bias on it into each navigation axis (the column of
    ``mean_C_ns``), its horizontal residual, and the drift per unit scale-factor error and
    asymmetry of its gyro; ``.to_pandas()``, ``.export(path)`` and ``.plot()``. Values
    within :attr:`abserr` are zero to the precision of the computation and are shown so.

    Attributes
    ----------
    law : str
        :meth:`RotationLaw.describe` of the law.
    axes : tuple of str
        The turntable axes.
    period : float
        Averaging window [s] (the law's period).
    mean_C_ns : ndarray (3, 3)
        ``mean(C_ns)``: entry (n, s) is the fraction of a constant bias on sensor axis s
        that survives into navigation axis n (E, N, U).
    horizontal_residual_fraction, vertical_residual_fraction : float
        See the module docstring (largest singular value of the horizontal rows; norm of
        the Up row).
    residual_by_sensor_axis : ndarray (3,)
        Horizontal surviving fraction of a bias on each sensor axis x, y, z (column norms
        of the horizontal block).
    rate_rectification : ndarray (3, 3, 3) [rad/s]
        ``T[n, i, j] = mean(C_ns[n, i] omega_bs_s[j])``: navigation-frame drift per unit
        gyro error-matrix entry ``E_ij`` (scale factor ``i == j``, misalignment ``i != j``).
    scale_factor_rectification : ndarray (3, 3) [rad/s]
        ``T[n, j, j]``: drift on nav axis n per unit scale-factor error of gyro j.
    asymmetry_rectification : ndarray (3, 3) [rad/s]
        ``mean(C_ns[n, j] |omega_j|)``: drift per unit scale-factor asymmetry of gyro j.
    scale_factor_horizontal, scale_factor_vertical : float [rad/s]
        Largest singular value of the horizontal rows / norm of the Up row of
        ``scale_factor_rectification``: worst drift per unit scale-factor error.
    asymmetry_horizontal, asymmetry_vertical : float [rad/s]
        The same for ``asymmetry_rectification``.
    misalignment_horizontal, misalignment_vertical : float [rad/s]
        Largest horizontal norm / largest ``|Up|`` entry of ``T[:, i, j]`` over ``i != j``:
        worst drift per unit (radian) misalignment.
    rate_offset : ndarray (3, 3, 3) [rad]
        ``A[n, i, j] = int_0^P (1 - tau/P) (C_ns[n, i] omega_j - T[n, i, j]) dtau``: the
        cycle-mean attitude error per unit gyro error-matrix entry ``E_ij`` that the
        rectified turn steps leave through the dwells (module docstring, "What persists
        through the dwells"). ``scale_factor_offset`` (3, 3) is ``A[n, j, j]`` and
        ``asymmetry_offset`` (3, 3) the same with ``|omega_j|``.
    scale_factor_offset_horizontal, scale_factor_offset_vertical : float [rad]
        Largest horizontal column norm / largest ``|Up|`` entry of ``scale_factor_offset``:
        the worst persistent tilt / heading error per unit scale-factor error of one gyro.
    asymmetry_offset_horizontal, asymmetry_offset_vertical : float [rad]
        The same for ``asymmetry_offset``.
    misalignment_offset_horizontal, misalignment_offset_vertical : float [rad]
        The same over the misalignments ``A[:, i, j]``, ``i != j`` (per radian).
    mean_rate, peak_rate, peak_acceleration : ndarray (n_axes,)
        Mean ``|rate|`` [rad/s], peak ``|rate|`` [rad/s] and peak ``|acceleration|``
        [rad/s^2] per
        axis (``inf`` acceleration for an ideal law with instant reversals).
    swing : ndarray (n_axes, 2) [rad]
        Minimum and maximum angle per axis; ``swing_span`` is max - min.
    needs_slip_rings : bool
        True if some axis swings through more than one turn (a span above 360 deg, or
        turning without end). Whether a given cable will do is ``cable_ok``.
    angle_range : ndarray (n_axes,) or None [rad]
        The turntable's cable range per axis, when given; ``cable_ok`` says whether the
        swing fits it.
    quadrature : str
        How the averages were computed.
    abserr : dict
        Bound on the absolute rounding error of each averaged quantity (name -> bound,
        in the quantity's SI unit): a computed value below it is zero to the precision of
        the computation. An average ``sum_k w_k f(t_k)`` with weights ``w_k >= 0``
        summing to 1 errs by at most the error of one sample plus that of the pairwise
        sum, ``eps (c + log2 N + max|phi|) max|f|``: a DCM entry carries a few ulps of its
        trigonometric factors and products (``c = 8``) and the rounding of the angle
        itself (``eps |phi|``); ``N`` is the number of nodes; ``|f| <= 1`` for ``C_ns``
        and ``|f| <= max|omega|`` for the rate-weighted averages. The quadrature's own
        error is far below this for the laws here (spectral for a smooth periodic law,
        32-node Gauss-Legendre on sub-intervals for a piecewise one). The derived
        fractions and norms take the bound of the entries times ``sqrt`` of the number
        of entries they combine (a singular value moves by at most the Frobenius norm of
        the perturbation).
    """

    law: str
    axes: tuple
    period: float
    mean_C_ns: NDArray
    horizontal_residual_fraction: float
    vertical_residual_fraction: float
    residual_by_sensor_axis: NDArray
    rate_rectification: NDArray
    scale_factor_rectification: NDArray
    asymmetry_rectification: NDArray
    scale_factor_horizontal: float
    scale_factor_vertical: float
    asymmetry_horizontal: float
    asymmetry_vertical: float
    misalignment_horizontal: float
    misalignment_vertical: float
    rate_offset: NDArray
    scale_factor_offset: NDArray
    asymmetry_offset: NDArray
    scale_factor_offset_horizontal: float
    scale_factor_offset_vertical: float
    asymmetry_offset_horizontal: float
    asymmetry_offset_vertical: float
    misalignment_offset_horizontal: float
    misalignment_offset_vertical: float
    mean_rate: NDArray
    peak_rate: NDArray
    peak_acceleration: NDArray
    swing: NDArray
    swing_span: NDArray
    needs_slip_rings: bool
    angle_range: NDArray | None = None
    cable_ok: bool | None = None
    quadrature: str = ""
    units: dict = field(default_factory=lambda: dict(UNITS))
    abserr: dict = field(default_factory=dict)

    _index = "sensor_axis"

    def _denoised(self, name: str) -> NDArray:
        """``getattr(self, name)`` with the values within ``abserr[name]`` set to 0."""
        v = np.array(getattr(self, name), float)
        v[np.abs(v) <= self.abserr.get(name, 0.0)] = 0.0
        return v

    def _columns(self) -> tuple[dict, dict]:
        C = self._denoised("mean_C_ns")
        sf = self._denoised("scale_factor_rectification")
        asym = self._denoised("asymmetry_rectification")
        cols = {"sensor_axis": np.array(["x", "y", "z"]),
                "residual": self._denoised("residual_by_sensor_axis")}
        units = {"residual": "1"}
        for n, c in enumerate("ENU"):
            cols[f"mean_C_ns_{c}"], units[f"mean_C_ns_{c}"] = C[n], "1"
        for n, c in enumerate("ENU"):
            cols[f"scale_factor_drift_{c}"] = sf[n]
            cols[f"asymmetry_drift_{c}"] = asym[n]
            units[f"scale_factor_drift_{c}"] = units[f"asymmetry_drift_{c}"] = "rad/s"
        return cols, units

    def plot(self, axes=None):
        """Per sensor axis: what survives of a constant bias into each navigation axis,
        and the navigation drift per ppm of gyro scale-factor error, in display units
        (values within :attr:`abserr` shown as zero).

        Parameters
        ----------
        axes : sequence of 2 matplotlib Axes, optional

        Returns
        -------
        matplotlib.figure.Figure
        """
        from insdesign.core.figures import Panel, Series, plot_panels
        C = self._denoised("mean_C_ns")
        sf = self._denoised("scale_factor_rectification") * 1e-6      # per ppm
        enu = "ENU"
        return plot_panels(["x", "y", "z"], "", "sensor axis", [
            Panel("surviving fraction of a constant bias", "1",
                  [Series(f"into {c}", C[n]) for n, c in enumerate(enu)], kind="bar"),
            Panel("drift per ppm of gyro scale factor", "rad/s",
                  [Series(f"into {c}", sf[n]) for n, c in enumerate(enu)], kind="bar")],
            title=f"modulation analysis: {self.law}", axes=axes, ncols=2)

    def to_dict(self) -> dict:
        """SI values (JSON-ready through :func:`insdesign.core.files.dumps`) and ``units``.

        Scalars ``mean_rate``, ``peak_rate`` and ``swing`` summarise the axes (the
        largest over axes; ``swing`` is the largest span); per-axis values are in
        ``*_per_axis`` and ``swing_min_max``.
        """
        ax = list(self.axes)
        return {
            "law": self.law,
            "axes": ax,
            "period": self.period,
            "horizontal_residual_fraction": self.horizontal_residual_fraction,
            "vertical_residual_fraction": self.vertical_residual_fraction,
            "mean_C_ns": self.mean_C_ns,
            "residual_by_sensor_axis": self.residual_by_sensor_axis,
            "mean_rate": float(np.max(self.mean_rate)),
            "peak_rate": float(np.max(self.peak_rate)),
            "peak_acceleration": float(np.max(self.peak_acceleration)),
            "swing": float(np.max(self.swing_span)),
            "mean_rate_per_axis": dict(zip(ax, self.mean_rate)),
            "peak_rate_per_axis": dict(zip(ax, self.peak_rate)),
            "peak_acceleration_per_axis": dict(zip(ax, self.peak_acceleration)),
            "swing_min_max": dict(zip(ax, self.swing)),
            "needs_slip_rings": self.needs_slip_rings,
            "angle_range": None if self.angle_range is None else dict(zip(ax,
                                                                          self.angle_range)),
            "cable_ok": self.cable_ok,
            "scale_factor_rectification": self.scale_factor_rectification,
            "asymmetry_rectification": self.asymmetry_rectification,
            "rate_rectification": self.rate_rectification,
            "scale_factor_horizontal": self.scale_factor_horizontal,
            "scale_factor_vertical": self.scale_factor_vertical,
            "asymmetry_horizontal": self.asymmetry_horizontal,
            "asymmetry_vertical": self.asymmetry_vertical,
            "misalignment_horizontal": self.misalignment_horizontal,
            "misalignment_vertical": self.misalignment_vertical,
            "rate_offset": self.rate_offset,
            "scale_factor_offset": self.scale_factor_offset,
            "asymmetry_offset": self.asymmetry_offset,
            "scale_factor_offset_horizontal": self.scale_factor_offset_horizontal,
            "scale_factor_offset_vertical": self.scale_factor_offset_vertical,
            "asymmetry_offset_horizontal": self.asymmetry_offset_horizontal,
            "asymmetry_offset_vertical": self.asymmetry_offset_vertical,
            "misalignment_offset_horizontal": self.misalignment_offset_horizontal,
            "misalignment_offset_vertical": self.misalignment_offset_vertical,
            "quadrature": self.quadrature,
            "abserr": dict(self.abserr),
            "units": dict(self.units),
        }


UNITS = {
    "period": "s", "horizontal_residual_fraction": "1", "vertical_residual_fraction": "1",
    "mean_C_ns": "1", "residual_by_sensor_axis": "1",
    "mean_rate": "rad/s", "peak_rate": "rad/s", "peak_acceleration": "rad/s^2",
    "swing": "rad", "mean_rate_per_axis": "rad/s", "peak_rate_per_axis": "rad/s",
    "peak_acceleration_per_axis": "rad/s^2", "swing_min_max": "rad", "angle_range": "rad",
    "scale_factor_rectification": "rad/s", "asymmetry_rectification": "rad/s",
    "rate_rectification": "rad/s", "scale_factor_horizontal": "rad/s",
    "scale_factor_vertical": "rad/s", "asymmetry_horizontal": "rad/s",
    "asymmetry_vertical": "rad/s", "misalignment_horizontal": "rad/s",
    "misalignment_vertical": "rad/s", "rate_offset": "rad", "scale_factor_offset": "rad",
    "asymmetry_offset": "rad", "scale_factor_offset_horizontal": "rad",
    "scale_factor_offset_vertical": "rad", "asymmetry_offset_horizontal": "rad",
    "asymmetry_offset_vertical": "rad", "misalignment_offset_horizontal": "rad",
    "misalignment_offset_vertical": "rad", "abserr": "the SI unit of each quantity",
}


# ------------------------------------------------------------------ the analysis

def analyze(law: RotationLaw, C_nb: ArrayLike | Callable | None = None,
            n_samples: int = 4096, angle_range: ArrayLike | None = None,
            window: float | None = None) -> ModulationResult:
    """Modulation analysis of ``law`` over one period (eqs. 7, 10, 11, 13).

    Parameters
    ----------
    law : RotationLaw
    C_nb : (3, 3) array_like, or callable, optional
        Body attitude ``C_nb``: a constant DCM, or a function of time [s] returning
        ``t.shape + (3, 3)`` for a turning aircraft. Identity (level, heading north) by
        default.
    n_samples : int
        Quadrature nodes over the period: a law smooth over the whole period gets this
        many periodic-trapezoid nodes; a piecewise law about this many Gauss-Legendre
        nodes (32 per sub-interval, at least one sub-interval per smooth piece).
    angle_range : array_like, optional
        ``turntable.angle_range`` [rad] (inner, outer; ``inf`` = slip rings), to report
        whether a cable will do.
    window : float, optional
        Averaging window [s]; the law's period by default (1 s for ``none``).

    Returns
    -------
    ModulationResult

    Raises
    ------
    ArgumentError
        If ``n_samples`` is not a whole number of at least 8, ``window`` is not a positive
        finite time, or ``C_nb`` (or what it returns) has the wrong shape.
    """
    try:
        n_samples = operator.index(n_samples)
    except TypeError:
        raise ArgumentError(f"n_samples must be a whole number of quadrature nodes, got "
                            f"{n_samples!r}") from None
    if n_samples < 8:
        raise ArgumentError(f"n_samples must be at least 8 quadrature nodes, got {n_samples}")
    if window is None:
        window = law.period if math.isfinite(law.period) else 1.0
    try:
        window = float(window)
    except (TypeError, ValueError):
        raise ArgumentError(f"window must be a time in s, got {window!r}") from None
    if not (math.isfinite(window) and window > 0):
        raise ArgumentError(f"window must be a positive, finite time in s, got {window!r}")
    t, w, how = _nodes(law, window, n_samples)
    ang, rate, acc = law.evaluate(t)
    C_bs = law.C_bs(t)
    if C_nb is None:
        C_ns = C_bs
    elif callable(C_nb):
        C = np.asarray(C_nb(t), float)
        if C.shape not in ((3, 3), C_bs.shape):
            raise ArgumentError(f"C_nb(t) must return shape t.shape + (3, 3) = "
                                f"{C_bs.shape} (or (3, 3)), got {C.shape}")
        C_ns = C @ C_bs
    else:
        C_nb = np.asarray(C_nb, float)
        if C_nb.shape != (3, 3):
            raise ArgumentError(f"C_nb must be a 3x3 DCM or a callable of time, got shape "
                                f"{C_nb.shape}")
        C_ns = C_nb @ C_bs
    om = law.omega_bs_s(t)                              # (N, 3)
    mean_C = _wsum(w, C_ns)
    T = _wsum(w, C_ns[:, :, :, None] * om[:, None, None, :])
    asym = _wsum(w, C_ns * np.abs(om)[:, None, :])
    sf = np.stack([T[:, j, j] for j in range(3)], axis=1)

    def hv(M):
        return float(np.linalg.svd(M[:2], compute_uv=False)[0]), float(np.linalg.norm(M[2]))

    h_frac, v_frac = hv(mean_C)
    sf_h, sf_v = hv(sf)
    as_h, as_v = hv(asym)
    off = [(i, j) for i in range(3) for j in range(3) if i != j]
    mis_h = max(float(np.linalg.norm(T[:2, i, j])) for i, j in off)
    mis_v = max(float(abs(T[2, i, j])) for i, j in off)

    # cycle-mean attitude error of the rectified turn steps (module docstring):
    # A = int_0^P (1 - tau/P) (f - mean f) dtau, with the weights of the same quadrature
    # (the periodic trapezoid gives its first node full weight; the weight (1 - tau/P)
    # is not periodic, so that node takes half, the trapezoid's end correction)
    lin = w * (1.0 - t / window)
    if how.startswith("periodic trapezoid"):
        lin[0] -= 0.5 * w[0]
    lin *= window
    half = float(lin.sum())                                  # = P/2
    A = _wsum(lin, C_ns[:, :, :, None] * om[:, None, None, :]) - half * T
    A_asym = _wsum(lin, C_ns * np.abs(om)[:, None, :]) - half * asym
    A_sf = np.stack([A[:, j, j] for j in range(3)], axis=1)

    def hv_cols(M):
        return (float(np.max(np.linalg.norm(M[:2], axis=0))), float(np.max(np.abs(M[2]))))

    osf_h, osf_v = hv_cols(A_sf)
    oas_h, oas_v = hv_cols(A_asym)
    omis_h = max(float(np.linalg.norm(A[:2, i, j])) for i, j in off)
    omis_v = max(float(abs(A[2, i, j])) for i, j in off)

    # rates: exact mean by quadrature; peaks over the nodes and a dense grid
    mean_rate = _wsum(w, np.abs(rate).T)
    if math.isfinite(law.period):
        dense = np.union1d(np.linspace(0.0, law.period, 20001), law.breakpoints())
        _, r2, a2 = law.evaluate(dense)
        peak_rate = np.maximum(np.abs(rate).max(axis=1), np.abs(r2).max(axis=1))
        peak_acc = np.maximum(np.abs(acc).max(axis=1), np.abs(a2).max(axis=1))
    else:
        peak_rate, peak_acc = np.abs(rate).max(axis=1), np.abs(acc).max(axis=1)
    if law.impulsive:
        peak_acc = np.full(len(law.axes), math.inf)
    swing = law.swing()
    span = swing[:, 1] - swing[:, 0]
    needs_slip = bool(np.any(span > 2 * math.pi * (1 + 1e-9)))
    rng, ok = None, None
    if angle_range is not None:
        full = np.broadcast_to(np.asarray(angle_range, float), (2,))
        rng = np.array([full[0 if a == "z" else 1] for a in law.axes])
        ok = bool(np.all(span <= rng * (1 + 1e-9)))
    e = np.finfo(float).eps * (8 + math.log2(len(w)) + float(np.max(np.abs(ang))))
    er = e * float(np.max(peak_rate))
    r2, r3, r6 = math.sqrt(2), math.sqrt(3), math.sqrt(6)
    abserr = {"mean_C_ns": e, "residual_by_sensor_axis": r2 * e,
              "horizontal_residual_fraction": r6 * e, "vertical_residual_fraction": r3 * e,
              "rate_rectification": er, "scale_factor_rectification": er,
              "asymmetry_rectification": er, "scale_factor_horizontal": r6 * er,
              "scale_factor_vertical": r3 * er, "asymmetry_horizontal": r6 * er,
              "asymmetry_vertical": r3 * er, "misalignment_horizontal": r2 * er,
              "misalignment_vertical": er}
    eo = er * window               # the offsets: the same bound times the cycle length
    for k in ("rate_offset", "scale_factor_offset", "asymmetry_offset",
              "scale_factor_offset_horizontal", "scale_factor_offset_vertical",
              "asymmetry_offset_horizontal", "asymmetry_offset_vertical",
              "misalignment_offset_horizontal", "misalignment_offset_vertical"):
        abserr[k] = (r2 if k.endswith("horizontal") else 1.0) * eo
    return ModulationResult(
        law=law.describe(), axes=tuple(law.axes), period=float(window), mean_C_ns=mean_C,
        horizontal_residual_fraction=h_frac, vertical_residual_fraction=v_frac,
        residual_by_sensor_axis=np.linalg.norm(mean_C[:2], axis=0),
        rate_rectification=T, scale_factor_rectification=sf,
        asymmetry_rectification=asym, scale_factor_horizontal=sf_h,
        scale_factor_vertical=sf_v, asymmetry_horizontal=as_h, asymmetry_vertical=as_v,
        misalignment_horizontal=mis_h, misalignment_vertical=mis_v,
        rate_offset=A, scale_factor_offset=A_sf, asymmetry_offset=A_asym,
        scale_factor_offset_horizontal=osf_h, scale_factor_offset_vertical=osf_v,
        asymmetry_offset_horizontal=oas_h, asymmetry_offset_vertical=oas_v,
        misalignment_offset_horizontal=omis_h, misalignment_offset_vertical=omis_v,
        mean_rate=mean_rate, peak_rate=peak_rate, peak_acceleration=peak_acc,
        swing=swing, swing_span=span, needs_slip_rings=needs_slip,
        angle_range=rng, cable_ok=ok, quadrature=how, abserr=abserr)



__all__ = ["analyze", "ModulationResult", "sinusoidal_residual", "compensating_amplitudes",
           "J0_ZERO", "mean_rate_ratio", "modulation_metrics", "ModulationMetrics",
           "Resonance", "BAND_WIDTH", "HARMONIC_THRESHOLD", "SchulerCycle",
           "schuler_cycle_resonances", "schuler_cycle_warnings", "SCHULER_ENVELOPE"]

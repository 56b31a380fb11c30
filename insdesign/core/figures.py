"""Plots of results in display units: the one home of every result's ``.plot()``.

A result describes what it draws as a list of :class:`Panel` objects whose values are SI,
and hands them to :func:`plot_panels`. That picks, for each panel, the unit a person reads
(:func:`display_unit`: m or nmi for a position, arcsec, arcmin or deg for an angle, deg/h or
deg/s for a rate; s, min or h for a time axis), converts, labels each panel with its
quantity and unit, and lays the panels out in at most two columns. So a new result gets a
plot in display units by writing

.. code-block:: python

    def plot(self, axes=None):
        return plot_panels(self.t, "s", "time", [
            Panel("position error", "m", [Series("dE", self.dE), Series("dN", self.dN)])],
            axes=axes)

and never converts or labels a unit itself. The figure is a pyplot figure (so that
``plt.show()`` and notebooks display it), unless ``axes`` are given to draw on; the caller
closes it (``plt.close(fig)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike

from insdesign.core.units import to_unit

__all__ = ["Series", "Panel", "plot_panels", "display_unit", "time_unit",
           "plot_error_cloud", "ellipse_points"]

_DEG = math.pi / 180.0
_NMI = 1852.0


@dataclass
class Series:
    """One curve (or one group of bars) of a panel.

    Parameters
    ----------
    label : str
        Its legend entry.
    values : array_like
        SI values, one per point of the panel's x.
    style : dict
        Keywords for :meth:`matplotlib.axes.Axes.plot` (or ``bar``).
    x : array_like, optional
        Its own x values (SI, the unit of the panels' x), e.g. a closed form on a finer
        grid; default the x of :func:`plot_panels`.
    lower : array_like, optional
        A band: the area between ``lower`` and ``values`` (SI) is shaded instead of a
        curve drawn (e.g. a percentile band).
    """

    label: str
    values: ArrayLike
    style: dict = field(default_factory=dict)
    x: ArrayLike | None = None
    lower: ArrayLike | None = None


@dataclass
class Panel:
    """One labelled panel.

    Parameters
    ----------
    quantity : str
        What the y axis shows (``"horizontal position error"``); the unit is appended.
    si_unit : str
        The SI unit of the series' values (``"m"``, ``"rad"``, ``"rad/s"``, ``"1"``).
    series : sequence of Series
    limits : sequence of (float, str)
        Horizontal lines (SI value, label), e.g. a turntable limit.
    unit : str, optional
        The display unit; default :func:`display_unit` of the values.
    title : str, optional
        A title above the panel.
    kind : {'line', 'bar', 'stack'}
        Curves against x, groups of bars over x's categories (strings), or the series
        stacked on each other against x (parts that add up to a whole, e.g. the variance
        contributions of an error budget).
    """

    quantity: str
    si_unit: str
    series: Sequence[Series]
    limits: Sequence[tuple[float, str]] = ()
    unit: str | None = None
    title: str | None = None
    kind: str = "line"


def display_unit(values: ArrayLike, si_unit: str) -> str:
    """The unit in which a person reads ``values`` [``si_unit``].

    A length in m below 1 nmi, else nmi; an angle in arcsec below 1 arcmin, in arcmin below
    1 deg, else deg; an angular rate in deg/h below 1 deg/min, else deg/s; an angular
    acceleration in deg/s^2; anything else in its SI unit.

    Examples
    --------
    >>> display_unit([120.0, 2500.0], "m"), display_unit([1e-5], "rad")
    ('nmi', 'arcsec')
    """
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    top = float(np.max(np.abs(v))) if v.size else 0.0
    if si_unit == "m":
        return "nmi" if top >= _NMI else "m"
    if si_unit == "rad":
        return "arcsec" if top < _DEG / 60 else "arcmin" if top < _DEG else "deg"
    if si_unit == "rad/s":
        return "deg/h" if top < _DEG / 60 else "deg/s"
    if si_unit == "rad/s^2":
        return "deg/s^2"
    return si_unit


def time_unit(t: ArrayLike) -> str:
    """s for up to 10 min, min for up to 2 h, else h."""
    t = np.asarray(t, float)
    span = float(np.nanmax(t) - np.nanmin(t)) if t.size else 0.0
    return "s" if span <= 600 else "min" if span <= 7200 else "h"


def _convert(values: ArrayLike, unit: str) -> np.ndarray:
    v = np.asarray(values, float)
    return v if unit in ("1", "", "-") else np.asarray(to_unit(v, unit), float)


def _label(quantity: str, unit: str) -> str:
    return quantity if unit in ("1", "", "-") else f"{quantity} [{unit}]"


def plot_panels(x: ArrayLike, x_si_unit: str, x_quantity: str, panels: Sequence[Panel], *,
                x_unit: str | None = None, title: str | None = None, axes: Any = None,
                ncols: int | None = None):
    """Draw ``panels`` against ``x``, each in its display unit, labelled.

    Parameters
    ----------
    x : array_like
        SI values of the x axis (for ``kind='bar'`` panels: the category labels).
    x_si_unit, x_quantity : str
        Its SI unit and what it is (``"s"``, ``"time"``).
    panels : sequence of Panel
    x_unit : str, optional
        Display unit of x; default :func:`time_unit` for a time, else
        :func:`display_unit`.
    title : str, optional
        The figure's title.
    axes : sequence of matplotlib Axes, optional
        Draw on these (one per panel) instead of a new figure.
    ncols : int, optional
        Columns of the layout (default 2 when there are more than 2 panels, else 1).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    n = len(panels)
    if axes is None:
        ncols = ncols or (2 if n > 2 else 1)
        nrows = math.ceil(n / ncols)
        fig, grid = plt.subplots(nrows, ncols, figsize=(5.2 * ncols, 3.0 * nrows + 0.4),
                                 squeeze=False, layout="constrained")
        flat = list(grid.ravel())
        for ax in flat[n:]:
            ax.remove()
        axs = flat[:n]
    else:
        axs = list(np.ravel(axes))
        if len(axs) != n:
            from insdesign.core.errors import ArgumentError
            raise ArgumentError(f"axes must hold one Axes per panel ({n}), got {len(axs)}")
        fig = axs[0].figure
    categorical = any(p.kind == "bar" for p in panels)
    if categorical:
        xs, xu = list(x), ""
    else:
        xu = x_unit or (time_unit(x) if x_si_unit == "s" else display_unit(x, x_si_unit))
        xs = _convert(x, xu)
    for ax, p in zip(axs, panels):
        unit = p.unit or display_unit(np.concatenate(
            [np.ravel(np.asarray(s.values, float)) for s in p.series]
            + [np.array([v for v, _ in p.limits], float)]), p.si_unit)
        if p.kind == "bar":
            k = len(p.series)
            width = 0.8 / max(k, 1)
            pos = np.arange(len(xs))
            for i, s in enumerate(p.series):
                ax.bar(pos + (i - (k - 1) / 2) * width, _convert(s.values, unit), width,
                       label=s.label, **s.style)
            ax.set_xticks(pos, [str(c) for c in xs])
            ax.axhline(0.0, color="0.3", lw=0.6)
        elif p.kind == "stack":
            ax.stackplot(xs, *[_convert(s.values, unit) for s in p.series],
                         labels=[s.label for s in p.series], alpha=0.85)
        else:
            for s in p.series:
                sx = xs if s.x is None else _convert(s.x, xu)
                if s.lower is not None:
                    ax.fill_between(sx, _convert(s.lower, unit), _convert(s.values, unit),
                                    label=s.label, **{"alpha": 0.3, **s.style})
                else:
                    ax.plot(sx, _convert(s.values, unit), label=s.label, **s.style)
        for value, label in p.limits:
            ax.axhline(float(_convert(value, unit)), color="0.35", ls="--", lw=0.9,
                       label=label)
        ax.set_ylabel(_label(p.quantity, unit))
        if p.title:
            ax.set_title(p.title, fontsize="medium")
        ax.grid(True, alpha=0.3)
        if len(p.series) + len(p.limits) > 1:
            ax.legend(fontsize="small")
    for ax in axs:
        ax.set_xlabel(x_quantity if categorical else _label(x_quantity, xu))
    if title:
        fig.suptitle(title)
    return fig


# ------------------------------------------------------------------ the Monte Carlo cloud

def ellipse_points(P2: ArrayLike, p: float, n: int = 181) -> np.ndarray:
    """Points (n, 2) of the ellipse of a zero-mean 2-D Gaussian of covariance ``P2``
    that holds the probability ``p``: Mahalanobis radius ``sqrt(-2 ln(1 - p))`` (the
    chi-square of 2 degrees of freedom), along the eigenvectors of ``P2``.

    Parameters
    ----------
    P2 : array_like (2, 2)
        Covariance [SI^2] (east, north).
    p : float
        Probability in (0, 1).
    n : int
        Points on the closed curve.
    """
    P2 = np.asarray(P2, float)
    w, V = np.linalg.eigh(0.5 * (P2 + P2.T))
    k = math.sqrt(-2.0 * math.log(1.0 - p))
    a = np.linspace(0.0, 2.0 * math.pi, n)
    circle = np.stack([np.cos(a), np.sin(a)], axis=1)
    return k * circle * np.sqrt(np.clip(w, 0.0, None)) @ V.T


def plot_error_cloud(east: ArrayLike, north: ArrayLike, P2: ArrayLike | None = None, *,
                     covariance_cep: float | None = None, ax: Any = None,
                     title: str | None = None):
    """The final horizontal errors of the nonlinear runs as a cloud, with the
    covariance's 50 % and 95 % error ellipses and the CEP circles (the covariance's and
    the runs' median radius), in m or nmi, the legend outside the axes.

    Parameters
    ----------
    east, north : array_like (runs,)
        Final east and north position error of each run [m].
    P2 : array_like (2, 2), optional
        The covariance analysis' horizontal covariance at the same time [m^2] (None: no
        ellipses, as in the nominal scenario).
    covariance_cep : float, optional
        The covariance's CEP [m] (:func:`insdesign.core.statistics.radius_of_probability`).
    ax : matplotlib Axes, optional
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    e, nn = np.asarray(east, float), np.asarray(north, float)
    r = np.hypot(e, nn)
    extent = [np.abs(e), np.abs(nn)]
    ell = {}
    if P2 is not None:
        ell = {p: ellipse_points(P2, p) for p in (0.5, 0.95)}
        extent.append(np.abs(ell[0.95]).ravel())
    if covariance_cep is not None:
        extent.append(np.array([covariance_cep]))
    unit = display_unit(np.concatenate(extent), "m")
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.0, 4.6), layout="constrained")
    else:
        fig = ax.figure
    E, N = _convert(e, unit), _convert(nn, unit)
    ax.scatter(E, N, s=9, color="#1f77b4", alpha=0.6, lw=0,
               label=f"{e.size} nonlinear runs (final error)", zorder=3)
    ax.plot([float(np.mean(E))], [float(np.mean(N))], "+", color="#0d47a1", ms=10, mew=1.6,
            label="mean of the runs", zorder=4)
    a = np.linspace(0.0, 2.0 * math.pi, 181)
    for p, ls in ((0.5, "-"), (0.95, "--")):
        if p in ell:
            xy = _convert(ell[p], unit)
            ax.plot(xy[:, 0], xy[:, 1], color="k", ls=ls, lw=1.1,
                    label=f"covariance {round(100 * p)} % ellipse")
    if covariance_cep is not None:
        c = float(_convert(covariance_cep, unit))
        ax.plot(c * np.cos(a), c * np.sin(a), color="#c62828", ls=":", lw=1.4,
                label=f"covariance CEP ({c:.3g} {unit})")
    if r.size:
        m = float(_convert(np.median(r), unit))
        ax.plot(m * np.cos(a), m * np.sin(a), color="#2e7d32", ls="-.", lw=1.2,
                label=f"CEP50 of the runs ({m:.3g} {unit})")
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.axvline(0.0, color="0.6", lw=0.6)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(_label("east position error", unit))
    ax.set_ylabel(_label("north position error", unit))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.02, 1.0),
              frameon=False)
    ax.set_title(title or f"final horizontal error of {e.size} nonlinear runs against the "
                          f"covariance", fontsize="medium")
    return fig

"""Figure drawers of the report: each returns ``draw(fig, rect)`` for a :class:`FigureBlock`.

Every axis carries a label with its unit; the caption is the block's.
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from insdesign.reporting.document import FAIL_COLOR, subaxes

Drawer = Callable


def _limit_lines(ax, values: Sequence[float], label: str, color=FAIL_COLOR):
    for k, v in enumerate(values):
        ax.axhline(v, color=color, ls="--", lw=0.9, label=label if k == 0 else None)


def law_panels(t, angle_deg, rate_deg_s, torque, limits: dict, axes_names,
               torque_band=None) -> Drawer:
    """Angle, rate and (if known) required torque against time, with the table limits.

    Parameters
    ----------
    t : ndarray [s]
    angle_deg, rate_deg_s : ndarray (n_axes, n_t)
    torque : ndarray (n_axes, n_t) [N*m] or None
    limits : dict
        ``angle`` (+/- half the allowed swing [deg]), ``rate`` [deg/s], ``torque``
        [N*m]: a value or a list with one value per axis (None or inf: no limit).
    torque_band : sequence of float, optional
        Per axis, the bound of the vehicle's and coupling terms [N*m]: the torque plus and
        minus it is drawn dotted (the worst manoeuvre at any phase of the law).
    """
    def draw(fig, rect):
        n = 3 if torque is not None else 2
        axs = subaxes(fig, rect, n, 1, hspace=0.022, sharex=True)
        series = [(angle_deg, "angle [deg]", limits.get("angle"), "cable range"),
                  (rate_deg_s, "rate [deg/s]", limits.get("rate"), "rate limit")]
        if torque is not None:
            series.append((torque, "required torque [N*m]", limits.get("torque"),
                           "torque limit"))
        for j, (ax, (y, ylabel, lim, lname)) in enumerate(zip(axs, series)):
            for k, name in enumerate(axes_names):
                line, = ax.plot(t, y[k], label=f"axis {name}")
                if j == 2 and torque_band is not None and torque_band[k] > 0:
                    up = np.where(y[k] >= 0, y[k] + torque_band[k], y[k] - torque_band[k])
                    ax.plot(t, up, ls=":", lw=0.9, color=line.get_color(),
                            label=f"axis {name}, worst manoeuvre")
            lims = sorted({float(x) for x in np.atleast_1d(lim) if x is not None
                           and math.isfinite(x)}) if lim is not None else []
            for j, v in enumerate(lims):
                _limit_lines(ax, [v, -v], f"{lname} +/-{v:.3g}",
                             color=FAIL_COLOR if j == 0 else "#8a6d00")
            ax.set_ylabel(ylabel)
            ax.legend(loc="upper right", ncols=3, framealpha=0.9)
        for ax in axs[:-1]:
            ax.tick_params(labelbottom=False)
        axs[-1].set_xlabel("time [s]")
    return draw


def residual_curve(amp_deg, j0, numeric_amp=None, numeric=None, design_amp=None,
                   zero_deg=None) -> Drawer:
    """Horizontal residual fraction of the sinusoidal law against amplitude."""
    def draw(fig, rect):
        (ax,) = subaxes(fig, rect)
        ax.plot(amp_deg, j0, label="closed form J0(phi_m), eq. (13)")
        ax.plot(amp_deg, np.abs(j0), ":", color="grey", label="|J0(phi_m)|")
        if numeric is not None:
            ax.plot(numeric_amp, numeric, "o", ms=3.5, mfc="none",
                    label="numeric period average (insdesign.analyses.modulation)")
        if zero_deg is not None:
            ax.axvline(zero_deg, color="k", lw=0.8, ls="--",
                       label=f"first zero {zero_deg:.2f} deg")
        if design_amp is not None:
            ax.axvline(design_amp, color=FAIL_COLOR, lw=1.0,
                       label=f"this design {design_amp:.2f} deg")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel("amplitude phi_m [deg]")
        ax.set_ylabel("residual fraction of a horizontal bias [-]")
        ax.legend(loc="upper right")
    return draw


def mission_errors(t_h, cov, sim, mc) -> Drawer:
    """North, east and horizontal position error [nmi] against time [h].

    Covariance envelopes (+/-1 and +/-3 sigma; sigma_h and CEP on the horizontal
    panel), the Monte Carlo runs (thin grey) and the nonlinear simulation (red), on the
    same axes.
    """
    def draw(fig, rect):
        axs = subaxes(fig, rect, 3, 1, hspace=0.025, sharex=True)
        for ax, comp in zip(axs[:2], ("north", "east")):
            if mc is not None:
                runs = mc[comp]
                for k in range(runs.shape[0]):
                    ax.plot(mc["t_h"], runs[k], color="0.55", lw=0.3, alpha=0.35, zorder=1,
                            label=f"Monte Carlo, {runs.shape[0]} runs" if k == 0 else None)
            if cov is not None:
                s = cov[f"sigma_{comp}"]
                ax.plot(cov["t_h"], s, color="#1f4e9c", lw=1.3, zorder=3,
                        label="covariance +/-1 sigma")
                ax.plot(cov["t_h"], -s, color="#1f4e9c", lw=1.3, zorder=3)
                ax.plot(cov["t_h"], 3 * s, color="#1f4e9c", lw=0.9, ls="--", zorder=3,
                        label="covariance +/-3 sigma")
                ax.plot(cov["t_h"], -3 * s, color="#1f4e9c", lw=0.9, ls="--", zorder=3)
            if sim is not None:
                ax.plot(sim["t_h"], sim[comp], color="#c62828", lw=1.5, zorder=4,
                        label="nonlinear simulation (1)-(4)")
            ax.set_ylabel(f"{comp} error [nmi]")
        ax = axs[2]
        if mc is not None:
            ax.plot(mc["t_h"], mc["horizontal_rms"], color="0.35", lw=1.0, ls="-.",
                    label="Monte Carlo RMS", zorder=2)
        if cov is not None:
            ax.plot(cov["t_h"], cov["horizontal_sigma"], color="#1f4e9c", lw=1.3,
                    label="covariance sigma_h", zorder=3)
            ax.plot(cov["t_h"], cov["cep_history"], color="#2e7d32", lw=1.3,
                    label="covariance CEP", zorder=3)
        if sim is not None:
            ax.plot(sim["t_h"], np.hypot(sim["north"], sim["east"]), color="#c62828",
                    lw=1.5, label="nonlinear simulation", zorder=4)
        ax.set_ylabel("horizontal [nmi]")
        axs[0].legend(loc="upper left", fontsize=6.5, ncols=2, framealpha=0.9)
        axs[2].legend(loc="upper left", fontsize=6.5, ncols=2, framealpha=0.9)
        for a in axs[:2]:
            a.tick_params(labelbottom=False)
        axs[-1].set_xlabel("time [h]")
    return draw


def xy_curve(x, ys: dict, xlabel, ylabel, logx=False, logy=False, vlines=None,
             markers=False, hlines=None) -> Drawer:
    """A generic curve plot: ``ys`` maps label -> y (same length as x).

    ``vlines`` / ``hlines`` are lists of (value, label) reference lines.
    """
    def draw(fig, rect):
        (ax,) = subaxes(fig, rect)
        for label, y in ys.items():
            ax.plot(x, y, "o-" if markers else "-", ms=3, label=label)
        for v, lab in (vlines or []):
            ax.axvline(v, color="k", ls="--", lw=0.8, label=lab)
        for k, (v, lab) in enumerate(hlines or []):
            ax.axhline(v, color=("#c62828", "#8a6d00", "0.4")[k % 3], ls=":", lw=1.1,
                       label=lab)
        if logx:
            ax.set_xscale("log")
        if logy:
            ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.legend(loc="best")
    return draw

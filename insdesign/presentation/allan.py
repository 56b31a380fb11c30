"""The Allan deviation of the specified sensors for people: the plot of
:mod:`insdesign.models.imu.allan`'s model curves (gyros in deg/h, accelerometers in ug, against the
averaging time in s, log-log), with the asymptotes of each noise term and the bias
instability (the Gauss-Markov peak, the datasheet floor) marked, and its table rows.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike

from insdesign.core.format import fmt
from insdesign.core.units import to_unit

#: Display unit of the Allan deviation of each triad.
ADEV_UNITS = {"gyro": "deg/h", "accel": "ug"}
#: Display unit of the white, rate-random-walk densities and the floor of each triad.
DENSITY_UNITS = {"gyro": ("deg/sqrt(h)", "deg/h/sqrt(h)", "deg/h"),
                 "accel": ("m/s/sqrt(h)", "ug/sqrt(h)", "ug")}
_TITLES = {"gyro": "gyros", "accel": "accelerometers"}
#: Default averaging times [s].
DEFAULT_TAU = np.logspace(-1, 6, 141)


def _curves(model) -> list[tuple[str, list[int]]]:
    """Axes with the same spec share one curve: (label, axes) groups."""
    keys = {}
    for i in range(3):
        k = (model.white[i], model.gm_sigma[i], model.gm_tau[i], model.rrw[i])
        keys.setdefault(k, []).append(i)
    name = _TITLES[model.sensor][:-1] if model.sensor in _TITLES else model.sensor
    if len(keys) == 1:
        return [(name, [0, 1, 2])]
    return [(f"{name} {''.join('xyz'[i] for i in ax)}", ax) for ax in keys.values()]


def draw_allan(ax, model, tau: ArrayLike | None = None) -> None:
    """Draw one triad's model Allan deviation into a matplotlib ``ax``.

    One solid curve per distinct axis spec (one per triad when the axes agree), the white
    (slope -1/2), Gauss-Markov and rate-random-walk (slope +1/2) terms dashed/dotted, and
    the Gauss-Markov peak (the datasheet bias instability) marked with a point.
    """
    tau = DEFAULT_TAU if tau is None else np.asarray(tau, float)
    unit = ADEV_UNITS.get(model.sensor, "1")
    total = to_unit(model.adev(tau), unit)
    parts = {k: to_unit(v, unit) for k, v in model.asymptotes(tau).items()}
    floor, tf = model.floor()
    styles = {"white": ("--", "white noise N/sqrt(tau)"),
              "gauss-markov": (":", "Gauss-Markov bias"),
              "rrw": ("-.", "rate random walk K sqrt(tau/3)")}
    for c, (label, axes) in enumerate(_curves(model)):
        i = axes[0]
        color = f"C{c}"
        ax.plot(tau, total[i], "-", color=color, lw=1.6, label=label)
        for key, (ls, what) in styles.items():
            y = parts[key][i]
            if np.any(y > 0):
                ax.plot(tau, y, ls, color=color, lw=0.8, alpha=0.8,
                        label=what if c == 0 else None)
        if floor[i] > 0:
            ax.plot([tf[i]], [to_unit(floor[i], unit)], "o", color=color, ms=4,
                    label="bias instability (GM peak)" if c == 0 else None)
    ax.set_xscale("log")
    pos = total[total > 0]
    if pos.size:
        ax.set_yscale("log")
        ax.set_ylim(float(pos.min()) / 3.0, float(pos.max()) * 3.0)
    else:       # no noise term specified: say so on the axes
        ax.text(0.5, 0.5, "no noise terms specified", ha="center", va="center",
                transform=ax.transAxes, fontsize=8)
    ax.set_xlabel("averaging time tau [s]")
    ax.set_ylabel(f"Allan deviation [{unit}]")
    ax.set_title(f"{_TITLES.get(model.sensor, model.sensor)}", fontsize=9)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize=6.5)


def plot_allan(models: dict, axes: Sequence[Any] | None = None,
               tau: ArrayLike | None = None):
    """The Allan deviation of the specified sensors (:func:`insdesign.models.imu.allan.imu_allan`):
    one panel per triad (gyros in deg/h, accelerometers in ug), log-log against tau [s].

    Parameters
    ----------
    models : dict
        ``{"gyro": TriadAllan, "accel": TriadAllan}`` (either may be left out).
    axes : sequence of matplotlib Axes, optional
        One per model; default a new figure.
    tau : array_like, optional
        Averaging times [s]; default 0.1 s .. 1e6 s.

    Returns
    -------
    matplotlib.figure.Figure
    """
    names = [k for k in ("gyro", "accel") if k in models]
    if axes is None:
        import matplotlib.pyplot as plt
        fig, grid = plt.subplots(1, len(names), figsize=(5.0 * len(names), 3.6),
                                 squeeze=False, layout="constrained")
        axes = list(grid[0])
        fig.suptitle("Allan deviation of the specified sensors (model)", fontsize=10)
    else:
        axes = list(np.ravel(axes))
        fig = axes[0].figure
    for ax, k in zip(axes, names):
        draw_allan(ax, models[k], tau)
    return fig


def allan_rows(models: dict) -> list[list[str]]:
    """Table rows per triad and axis group: white density, bias instability (floor, at
    tau), Gauss-Markov sigma and time, rate random walk, each with its unit."""
    rows = []
    for k in ("gyro", "accel"):
        if k not in models:
            continue
        m = models[k]
        wu, ku, fu = DENSITY_UNITS[k]
        floor, tf = m.floor()
        for label, axes in _curves(m):
            i = axes[0]
            rows.append([label, fmt(float(m.white[i]), wu),
                         fmt(float(floor[i]), fu) + (f" at {fmt(float(tf[i]), 's')}"
                                                     if floor[i] > 0 else ""),
                         fmt(float(m.gm_sigma[i]), fu) + ", "
                         + fmt(float(m.gm_tau[i]), "s"),
                         fmt(float(m.rrw[i]), ku)])
    return rows


#: SI unit of each entry of :func:`sensor_noise_json`, per triad.
SI_UNITS = {"gyro": {"white": "rad/sqrt(s)", "gm_sigma": "rad/s", "gm_tau": "s",
                     "rrw": "rad/s/sqrt(s)", "allan_floor": "rad/s", "allan_floor_tau": "s"},
            "accel": {"white": "m/s/sqrt(s)", "gm_sigma": "m/s^2", "gm_tau": "s",
                      "rrw": "m/s^2/sqrt(s)", "allan_floor": "m/s^2",
                      "allan_floor_tau": "s"}}


def sensor_noise_json(models: dict) -> tuple[dict, dict]:
    """The noise terms of each triad as JSON (SI, per axis): white density, Gauss-Markov
    sigma and time, rate random walk, and the Allan floor the Gauss-Markov bias stands for
    (value and tau); and their units (:data:`SI_UNITS`)."""
    out = {}
    for k, m in models.items():
        floor, tf = m.floor()
        out[k] = {"white": m.white.tolist(), "gm_sigma": m.gm_sigma.tolist(),
                  "gm_tau": m.gm_tau.tolist(), "rrw": m.rrw.tolist(),
                  "allan_floor": floor.tolist(), "allan_floor_tau": tf.tolist()}
    return out, {k: dict(SI_UNITS[k]) for k in models}


def sensor_noise_lines(models: dict) -> list[str]:
    """One line per triad and axis group, in datasheet units, for the terminal."""
    lines = []
    for row in allan_rows(models):
        lines.append(f"{row[0]}: white {row[1]}, bias instability {row[2]} "
                     f"(Gauss-Markov {row[3]}), rate random walk {row[4]}")
    return lines

"""The trade chart of ``insdesign optimize --family all``
(:meth:`insdesign.optimization.TradeTable.plot`, and the report's optimisation section).
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from insdesign.core.figures import _convert, _label, display_unit

__all__ = ["plot_trade"]

_DEG = math.pi / 180.0


# ------------------------------------------------------------------ the trade chart

#: Colours of the trade chart: the best optimum, another optimum, one IPOPT did not
#: finish, a family with no optimum (infeasible or not applicable).
TRADE_COLORS = {"best": "#2e7d32", "optimum": "#1f77b4", "unfinished": "#ef6c00",
                "none": "0.75"}
#: Constraint names that are turntable limits (the rest are bounds of the variables).
_LIMIT_NAMES = ("torque", "rate", "power", "angle_range")


def _binding(active: Sequence[str]) -> str:
    """``'binds: torque, rate'`` (limits), ``'at bound period_max'`` (variable bounds)."""
    lim = [a for a in active if a.partition(":")[0] in _LIMIT_NAMES]
    bnd = [a for a in active if a.partition(":")[0] not in _LIMIT_NAMES]
    parts = ([f"binds: {', '.join(lim)}"] if lim else ["no limit binds"]) + \
        ([f"at bound {', '.join(bnd)}"] if bnd else [])
    return "; ".join(parts)


def _no_optimum(row: Any, width: int = 60) -> str:
    inf = getattr(row, "infeasibility", None)
    if inf is not None:
        what = f"infeasible: the {inf.limit} limit" if getattr(inf, "limit", "") else \
            "infeasible"
        return what
    text = " ".join(str(getattr(row, "unavailable", "") or "no optimum").split())
    text = "not applicable: " + text
    return text if len(text) <= width else text[:width - 3] + "..."


def plot_trade(table: Any, ax: Any = None, objective_label: str | None = None):
    """The trade chart of ``insdesign optimize --family all``: each family's optimum
    objective as a ranked horizontal bar, the turntable limits that bind written at the
    bar's end, the families with no optimum (infeasible, not applicable, solver failure)
    shown as such at the bottom, and the design's own law as a dashed line.

    Parameters
    ----------
    table : insdesign.optimization.TradeTable
    ax : matplotlib Axes, optional
        Draw on it instead of a new figure.
    objective_label : str, optional
        The x axis' quantity (default: the horizontal position sigma and its statistic).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    rows = list(table.rows)
    ok = sorted([r for r in rows if r.result is not None and np.isfinite(r.objective)],
                key=lambda r: (not r.result.success, r.objective))
    none = [r for r in rows if r not in ok]
    order = ok + none
    values = [r.objective for r in ok]
    if table.design_law_objective is not None:
        values.append(table.design_law_objective)
    unit = display_unit(values or [0.0], "m")
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(7.6, 2.0 + 0.42 * max(len(order), 1)),
                               layout="constrained")
    else:
        fig = ax.figure
    best = table.best()
    top = max([float(_convert(v, unit)) for v in values] or [1.0])
    y = np.arange(len(order))[::-1]
    for yi, r in zip(y, order):
        if r in ok:
            kind = ("best" if r is best else "optimum") if r.result.success else \
                "unfinished"
            v = float(_convert(r.objective, unit))
            ax.barh(yi, v, color=TRADE_COLORS[kind], height=0.6,
                    hatch=None if r.result.success else "//")
            note = _binding(r.result.get("active_constraints", []))
            if not r.result.success:
                note = f"not an optimum ({r.result.get('solver_status', '') or 'failed'}); " \
                       + note
            ax.text(v + 0.01 * top, yi, f"{v:.4g} {unit}  {note}", va="center",
                    fontsize="small", bbox={"facecolor": "white", "edgecolor": "none",
                                            "alpha": 0.8, "pad": 1.0})
        else:
            ax.barh(yi, 0.04 * top, color=TRADE_COLORS["none"], height=0.6, hatch="xx")
            ax.text(0.05 * top, yi, _no_optimum(r), va="center", fontsize="small",
                    color="0.25", bbox={"facecolor": "white", "edgecolor": "none",
                                        "alpha": 0.8, "pad": 1.0})
    if table.design_law_objective is not None:
        ax.axvline(float(_convert(table.design_law_objective, unit)), color="k", ls="--",
                   lw=1.0)
    ax.set_yticks(y, [r.label for r in order])
    ax.set_xlim(0, top * 2.6)       # room for the notes at the bars' ends
    ax.set_ylim(-0.7, len(order) - 0.3)
    what = objective_label or (f"objective: horizontal position sigma, "
                               f"{table.objective_kind}")
    ax.set_xlabel(_label(what, unit))
    ax.set_ylabel("rotation-law family")
    ax.grid(True, axis="x", alpha=0.3)
    handles = [Patch(color=TRADE_COLORS["best"], label="best optimum"),
               Patch(color=TRADE_COLORS["optimum"], label="optimum of the family")]
    if any(not r.result.success for r in ok):
        handles.append(Patch(facecolor=TRADE_COLORS["unfinished"], hatch="//",
                             label="solver did not finish"))
    if none:
        handles.append(Patch(facecolor=TRADE_COLORS["none"], hatch="xx",
                             label="no optimum (infeasible / not applicable)"))
    if table.design_law_objective is not None:
        handles.append(Line2D([], [], color="k", ls="--", label="the design's own law"))
    if own:          # below the axes, never over the bars
        fig.legend(handles=handles, fontsize="small", loc="outside lower center", ncols=2,
                   frameon=False)
    else:
        ax.legend(handles=handles, fontsize="small", loc="upper center", ncols=3,
                  bbox_to_anchor=(0.5, -0.12 - 1.0 / max(len(order), 4)), frameon=False)
    ax.set_title(f"trade of {len(order)} rotation-law families on this turntable "
                 f"(lower is better)", fontsize="medium")
    return fig

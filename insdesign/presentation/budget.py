"""The error budget (:class:`insdesign.error_budget.BudgetResult`) for people: the names of the
sources and axes, the one line "what dominates", the text of ``insdesign budget`` and its
``--json`` object.

The result holds codes (``"bias"``, ``"gyro x"``, ``"bg_x"``); the words are made here.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .covariance import alignment_text, covariance_settings
from .format import fmt, fmt_pct, in_unit, number

#: Source code -> what a person reads.
SOURCE_LABELS = {"bias": "turn-on bias", "gauss-markov": "Gauss-Markov bias",
                 "rate-random-walk": "rate random walk",
                 "angle-random-walk": "gyro ARW", "velocity-random-walk": "accelerometer VRW",
                 "scale-factor": "scale factor", "asymmetry": "scale-factor asymmetry",
                 "misalignment": "misalignment", "angle-sensor": "angle sensor",
                 "prior": "initial-state prior", "zupt": "zero-velocity measurement noise"}

#: Axis group code -> what a person reads.
AXIS_LABELS = {**{f"gyro {a}": f"gyro {a}" for a in "xyz"},
               **{f"accel {a}": f"accelerometer {a}" for a in "xyz"},
               "angle inner": "angle sensor, inner axis",
               "angle outer": "angle sensor, outer axis",
               "prior": "initial-state prior", "zupt": "zero-velocity measurement noise"}

#: Phase code -> what a person reads.
PHASE_LABELS = {"alignment": "through the alignment", "mission": "in the mission"}

#: What the budget settings' codes mean.
SETTING_TEXTS = {
    "budget": {"exact-additive": "variances of independent sources, adding exactly to the "
                                 "covariance analysis' total"},
    "phases": {"alignment-mission-shapley":
               "each source in two phases: through the navigation error the alignment "
               "leaves (its noise during the alignment is the sensor's), and directly in "
               "the mission; the cross term of a source acting in both is shared equally"},
}

_TERM_KIND = {"ba": ("turn-on bias", "accelerometer"), "bg": ("turn-on bias", "gyro"),
              "gma": ("Gauss-Markov bias", "accelerometer"),
              "gmg": ("Gauss-Markov bias", "gyro"),
              "rwa": ("rate random walk", "accelerometer"),
              "rwg": ("rate random walk", "gyro"),
              "sfa": ("scale factor", "accelerometer"), "sfg": ("scale factor", "gyro"),
              "asg": ("scale-factor asymmetry", "gyro"),
              "ma": ("misalignment", "accelerometer"), "mg": ("misalignment", "gyro"),
              "vrw": ("VRW", "accelerometer"), "arw": ("ARW", "gyro"),
              "ang": ("angle sensor", "turntable")}

_PRIOR_LABELS = {"prior_position": "prior position", "prior_velocity": "prior velocity",
                 "prior_tilt": "prior tilt", "prior_heading": "prior heading",
                 "zupt": "zero-velocity measurement noise"}


def term_label(name: str) -> str:
    """A contribution's name in words: ``"bg_x"`` -> ``"gyro x turn-on bias"``,
    ``"mg_xz"`` -> ``"gyro x misalignment (about z)"``, ``"prior_tilt"`` -> ``"prior
    tilt"``."""
    if name in _PRIOR_LABELS:
        return _PRIOR_LABELS[name]
    prefix, _, sub = name.partition("_")
    if prefix not in _TERM_KIND:
        return name
    what, sensor = _TERM_KIND[prefix]
    if prefix == "ang":
        return f"angle sensor, {sub} axis"
    if prefix in ("ma", "mg"):
        return f"{sensor} {sub[0]} {what} (about {sub[1]})"
    return f"{sensor} {sub} {what}"


def group_label(code: str, by: str) -> str:
    """The words for a group code of :meth:`BudgetResult.groups`."""
    if by == "source":
        return SOURCE_LABELS.get(code, code)
    if by == "axis":
        return AXIS_LABELS.get(code, code)
    if by == "phase":
        return PHASE_LABELS.get(code, code)
    return term_label(code)


def dominant_text(budget: Any) -> str:
    """The one line "what dominates" of a budget: the largest source with its own sigma
    (the root of its variance: what it would give alone) and its phases, and within it
    the largest term, with their shares of the horizontal position variance at the
    end."""
    src, share = budget.dominant("source")
    if src is None:
        return ("What dominates: nothing; no error source gives a horizontal position "
                "error (the covariance at the end is zero).")
    terms = budget.shares("horizontal", "term")
    inside = {n: terms[n] for n, s in zip(budget.names, budget.source) if s == src}
    top = max(inside, key=inside.get)
    own = budget.group_sigma(src, "source")
    row = next(r for r in budget.phase_table("source") if r["group"] == src)
    line = (f"What dominates: {SOURCE_LABELS.get(src, src)}, {fmt_pct(share)} of the "
            f"horizontal position variance at the end (its own sigma {fmt(own, 'nmi')}, "
            f"of a total {fmt(budget.final_horizontal_sigma, 'nmi')})")
    if row["alignment_share"] != 0.0 and row["mission_share"] != 0.0:
        line += (f"; {fmt_pct(row['alignment_share'])} through the alignment, "
                 f"{fmt_pct(row['mission_share'])} in the mission")
    elif row["alignment_share"] != 0.0:
        line += "; all of it through the alignment"
    if len(inside) > 1:
        line += f"; the largest single term is {term_label(top)} ({fmt_pct(inside[top])})"
    return line + "."


def budget_settings(settings: dict) -> dict:
    """``settings`` with its codes in words (those of the covariance analysis and the
    budget's own)."""
    out = covariance_settings(settings)
    for key, texts in SETTING_TEXTS.items():
        if key in out:
            out[key] = texts.get(out[key], out[key])
    return out


def budget_text(budget: Any, design_name: str) -> str:
    """The text of ``insdesign budget``: a table by source and one by sensor axis, at the
    mission end, with the dominant term."""
    s = budget.settings
    lines = [f"# error budget of {design_name!r} at {fmt(budget.t[-1], 'h')}: "
             f"{s.get('rotation_law')}",
             f"# initial alignment: {alignment_text(s)}",
             "# the contributions are variances and add exactly; a CEP does not add (alone: "
             "the CEP of that group alone; w/o: the CEP of all the others); each share in "
             "two phases: through the alignment (the error it leaves; a sensor's noise "
             "during it is that sensor's) and in the mission",
             f"total: horizontal sigma {fmt(budget.final_horizontal_sigma, 'nmi')}, CEP "
             f"{fmt(budget.final_cep, 'nmi')}",
             dominant_text(budget)]
    head = (f"{'':34s} {'sigma_h':>10s} {'share':>8s} {'align.':>8s} {'mission':>8s} "
            f"{'CEP alone':>10s} {'CEP w/o':>10s} {'sigma_v':>10s} {'heading':>10s}")
    units = (f"{'':34s} {'[nmi]':>10s} {'[%]':>8s} {'[%]':>8s} {'[%]':>8s} "
             f"{'[nmi]':>10s} {'[nmi]':>10s} {'[m/s]':>10s} {'[arcmin]':>10s}")
    for by, title in (("source", "by source"), ("axis", "by sensor axis")):
        lines += ["", f"{title}:", head, units]
        for r in budget.table(by):
            lines.append(
                f"{group_label(r['group'], by):34s} "
                f"{number(r['horizontal_sigma'], '10.4g', 'nmi')} "
                f"{number(100 * r['share'], '8.3g')} "
                f"{number(100 * r['alignment_share'], '8.3g')} "
                f"{number(100 * r['mission_share'], '8.3g')} "
                f"{number(r['cep_alone'], '10.4g', 'nmi')} "
                f"{number(r['cep_without'], '10.4g', 'nmi')} "
                f"{number(r['velocity_sigma'], '10.4g', 'm/s')} "
                f"{number(r['heading_sigma'], '10.4g', 'arcmin')}")
    return "\n".join(lines)


def budget_json(budget: Any) -> dict:
    """The ``--json`` object of ``insdesign budget`` (SI, with ``units``)."""
    src, share = budget.dominant("source")
    term, tshare = budget.dominant("term")
    return {
        "duration": float(budget.t[-1]),
        "final_horizontal_sigma": budget.final_horizontal_sigma,
        "final_cep": budget.final_cep,
        "dominant": {"source": src, "share": share, "term": term, "term_share": tshare,
                     "horizontal_sigma": (budget.group_sigma(src, "source")
                                          if src is not None else 0.0),
                     "text": dominant_text(budget)},
        "by_source": budget.table("source"),
        "by_axis": budget.table("axis"),
        "by_term": budget.table("term"),
        "by_phase": budget.table("phase"),
        "labels": {"source": {g: group_label(g, "source")
                              for g in budget.groups("source")},
                   "axis": {g: group_label(g, "axis") for g in budget.groups("axis")},
                   "term": {g: term_label(g) for g in budget.names},
                   "phase": {g: group_label(g, "phase") for g in budget.groups("phase")}},
        "settings": {k: v for k, v in budget_settings(budget.settings).items()
                     if k != "design_digest"},     # the envelope's design.digest
        "units": {"duration": "s", "final_horizontal_sigma": "m", "final_cep": "m",
                  "horizontal_variance": "m^2", "horizontal_sigma": "m",
                  "cep_alone": "m", "cep_without": "m", "velocity_sigma": "m/s",
                  "heading_sigma": "rad", "share": "1", "velocity_share": "1",
                  "heading_share": "1", "alignment_share": "1", "mission_share": "1",
                  "term_share": "1"},
    }


# ====================================================================== the ranked chart

#: Phase -> bar hatch in the ranked chart (the colour is the source's).
PHASE_HATCH = {"alignment": "////", "mission": ""}


def source_colors(codes) -> dict[str, Any]:
    """Source code -> its colour, the same in every panel and every report: the
    :data:`~insdesign.error_budget.SOURCES` in order on ``tab10``, any other source on the
    rest of ``tab20``."""
    import matplotlib
    from ..error_budget import SOURCES
    base = matplotlib.colormaps["tab10"].colors
    extra = matplotlib.colormaps["tab20"].colors[1::2]
    out = {s: base[i % len(base)] for i, s in enumerate(SOURCES)}
    others = [c for c in codes if c not in out]
    out.update({c: extra[i % len(extra)] for i, c in enumerate(others)})
    return out


#: Shorter words for the chart's bar labels (the tables keep the long ones).
_SHORT = {"zero-velocity measurement noise": "ZUPT noise",
          "scale-factor asymmetry": "SF asymmetry",
          "angle sensor, inner axis": "angle sensor, inner",
          "angle sensor, outer axis": "angle sensor, outer"}


def ranked_figure(budget: Any, axes=None, what: str = "horizontal", top: int = 10,
                  legend_ax=None):
    """The ranked contribution bar chart of a budget: the shares of ``what`` (default
    the horizontal position variance) at the mission end, by source (left) and by sensor
    axis (right), largest at the top, each bar split into its phases (hatched: through
    the alignment; solid: in the mission) and, by axis, into its sources; each source
    keeps one colour in both panels. A bar is labelled with its share and its own sigma.

    Parameters
    ----------
    budget : BudgetResult
    axes : sequence of 2 matplotlib Axes, optional
    what : {'horizontal', 'velocity', 'heading'}
    top : int
        Most bars per panel (the rest are summed in "others").
    legend_ax : matplotlib Axes, optional
        Where the legend goes (turned off as an axis); default: below the panels of a new
        figure (a figure legend), or in the second panel of ``axes``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch
    below = axes is None and legend_ax is None
    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(12.0, 5.6), layout="constrained")
    axes = list(np.ravel(axes)) if not isinstance(axes, list) else axes
    fig = axes[0].figure
    _, tot = budget.quantity(what)
    total = float(tot[-1])
    colors = source_colors(dict.fromkeys(budget.source))
    unit = {"horizontal": "nmi", "velocity": "m/s", "heading": "arcmin"}[what]
    c, _ = budget.quantity(what)
    frac = c[:, -1] / total if total > 0 else np.zeros(len(budget.names))
    used = set()
    for ax, by, title, ylabel in ((axes[0], "source", "by source", "error source"),
                                  (axes[1], "axis", "by sensor axis", "sensor axis")):
        groups = budget.groups(by)
        share = {g: float(frac[idx].sum()) for g, idx in groups.items()}
        order = sorted((g for g in groups if share[g] != 0.0), key=lambda g: share[g],
                       reverse=True)
        shown, rest = order[:top], order[top:]
        rows = [(g, groups[g]) for g in shown]
        if rest:
            rows.append(("others", [i for g in rest for i in groups[g]]))
        y = np.arange(len(rows))[::-1]
        for yi, (g, idx) in zip(y, rows):
            pos, neg = 0.0, 0.0
            for src in dict.fromkeys(budget.source[i] for i in idx):
                for ph in ("alignment", "mission"):
                    part = float(sum(frac[i] for i in idx if budget.source[i] == src
                                     and budget.phase[i] == ph))
                    if part == 0.0:
                        continue
                    left = pos if part > 0 else neg
                    ax.barh(yi, 100 * part, left=100 * left, color=colors[src],
                            hatch=PHASE_HATCH[ph], edgecolor="white", linewidth=0.6,
                            height=0.7)
                    used.add(src)
                    if part > 0:
                        pos += part
                    else:
                        neg += part
            var = float(c[idx, -1].sum())
            sig = in_unit(math.sqrt(max(var, 0.0)), unit)
            ax.text(100 * max(pos, 0.0) + 0.8, yi, f"{fmt_pct(sum(frac[i] for i in idx))}"
                    f"  ({sig:.3g} {unit})", va="center", fontsize=7.5)
        ax.set_yticks(y)
        words = [group_label(g, by) if g != "others" else "others" for g, _ in rows]
        ax.set_yticklabels([_SHORT.get(w, w) for w in words], fontsize=8)
        ax.axvline(0.0, color="0.3", linewidth=0.6)
        ax.set_xlabel(f"share of the {_WHAT[what]}\nat the mission end [%]", fontsize=8)
        ax.set_title(f"{title} (sigma alone in brackets)", fontsize=9.5)
        ax.set_ylabel(ylabel, fontsize=8.5)
        lo = min(0.0, 100 * float(min(0.0, frac.min())))
        ax.set_xlim(lo - 2.0, 100 * max(share.values(), default=0.0) * 1.6 + 8.0)
        ax.tick_params(axis="x", labelsize=8)
        ax.grid(axis="x", color="0.9", linewidth=0.5)
        ax.set_axisbelow(True)
    handles = [Patch(facecolor=colors[s], label=SOURCE_LABELS.get(s, s))
               for s in dict.fromkeys(budget.source) if s in used]
    handles += [Patch(facecolor="0.75", hatch=PHASE_HATCH["alignment"], edgecolor="white",
                      label="through the alignment"),
                Patch(facecolor="0.75", label="in the mission")]
    if below:
        fig.legend(handles=handles, fontsize=7.5, loc="outside lower center", ncol=6,
                   frameon=False)
    elif legend_ax is not None:
        legend_ax.axis("off")
        legend_ax.legend(handles=handles, fontsize=7, loc="center", ncol=4,
                         frameon=False)
    else:
        axes[1].legend(handles=handles, fontsize=7, loc="lower right", framealpha=0.9)
    return fig


_WHAT = {"horizontal": "horizontal position variance", "velocity": "horizontal velocity "
         "variance", "heading": "heading variance"}

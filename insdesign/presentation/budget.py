"""The error budget (:class:`insdesign.analyses.budget_result.BudgetResult`) for people:
the names of the sources and axes, the one line "what dominates", the text of
``insdesign budget`` and its ``--json`` object.

The result holds codes (``"bias"``, ``"gyro x"``, ``"bg_x"``); the words are made here.
"""

from __future__ import annotations

from typing import Any

from insdesign.core.format import fmt, fmt_pct, number
from insdesign.presentation.covariance import alignment_text, covariance_settings, settings_units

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
                  "dominant": {"share": "1", "term_share": "1", "horizontal_sigma": "m"},
                  **{by: dict(BUDGET_ROW_UNITS)
                     for by in ("by_source", "by_axis", "by_term", "by_phase")},
                  "settings": settings_units(budget.state_names),
                  **BUDGET_ROW_UNITS},
    }


#: The units of a row of the budget's tables (:meth:`BudgetResult.table`).
BUDGET_ROW_UNITS = {"horizontal_variance": "m^2", "horizontal_sigma": "m", "cep_alone": "m",
                    "cep_without": "m", "velocity_sigma": "m/s", "heading_sigma": "rad",
                    "share": "1", "velocity_share": "1", "heading_share": "1",
                    "alignment_share": "1", "mission_share": "1"}


# ====================================================================== the ranked chart

#: Shorter words for the chart's bar labels (the tables keep the long ones).
_SHORT = {"zero-velocity measurement noise": "ZUPT noise",
          "scale-factor asymmetry": "SF asymmetry",
          "angle sensor, inner axis": "angle sensor, inner",
          "angle sensor, outer axis": "angle sensor, outer"}


def chart_labels(budget: Any) -> dict[str, str]:
    """Group code -> the words of :meth:`BudgetResult.plot` (``kind="ranked"``): the
    sources' and sensor axes' labels (short forms for the long ones), ``"others"``."""
    out = {}
    for by in ("source", "axis"):
        for g in budget.groups(by):
            w = group_label(g, by)
            out[g] = _SHORT.get(w, w)
    legend = {f"source:{g}": SOURCE_LABELS.get(g, g) for g in budget.groups("source")}
    return {**out, **legend, "others": "others"}


def ranked_figure(budget: Any, axes=None, legend_ax=None):
    """The ranked contribution bar chart of a budget with its words
    (:meth:`BudgetResult.plot` with ``kind="ranked"`` and :func:`chart_labels`)."""
    return budget.plot(axes=axes, kind="ranked", labels=chart_labels(budget),
                       legend_ax=legend_ax)

"""The error budget (:class:`insdesign.error_budget.BudgetResult`) for people: the names of the
sources and axes, the one line "what dominates", the text of ``insdesign budget`` and its
``--json`` object.

The result holds codes (``"bias"``, ``"gyro x"``, ``"bg_x"``); the words are made here.
"""

from __future__ import annotations

from typing import Any

from .covariance import alignment_text, covariance_settings, settings_units
from .format import fmt, fmt_pct, number

#: Source code -> what a person reads.
SOURCE_LABELS = {"bias": "turn-on bias", "gauss-markov": "Gauss-Markov bias",
                 "white-noise": "ARW/VRW", "scale-factor": "scale factor",
                 "asymmetry": "scale-factor asymmetry", "misalignment": "misalignment",
                 "angle-sensor": "angle sensor", "alignment": "initial alignment"}

#: Axis group code -> what a person reads.
AXIS_LABELS = {**{f"gyro {a}": f"gyro {a}" for a in "xyz"},
               **{f"accel {a}": f"accelerometer {a}" for a in "xyz"},
               "angle inner": "angle sensor, inner axis",
               "angle outer": "angle sensor, outer axis", "alignment": "initial alignment"}

#: What the budget settings' codes mean.
SETTING_TEXTS = {
    "budget": {"exact-additive": "variances of independent sources, adding exactly to the "
                                 "covariance analysis' total"},
    "alignment_term": {"independent-of-sensor-errors":
                       "initial alignment: what the alignment leaves independent of the "
                       "mission's sensor errors (its measurement noise, prior, and the "
                       "noise during the alignment); a sensor error's effect through the "
                       "alignment belongs to that sensor error"},
}

_TERM_KIND = {"ba": ("turn-on bias", "accelerometer"), "bg": ("turn-on bias", "gyro"),
              "gma": ("Gauss-Markov bias", "accelerometer"),
              "gmg": ("Gauss-Markov bias", "gyro"),
              "sfa": ("scale factor", "accelerometer"), "sfg": ("scale factor", "gyro"),
              "asg": ("scale-factor asymmetry", "gyro"),
              "ma": ("misalignment", "accelerometer"), "mg": ("misalignment", "gyro"),
              "vrw": ("VRW", "accelerometer"), "arw": ("ARW", "gyro"),
              "ang": ("angle sensor", "turntable")}


def term_label(name: str) -> str:
    """A contribution's name in words: ``"bg_x"`` -> ``"gyro x turn-on bias"``,
    ``"mg_xz"`` -> ``"gyro x misalignment (about z)"``."""
    if name == "alignment":
        return "initial alignment"
    prefix, _, sub = name.partition("_")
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
    return term_label(code)


def dominant_text(budget: Any) -> str:
    """The one line "what dominates" of a budget: the largest source and, within it, the
    largest term, with their shares of the horizontal position variance at the end."""
    src, share = budget.dominant("source")
    if src is None:
        return ("What dominates: nothing; no error source gives a horizontal position "
                "error (the covariance at the end is zero).")
    terms = budget.shares("horizontal", "term")
    inside = {n: terms[n] for n, s in zip(budget.names, budget.source) if s == src}
    top = max(inside, key=inside.get)
    sigma = budget.final_horizontal_sigma
    line = (f"What dominates: {SOURCE_LABELS.get(src, src)}, {fmt_pct(share)} of the "
            f"horizontal position variance at the end (sigma {fmt(sigma, 'nmi')})")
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
             "the CEP of that group alone; w/o: the CEP of all the others)",
             f"total: horizontal sigma {fmt(budget.final_horizontal_sigma, 'nmi')}, CEP "
             f"{fmt(budget.final_cep, 'nmi')}",
             dominant_text(budget)]
    head = (f"{'':34s} {'sigma_h':>10s} {'share':>8s} {'CEP alone':>10s} "
            f"{'CEP w/o':>10s} {'sigma_v':>10s} {'heading':>10s}")
    units = (f"{'':34s} {'[nmi]':>10s} {'[%]':>8s} {'[nmi]':>10s} {'[nmi]':>10s} "
             f"{'[m/s]':>10s} {'[arcmin]':>10s}")
    for by, title in (("source", "by source"), ("axis", "by sensor axis")):
        lines += ["", f"{title}:", head, units]
        for r in budget.table(by):
            lines.append(
                f"{group_label(r['group'], by):34s} "
                f"{number(r['horizontal_sigma'], '10.4g', 'nmi')} "
                f"{number(100 * r['share'], '8.3g')} "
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
                     "text": dominant_text(budget)},
        "by_source": budget.table("source"),
        "by_axis": budget.table("axis"),
        "by_term": budget.table("term"),
        "labels": {"source": {g: group_label(g, "source")
                              for g in budget.groups("source")},
                   "axis": {g: group_label(g, "axis") for g in budget.groups("axis")},
                   "term": {g: term_label(g) for g in budget.names}},
        "settings": {k: v for k, v in budget_settings(budget.settings).items()
                     if k != "design_digest"},     # the envelope's design.digest
        "units": {"duration": "s", "final_horizontal_sigma": "m", "final_cep": "m",
                  "dominant": {"share": "1", "term_share": "1"},
                  **{by: dict(BUDGET_ROW_UNITS) for by in ("by_source", "by_axis", "by_term")},
                  "settings": settings_units(budget.state_names),
                  **BUDGET_ROW_UNITS},
    }


#: The units of a row of the budget's tables (:meth:`BudgetResult.table`).
BUDGET_ROW_UNITS = {"horizontal_variance": "m^2", "horizontal_sigma": "m", "cep_alone": "m",
              "cep_without": "m", "velocity_sigma": "m/s", "heading_sigma": "rad",
              "share": "1", "velocity_share": "1", "heading_share": "1"}

"""The error-budget section: what each error source and sensor axis contributes to the
navigation error at the mission end and over time."""

from __future__ import annotations

from ...presentation.budget import BUDGET_ROW_UNITS, dominant_text, group_label
from ...presentation.format import fmt, fmt_pct
from ..document import FigureBlock, Paragraph, Table, subaxes
from .common import Section

METHOD = ("The linear error model's covariance split exactly into the contribution of "
          "each independent source: the random constants from the cross covariance of "
          "the navigation and sensor errors that the covariance analysis propagates, each "
          "Gauss-Markov bias and each white noise (ARW, VRW) from a propagation with its "
          "process noise alone. Variances add, so the shares add to 100 %; a sigma or a "
          "CEP does not add: 'CEP alone' is the CEP the group would give by itself, "
          "'CEP without' the CEP of all the others. A sensor error's effect through the "
          "initial alignment counts as that sensor error's; 'initial alignment' is what "
          "the alignment leaves independent of the mission's sensor errors (its "
          "measurement noise, its prior and the noise during the alignment).")


def _table(budget, by: str) -> tuple[list, list]:
    rows, data = [], []
    for r in budget.table(by):
        rows.append([group_label(r["group"], by), fmt(r["horizontal_sigma"], "nmi"),
                     fmt_pct(r["share"]), fmt(r["cep_alone"], "nmi"),
                     fmt(r["cep_without"], "nmi"), fmt(r["velocity_sigma"], "m/s", 3),
                     fmt(r["heading_sigma"], "arcmin", 3), fmt_pct(r["heading_share"])])
        data.append(r)
    return rows, data


def budget_section(design, ctx) -> Section:
    """The error budget of the design's law: tables by source and by sensor axis, the
    stacked variances over time, and what dominates."""
    s = Section("budget", "Error budget")
    view, reason = ctx.try_get("budget")
    if view is None:
        s.missing("the error budget", reason)
        return s
    b = view["result"]
    s.blocks.append(Paragraph(METHOD, size=8.5))
    src, share = b.dominant("source")
    term, tshare = b.dominant("term")
    s.put("dominant_source", src, "")
    s.put("dominant_share", share, "1")
    s.put("dominant_term", term, "")
    s.put("dominant_term_share", tshare, "1")
    s.put("dominant_text", dominant_text(b), "")
    s.put("final_horizontal_sigma", b.final_horizontal_sigma, "m")
    s.put("final_cep", b.final_cep, "m")
    s.blocks.append(Paragraph(dominant_text(b), size=10))
    header = ["group", "sigma_h", "share", "CEP alone", "CEP without", "sigma_v",
              "heading", "heading share"]
    widths = [2.2, 0.9, 0.8, 0.9, 0.95, 0.85, 0.9, 0.8]
    for by, caption in (("source", "by source"), ("axis", "by sensor axis")):
        rows, data = _table(b, by)
        s.numbers[f"by_{by}"] = data
        s.units.update({f"by_{by}.{k}": u for k, u in BUDGET_ROW_UNITS.items()})
        s.blocks.append(Table(header, rows, widths=widths, size=7.5,
                              caption=f"Contributions at the mission end, {caption} "
                                      f"(sigma_h: the root of the horizontal position "
                                      f"variance; sigma_v: of the horizontal velocity).",
                              align=["l"] + ["r"] * 7))
    s.units.update({f"by_{by}.{k}": u for by in ("source", "axis") for k, u in (
        ("horizontal_variance", "m^2"), ("horizontal_sigma", "m"), ("share", "1"),
        ("cep_alone", "m"), ("cep_without", "m"), ("velocity_sigma", "m/s"),
        ("velocity_share", "1"), ("heading_sigma", "rad"), ("heading_share", "1"))})
    if src is None:          # no error source: nothing to stack
        return s
    labels = {g: group_label(g, "source") for g in b.groups("source")}

    def draw(fig, rect):
        axs = subaxes(fig, rect, 2, 1, hspace=0.03, sharex=True)
        b.plot(axes=axs, labels=labels)
    s.blocks.append(FigureBlock(draw, height=5.0, caption=(
        "The error budget over the mission, by source: the horizontal position variance "
        "and the heading variance, stacked (the top of each stack is the total of the "
        "covariance analysis).")))
    return s

"""The error-budget section: what each error source and sensor axis contributes to the
navigation error at the mission end and over time."""

from __future__ import annotations

from insdesign.core.format import fmt, fmt_pct
from insdesign.presentation.budget import (
    BUDGET_ROW_UNITS,
    dominant_text,
    group_label,
    ranked_figure,
)
from insdesign.reporting.document import FigureBlock, Paragraph, Table, subaxes
from insdesign.reporting.sections.common import Section

METHOD = ("The linear error model's covariance split exactly into the contribution of "
          "each independent source: each sensor error (turn-on bias, Gauss-Markov bias, "
          "rate random walk, "
          "scale factor, asymmetry, misalignment, per sensor axis), each white noise (gyro "
          "ARW, accelerometer VRW, per axis), the prior the alignment starts from and its "
          "zero-velocity measurement noise. A sensor's noise during the alignment is that "
          "sensor's: the alignment is a phase, not a source. The alignment filter keeps "
          "the gains of the full model; with them, each source's part of the error the "
          "alignment leaves is exact, and each source is propagated through the mission on "
          "its own. Variances add, so the shares add to 100 %; a source acting in both "
          "phases (a random constant: the heading error the gyrocompass leaves from an "
          "east gyro bias, and the bias itself in the mission) has its cross term shared "
          "equally between them, so that a phase may be negative where the alignment "
          "cancels a sensor error. A sigma or a CEP does not add: 'CEP alone' is the CEP "
          "the group would give by itself, 'CEP without' the CEP of all the others.")


def _table(budget, by: str) -> tuple[list, list]:
    rows, data = [], []
    for r in budget.table(by):
        rows.append([group_label(r["group"], by), fmt(r["horizontal_sigma"], "nmi"),
                     fmt_pct(r["share"]), fmt_pct(r["alignment_share"]),
                     fmt_pct(r["mission_share"]), fmt(r["cep_alone"], "nmi"),
                     fmt(r["cep_without"], "nmi"), fmt(r["velocity_sigma"], "m/s", 3),
                     fmt(r["heading_sigma"], "arcmin", 3), fmt_pct(r["heading_share"])])
        data.append(r)
    return rows, data


def budget_section(design, ctx) -> Section:
    """The error budget of the design's law: tables by source and by sensor axis, the
    stacked variances over time, and what dominates.

    Parameters
    ----------
    design : insdesign.design.Design
        Not read (the budget is computed on the design by the ``"budget"`` analysis):
        the sections' common signature ``(design, ctx)``.
    ctx : ReportContext
        The run's shared, memoised analyses
        (:class:`~insdesign.reporting.context.ReportContext`): ``"budget"``; when it gave
        no result the page says why.

    Returns
    -------
    Section
        Key ``"budget"``: the tables and the stacked-variance figure, and the numbers
        (``dominant_source`` and its ``dominant_share`` [1], ...).
    """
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
    s.put("dominant_horizontal_sigma", b.group_sigma(src) if src is not None else 0.0, "m")
    s.put("final_horizontal_sigma", b.final_horizontal_sigma, "m")
    s.put("final_cep", b.final_cep, "m")
    s.blocks.append(Paragraph(dominant_text(b), size=10))
    header = ["group", "sigma_h", "share", "alignment", "mission", "CEP alone",
              "CEP without", "sigma_v", "heading", "heading share"]
    widths = [2.1, 0.75, 0.65, 0.75, 0.65, 0.75, 0.8, 0.7, 0.75, 0.7]
    for by, caption in (("source", "by source"), ("axis", "by sensor axis")):
        rows, data = _table(b, by)
        s.numbers[f"by_{by}"] = data
        s.units.update({f"by_{by}.{k}": u for k, u in BUDGET_ROW_UNITS.items()})
        s.blocks.append(Table(header, rows, widths=widths, size=7.5,
                              caption=f"Contributions at the mission end, {caption} "
                                      f"(sigma_h: the root of the horizontal position "
                                      f"variance; share: of that variance, split into "
                                      f"its phases, through the alignment and in the "
                                      f"mission; sigma_v: of the horizontal velocity).",
                              align=["l"] + ["r"] * 9))
    s.units.update({f"by_{by}.{k}": u for by in ("source", "axis") for k, u in (
        ("horizontal_variance", "m^2"), ("horizontal_sigma", "m"), ("share", "1"),
        ("cep_alone", "m"), ("cep_without", "m"), ("velocity_sigma", "m/s"),
        ("velocity_share", "1"), ("heading_sigma", "rad"), ("heading_share", "1"),
        ("alignment_share", "1"), ("mission_share", "1"))})
    if src is None:          # no error source: nothing to stack
        return s
    labels = {g: group_label(g, "source") for g in b.groups("source")}

    def ranked(fig, rect):
        x0, y0, w, h = rect
        lab, pw = 0.17 * w, 0.29 * w          # room for the bar labels, panel width
        axs = [fig.add_axes([x0 + lab, y0 + 0.33 * h, pw, 0.62 * h]),
               fig.add_axes([x0 + 2 * lab + pw + 0.07 * w, y0 + 0.33 * h, pw, 0.62 * h])]
        leg = fig.add_axes([x0, y0, w, 0.16 * h])
        ranked_figure(b, axes=axs, legend_ax=leg)
    s.blocks.append(FigureBlock(ranked, height=4.6, caption=(
        "The error budget at the mission end, ranked: each source's and each sensor "
        "axis' share of the horizontal position variance, split into its phases "
        "(hatched: through the alignment; solid: in the mission) and, by axis, into its "
        "sources, each source in one colour in both panels; in brackets the sigma the "
        "group gives alone.")))

    def draw(fig, rect):
        axs = subaxes(fig, rect, 2, 1, hspace=0.03, sharex=True)
        b.plot(axes=axs, labels=labels, kind="time")
    s.blocks.append(FigureBlock(draw, height=5.0, caption=(
        "The error budget over the mission, by source: the horizontal position variance "
        "and the heading variance, stacked (the top of each stack is the total of the "
        "covariance analysis).")))
    return s

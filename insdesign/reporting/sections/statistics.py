"""The Monte Carlo statistics section: the nonlinear SINS over seeded runs, its percentiles
with their confidence, against the covariance; and which statistic each requirement is
judged on."""

from __future__ import annotations

from insdesign.core.format import fmt, fmt_pct
from insdesign.presentation.montecarlo import STATISTIC_LABELS, agreement_text, interval_text
from insdesign.reporting.document import (
    FAIL_COLOR,
    NOTE_COLOR,
    PASS_COLOR,
    FigureBlock,
    Paragraph,
    Table,
    subaxes,
)
from insdesign.reporting.requirements import STATISTICS
from insdesign.reporting.sections.common import Section


def statistics_section(design, ctx) -> Section:
    """The nonlinear ensemble: CEP50/CEP95 of the final and the maximum horizontal error
    with order-statistic intervals, the covariance beside them, and the requirement
    statistics.

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose ``[requirements]`` set which statistics are listed as judged
        on (:data:`insdesign.reporting.requirements.STATISTICS`).
    ctx : ReportContext
        The run's shared, memoised analyses
        (:class:`~insdesign.reporting.context.ReportContext`): ``"nonlinear_montecarlo"``
        (the nonlinear SINS runs); when it gave no result the page says why.

    Returns
    -------
    Section
        Key ``"monte_carlo"``: the percentile tables with their confidence intervals,
        the figures, and the numbers (``final_cep50_value``,
        ``max_cep95_value`` [m], ...).
    """
    s = Section("monte_carlo", "Monte Carlo statistics")
    view, reason = ctx.try_get("nonlinear_montecarlo")
    if view is None:
        s.missing("the nonlinear Monte Carlo", reason)
        _judged(s, design)
        return s
    r = view["result"]
    st = r.statistics()
    ex = r.settings["executor"]
    s.put("runs", r.runs, "1")
    s.put("seed", r.seed, "1")
    s.blocks.append(Paragraph(
        f"{r.runs} runs of the nonlinear SINS (1)-(4) over the mission, each with its own "
        f"draw of the sensor errors ({r.settings['error_scenario']} scenario) and of the "
        f"initial errors its alignment leaves ({r.settings['initial_alignment']}); run i "
        f"draws from run_seed({r.seed}, i), so the ensemble does not depend on the "
        f"{ex['workers']} worker process(es) that ran it. The intervals are "
        f"distribution-free order-statistic intervals of "
        f"{fmt_pct(st['final']['cep50']['confidence'])} confidence."))
    rows, colors = [], {}
    for key, title in (("final", "final"), ("max", "maximum over the mission")):
        for k in ("cep50", "cep95", "rms"):
            if k not in st[key]:
                continue
            stat = st[key][k]
            for part in ("value", "low", "high"):
                s.put(f"{key}_{k}_{part}", stat[part], "m")
            cov_key = "sigma_h" if k == "rms" else k
            cov = st.get("covariance", {}).get(cov_key) if key == "final" else None
            ok = st.get("agrees", {}).get(cov_key) if key == "final" else None
            rows.append([f"{STATISTIC_LABELS[k]}, {title} horizontal error",
                         interval_text(stat), fmt(cov, "nmi") if cov else "-",
                         "-" if ok is None else ("yes" if ok else "NO")])
            if ok is not None:
                colors[len(rows) - 1] = PASS_COLOR if ok else FAIL_COLOR
    s.blocks.append(Table(["statistic", "Monte Carlo [confidence interval]",
                           "covariance", "within"], rows, widths=[3.0, 2.4, 1.0, 0.6],
                          row_colors=colors, align=["l", "r", "r", "l"],
                          caption="Percentiles of the horizontal error over the runs."))
    s.put("agreement", agreement_text(st), "")
    if "agrees" in st:
        s.numbers["agrees"] = dict(st["agrees"])
    s.blocks.append(Paragraph(agreement_text(st), size=9,
                              color=PASS_COLOR if all(st.get("agrees", {}).values())
                              else NOTE_COLOR))

    def draw(fig, rect):
        axs = subaxes(fig, rect, 1, 1)
        r.plot(axes=axs)
    s.blocks.append(FigureBlock(draw, height=3.2, caption=(
        "The ensemble, not one draw: the 5-95 % band and the median of the horizontal "
        "error of the nonlinear runs, with the covariance's CEP and 95 % radius.")))

    def cloud(fig, rect):
        x0, y0, w, h = rect              # the legend goes to the right of the cloud
        axs = subaxes(fig, (x0, y0, 0.6 * w, h), 1, 1)
        r.plot(axes=axs, kind="cloud")
    s.blocks.append(FigureBlock(cloud, height=3.6, caption=(
        "The final horizontal error of each nonlinear run (east, north), with the "
        "covariance's 50 % and 95 % error ellipses and the CEP circles of the covariance "
        "and of the runs: the points should fill the ellipses as the percentages say.")))
    _judged(s, design)
    return s


def _judged(s: Section, design) -> None:
    """The statistic each requirement the design sets is judged on."""
    judged = {k: t for k, t in STATISTICS.items()
              if design.values.get(f"requirements.{k}") is not None}
    rows = [[f"requirements.{k}", text] for k, text in judged.items()]
    s.numbers["judged_on"] = judged
    if rows:
        s.blocks.append(Table(["requirement", "judged on"], rows, widths=[2.0, 5.0],
                              caption="The statistic each requirement is judged on.",
                              align=["l", "l"]))

"""The summary page: a verdict on each requirement, the law and the headline results."""

from __future__ import annotations

from insdesign.core.display import si_unit
from insdesign.core.format import fmt, fmt_pct
from insdesign.models.limits import load_verdict
from insdesign.presentation.covariance import alignment_text, validity_warnings
from insdesign.reporting.context import reason_phrase
from insdesign.reporting.document import (
    FAIL_COLOR,
    NOTE_COLOR,
    PASS_COLOR,
    Heading,
    Notice,
    Paragraph,
    Table,
)
from insdesign.reporting.requirements import FAILED, NOT_EVALUATED, PASSED, STATISTICS
from insdesign.reporting.sections.common import Section


def summary(design, ctx, verdicts, sections: dict[str, Section]) -> Section:
    """One-page summary: requirement verdicts, the law, the optimum, headline errors.

    Made after the other sections, whose numbers it quotes.

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose ``requirements.cep`` [m] the optimum law's CEP is compared with.
    ctx : ReportContext
        The run's shared, memoised analyses
        (:class:`~insdesign.reporting.context.ReportContext`): ``"turntable"`` (whether
        the design's own law is feasible, :func:`law_infeasibility`), ``"covariance"``
        (the alignment and the linear model's validity warnings) and ``"law"``.
    verdicts : list of Verdict
        The verdict on each requirement
        (:func:`insdesign.reporting.requirements.evaluate`).
    sections : dict of str to Section
        The other sections by key (``"modulation"``, ``"rotation_law"``, ``"mission"``,
        ``"monte_carlo"``, ``"optimization"``, ``"comparison"``, ``"budget"``,
        ``"alignment"``, ...), whose numbers make the headline results.

    Returns
    -------
    Section
        Key ``"summary"``: the overall verdict, the requirement table (margins [1]) and
        the headline results, with their numbers [SI].
    """
    s = Section("summary", "Summary")
    n_fail = sum(v.status == FAILED for v in verdicts)
    n_ne = sum(v.status == NOT_EVALUATED for v in verdicts)
    infeasible = law_infeasibility(ctx)
    if infeasible is not None:
        # a second line of defence: the CLI refuses such designs before any analysis
        verdict = ("FAILED: this design's rotation law is not feasible on its turntable"
                   + (f"; {n_fail} of {len(verdicts)} requirements not met" if n_fail
                      else ""))
        color = FAIL_COLOR
    elif not verdicts:
        verdict = "NO REQUIREMENTS SET"
        color = "black"
    elif n_fail:
        verdict = f"FAILED: {n_fail} of {len(verdicts)} requirements not met"
        color = FAIL_COLOR
    elif n_ne:
        verdict = (f"INCOMPLETE: {len(verdicts) - n_ne} of {len(verdicts)} requirements "
                   f"passed, {n_ne} not evaluated")
        color = NOTE_COLOR
    else:
        verdict = f"PASSED: all {len(verdicts)} requirements met"
        color = PASS_COLOR
    s.numbers["verdict"] = verdict
    s.numbers["law_feasible"] = infeasible is None
    s.blocks.append(Paragraph(f"Overall verdict: {verdict}", size=12, color=color))
    # what dominates, how the system was aligned, and whether the linear model holds
    bud = sections.get("budget")
    if bud is not None and "dominant_text" in bud.numbers:
        s.put("what_dominates", bud.numbers["dominant_text"], "")
        s.blocks.append(Paragraph(bud.numbers["dominant_text"], size=10))
    cov, _ = ctx.try_get("covariance")
    if cov is not None:
        s.put("initial_alignment", alignment_text(cov["settings"]), "")
        s.blocks.append(Paragraph(f"Initial alignment: {alignment_text(cov['settings'])} "
                                  f"(see 'The initial alignment').", size=8.5))
        al = sections.get("alignment")
        aln = al.numbers if al is not None else {}
        if "cep_held" in aln and "cep_turning" in aln:
            turning = aln.get("rotation") == "law"
            s.put("alignment_cep_held", aln["cep_held"], "m")
            s.put("alignment_cep_turning", aln["cep_turning"], "m")
            s.blocks.append(Paragraph(
                (f"The block turns by its law during the alignment, as a rotating INS "
                 f"aligns: CEP at mission end {fmt(aln['cep_turning'], 'nmi')}, against "
                 f"{fmt(aln['cep_held'], 'nmi')} with the block held while aligning."
                 if turning else
                 f"The block is held during the alignment: CEP at mission end "
                 f"{fmt(aln['cep_held'], 'nmi')}; aligned turning by its law, as a "
                 f"rotating INS aligns, it would be {fmt(aln['cep_turning'], 'nmi')}."),
                size=8.5))
        for w in validity_warnings(cov["settings"]):
            s.numbers.setdefault("warnings", []).append(w)
            s.blocks.append(Notice(f"Warning: {w}.", color=FAIL_COLOR))
    if infeasible is not None:
        s.numbers["law_infeasible_reason"] = infeasible
        s.blocks.append(Notice(
            "FAILED - the turntable cannot carry out this design's rotation law, so none "
            "of the results below can be realised as designed. " + infeasible
            + " See 'The rotation law' for the loads over a period; 'insdesign optimize' "
              "finds the best law that fits.", color=FAIL_COLOR))
    # the formulas are kept whole (non-breaking spaces), so that a line never starts
    # inside one
    up, low = "(limit\u00a0-\u00a0value)\u00a0/\u00a0limit", \
        "(value\u00a0-\u00a0limit)\u00a0/\u00a0limit"
    s.blocks.append(Paragraph(
        "Each requirement of the design's [requirements] section against the analysed "
        f"value. The margin is {up} for an upper limit and {low} for a lower one, so it "
        "is negative exactly when the requirement fails. A requirement whose analysis "
        "gave no result is NOT EVALUATED, and 'insdesign report --strict' counts it as "
        "not met. Each is judged on the statistic named below the table.", size=8.5))
    rows, colors = [], {}
    for i, v in enumerate(verdicts):
        lim = ("<= " if v.sense == "max" else ">= ") + fmt(v.limit, v.unit)
        rows.append([v.key, v.label, lim, fmt(v.value, v.unit),
                     "-" if v.margin is None else fmt_pct(v.margin), v.status])
        if v.status == FAILED:
            colors[i] = FAIL_COLOR
        elif v.status == PASSED:
            colors[i] = PASS_COLOR
        else:
            colors[i] = NOTE_COLOR
    s.numbers["requirements"] = [v.as_dict() for v in verdicts]
    s.units["requirements"] = {**{v.key: si_unit(v.unit) for v in verdicts}, "margin": "1"}
    if rows:
        s.blocks.append(Table(["requirement", "quantity", "limit", "value", "margin", "verdict"],
                              rows, widths=[2.4, 3.1, 1.2, 1.2, 1.0, 1.6],
                              caption="Requirement verdicts.", row_colors=colors,
                              align=["l", "l", "r", "r", "r", "l"]))
    else:
        s.blocks.append(Paragraph("The design sets no requirements."))
    judged = [f"requirements.{v.key}: {STATISTICS[v.key]}" for v in verdicts
              if v.key in STATISTICS]
    if judged:
        s.numbers["judged_on"] = {v.key: STATISTICS[v.key] for v in verdicts
                                  if v.key in STATISTICS}
        s.blocks.append(Paragraph("Judged on: " + "; ".join(judged) + ".", size=8))
    for v in verdicts:
        if v.status == NOT_EVALUATED:
            s.blocks.append(Paragraph(f"requirements.{v.key} not evaluated: {v.reason}",
                                      size=8, color=NOTE_COLOR))

    # the chosen law and headline numbers, from the other sections
    s.blocks.append(Heading("Rotation law and headline results", 2))
    law, reason = ctx.try_get("law")
    s.blocks.append(Paragraph(f"Rotation law of this design: "
                              f"{law.describe() if law is not None else reason_phrase(reason)}."))
    head = []

    def pick(sec, name, label, unit, digits=4):
        sec_ = sections.get(sec)
        if sec_ is not None and name in sec_.numbers and sec_.numbers[name] is not None:
            val = sec_.numbers[name]
            head.append([label, fmt(val, unit, digits), sec_.title])
            s.put(name, val, sec_.units.get(name, ""))

    pick("modulation", "horizontal_residual_fraction", "horizontal residual fraction", "1")
    pick("modulation", "swing", "swing of the law", "deg")
    pick("rotation_law", "peak_torque", "peak required torque", "N*m")
    pick("mission", "cep", "CEP (50 % radius) at mission end, covariance", "nmi")
    pick("mission", "final_horizontal_sigma",
         "horizontal 1-sigma (sqrt(sigma_E^2 + sigma_N^2)) at mission end, covariance", "nmi")
    pick("mission", "horizontal_sigma_growth",
         "growth of the horizontal 1-sigma (least squares), covariance", "nmi/h")
    pick("monte_carlo", "final_cep50_value",
         "CEP50 (median radius) at mission end, nonlinear Monte Carlo", "nmi")
    pick("monte_carlo", "max_cep95_value",
         "max horizontal error, 95th percentile of the nonlinear Monte Carlo", "nmi")
    pick("optimization", "optimum_amplitude", "optimum amplitude", "deg")
    pick("optimization", "optimum_period", "optimum period", "s")
    pick("optimization", "optimum_objective", "objective of the optimum law: horizontal "
         "1-sigma, its analysis.objective statistic (see 'Optimisation'; it assumes a "
         "perfect alignment)", "nmi")
    after = []
    comp = sections.get("comparison")
    laws = comp.numbers.get("laws") if comp is not None else None
    if laws:
        ranked = [r for r in laws if r.get("final_horizontal_sigma") is not None
                  and r.get("feasible")]
        if ranked:
            best = min(ranked, key=lambda r: r["final_horizontal_sigma"])
            head.append([f"best feasible law of the comparison: {best['name']}, horizontal "
                         f"1-sigma at mission end",
                         fmt(best["final_horizontal_sigma"], "nmi"), comp.title])
            s.put("best_compared_law", best["name"], "")
            s.put("best_compared_final_horizontal_sigma", best["final_horizontal_sigma"], "m")
        opt_row = next((r for r in laws if r.get("name") == "optimum"
                        and r.get("cep") is not None), None)
        cep_req = design.values.get("requirements.cep")
        if opt_row is not None and cep_req is not None:
            ok = opt_row["cep"] <= cep_req
            s.put("optimum_law_cep", opt_row["cep"], "m")
            after.append(Paragraph(
                f"With the optimum law ({opt_row['law']}), the covariance analysis gives a "
                f"CEP at mission end of {fmt(opt_row['cep'], 'nmi')}, "
                + ("within" if ok else "still above")
                + f" the required {fmt(cep_req, 'nmi')}.", size=9,
                color=PASS_COLOR if ok else FAIL_COLOR))
    if head:
        s.blocks.append(Table(["quantity", "value", "from section"], head,
                              widths=[3.3, 1.5, 2.9], caption="Headline results.",
                              align=["l", "r", "l"]))
    s.blocks.extend(after)
    missing = [f"{sec.title}" for sec in sections.values() if sec.unavailable]
    if missing:
        s.blocks.append(Paragraph("Sections with analyses not available in this version: "
                                  + ", ".join(missing) + ". Each says why on its page.",
                                  size=8.5, color=NOTE_COLOR))
    failed = [f"{sec.title}" for sec in sections.values() if sec.not_computed]
    if failed:
        s.blocks.append(Paragraph("Sections with results that could not be computed, or "
                                  "that are infeasible on this turntable: "
                                  + ", ".join(failed) + ". Each says why on its page.",
                                  size=8.5, color=FAIL_COLOR))
    return s


def law_infeasibility(ctx) -> str | None:
    """Why the turntable cannot carry out the design's own law, or None if it can.

    From :func:`insdesign.models.turntable_load.turntable_load` (torque, rate, power and swing
    margins); None also when that analysis gave no result (its section says why).

    Parameters
    ----------
    ctx : ReportContext
        The run's shared analyses (:class:`~insdesign.reporting.context.ReportContext`),
        whose ``"turntable"`` analysis is read.

    Returns
    -------
    str or None
        The exceeded margins in words (:func:`insdesign.models.limits.load_verdict`).
    """
    tt, _ = ctx.try_get("turntable")
    if tt is None or tt["feasible"]:
        return None
    return load_verdict(tt["load"].margins)

"""The comparison section: the standard rotation laws on this turntable and IMU."""

from __future__ import annotations

from insdesign.core.format import fmt, fmt_pct
from insdesign.models.limits import margin_text
from insdesign.presentation.budget import group_label
from insdesign.reporting.context import UNAVAILABLE, WORDING
from insdesign.reporting.document import FAIL_COLOR, NOTE_COLOR, Paragraph, Table
from insdesign.reporting.sections.common import Section


def infeasibility(row: dict) -> str:
    """Why a compared law is not feasible on this turntable: the cable check's message,
    then every other exceeded limit (:func:`insdesign.models.limits.margin_text`)."""
    parts = [row["cable"]] if row.get("cable") else []
    return "; ".join(parts + [margin_text(m) for m in row.get("violations", [])])


def _json_row(row: dict) -> dict:
    """A row of the comparison for the JSON: numbers, and the reason in words."""
    out = {k: v for k, v in row.items()
           if k not in ("cable", "violations", "horizontal_residual_abserr", "t",
                        "horizontal_sigma")}
    if "feasible" in row:
        out["reason"] = "" if row["feasible"] else infeasibility(row)
    return out


def comparison_section(design, ctx) -> Section:
    """The standard laws on this turntable and IMU: error, torque, rate, swing.

    Parameters
    ----------
    design : insdesign.design.Design
        Not read (the compared laws are built on the design by the ``"comparison"``
        analysis): the sections' common signature ``(design, ctx)``.
    ctx : ReportContext
        The run's shared, memoised analyses
        (:class:`~insdesign.reporting.context.ReportContext`): ``"comparison"`` (one row
        per law) and, when no row has a horizontal sigma, ``"covariance"`` for the
        reason; each missing one is said on the page.

    Returns
    -------
    Section
        Key ``"comparison"``: the table of laws (the horizontal sigma at mission end of
        the covariance analysis (8) [m], the horizontal residual [1], peak torque [N*m],
        mean rate [rad/s], swing [rad], feasible), each law's largest error sources,
        and those numbers (``laws``, one dict per law).
    """
    s = Section("comparison", "Comparison of rotation laws")
    s.blocks.append(Paragraph(
        "The same IMU, turntable and mission under each law. The reversing laws are the "
        "paper's: 6 deg/s through 360 deg, reversing on reaching the angle limits, the "
        "lagged one with a first-order rate lag of 10 s; the indexing scheme uses the design's "
        "rotation.dwell and rotation.rotate_time. A law that this turntable cannot "
        "carry out is marked NO, with the reason below the table; its numbers are those "
        "it would have on the same table with slip rings and without a torque limit."))
    rows_data, reason = ctx.try_get("comparison")
    if rows_data is None:
        s.missing("the comparison of laws", reason)
        return s
    have_err = any(r.get("final_horizontal_sigma") is not None for r in rows_data)
    rows, colors, notes = [], {}, []      # notes: (text, colour) below the table
    n_infeasible = 0
    for i, r in enumerate(rows_data):
        if r.get("unavailable"):
            rows.append([r["name"], WORDING[UNAVAILABLE], "-", "-", "-", "-", "-", "-"])
            notes.append((f"{r['name']}: {WORDING[UNAVAILABLE]}: {r['unavailable']}",
                          NOTE_COLOR))
            colors[i] = NOTE_COLOR
            continue
        if r.get("not_computed"):
            wording = WORDING[r["why_kind"]]
            rows.append([r["name"], wording, "-", "-", "-", "-", "-", "-"])
            notes.append((f"{r['name']}: {wording}: {r['not_computed']}", NOTE_COLOR))
            colors[i] = FAIL_COLOR
            continue
        if r["feasible"]:
            feas = "yes"
        else:
            n_infeasible += 1
            notes.append((f"({n_infeasible}) {r['name']} is not feasible on this "
                          f"turntable: {infeasibility(r)}", FAIL_COLOR))
            feas = f"NO ({n_infeasible})"
            colors[i] = FAIL_COLOR
        rows.append([r["name"], r["law"],
                     fmt(r.get("final_horizontal_sigma"), "nmi") if have_err else "-",
                     fmt(r.get("horizontal_residual_fraction"), "1", 3,
                         atol=r.get("horizontal_residual_abserr", 0.0)),
                     fmt(r.get("peak_torque"), "N*m", 3), fmt(r.get("mean_rate"), "deg/s", 3),
                     fmt(r.get("swing"), "deg", 4), feas])
    s.numbers["laws"] = [_json_row(r) for r in rows_data]
    s.units.update({"laws.final_horizontal_sigma": "m", "laws.cep": "m",
                    "laws.dominant_share": "1", "laws.shares": "1",
                    "laws.final_horizontal_sigma_perfect_alignment": "m",
                    "laws.peak_torque": "N*m",
                    "laws.mean_rate": "rad/s", "laws.swing": "rad",
                    "laws.horizontal_residual_fraction": "1",
                    "laws.objective_statistic": "m"})
    s.blocks.append(Table(["law", "parameters", "horizontal sigma at end",
                           "horizontal residual", "peak torque", "mean rate", "swing",
                           "feasible"], rows,
                          # [in]: the numbers and the bold headers fit their cells whole
                          widths=[0.95, 1.55, 0.7, 0.68, 0.74, 0.7, 0.68, 0.57],
                          caption="Rotation laws compared on this turntable and IMU.",
                          row_colors=colors, align=["l", "l", "r", "r", "r", "r", "r", "l"],
                          size=7.0))
    for text, color in notes:
        s.blocks.append(Paragraph(text, size=8, color=color))
    _budgets(s, rows_data)
    if not have_err:
        _, why = ctx.try_get("covariance")
        s.missing("the horizontal sigma at the end of the mission for each law",
                  why or "the covariance analysis did not give it")
    return s


def _budgets(s: Section, rows_data: list[dict]) -> None:
    """The error budget of each compared law: what dominates its horizontal error."""
    rows = []
    for r in rows_data:
        shares = r.get("shares")
        if not shares:
            continue
        top = sorted(shares, key=shares.get, reverse=True)[:3]
        rows.append([r["name"], fmt(r.get("final_horizontal_sigma"), "nmi"),
                     fmt(r.get("cep"), "nmi")]
                    + [f"{group_label(g, 'source')} {fmt_pct(shares[g])}" for g in top]
                    + ["-"] * (3 - len(top)))
    if rows:
        s.blocks.append(Table(["law", "horizontal sigma at end", "CEP at end",
                               "largest source", "second", "third"], rows,
                              widths=[1.2, 0.95, 0.8, 1.35, 1.35, 1.35],
                              caption="The error budget of each law: the sources with the "
                                      "largest shares of the horizontal position variance "
                                      "at the mission end.",
                              align=["l", "r", "r", "l", "l", "l"], size=7.5))

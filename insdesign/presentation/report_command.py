"""A written report for the terminal: what ``insdesign report`` prints after writing the
PDF and its JSON (:class:`insdesign.reporting.ReportResult`), and its ``--json`` object."""

from __future__ import annotations

from typing import Any, Sequence

from insdesign.core.format import fmt, fmt_pct

#: What is known of the founding paper, as the README and the report cite it. The text we
#: have is extracted from its PDF without the title block; a search found no
#: bibliographic record, so its title, authors and journal are not given (not guessed).
FOUNDING_PAPER = (
    "The founding paper: a Russian-language journal article on raising the accuracy of an "
    "aircraft strapdown inertial navigation system (BINS) by forced rotation of its sensor "
    "block; it proposes the sinusoidal law phi_m sin(2 pi t / T) (its eq. 12), whose "
    "residual of a constant horizontal bias is J0(phi_m) (13), zero at 137.79 deg. The "
    "equation numbers (1)-(13) in this report and in insdesign's documentation are its. "
    "Its title, authors and journal are not known to us: the text we have was extracted "
    "from its PDF without the title block.")


def effort_sentences(effort: Any, part: str) -> list[str]:
    """What the report computed differently from the design for a long mission
    (:class:`insdesign.reporting.effort.ReportEffort`), for the ``"mission"`` or the
    ``"optimisation"`` section; empty when nothing was reduced."""
    out = []
    if part == "mission":
        if "simulation_rate" in effort.reduced:
            out.append(
                f"To bound the report's time, the nonlinear simulation runs at "
                f"{fmt(effort.simulation_rate, 'Hz')} instead of the design's "
                f"{fmt(effort.imu_rate, 'Hz')} IMU rate (the same sensor errors; "
                f"'insdesign simulate' runs it at the design's rate).")
        if "monte_carlo_rate" in effort.reduced:
            out.append(
                f"The nonlinear Monte Carlo runs at {fmt(effort.monte_carlo_rate, 'Hz')} "
                f"(its runs are not fewer, so the statistics keep their confidence), to "
                f"bound the report's time; 'insdesign montecarlo' runs at the design's "
                f"rate.")
        if "output_step" in effort.reduced:
            out.append(
                f"The time histories are shown every {fmt(effort.output_step, 's')} "
                f"instead of every {fmt(effort.design_output_step, 's')} "
                f"(analysis.output_step), to bound the report's memory; the values at "
                f"the mission end are unchanged.")
    elif part == "optimisation" and "objective_step" in effort.reduced:
        out.append(
            f"For this long mission the optimiser's objective runs on a "
            f"{fmt(effort.objective_step, 's')} step instead of the design's "
            f"{fmt(effort.covariance_step, 's')} covariance step, to bound the report's "
            f"time and memory, so it searches periods of "
            f"{fmt(effort.min_period, 's')} and longer (30 steps per period); "
            f"'insdesign optimize' runs it on the design's step.")
    return out


def verdict_rows(verdicts: Sequence[Any]) -> list[str]:
    """The requirement table: key, limit, value, margin and verdict of each."""
    if not verdicts:
        return ["the design sets no requirements"]
    lines = [f"{'requirement':<34} {'limit':>14} {'value':>14} {'margin':>9}  verdict"]
    for v in verdicts:
        lim = ("<= " if v.sense == "max" else ">= ") + fmt(v.limit, v.unit)
        margin = fmt_pct(v.margin) if v.margin is not None else "-"
        lines.append(f"{'requirements.' + v.key:<34} {lim:>14} {fmt(v.value, v.unit):>14} "
                     f"{margin:>9}  {v.status}")
    return lines


def report_text(res: Any, design_name: str, not_met: Sequence[Any] = (),
                strict: bool = False) -> str:
    """The text of ``insdesign report``.

    Parameters
    ----------
    res : insdesign.reporting.ReportResult
    design_name : str
    not_met : sequence of Verdict
        The requirements that did not pass.
    strict : bool
        ``--strict`` was given: say what makes the run fail.
    """
    lines = [f"# design review report of {design_name!r}: {res.pages} pages",
             f"# wrote {res.pdf}", f"# wrote {res.json}"]
    lines += verdict_rows(res.verdicts)
    bad_law = not res.data.get("law_feasible", True)
    if bad_law:
        lines.append("FAILED: this design's rotation law is not feasible on its turntable: "
                     + str(res.data["sections"]["summary"]["numbers"].get(
                         "law_infeasible_reason", "")))
    if strict and (not_met or bad_law):
        lines.append("--strict: " + ", ".join(
            [f"requirements.{v.key} {v.status}" for v in not_met]
            + (["the rotation law is infeasible on the turntable"] if bad_law else [])))
    lines += [f"analysis failed: {m}" for m in res.failures.values()]
    return "\n".join(lines)


def _nested(units: dict) -> dict:
    """A section's units (flat, dotted keys: ``"laws.cep"`` for the ``cep`` of the rows of
    ``laws``) nested as the section's ``numbers`` are."""
    out: dict = {}
    for key, unit in units.items():
        *parents, name = key.split(".")
        node = out
        for p in parents:
            nxt = node.setdefault(p, {})
            if not isinstance(nxt, dict):        # a unit for the whole subtree already
                break
            node = nxt
        else:
            node.setdefault(name, unit)
    return out


def report_json(res: Any) -> dict:
    """The body of ``insdesign report --json``: the report's JSON and its files.

    Its ``units`` are the SI unit of each requirement's limit and value (keyed by the
    requirement; its ``margin``, a fraction of the limit, is "1"), each section's own
    ``units`` (keyed by the section, and again under ``numbers`` as the body nests them),
    and the counts of the ``report`` block ("1")."""
    from insdesign.core.display import si_unit
    data = dict(res.data)
    data["files"] = [str(res.pdf), str(res.json)]
    data["units"] = {
        "requirements": {**{r["key"]: si_unit(r["unit"])
                            for r in data.get("requirements", ())}, "margin": "1"},
        "sections": {k: {**dict(sec.get("units", {})),
                         "numbers": _nested(sec.get("units", {}))}
                     for k, sec in data.get("sections", {}).items()},
        "report": {"version": "1", "pages": "1", "figures": "1", "tables": "1",
                   "outline": {"page": "1"}}}
    return data

"""The reproducibility section: provenance, the exact command, seeds, versions, timings."""

from __future__ import annotations

from insdesign.core.format import fmt_seconds
from insdesign.presentation.report_command import FOUNDING_PAPER
from insdesign.reporting.document import Paragraph, Table
from insdesign.reporting.provenance import commit_text
from insdesign.reporting.sections.common import Section


def reproducibility_section(design, ctx, prov: dict) -> Section:
    """Seeds, the exact command, package versions, timings.

    Made last, after every other section, so that the seeds and timings are complete.

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose ``analysis.seed`` is listed beside the analyses' own seeds.
    ctx : ReportContext
        The run's shared context (:class:`~insdesign.reporting.context.ReportContext`):
        its ``seeds``, ``timings`` [s] and ``where`` (main or worker process) are shown.
    prov : dict
        The report's provenance (:func:`insdesign.reporting.provenance.provenance`):
        digest, version, commit, date, design source, overrides, platform, command and
        package versions.

    Returns
    -------
    Section
        Key ``"reproducibility"``: the provenance, seeds and timings tables, the founding
        paper's reference, and those numbers (``timings`` [s]).
    """
    s = Section("reproducibility", "Reproducibility")
    rows = [["design digest (SHA-256 of the normalised design)", prov["digest"]],
            ["insdesign version", prov["insdesign_version"]],
            ["git commit", commit_text(prov)],
            ["date (UTC)", prov["date"]],
            ["design source", prov["design_source"]],
            ["overrides", ", ".join(prov["overrides"]) or "(none)"],
            ["platform", prov["platform"]]]
    s.blocks.append(Table(["item", "value"], rows, widths=[1.9, 6.1], align=["l", "l"],
                          caption="Provenance."))
    s.blocks.append(Paragraph("Exact command:", size=8.5))
    s.blocks.append(Paragraph(prov["command"], size=8, indent=0.2, style="italic"))
    seeds = dict(ctx.seeds)
    seeds.setdefault("analysis.seed", int(design.analysis.seed))
    s.numbers["seeds"] = seeds
    s.units["seeds"] = "1"
    s.blocks.append(Table(["random draw", "seed"], [[k, str(v)] for k, v in seeds.items()],
                          widths=[4, 2], caption="Seeds of every random draw."))
    s.blocks.append(Table(["package", "version"],
                          [[k, v] for k, v in prov["packages"].items()], widths=[3, 3],
                          caption="Package versions.", align=["l", "l"]))
    s.blocks.append(Paragraph(FOUNDING_PAPER, size=8.5))
    s.numbers["founding_paper"] = FOUNDING_PAPER
    tim = {k: v for k, v in ctx.timings.items()}
    s.put("timings", tim, "s")
    s.numbers["timings_where"] = dict(ctx.where)
    if tim:
        rows = [[ANALYSIS_NAMES.get(k, k.replace("_", " ")), fmt_seconds(v),
                 ctx.where.get(k, "main process")] for k, v in tim.items()]
        s.blocks.append(Table(["analysis", "wall time", "computed in"], rows,
                              widths=[4, 1.3, 1.7], align=["l", "r", "l"],
                              caption="Wall time of each analysis in this run, where it was "
                                      "computed: the covariance analysis, the simulation "
                                      "and the Monte Carlo run in a worker process while "
                                      "the main process runs the optimiser, so their times "
                                      "overlap; an analysis that needed another one not "
                                      "yet computed includes its time."))
    return s


#: readable names of the analyses, for the timings table
ANALYSIS_NAMES = {"law": "rotation law (set-up)",
                  "effort": "the report's effort for the mission's length (set-up)",
                  "turntable": "turntable loads of the law",
                  "modulation": "modulation analysis of the law",
                  "residual_sweep": "residual against amplitude (check of eq. 13)",
                  "comparison": "comparison of rotation laws",
                  "modal": "modes and frequency response of the error model",
                  "covariance": "covariance analysis (8)",
                  "simulation": "nonlinear simulation (1)-(4)",
                  "montecarlo": "Monte Carlo runs of the linear model",
                  "nonlinear_montecarlo": "Monte Carlo runs of the nonlinear SINS",
                  "budget": "error budget",
                  "alignment": "initial alignment and its effect on the CEP",
                  "rotation_problem": "building the optimisation problem (objective "
                                      "kernels)",
                  "optimum": "optimum of the design's law family (global stage, IPOPT, "
                             "the design's own law)",
                  "pareto": "error against the torque limit (Pareto curve)",
                  "motion": "the vehicle's manoeuvres (rates and accelerations)",
                  "metrics": "modulation metrics (resonances, offsets, manoeuvres)"}

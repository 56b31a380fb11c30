"""PDF design-review reports: ``insdesign report [DESIGN] [--set ...] [-o PATH] [--strict]``.

The report is a multi-page vector PDF with a JSON file beside it that holds every number
in the PDF (SI values, with units). Its sections are: title page, summary (a verdict on
each requirement), the design and its assumptions, the rotation law, modulation, the
error model, the mission, a comparison of rotation laws, the optimisation, and
reproducibility. Each section is a function of the design and a shared context
(:mod:`insdesign.reporting.sections`). A section whose analysis gave no result says why on
its page, and never shows a placeholder number: "not available in this version" for an
analysis that this version cannot do for this design, "not computed" for one the design
does not ask for, "could not be computed" for one that ran and failed, "infeasible on
this turntable" when the optimiser finds no law within the turntable's limits. A design
that an analysis finds invalid (e.g. a route that reaches a pole) gets no report at all,
like any invalid design; so does an output path that cannot be written, which is checked
before any analysis runs. Both files are written whole or not at all; a Ctrl-C before
they are complete leaves neither, and once they are complete the run finishes.

Every number is shown through :mod:`insdesign.core.format` and every sentence
made from analysis numbers (the turntable's margins, what relaxing a limit is worth, the
assumptions behind an analysis' codes) comes from :mod:`insdesign.presentation`; the
report reads numbers and never parses text.

Modules: :mod:`~insdesign.reporting.context` (memoised analyses, reasons for a missing
result), :mod:`~insdesign.reporting.providers` (adapters to the analysis modules, one
module per family of analyses), :mod:`~insdesign.reporting.background` (the analyses that
run in worker processes while the optimiser runs), :mod:`~insdesign.reporting.sections`
(a package, one module per section),
:mod:`~insdesign.reporting.requirements` (verdicts),
:mod:`~insdesign.reporting.document` (page layout), :mod:`~insdesign.reporting.figures`,
:mod:`~insdesign.reporting.provenance`, :mod:`~insdesign.reporting.writer`.
"""

from __future__ import annotations

from insdesign.reporting.writer import ReportResult, default_path, write_report

__all__ = ["write_report", "ReportResult", "default_path"]

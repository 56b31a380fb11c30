"""The sections of the design-review report, one module per section.

Each section is a function ``section(design, ctx) -> Section``: it asks the shared
:class:`~insdesign.reporting.context.ReportContext` for the analyses it needs, and returns
its page content (blocks for :class:`~insdesign.reporting.document.Document`) together with
every number it shows, in SI, with units, for the JSON. A section whose analysis gave no
result says so on its page and puts the reason in the JSON, worded for what happened
(:meth:`Section.missing`); it never shows a placeholder number.

=====================  =================================================================
module                 section
=====================  =================================================================
``title``              the title page's numbers (drawn by the writer)
``summary``            requirement verdicts and headline results (made last, from the
                       other sections)
``design``             every design parameter, and the assumptions
``law``                the rotation law against the turntable's limits
``modulation``         residual fractions (eq. 11) and residual against amplitude (13)
``error_model``        modal periods, poles and frequency response of (5)-(7)
``alignment``          the initial alignment, what it leaves and does to the CEP
``mission``            covariance (8), nonlinear simulation (1)-(4), Monte Carlo
``budget``             the error budget: each source's and sensor axis' share
``statistics``         the nonlinear Monte Carlo's percentiles with their confidence,
                       and the statistic each requirement is judged on
``comparison``         the standard rotation laws on this turntable and IMU
``optimization``       the constrained optimum and the Pareto curve
``reproducibility``    provenance, seeds, versions and timings (made last)
=====================  =================================================================

To add a section: write a module here with a function ``(design, ctx) -> Section`` that
takes its analyses from ``ctx`` (register a new analysis in
:func:`insdesign.reporting.providers.register_all`), and add the function to
:data:`SECTIONS` at the place it should have in the report.
"""

from __future__ import annotations

from typing import Callable

from insdesign.reporting.sections.alignment import alignment_section
from insdesign.reporting.sections.budget import budget_section
from insdesign.reporting.sections.common import Section
from insdesign.reporting.sections.comparison import comparison_section
from insdesign.reporting.sections.design import design_section
from insdesign.reporting.sections.error_model import error_model_section
from insdesign.reporting.sections.law import rotation_law_section
from insdesign.reporting.sections.mission import mission_section
from insdesign.reporting.sections.modulation import modulation_section
from insdesign.reporting.sections.optimization import optimization_section
from insdesign.reporting.sections.reproducibility import ANALYSIS_NAMES, reproducibility_section
from insdesign.reporting.sections.statistics import statistics_section
from insdesign.reporting.sections.summary import law_infeasibility, summary
from insdesign.reporting.sections.title import title_page

__all__ = ["Section", "SECTIONS", "ANALYSIS_NAMES", "title_page", "summary",
           "law_infeasibility", "design_section", "rotation_law_section",
           "modulation_section", "error_model_section", "mission_section",
           "comparison_section", "optimization_section", "reproducibility_section",
           "alignment_section", "budget_section", "statistics_section"]

#: The sections after the title and summary pages, in order.
SECTIONS: tuple[Callable, ...] = (design_section, rotation_law_section, modulation_section,
                                  error_model_section, alignment_section, mission_section,
                                  budget_section, statistics_section, comparison_section,
                                  optimization_section)

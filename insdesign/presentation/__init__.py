"""Presentation: every number and sentence a person reads, made from results' numbers.

Results (:mod:`insdesign.analyses.covariance`, :mod:`insdesign.optimization`, ...) hold numbers,
integer statuses and codes; this package turns them into text, JSON objects and report
wording. It imports no model: its functions read the attributes of the result objects
they are given, so the models, the CLI (:mod:`insdesign.cli`) and the report
(:mod:`insdesign.reporting`) all depend on it and it depends on none of them.

Leaf modules (they import nothing from insdesign but :mod:`insdesign.core.units` and
:mod:`insdesign.core.errors`, so a model may use them to word an exception message or to draw
its ``.plot()``):

:mod:`.format` -- number formatting, done one way
    ``fmt(value, unit, digits=4, inf="unlimited", atol=0.0)`` an SI value in a display
    unit (``"1.234 nmi"``; None -> ``"-"``); ``number(value, spec, unit="1", atol=0.0)``
    a bare number in a format spec, for text tables; ``fmt_entry(x, atol=0.0)`` a matrix
    entry; ``fmt_pct(fraction, digits=3, atol=0.0)``; ``fmt_seconds(t)``;
    ``format_quantity(value, unit)`` the design-file syntax; ``denoise(value, atol)``.
    ``atol`` is the precision of the computation that made the value, as the result
    states it (``ModulationResult.abserr[name]``): values within it are shown as 0.
    There is no hidden threshold.
:mod:`.limits` -- the one table of turntable limits and their words
    ``LIMITS[name]`` (``"torque"``, ``"rate"``, ``"power"``, ``"angle_range"``) ->
    :class:`.limits.Limit` with ``attribute``, ``key`` (``"turntable.max_torque"``),
    ``unit``, ``scale`` (SI per unit), ``step``, ``noun``, ``peak``;
    ``margin_text(margin)``, ``load_verdict(margins)`` (a law's verdict on a turntable,
    ``TurntableLoad.summary()['message']``), ``infeasible_law_message(margins,
    impulsive)``, ``infeasibility_message(rec)`` (an optimiser
    :class:`~insdesign.optimization.Infeasibility`), ``test_law_text(family, law)``.

:mod:`.plotting` -- every result's ``.plot()``
    ``plot_panels(x, x_si_unit, x_quantity, panels)`` draws :class:`.plotting.Panel`
    objects (SI values) each in the unit a person reads (``display_unit(values, si_unit)``:
    m or nmi, arcsec, arcmin or deg, deg/h or deg/s; ``time_unit(t)``: s, min or h),
    labelled; a result's ``.plot()`` only describes its panels.
:mod:`.display`
    The units of display: ``STATE_UNITS`` (SI unit of a state -> display unit),
    ``VARIABLE_UNITS`` (optimiser variables), ``PEAK_UNITS``, ``state_unit(si)``,
    ``si_unit(unit)`` (the SI unit of a unit's dimension: ``"deg/h"`` -> ``"rad/s"``).

Other modules:

:mod:`.envelope` -- the one JSON shape of every command
    ``envelope(command, design, body, warnings)`` and the JSON Schema of it
    (``json_schema(command)``); see that module.
:mod:`.optimum`
    ``relaxing_text(name, sensitivity)`` and ``relaxing_buys(opt)`` (what another step
    of a limit buys, to first order), ``constraint_rows(opt)`` (the report's constraint
    table: ``name``, ``active``, ``sensitivity``, ``worth``), ``status_text(opt)``,
    ``pareto_status_texts(curve)`` (IPOPT's status or ``"Infeasible: ..."`` per point),
    ``optimum_text``, ``optimize_text``, ``optimize_json``, ``family_json``.
:mod:`.covariance`
    ``covariance_settings(settings)`` (the result's codes in words: the initial
    alignment, process noise, CEP, growth), ``alignment_text(settings)``,
    ``display_sigma(res)`` (final sigmas in display units), ``covariance_text``,
    ``covariance_json``.
:mod:`.simulation`
    ``simulation_info(info)`` (codes in words), ``simulation_text``,
    ``simulation_json``.
:mod:`.modulation`
    ``modulation_table(res)`` (lines; values within ``res.abserr`` shown as 0),
    ``modulation_text``, ``modulation_json``.
:mod:`.design`
    ``check_text(design)``, ``check_json(design)``.
:mod:`.report`
    ``verdict_rows(verdicts)``, ``report_text(res, design_name, not_met, strict)``,
    ``report_json(res)`` (what ``insdesign report`` prints).

For the report: ``fmt``, ``fmt_entry``, ``fmt_pct`` and ``fmt_seconds`` format every number
of the report (pass ``atol`` to show noise as zero); the turntable's words come from
:func:`.limits.margin_text` and
:func:`.limits.load_verdict` applied to ``TurntableLoad.margins`` (no text to parse), the
optimiser's from :func:`.optimum.constraint_rows`, :func:`.optimum.relaxing_buys` and
:func:`.optimum.pareto_status_texts`, the assumptions from
:func:`.covariance.covariance_settings` and :func:`.simulation.simulation_info`.
"""

from insdesign.core.format import (
                                   denoise,
                                   fmt,
                                   fmt_entry,
                                   fmt_pct,
                                   fmt_seconds,
                                   format_quantity,
                                   number,
)
from insdesign.presentation.limits import (
                                   LIMITS,
                                   Limit,
                                   infeasibility_message,
                                   infeasible_law_message,
                                   load_verdict,
                                   margin_text,
)
from insdesign.presentation.optimum import (
                                   constraint_rows,
                                   pareto_status_texts,
                                   relaxing_buys,
                                   relaxing_text,
)

__all__ = ["fmt", "number", "fmt_entry", "fmt_pct", "fmt_seconds", "format_quantity",
           "denoise", "LIMITS", "Limit", "margin_text", "load_verdict",
           "infeasible_law_message", "infeasibility_message", "relaxing_text",
           "relaxing_buys", "constraint_rows", "pareto_status_texts"]

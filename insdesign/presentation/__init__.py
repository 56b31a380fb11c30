"""Presentation: every number and sentence a person reads, made from results' numbers.

Results (:mod:`insdesign.analyses`, :mod:`insdesign.optimization`) hold numbers, integer
statuses and codes; this package turns them into the text and the JSON object of each
command. Nothing below it imports it; the command line (:mod:`insdesign.cli`) and the
report (:mod:`insdesign.reporting`) sit above it. How one number is written
(:mod:`insdesign.core.format`), the units of display (:mod:`insdesign.core.display`) and
the figures' axes (:mod:`insdesign.core.figures`) are the core's, so that a result's
``.plot()`` and an exception's message word a value the same way.

One module per command's words:

:mod:`.envelope` -- the one JSON shape of every command
    ``envelope(command, design, body, warnings)`` and its JSON Schema
    (``json_schema(command)``).
:mod:`.optimum`
    ``relaxing_text(name, sensitivity)`` and ``relaxing_buys(opt)`` (what another step
    of a limit buys, to first order), ``constraint_rows(opt)`` (the report's constraint
    table), ``status_text(opt)``, ``pareto_status_texts(curve)``, ``optimum_text``,
    ``optimize_text``, ``optimize_json``, ``family_json``.
:mod:`.covariance`
    ``covariance_settings(settings)`` (the result's codes in words), ``alignment_text``,
    ``display_sigma(res)``, ``covariance_text``, ``covariance_json``.
:mod:`.simulation`
    ``simulation_info(info)``, ``simulation_text``, ``simulation_json``.
:mod:`.modulation`
    ``modulation_table(res)``, ``modulation_text``, ``modulation_json``.
:mod:`.montecarlo`, :mod:`.budget`, :mod:`.allan`
    The Monte Carlo, error budget and Allan-variance commands' text and JSON.
:mod:`.design`
    ``check_text(design)``, ``check_json(design)``.
:mod:`.limits`
    ``load_summary(load)``: a turntable load's peaks and margins with units (the limits
    themselves and their words are :mod:`insdesign.models.limits`).
:mod:`.report_command`
    ``verdict_rows(verdicts)``, ``report_text``, ``report_json`` (what ``insdesign
    report`` prints).

A new command's words go in a module here named for it; its numbers come from the
analysis it calls.
"""

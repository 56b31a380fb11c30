"""The analyses: what a design's models give over its mission.

- :mod:`.covariance`: the covariance analysis (8) of the linear error model;
- :mod:`.alignment`: the initial alignment and the errors it leaves;
- :mod:`.simulation` and :mod:`.sweeps`: the nonlinear SINS flown with its rotating
  block, and swept over a law's amplitude or period;
- :mod:`.montecarlo`: Monte Carlo ensembles of the nonlinear SINS and of the covariance;
- :mod:`.budget` (:mod:`.budget_result`): what each error source contributes;
- :mod:`.modulation` and :mod:`.modulation_metrics`: what a rotation law leaves of each
  sensor error;
- :mod:`.modal`: the error model's modes (Schuler, Foucault, Earth rate);
- :mod:`.objective`: the navigation-error objective a rotation law is optimised for.

A new analysis is a module here: a function of a design (and its models) returning a
result object of :mod:`insdesign.core.tables`, with its words in
:mod:`insdesign.presentation` and, if the report shows it, a section in
:mod:`insdesign.reporting.sections`.
"""

"""The linearised SINS error model (paper eqs. 5-7): equations, python-control systems, the
augmented state layout, the discretisation engine and the responses.

The package is split by role, as python-control splits ``statesp`` / ``timeresp``:

==========================================  ===============================================
:mod:`~insdesign.models.error_model.pinson`        ``F`` (5)-(6), ``G`` (7), state names and units,
                                            the vertical-channel options, the baro loop
:mod:`~insdesign.models.error_model.layout`        :class:`ErrorStateLayout`: the sensor-error
                                            states appended to the navigation errors
:mod:`~insdesign.models.error_model.systems`       python-control face: :func:`error_model`,
                                            :func:`augmented_error_model`,
                                            :func:`error_system`
:mod:`~insdesign.models.error_model.block`         the sensor block along a trajectory:
                                            :func:`block_state`, :func:`block_attitude`
:mod:`~insdesign.models.error_model.engine`        ``expm``, :func:`discretize` (exact step
                                            matrices along a trajectory and a rotation law)
:mod:`~insdesign.models.error_model.propagation`   :func:`propagate`,
                                            :func:`propagate_states`
:mod:`~insdesign.models.error_model.responses`     :func:`constant_error_response`,
                                            :func:`error_response`, :func:`fitted_slope`
==========================================  ===============================================

The sign conventions (errors are computed minus true; ``phi`` with ``C_ns(computed) = (I +
[phi x]) C_ns(true)``) and the equations are stated once, in
:mod:`~insdesign.models.error_model.pinson`.

Every public name of the submodules is importable from here (``from insdesign.models.error_model
import discretize``). The names are loaded on first use (PEP 562): importing
:mod:`insdesign.models.error_model.pinson` alone, as the nonlinear mechanisation does for the baro
loop, does not import python-control (about 1 s).

Examples
--------
>>> import math, numpy as np
>>> from insdesign.models.error_model import error_model, constant_error_response
>>> from insdesign.models.rotation import Sinusoidal
>>> sys = error_model(math.radians(55))                 # 9 states, named signals
>>> sub = sys["dN", "bgx"]                              # python-control indexing
>>> t = np.arange(0.0, 3 * 3600.0 + 1.0)
>>> r = constant_error_response(t, Sinusoidal(math.radians(137.79), 120.0),
...                             lat=math.radians(55), gyro_bias_s=(4.8e-8, 0.0, 0.0))
>>> r.position_error_n.shape
(10801, 3)
"""

from __future__ import annotations

import importlib

#: Submodule of each public name.
_EXPORTS = {
    **dict.fromkeys(("NAV_STATES", "NAV_UNITS", "SENSOR_INPUTS", "SENSOR_INPUT_UNITS",
                     "VERTICAL_CHANNELS", "BARO_NATURAL_FREQUENCY", "BARO_DAMPING",
                     "MAX_ABS_LATITUDE", "UnstableVerticalWarning", "check_vertical",
                     "check_latitude", "nav_state_names", "nav_indices", "nav_matrix",
                     "baro_gains", "input_matrix"), "pinson"),
    **dict.fromkeys(("TERMS", "ErrorStateLayout"), "layout"),
    **dict.fromkeys(("ErrorModelInfo", "error_model", "augmented_error_model",
                     "error_system"), "systems"),
    **dict.fromkeys(("resolve_trajectory", "table_motion", "block_state",
                     "block_attitude"), "block"),
    **dict.fromkeys(("QUADRATURE_NODES", "NAV_BLOCK", "Discretization", "discretize",
                     "discretize_windows", "noise_densities", "gauss_nodes", "expm_steps",
                     "embed_nav"), "engine"),
    **dict.fromkeys(("propagate", "propagate_states"), "propagation"),
    **dict.fromkeys(("ConstantErrorResponse", "constant_error_response", "error_response",
                     "fitted_slope"), "responses"),
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))

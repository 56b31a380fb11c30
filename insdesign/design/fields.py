"""The design schema: every key of a design file, its type, unit, default and bounds.

:data:`SCHEMA` maps a dotted key to its :class:`~insdesign.design.schema.Field`. It is
assembled from the key tables of the design layer: the ``mission``, ``turntable``,
``analysis`` and ``requirements`` keys below, the ``imu`` keys of
:mod:`insdesign.design.imu_keys`, the ``rotation`` keys of each law of
:mod:`insdesign.design.law_keys` and the ``alignment`` keys of
:mod:`insdesign.design.alignment_keys`. No physical model is imported.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping

from insdesign.core.units import DEG
from insdesign.design.alignment_keys import ALIGNMENT_FIELDS
from insdesign.design.imu_keys import IMU_FIELDS
from insdesign.design.law_keys import LAW_KEYS, design_fields
from insdesign.design.schema import (
    NONNEGATIVE,
    POSITIVE,
    Field,
    quantity,
)

if sys.version_info >= (3, 11):
    pass
else:  # pragma: no cover - exercised on Python 3.10 only
    pass

SECTIONS = ("mission", "imu", "rotation", "turntable", "alignment", "analysis",
            "requirements")

#: Keys that say where independent work runs (:func:`insdesign.runtime.executor.executor_for`),
#: not what it computes: not part of :meth:`Design.digest`.
EXECUTION_KEYS = ("analysis.workers", "analysis.scheduler")
#: Longest mission a design may ask for [s] (30 days): the engines stream it in bounded
#: memory (O(output samples)).
MAX_DURATION = 30 * 86400.0

SEGMENT_SCHEMA: dict[str, Field] = {
    "kind": Field("choice", choices=("straight", "turn", "climb", "speed"),
                  doc="segment type"),
    "duration": quantity("s", **POSITIVE, doc="segment duration"),
    "heading_change": quantity("deg", doc="heading change of a turn (positive to the right)"),
    "altitude_change": quantity("m", doc="altitude change of a climb (negative: descent)"),
    "speed_change": quantity("m/s", doc="ground-speed change"),
}

_MISSION: dict[str, Field] = {
    "mission.name": Field("str", default="unnamed design", doc="design name"),
    "mission.profile": Field("choice", default="flight",
                             choices=("flight", "stationary", "ship"),
                             doc="flight profile, a stationary IMU, or a ship (legs plus "
                                 "sea-state motion)"),
    "mission.latitude": quantity("deg", "55 deg", lo=-90 * DEG, hi=90 * DEG,
                                 doc="initial geodetic latitude"),
    "mission.longitude": quantity("deg", "0 deg", lo=-180 * DEG, hi=360 * DEG,
                                  doc="initial longitude"),
    "mission.altitude": quantity("m", "0 m", lo=-500.0, hi=30000.0,
                                 doc="initial altitude above the ellipsoid"),
    "mission.duration": quantity("h", "3 h", lo=0.0, hi=MAX_DURATION, lo_open=True,
                                 doc="mission duration (at most 30 days)"),
    "mission.speed": quantity("m/s", "220 m/s", lo=0.0, hi=1000.0,
                              doc="initial ground speed (flight profile)"),
    "mission.heading": quantity("deg", "0 deg", lo=-360 * DEG, hi=360 * DEG,
                                doc="initial true heading, clockwise from north"),
    "mission.segments": Field("table_list", default=[], item_schema=SEGMENT_SCHEMA,
                              required=("kind", "duration"),
                              doc="flight segments in order; straight flight fills the rest"),
    # the ship profile's sea-state motion (insdesign.models.sea.SeaMotion)
    "mission.sea.state": Field("int", lo=0, hi=9,
                               doc="WMO sea-state code 0-9 (ship): waves from WMO code "
                                   "table 3700 and the NATO modal periods"),
    "mission.sea.roll_amplitude": quantity("deg", **NONNEGATIVE, hi=45 * DEG,
                                           doc="roll amplitude of the hull (ship)"),
    "mission.sea.roll_period": quantity("s", lo=1.0, hi=600.0,
                                        doc="roll period (ship; the hull's natural roll)"),
    "mission.sea.pitch_amplitude": quantity("deg", **NONNEGATIVE, hi=20 * DEG,
                                            doc="pitch amplitude of the hull (ship)"),
    "mission.sea.pitch_period": quantity("s", lo=1.0, hi=600.0, doc="pitch period (ship)"),
    "mission.sea.yaw_amplitude": quantity("deg", **NONNEGATIVE, hi=30 * DEG,
                                          doc="yaw amplitude about the course (ship)"),
    "mission.sea.yaw_period": quantity("s", lo=1.0, hi=600.0, doc="yaw period (ship)"),
    "mission.sea.heave_amplitude": quantity("m", **NONNEGATIVE, hi=20.0,
                                            doc="heave amplitude (ship)"),
    "mission.sea.heave_period": quantity("s", lo=1.0, hi=600.0, doc="heave period (ship)"),
}

_TURNTABLE: dict[str, Field] = {
    "turntable.inertia": quantity("kg*m^2", "0.05 kg*m^2", **POSITIVE, hi=1e3, per_axis=2,
                                  doc="inertia about each axis (table plus sensor block)"),
    "turntable.max_torque": quantity("N*m", "0.4 N*m", **POSITIVE, hi=1e4, per_axis=2,
                                     doc="motor torque limit"),
    "turntable.max_rate": quantity("deg/s", "20 deg/s", **POSITIVE, hi=36000 * DEG,
                                   per_axis=2, doc="rate limit"),
    "turntable.max_power": quantity("W", "unlimited", **POSITIVE, unlimited=True,
                                    per_axis=2, doc="motor mechanical power limit"),
    "turntable.angle_range": quantity("deg", "unlimited", **POSITIVE, unlimited=True,
                                      per_axis=2, doc="total swing allowed by the cable "
                                                      "('unlimited': slip rings)"),
    "turntable.viscous_friction": quantity("N*m*s/rad", "0 N*m*s/rad", **NONNEGATIVE,
                                           per_axis=2, doc="viscous friction coefficient"),
    "turntable.coulomb_friction": quantity("N*m", "0 N*m", **NONNEGATIVE, per_axis=2,
                                           doc="Coulomb (dry) friction torque"),
    "turntable.axes": Field("int", lo=1, hi=2,
                            doc="number of axes the turntable has: 1 (the inner, z) or 2 "
                                "(inner z and outer x); unset: those the design's law "
                                "turns"),
    "turntable.block_inertia": quantity("kg*m^2", **POSITIVE, hi=1e3, per_axis=3,
                                        doc="principal inertias x, y, z of the inner "
                                            "assembly (block and inner table); unset: "
                                            "isotropic"),
}

_ANALYSIS_REQUIREMENTS: dict[str, Field] = {
    "analysis.vertical_channel": Field("choice", default="baro-damped",
                                       choices=("baro-damped", "free", "none"),
                                       doc="vertical channel of the error model and simulation"),
    "analysis.objective": Field("choice", default="end-window",
                                choices=("end-window", "final", "mission-rms",
                                         "final-cep", "peak"),
                                doc="statistic of the horizontal error the optimiser "
                                    "minimises (from the design's alignment)"),
    "analysis.objective_window": Field("ratio", default=0.1, lo=0.01, hi=1.0,
                                       doc="fraction of the mission at its end over "
                                           "which 'end-window' averages"),
    "analysis.objective_phases": Field("int", default=4, lo=1, hi=64,
                                       doc="start offsets of the law over its period "
                                           "that the objective combines (1: off)"),
    "analysis.objective_phase_statistic": Field("choice", default="mean",
                                                choices=("mean", "worst"),
                                                doc="how the objective combines its "
                                                    "phases: root mean square or worst"),
    "analysis.covariance_step": quantity("s", "1 s", **POSITIVE, hi=600.0,
                                         doc="time step of the covariance analysis"),
    "analysis.output_step": quantity("s", "10 s", **POSITIVE, hi=3600.0,
                                     doc="output interval of simulations"),
    "analysis.monte_carlo_runs": Field("int", default=200, lo=0, hi=100000,
                                       doc="number of Monte Carlo runs"),
    "analysis.seed": Field("int", default=20261213, lo=0, hi=2 ** 63 - 1,
                           doc="seed of every random draw"),
    "analysis.error_scenario": Field("choice", default="random",
                                     choices=("random", "nominal"),
                                     doc="'random': sensor errors drawn from the imu "
                                         "1-sigma values; 'nominal': the constant errors "
                                         "as given, with their signs"),
    "analysis.allow_implausible": Field(
        "bool", doc="true: accept sensor and turntable values beyond the plausibility "
                    "bounds of every grade (see 'Plausibility bounds'); unset: refuse "
                    "them as a likely unit slip"),
    "analysis.workers": Field("int", lo=1, hi=4096,
                              doc="local worker processes for independent work (Monte "
                                  "Carlo runs, sweeps, Pareto points; default one per "
                                  "core); --workers"),
    "analysis.scheduler": Field("str", doc="dask.distributed scheduler address "
                                           "(tcp://host:8786) to send that work to; "
                                           "--scheduler"),
    "requirements.cep": quantity("nmi", **POSITIVE, doc="max CEP at mission end (covariance)"),
    "requirements.horizontal_error_growth": quantity("nmi/h", **POSITIVE,
                                                     doc="max growth of the horizontal sigma"),
    "requirements.max_horizontal_error": quantity("nmi", **POSITIVE,
                                                  doc="max horizontal error of the simulation"),
    "requirements.residual_fraction": Field("ratio", lo=0.0, hi=1.0,
                                            doc="max horizontal residual fraction of a bias"),
    "requirements.torque_margin": Field("ratio", lo=0.0, hi=1.0,
                                        doc="min torque margin, as a fraction of the limit"),
}


class _RegistryView(Mapping):
    """A read-only mapping rebuilt from the rotation laws' keys when they change.

    A law may be registered after this module is imported; the view below follows
    :data:`insdesign.design.law_keys.LAW_KEYS`.
    """

    def __init__(self, build):
        self._build, self._state, self._data = build, None, {}

    def _current(self) -> dict:
        state = tuple(LAW_KEYS.values())
        if state != self._state:
            self._data, self._state = self._build(), state
        return self._data

    def __getitem__(self, key):
        return self._current()[key]

    def __iter__(self):
        return iter(self._current())

    def __len__(self):
        return len(self._current())

    def __repr__(self):
        return repr(self._current())


#: The design schema: dotted key -> :class:`~insdesign.design.schema.Field`, in the order
#: ``insdesign check`` shows the keys. The ``imu`` keys come from
#: :data:`insdesign.design.imu_keys.IMU_FIELDS`, the ``rotation`` keys from the laws' keys
#: (:func:`insdesign.design.law_keys.design_fields`).
SCHEMA: Mapping[str, Field] = _RegistryView(
    lambda: {**_MISSION, **IMU_FIELDS, **design_fields(), **_TURNTABLE,
             **ALIGNMENT_FIELDS, **_ANALYSIS_REQUIREMENTS})

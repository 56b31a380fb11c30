"""Rotation laws of the sensor block (paper section 2, eqs. 9-13), and their registry.

A law gives, for each turntable axis it drives, the angle [rad], rate [rad/s] and angular
acceleration [rad/s^2] at an array of times [s], vectorised (no Python loop over time
points), and its period [s]. Axis names follow the package convention: ``"z"`` is the
inner (vertical) axis, ``"x"`` the outer axis of a dual-axis table, and
``C_bs = R_x(outer) @ R_z(inner)`` (eq. 9; :func:`C_bs_from_angles`).

The laws
--------
=============================  =========================================================
:class:`NoRotation`            ``none``: the block stays put (a classical strapdown INS)
:class:`Continuous`            ``continuous``: constant rate, one turn per period (slip rings)
:class:`Reversing`             ``reversing``: the paper's ideal uniform law, 0 -> sweep -> 0
:class:`LaggedReversing`       ``lagged-reversing``: the paper's real uniform law (rate lag)
:class:`TrapezoidalReversing`  ``trapezoidal-reversing``: a finite acceleration
:class:`Sinusoidal`            ``sinusoidal``: the paper's law ``phi_m sin(2 pi t / T)`` (12)
:class:`Indexing`              ``indexing``: rotate-and-dwell (2-, 4-, 8-, 16-position)
:class:`Tabulated`             ``tabulated``: samples of phi(t), a periodic cubic spline
=============================  =========================================================

``rotation.heading_isolation = "on"`` commands the inner axis relative to the navigation
frame (:class:`HeadingIsolated`, :mod:`~insdesign.models.rotation.isolation`): the table takes
out the vehicle's yaw.

Every law also gives :meth:`RotationLaw.breakpoints` (the instants in one period where
the angle's derivatives jump, used by :func:`insdesign.analyses.modulation.analyze` for exact
piecewise quadrature), :meth:`RotationLaw.swing` (min/max angle per axis) and
:meth:`RotationLaw.omega_bs_s` (the turntable rate resolved in the sensor block).

The registry
------------
:data:`LAWS` maps each design name to its class; each class declares its design keys
and its ``from_design`` (see :mod:`insdesign.models.rotation.base`). :func:`law_from_design`
builds a design's law, and the design schema, the ``rotation.law`` choices and the
optimiser's families derive from the registry: a law's ``variants`` (:class:`Variant`:
a family's name, the design keys it tunes, its axes) are the families of
:mod:`insdesign.optimization`, :meth:`RotationLaw.variant` says which one a design's law
is, ``untuned`` why a law has none. To add a law, write one class and decorate it with
:func:`register_law`.

Modules
-------
``geometry``  ``C_bs``, the angle Jacobian and the table rate;
``base``      :class:`RotationLaw` and the registry;
``from_design``  :func:`law_from_design`, :func:`isolate_heading`;
``continuous``, ``reversing``, ``sinusoidal``, ``indexing``, ``tabulated``  the laws;
``isolation``  heading isolation of any law that drives the inner axis.
The piecewise laws are evaluated by compiled kernels (:mod:`insdesign.kernels.rotation`),
one implementation per law.
"""

from insdesign.design.law_keys import DEFAULT_LAW, Variant
from insdesign.design.schemes import SCHEME_SOURCES, SCHEME_TIMINGS, SCHEMES
from insdesign.models.rotation.base import (
                                            LAWS,
                                            RotationLaw,
                                            design_fields,
                                            optimizable_laws,
                                            register_law,
)

# the laws, registered in this order (the order of the rotation.law choices)
from insdesign.models.rotation.continuous import Continuous, NoRotation
from insdesign.models.rotation.from_design import (
                                            MIN_SAMPLES,
                                            MIN_STEPS,
                                            check_resolution,
                                            isolate_heading,
                                            law_from_design,
)
from insdesign.models.rotation.geometry import C_bs_from_angles, angle_jacobian_s, table_rate_s
from insdesign.models.rotation.indexing import Indexing, scheme_axes, scheme_law, scheme_positions
from insdesign.models.rotation.isolation import HeadingHistory, HeadingIsolated
from insdesign.models.rotation.reversing import LaggedReversing, Reversing, TrapezoidalReversing
from insdesign.models.rotation.sinusoidal import Sinusoidal
from insdesign.models.rotation.tabulated import Tabulated

__all__ = ["C_bs_from_angles", "angle_jacobian_s", "table_rate_s", "RotationLaw",
           "LAWS", "DEFAULT_LAW", "register_law", "design_fields", "optimizable_laws",
           "law_from_design", "NoRotation", "Continuous", "Reversing", "LaggedReversing",
           "TrapezoidalReversing", "Sinusoidal", "Indexing", "Tabulated", "SCHEMES",
           "scheme_positions", "scheme_axes", "SCHEME_SOURCES", "SCHEME_TIMINGS", "scheme_law",
           "isolate_heading", "check_resolution", "MIN_STEPS", "MIN_SAMPLES",
           "HeadingHistory", "HeadingIsolated", "Variant"]

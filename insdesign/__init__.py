"""insdesign: design toolbox for rotation-modulated strapdown INS.

Conventions (stated once, used in every name)
---------------------------------------------
Frames
{frames}
Vectors and matrices
    A vector ``v`` resolved in frame ``a`` is ``v_a``. A direction-cosine matrix that
    projects from frame ``b`` to frame ``a`` is ``C_ab`` (``v_a = C_ab @ v_b``). An
    angular rate of frame ``b`` relative to frame ``a``, resolved in ``c``, is
    ``omega_ab_c``. ``R_x, R_y, R_z`` (:func:`insdesign.core.frames.rot`) are the DCMs
    ``C_ab`` of a frame ``b`` turned from ``a`` by a right-handed angle about the axis.
    The paper's matrices are: ``A = C_ns`` (block to navigation), ``B = C_ne`` (Earth to
    navigation), ``C = C_sb`` (body to block, from the angle sensor) and ``D = C_nb``,
    so eq. (3) reads ``C_nb = C_ns @ C_sb``.
Quaternions
    Rodrigues-Hamilton parameters, **scalar first** ``[q0, q1, q2, q3]``, Hamilton
    product, and ``q_ab`` is the unit quaternion of ``C_ab``
    (``v_a = q_ab * v_b * conj(q_ab)``).
Attitude
    Heading ``psi`` is clockwise from true north, pitch ``theta`` nose-up positive,
    roll ``gamma`` right-wing-down positive, and
    ``C_nb = R_z(-psi) @ R_x(theta) @ R_y(gamma)``.
Units
    SI inside the package (m, s, rad, kg, N*m). Quantities a person types are strings
    with units ("0.01 deg/h"), parsed by :mod:`insdesign.core.units`.

The paper's equation numbers (1)-(13) refer to the founding article on forced
rotation of the sensor block of an aircraft SINS (a Russian-language journal article; see
the README for what is known of it).

The top-level API (:mod:`insdesign.api`)
-----------------------------------------
``load_design(path=None, overrides=())``
    A validated design (SI inside); None gives the built-in default, the paper's case.
``simulate(design)``
    The nonlinear SINS simulation (1)-(4) of the mission with the rotating block.
``covariance(design)``
    The covariance analysis (8) of the linear error model.
``budget(design)``
    The error budget: each error source's and sensor axis' share of that covariance.
``monte_carlo(design, runs=None)``
    The nonlinear SINS over independent seeded draws: percentiles with their confidence.
``optimize(design, family=None)``
    The optimum rotation law of the design's family (or another) within the turntable's
    limits.
``report(design, path=None)``
    The PDF design-review report and its JSON.

Each takes a :class:`~insdesign.design.Design`, a design-file path or None, and
``overrides`` as ``--set`` takes them; each result has ``.to_pandas()``,
``.export(path)`` and ``.plot()``.
"""

import importlib

from insdesign.core.conventions import frames_rst as _frames_rst

__doc__ = __doc__.replace("{frames}", _frames_rst())

from insdesign._version import __version__
from insdesign.core.errors import (
    DesignError,
    InfeasibleDesignError,
    InfeasibleLawWarning,
    InsDesignError,
    UnitError,
)

#: The top-level API, in the order of the docs (functions of :mod:`insdesign.api`).
_API = ("load_design", "simulate", "covariance", "budget", "monte_carlo", "optimize",
        "report")

__all__ = ["__version__", "InsDesignError", "DesignError", "UnitError",
           "InfeasibleDesignError", "InfeasibleLawWarning", *_API]


def __getattr__(name: str):
    """The top-level API, imported when first used (PEP 562): ``import insdesign`` stays
    fast."""
    if name in _API:
        return getattr(importlib.import_module(f"{__name__}.api"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_API))

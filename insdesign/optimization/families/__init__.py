"""The law families the optimiser searches, each on its own terms.

A family is a variant of a law of the registry (:data:`insdesign.models.rotation.LAWS`,
whose classes declare their variants; :mod:`insdesign.optimization.registry` says which
module holds each law's families). It maps its decision variables ``x`` (SI) to a law of
that class, to the peaks that the turntable limits bound as closed forms that CasADi can
differentiate, and gives its search box, its coarse scan and its dense grid
(:class:`~insdesign.optimization.families.base.Family`). A family with a discrete choice
(the indexing scheme) is one family per option.

=========================  ============================================  ===============
family                     variables                                     axes
=========================  ============================================  ===============
``sinusoidal``             amplitude ``phi_m``, period ``T`` (12)        ``rotation.axis``
``sinusoidal-dual``        amplitude, period, outer_amplitude,           z and x
                           outer_period
``continuous``             rate ``v`` (needs slip rings)                 ``rotation.axis``
``trapezoidal-reversing``  rate ``v``, accel_fraction ``r``, sweep ``S``  ``rotation.axis``
``indexing``               rotate_time, dwell; the scheme among the       z
                           single-axis built-ins (2-, 4-, 8-position)
``indexing-dual``          rotate_time, dwell; the scheme among the       z and x
                           dual-axis built-ins (8-position-dual,
                           16-position)
=========================  ============================================  ===============

Modules: :mod:`~insdesign.optimization.families.base` (:class:`Family`, the torque with
the vehicle's terms and heading isolation), :mod:`~insdesign.optimization.families.
sinusoidal`, :mod:`~insdesign.optimization.families.reversing` (continuous and
trapezoidal-reversing), :mod:`~insdesign.optimization.families.indexing`.
"""

from __future__ import annotations

from insdesign.analyses.modulation import J0_ZERO  # the paper's amplitude, eq. (13); re-exported
from insdesign.core.errors import AnalysisUnavailableError
from insdesign.models.rotation import LAWS
from insdesign.models.rotation.isolation import HeadingHistory
from insdesign.models.turntable import Turntable, VehicleMotion
from insdesign.optimization.families.base import Family
from insdesign.optimization.registry import FAMILIES, FREEFORM, family_class, family_name

__all__ = ["J0_ZERO", "FAMILIES", "Family", "family_options", "make_family",
           "design_family"]


def family_options(name: str) -> tuple:
    """The discrete options of a family (its indexing schemes), or ``(None,)``.

    Parameters
    ----------
    name : str
        A family of :data:`FAMILIES`, an alias (``"reversing"``) or ``"freeform"``.

    Returns
    -------
    tuple
        The option names (e.g. ``("2-position", "4-position", "8-position")``), or
        ``(None,)`` for a family without options.

    Raises
    ------
    DesignError
        For an unknown family (key ``--family``).
    """
    name = family_name(name)
    return (None,) if name == FREEFORM else family_class(name).options()


def make_family(name: str, design, tt: Turntable, motion: VehicleMotion | None = None,
                bounds: dict | None = None, heading: HeadingHistory | None = None,
                option: str | None = None, step: float | None = None) -> Family:
    """The :class:`Family` of ``name`` (one of :data:`FAMILIES`; ``"reversing"`` is
    accepted for ``"trapezoidal-reversing"``), for one of its options, on an objective
    of time step ``step`` (default ``analysis.covariance_step``).

    Parameters
    ----------
    name : str
        The family (one of :data:`FAMILIES`, or an alias).
    design : insdesign.design.Design
        The design whose mission and ``rotation.axis`` the family's box and axes follow.
    tt : Turntable
        The turntable whose inertia, friction and cable range enter the peaks and box.
    motion : VehicleMotion, optional
        The vehicle's manoeuvres, whose torques enter the torque constraint (None: a
        still vehicle).
    bounds : dict, optional
        Variable -> (lo, hi) [SI], or a scalar to fix it (e.g. ``{"period": 60.0}``).
    heading : HeadingHistory, optional
        The vehicle's heading, for the heading-isolated family (None: not isolated).
    option : str, optional
        The family's discrete option (an indexing scheme, :func:`family_options`).
    step : float, optional
        The objective's time step [s]; turns and ramps last at least 8 of them.

    Returns
    -------
    Family

    Raises
    ------
    DesignError
        For an unknown family (key ``--family``) or unknown bounded variables.
    """
    return family_class(name)(design, tt, motion, bounds, heading, option, step)


def design_family(design) -> tuple[str, str | None]:
    """The family of a design's own law and its option (the scheme), for ``insdesign
    optimize`` without ``--family``: the law's variant
    (:meth:`~insdesign.models.rotation.RotationLaw.variant`).

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose ``[rotation]`` law is read.

    Returns
    -------
    tuple of (str, str or None)
        The family name (one of :data:`FAMILIES`) and its option (the indexing scheme,
        else None).

    Raises
    ------
    AnalysisUnavailableError
        For a law no family optimises (``none``, the ideal and lagged reversing laws, a
        tabulated law, an indexing table given row by row), naming it, why
        (:attr:`~insdesign.models.rotation.RotationLaw.untuned`) and the families.
    """
    law = design.rotation.law
    cls = LAWS.get(law)
    found = cls.variant(design) if cls is not None else None
    if found is not None and found[0] in FAMILIES:
        return found
    why = cls.untuned if cls is not None else "it has no family"
    raise AnalysisUnavailableError(
        f"the design's rotation law {law!r} is not optimised ({why}); choose a family "
        f"with --family NAME (one of {', '.join(FAMILIES)}) or --family all")

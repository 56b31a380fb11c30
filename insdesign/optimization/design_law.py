"""The design's own law in the optimiser's terms: the turntable's axes it implies and its
parameters as a family's decision variables (:mod:`insdesign.optimization.problem`
makes it a candidate of every solve and reports it beside the optimum)."""

from __future__ import annotations

import numpy as np

from insdesign.core.errors import AnalysisUnavailableError, DesignError
from insdesign.models.rotation import scheme_axes


def table_axes(design) -> int:
    """How many axes the design's turntable has: ``turntable.axes``, or, unset, those
    the design's own law turns (a dual-axis law implies 2)."""
    n = getattr(design.turntable, "axes", None)
    if n is not None:
        return int(n)
    from insdesign.models.rotation.base import LAWS
    r = design.rotation
    if r.law == "sinusoidal":
        return 2 if (r.outer_amplitude or 0.0) > 0 else 1
    if r.law == "indexing" and not r.positions:
        return len(scheme_axes(r.scheme))
    try:
        law = LAWS[r.law].from_design(design)
    except (KeyError, DesignError):
        return 1
    return 2 if "x" in law.axes else 1


def design_x(family, design) -> np.ndarray | None:
    """The design's own law as decision variables of ``family`` (SI), or None when the
    design's law is not a law of this family and option (or leaves one of the keys the
    family tunes unset)."""
    from insdesign.optimization.families import design_family
    try:
        name, option = design_family(design)
    except AnalysisUnavailableError:
        return None
    if name != family.name or (option or None) != (family.option or None) \
            or family.isolated != (getattr(design.rotation, "heading_isolation", "off")
                                   == "on"):
        return None
    values = {k: getattr(design.rotation, k) for k in family.variant.keys}
    if any(v is None for v in values.values()):
        return None
    return family.x_of_keys(values)

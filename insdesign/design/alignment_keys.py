"""The design keys of the ``[alignment]`` section, and their checks that need no model.

:data:`ALIGNMENT_FIELDS` is the schema of the section (the alignment itself is
:mod:`insdesign.analyses.alignment`): the mode (a stationary gyrocompass, perfect, or given
sigmas), the gyrocompass' length and what the block does during it, the zero-velocity
noise and the priors, and the given sigmas.
"""

from __future__ import annotations

import math

from insdesign.core.errors import DesignError
from insdesign.design.schema import NONNEGATIVE, POSITIVE, Field, quantity

__all__ = ["ALIGNMENT_FIELDS", "MODES", "ROTATIONS", "check_design", "resolve_auto"]

_DEG = math.pi / 180.0

#: Alignment modes (``alignment.mode``).
MODES = ("gyrocompass", "perfect", "given")

#: What the block does during a gyrocompass (``alignment.rotation``).
ROTATIONS = ("auto", "law", "none")

#: The design keys of the ``[alignment]`` section: dotted key -> field.
ALIGNMENT_FIELDS: dict[str, Field] = {
    "alignment.mode": Field("choice", default="gyrocompass", choices=MODES,
                            doc="initial alignment: a stationary gyrocompass, perfect, or "
                                "given sigmas"),
    "alignment.duration": quantity("min", "10 min", **POSITIVE, hi=24 * 3600.0,
                                   doc="length of the stationary gyrocompass"),
    "alignment.rotation": Field("choice", default="auto", choices=ROTATIONS,
                                doc="'law': the block turns by the design's rotation law "
                                    "during the gyrocompass; 'none': it is held; 'auto': "
                                    "'law' when the law turns, 'none' when it does not"),
    "alignment.velocity_noise": quantity("m/s", "0.01 m/s", **POSITIVE, hi=10.0,
                                         doc="1-sigma noise of each zero-velocity "
                                             "measurement (one per covariance step)"),
    "alignment.prior_tilt": quantity("deg", "1 deg", **POSITIVE, hi=10 * _DEG,
                                     doc="tilt sigma at the start of the gyrocompass"),
    "alignment.prior_heading": quantity("deg", "5 deg", **POSITIVE, hi=30 * _DEG,
                                        doc="heading sigma at the start of the gyrocompass"),
    "alignment.tilt": quantity("arcmin", **NONNEGATIVE, hi=10 * _DEG,
                               doc="given: tilt sigma about each level axis"),
    "alignment.heading": quantity("arcmin", **NONNEGATIVE, hi=30 * _DEG,
                                  doc="given: heading sigma"),
    "alignment.velocity": quantity("m/s", "0 m/s", **NONNEGATIVE, hi=100.0,
                                   doc="given: velocity sigma per axis"),
    "alignment.position": quantity("m", "0 m", **NONNEGATIVE, hi=1e5,
                                   doc="position sigma per axis at the start (given; the "
                                       "surveyed point of a gyrocompass)"),
}


def check_design(design) -> None:
    """Checks of the ``[alignment]`` keys that involve more than one key."""
    a = design.alignment
    if a.mode == "given":
        for k in ("tilt", "heading"):
            if getattr(a, k) is None:
                unit = ALIGNMENT_FIELDS[f"alignment.{k}"].unit
                raise DesignError(f"alignment.mode = \"given\" needs alignment.{k} (a "
                                  f"1-sigma angle in {unit!r}, e.g. \"1 {unit}\")",
                                  f"alignment.{k}")


def resolve_auto(values: dict) -> bool:
    """Resolve ``alignment.rotation = "auto"`` in a design's SI values (in place), so that
    the normalised design (``insdesign check``, the JSON's ``design``) shows what the
    alignment does: ``"law"`` when ``rotation.law`` turns the block, ``"none"`` when it is
    ``"none"``. Returns True when it resolved an ``"auto"`` (the key then counts as not
    set, so that a design derived with another law resolves again)."""
    if values.get("alignment.rotation", "auto") != "auto":
        return False
    values["alignment.rotation"] = "none" if values.get("rotation.law") == "none" \
        else "law"
    return True

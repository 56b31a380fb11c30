"""The checks of a design that need its models: the rotation law built from its
parameters, its swing on the turntable's cable, and the turntable's axes.

The design layer (:func:`insdesign.design.load_design`) checks every key and the checks of
several keys that need no model; :func:`check_design` is the next step, which
:func:`insdesign.load_design` (:mod:`insdesign.api`) and the command line run on every
design they load.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from insdesign.core.errors import DesignError
from insdesign.models.rotation import LAWS, law_from_design

if TYPE_CHECKING:  # pragma: no cover
    from insdesign.design import Design

__all__ = ["check_design"]


def check_design(design: "Design", law_swing: bool = True) -> None:
    """Check that the design's rotation law can be built and turned by its turntable.

    Parameters
    ----------
    design : Design
        A design read by :func:`insdesign.design.load_design`.
    law_swing : bool
        Check the swing of the design's law against ``turntable.angle_range`` (default).
        ``insdesign optimize`` checks with False: searching for a law that fits is its
        job, so a design whose current law does not fit its cable is not refused.

    Raises
    ------
    DesignError
        Naming the key: a law parameter out of its range, a swing beyond the cable, or an
        outer-axis law on a one-axis turntable.
    """
    if law_swing or design.rotation.law not in LAWS:
        rot = law_from_design(design)
    else:
        rot = LAWS[design.rotation.law].from_design(design)
    n = design.turntable.axes
    if n is not None and "x" in rot.axes and n < 2:
        raise DesignError(f"the {design.rotation.law} law turns the outer (x) axis, and "
                          f"turntable.axes = {n} has only the inner one; set "
                          f"turntable.axes = 2 or a single-axis law", "turntable.axes")

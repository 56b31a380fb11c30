"""The one table of the optimiser's law families: name -> where its class lives.

:data:`REGISTRY` maps each family name to ``(module, class)`` in
:mod:`insdesign.optimization`; :func:`make_family` imports the class on first use, so
this table (and :data:`FAMILIES`, the ``--family`` choices) costs no CasADi import. A new
family is a subclass of :class:`insdesign.optimization.families.Family` (its variables,
box, law, closed-form peaks, grids) and one line here, e.g. ``"freeform":
("freeform", "FreeformFamily")``; :data:`FAMILY_AXES` says how many turntable axes it
needs when that is not the design's ``rotation.axis`` alone.
"""

from __future__ import annotations

import importlib

from insdesign.core.errors import DesignError

#: Family name -> (submodule of insdesign.optimization, class name), in the order of
#: the trade table.
REGISTRY: dict[str, tuple[str, str]] = {
    "sinusoidal": ("families", "SinusoidalFamily"),
    "sinusoidal-dual": ("families", "DualSinusoidalFamily"),
    "continuous": ("families", "ContinuousFamily"),
    "trapezoidal-reversing": ("families", "TrapezoidalFamily"),
    "indexing": ("families", "IndexingFamily"),
    "indexing-dual": ("families", "DualIndexingFamily"),
}
#: Families whose laws need a given number of turntable axes (others: one, on
#: ``rotation.axis``; two when that is the outer axis x).
FAMILY_AXES: dict[str, int] = {"sinusoidal-dual": 2, "indexing-dual": 2, "indexing": 1}
#: Accepted other names of families.
ALIASES = {"reversing": "trapezoidal-reversing"}
#: The free-form law (``--family freeform``): not a parametric family but its own NLP
#: (:func:`insdesign.optimization.freeform.freeform_optimum`), so not in :data:`FAMILIES`.
FREEFORM = "freeform"


def families() -> tuple[str, ...]:
    """The family names (:data:`REGISTRY`'s keys, in order)."""
    return tuple(REGISTRY)


#: The families the optimiser knows (``--family``), at import time.
FAMILIES = families()


def family_name(name: str) -> str:
    """The family of ``name`` (a key of :data:`REGISTRY`, or an alias), else
    DesignError naming ``--family``."""
    name = ALIASES.get(name, name)
    if name not in REGISTRY and name != FREEFORM:
        raise DesignError(f"unknown law family {name!r}; choose one of "
                          f"{', '.join(REGISTRY)}, {FREEFORM} (or 'all')", "--family")
    return name


def family_class(name: str):
    """The :class:`~insdesign.optimization.families.Family` subclass of ``name``."""
    name = family_name(name)
    if name == FREEFORM:
        from insdesign.core.errors import AnalysisUnavailableError
        raise AnalysisUnavailableError(
            "the free-form law is not a parametric family: it is solved by "
            "insdesign.optimization.freeform.freeform_optimum (insdesign optimize "
            "--family freeform)")
    module, cls = REGISTRY[name]
    return getattr(importlib.import_module(f".{module}", __package__), cls)


def family_axes(name: str, design) -> int:
    """How many turntable axes the laws of family ``name`` need on ``design``."""
    name = family_name(name)
    if name in FAMILY_AXES:
        return FAMILY_AXES[name]
    return 1 if design.rotation.axis == "z" else 2

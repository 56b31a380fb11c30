"""The optimiser's law families: the variants of the rotation laws, and where their
classes live.

A family is a variant of a law of the registry (:data:`insdesign.models.rotation.LAWS`):
each law class declares its :attr:`~insdesign.models.rotation.RotationLaw.variants` (the
built-in laws' in :data:`insdesign.design.law_keys.LAW_KEYS`, so that this table and
:data:`FAMILIES`, the ``--family`` choices, cost no numba or CasADi import). What this
module adds is the optimiser's own fact about each law it tunes: :data:`FAMILY_MODULES`,
the submodule of :mod:`insdesign.optimization.families` whose ``VARIANT_CLASSES`` hold the
:class:`~insdesign.optimization.families.base.Family` of each of the law's variants (its
box, closed-form peaks and grids). A new family is a law's variant (declared with the
law) and its class; a new law to tune is one line here (a registered law with variants
but no line is not tuned: "it has no family"). The table is keyed by the law registry's
names, and checked at import against it.
"""

from __future__ import annotations

import importlib

from insdesign.core.errors import AnalysisUnavailableError, ArgumentError, DesignError
from insdesign.design.law_keys import DEFAULT_LAW, LAW_KEYS, Variant

#: Law name (:data:`insdesign.models.rotation.LAWS`) -> the submodule of
#: :mod:`insdesign.optimization.families` whose ``VARIANT_CLASSES`` hold the families of
#: its variants.
FAMILY_MODULES: dict[str, str] = {
    "sinusoidal": "sinusoidal",
    "continuous": "reversing",
    "trapezoidal-reversing": "reversing",
    "indexing": "indexing",
}
#: Accepted other names of families: a law of the registry -> the family that stands for
#: it (the ideal reversing law's rate jumps; the trapezoidal one is tuned for it).
ALIASES = {"reversing": "trapezoidal-reversing"}
#: The free-form law (``--family freeform``): not a parametric family but its own NLP
#: (:func:`insdesign.optimization.freeform.freeform_optimum`), so not in :data:`FAMILIES`.
FREEFORM = "freeform"


def _check() -> None:
    """Every law of the tables is a law of the registry, and every law of
    :data:`FAMILY_MODULES` has variants; every alias names a family."""
    for table in (FAMILY_MODULES, ALIASES):
        for law in table:
            if law not in LAW_KEYS:
                raise ArgumentError(f"insdesign.optimization.registry names the law "
                                    f"{law!r}, which is not in the rotation law registry")
    for law in FAMILY_MODULES:
        if not LAW_KEYS[law].variants:
            raise ArgumentError(f"the {law} law has a family module but no variants "
                                f"(insdesign.design.law_keys.Variant)")
    names = {v.name for law in FAMILY_MODULES for v in LAW_KEYS[law].variants}
    for alias, name in ALIASES.items():
        if name not in names:
            raise ArgumentError(f"the alias {alias!r} names no family ({name!r})")


_check()


def _tuned_laws() -> list[str]:
    """The laws of :data:`FAMILY_MODULES`, the default law first, then in the registry's
    order (that of :func:`insdesign.models.rotation.optimizable_laws`, the ``rotation.law``
    choices)."""
    return sorted((n for n in LAW_KEYS if n in FAMILY_MODULES), key=lambda n: n != DEFAULT_LAW)


def families() -> tuple[str, ...]:
    """The family names: the variants of the laws of :data:`FAMILY_MODULES`, the default
    law's first, each law's in its order."""
    return tuple(v.name for law in _tuned_laws() for v in LAW_KEYS[law].variants)


#: The families the optimiser knows (``--family``), at import time.
FAMILIES = families()


def family_name(name: str) -> str:
    """The family of ``name`` (one of :data:`FAMILIES`, :data:`FREEFORM`, or an alias),
    else DesignError naming ``--family``.

    Parameters
    ----------
    name : str
        A family name, :data:`FREEFORM`, or an alias of :data:`ALIASES`
        (``"reversing"``).

    Returns
    -------
    str
        The family's own name (an alias resolved).

    Raises
    ------
    DesignError
        For an unknown name (key ``--family``).
    """
    name = ALIASES.get(name, name)
    if name not in FAMILIES and name != FREEFORM:
        raise DesignError(f"unknown law family {name!r}; choose one of "
                          f"{', '.join(FAMILIES)}, {FREEFORM} (or 'all')", "--family")
    return name


def family_variant(name: str) -> tuple[str, Variant]:
    """The law (its registry name) and the :class:`~insdesign.design.law_keys.Variant` of
    the family ``name``.

    Raises
    ------
    DesignError
        For an unknown family (key ``--family``).
    AnalysisUnavailableError
        For the free-form law, which is no law's variant.
    """
    name = family_name(name)
    for law in _tuned_laws():
        for v in LAW_KEYS[law].variants:
            if v.name == name:
                return law, v
    raise AnalysisUnavailableError(
        "the free-form law is not a parametric family: it is solved by "
        "insdesign.optimization.freeform.freeform_optimum (insdesign optimize "
        "--family freeform)")


def family_class(name: str):
    """The :class:`~insdesign.optimization.families.base.Family` subclass of ``name``."""
    law, v = family_variant(name)
    module = importlib.import_module(f"{__package__}.families.{FAMILY_MODULES[law]}")
    return module.VARIANT_CLASSES[v.name]


def family_axes(name: str, design) -> int:
    """How many turntable axes the laws of family ``name`` need on ``design``: its
    variant's axes, else one on ``rotation.axis`` (two when that is the outer axis x).

    Parameters
    ----------
    name : str
        A family name, :data:`FREEFORM`, or an alias.
    design : insdesign.design.Design
        The design whose ``rotation.axis`` places a single-axis family.

    Returns
    -------
    int
        1 or 2: the axes the turntable must have.

    Raises
    ------
    DesignError
        For an unknown family (key ``--family``).
    """
    name = family_name(name)
    axes = family_variant(name)[1].axes if name != FREEFORM else ()
    if axes:
        return len(axes)
    return 1 if design.rotation.axis == "z" else 2

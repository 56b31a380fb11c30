"""The optimiser's families are the variants of the rotation laws of the registry; its
own table (law name -> module) is keyed by the registry's names."""

import pytest

from insdesign.core.errors import ArgumentError
from insdesign.models.rotation import LAWS, optimizable_laws
from insdesign.optimization import registry
from insdesign.optimization.families.base import Family


def test_the_families_are_the_variants_of_the_registered_laws():
    assert set(registry.FAMILY_MODULES) == set(optimizable_laws()) <= set(LAWS)
    assert set(registry.ALIASES) <= set(LAWS)
    assert registry.FAMILIES == tuple(v.name for law in optimizable_laws()
                                      for v in LAWS[law].variants)
    for name in registry.FAMILIES:
        cls = registry.family_class(name)
        law, variant = registry.family_variant(name)
        assert cls.name == name and cls.law_class() is LAWS[law] and cls.variant is variant
    assert registry.family_class("reversing") is registry.family_class(
        "trapezoidal-reversing")


def test_a_family_must_be_a_variant_of_a_registered_law():
    with pytest.raises(ArgumentError, match="not a variant of a registered law"):
        class Wobbly(Family):
            name = "wobbly"
            law_name = "sinusoidal"
    with pytest.raises(ArgumentError, match="not a variant of a registered law"):
        class Unknown(Family):
            name = "unknown"
            law_name = "no-such-law"

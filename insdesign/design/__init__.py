"""The design: the ground floor of insdesign.

A design file (TOML) is read, checked key by key against its schema and normalised to SI
here, with no physical model imported: :mod:`.schema` (the field machinery),
:mod:`.document` (:class:`Design`, :func:`load_design`), :mod:`.scope` (which keys the
chosen law, alignment mode and profile read) and :mod:`.plausibility` (sensor and turntable
values against their grade's band). The checks that need a model (the law built from its
parameters, its swing on the cable) are :func:`insdesign.models.check.check_design`, which
:func:`insdesign.load_design` and the command line run after this layer's.
"""

from insdesign.design.document import (
                                       EXECUTION_KEYS,
                                       MAX_DURATION,
                                       SCHEMA,
                                       SECTIONS,
                                       Design,
                                       apply_overrides,
                                       builtin_designs,
                                       default_design,
                                       load_design,
                                       override_key,
                                       override_list,
                                       toml_value,
)
from insdesign.design.law_keys import LAW_KEYS

__all__ = ["Design", "load_design", "default_design", "builtin_designs", "SCHEMA",
           "SECTIONS", "LAW_KEYS", "MAX_DURATION", "EXECUTION_KEYS", "apply_overrides",
           "override_key", "override_list", "toml_value"]

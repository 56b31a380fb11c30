"""The design: the ground floor of insdesign.

A design file (TOML) is read, checked key by key against its schema and normalised to SI
here, with no physical model imported:

- :mod:`.schema`: the field machinery (a key's type, unit, bounds; parsing one value);
- :mod:`.fields`: the schema itself, every key of a design file, assembled from the key
  tables :mod:`.imu_keys` (sensors), :mod:`.law_keys` (each rotation law's keys),
  :mod:`.alignment_keys` (alignment modes) and :mod:`.schemes` (indexing schemes, as
  data);
- :mod:`.overrides`: ``--set KEY=VALUE`` and values written back as TOML;
- :mod:`.document`: :class:`Design` and :func:`load_design`;
- :mod:`.scope`: which keys the chosen law, alignment mode and profile read;
- :mod:`.plausibility`: sensor and turntable values against their grade's band.

The checks that need a model (the law built from its parameters, its swing on the cable)
are :func:`insdesign.models.check.check_design`, which :func:`insdesign.load_design` and
the command line run after this layer's. A new rotation law's design keys go in
:mod:`.law_keys` (:func:`~insdesign.design.law_keys.register_keys`); the law itself is a
model, in :mod:`insdesign.models.rotation`.
"""

from insdesign.design.document import Design, builtin_designs, default_design, load_design
from insdesign.design.fields import EXECUTION_KEYS, MAX_DURATION, SCHEMA, SECTIONS
from insdesign.design.law_keys import LAW_KEYS
from insdesign.design.overrides import apply_overrides, override_key, override_list, toml_value

__all__ = ["Design", "load_design", "default_design", "builtin_designs", "SCHEMA",
           "SECTIONS", "LAW_KEYS", "MAX_DURATION", "EXECUTION_KEYS", "apply_overrides",
           "override_key", "override_list", "toml_value"]

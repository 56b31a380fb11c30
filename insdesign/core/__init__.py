"""The core: what every layer of insdesign stands on, with no physics of its own but the
Earth's.

Units and quantities (:mod:`.units`), the frames and rotations (:mod:`.conventions`,
:mod:`.frames`), the WGS-84 Earth (:mod:`.earth`), the typed exceptions
(:mod:`.errors`), how a number is written and in which unit a person reads it
(:mod:`.format`, :mod:`.display`), the figures' axes (:mod:`.figures`), result tables
(:mod:`.tables`, :mod:`.html`), atomic files and progress (:mod:`.files`), the signal
policy (:mod:`.interrupt`) and the optional dependencies (:mod:`.optional`). It imports no
other layer.
"""

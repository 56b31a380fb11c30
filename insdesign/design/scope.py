"""Which design keys the chosen rotation law, alignment mode and mission profile read.

A key belongs to a *selector*: the ``rotation`` keys of a law to ``rotation.law`` (each
law of :data:`insdesign.design.law_keys.LAW_KEYS` declares the keys it reads),
the ``alignment`` keys to ``alignment.mode`` (:data:`ALIGNMENT_MODE_KEYS`), the flight
keys (``mission.speed``, ``mission.segments``) and the sea state (``mission.sea.*``) to
``mission.profile``. A key that the selected law, mode or profile does not read would be
ignored; design validation (:mod:`insdesign.design`) refuses it instead, and the
normalised design (``insdesign check``) leaves such keys out.

One exception keeps an override useful: a ``--set`` that changes the selector itself
(``--set alignment.mode=perfect`` on a file with ``alignment.duration``) replaces the
file's law, mode or profile, and the file's keys that the new one does not read are
dropped (``insdesign check`` shows what is left). The sea state is the exception to the
exception: a ship's ``mission.sea`` keys under another profile are always an error (the
sea state would be lost without a word).
"""

from __future__ import annotations

from typing import Any, Mapping

from insdesign.design.law_keys import LAW_KEYS

__all__ = ["ALIGNMENT_MODE_KEYS", "PROFILE_KEYS", "selector_of", "reads", "readers"]

#: Alignment mode -> the ``alignment`` keys it reads (besides ``alignment.mode``).
ALIGNMENT_MODE_KEYS: dict[str, tuple[str, ...]] = {
    "gyrocompass": ("duration", "rotation", "velocity_noise", "prior_tilt", "prior_heading",
                    "position"),
    "given": ("tilt", "heading", "velocity", "position"),
    "perfect": (),
}

#: Mission profile -> the profile-specific ``mission`` keys it reads (``mission.sea`` is
#: the prefix of every sea-state key).
PROFILE_KEYS: dict[str, tuple[str, ...]] = {
    "flight": ("speed", "segments"),
    "ship": ("speed", "segments", "sea"),
    "stationary": (),
}
_PROFILE_SPECIFIC = ("speed", "segments", "sea")

#: Keys of ``[rotation]`` that every law reads.
_EVERY_LAW = ("law", "heading_isolation")


def selector_of(key: str) -> str | None:
    """The key that decides whether ``key`` is read (``"rotation.law"``,
    ``"alignment.mode"`` or ``"mission.profile"``), or None for a key always read."""
    section, _, rest = key.partition(".")
    if section == "rotation" and rest not in _EVERY_LAW:
        return "rotation.law"
    if section == "alignment" and rest != "mode":
        return "alignment.mode"
    if section == "mission" and rest.split(".")[0] in _PROFILE_SPECIFIC:
        return "mission.profile"
    return None


def reads(key: str, selected: Mapping[str, Any]) -> bool:
    """Whether the law, mode and profile in ``selected`` (dotted selector key -> value)
    read ``key``."""
    sel = selector_of(key)
    if sel is None:
        return True
    choice = selected[sel]
    rest = key.partition(".")[2]
    if sel == "rotation.law":
        return choice in LAW_KEYS and rest in LAW_KEYS[choice].fields
    if sel == "alignment.mode":
        return rest in ALIGNMENT_MODE_KEYS.get(choice, ())
    return rest.split(".")[0] in PROFILE_KEYS.get(choice, ())


def readers(key: str) -> list[str]:
    """The laws, modes or profiles that read ``key`` (for an error message)."""
    sel = selector_of(key)
    rest = key.partition(".")[2]
    if sel == "rotation.law":
        return [n for n, c in LAW_KEYS.items() if rest in c.fields]
    if sel == "alignment.mode":
        return [m for m, ks in ALIGNMENT_MODE_KEYS.items() if rest in ks]
    if sel == "mission.profile":
        return [p for p, ks in PROFILE_KEYS.items() if rest.split(".")[0] in ks]
    return []


def what_it_reads(sel: str, choice: str) -> list[str]:
    """The dotted keys that the selected ``choice`` of selector ``sel`` reads."""
    if sel == "rotation.law":
        return [f"rotation.{k}" for k in LAW_KEYS[choice].fields]
    if sel == "alignment.mode":
        return [f"alignment.{k}" for k in ALIGNMENT_MODE_KEYS[choice]]
    return [f"mission.{k}" for k in PROFILE_KEYS[choice]]

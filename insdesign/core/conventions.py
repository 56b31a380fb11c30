"""The frames of insdesign, as data: the one statement of them.

The package docstring (:mod:`insdesign`) renders :data:`FRAMES` in reStructuredText, and
the report's assumptions render it as plain text; neither parses the other. Nothing is
imported here, so ``import insdesign`` stays fast.
"""

from __future__ import annotations

#: ``(symbol, definition)`` of every frame, in plain text.
FRAMES: tuple[tuple[str, str], ...] = (
    ("i", "inertial"),
    ("e", "Earth-centred Earth-fixed (WGS-84, z along the spin axis)"),
    ("n", "navigation frame, local level East-North-Up (x east, y north, z up)"),
    ("b", "aircraft body, Right-Forward-Up (x right wing, y nose, z up through the roof)"),
    ("s", "sensor block (three gyros, three accelerometers), equal to b when all turntable "
          "angles are zero"),
    ("t", "the turntable: its inner axis is the sensor-block z axis (vertical when the "
          "aircraft is level), its outer axis (dual-axis tables) is the body x axis, so "
          "that C_bs = R_x(outer) @ R_z(inner)"),
)


def frames_text() -> str:
    """:data:`FRAMES` as one plain-text sentence list (for the report)."""
    return "; ".join(f"{sym} {text}" for sym, text in FRAMES) + "."


def frames_rst(indent: str = "    ") -> str:
    """:data:`FRAMES` as the indented reStructuredText of the package docstring."""
    lines = []
    for sym, text in FRAMES:
        text = text.replace("C_bs = R_x(outer) @ R_z(inner)",
                            "``C_bs = R_x(outer) @ R_z(inner)``")
        lines.append(f"{indent}``{sym}``  {text};")
    lines[-1] = lines[-1][:-1] + "."
    return "\n".join(lines)

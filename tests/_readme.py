"""The README's figures, for the tests that check each against the product's output.

A README figure is found by a phrase around it (a regular expression with one capture
group for the number), so that a test fails both when the product's output moves and
when the README's sentence is rewritten without its figure.
"""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def readme_text() -> str:
    """The README with its white space collapsed (figures may sit across line ends)."""
    return " ".join(README.read_text(encoding="utf-8").split())


def readme_figure(pattern: str, text: str | None = None) -> tuple[float, int]:
    """The number the README states in ``pattern`` (its one capture group) and the number
    of decimals it is printed with."""
    m = re.search(pattern, readme_text() if text is None else text)
    assert m is not None, f"README no longer says {pattern!r}"
    s = m.group(1)
    return float(s), len(s.partition(".")[2])


def assert_readme_says(pattern: str, value: float, text: str | None = None) -> None:
    """The README's figure in ``pattern`` is ``value`` rounded to the decimals printed."""
    said, decimals = readme_figure(pattern, text)
    assert said == round(value, decimals), (pattern, said, value)

"""Every location the studies write to, in one place.

Studies write their figures and tables under ``reports/studies/``, a git-ignored folder
at the root of the checkout. Set ``INSDESIGN_REPORTS`` to write elsewhere.
"""

from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REPORTS = Path(os.environ.get("INSDESIGN_REPORTS", ROOT / "reports"))
STUDIES = REPORTS / "studies"


def output(name: str) -> Path:
    """Path of a study artefact ``name`` (e.g. ``"paper_numbers.json"``), folder created."""
    STUDIES.mkdir(parents=True, exist_ok=True)
    return STUDIES / name


def save_figure(fig, name: str, **savefig_kw) -> Path:
    """Save a matplotlib figure as study artefact ``name``, atomically, and close it.

    The format follows the suffix (``.pdf`` vector, ``.png`` at 120 dpi by default).
    """
    import matplotlib.pyplot as plt

    from insdesign.core.files import atomic_path

    path = output(name)
    savefig_kw.setdefault("dpi", 120)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=path.suffix.lstrip("."), **savefig_kw)
    plt.close(fig)
    return path

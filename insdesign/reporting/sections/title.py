"""The title page's numbers (the page itself is drawn by :mod:`insdesign.reporting.writer`)."""

from __future__ import annotations

from insdesign.reporting.sections.common import Section


def title_page(design, ctx, prov: dict) -> Section:
    """Title page: design name, version, commit, date, digest (drawn by the writer).

    Parameters
    ----------
    design : insdesign.design.Design
        Not read (the numbers come from ``prov``): the sections' common signature.
    ctx : ReportContext
        Not read; the sections' common signature.
    prov : dict
        The report's provenance (:func:`insdesign.reporting.provenance.provenance`):
        ``digest``, ``design_name``, ``insdesign_version``, ``git_commit``,
        ``git_commit_source`` and ``date`` are recorded.

    Returns
    -------
    Section
        Key ``"title"``, with no blocks (the writer draws the page) and those numbers.
    """
    s = Section("title", "Design review report")
    s.put("digest", prov["digest"], "")
    s.numbers.update({k: prov.get(k) for k in ("design_name", "insdesign_version",
                                               "git_commit", "git_commit_source", "date")})
    return s

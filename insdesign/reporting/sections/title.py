"""The title page's numbers (the page itself is drawn by :mod:`insdesign.reporting.writer`)."""

from __future__ import annotations

from insdesign.reporting.sections.common import Section


def title_page(design, ctx, prov: dict) -> Section:
    """Title page: design name, version, commit, date, digest (drawn by the writer)."""
    s = Section("title", "Design review report")
    s.put("digest", prov["digest"], "")
    s.numbers.update({k: prov.get(k) for k in ("design_name", "insdesign_version",
                                               "git_commit", "git_commit_source", "date")})
    return s

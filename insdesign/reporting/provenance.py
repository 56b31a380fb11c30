"""Provenance of a report: version, git commit, date, design digest, command, packages."""

from __future__ import annotations

import datetime as _dt
import importlib.metadata as _md
import json
import platform
import shlex
import subprocess
import sys
from pathlib import Path

from insdesign._version import __version__

#: packages whose versions the reproducibility page lists
PACKAGES = ("numpy", "scipy", "control", "slycot", "casadi", "numba", "matplotlib")


#: how the report says where the commit comes from
FROM_PACKAGE = "of the checkout insdesign was imported from"
FROM_INSTALL = "recorded by pip when insdesign was installed from git"
#: what the report says when the package's own commit is not known
UNKNOWN = "unknown (insdesign was not imported from a git checkout)"


def _package_root() -> Path:
    """The folder that holds the imported ``insdesign`` package."""
    return Path(__file__).resolve().parents[2]


def _git(root: Path, *args: str) -> str | None:
    try:
        p = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                           timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return p.stdout.strip() if p.returncode == 0 else None


def _commit_of(root: Path) -> str | None:
    rev = _git(root, "rev-parse", "HEAD")
    if not rev:
        return None
    dirty = _git(root, "status", "--porcelain", "--untracked-files=no", "--", "insdesign")
    return rev + ("+dirty" if dirty else "")


def _installed_commit() -> str | None:
    """The commit pip recorded for an install from git (PEP 610 ``direct_url.json``:
    ``vcs_info.commit_id``), or None."""
    try:
        text = _md.distribution("insdesign").read_text("direct_url.json")
    except _md.PackageNotFoundError:
        return None
    try:
        info = json.loads(text or "{}").get("vcs_info") or {}
    except ValueError:
        return None
    commit = info.get("commit_id")
    return str(commit) if commit else None


def git_commit_and_source() -> tuple[str | None, str | None]:
    """The git commit of the imported insdesign package (``'+dirty'`` if it has changes),
    and where it comes from.

    The checkout that the imported package lives in (an editable install or a run from
    a clone: :data:`FROM_PACKAGE`); else the commit pip recorded when it installed
    insdesign from git (:data:`FROM_INSTALL`). Never the checkout of the working
    directory: that is another copy, perhaps at another commit, than the one running.

    Returns
    -------
    commit : str or None
        None when the package's own commit is not known (an install from a folder or a
        wheel; the report says :data:`UNKNOWN`), or git is missing.
    source : str or None
        :data:`FROM_PACKAGE` or :data:`FROM_INSTALL`.
    """
    root = _package_root()
    if (root / ".git").exists() and (root / "insdesign" / "__init__.py").is_file():
        commit = _commit_of(root)
        if commit:
            return commit, FROM_PACKAGE
    commit = _installed_commit()
    if commit:
        return commit, FROM_INSTALL
    return None, None


def git_commit() -> str | None:
    """The commit of the imported insdesign (see :func:`git_commit_and_source`), or None."""
    return git_commit_and_source()[0]


def commit_text(prov: dict) -> str:
    """The git commit as the report shows it, saying which checkout it is of."""
    commit = prov.get("git_commit")
    if not commit:
        return UNKNOWN
    src = prov.get("git_commit_source")
    return f"{commit} ({src})" if src else commit


def package_versions() -> dict[str, str]:
    """Installed versions of the numerical packages (``'not installed'`` if absent)."""
    out = {"python": platform.python_version(), "insdesign": __version__}
    for name in PACKAGES:
        try:
            out[name] = _md.version(name)
        except _md.PackageNotFoundError:
            out[name] = "not installed"
    return out


def command_line(command: str | None) -> str:
    """The exact command that made the report (``command`` if given, else ``sys.argv``)."""
    if command:
        return command
    argv = list(sys.argv)
    if argv and argv[0].endswith(("cli.py", "__main__.py", "insdesign")):
        argv[0] = "insdesign"
    return " ".join(shlex.quote(a) for a in argv)


def provenance(design, command: str | None = None) -> dict:
    """Everything needed to say where a report came from.

    Returns
    -------
    dict
        ``design_name``, ``design_source``, ``overrides``, ``digest`` (SHA-256 of the
        normalised design), ``insdesign_version``, ``git_commit``, ``git_commit_source``
        (which checkout the commit is of), ``date`` (UTC, ISO 8601), ``command``,
        ``packages``, ``platform``.
    """
    commit, source = git_commit_and_source()
    return {
        "design_name": design.name,
        "design_source": design.source,
        "overrides": list(design.overrides),
        "digest": design.digest(),
        "insdesign_version": __version__,
        "git_commit": commit,
        "git_commit_source": source,
        "date": _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat(),
        "command": command_line(command),
        "packages": package_versions(),
        "platform": f"{platform.system()} {platform.machine()}, "
                    f"Python {platform.python_version()}",
    }

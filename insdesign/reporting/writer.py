"""Assemble the report: run the sections, judge the requirements, lay out, write atomically."""

from __future__ import annotations

import contextlib
import errno
import os
import re
import signal
import threading
from dataclasses import dataclass, field
from pathlib import Path

from insdesign.core.errors import DesignError
from insdesign.core.files import Progress, atomic_path, check_writable, dumps
from insdesign.core.format import fmt
from insdesign.core.interrupt import check as check_interrupt
from insdesign.reporting import background, providers
from insdesign.reporting import sections as S
from insdesign.reporting.context import ReportContext, reason_phrase
from insdesign.reporting.document import (
    FAIL_COLOR,
    NOTE_COLOR,
    PAGE_H,
    PAGE_W,
    PASS_COLOR,
    Document,
    rc_context,
    wrap_text,
)
from insdesign.reporting.provenance import UNKNOWN, provenance
from insdesign.reporting.requirements import FAILED, NOT_EVALUATED, PASSED, Verdict, evaluate

#: metric name -> (section key it comes from, analysis that computes it)
_METRIC_SECTION = {"cep": ("mission", "covariance"),
                   "horizontal_sigma_growth": ("mission", "covariance"),
                   "max_cep95_high": ("monte_carlo", "nonlinear_montecarlo"),
                   "horizontal_residual_fraction": ("modulation", "modulation"),
                   "torque_margin": ("rotation_law", "turntable")}


@dataclass
class ReportResult:
    """What :func:`write_report` wrote.

    Attributes
    ----------
    pdf : Path
        The PDF.
    json : Path
        The JSON beside it, holding every number in the PDF (SI, with units).
    pages : int
        Number of pages.
    verdicts : list of Verdict
        One per requirement the design sets.
    failures : dict
        Analyses that failed unexpectedly (name -> message); empty on a clean run.
    data : dict
        The JSON content.
    """

    pdf: Path
    json: Path
    pages: int
    verdicts: list[Verdict]
    failures: dict[str, str]
    data: dict = field(repr=False, default_factory=dict)


def _why(exc: OSError) -> str:
    return exc.strerror or os.strerror(exc.errno) if exc.errno else str(exc)


def check_output(pdf_path: Path) -> list[Path]:
    """Check, before any analysis, that the report can be written at ``pdf_path``.

    The PDF and the JSON beside it must not be directories; the nearest existing
    folder on the way to them must be a folder (not a file) in which a file can be
    created (this is tried, and the trial file removed). Missing folders are created
    only when the report is written (and removed again if it cannot be); they are
    returned (:func:`insdesign.core.files.check_writable`).

    Raises
    ------
    DesignError
        With key ``--output``, naming the path, what is wrong and what would do.
    """
    hint = "give -o a PDF path in a folder you can write to"
    json_path = pdf_path.with_suffix(".json")
    if json_path.is_dir():
        raise DesignError(f"cannot write the report to {str(pdf_path)!r}: "
                          f"{str(json_path)!r} is a directory; {hint}", "--output")
    return check_writable(pdf_path, "--output", "the report", hint)


def default_path(design) -> Path:
    """``reports/<design name>.pdf``, relative to the current directory.

    Parameters
    ----------
    design : insdesign.design.Design
        The design whose ``name`` names the file (each run of characters other than
        letters, digits, ``.``, ``_`` and ``-`` becomes ``_``, leading and trailing
        ``.`` and ``_`` are dropped; ``design`` when nothing is left).

    Returns
    -------
    pathlib.Path
        The relative path of the PDF (the JSON goes beside it).
    """
    name = re.sub(r"[^A-Za-z0-9._-]+", "_", design.name).strip("._") or "design"
    return Path("reports") / f"{name}.pdf"


def _title_page(doc: Document, design, prov: dict, verdicts, outline=None,
                bad_law: bool = False) -> None:
    fig = doc.new_page(running=False)

    def t(y_in, s, size, **kw):
        fig.text(0.5, 1 - y_in / PAGE_H, s, ha="center", va="top", fontsize=size, **kw)

    t(2.2, "insdesign design review", 13, color="#555555")
    t(2.75, design.name, 26, weight="bold", color="#1f3a5f")
    t(3.55, "Rotation-modulated strapdown inertial navigation system", 12)
    t(3.85, fmt(design.mission.duration, "h") + " " + design.mission.profile
        + f" at latitude {fmt(design.mission.latitude, 'deg')}, IMU grade "
          f"'{design.imu.grade}', rotation law '{design.rotation.law}'", 10)
    n_fail = sum(v.status == FAILED for v in verdicts)
    n_ne = sum(v.status == NOT_EVALUATED for v in verdicts)
    if verdicts:
        if n_fail:
            word, col = f"{n_fail} of {len(verdicts)} requirements FAILED", FAIL_COLOR
        elif n_ne:
            word, col = (f"{len(verdicts) - n_ne} of {len(verdicts)} requirements passed, "
                         f"{n_ne} not evaluated"), NOTE_COLOR
        else:
            word, col = f"all {len(verdicts)} requirements PASSED", PASS_COLOR
        t(4.7, word, 14, weight="bold", color=col)
    if bad_law:
        t(5.05, "FAILED: the turntable cannot carry out this design's rotation law", 12,
          weight="bold", color=FAIL_COLOR)
    mono, sans = "DejaVu Sans Mono", "DejaVu Sans"
    rows = [("design source", prov["design_source"], sans),
            ("overrides", ", ".join(prov["overrides"]) or "(none)", sans),
            ("insdesign version", prov["insdesign_version"], sans),
            ("git commit", prov["git_commit"] or UNKNOWN,
             mono if prov["git_commit"] else sans)]
    if prov["git_commit"] and prov.get("git_commit_source"):
        rows.append(("", f"({prov['git_commit_source']})", sans))
    rows += [("date (UTC)", prov["date"], sans),
             ("design digest", prov["digest"][:32], mono),
             ("", prov["digest"][32:], mono)]
    y = 5.5
    for k, v, family in rows:
        fig.text(0.30, 1 - y / PAGE_H, k, ha="right", va="top", fontsize=9, color="#555555")
        # a long value (many overrides) wraps within the page instead of running off it
        lines = wrap_text(str(v), 9, (0.93 - 0.32) * PAGE_W) if family == sans else [str(v)]
        for i, line in enumerate(lines[:4]):
            more = " ..." if i == 3 and len(lines) > 4 else ""
            fig.text(0.32, 1 - y / PAGE_H, line + more, ha="left", va="top", fontsize=9,
                     family=family)
            y += 0.17 if i < len(lines[:4]) - 1 else 0.27
    if outline:
        # the last line ends above the footnote at 10.9 in with a clear gap (issue 22:
        # it touched it), moving up from 8.3 in as far as the rows above allow
        step, last = 0.2, 10.55
        y = max(min(8.3, last - 0.27 - step * len(outline)), y + 0.25)
        step = min(step, (last - 0.27 - y) / max(len(outline), 1))
        fig.text(0.22, 1 - y / PAGE_H, "Contents", fontsize=10, weight="bold", va="top")
        y += 0.27
        for title, page in outline:
            fig.text(0.24, 1 - y / PAGE_H, title, fontsize=9, va="top")
            fig.text(0.78, 1 - y / PAGE_H, f"page {page}", fontsize=9, va="top", ha="right")
            y += step
    fig.text(0.5, 1 - 10.9 / PAGE_H, "design digest: SHA-256 of the normalised design "
             "('insdesign check'); every number in this report is also in the JSON file "
             "beside it.", ha="center", va="top", fontsize=7.5, color="#555555")


def write_report(design, path: str | Path | None = None, quiet: bool = False,
                 command: str | None = None) -> ReportResult:
    """Write the design-review PDF of ``design`` and the JSON of its numbers.

    Parameters
    ----------
    design : Design
        A validated design (:func:`insdesign.design.load_design`).
    path : path-like, optional
        The PDF path; default ``reports/<design name>.pdf`` in the current directory.
        The JSON is written beside it with the suffix ``.json``.
    quiet : bool
        No progress output on stderr.
    command : str, optional
        The command to record on the reproducibility page (default ``sys.argv``).

    Returns
    -------
    ReportResult

    Raises
    ------
    DesignError
        The design is invalid (also when an analysis finds it so, e.g. a route that
        reaches a pole: a bad design never produces a report); or, with key
        ``--output``, the report cannot be written at ``path`` - checked before any
        analysis runs, and again for any error of the file system while writing.

    Notes
    -----
    Both files are written atomically: on any error neither is left behind (an old
    report at the same path stays as it was), nor a folder made for them. So it is with
    ``KeyboardInterrupt`` (Ctrl-C) until both are complete; from then on SIGINT is held
    off until this returns, so that a complete report is never called interrupted. The
    worker processes of the analyses (:func:`insdesign.reporting.background.start`) are
    gone when this returns or raises.
    """
    pdf_path = Path(path) if path is not None else default_path(design)
    if pdf_path.suffix.lower() != ".pdf":
        raise DesignError(f"the report path must end in '.pdf', got {str(pdf_path)!r}",
                          "--output")
    check_output(pdf_path)
    json_path = pdf_path.with_suffix(".json")
    ctx = ReportContext(design)
    providers.register_all(ctx)
    ctx.seeds["analysis.seed"] = int(design.analysis.seed)
    prov = provenance(design, command)
    with _InterruptsHeld() as held:
        try:
            background.start(ctx)
            return _write(design, ctx, prov, pdf_path, json_path, quiet, held)
        finally:
            background.stop(ctx)


class _InterruptsHeld:
    """Hold off SIGINT and SIGTERM from the moment the report files go into place to the
    end.

    Before :meth:`hold`, an interrupt stops the report and nothing is written (the
    temporary files and the folders made for them are removed). From :meth:`hold` on -
    the two renames that put the PDF and the JSON in place, and the shutdown of the
    worker process - both signals are ignored: the files are complete, so the run
    finishes and says what it wrote, rather than saying "interrupted" beside a complete
    report (or leaving the PDF renamed and not its JSON). Outside the main thread there
    is no signal to hold off, and this does nothing.
    """

    _SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self):
        self._held = False
        self._previous = {}

    def __enter__(self) -> "_InterruptsHeld":
        return self

    def hold(self) -> None:
        if threading.current_thread() is threading.main_thread():
            self._previous = {s: signal.signal(s, signal.SIG_IGN) for s in self._SIGNALS}
            self._held = True
            check_interrupt()    # one that came before (and was swallowed) still counts

    def __exit__(self, *exc) -> None:
        if self._held:   # a handler not set from Python (None) cannot be put back
            for s, h in self._previous.items():
                signal.signal(s, h if h is not None else (
                    signal.default_int_handler if s == signal.SIGINT else signal.SIG_DFL))
            self._held = False


def _write(design, ctx, prov, pdf_path, json_path, quiet, held) -> ReportResult:

    secs: dict[str, S.Section] = {}
    # a clock keeps the bar's time moving while a section waits for the worker, which
    # background.start has forked already (a bar's clock thread must not outlive a fork)
    with Progress(len(S.SECTIONS) + 3 + len(background.FOREGROUND_FIRST), "report",
                  quiet, refresh=0.5) as bar:
        if ctx.background:   # keep the main process busy while the worker runs
            for name in background.FOREGROUND_FIRST:
                bar.stage(name.replace("_", " "))
                ctx.try_get(name)
                bar.update()
        else:
            bar.update(len(background.FOREGROUND_FIRST))
        for fn in S.SECTIONS:
            bar.stage(fn.__name__.removesuffix("_section").replace("_", " "))
            sec = fn(design, ctx)
            secs[sec.key] = sec
            bar.update()
        metrics, reasons = {}, {}
        for metric, (sec_key, analysis) in _METRIC_SECTION.items():
            sec = secs[sec_key]
            if metric in sec.numbers:
                metrics[metric] = sec.numbers[metric]
            else:
                why = ctx.try_get(analysis)[1]
                reasons[metric] = (f"the {analysis} analysis {reason_phrase(why)}" if why
                                   else f"'{sec.title}' did not compute it")
        bar.stage("summary")
        verdicts = evaluate(design, metrics, reasons)
        summary = S.summary(design, ctx, verdicts, secs)
        bad_law = not summary.numbers["law_feasible"]
        title = S.title_page(design, ctx, prov)
        repro = S.reproducibility_section(design, ctx, prov)
        bar.update()

        order = [summary] + list(secs.values()) + [repro]
        bar.stage("page layout")
        with rc_context():
            # first pass to learn the page numbers of the sections (for the contents)
            outline = _layout(design, prov, verdicts, order, None, bad_law)
            doc = _layout_doc(design, prov, verdicts, order, outline, bad_law)
            try:
                bar.update()
                bar.stage("writing the PDF")
                data = {
                    "report": {"format": "insdesign-report", "version": 1,
                               "pdf": pdf_path.name, "pages": len(doc.pages),
                               "figures": doc.n_figures, "tables": doc.n_tables,
                               "outline": [{"title": t, "page": p} for t, p in doc.outline]},
                    "provenance": prov,
                    "requirements": [v.as_dict() for v in verdicts],
                    "all_requirements_passed": all(v.status == PASSED for v in verdicts),
                    "law_feasible": summary.numbers["law_feasible"],
                    "failures": dict(ctx.failures),
                    "sections": {s.key: s.as_json() for s in [title] + order},
                    "units": {"requirements.limit/value": "SI (m, m/s, 1)",
                              "requirements.margin": "1"},
                }
                n_pages = len(doc.pages)
                _save(doc, dumps(data, indent=1), pdf_path, json_path, held, meta={
                    "Title": f"insdesign design review: {design.name}",
                    "Author": "insdesign", "Subject": f"design digest {prov['digest']}",
                    "Keywords": "strapdown INS, rotation modulation, design review"})
            finally:
                doc.close()
        bar.update()
    return ReportResult(pdf_path, json_path, n_pages, verdicts, dict(ctx.failures), data)


def _save(doc: Document, text: str, pdf_path: Path, json_path: Path, held: _InterruptsHeld,
          meta: dict) -> None:
    """Write the PDF and the JSON whole, or neither (nor the folders made for them).

    Raises
    ------
    DesignError
        With key ``--output``, for an error of the file system.
    """
    made = [d for d in [pdf_path.parent, *pdf_path.parent.parents]
            if not d.exists()]     # folders that writing will create
    try:
        with atomic_path(pdf_path) as tmp_pdf, atomic_path(json_path) as tmp_json:
            doc.save(tmp_pdf, metadata=meta)
            tmp_json.write_text(text, encoding="utf-8")
            held.hold()       # both are complete: from here on they go into place
    except BaseException as exc:
        for d in made:              # deepest first; only if still empty
            with contextlib.suppress(OSError):
                d.rmdir()
        if not isinstance(exc, OSError):
            raise
        name = str(getattr(exc, "filename", None) or "")
        where = f" ({name})" if name and not name.endswith(".part") else ""
        hint = (" Free some space and run it again." if exc.errno == errno.ENOSPC
                else " Give -o a PDF path in a folder you can write to.")
        raise DesignError(f"the report could not be written to "
                          f"{str(pdf_path)!r}: {_why(exc)}{where}; no report "
                          f"file was left behind.{hint}", "--output") from None


def _layout_doc(design, prov, verdicts, order, outline, bad_law=False) -> Document:
    doc = Document(header=f"insdesign design review - {design.name}",
                   footer=f"design digest {prov['digest'][:16]}  |  insdesign "
                          f"{prov['insdesign_version']}")
    _title_page(doc, design, prov, verdicts, outline, bad_law)
    for sec in order:
        doc.start_section(sec.title)
        doc.add_all(sec.blocks)
    return doc


def _layout(design, prov, verdicts, order, outline, bad_law=False):
    doc = _layout_doc(design, prov, verdicts, order, outline, bad_law)
    out = list(doc.outline)
    doc.close()
    return out

"""Page layout of the design-review PDF: a small flowing-block typesetter on matplotlib.

The report is a list of *blocks* (headings, paragraphs, tables, figures, notices).
:class:`Document` flows them onto A4 pages, top to bottom, starts a new page when a
block does not fit (a table is split and its header repeated), numbers figures and tables,
and writes every page through :class:`matplotlib.backends.backend_pdf.PdfPages`.

Why matplotlib alone: the figures are matplotlib's, so they are drawn straight onto the
pages as vector graphics, in the same fonts as the text, with no extra dependency; the
flow layout that matplotlib lacks is the hundred lines below. TrueType fonts (``pdf.fonttype
42``) keep the text extractable, so the PDF can be searched and tested. The pages are
plain :class:`matplotlib.figure.Figure` objects, never pyplot figures: the report leaves
no figure open in pyplot's registry, whatever happens, and does not touch the caller's
matplotlib backend.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import matplotlib
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle
from matplotlib.textpath import text_to_path

PAGE_W, PAGE_H = 8.27, 11.69          #: A4 portrait [in]
MARGIN_L, MARGIN_R = 0.85, 0.85       #: side margins [in]
MARGIN_T, MARGIN_B = 0.85, 0.80       #: top and bottom margins [in]
TEXT_W = PAGE_W - MARGIN_L - MARGIN_R

#: colours of verdicts and notices
PASS_COLOR = "#1a7f37"
FAIL_COLOR = "#c62828"
NOTE_COLOR = "#8a6d00"
RULE_COLOR = "#555555"
HEAD_FILL = "#e8edf3"

_RC = {"pdf.fonttype": 42, "ps.fonttype": 42, "font.family": "DejaVu Sans",
       "font.size": 8.5, "axes.titlesize": 9, "axes.labelsize": 8.5,
       "xtick.labelsize": 7.5, "ytick.labelsize": 7.5, "legend.fontsize": 7.5,
       "axes.grid": True, "grid.alpha": 0.35, "lines.linewidth": 1.2}


@functools.lru_cache(maxsize=None)
def _font(weight: str) -> FontProperties:
    return FontProperties(family="DejaVu Sans", weight=weight, size=_MEASURE_SIZE)


_MEASURE_SIZE = 10.0     #: words are measured at this size and scaled [pt]
_SLACK = 0.98            #: fill at most this fraction of a line (italic, rounding)


@functools.lru_cache(maxsize=65536)
def _width_pt(word: str, weight: str = "normal") -> float:
    """Width of ``word`` in DejaVu Sans at :data:`_MEASURE_SIZE` points [pt]."""
    if not word:
        return 0.0
    w, _, _ = text_to_path.get_text_width_height_descent(word, _font(weight), ismath=False)
    return float(w)


def _wrap(text: str, size: float, width_in: float, weight: str = "normal",
          slack: float = _SLACK) -> list[str]:
    """Wrap ``text`` to lines that fit ``width_in`` inches at ``size`` points.

    Greedy filling by the measured widths of the words in the report's font, so that
    every line but a paragraph's last is filled alike (a line of narrow characters is
    not cut short). Lines break at ordinary spaces only: a non-breaking space
    (U+00A0) keeps e.g. a formula on one line. ``"\\n"`` starts a new line; a word
    wider than a line is broken. ``slack`` is the fraction of the width to fill.
    """
    limit = width_in * 72.0 * slack * _MEASURE_SIZE / size   # in measuring points
    space = _width_pt("a a", weight) - _width_pt("aa", weight)
    out: list[str] = []
    for para in text.split("\n"):
        words = [w for w in para.split(" ") if w]
        if not words:
            out.append("")
            continue
        line, used = [], 0.0
        for word in words:
            w = _width_pt(word, weight)
            while w > limit:               # a word wider than the line: break it
                if line:
                    out.append(" ".join(line))
                    line, used = [], 0.0
                k = len(word) - 1
                while k > 1 and _width_pt(word[:k], weight) > limit:
                    k -= 1
                out.append(word[:k])
                word = word[k:]
                w = _width_pt(word, weight)
            if line and used + space + w > limit:
                out.append(" ".join(line))
                line, used = [], 0.0
            used += (space if line else 0.0) + w
            line.append(word)
        out.append(" ".join(line))
    return out


#: :func:`_wrap` for the pages drawn outside the flow (the title page).
wrap_text = _wrap


# ---------------------------------------------------------------- blocks

@dataclass
class Heading:
    """A section (level 1) or subsection (level 2) heading."""

    text: str
    level: int = 1


@dataclass
class Paragraph:
    """Running text, wrapped to the text width."""

    text: str
    size: float = 9.0
    color: str = "black"
    style: str = "normal"
    indent: float = 0.0


@dataclass
class Notice:
    """A framed one-paragraph notice, e.g. 'not available in this version: <reason>'."""

    text: str
    color: str = NOTE_COLOR


@dataclass
class Table:
    """A table with a header row; cells are strings.

    Parameters
    ----------
    header : sequence of str
    rows : sequence of sequence of str
    widths : sequence of float, optional
        Relative column widths (normalised to the text width).
    caption : str
        Caption, printed above the table as 'Table N. caption'.
    row_colors : dict, optional
        Row index -> text colour (e.g. a FAILED requirement in red).
    align : sequence of str, optional
        'l' or 'r' per column.
    """

    header: Sequence[str]
    rows: Sequence[Sequence[str]]
    widths: Sequence[float] | None = None
    caption: str = ""
    row_colors: dict[int, str] = field(default_factory=dict)
    align: Sequence[str] | None = None
    size: float = 8.0


@dataclass
class FigureBlock:
    """A figure drawn by ``draw(fig, rect)`` into ``rect`` = (x0, y0, w, h) [figure fraction].

    The caption is printed below as 'Figure N. caption'.
    """

    draw: Callable[[Figure, tuple[float, float, float, float]], Any]
    height: float
    caption: str


# ---------------------------------------------------------------- the document

class Document:
    """Flow blocks onto A4 pages and write them to a PDF.

    Parameters
    ----------
    header : str
        Running header (left), e.g. the design name.
    footer : str
        Running footer (left), e.g. the short design digest; page numbers go right.
    """

    def __init__(self, header: str, footer: str):
        self.header = header
        self.footer = footer
        self.pages: list[Figure] = []
        self.n_figures = 0
        self.n_tables = 0
        self.section = ""
        self._fig: Figure | None = None
        self._y = 0.0   # current top of free space, inches from the page top
        self.outline: list[tuple[str, int]] = []   # (section title, page number)

    # -------------------------------------------------------- pages
    def new_page(self, running: bool = True) -> Figure:
        fig = Figure(figsize=(PAGE_W, PAGE_H))
        self.pages.append(fig)
        self._fig = fig
        self._y = MARGIN_T
        if running:
            n = len(self.pages)
            self._text(MARGIN_L, MARGIN_T - 0.35, self.header, 7.5, color=RULE_COLOR)
            self._text(PAGE_W - MARGIN_R, MARGIN_T - 0.35, self.section, 7.5,
                       color=RULE_COLOR, ha="right")
            self._hline(MARGIN_T - 0.25, lw=0.5)
            self._hline(PAGE_H - MARGIN_B + 0.25, lw=0.5)
            self._text(MARGIN_L, PAGE_H - MARGIN_B + 0.42, self.footer, 7, color=RULE_COLOR)
            self._text(PAGE_W - MARGIN_R, PAGE_H - MARGIN_B + 0.42, f"page {n}", 7,
                       color=RULE_COLOR, ha="right")
        return fig

    @property
    def fig(self) -> Figure:
        if self._fig is None:
            self.new_page()
        return self._fig

    def _free(self) -> float:
        return PAGE_H - MARGIN_B - self._y

    def _ensure(self, height: float) -> None:
        if self._fig is None or height > self._free():
            self.new_page()

    # -------------------------------------------------------- primitives (inches)
    def _text(self, x_in, y_in, s, size, ha="left", va="top", **kw):
        return self.fig.text(x_in / PAGE_W, 1 - y_in / PAGE_H, s, fontsize=size,
                             ha=ha, va=va, **kw)

    def _hline(self, y_in, x0=MARGIN_L, x1=PAGE_W - MARGIN_R, lw=0.6, color=RULE_COLOR):
        self.fig.add_artist(Line2D([x0 / PAGE_W, x1 / PAGE_W],
                                       [1 - y_in / PAGE_H] * 2, lw=lw, color=color))

    def _rect(self, x_in, y_in, w_in, h_in, **kw):
        self.fig.add_artist(Rectangle((x_in / PAGE_W, 1 - (y_in + h_in) / PAGE_H),
                                      w_in / PAGE_W, h_in / PAGE_H,
                                      transform=self.fig.transFigure, **kw))

    # -------------------------------------------------------- blocks
    def add(self, block, following=None, last: bool = False) -> None:
        """Lay out one block.

        Parameters
        ----------
        block : Heading, Paragraph, Notice, Table or FigureBlock
        following : block, optional
            The next block of the section: a short paragraph that introduces a table or
            a figure goes to the next page with it rather than stay alone at the foot of
            this one (keep with next).
        last : bool
            ``block`` ends its section: a paragraph may then end one line into the
            bottom margin rather than leave that line alone on a page.
        """
        if isinstance(block, Heading):
            self._heading(block)
        elif isinstance(block, Paragraph):
            self._keep_with_next(block, following)
            self._paragraph(block, last=last)
        elif isinstance(block, Notice):
            self._notice(block)
        elif isinstance(block, Table):
            self._table(block)
        elif isinstance(block, FigureBlock):
            self._figure(block)
        else:  # pragma: no cover - programming error
            raise TypeError(f"unknown block {block!r}")

    def add_all(self, blocks: Sequence) -> None:
        """Lay out a section's blocks in order, each knowing the one that follows it."""
        blocks = list(blocks)
        for i, b in enumerate(blocks):
            nxt = blocks[i + 1] if i + 1 < len(blocks) else None
            self.add(b, nxt, last=nxt is None)

    def _start_height(self, block) -> float:
        """The height [in] a block needs on the page where it starts."""
        if isinstance(block, FigureBlock):
            return block.height + 0.45
        if isinstance(block, Table):
            lh = block.size * 1.30 / 72.0
            return 0.35 + (1 + min(len(block.rows), 3)) * (2 * lh + 0.1)
        return 0.0

    def _keep_with_next(self, p: Paragraph, following) -> None:
        if not isinstance(following, (Table, FigureBlock)):
            return
        lines = _wrap(p.text, p.size, TEXT_W - p.indent)
        if len(lines) > 6:
            return
        need = len(lines) * p.size * 1.38 / 72.0 + 0.07 + self._start_height(following)
        if self._fig is not None and need > self._free() and \
                need <= PAGE_H - MARGIN_T - MARGIN_B:
            self.new_page()

    def start_section(self, title: str) -> None:
        """Begin a section on a new page, with its title as the running header."""
        self.section = title
        self.new_page()
        self.outline.append((title, len(self.pages)))
        self._heading(Heading(title, 1))

    def _heading(self, h: Heading) -> None:
        size = 15 if h.level == 1 else 11
        need = 0.42 if h.level == 1 else 0.34
        self._ensure(need + 0.6)   # keep a heading with what follows it
        if h.level == 2:
            self._y += 0.08
        self._text(MARGIN_L, self._y, h.text, size, weight="bold",
                   color="#1f3a5f" if h.level == 1 else "black")
        self._y += need - 0.06
        if h.level == 1:
            self._hline(self._y, lw=1.0, color="#1f3a5f")
        self._y += 0.08

    def _paragraph(self, p: Paragraph, last: bool = False) -> None:
        """Lines of a paragraph, never one alone: a paragraph of up to 4 lines stays
        whole, a longer one leaves at least 2 lines at the foot of a page and carries at
        least 2 to the next (no orphan, no widow line); the last paragraph of a section
        may end one line into the bottom margin (above the footer rule) instead."""
        lines = _wrap(p.text, p.size, TEXT_W - p.indent)
        lh = p.size * 1.38 / 72.0
        k = 0
        while k < len(lines):
            rest = len(lines) - k
            fit = int((self._free() + 1e-9) // lh) if self._fig is not None else rest
            if rest > fit:
                if last and rest == fit + 1 and lh <= 0.24:
                    fit = rest                     # one line into the bottom margin
                elif rest <= 4 or fit < 2:
                    self.new_page()                # keep it whole (or no orphan line)
                    continue
                elif rest - fit < 2:
                    fit = rest - 2                 # carry two lines, not one
            for line in lines[k:k + fit]:
                self._text(MARGIN_L + p.indent, self._y, line, p.size, color=p.color,
                           style=p.style)
                self._y += lh
            k += fit
            if k < len(lines):
                self.new_page()
        self._y += 0.07

    def _notice(self, n: Notice) -> None:
        lines = _wrap(n.text, 8.5, TEXT_W - 0.3)
        lh = 8.5 * 1.38 / 72.0
        h = len(lines) * lh + 0.16
        self._ensure(h + 0.05)
        self._rect(MARGIN_L, self._y, TEXT_W, h, fill=False, edgecolor=n.color, lw=1.0)
        self._rect(MARGIN_L, self._y, 0.06, h, fill=True, color=n.color, lw=0)
        y = self._y + 0.08
        for line in lines:
            self._text(MARGIN_L + 0.18, y, line, 8.5, color=n.color)
            y += lh
        self._y += h + 0.12

    def _table(self, t: Table) -> None:
        ncol = len(t.header)
        widths = list(t.widths) if t.widths else [1.0] * ncol
        total = float(sum(widths))
        widths = [w / total * TEXT_W for w in widths]
        align = list(t.align) if t.align else ["l"] + ["r"] * (ncol - 1)
        lh = t.size * 1.30 / 72.0
        pad = 0.05

        # wrap every cell to its column
        def cell_lines(text, w, weight="normal"):
            # the cell padding leaves the margin that a paragraph's slack gives
            return _wrap(str(text), t.size, max(w - 2 * pad, 0.3), weight, slack=1.0)

        head = [cell_lines(h, w, "bold") for h, w in zip(t.header, widths)]
        body = [[cell_lines(c, w) for c, w in zip(row, widths)] for row in t.rows]
        hh = max(len(c) for c in head) * lh + 2 * pad
        rh = [max(len(c) for c in row) * lh + 2 * pad for row in body]

        self.n_tables += 1
        caption = f"Table {self.n_tables}. {t.caption}" if t.caption else ""
        cap_lines = _wrap(caption, 8.0, TEXT_W, "bold") if caption else []
        cap_h = len(cap_lines) * 8.0 * 1.35 / 72.0 + (0.06 if caption else 0.0)
        first = min(len(rh), 3)
        whole = cap_h + hh + sum(rh) + 0.05
        if len(rh) <= 8 and whole <= PAGE_H - MARGIN_T - MARGIN_B:
            self._ensure(whole)        # a short table is not split
        else:
            self._ensure(cap_h + hh + sum(rh[:first]) + 0.05)
        for line in cap_lines:
            self._text(MARGIN_L, self._y, line, 8.0, weight="bold")
            self._y += 8.0 * 1.35 / 72.0
        self._y += 0.06 if caption else 0.0

        def draw_row(lines_row, height, bold=False, fill=None, color="black"):
            if fill:
                self._rect(MARGIN_L, self._y, TEXT_W, height, color=fill, lw=0)
            x = MARGIN_L
            for lines, w, a in zip(lines_row, widths, align):
                tx = x + pad if a == "l" else x + w - pad
                for k, line in enumerate(lines):
                    self._text(tx, self._y + pad + k * lh, line, t.size,
                               ha="left" if a == "l" else "right",
                               weight="bold" if bold else "normal", color=color)
                x += w
            self._y += height

        def header():
            self._hline(self._y, lw=0.8)
            draw_row(head, hh, bold=True, fill=HEAD_FILL)
            self._hline(self._y, lw=0.5)

        header()
        breaks = self._row_breaks(rh, hh)
        for i, (row, h) in enumerate(zip(body, rh)):
            if i in breaks:
                self._hline(self._y, lw=0.8)
                self.new_page()
                self._text(MARGIN_L, self._y, f"Table {self.n_tables} (continued)", 8.0,
                           weight="bold")
                self._y += 0.2
                header()
            draw_row(row, h, color=t.row_colors.get(i, "black"),
                     fill="#f6f6f6" if i % 2 else None)
        self._hline(self._y, lw=0.8)
        self._y += 0.16

    def _row_breaks(self, rh: Sequence[float], hh: float) -> set[int]:
        """The rows that start a new page (after the header drawn here), so that no page
        carries a single row of a table that continues from the one before."""
        breaks, free = [], self._free()
        cont = PAGE_H - MARGIN_T - MARGIN_B - 0.2 - hh        # a continuation page
        for i, h in enumerate(rh):
            if h > free and i > 0:
                breaks.append(i)
                free = cont
            free -= h
        if breaks and len(rh) - breaks[-1] == 1:
            prev = breaks[-2] if len(breaks) > 1 else 0
            if breaks[-1] - prev >= 3:          # move one row over: two on the last page
                breaks[-1] -= 1
        return set(breaks)

    def _figure(self, f: FigureBlock) -> None:
        self.n_figures += 1
        caption = f"Figure {self.n_figures}. {f.caption}"
        cap_lines = _wrap(caption, 8.0, TEXT_W)
        cap_h = len(cap_lines) * 8.0 * 1.35 / 72.0
        self._ensure(f.height + cap_h + 0.1)
        # leave room on the left and bottom for tick and axis labels
        x0 = (MARGIN_L + 0.55) / PAGE_W
        w = (TEXT_W - 0.7) / PAGE_W
        y0 = 1 - (self._y + f.height - 0.48) / PAGE_H
        h = (f.height - 0.62) / PAGE_H
        f.draw(self.fig, (x0, y0, w, h))
        self._y += f.height
        for line in cap_lines:
            self._text(MARGIN_L, self._y, line, 8.0, style="italic")
            self._y += 8.0 * 1.35 / 72.0
        self._y += 0.14

    # -------------------------------------------------------- output
    def save(self, path: str | Path, metadata: dict | None = None) -> int:
        """Write every page to ``path`` (a PDF); returns the number of pages."""
        with PdfPages(path, metadata=metadata or {}) as pdf:
            for fig in self.pages:
                pdf.savefig(fig)
        return len(self.pages)

    def close(self) -> None:
        """Let go of the pages (plain :class:`~matplotlib.figure.Figure` objects)."""
        self.pages = []
        self._fig = None


def rc_context():
    """The matplotlib settings of the report (fonts embedded as TrueType, sizes)."""
    return matplotlib.rc_context(_RC)


def subaxes(fig: Figure, rect: tuple[float, float, float, float], nrows: int = 1,
            ncols: int = 1, hspace: float = 0.06, wspace: float = 0.09, sharex=False):
    """Split ``rect`` (figure fraction) into a grid of axes; returns a list, row-major.

    ``hspace`` / ``wspace`` are gaps as fractions of the page height / width.
    """
    x0, y0, w, h = rect
    aw = (w - (ncols - 1) * wspace) / ncols
    ah = (h - (nrows - 1) * hspace) / nrows
    axes = []
    for i in range(nrows):
        for j in range(ncols):
            kw = {}
            if sharex and axes:
                kw["sharex"] = axes[0]
            ax = fig.add_axes([x0 + j * (aw + wspace), y0 + (nrows - 1 - i) * (ah + hspace),
                               aw, ah], **kw)
            axes.append(ax)
    return axes

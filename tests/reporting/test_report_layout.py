"""Page flow of the report (insdesign/reporting/document.py): paragraphs keep their lines
together, tables do not split for one row, a short introduction stays with its table, the
Contents clear the footnote; and a rendered report, read back from the PDF's text boxes
(pymupdf), has no text colliding and no line alone on a page."""

import warnings

import pytest

from insdesign.reporting.document import (
    MARGIN_B,
    MARGIN_T,
    PAGE_H,
    Document,
    FigureBlock,
    Paragraph,
    Table,
)

_WORDS = "the rotation of the sensor block averages the constant bias out of the heading "


def _lines_per_page(doc):
    """Body text lines on each page (running header and footer left out)."""
    out = []
    for fig in doc.pages:
        n = 0
        for t in fig.texts:
            y = (1 - t.get_position()[1]) * PAGE_H          # inches from the top
            if MARGIN_T - 0.01 <= y <= PAGE_H - MARGIN_B + 0.01 and t.get_text().strip():
                n += 1
        out.append(n)
    return out


def _fill(doc, inches):
    """Fill the first page down to ``inches`` above its bottom margin."""
    doc.new_page()
    doc._y = PAGE_H - MARGIN_B - inches


def test_a_paragraph_leaves_no_line_alone_at_either_end_of_a_page():
    lh = 9.0 * 1.38 / 72.0
    para = Paragraph(_WORDS * 12)                        # about 12 lines
    for room, first_page in ((1.3 * lh, 0), (2.5 * lh, 2)):
        doc = Document("h", "f")
        _fill(doc, room)
        before = _lines_per_page(doc)[0]
        doc.add(para)
        lines = _lines_per_page(doc)
        assert lines[0] - before == first_page, (room, lines)   # 0 or >= 2 lines here
        assert all(n >= 2 for n in lines[1:])
        doc.close()
    # a paragraph that would leave one line on the next page carries two
    doc = Document("h", "f")
    n_lines = len(__import__("insdesign.reporting.document", fromlist=["_wrap"])._wrap(
        para.text, 9.0, 8.27 - 1.7))
    _fill(doc, (n_lines - 1) * lh + 0.01)
    doc.add(para)
    assert _lines_per_page(doc)[1] == 2
    doc.close()


def test_a_short_paragraph_stays_whole_and_the_last_one_may_use_a_line_of_margin():
    lh = 9.0 * 1.38 / 72.0
    doc = Document("h", "f")
    _fill(doc, 2.5 * lh)
    doc.add(Paragraph(_WORDS * 3))                       # 3-4 lines: not split
    assert _lines_per_page(doc)[0] == 0 and len(doc.pages) == 2
    doc.close()
    doc = Document("h", "f")
    _fill(doc, 2.2 * lh)
    doc.add(Paragraph(_WORDS * 3), last=True)            # the section's end: 3 lines fit
    assert len(doc.pages) == 1                           # with one into the margin
    doc.close()


def test_a_table_does_not_continue_for_one_row_and_a_short_one_is_not_split():
    rows = [[f"row {i}", "1 nmi"] for i in range(40)]
    for extra in range(0, 6):
        doc = Document("h", "f")
        doc.new_page()
        doc._y = MARGIN_T + extra * 0.12
        doc.add(Table(["quantity", "value"], rows, caption="long"))
        per_page = _lines_per_page(doc)
        # a continuation page: its caption line, the header (2 cells) and >= 2 rows of 2
        assert all(n >= 1 + 2 + 2 * 2 for n in per_page[1:]), (extra, per_page)
        doc.close()
    doc = Document("h", "f")
    _fill(doc, 1.0)
    doc.add(Table(["quantity", "value"], rows[:6], caption="short"))
    assert _lines_per_page(doc)[0] == 0 and len(doc.pages) == 2      # moved whole
    doc.close()


def test_a_short_introduction_goes_with_its_figure():
    doc = Document("h", "f")
    _fill(doc, 1.5)
    fig = FigureBlock(lambda f, rect: f.add_axes(rect), height=3.0, caption="a figure")
    doc.add_all([Paragraph("The figure below shows it."), fig])
    assert _lines_per_page(doc)[0] == 0                 # nothing left behind
    assert len(doc.pages) == 2
    doc.close()


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    """A cheap variant of the default report (20 min at rest, 12 runs) and its PDF."""
    pymupdf = pytest.importorskip("pymupdf")
    import insdesign
    path = tmp_path_factory.mktemp("layout") / "r.pdf"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        insdesign.report(None, ["mission.profile=stationary", "mission.segments=[]",
                                "mission.duration=20 min", "imu.rate=20 Hz",
                                "analysis.monte_carlo_runs=12", "alignment.mode=perfect"],
                         path=path, quiet=True)
    return pymupdf.open(path)


def _text_lines(page):
    out = []
    for b in page.get_text("dict")["blocks"]:
        for ln in b.get("lines", []):
            t = "".join(s["text"] for s in ln["spans"]).strip()
            if t:
                out.append((ln["bbox"], t))
    return out


@pytest.mark.slow   # renders a report: about 1 min, 3 under load
def test_the_rendered_report_has_no_colliding_text_and_no_lone_line(rendered):
    """From the PDF's text boxes: no two lines of text overlap (labels, legends, cells,
    captions), and no page holds a single line of body text."""
    top, bottom = MARGIN_T * 72, (PAGE_H - MARGIN_B) * 72
    for number, page in enumerate(rendered, 1):
        lines = _text_lines(page)
        for i in range(len(lines)):
            for j in range(i + 1, len(lines)):
                (a, ta), (b, tb) = lines[i], lines[j]
                dx = min(a[2], b[2]) - max(a[0], b[0])
                dy = min(a[3], b[3]) - max(a[1], b[1])
                assert dx <= 1 or dy <= 1.5, (number, ta, tb)
        width = page.rect.width
        assert all(bb[0] >= 0 and bb[2] <= width for bb, _ in lines), number  # on the page
        body = [t for bb, t in lines if top - 1 <= bb[1] and bb[3] <= bottom + 18]
        assert len(body) != 1, (number, body)


@pytest.mark.slow   # renders a report: about 1 min, 3 under load
def test_the_contents_clear_the_footnote_of_the_title_page(rendered):
    lines = _text_lines(rendered[0])
    pages = [bb for bb, t in lines if t.startswith("page ")]
    foot = next(bb for bb, t in lines if t.startswith("design digest: SHA-256"))
    assert len(pages) >= 10
    assert foot[1] - max(bb[3] for bb in pages) >= 0.2 * 72      # >= 0.2 in of gap


@pytest.mark.slow   # renders a report: about 1 min, 3 under load
def test_every_headline_row_of_the_summary_names_its_statistic(rendered):
    text = " ".join(rendered[1].get_text().split())     # cells wrap
    assert "CEP (50 % radius) at mission end, covariance" in text
    assert "horizontal 1-sigma (sqrt(sigma_E^2 + sigma_N^2)) at mission end" in text
    assert "CEP50 (median radius) at mission end, nonlinear Monte Carlo" in text

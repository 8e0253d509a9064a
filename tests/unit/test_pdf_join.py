"""The streaming PDF joiner: pages in order, identical objects once, foreign PDFs refused."""

from __future__ import annotations

import io

import pypdfium2 as pdfium
import pytest
from pypdf import PdfReader
from reportlab.lib.pagesizes import A4
from reportlab.pdfgen.canvas import Canvas

from quizgen.errors import RenderError
from quizgen.render.pdf_join import PdfJoiner, page_count


def _doc(*pages: str, title: str = "t") -> bytes:
    buf = io.BytesIO()
    c = Canvas(buf, pagesize=A4, invariant=1, pageCompression=1)
    c.setTitle(title)  # a string holding "1 0 R" must not be renumbered
    for text in pages:
        c.setFont("Helvetica", 12)
        c.drawString(72, 700, text)
        c.showPage()
    c.save()
    return buf.getvalue()


def _join(*docs: bytes, blanks_after: tuple[int, ...] = ()) -> bytes:
    out = io.BytesIO()
    j = PdfJoiner(out, title="joined (x) \\ 1 0 R")
    for k, d in enumerate(docs):
        j.add_pdf(d)
        if k in blanks_after:
            j.add_blank_page()
    j.close()
    return out.getvalue()


def test_pages_come_out_in_order_with_their_text_and_blanks() -> None:
    a, b = _doc("alpha one", "alpha two", title="a 1 0 R"), _doc("beta (one) \\ 2 0 R")
    joined = _join(a, b, a, blanks_after=(1,))
    reader = PdfReader(io.BytesIO(joined), strict=True)
    texts = [p.extract_text().strip() for p in reader.pages]
    assert texts == ["alpha one", "alpha two", "beta (one) \\ 2 0 R", "", "alpha one",
                     "alpha two"]
    assert reader.metadata is not None and reader.metadata.title == "joined (x) \\ 1 0 R"
    doc = pdfium.PdfDocument(joined)  # a second, independent reader agrees
    assert len(doc) == 6 and doc[2].get_textpage().get_text_range().strip().startswith("beta")
    assert page_count(joined) == 6


def test_identical_objects_are_written_once_and_output_is_deterministic() -> None:
    a = _doc("same page")
    once, thrice = _join(a), _join(a, a, a)
    assert len(thrice) < len(once) * 1.5  # the font and the content stream are shared
    assert len(PdfReader(io.BytesIO(thrice)).pages) == 3  # but each page is its own
    assert _join(a, a, a) == thrice


def test_foreign_pdfs_are_refused_not_copied_wrongly() -> None:
    with pytest.raises(RenderError):
        _join(b"not a pdf at all")
    a = _doc("x")
    at = a.rindex(b"startxref")
    broken = a[:at] + b"startxref\n12\n%%EOF\n"  # the table is not where it says
    with pytest.raises(RenderError):
        _join(broken)

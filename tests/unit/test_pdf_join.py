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


def _objects(data: bytes) -> list[int]:
    """Where every object's value starts (just past ``N G obj``)."""
    import re

    return [m.end() for m in re.finditer(rb"\d+ \d+ obj", data)]


@pytest.mark.parametrize("value", [
    b" << /Type /Page /Parent 2 0 R /Contents [ 12 0 R 13 0 R ] >>\nendobj",
    b" [ 1 2 3 4 R 5 6 R ] endobj", b" <</F1 12 0 R /12 0 R>>endobj",
    b" << /A 1.5 0 R /B -3 0 R /C 12 0 Rx /D 7 0 R/E >> endobj",
    b" << /Length 5 /Filter /FlateDecode >>\nstream\nxxxxx", b" <<>>stream\n",
    b" << /Kids [3 0 R] /X <ab12> /Y <<>> >> endobj", b"\n12 0 R\nendobj",
    b" << /endobj 4 0 R /Fooendobj 5 0 R /streamer 6 0 R >> endobj",
    b" << /T (a string with 1 0 R and endobj \\) inside) /P 8 0 R >> endobj",
    b" << /P 9 0 R % a comment with 2 0 R endobj\n /Q 10 0 R >> endobj",
    b" << /N 1\n0\nR /M 11\t0 R >> endobj", b" [<ab>12 0 R (x)13 0 R] endobj",
])
def test_the_fast_object_scan_reads_what_the_tokenizer_reads(value: bytes) -> None:
    from quizgen.render.pdf_join import _scan, _scan_tokens

    data = b"1 0 obj" + value
    assert _scan(data, 7) == _scan_tokens(data, 7)


def test_the_fast_object_scan_agrees_on_every_object_of_real_papers() -> None:
    """Every object of quizgen's own PDFs (a paper with formulas and a figure, its key,
    an answer sheet), scanned both ways."""
    from quizgen.assemble import assemble
    from quizgen.bank.files import load_bank, shipped_banks
    from quizgen.papers.spec import PaperSpec
    from quizgen.render import pdf
    from quizgen.render.pdf_join import _scan, _scan_tokens

    bank = load_bank(next(f for f in shipped_banks() if f.name == "classical-mechanics"))
    spec = PaperSpec.model_validate({"title": "Scan check", "seed": 3, "sets": 1,
                                     "sections": [{"bank": "classical-mechanics",
                                                   "count": 12}]})
    paper = assemble(spec, {"classical-mechanics": list(bank.items)})
    docs = [pdf.question_paper_pdf(paper, "A"), pdf.answer_sheet_pdf(paper),
            pdf.solutions_pdf(paper), _doc("one", "two")]
    scanned = 0
    for data in docs:
        for start in _objects(data):
            assert _scan(data, start) == _scan_tokens(data, start)
            scanned += 1
    assert scanned > 100


class _Forgetful(dict):  # type: ignore[type-arg]
    """A memo that never keeps anything: every object is parsed, rewritten and hashed."""

    def __setitem__(self, key: object, value: object) -> None:
        return None


def test_objects_met_again_are_joined_as_if_read_for_the_first_time() -> None:
    """The joiner remembers each object's parse and id by its bytes and renumbered
    references; joining real papers with that memory switched off writes the same bytes,
    and every object of the output is one of the inputs' (renumbered) or the joiner's own."""
    from quizgen.assemble import assemble
    from quizgen.bank.files import load_bank, shipped_banks
    from quizgen.papers.spec import PaperSpec
    from quizgen.render import pdf

    bank = load_bank(next(f for f in shipped_banks() if f.name == "classical-mechanics"))
    docs = []
    for seed in (3, 4):
        spec = PaperSpec.model_validate({"title": "Memo check", "seed": seed, "sets": 1,
                                         "sections": [{"bank": "classical-mechanics",
                                                       "count": 8}]})
        paper = assemble(spec, {"classical-mechanics": list(bank.items)})
        docs += [pdf.question_paper_pdf(paper, "A"), pdf.answer_sheet_pdf(paper)]
    docs += [docs[0], _doc("one", "two"), docs[1]]

    def join(remember: bool) -> tuple[bytes, PdfJoiner]:
        out = io.BytesIO()
        j = PdfJoiner(out, title="memo")
        if not remember:
            j.seen_as, j.parsed = _Forgetful(), _Forgetful()
        for d in docs:
            j.add_pdf(d)
        j.close()
        return out.getvalue(), j

    fast, remembering = join(True)
    slow, forgetting = join(False)
    assert fast == slow
    assert remembering.seen_as and remembering.parsed and not forgetting.seen_as
    assert len(PdfReader(io.BytesIO(fast), strict=True).pages) == sum(page_count(d) for d in docs)
    assert len(fast) < sum(len(d) for d in docs) * 0.6  # fonts shared across the papers


def test_a_stream_without_a_direct_length_is_refused_however_often_it_recurs() -> None:
    good = _doc("x")
    bad = good.replace(b"/Length", b"/Lengtx", 1)  # same size: the table stays right
    assert len(bad) == len(good) and bad != good
    j = PdfJoiner(io.BytesIO())
    with pytest.raises(RenderError, match="direct /Length"):
        j.add_pdf(bad)
    j.add_pdf(good)
    with pytest.raises(RenderError, match="direct /Length"):
        j.add_pdf(bad)

"""The shipped papers read cleanly: hints once, keys as clauses, instructions that match.

Each check reads the built PDFs' text layer (pypdf) or the HTML preview, the way a candidate or
an instructor meets them, for every set of both shipped papers.
"""

from __future__ import annotations

import io
import re
from functools import lru_cache
from pathlib import Path

import pytest
from pypdf import PdfReader

from quizgen.assemble import Paper, assemble
from quizgen.domain import (
    MultipleChoiceItem,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.papers.build import resolve_candidates
from quizgen.papers.spec import example_spec, load_spec
from quizgen.render import pdf
from quizgen.render.html import build_student_html

PAPERS = Path(__file__).resolve().parents[2] / "banks" / "classical-mechanics" / "papers"
SHIPPED = sorted(p.name for p in PAPERS.glob("*.yaml"))


@lru_cache(maxsize=4)
def shipped_paper(name: str) -> Paper:
    spec = load_spec(PAPERS / name)
    candidates, _ = resolve_candidates(spec, ())
    return assemble(spec, candidates)


def text_of(data: bytes) -> str:
    return "\n".join(p.extract_text() or "" for p in PdfReader(io.BytesIO(data)).pages)


def flat(text: str) -> str:
    """Lower-case text with whitespace collapsed and the marks tags ("[2]") taken out."""
    return re.sub(r"\s+", " ", re.sub(r"\[\d+(?:\.\d+)?\]", " ", text)).lower()


@pytest.mark.parametrize("name", SHIPPED)
def test_select_all_that_apply_is_said_once_per_question(name: str) -> None:
    paper = shipped_paper(name)
    for pset in paper.sets:
        multi = [q for q in pset.questions if isinstance(q.item, MultipleChoiceItem)]
        printed = flat(text_of(pdf.question_paper_pdf(paper, pset.letter)))
        assert printed.count("select all that apply") == len(multi), pset.letter
        html = flat(re.sub(r"<[^>]+>", " ", build_student_html(paper, pset.letter)))
        assert html.count("select all that apply") == len(multi), pset.letter


@pytest.mark.parametrize("name", SHIPPED)
def test_multi_answer_keys_are_joined_as_clauses(name: str) -> None:
    paper = shipped_paper(name)
    for pset in paper.sets:
        for q in pset.questions:
            assert ".;" not in q.key_value, (pset.letter, q.number, q.key_value)
        assert ".;" not in text_of(pdf.key_pdf(paper, pset.letter))
    assert ".;" not in text_of(pdf.solutions_pdf(paper))


@pytest.mark.parametrize("name", SHIPPED)
def test_answer_sheet_instructions_match_the_questions(name: str) -> None:
    paper = shipped_paper(name)
    pages = [flat(p.extract_text() or "")
             for p in PdfReader(io.BytesIO(pdf.answer_sheet_pdf(paper))).pages]
    assert len(pages) == len(paper.sets)
    for pset, page in zip(paper.sets, pages, strict=True):
        items = [q.item for q in pset.questions]
        multi = any(isinstance(i, MultipleChoiceItem) for i in items)
        single = any(isinstance(i, SingleChoiceItem | TrueFalseItem) for i in items)
        written = any(isinstance(i, NumericItem | ShortAnswerItem) for i in items)
        # never "one bubble per question" when some question takes several
        assert "one bubble per question" not in page
        assert ("fill every bubble you choose" in page) == multi
        assert ("exactly one bubble" in page) == single
        assert ("in its box" in page) == written
        assert page.count("(all that apply)") == sum(isinstance(i, MultipleChoiceItem)
                                                     for i in items)


def _claims_one_correct_option(lines: list[str]) -> bool:
    return any(re.search(r"exactly one correct option", line, re.I) for line in lines)


def test_example_spec_selects_what_its_instructions_say() -> None:
    spec = example_spec()
    assert _claims_one_correct_option(spec.instructions)
    candidates, _ = resolve_candidates(spec, ())
    paper = assemble(spec, candidates)
    for pset in paper.sets:
        kinds = {type(q.item).__name__ for q in pset.questions}
        assert kinds <= {"SingleChoiceItem"}, kinds


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_instructions_claiming_one_correct_option_hold(name: str) -> None:
    spec = load_spec(PAPERS / name)
    if not _claims_one_correct_option(spec.instructions):
        return
    paper = shipped_paper(name)
    for pset in paper.sets:
        for q in pset.questions:
            assert not isinstance(q.item, MultipleChoiceItem), (pset.letter, q.number)


MIN_FILL = 0.75


def page_fills(data: bytes) -> list[float]:
    """Each page's used share of the text frame: from the frame's top to the lowest line of
    text drawn in it (captions and options sit below every figure), read from the PDF."""
    top = pdf.PAGE_H - pdf.MARGIN_TOP
    bottom = pdf.MARGIN_BOTTOM
    fills = []
    for page in PdfReader(io.BytesIO(data)).pages:
        ys: list[float] = []

        def visit(text: str, cm: list[float], tm: list[float], font: object, size: float,
                  ys: list[float] = ys) -> None:
            y = tm[5] * cm[3] + cm[5]
            if text.strip() and bottom + 1 < y < top - 1:
                ys.append(y)

        page.extract_text(visitor_text=visit)
        fills.append((top - min(ys)) / (top - bottom) if ys else 0.0)
    return fills


@pytest.mark.parametrize("name", SHIPPED)
def test_no_page_is_left_part_empty_before_the_last(name: str) -> None:
    """Keeping a figure question together never leaves a page a third empty: the figure is
    drawn smaller to stay, so every page but the last is at least 75 % filled."""
    paper = shipped_paper(name)
    for pset in paper.sets:
        fills = page_fills(pdf.question_paper_pdf(paper, pset.letter))
        short = [(n + 1, round(f * 100)) for n, f in enumerate(fills[:-1]) if f < MIN_FILL]
        assert not short, f"set {pset.letter}: pages (number, % filled) {short} of {len(fills)}"

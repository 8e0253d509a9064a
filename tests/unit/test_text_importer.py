"""The ``text`` importer: the seed, other layouts, and malformed or hostile input."""

from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.support import REPO

from quizgen.bank import load_bank
from quizgen.domain import SingleChoiceItem
from quizgen.errors import ImportError_, NotFoundError
from quizgen.importers import ImportResult, get_importer, importer_names

SEED = REPO / "banks" / "classical-mechanics" / "source" / "000_177a6ea2e813786c.txt"
SEED_BANK = REPO / "banks" / "classical-mechanics"
TEXT = Path(__file__).resolve().parent.parent / "fixtures" / "text"


def read(data: bytes, filename: str = "doc.txt") -> ImportResult:
    return get_importer("text").read(data, filename=filename)


def read_file(path: Path) -> ImportResult:
    return read(path.read_bytes(), path.name)


def choice(item: object) -> SingleChoiceItem:
    assert isinstance(item, SingleChoiceItem)
    return item


def keys(result: ImportResult) -> list[str]:
    return [chr(ord("a") + choice(i).correct_index()) for i in result.items]


def errors(result: ImportResult) -> list[str]:
    return [str(p) for p in result.problems if p.severity == "error"]


# ---------------------------------------------------------------- registry


def test_registry_knows_text_and_explains_unknown_formats() -> None:
    assert "text" in importer_names()
    assert get_importer("text").name == "text"
    with pytest.raises(NotFoundError, match="known formats: .*text"):
        get_importer("no-such-format")


# ---------------------------------------------------------------- the seed


def seed_answer_lines() -> list[tuple[int, str]]:
    """(line, letter) of every 'Ans:' line of the seed, read without the importer."""
    out = []
    for n, line in enumerate(SEED.read_text(encoding="utf-8").splitlines(), start=1):
        m = re.fullmatch(r"Ans:\s*([a-d])\s*", line)
        if m:
            out.append((n, m.group(1)))
    return out


def test_seed_gives_21_questions_with_the_seed_keys() -> None:
    result = read_file(SEED)
    assert errors(result) == []
    assert len(result.items) == 21
    assert keys(result) == [letter for _, letter in seed_answer_lines()]
    assert [i.source.position for i in result.items if i.source] == list(range(1, 22))
    labels = [i.source.label for i in result.items if i.source]
    assert labels[:8] == [str(n) for n in range(1, 9)]
    assert labels[8:] == [f"({n})" for n in [9, 10, 11, 12, 13, 13, 14, 15, 16, 17, 18, 19, 20]]
    assert len({i.id for i in result.items}) == 21  # the two questions 13 differ
    # each question starts before its answer line, in order
    lines = [i.source.line for i in result.items if i.source and i.source.line]
    ans_lines = [n for n, _ in seed_answer_lines()]
    assert all(q < a for q, a in zip(lines, ans_lines, strict=True))
    assert lines == sorted(lines)


def test_seed_matches_the_shipped_bank() -> None:
    bank = load_bank(SEED_BANK)
    shipped = [
        choice(i)
        for i in bank.items
        if i.source is not None and i.source.document.endswith("000_177a6ea2e813786c.txt")
    ]
    shipped.sort(key=lambda i: i.source.position if i.source and i.source.position else 0)
    imported = [choice(i) for i in read_file(SEED).items]
    assert len(shipped) == len(imported) == 21
    for mine, theirs in zip(imported, shipped, strict=True):
        assert mine.source is not None and theirs.source is not None
        assert mine.source.position == theirs.source.position
        assert mine.source.label == theirs.source.label
        assert len(mine.options) == len(theirs.options), theirs.id
        assert mine.correct_index() == theirs.correct_index(), theirs.id
        assert [o.fixed_position for o in mine.options] == [
            o.fixed_position for o in theirs.options
        ], theirs.id


def test_seed_text_is_cleaned() -> None:
    items = [choice(i) for i in read_file(SEED).items]
    q1, q4, q9, q13 = items[0], items[3], items[8], items[12]
    assert "\\qquad" not in q1.stem and "____" in q1.stem
    assert [o.text for o in q4.options][3] == "fourth"  # OCR "forth"
    assert q9.options[3].text == "All of these"  # "## (d) All of these"
    assert q9.options[3].fixed_position and not q9.options[0].fixed_position
    # bold answer marking removed from the key only; math kept
    assert "\\boldsymbol" not in q13.options[1].text and q13.options[1].text.startswith("$")
    assert all("---" not in i.stem for i in items)
    assert "(c )" not in " ".join(o.text for i in items for o in i.options)


def test_prose_before_the_questions_is_summarised() -> None:
    result = read_file(SEED)
    infos = [p for p in result.problems if p.severity == "info"]
    assert len(infos) == 1
    m = re.fullmatch(r"skipped (\d+) lines of prose \(lines 1–(\d+)\)", infos[0].message)
    assert m is not None
    assert int(m.group(1)) > 500
    assert int(m.group(2)) < 968  # the first question is on line 968


def test_reimport_gives_the_same_ids() -> None:
    a = read_file(SEED)
    b = read(SEED.read_bytes().replace(b"\n", b"\r\n"), SEED.name)
    assert [i.id for i in a.items] == [i.id for i in b.items]


# ---------------------------------------------------------------- other layouts


def test_key_section_at_the_end_and_repeated_numbers() -> None:
    result = read_file(TEXT / "key_at_end.md")
    assert errors(result) == []
    assert keys(result) == ["c", "c", "c", "b"]
    assert [i.source.label for i in result.items if i.source] == ["1", "2", "3", "3"]
    first = choice(result.items[0])
    assert "rebounds with" in " ".join(first.stem.split())
    assert "$$|\\Delta p| = ?$$" in first.stem
    assert [len(choice(i).options) for i in result.items] == [4, 4, 4, 3]
    assert choice(result.items[1]).options[3].fixed_position  # "All of the above"


def test_answer_lines_q_numbering_inline_options_and_explanations() -> None:
    result = read_file(TEXT / "answer_style.txt")
    assert errors(result) == []
    assert keys(result) == ["a", "b", "b", "b"]
    assert [i.source.label for i in result.items if i.source] == ["Q1", "Q2", "Q3", "Q4"]
    q1, q2, q3, q4 = (choice(i) for i in result.items)
    assert "only the angle $\\theta$ is free" in q1.explanation
    assert [o.text for o in q2.options] == [
        "$kx$",
        "$\\frac{1}{2}kx^2$",
        "$-\\frac{1}{2}kx^2$",
        "$\\frac{1}{2}m\\dot{x}^2$",
    ]
    assert q2.stem.endswith("$V =$ ____.")
    assert "prescribed angular velocity" in " ".join(q3.stem.split())
    assert q3.options[3].fixed_position  # "Both (a) and (c)"
    assert "fourth order" in q4.stem


def test_windows_1252_document_with_an_inline_key() -> None:
    result = read_file(TEXT / "cp1252_key.txt")
    assert errors(result) == []
    assert keys(result) == ["a", "b", "a"]
    assert [p.message for p in result.problems if p.severity == "warning"] == [
        "not valid UTF-8; read as Windows-1252"
    ]
    assert "25°" in result.items[2].stem
    assert [i.source.label for i in result.items if i.source] == [
        "Question 1",
        "Question 2",
        "Question 3",
    ]


def test_inline_answer_and_key_must_agree() -> None:
    doc = b"1. Pick one\n(a) x\n(b) y\nAns: a\n\nKey\n1. b\n"
    result = read(doc)
    assert result.items == []
    assert errors(result) == [
        "doc.txt:7: question 1: 2 answers given (a, b); a single-choice question needs exactly one"
    ]


def test_bold_option_is_taken_as_the_answer_with_a_warning() -> None:
    result = read(b"1. Pick one\n(a) x\n**(b) y**\n(c) z\n")
    assert keys(result) == ["b"]
    assert choice(result.items[0]).options[1].text == "y"
    assert any("took the bold option (b)" in p.message for p in result.problems)


def test_back_and_forth_is_not_changed() -> None:
    result = read(
        b"1. A pendulum swings back and forth. Its motion is\n(a) periodic\n(b) forth\nAns: a\n"
    )
    item = choice(result.items[0])
    assert "back and forth" in item.stem
    assert item.options[1].text == "fourth"  # a lone option word is the ordinal


# ---------------------------------------------------------------- malformed input


def test_malformed_blocks_are_reported_and_good_ones_kept() -> None:
    result = read_file(TEXT / "malformed.txt")
    assert [i.source.label for i in result.items if i.source] == ["1", "7"]
    assert [i.source.position for i in result.items if i.source] == [1, 7]
    assert result.skipped == 5
    assert errors(result) == [
        "malformed.txt:10: question 2: expected at least two options (a), (b), …; found 1",
        "malformed.txt:17: question 3: answer (e) names no option; the options are (a)–(c)",
        "malformed.txt:21: question 4: no answer: expected a line like 'Ans: c' after the "
        "options or an entry in an answer key",
        "malformed.txt:27: question 5: 2 answers given (b, c); a single-choice question needs "
        "exactly one",
        "malformed.txt:29: question 6: not a valid question: duplicate option text: 'same'",
    ]


def test_truncated_seed_keeps_the_complete_questions() -> None:
    text = SEED.read_text(encoding="utf-8")
    cut = text.index("(b) $\\ddot{\\boldsymbol{x}}")  # inside the options of question (20)
    result = read(text[:cut].encode(), "cut.txt")
    assert len(result.items) == 20
    assert keys(result) == [letter for _, letter in seed_answer_lines()][:20]
    assert len(errors(result)) == 1
    assert "question (20)" in errors(result)[0] and "found 1" in errors(result)[0]


def test_truncated_in_the_middle_of_a_utf8_character_still_reads() -> None:
    data = "1. Energy ∂\n(a) one\n(b) two\nAns: b\n2. Trunc ∂".encode()
    result = read(data[:-1])
    assert keys(result) == ["b"]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_binary_junk_is_refused(seed: int) -> None:
    junk = np.random.default_rng(seed).integers(0, 256, size=4096, dtype=np.uint8).tobytes()
    with pytest.raises(ImportError_, match="binary|neither UTF-8"):
        read(junk, "junk.bin")


def test_png_and_pdf_headers_are_refused() -> None:
    with pytest.raises(ImportError_):
        read(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(256)), "x.png")
    with pytest.raises(ImportError_):
        read(b"%PDF-1.7\n%\xe2\xe3\xcf\xd3\n" + bytes(range(32)) * 20, "x.pdf")


def test_empty_and_prose_only_documents() -> None:
    result = read(b"")
    assert result.items == [] and errors(result) == [
        "doc.txt:1: no questions found (expected numbered questions with options (a), (b), …)"
    ]
    prose = read(b"1. Introduction\nSome text.\n2. More text\n")
    assert prose.items == [] and len(errors(prose)) == 1


def test_huge_input_is_refused_quickly() -> None:
    start = time.perf_counter()
    with pytest.raises(ImportError_, match="larger than"):
        read(b"a" * (11 * 1024 * 1024))
    with pytest.raises(ImportError_, match="longer than"):
        read(b"1. " + b"x" * 30_000 + b"\n")
    assert time.perf_counter() - start < 5


def test_many_questions_import_fast() -> None:
    block = "{n}. Question number {n} about momentum?\n(a) yes\n(b) no\n(c) maybe\nAns: b\n\n"
    doc = "".join(block.format(n=n) for n in range(1, 2001)).encode()
    start = time.perf_counter()
    result = read(doc)
    assert len(result.items) == 2000 and errors(result) == []
    assert time.perf_counter() - start < 20


def test_multi_line_options_and_options_on_the_question_line() -> None:
    doc = (
        b"1. Which statement about a rolling disc is right?\n"
        b"(a) its constraint is holonomic\n"
        b"    because it can be integrated\n"
        b"(b) its constraint is non-holonomic:\n"
        b"    the rolling condition cannot be integrated\n"
        b"Ans: b\n"
        b"2. The unit of force is (a) N (b) J (c) W (d) Pa\n"
        b"Ans: a\n"
        b"3. Which of (a) and (b) in question 1 is right?\n"
        b"(a) (a)\n(b) (b)\nAns: b\n"
    )
    result = read(doc)
    assert errors(result) == []
    q1, q2, q3 = (choice(i) for i in result.items)
    assert q1.options[1].text == (
        "its constraint is non-holonomic: the rolling condition cannot be integrated"
    )
    assert q2.stem == "The unit of force is" and [o.text for o in q2.options] == [
        "N",
        "J",
        "W",
        "Pa",
    ]
    assert q3.stem == "Which of (a) and (b) in question 1 is right?"
    assert keys(result) == ["b", "a", "b"]


def test_markdown_bold_labels_and_escaped_numbers() -> None:
    doc = (
        b"**1.** Which law gives $F = ma$?\n\n- (a) Newton's first law\n- (b) Newton's second law\n"
        b"\n**Ans:** b\n\n2\\. Which is a vector?\n\n**(a)** speed\n**(b)** velocity\n\n"
        b"__Answer:__ (b)\n"
    )
    result = read(doc, "exam.md")
    assert errors(result) == []
    assert keys(result) == ["b", "b"]
    assert [o.text for o in choice(result.items[0]).options] == [
        "Newton's first law",
        "Newton's second law",
    ]
    assert choice(result.items[1]).stem == "Which is a vector?"


_PIECES = [
    "1.",
    "(9)",
    "Q3)",
    "(a)",
    "(b )",
    "c)",
    "D.",
    "Ans:",
    "Answer: (b)",
    "Answers:",
    "Key",
    "1-c",
    "2. b",
    "$",
    "$$",
    "\\qquad",
    "-----",
    "___",
    "**",
    "__",
    "##",
    "\\boldsymbol{",
    "}",
    "{",
    "All of these",
    "forth",
    "and",
    "\n",
    "\n\n",
    " ",
    "   ",
    "\t",
    "x",
    "é",
    "∂",
]


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.lists(st.tuples(st.sampled_from(_PIECES), st.integers(1, 400)), min_size=1, max_size=30))
def test_hostile_token_soup_never_crashes_or_hangs(parts: list[tuple[str, int]]) -> None:
    """Repeated regex-significant pieces (long space runs, '$', key-like lines): linear time."""
    doc = "".join(piece * count for piece, count in parts).encode()
    start = time.perf_counter()
    result = read(doc)
    assert time.perf_counter() - start < 20  # linear-time guard (the old regex took minutes)
    for item in result.items:
        assert choice(item).correct_index() >= 0
    assert all(p.severity in ("error", "warning", "info") for p in result.problems)


def test_bold_key_inside_the_option_is_unmarked_only_when_it_is_the_key() -> None:
    marked_key = read(b"1. Pick\n(a) x\n(b) **y**\nAns: b\n")
    assert [o.text for o in choice(marked_key.items[0]).options] == ["x", "y"]
    inferred = read(b"1. Pick\n(a) x\n(b) **y**\n")
    assert keys(inferred) == ["b"] and choice(inferred.items[0]).options[1].text == "y"
    emphasis = read(b"1. Pick\n(a) **not** x\n(b) y\nAns: b\n")  # bold that is not the key
    assert choice(emphasis.items[0]).options[0].text == "**not** x"


def test_two_bold_words_are_not_one_bold_option() -> None:
    result = read(b"1. Pick\n(a) **a** and **b**\n(b) y\nAns: b\n")
    assert choice(result.items[0]).options[0].text == "**a** and **b**"

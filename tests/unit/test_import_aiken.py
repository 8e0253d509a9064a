"""Aiken import: Moodle's rules and error reports."""

from __future__ import annotations

from quizgen.domain import SingleChoiceItem
from quizgen.importers.registry import get_importer

TEXT = """What is 2 + 2?
A. 3
B) 4
C. 5 & <b>
ANSWER: B

One option only
A. lonely
ANSWER: A

A. option without question
ANSWER: A

Price of \\(x\\) in $?
A) 1
B) 2
ANSWER: C

No answer line
A. x
B. y
"""


def test_good_questions_and_errors() -> None:
    r = get_importer("aiken").read(TEXT.replace("\n", "\r\n").encode(), filename="a.txt")
    (item,) = r.items
    assert isinstance(item, SingleChoiceItem)
    assert item.stem == "What is 2 + 2?" and item.correct_index() == 1
    assert [o.text for o in item.options] == ["3", "4", "5 & <b>"]
    lines = sorted(p.location.line for p in r.problems)
    assert lines == [7, 11, 12, 17, 19] and r.skipped == 5


def test_math_and_dollar_are_kept() -> None:
    r = get_importer("aiken").read(b"Price of \\(x\\) in $?\nA) 1\nB) 2\nANSWER: B\n", filename="a.txt")
    (item,) = r.items
    assert item.stem == "Price of $x$ in \\$?"

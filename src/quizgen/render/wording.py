"""Instructions a printed paper adds to its questions, derived from what the questions are.

The PDF and the HTML preview share these so that a hint never repeats what a stem already
says, and the answer sheet never tells a candidate to do something a question does not ask.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from quizgen.domain import (
    Item,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)

SELECT_ALL = "Select all that apply."
_SAYS_SELECT_ALL = re.compile(r"\bselect\s+(?:all|every)\b[^.?!]*\b(?:apply|true|correct)\b",
                              re.IGNORECASE)


def choice_hint(item: Item) -> str:
    """The hint printed under a multiple-answer stem, or "" when the stem already asks it."""
    if not isinstance(item, MultipleChoiceItem):
        return ""
    return "" if _SAYS_SELECT_ALL.search(item.stem) else SELECT_ALL


def answer_sheet_notes(items: Sequence[Item]) -> list[str]:
    """The answer sheet's instructions for the kinds of question on it, one sentence each."""
    single = any(isinstance(i, SingleChoiceItem | TrueFalseItem) for i in items)
    multiple = any(isinstance(i, MultipleChoiceItem) for i in items)
    written = any(isinstance(i, NumericItem | ShortAnswerItem | MatchingItem) for i in items)
    notes = ["Write your roll number in the boxes and fill the matching bubble in each column."]
    if single:
        notes.append("Fill exactly one bubble for a question with one correct option"
                     + (" (T = true, F = false)." if any(isinstance(i, TrueFalseItem)
                                                         for i in items) else "."))
    if multiple:
        notes.append("For a question marked \u201call that apply\u201d fill every bubble you "
                     "choose.")
    if written:
        notes.append("Write a numerical or short answer in its box, with the unit where one "
                     "is asked.")
    notes.append("Use a dark pen and fill bubbles completely; do not tick or cross. "
                 "Leave a question blank to skip it.")
    return notes


def answer_sheet_tag(item: Item) -> str:
    """A short note beside a question's row on the answer sheet ("" for most questions)."""
    return "all that apply" if isinstance(item, MultipleChoiceItem) else ""


__all__ = ["SELECT_ALL", "answer_sheet_notes", "answer_sheet_tag", "choice_hint"]

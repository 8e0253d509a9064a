"""Exam copies built from the shipped bank's items, for the answer-sheet and scanner tests.

A copy takes every kind of answer the sheet knows: single and multiple choice (and true/false),
numeric digit grids, matching and hand-marked questions, in an order drawn from the seed.
"""

from __future__ import annotations

import math
from decimal import Decimal

import numpy as np

from quizgen.domain import (
    EssayItem,
    Item,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.exam.manifest import (
    CopyOption,
    CopyQuestion,
    ExamCopy,
    ExamManifest,
    MatchRow,
    NumericKey,
)
from tests.fixtures.shipped_items import bank_items

LETTERS = "ABCDEFGHIJKLMNOPQRSTUVWXYZ"
PAPER_ID = "cm-endterm-2026"
TITLE = "Classical Mechanics \u2014 End-term test"


def _numeric_key(value: float, sig: int = 3) -> NumericKey:
    if value == 0:
        return NumericKey(value="0", lower="0", upper="0", sign=False, int_digits=1,
                          frac_digits=2)
    exp = math.floor(math.log10(abs(value)))
    frac = min(3, max(0, sig - 1 - exp))
    q = Decimal(repr(value)).quantize(Decimal(1).scaleb(-frac)) if frac else \
        Decimal(round(value))
    int_digits = max(1, len(str(int(abs(q)))))
    if int_digits + frac > 6:  # too big for a grid: the fixture asks for the leading digits
        q = Decimal(str(q)[:6].rstrip("."))
        frac = max(0, -q.as_tuple().exponent)  # type: ignore[operator]
        int_digits = max(1, len(str(int(abs(q)))))
    return NumericKey(value=str(q), lower=str(q), upper=str(q), sign=value < 0,
                      int_digits=int_digits + (int_digits + frac < 6), frac_digits=frac)


def question_of(item: Item, number: int, rng: np.random.Generator) -> CopyQuestion:
    base = {"number": number, "item_id": item.id, "marks": item.marks,
            "penalty": item.negative_marks}
    if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
        order = rng.permutation(len(item.options))
        opts = tuple(CopyOption(label=LETTERS[k], option_id=str(int(i) + 1),
                                fraction=item.options[int(i)].fraction or
                                (100.0 if item.options[int(i)].correct else 0.0))
                     for k, i in enumerate(order))
        kind = "single" if isinstance(item, SingleChoiceItem) else "multiple"
        return CopyQuestion(**base, kind=kind, options=opts)
    if isinstance(item, TrueFalseItem):
        opts = (CopyOption(label="T", option_id="true", fraction=100.0 * item.answer.value),
                CopyOption(label="F", option_id="false", fraction=100.0 * (not item.answer.value)))
        return CopyQuestion(**base, kind="single", options=opts)
    if isinstance(item, NumericItem):
        return CopyQuestion(**base, kind="numeric", numeric=_numeric_key(item.answer.value))
    if isinstance(item, MatchingItem):
        answers = [p.match for p in item.answer.pairs] + list(item.answer.distractors)
        order = [answers[int(i)] for i in rng.permutation(len(answers))]
        labels = tuple(LETTERS[k] for k in range(len(order)))
        rows = tuple(MatchRow(prompt=p.prompt, labels=labels, key=LETTERS[order.index(p.match)])
                     for p in item.answer.pairs)
        return CopyQuestion(**base, kind="matching", matching=rows)
    assert isinstance(item, EssayItem | ShortAnswerItem)
    return CopyQuestion(**base, kind="hand", hand_max=max(1, math.ceil(item.marks)))


def _pool() -> dict[str, list[Item]]:
    pool: dict[str, list[Item]] = {}
    for it in bank_items():
        pool.setdefault(type(it).__name__, []).append(it)
    return pool


def sample_copy(seed: int, *, n_questions: int = 24, anonymous: bool = False,
                copy_id: str | None = None) -> ExamCopy:
    """A copy mixing every answer kind the shipped bank has (choice questions most)."""
    rng = np.random.default_rng(seed)
    pool = _pool()
    kinds = ["SingleChoiceItem"] * 12 + ["MultipleChoiceItem"] * 3 + ["TrueFalseItem"] * 2 + \
        ["NumericItem"] * 3 + ["MatchingItem"] * 2 + ["EssayItem", "ShortAnswerItem"]
    picked: list[Item] = []
    for k in range(n_questions):
        name = kinds[k % len(kinds)]
        items = pool.get(name) or pool["SingleChoiceItem"]
        picked.append(items[int(rng.integers(len(items)))])
    order = rng.permutation(len(picked))
    questions = tuple(question_of(picked[int(i)], n + 1, rng) for n, i in enumerate(order))
    cid = copy_id or f"c{seed:04d}"
    if anonymous:
        return ExamCopy(copy_id=cid, seed=seed, questions=questions)
    return ExamCopy(copy_id=cid, student_id=f"S{1000 + seed}", student_name=f"Student {seed}",
                    seed=seed, questions=questions)


def sample_manifest(n_copies: int = 3, *, anonymous_every: int = 3) -> ExamManifest:
    from quizgen.sheets.layout import layout_copy

    copies = []
    for k in range(n_copies):
        c = sample_copy(k, anonymous=(k % anonymous_every == anonymous_every - 1))
        pages = len(layout_copy(PAPER_ID, TITLE, c).pages)
        copies.append(c.model_copy(update={"sheet_pages": pages}))
    return ExamManifest(paper_id=PAPER_ID, title=TITLE, spec_seed=1, copies=tuple(copies))

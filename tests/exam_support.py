"""Exam manifests built from real papers (shipped bank + generators) for marking and analysis tests.

Each set of an assembled paper becomes one copy per student assigned to it; keys, fractions,
numeric intervals and matching rows are taken from the printed items the way the item model
defines them, so a test can compare marking with an independent reading of the item.
"""

from __future__ import annotations

from decimal import Decimal
from functools import cache
from pathlib import Path
from typing import Any

from quizgen.assemble import LETTERS, Paper, Question, assemble
from quizgen.domain import (
    EssayItem,
    Item,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
    item_content_hash,
)
from quizgen.exam.manifest import (
    CopyOption,
    CopyQuestion,
    ExamCopy,
    ExamManifest,
    MatchRow,
    NumericKey,
)
from quizgen.papers.spec import PaperSpec

REPO = Path(__file__).resolve().parent.parent
BANK = "classical-mechanics"


@cache
def shipped_items() -> tuple[Item, ...]:
    from quizgen.bank.files import load_bank

    return tuple(load_bank(REPO / "banks" / BANK).items)


def mixed_spec(sets: int = 4, seed: int = 11, **extra: Any) -> PaperSpec:
    """Every answer kind: single, true/false, multiple, numeric, matching, hand, generated."""
    sections = [
        {"bank": BANK, "types": ["single_choice"], "count": 6, "marks": 2},
        {"bank": BANK, "types": ["true_false"], "count": 2, "marks": 1},
        {"bank": BANK, "types": ["multiple_choice"], "count": 2, "marks": 3},
        {"bank": BANK, "types": ["numeric"], "count": 2, "marks": 2},
        {"bank": BANK, "types": ["matching"], "count": 1, "marks": 4},
        {"bank": BANK, "types": ["essay"], "count": 1, "marks": 5},
        {"generator": "atwood.acceleration", "count": 1, "marks": 2},
    ]
    data: dict[str, Any] = {"title": "Mechanics test", "sets": sets, "seed": seed,
                            "vary": "variants", "negative_marking": {"fraction": 0.25},
                            "sections": sections}
    data.update(extra)
    return PaperSpec.model_validate(data)


def mixed_paper(sets: int = 4, seed: int = 11, **extra: Any) -> Paper:
    return assemble(mixed_spec(sets, seed, **extra), {BANK: list(shipped_items())})


def _dec(x: float) -> Decimal:
    return Decimal(repr(x))


def numeric_interval(item: NumericItem) -> tuple[Decimal, Decimal]:
    a = item.answer
    v = _dec(a.value)
    tol = Decimal(0)
    if a.tolerance_abs:
        tol = _dec(a.tolerance_abs)
    if a.tolerance_rel:
        tol = max(tol, _dec(a.tolerance_rel) * abs(v))
    return v - tol, v + tol


def copy_question(q: Question) -> CopyQuestion:
    item, src = q.item, q.source
    common: dict[str, Any] = {
        "number": q.number, "item_id": src.id, "marks": q.marks, "penalty": q.negative_marks,
        "bank": None if src.variant else BANK,
        "version": None if src.variant else item_content_hash(src),
        "generator": src.variant.generator if src.variant else None,
        "variant_seed": src.variant.seed if src.variant else None,
        "variant_id": src.variant.variant_id if src.variant else None,
        "stem": item.stem, "answer_text": q.key_value or None,
        "solution": item.explanation or None,
    }
    if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
        perm = q.permutation or tuple(range(len(item.options)))
        src_opts = getattr(src, "options", item.options)
        fr = (item.fractions() if isinstance(item, MultipleChoiceItem) else
              [100.0 if o.correct else (o.fraction or 0.0) for o in item.options])
        opts = tuple(
            CopyOption(label=LETTERS[k].upper(),
                       option_id=src_opts[perm[k]].id or str(perm[k] + 1),
                       fraction=fr[k], misconception=o.misconception, text=o.text)
            for k, o in enumerate(item.options))
        kind = "multiple" if isinstance(item, MultipleChoiceItem) else "single"
        return CopyQuestion(kind=kind, options=opts, **common)
    if isinstance(item, TrueFalseItem):
        opts = (CopyOption(label="A", option_id="true", text="True",
                           fraction=100.0 if item.answer.value else 0.0),
                CopyOption(label="B", option_id="false", text="False",
                           fraction=0.0 if item.answer.value else 100.0))
        return CopyQuestion(kind="single", options=opts, **common)
    if isinstance(item, NumericItem):
        lo, hi = numeric_interval(item)
        key = NumericKey(value=format(_dec(item.answer.value), "f"), lower=format(lo, "f"),
                         upper=format(hi, "f"), sign=item.answer.value < 0 or lo < 0,
                         int_digits=4, frac_digits=4)
        return CopyQuestion(kind="numeric", numeric=key, **common)
    if isinstance(item, MatchingItem):
        n_matches = len(q.match_order) or len(item.answer.pairs)
        labels = tuple(LETTERS[k].upper() for k in range(n_matches))
        keys = [part.split("-")[1].strip().upper() for part in q.key.split(",")]
        rows = tuple(MatchRow(prompt=p.prompt, labels=labels, key=keys[k])
                     for k, p in enumerate(item.answer.pairs))
        return CopyQuestion(kind="matching", matching=rows, **common)
    assert isinstance(item, EssayItem | ShortAnswerItem)
    return CopyQuestion(kind="hand", hand_max=int(q.marks), **common)


def manifest_from_paper(paper: Paper, students: int | None = None,
                        paper_id: str = "P-TEST") -> ExamManifest:
    """One copy per student (round-robin over the sets), ``S001``… with names."""
    n = students if students is not None else len(paper.sets)
    copies = []
    for k in range(n):
        pset = paper.sets[k % len(paper.sets)]
        copies.append(ExamCopy(
            copy_id=f"C{k + 1:04d}", student_id=f"S{k + 1:03d}",
            student_name=f"Student {k + 1}", set_letter=pset.letter, seed=k,
            extra={"section": "L1", "email": f"s{k + 1}@example.edu"},
            questions=tuple(copy_question(q) for q in pset.questions)))
    return ExamManifest(paper_id=paper_id, title=paper.spec.title, spec_seed=paper.spec.seed,
                        copies=tuple(copies))

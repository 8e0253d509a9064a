"""Individual copies of a paper: who gets which copy, its seed, and what its manifest says.

Pure: no files, no rendering. A copy is named by its *key* — the student's id, or
``copy-N`` for the N-th anonymous copy — and everything about it derives from
(spec seed, key) alone: its seed (question order, option order, generator variants) and its
copy id. So a lost paper is rebuilt exactly from the spec and the student's id, and adding
a student to the roster changes no other student's paper.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from decimal import Decimal, localcontext
from typing import Any

from quizgen.assemble import LETTERS, PaperSet, Question
from quizgen.domain import (
    Item,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    SingleChoiceItem,
    TrueFalseItem,
    canonical_json,
    item_content_hash,
)
from quizgen.domain.items import NumericAnswer
from quizgen.errors import AssemblyError
from quizgen.exam.manifest import (
    CopyOption,
    CopyQuestion,
    ExamCopy,
    MatchRow,
    NumericKey,
)
from quizgen.papers.spec import PaperSpec
from quizgen.symbolic.numeric import shown_sig

_CROCKFORD = "0123456789ABCDEFGHJKMNPQRSTVWXYZ"
COPY_ID_CHARS = 8  # 40 bits: a collision among 5,000 copies has odds of about 1 in 90,000
MAX_GRID_COLUMNS = 9  # digit columns a numeric answer may take on the sheet (else by hand)
_SPEC_LAYOUT_ONLY = ("roster", "copies", "answer_sheets", "duplex")


@dataclass(frozen=True)
class CopyPlan:
    """One individual paper to print: its id, seed and (for a roster) its student."""

    copy_id: str
    key: str
    seed: int
    position: int  # 0-based place in the roster (print order)
    student_id: str | None = None
    student_name: str | None = None
    extra: tuple[tuple[str, str], ...] = ()


def _digest(*parts: object) -> bytes:
    return hashlib.sha256("\x00".join(str(p) for p in parts).encode("utf-8")).digest()


def copy_seed(spec_seed: int, key: str) -> int:
    """The seed of the copy named ``key`` (a student id or ``copy-N``)."""
    return int.from_bytes(_digest("quizgen-copy-seed/1", spec_seed, key)[:8], "big") % (2**62)


def copy_id(spec_seed: int, key: str) -> str:
    """A short, printable id for the copy (Crockford base 32, no I, L, O or U)."""
    n = int.from_bytes(_digest("quizgen-copy-id/1", spec_seed, key)[:5], "big")
    return "".join(_CROCKFORD[(n >> (5 * i)) & 31] for i in reversed(range(COPY_ID_CHARS)))


def paper_id(spec: PaperSpec) -> str:
    """The paper's id, printed on every page: a hash of the spec without its roster and
    print layout, so adding a student or printing sheets apart keeps every copy's pages."""
    data = spec.model_dump(mode="json", exclude=set(_SPEC_LAYOUT_ONLY))
    return hashlib.sha256(canonical_json(data).encode("utf-8")).hexdigest()[:12]


def plan_copies(spec: PaperSpec) -> list[CopyPlan]:
    """Every copy of an individual paper, in print order (roster order, or 1…N)."""
    if isinstance(spec.roster, str):
        raise AssemblyError("the roster file has not been read (load the spec with load_spec)")
    plans: list[CopyPlan] = []
    if spec.roster is not None:
        for n, st in enumerate(spec.roster):
            plans.append(CopyPlan(copy_id(spec.seed, st.id), st.id, copy_seed(spec.seed, st.id),
                                  n, st.id, st.name, tuple(st.extra.items())))
    elif spec.copies is not None:
        for n in range(spec.copies):
            key = f"copy-{n + 1}"
            plans.append(CopyPlan(copy_id(spec.seed, key), key, copy_seed(spec.seed, key), n))
    else:
        raise AssemblyError("the spec names no roster and no number of copies")
    seen: dict[str, str] = {}
    for p in plans:
        if p.copy_id in seen:
            raise AssemblyError(f"students {seen[p.copy_id]!r} and {p.key!r} would get the same "
                                f"copy id {p.copy_id}; change the paper's seed")
        seen[p.copy_id] = p.key
    return plans


# --- what the manifest says about each question ----------------------------------------------


def _option_id(item: Item, source_index: int) -> str:
    options = getattr(item, "options", None) or []
    oid = options[source_index].id if source_index < len(options) else ""
    return oid or str(source_index + 1)


def _choice_options(q: Question) -> tuple[CopyOption, ...]:
    item = q.item
    assert isinstance(item, SingleChoiceItem | MultipleChoiceItem)
    perm = q.permutation or tuple(range(len(item.options)))
    if isinstance(item, MultipleChoiceItem):
        fractions = item.fractions()
    else:
        fractions = [100.0 if o.correct else float(o.fraction or 0.0) for o in item.options]
    return tuple(
        CopyOption(label=LETTERS[k].upper(), option_id=_option_id(q.source, perm[k]),
                   fraction=float(fractions[k]), misconception=opt.misconception, text=opt.text)
        for k, opt in enumerate(item.options)
    )


def _dec(x: float) -> Decimal:
    return Decimal(repr(float(x)))


def _text(d: Decimal) -> str:
    text = format(d.normalize(), "f")
    return "0" if text in ("-0", "0") else text


def exact_bounds(answer: NumericAnswer) -> tuple[Decimal, Decimal, Decimal]:
    """(key, lower, upper) in exact decimal from the figures the item states: the key ± the
    larger of its absolute and relative tolerances (no outward rounding)."""
    with localcontext() as ctx:
        ctx.prec = 60
        key = _dec(answer.value)
        tol = _dec(answer.tolerance_abs) if answer.tolerance_abs else Decimal(0)
        if answer.tolerance_rel:
            tol = max(tol, _dec(answer.tolerance_rel) * abs(key))
        return key, key - tol, key + tol


def numeric_key(answer: NumericAnswer) -> NumericKey | None:
    """The key and the digit grid a sheet needs for it: integer digits for the largest
    accepted magnitude, decimals for the figures the key is shown with (more where that
    precision could not hit the accepted interval). None when the grid would need more than
    :data:`MAX_GRID_COLUMNS` columns (such an answer is marked by hand)."""
    key, lower, upper = exact_bounds(answer)
    halfwidth = float(upper - key)
    sig = shown_sig(answer.value, answer.sig_figs, halfwidth)
    exponent = key.adjusted() if key != 0 else 0
    frac = max(0, sig - 1 - exponent)
    if halfwidth == 0:
        frac = max(frac, -key.normalize().as_tuple().exponent)  # type: ignore[operator]
    while frac < MAX_GRID_COLUMNS and not lower <= round(key, frac) <= upper:
        frac += 1
    biggest = max(abs(lower), abs(upper))
    int_digits = max(1, len(str(int(biggest))))
    if int_digits + frac > MAX_GRID_COLUMNS:
        return None
    return NumericKey(value=_text(key), lower=_text(lower), upper=_text(upper),
                      sign=lower < 0, int_digits=int_digits, frac_digits=frac)


def copy_question(q: Question, bank: str | None = None) -> CopyQuestion:
    """A printed question as the manifest records it: identity, marks, penalty and key,
    option labels as this copy prints them."""
    src = q.source
    v = src.variant
    base: dict[str, Any] = {
        "number": q.number, "item_id": src.id, "bank": None if v is not None else bank,
        "version": item_content_hash(src), "marks": q.marks, "penalty": q.negative_marks,
        # as printed on this copy (option letters resolved), for feedback to the student
        "stem": q.item.stem, "answer_text": q.key_value or None,
        "solution": q.item.explanation or None,
    }
    if v is not None:
        base.update(generator=v.generator, variant_seed=v.seed, variant_id=v.variant_id,
                    variant_index=v.index)
    item = q.item
    if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
        kind = "multiple" if isinstance(item, MultipleChoiceItem) else "single"
        return CopyQuestion(kind=kind, options=_choice_options(q), **base)
    if isinstance(item, TrueFalseItem):
        right = 0 if item.answer.value else 1
        options = tuple(CopyOption(label=LETTERS[k].upper(), option_id=word.lower(),
                                   fraction=100.0 if k == right else 0.0, text=word)
                        for k, word in enumerate(("True", "False")))
        return CopyQuestion(kind="single", options=options, **base)
    if isinstance(item, NumericItem):
        key = numeric_key(item.answer)
        if key is not None:
            return CopyQuestion(kind="numeric", numeric=key, **base)
    if isinstance(item, MatchingItem):
        n = len(item.answer.pairs) + len(item.answer.distractors)
        order = q.match_order or tuple(range(n))
        shown_at = {src_index: k for k, src_index in enumerate(order)}
        labels = tuple(LETTERS[k].upper() for k in range(n))
        rows = tuple(MatchRow(prompt=p.prompt, labels=labels, key=LETTERS[shown_at[i]].upper())
                     for i, p in enumerate(item.answer.pairs))
        return CopyQuestion(kind="matching", matching=rows, **base)
    return CopyQuestion(kind="hand", hand_max=max(1, math.ceil(q.marks)), **base)


def exam_copy(plan: CopyPlan, pset: PaperSet, bank_of: dict[str, str] | None = None, *,
              sheet_pages: int = 1, paper_pages: int | None = None) -> ExamCopy:
    """The manifest's record of one copy."""
    bank_of = bank_of or {}
    return ExamCopy(
        copy_id=plan.copy_id, student_id=plan.student_id, student_name=plan.student_name,
        extra=dict(plan.extra), seed=plan.seed,
        questions=tuple(copy_question(q, bank_of.get(q.source.id)) for q in pset.questions),
        sheet_pages=sheet_pages, paper_pages=paper_pages,
    )

"""Marking: responses scored against a manifest's keys, with every unmarkable answer reported.

Pure: no files, no database. The rules agree with how the exported LMS packages score the same
items (``tests/qti_scoring.py`` checks both against the item model):

* **single** — the chosen option's ``fraction`` of the marks: the key is 100 %, a wrong
  option with its own (negative) credit gets that, any other wrong option loses the question's
  ``penalty``. A blank row scores 0.
* **multiple** — the sum of the chosen options' fractions (wrong options carry negative
  shares), kept between ``-penalty`` and the question's marks: with no penalty a wrong pick can
  cost no more than the question (LMS behaviour), with one it may go down to ``-penalty``.
* **numeric** — full marks when the decimal read lies in ``[lower, upper]``, compared as exact
  decimals (no binary rounding at the bounds); otherwise ``-penalty``.
* **matching** — each row earns ``marks / rows`` when its letter is the row's key.
* **hand** — the marker's score, between 0 and the question's marks.

A response whose status is ``review`` or ``missing``, or that cannot be read against the key
(a letter the question does not print, two marks in a single-answer row, a number that is not
a decimal), is never guessed: it scores nothing, the copy's total is *provisional*, and the
question is listed in :attr:`MarkingReport.pending`.

Key corrections (:class:`KeyFix`) are applied at marking time, so re-marking after a wrong key
is the same call with the fixes added: the manifest and the responses stay as they were.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from decimal import Decimal, InvalidOperation
from fractions import Fraction
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from quizgen.errors import ValidationError
from quizgen.exam.manifest import CopyQuestion, ExamCopy, ExamManifest
from quizgen.exam.responses import CopyResponses, QuestionResponse, ResponseSet

MarkStatus = Literal["marked", "blank", "pending", "void", "dropped"]
CopyStatus = Literal["complete", "provisional", "absent"]
Correctness = Literal["yes", "no", "partial", ""]


class KeyFix(BaseModel):
    """A correction of one item's key, applied to every copy that printed the item.

    Options are named as the item stores them (``option_id`` in the manifest: the option's id
    or its 1-based position), never by a copy's letter: each copy prints other letters.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    item: str = Field(description="Item id the fix applies to.")
    variant: str | None = Field(default=None, description="Only this variant id of the item.")
    key: list[str] = Field(default_factory=list,
                           description="The correct options, replacing the printed key.")
    accept: list[str] = Field(default_factory=list,
                              description="Options that also earn full marks.")
    lower: str | None = Field(default=None, description="Numeric: new lowest accepted answer.")
    upper: str | None = Field(default=None, description="Numeric: new highest accepted answer.")
    marks: float | None = Field(default=None, ge=0, description="New marks for the question.")
    void: bool = Field(default=False, description="Everyone gets the question's marks.")
    drop: bool = Field(default=False, description="The question counts for nobody.")
    note: str = ""

    @model_validator(mode="after")
    def _something(self) -> KeyFix:
        if not (self.key or self.accept or self.lower or self.upper or self.marks is not None
                or self.void or self.drop):
            raise ValueError(f"key fix for {self.item!r} changes nothing")
        if self.void and self.drop:
            raise ValueError(f"key fix for {self.item!r}: 'void' and 'drop' exclude each other")
        for bound in (self.lower, self.upper):
            if bound is not None and _decimal(bound) is None:
                raise ValueError(f"key fix for {self.item!r}: {bound!r} is not a decimal")
        return self

    def matches(self, q: CopyQuestion) -> bool:
        return q.item_id == self.item and (self.variant is None or self.variant == q.variant_id)


class KeyFixes(BaseModel):
    """A key-fix file: ``fixes:`` a list of :class:`KeyFix`."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    fixes: list[KeyFix] = Field(default_factory=list)


@dataclass(frozen=True)
class QuestionMark:
    number: int
    item_id: str
    variant_id: str | None
    kind: str
    response: str  # as the student gave it: letters, a decimal, a score, row letters
    status: MarkStatus
    marks: float  # 0 for pending or dropped questions
    max_marks: float
    correct: Correctness
    reason: str = ""


@dataclass(frozen=True)
class CopyResult:
    copy_id: str
    student_id: str | None
    student_name: str | None
    status: CopyStatus
    total: float
    max_total: float
    questions: tuple[QuestionMark, ...]
    extra: dict[str, str] = field(default_factory=dict)

    @property
    def pending(self) -> list[QuestionMark]:
        return [q for q in self.questions if q.status == "pending"]


@dataclass(frozen=True)
class Pending:
    """An answer that was not marked, and why: settle it (review file) and mark again."""

    copy_id: str
    student_id: str | None
    number: int
    item_id: str
    reason: str


@dataclass(frozen=True)
class MarkingReport:
    paper_id: str
    results: tuple[CopyResult, ...]
    pending: tuple[Pending, ...]
    problems: tuple[str, ...]  # responses that match nothing in the manifest
    fixes_applied: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        return {
            "paper_id": self.paper_id,
            "copies": len(self.results),
            "complete": sum(r.status == "complete" for r in self.results),
            "provisional": sum(r.status == "provisional" for r in self.results),
            "absent": sum(r.status == "absent" for r in self.results),
            "results": [result_dict(r) for r in self.results],
            "pending": [p.__dict__ for p in self.pending],
            "problems": list(self.problems),
            "fixes_applied": list(self.fixes_applied),
        }


def result_dict(r: CopyResult) -> dict[str, Any]:
    return {
        "copy_id": r.copy_id, "student_id": r.student_id, "student_name": r.student_name,
        "status": r.status, "total": r.total, "max_total": r.max_total,
        "questions": [q.__dict__ for q in r.questions],
    }


# --- arithmetic ------------------------------------------------------------------------------


def _decimal(text: str) -> Decimal | None:
    t = text.strip().replace("\u2212", "-")
    if not t or len(t) > 64:
        return None
    try:
        d = Decimal(t)
    except InvalidOperation:
        return None
    return d if d.is_finite() else None


def _frac(x: float | Decimal | str) -> Fraction:
    """Exact value of a mark as written (``0.1`` is one tenth, not its binary neighbour)."""
    return Fraction(Decimal(repr(x)) if isinstance(x, float) else Decimal(x))


def _out(x: Fraction) -> float:
    return round(float(x), 6) + 0.0  # + 0.0: no "-0.0" in a results file


# --- one question ----------------------------------------------------------------------------


class _Unmarkable(Exception):
    pass


def _choice_response(q: CopyQuestion, r: QuestionResponse) -> list[int]:
    labels = [o.label.upper() for o in q.options]
    picked: list[int] = []
    for lab in r.labels:
        key = lab.strip().upper()
        if key not in labels:
            raise _Unmarkable(f"mark {lab!r} is not an option of this question "
                              f"(it prints {', '.join(o.label for o in q.options)})")
        k = labels.index(key)
        if k not in picked:
            picked.append(k)
    return picked


def _score(q: CopyQuestion, r: QuestionResponse) -> tuple[Fraction, bool]:
    """(marks, whether the response was blank) of a markable response."""
    m, pen = _frac(q.marks), _frac(q.penalty)
    if q.kind in ("single", "multiple"):
        picked = _choice_response(q, r)
        if not picked:
            return Fraction(0), True
        fr = [_frac(o.fraction) / 100 for o in q.options]
        if q.kind == "single":
            if len(picked) > 1:
                if r.status != "settled":
                    raise _Unmarkable(f"{len(picked)} marks in a single-answer row")
                return -pen, False  # the instructor settled it as given: not one answer
            f = fr[picked[0]]
            return (m * f if f != 0 else -pen), False
        raw = sum((m * fr[k] for k in picked), Fraction(0))
        return min(m, max(-pen, raw)), False
    if q.kind == "numeric":
        if r.value is None or not r.value.strip():
            return Fraction(0), True
        if q.numeric is None:
            raise _Unmarkable("the manifest has no numeric key for this question")
        x = _decimal(r.value)
        if x is None:
            raise _Unmarkable(f"{r.value!r} is not a decimal number")
        lo, hi = _decimal(q.numeric.lower), _decimal(q.numeric.upper)
        if lo is None or hi is None:
            raise _Unmarkable("the manifest's numeric key is not a decimal interval")
        return (m if lo <= x <= hi else -pen), False
    if q.kind == "matching":
        if not q.matching:
            raise _Unmarkable("the manifest has no matching key for this question")
        if not any(r.rows):
            return Fraction(0), True
        if len(r.rows) > len(q.matching):
            raise _Unmarkable(f"{len(r.rows)} rows read; the question has {len(q.matching)}")
        right = 0
        for row, got in zip(q.matching, r.rows, strict=False):
            if got is None:
                continue
            if got.strip().upper() not in [x.upper() for x in row.labels]:
                raise _Unmarkable(f"{got!r} is not offered on row {row.prompt!r}")
            right += got.strip().upper() == row.key.upper()
        return m * right / len(q.matching), False
    # hand-marked
    if r.score is None:
        return Fraction(0), True
    s = _frac(r.score)
    if s < 0 or s > m:
        raise _Unmarkable(f"marker's score {r.score:g} is outside 0–{q.marks:g}")
    return s, False


def _show(q: CopyQuestion, r: QuestionResponse | None) -> str:
    if r is None:
        return ""
    if q.kind in ("single", "multiple"):
        return ",".join(r.labels)
    if q.kind == "numeric":
        return r.value or ""
    if q.kind == "matching":
        return ",".join(x or "-" for x in r.rows) if any(r.rows) else ""
    return "" if r.score is None else f"{r.score:g}"


def _correctness(got: Fraction, m: Fraction) -> Correctness:
    if m == 0:
        return ""
    if got >= m:
        return "yes"
    return "no" if got <= 0 else "partial"


def fix_question(q: CopyQuestion, fix: KeyFix) -> CopyQuestion:
    """``q`` with a key fix applied (options by id or position; bounds; marks)."""
    update: dict[str, Any] = {}
    if fix.marks is not None:
        update["marks"] = fix.marks
    if fix.key or fix.accept:
        ids = [o.option_id for o in q.options]
        unknown = [x for x in [*fix.key, *fix.accept] if x not in ids]
        if unknown or q.kind not in ("single", "multiple"):
            raise ValidationError(
                f"key fix for item {fix.item}: "
                + (f"no option {unknown[0]!r} (options: {', '.join(ids)})" if unknown
                   else f"a {q.kind} question has no options to fix"))
        opts = list(q.options)
        if fix.key:
            share = 100.0 if q.kind == "single" else 100.0 / len(fix.key)
            wrong = 0.0 if q.kind == "single" else -share
            opts = [o.model_copy(update={"fraction": share if o.option_id in fix.key
                                         else o.fraction if o.fraction < 0 else wrong})
                    for o in opts]
        if fix.accept:
            opts = [o.model_copy(update={"fraction": 100.0}) if o.option_id in fix.accept
                    and q.kind == "single" else o for o in opts]
            if q.kind == "multiple":  # an accepted option no longer costs anything
                opts = [o.model_copy(update={"fraction": max(o.fraction, 0.0)})
                        if o.option_id in fix.accept else o for o in opts]
        update["options"] = tuple(opts)
    if fix.lower is not None or fix.upper is not None:
        if q.numeric is None:
            raise ValidationError(f"key fix for item {fix.item}: bounds on a {q.kind} question")
        update["numeric"] = q.numeric.model_copy(update={
            k: v for k, v in (("lower", fix.lower), ("upper", fix.upper)) if v is not None})
    return q.model_copy(update=update) if update else q


def _mark_question(q: CopyQuestion, r: QuestionResponse | None,
                   fix: KeyFix | None) -> QuestionMark:
    if fix is not None:
        q = fix_question(q, fix)
    m = _frac(q.marks)

    def out(status: MarkStatus, got: Fraction = Fraction(0), correct: Correctness = "",
            reason: str = "") -> QuestionMark:
        return QuestionMark(number=q.number, item_id=q.item_id, variant_id=q.variant_id,
                            kind=q.kind, response=_show(q, r), status=status, marks=_out(got),
                            max_marks=_out(m), correct=correct, reason=reason)

    if fix is not None and fix.drop:
        return out("dropped", reason=fix.note or "dropped by a key fix")
    if fix is not None and fix.void:
        return out("void", m, "yes", fix.note or "voided by a key fix: full marks for everyone")
    if r is None or r.status == "missing":
        return out("pending", reason=(r.reason if r is not None and r.reason else
                                      "no response recorded for this question"))
    if r.status == "review":
        return out("pending", reason=r.reason or "awaiting review")
    try:
        got, blank = _score(q, r)
    except _Unmarkable as exc:
        return out("pending", reason=str(exc))
    if blank or r.status == "blank":
        return out("blank", correct="no" if m else "")
    return out("marked", got, _correctness(got, m))


def mark_copy(copy: ExamCopy, responses: CopyResponses | None,
              fixes: Sequence[KeyFix] = ()) -> tuple[CopyResult, list[str]]:
    """One copy's marks, and the problems of its responses (numbers it does not print)."""
    problems: list[str] = []
    by_number: dict[int, QuestionResponse] = {}
    if responses is not None:
        numbers = {q.number for q in copy.questions}
        for r in responses.questions:
            if r.number not in numbers:
                problems.append(f"copy {copy.copy_id}: a response to question {r.number}, "
                                "which this copy does not print")
            elif r.number in by_number:
                problems.append(f"copy {copy.copy_id}: two responses to question {r.number}; "
                                "the first is kept")
            else:
                by_number[r.number] = r
    marks: list[QuestionMark] = []
    for q in copy.questions:
        fix = next((f for f in reversed(fixes) if f.matches(q)), None)
        marks.append(_mark_question(q, by_number.get(q.number), fix))
    total = sum((_frac(m.marks) for m in marks), Fraction(0))
    max_total = sum((_frac(m.max_marks) for m in marks if m.status != "dropped"), Fraction(0))
    status: CopyStatus = ("absent" if responses is None else
                          "provisional" if any(m.status == "pending" for m in marks) else
                          "complete")
    student = copy.student_id or (responses.student_id if responses is not None else None)
    return CopyResult(copy_id=copy.copy_id, student_id=student, student_name=copy.student_name,
                      status=status, total=_out(total) if responses is not None else 0.0,
                      max_total=_out(max_total), questions=tuple(marks),
                      extra=dict(copy.extra)), problems


def mark(manifest: ExamManifest, responses: ResponseSet,
         fixes: Iterable[KeyFix] = ()) -> MarkingReport:
    """Every copy of ``manifest`` marked from ``responses`` (copies nobody returned: absent)."""
    fix_list = list(fixes)
    problems: list[str] = []
    if responses.paper_id != manifest.paper_id:
        raise ValidationError(f"the responses are for paper {responses.paper_id!r}, "
                              f"the manifest is paper {manifest.paper_id!r}")
    by_copy: dict[str, CopyResponses] = {}
    known = {c.copy_id for c in manifest.copies}
    for cr in responses.copies:
        if cr.copy_id not in known:
            problems.append(f"responses for copy {cr.copy_id!r}, which the paper does not have")
        elif cr.copy_id in by_copy:
            problems.append(f"copy {cr.copy_id}: responses given twice; the first is kept")
        else:
            by_copy[cr.copy_id] = cr
    results: list[CopyResult] = []
    pending: list[Pending] = []
    used: set[int] = set()
    for copy in manifest.copies:
        result, probs = mark_copy(copy, by_copy.get(copy.copy_id), fix_list)
        problems += probs
        results.append(result)
        for k, f in enumerate(fix_list):
            if any(f.matches(q) for q in copy.questions):
                used.add(k)
        if result.status != "absent":
            pending += [Pending(copy.copy_id, result.student_id, q.number, q.item_id, q.reason)
                        for q in result.pending]
    for k, f in enumerate(fix_list):
        if k not in used:
            problems.append(f"key fix for item {f.item!r} matches no question of the paper")
    applied = tuple(f"{f.item}{'@' + f.variant if f.variant else ''}" for k, f in
                    enumerate(fix_list) if k in used)
    return MarkingReport(paper_id=manifest.paper_id, results=tuple(results),
                         pending=tuple(pending), problems=tuple(problems), fixes_applied=applied)


__all__ = [
    "CopyResult",
    "KeyFix",
    "KeyFixes",
    "MarkingReport",
    "Pending",
    "QuestionMark",
    "fix_question",
    "mark",
    "mark_copy",
]

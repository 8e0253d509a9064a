"""An instructor's answer for a review row, checked against the question. Pure.

Answers are written as the sheet shows them: ``B`` (one letter), ``A,C`` (all that apply),
``-3.25`` (a number), ``B,A,-,C`` (matching: one letter or ``-`` per line), ``4`` (a marker's
score), digits for a roll number, and ``blank`` (or ``-``) for no answer.

A review row (a line of ``review.csv``, an item of ``review.json`` or of
``POST /v1/papers/{id}/review``) is read by :func:`review_settlements`:

* ``question`` a number: that question's answer;
* ``question`` ``roll``: an anonymous copy's roll number;
* ``question`` ``*`` (or ``all``): several answers of the copy at once, ``1=B; 2=A,C; 5=blank``
  — a whole page or copy read from the paper, even one no scan of which could be read;
* ``question`` empty (an unreadable page's row, named by its ``source``): ``copy`` says whose
  page it is and ``answer`` either ``page N`` (the scan is that sheet page of the copy: it is
  read again with that copy's layout, or, if it cannot be, its questions are listed for review)
  or the page's answers as for ``*``; either way the page's row is closed.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from decimal import Decimal, InvalidOperation

from quizgen.errors import Location, Problem
from quizgen.exam.manifest import CopyQuestion, ExamCopy, ExamManifest
from quizgen.exam.responses import QuestionResponse

BLANK = {"blank", "-", "none", "(blank)"}


class SettleError(ValueError):
    """The answer does not fit the question (message says why)."""


def _labels(text: str) -> list[str]:
    parts = [p for p in re.split(r"[\s,;]+", text.strip()) if p]
    if len(parts) == 1 and len(parts[0]) > 1 and parts[0].isalpha():
        parts = list(parts[0])
    return [p.upper() for p in parts]


def settle(q: CopyQuestion, text: str) -> QuestionResponse:
    """The settled response ``text`` gives for question ``q``."""
    raw = text.strip()
    n = q.number
    if raw.lower() in BLANK and q.kind != "matching":
        return QuestionResponse(number=n, status="settled")
    if q.kind in ("single", "multiple"):
        offered = {o.label.upper(): o.label for o in q.options}
        got = _labels(raw)
        bad = [g for g in got if g not in offered]
        if bad:
            raise SettleError(f"question {n} has no option {', '.join(bad)} "
                              f"(options {', '.join(offered.values())})")
        if q.kind == "single" and len(got) > 1:
            raise SettleError(f"question {n} takes one answer, not {len(got)}")
        if len(set(got)) != len(got):
            raise SettleError(f"question {n}: an option is given twice")
        order = [o.label for o in q.options]
        labels = tuple(sorted((offered[g] for g in got), key=order.index))
        return QuestionResponse(number=n, status="settled", labels=labels)
    if q.kind == "numeric":
        try:
            value = Decimal(raw)
        except InvalidOperation:
            raise SettleError(f"question {n} takes a number, not {raw!r}") from None
        if not value.is_finite():
            raise SettleError(f"question {n} takes a finite number")
        return QuestionResponse(number=n, status="settled", value=format(value, "f"))
    if q.kind == "matching":
        if raw.lower() in BLANK - {"-"}:
            return QuestionResponse(number=n, status="settled",
                                    rows=tuple(None for _ in q.matching))
        parts = [p.strip() for p in raw.split(",")]
        if len(parts) != len(q.matching):
            raise SettleError(f"question {n} has {len(q.matching)} lines to match; the answer "
                              f"gives {len(parts)} (comma-separated, - for none)")
        rows: list[str | None] = []
        for k, (p, m) in enumerate(zip(parts, q.matching, strict=True), start=1):
            if p in ("", "-"):
                rows.append(None)
                continue
            offered = {lab.upper(): lab for lab in m.labels}
            if p.upper() not in offered:
                raise SettleError(f"question {n}, line {k}: no letter {p}")
            rows.append(offered[p.upper()])
        return QuestionResponse(number=n, status="settled", rows=tuple(rows))
    try:
        score = float(raw)
    except ValueError:
        raise SettleError(f"question {n} takes the marker's score, not {raw!r}") from None
    top = q.hand_max if q.hand_max is not None else q.marks
    if not 0 <= score <= top:
        raise SettleError(f"question {n}: a score between 0 and {top:g}")
    return QuestionResponse(number=n, status="settled", score=score)


def settle_roll(text: str) -> str | None:
    raw = text.strip()
    if raw.lower() in BLANK:
        return None
    if not raw.isdigit():
        raise SettleError(f"a roll number is digits, not {raw!r}")
    return raw


ALL = {"*", "all"}
_PAGE = re.compile(r"^(?:page\s*)?(\d+)$", re.IGNORECASE)
_PAIR = re.compile(r"^\s*(\d+)\s*[=:]\s*(.*?)\s*$", re.DOTALL)


@dataclass
class Settlements:
    """What review rows settle: answers by (copy, question), roll numbers by copy, unreadable
    pages placed on a copy's sheet page (by source), and unreadable pages' rows closed."""

    answers: dict[tuple[str, int], QuestionResponse] = field(default_factory=dict)
    rolls: dict[str, str | None] = field(default_factory=dict)
    pages: dict[str, tuple[str, int]] = field(default_factory=dict)
    closed: set[str] = field(default_factory=set)

    def __bool__(self) -> bool:
        return bool(self.answers or self.rolls or self.pages or self.closed)


def _question(copy: ExamCopy, text: str) -> CopyQuestion:
    q = next((q for q in copy.questions if str(q.number) == text.strip()), None)
    if q is None:
        raise SettleError(f"copy {copy.copy_id} has no question {text.strip()!r}")
    return q


def _many(copy: ExamCopy, text: str, out: Settlements) -> int:
    """``1=B; 2=A,C`` (``;`` or new lines between answers) into ``out``; how many."""
    parts = [p for p in re.split(r"[;\n]", text) if p.strip()]
    got: dict[tuple[str, int], QuestionResponse] = {}
    for part in parts:
        m = _PAIR.match(part)
        if m is None:
            raise SettleError(f"{part.strip()!r}: write each answer as QUESTION=ANSWER, "
                              "separated by ';' (e.g. 1=B; 2=A,C; 3=blank)")
        q = _question(copy, m.group(1))
        if (copy.copy_id, q.number) in got:
            raise SettleError(f"question {q.number} is answered twice")
        got[(copy.copy_id, q.number)] = settle(q, m.group(2))
    if not got:
        raise SettleError("no answers given (e.g. 1=B; 2=A,C; 3=blank)")
    out.answers.update(got)
    return len(got)


def review_settlements(manifest: ExamManifest,
                       rows: Iterable[tuple[Location, dict[str, str]]]
                       ) -> tuple[Settlements, list[Problem]]:
    """The settlements of review rows that have an answer (see the module docstring), and a
    problem for every row that cannot be used."""
    out = Settlements()
    problems: list[Problem] = []
    by_id = {c.copy_id: c for c in manifest.copies}
    for where, row in rows:
        answer = str(row.get("answer") or "")
        if not answer.strip():
            continue
        cid = str(row.get("copy") or "").strip()
        copy = by_id.get(cid)
        qtext = str(row.get("question") or "").strip()
        source = str(row.get("source") or "").strip()
        try:
            if copy is None:
                raise SettleError(f"no copy {cid!r} in the paper" if cid else
                                  "say whose page it is: fill in the copy")
            if qtext == "roll":
                out.rolls[copy.copy_id] = settle_roll(answer)
            elif qtext.isdigit():
                q = _question(copy, qtext)
                out.answers[(copy.copy_id, q.number)] = settle(q, answer)
            elif qtext.lower() in ALL:
                _many(copy, answer, out)
            elif qtext:
                raise SettleError(f"no question {qtext!r}")
            elif not source:
                raise SettleError("a page's row needs its source (FILE:PAGE) or a question")
            else:
                page = _PAGE.match(answer.strip())
                if page is not None:
                    n = int(page.group(1))
                    if not 1 <= n <= copy.sheet_pages:
                        raise SettleError(f"copy {copy.copy_id}'s sheet has "
                                          f"{copy.sheet_pages} page(s), not page {n}")
                    out.pages[source] = (copy.copy_id, n)
                else:
                    _many(copy, answer, out)
                out.closed.add(source)
        except SettleError as exc:
            problems.append(Problem(str(exc), where))
    return out, problems


__all__ = ["Settlements", "SettleError", "review_settlements", "settle", "settle_roll"]

"""An instructor's answer for a review row, checked against the question. Pure.

Answers are written as the sheet shows them: ``B`` (one letter), ``A,C`` (all that apply),
``-3.25`` (a number), ``B,A,-,C`` (matching: one letter or ``-`` per line), ``4`` (a marker's
score), digits for a roll number, and ``blank`` (or ``-``) for no answer.
"""

from __future__ import annotations

import re
from decimal import Decimal, InvalidOperation

from quizgen.exam.manifest import CopyQuestion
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


__all__ = ["SettleError", "settle", "settle_roll"]

"""What the marks on a question's rows say: its response, or why it needs review. Pure.

A question's rows come from the same :class:`~quizgen.sheets.layout.Block` objects the sheet
was printed from; ``states`` holds each row's bubble states (by row key, across the copy's
pages). Nothing unclear is ever turned into an answer: an unclear bubble, two marks where one
is asked, a gap inside a number send the question to review with the reason.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from quizgen.exam.manifest import CopyQuestion
from quizgen.exam.responses import QuestionResponse
from quizgen.scan.marks import MarkState
from quizgen.sheets.layout import Block, Row

RowStates = Mapping[str, Sequence[MarkState]]


class _Review(Exception):
    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


def _unclear(row: Row, states: Sequence[MarkState], what: str) -> None:
    odd = [b.label for b, s in zip(row.bubbles, states, strict=True) if s == "unclear"]
    if odd:
        raise _Review(f"unclear mark at {', '.join(odd)}{what}")


def _filled(row: Row, states: Sequence[MarkState]) -> list[str]:
    return [b.value for b, s in zip(row.bubbles, states, strict=True) if s == "filled"]


def _one(row: Row, states: Sequence[MarkState], what: str = "") -> str | None:
    _unclear(row, states, what)
    got = _filled(row, states)
    if len(got) > 1:
        labels = [b.label for b in row.bubbles if b.value in got]
        raise _Review(f"{len(got)} marks ({', '.join(labels)}) where one is asked{what}")
    return got[0] if got else None


def _digits(cols: Sequence[str | None], int_digits: int, what: str) -> tuple[str, str] | None:
    """(integer part, fraction part) of a digit grid's columns; None when all are blank."""
    if all(c is None for c in cols):
        return None
    ints, fracs = list(cols[:int_digits]), list(cols[int_digits:])
    while ints and ints[0] is None:
        ints.pop(0)
    while fracs and fracs[-1] is None:
        fracs.pop()
    if any(c is None for c in ints + fracs):
        raise _Review(f"a blank column inside the {what}")
    int_s = "".join(c for c in ints if c is not None).lstrip("0") or "0"
    return int_s, "".join(c for c in fracs if c is not None)


def roll_number(block: Block, states: RowStates) -> tuple[str | None, str | None]:
    """The roll number a grid spells (None when blank) and, when unclear, the reason."""
    try:
        cols = [_one(r, states[r.key], f" in roll-number column {k + 1}")
                for k, r in enumerate(block.rows)]
        while cols and cols[-1] is None:
            cols.pop()
        while cols and cols[0] is None:
            cols.pop(0)
        if any(c is None for c in cols):
            raise _Review("a blank column inside the roll number")
        return ("".join(c for c in cols if c is not None) or None), None
    except _Review as r:
        return None, r.reason


def read_question(q: CopyQuestion, blocks: Sequence[Block], states: RowStates,
                  missing: bool = False) -> QuestionResponse:
    """The response the question's rows give; ``missing`` when a page holding them is absent."""
    if missing:
        return QuestionResponse(number=q.number, status="missing",
                                reason="the sheet page holding this question was not scanned")
    rows = [r for b in blocks for r in b.rows]
    try:
        if q.kind in ("single", "multiple"):
            row = rows[0]
            st = states[row.key]
            if q.kind == "single":
                one = _one(row, st)
                labels: tuple[str, ...] = (one,) if one else ()
            else:
                _unclear(row, st, "")
                labels = tuple(_filled(row, st))
            return QuestionResponse(number=q.number, status="read" if labels else "blank",
                                    labels=labels)
        if q.kind == "numeric":
            block = blocks[0]
            sign = None
            digit_rows = list(block.rows)
            if block.sign:
                sign = _one(digit_rows[0], states[digit_rows[0].key], " (sign)")
                digit_rows = digit_rows[1:]
            cols = [_one(r, states[r.key], f" in digit column {k + 1}")
                    for k, r in enumerate(digit_rows)]
            parts = _digits(cols, block.int_digits, "number")
            if parts is None:
                if sign:
                    raise _Review("a sign with no digits")
                return QuestionResponse(number=q.number, status="blank")
            int_s, frac_s = parts
            value = ("-" if sign else "") + int_s + ("." + frac_s if frac_s else "")
            return QuestionResponse(number=q.number, status="read", value=value)
        if q.kind == "matching":
            letters = tuple(_one(r, states[r.key], f" on line {k + 1}")
                            for k, r in enumerate(rows))
            status = "blank" if all(x is None for x in letters) else "read"
            return QuestionResponse(number=q.number, status=status, rows=letters)
        # marked by hand: the marker's score bubbles (one row, or one digit column per place)
        if len(rows) == 1 and not blocks[0].int_digits:
            score = _one(rows[0], states[rows[0].key], " in the marker's score")
            if score is None:
                raise _Review("no score bubbled by the marker")
            return QuestionResponse(number=q.number, status="read", score=float(score))
        cols = [_one(r, states[r.key], f" in score column {k + 1}") for k, r in enumerate(rows)]
        parts = _digits(cols, len(cols), "score")
        if parts is None:
            raise _Review("no score bubbled by the marker")
        return QuestionResponse(number=q.number, status="read", score=float(parts[0]))
    except _Review as r:
        return QuestionResponse(number=q.number, status="review", reason=r.reason)


def describe(blocks: Sequence[Block], states: RowStates) -> str:
    """What the scanner saw, for a reviewer: filled as ``B``, unclear as ``C?``, per row."""
    out = []
    for b in blocks:
        for r in b.rows:
            st = states.get(r.key)
            if st is None:
                continue
            seen = [bb.label + ("?" if s == "unclear" else "")
                    for bb, s in zip(r.bubbles, st, strict=True) if s != "empty"]
            out.append(f"{r.key}: {' '.join(seen) or '-'}")
    return "; ".join(out)


__all__ = ["RowStates", "describe", "read_question", "roll_number"]

"""The pure half of scanning: mark states from pixels, responses from states, settlements."""

from __future__ import annotations

import numpy as np
import pytest

from quizgen.exam.manifest import CopyOption, CopyQuestion, MatchRow, NumericKey
from quizgen.scan.answers import read_question, roll_number
from quizgen.scan.marks import classify
from quizgen.scan.settle import SettleError, settle
from quizgen.sheets.layout import Block, Bubble, Row

SIZE = 21
RADIUS = 7.2


def _patch(kind: str, rng: np.random.Generator, level: float = 0.8) -> np.ndarray:
    half = SIZE // 2
    yy, xx = np.mgrid[-half:half + 1, -half:half + 1]
    p = np.full((SIZE, SIZE), 0.04, np.float32)  # outline and label: a little grey
    if kind == "fill":
        p[xx**2 + yy**2 <= 9.5**2] = level
    elif kind == "light":
        p[xx**2 + yy**2 <= 9.5**2] = level * 0.3
    elif kind == "cross":
        p[(np.abs(xx - yy) <= 1) | (np.abs(xx + yy) <= 1)] = level
    elif kind == "tick":
        p[(np.abs(yy - (-xx + 2)) <= 1) & (xx > -4)] = level
    return np.clip(p + rng.normal(0, 0.02, p.shape), 0, 1).astype(np.float32)


@pytest.mark.parametrize("level", [0.45, 0.7, 0.95])
def test_fills_empties_and_strokes_are_told_apart_at_any_pen_darkness(level: float) -> None:
    rng = np.random.default_rng(1)
    kinds = ["fill"] * 8 + ["empty"] * 30 + ["light", "cross", "tick"]
    marks = classify(np.stack([_patch(k, rng, level) for k in kinds]), RADIUS)
    want = {"fill": "filled", "empty": "empty", "light": "unclear", "cross": "unclear",
            "tick": "unclear"}
    assert list(marks.states) == [want[k] for k in kinds]
    assert marks.calibration.marks >= 8


def test_a_page_with_no_marks_is_all_empty() -> None:
    rng = np.random.default_rng(2)
    marks = classify(np.stack([_patch("empty", rng) for _ in range(40)]), RADIUS)
    assert set(marks.states) == {"empty"}
    assert marks.calibration.marks == 0


def _row(key: str, labels: str, select: str = "one") -> Row:
    return Row(key, tuple(Bubble(10 * k, 0, 5, lab, lab) for k, lab in enumerate(labels)),
               select)  # type: ignore[arg-type]


def _q(kind: str, **kw: object) -> CopyQuestion:
    return CopyQuestion(number=3, item_id="i", kind=kind, marks=2, **kw)  # type: ignore[arg-type]


OPTS = tuple(CopyOption(label=x) for x in "ABCD")


@pytest.mark.parametrize("states,status,labels", [
    (["empty", "filled", "empty", "empty"], "read", ("B",)),
    (["empty"] * 4, "blank", ()),
    (["filled", "filled", "empty", "empty"], "review", ()),
    (["empty", "filled", "unclear", "empty"], "review", ()),
])
def test_single_choice_rows(states: list[str], status: str, labels: tuple[str, ...]) -> None:
    blk = Block("single", 3, (_row("3", "ABCD"),), (0, 0, 1, 1))
    r = read_question(_q("single", options=OPTS), [blk], {"3": states})  # type: ignore[dict-item]
    assert (r.status, r.labels) == (status, labels)
    if status == "review":
        assert r.reason


def test_multiple_choice_reads_every_filled_bubble() -> None:
    blk = Block("multiple", 3, (_row("3", "ABCD", "any"),), (0, 0, 1, 1))
    r = read_question(_q("multiple", options=OPTS), [blk],
                      {"3": ["filled", "empty", "filled", "filled"]})
    assert r.labels == ("A", "C", "D")


def _grid(sign: bool, ints: int, fracs: int) -> Block:
    rows = [_row("3.sign", "-")] if sign else []
    rows += [_row(f"3.d{k + 1}", "0123456789") for k in range(ints + fracs)]
    return Block("numeric", 3, tuple(rows), (0, 0, 1, 1), ints, fracs, sign)


def _digit_states(digit: str | None) -> list[str]:
    return ["filled" if str(v) == digit else "empty" for v in range(10)]


@pytest.mark.parametrize("cols,sign,value,status", [
    ([None, "4", "2", "5"], True, "-42.5", "read"),
    (["0", "0", "7", None], False, "7", "read"),
    ([None, None, "0", "5"], False, "0.5", "read"),
    ([None, None, None, None], False, None, "blank"),
    (["1", None, "2", "5"], False, None, "review"),
    ([None, "3", None, "5"], False, None, "review"),
])
def test_digit_grids(cols: list[str | None], sign: bool, value: str | None,
                     status: str) -> None:
    blk = _grid(True, 3, 1)
    states = {"3.sign": ["filled" if sign else "empty"]}
    states.update({f"3.d{k + 1}": _digit_states(c) for k, c in enumerate(cols)})
    key = NumericKey(value="1", lower="1", upper="1", sign=True, int_digits=3, frac_digits=1)
    r = read_question(_q("numeric", numeric=key), [blk], states)  # type: ignore[arg-type]
    assert (r.status, r.value) == (status, value)
    # the value read is the number the columns spell, by an independent route
    if value is not None:
        digits = "".join(c or "" for c in cols[:3]) or "0"
        expect = float(digits + "." + (cols[3] or "0")) * (-1 if sign else 1)
        assert float(value) == expect


def test_matching_and_hand_and_roll() -> None:
    rows = (MatchRow(prompt="a", labels=("A", "B", "C"), key="A"),
            MatchRow(prompt="b", labels=("A", "B", "C"), key="B"))
    blk = Block("matching", 3, (_row("3.m1", "ABC"), _row("3.m2", "ABC")), (0, 0, 1, 1))
    r = read_question(_q("matching", matching=rows), [blk],
                      {"3.m1": ["empty", "empty", "filled"], "3.m2": ["empty"] * 3})
    assert (r.status, r.rows) == ("read", ("C", None))
    hand = Block("hand", 3, (_row("3", "012"),), (0, 0, 1, 1))
    r = read_question(_q("hand", hand_max=2), [hand], {"3": ["empty", "empty", "filled"]})
    assert (r.status, r.score) == ("read", 2.0)
    r = read_question(_q("hand", hand_max=2), [hand], {"3": ["empty"] * 3})
    assert r.status == "review"
    roll = Block("roll", None, tuple(_row(f"roll.d{k}", "0123456789") for k in (1, 2, 3)),
                 (0, 0, 1, 1))
    states = {"roll.d1": _digit_states("0"), "roll.d2": _digit_states("7"),
              "roll.d3": _digit_states(None)}
    assert roll_number(roll, states) == ("07", None)
    states["roll.d2"] = ["unclear"] + ["empty"] * 9
    assert roll_number(roll, states)[0] is None


def test_missing_page_is_missing_not_blank() -> None:
    blk = Block("single", 3, (_row("3", "ABCD"),), (0, 0, 1, 1))
    assert read_question(_q("single", options=OPTS), [blk], {}, missing=True).status == \
        "missing"


def test_settlements_follow_the_question() -> None:
    assert settle(_q("single", options=OPTS), "c").labels == ("C",)
    assert settle(_q("multiple", options=OPTS), "D, A").labels == ("A", "D")
    assert settle(_q("multiple", options=OPTS), "AD").labels == ("A", "D")
    assert settle(_q("single", options=OPTS), "blank").labels == ()
    key = NumericKey(value="1", lower="1", upper="1", sign=True, int_digits=3, frac_digits=1)
    assert settle(_q("numeric", numeric=key), "-3.50").value == "-3.50"
    rows = (MatchRow(prompt="a", labels=("A", "B"), key="A"),
            MatchRow(prompt="b", labels=("A", "B"), key="B"))
    assert settle(_q("matching", matching=rows), "B,-").rows == ("B", None)
    assert settle(_q("hand", hand_max=2), "1.5").score == 1.5
    for q, text in [(_q("single", options=OPTS), "E"), (_q("single", options=OPTS), "A,B"),
                    (_q("numeric", numeric=key), "3,5"), (_q("matching", matching=rows), "A"),
                    (_q("hand", hand_max=2), "3")]:
        with pytest.raises(SettleError):
            settle(q, text)

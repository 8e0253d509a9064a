"""Blackboard tab-delimited upload: one line per question, the kinds Blackboard documents."""

from __future__ import annotations

from tests.fixtures.export_items import (
    ALL_ITEMS,
    ESSAY_ITEM,
    MATCH_ITEM,
    MC_THIRDS,
    MC_WEIGHTED,
    NUM_ABS,
    SA_ITEM,
    SC_BASIC,
    TF_FALSE,
    check_golden,
    export_bytes,
)

from quizgen.exporters.base import ExportReport


def _lines(items: list) -> tuple[list[list[str]], ExportReport]:  # type: ignore[type-arg]
    data, report = export_bytes("blackboard", items)
    assert isinstance(report, ExportReport)
    text = data.decode("utf-8")
    assert text.endswith("\n")
    return [ln.split("\t") for ln in text.rstrip("\n").split("\n")], report


def test_one_line_per_item_with_kind() -> None:
    rows, report = _lines(ALL_ITEMS)
    assert len(rows) == len(ALL_ITEMS) == report.items_written
    kinds = {"single_choice": "MC", "multiple_choice": "MA", "true_false": "TF", "numeric": "NUM",
             "short_answer": "FIB", "matching": "MAT", "essay": "ESS"}
    assert [r[0] for r in rows] == [kinds[i.type] for i in ALL_ITEMS]
    assert all(len(r) >= 2 and r[1].strip() for r in rows)


def test_choice_flags() -> None:
    rows, _ = _lines([SC_BASIC, MC_THIRDS])
    mc, ma = rows
    assert mc[3::2] == ["correct", "incorrect", "incorrect", "incorrect"]
    assert ma[3::2] == ["correct", "correct", "correct", "incorrect"]


def test_tf_num_fib_mat_ess() -> None:
    rows, report = _lines([TF_FALSE, NUM_ABS, SA_ITEM, MATCH_ITEM, ESSAY_ITEM])
    assert rows[0][2] == "false"
    assert rows[1][2:] == ["4.9", "0.05"]
    assert rows[2][2:] == SA_ITEM.answer.accepted
    assert rows[3][2:4] == ["free particle in space", "3"]
    assert len(rows[4]) == 3
    features = {(w.item_id, w.feature) for w in report.warnings}
    assert (NUM_ABS.id, "units") in features and (MATCH_ITEM.id, "distractors") in features


def test_weights_and_math_are_warned() -> None:
    _, report = _lines([MC_WEIGHTED])
    assert {w.feature for w in report.warnings} >= {"partial_credit", "math"}


def test_golden() -> None:
    # figures are left out: their SVG comes from the renderer, which has goldens of its own
    data, _ = export_bytes("blackboard", ALL_ITEMS)
    check_golden("pool.blackboard.txt", data)

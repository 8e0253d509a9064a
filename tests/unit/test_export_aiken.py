"""Aiken export: single choice only, one line per field, other types reported."""

from __future__ import annotations

import re

from tests.fixtures.export_items import (
    ALL_ITEMS,
    RICH_MARKDOWN,
    SC_BASIC,
    SC_LETTER_REFS,
    check_golden,
    export_bytes,
)

from quizgen.exporters.base import ExportReport


def _report(items: list) -> tuple[str, ExportReport]:  # type: ignore[type-arg]
    data, report = export_bytes("aiken", items)
    assert isinstance(report, ExportReport)
    return data.decode("utf-8"), report


def test_non_single_choice_items_are_reported_not_written() -> None:
    text, report = _report(ALL_ITEMS)
    singles = [i for i in ALL_ITEMS if i.type == "single_choice"]
    assert report.items_written == len(singles)
    skipped = {w.item_id for w in report.warnings if w.feature == "type"}
    assert skipped == {i.id for i in ALL_ITEMS if i.type != "single_choice"}
    assert text.count("ANSWER: ") == len(singles)


def test_structure_and_answer_letter() -> None:
    text, _ = _report([SC_BASIC])
    lines = text.strip().split("\n")
    assert len(lines) == 1 + len(SC_BASIC.options) + 1
    assert [ln[:3] for ln in lines[1:-1]] == ["A. ", "B. ", "C. ", "D. "]
    assert lines[-1] == "ANSWER: A"
    assert "\\(\\omega\\)" in lines[0] and "$" not in lines[0]


def test_multiline_markdown_is_flattened_to_one_line() -> None:
    text, report = _report([RICH_MARKDOWN])
    stem = text.split("\n")[0]
    assert "\\[L = T - V\\]" in stem and not re.search(r"^[A-Z]\. ", stem)
    assert any(w.feature == "text" for w in report.warnings)


def test_letter_refs_rewritten() -> None:
    text, _ = _report([SC_LETTER_REFS])
    assert "C. Both “linear momentum” and “kinetic energy”" in text
    assert "ANSWER: C" in text


def test_feedback_loss_is_warned() -> None:
    _, report = _report([SC_BASIC])
    assert {w.feature for w in report.warnings} >= {"feedback", "metadata"}


def test_golden() -> None:
    # figures are left out: their SVG comes from the renderer, which has goldens of its own
    data, _ = export_bytes("aiken", ALL_ITEMS)
    check_golden("questions.aiken.txt", data)

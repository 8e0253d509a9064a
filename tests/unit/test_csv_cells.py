"""Every CSV quizgen writes keeps user text as text: no cell a spreadsheet would run."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import pytest
from tests.golden.papers.paper_fixtures import BANK, ITEMS, FakeGenerator, FakeRegistry

from quizgen.csv_cells import csv_text, safe_cell
from quizgen.papers.individual import build_individual
from quizgen.papers.spec import PaperSpec

FORMULAS = ["=HYPERLINK(\"http://x\",\"y\")", "+1+2", "@SUM(A1)", "-2+3", "\tx", "\r=1"]


@pytest.mark.parametrize("text", FORMULAS)
def test_a_formula_is_written_as_text(text: str) -> None:
    cell = safe_cell(text)
    assert cell == "'" + text
    assert cell[0] not in "=+-@\t\r"


@pytest.mark.parametrize(("value", "cell"), [
    (None, ""), (3.0, "3"), (0.25, "0.25"), (-1.5, "-1.5"), ("-4.75", "-4.75"),
    ("Ada Lovelace", "Ada Lovelace"), ("O'Brien", "O'Brien"), (7, "7"),
])
def test_ordinary_values_are_unchanged(value: object, cell: str) -> None:
    assert safe_cell(value) == cell


def test_csv_text_round_trips_through_the_csv_reader() -> None:
    rows = [["id", "name"], ["S1", "Smith, \"Jo\""], ["S2", "=cmd|' /C calc'!A0"]]
    back = list(csv.reader(io.StringIO(csv_text(rows))))
    assert back == [["id", "name"], ["S1", "Smith, \"Jo\""], ["S2", "'=cmd|' /C calc'!A0"]]


def test_a_class_list_name_that_is_a_formula_stays_a_name(tmp_path: Path) -> None:
    students = [{"id": "S1", "name": "=HYPERLINK(\"http://evil\",\"Ada\")"},
                {"id": "S2", "name": "Alan Turing", "extra": {"group": "+44 123"}}]
    spec = PaperSpec.model_validate({
        "title": "Quiz", "seed": 3, "roster": students,
        "sections": [{"title": "Objective", "bank": BANK, "count": 2, "marks": 1}],
    })
    build_individual(spec, tmp_path, candidates={BANK: ITEMS},
                     generators=FakeRegistry(FakeGenerator()))
    rows = list(csv.DictReader((tmp_path / "students.csv").open(encoding="utf-8")))
    assert [r["name"] for r in rows] == ["'" + students[0]["name"], "Alan Turing"]
    assert rows[1]["group"] == "'+44 123"

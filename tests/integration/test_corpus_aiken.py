"""Aiken corpus files: good questions import, Moodle's error cases are reported."""

from __future__ import annotations

from quizgen.domain import SingleChoiceItem
from quizgen.importers.registry import get_importer
from tests.support import SHARED, require

CORPUS = SHARED / "corpus" / "aiken"


def _read(name: str):  # type: ignore[no-untyped-def]
    path = CORPUS / name
    require(path.is_file(), f"corpus file {path} missing")
    return get_importer("aiken").read(path.read_bytes(), filename=name)


def test_moodle_fixture() -> None:
    r = _read("moodle-questions.aiken.txt")
    assert len(r.items) == 2 and not r.problems
    first, second = r.items
    assert isinstance(first, SingleChoiceItem)
    assert first.options[first.correct_index()].text == "Martin Dougiamas"
    assert '<html class="cool"> & images' in second.stem.replace("\\", "")


def test_error_fixture_reports_and_keeps_good_ones() -> None:
    r = _read("moodle-aiken-errors.crlf.txt")
    assert [i.stem for i in r.items] == ["A good question", "A second good question",
                                         "A third good question with HTML chars such as > < &"]
    assert r.items[1].options[r.items[1].correct_index()].text == "Correct (No space)"
    assert r.skipped == 4 and all(p.location.line > 0 for p in r.problems)

"""Every GIFT file of the shared corpus imports (Windows-1252, CRLF, zip with media…).
Expected values were read off the corpus files by hand."""

from __future__ import annotations

from pathlib import Path

import pytest

from quizgen import markup
from quizgen.domain import MatchingItem, MultipleChoiceItem, NumericItem, SingleChoiceItem
from quizgen.exporters.common import MediaImportResult
from quizgen.importers.registry import get_importer
from tests.support import SHARED, require

CORPUS = SHARED / "corpus" / "gift"


def _files() -> list[Path]:
    return sorted(p for p in CORPUS.iterdir() if p.is_file()) if CORPUS.is_dir() else []


def _read(name: str) -> MediaImportResult:
    path = CORPUS / name
    require(path.is_file(), f"corpus file {path} missing")
    r = get_importer("gift").read(path.read_bytes(), filename=name)
    assert isinstance(r, MediaImportResult)
    return r


def test_corpus_is_present() -> None:
    require(len(_files()) >= 10, f"GIFT corpus missing at {CORPUS}")


@pytest.mark.parametrize("name", [p.name for p in _files()] or ["<none>"])
def test_every_file_imports_without_crash(name: str) -> None:
    require(name != "<none>", "no corpus")
    r = _read(name)
    for item in r.items:
        assert item.stem.strip()
    assert len({i.id for i in r.items}) == len(r.items)
    for p in r.problems:
        assert p.location.file.startswith(name) and p.location.line > 0


def test_moodle_examples() -> None:
    items = _read("moodle-format-php-examples.gift").items
    assert len(items) == 10
    first = items[0]
    assert isinstance(first, SingleChoiceItem) and first.stem == "Who's buried in Grant's tomb?"
    assert [o.text for o in first.options] == ["Grant", "Jefferson", "no one"] and first.correct_index() == 2
    num = next(i for i in items if isinstance(i, NumericItem))
    assert (num.answer.value, num.answer.tolerance_abs) == (1822, 5)
    match = next(i for i in items if isinstance(i, MatchingItem))
    assert [p.match for p in match.answer.pairs] == ["Ottawa", "Rome", "Tokyo"]


def test_escapes_and_weights() -> None:
    items = _read("options-escapes-weights.gift").items
    eq = next(i for i in items if i.stem.startswith("Which answer equals 5"))
    assert isinstance(eq, SingleChoiceItem)
    assert [markup.to_plain(o.text) for o in eq.options] == ["= 2 + 2", "= 2 + 3", "= 2 + 4"]
    assert eq.correct_index() == 1
    neg = next(i for i in items if isinstance(i, MultipleChoiceItem) and "Grant's tomb" in i.stem)
    assert [o.text for o in neg.options if o.correct] == ["Grant", "Grant's wife"]


def test_windows_1252_text() -> None:
    r = _read("windows-1252-encoded.crlf.gift.txt")
    assert [i.topic for i in r.items] == ["Default for LTTEST"] * 2
    assert r.skipped == 1  # a matching item whose prompts repeat: refused by the model, reported
    assert "ö" not in "".join(i.stem for i in r.items)  # the ö sits in the refused item
    assert any("distinct" in p.message for p in r.problems)


def test_zip_with_media() -> None:
    r = _read("giftmedia-zip-with-images-and-mp3.zip")
    (item,) = r.items
    assert isinstance(item, SingleChoiceItem)
    assert [o.text for o in item.options] == ["a piano", "a harpsichord", "an organ", "a clavichord"]
    assert item.correct_index() == 0
    kinds = sorted(a.media_type for a in item.assets)
    assert kinds.count("image/jpeg") == 4 and "audio/mpeg" in kinds
    assert all(len(r.assets[a.path]) > 1000 for a in item.assets)


def test_crlf_moodle_fixture() -> None:
    items = _read("moodle-fixture-questions.crlf.gift.txt").items
    assert {type(i).__name__ for i in items} >= {"EssayItem", "MatchingItem", "SingleChoiceItem",
                                                 "MultipleChoiceItem", "NumericItem",
                                                 "ShortAnswerItem", "TrueFalseItem"}
    match = next(i for i in items if isinstance(i, MatchingItem))
    assert match.answer.distractors == ["Chat"]

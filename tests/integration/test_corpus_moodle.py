"""Every Moodle XML file of the shared corpus imports: supported questions come in whole
(text, options, key, feedback, images), everything else is reported with its line.
Expected values were read off the corpus files by hand (see corpus/SOURCES.md)."""

from __future__ import annotations

from pathlib import Path

import pytest

from quizgen.domain import (
    EssayItem,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.exporters.common import MediaImportResult
from quizgen.importers.registry import get_importer
from tests.support import SHARED, require

CORPUS = SHARED / "corpus" / "moodle-xml"


def _files() -> list[Path]:
    return sorted(CORPUS.glob("*.xml")) if CORPUS.is_dir() else []


def _read(name: str) -> MediaImportResult:
    path = CORPUS / name
    require(path.is_file(), f"corpus file {path} missing")
    r = get_importer("moodle-xml").read(path.read_bytes(), filename=name)
    assert isinstance(r, MediaImportResult)
    return r


def test_corpus_is_present() -> None:
    require(len(_files()) >= 11, f"Moodle XML corpus missing at {CORPUS}")


@pytest.mark.parametrize("name", [p.name for p in _files()] or ["<none>"])
def test_every_file_imports_without_crash(name: str) -> None:
    require(name != "<none>", "no corpus")
    r = _read(name)
    for item in r.items:
        assert item.stem.strip() and item.id
    assert len(r.items) + r.skipped >= 1
    for p in r.problems:
        assert p.location.file == name and p.location.line > 0


@pytest.mark.parametrize(
    "name,qtype",
    [("cloze-all-subquestion-types.crlf.xml", "cloze"), ("cloze-with-base64-images.xml", "cloze"),
     ("description.crlf.xml", "description"), ("plugin-type-stack-latex-units.xml", "stack"),
     ("legacy-image-tag-moodle19.xml", "cloze")],
)
def test_unsupported_types_are_reported(name: str, qtype: str) -> None:
    r = _read(name)
    assert r.skipped == 1
    assert any(qtype in p.message for p in r.problems)


def test_multichoice_with_base64_media() -> None:
    r = _read("multichoice-base64-media.xml")
    (item,) = r.items
    assert isinstance(item, SingleChoiceItem)
    assert "What language is being spoken?" in item.stem
    assert [o.text for o in item.options] == ["English", "French", "German", "Danish"]
    assert item.correct_index() == 1 and item.options[1].feedback == "Yes, well done!"
    names = sorted(a.path.split("-", 1)[1] for a in item.assets)
    assert names == ["bonjour.mp3", "flag-denmark.jpg", "flag-france.jpg", "flag-german.jpg", "flag-uk.jpg"]
    for a in item.assets:
        assert len(r.assets[a.path]) > 500
    assert r.assets[next(a.path for a in item.assets if a.path.endswith(".jpg"))][:2] == b"\xff\xd8"
    assert item.topic == "Default for testhead/Multichoice"


def test_legacy_image_base64() -> None:
    r = _read("legacy-image-tag-moodle19.xml")
    (item,) = r.items
    (asset,) = item.assets
    assert r.assets[asset.path].startswith(b"\x89PNG")
    assert '"image" field' in item.stem  # &quot; inside CDATA is literal text


def test_multiple_answers() -> None:
    (item,) = _read("multichoice-multiple-answers.crlf.xml").items
    assert isinstance(item, MultipleChoiceItem)
    assert [o.text for o in item.options if o.correct] == ["London", "Paris"]
    assert item.fractions() == [0, 0, 50, 0, 50]


def test_matching_with_distractor() -> None:
    (item,) = _read("matching.crlf.xml").items
    assert isinstance(item, MatchingItem)
    assert [(p.prompt, p.match) for p in item.answer.pairs] == [
        ("frog", "amphibian"), ("cat", "mammal"), ("newt", "amphibian")]
    assert item.answer.distractors == ["insect"] and item.explanation == "General feedback."


def test_numerical_tolerance() -> None:
    r = _read("numerical-tolerance-hints.crlf.xml")
    (item,) = r.items
    assert isinstance(item, NumericItem)
    assert (item.answer.value, item.answer.tolerance_abs) == (6.25, 0.05)
    assert any("hint" in p.message for p in r.problems)


def test_nested_categories_and_idnumbers() -> None:
    items = _read("nested-categories-with-questions.crlf.xml").items
    assert [i.topic for i in items] == ["Iota", "Iota/Kappa", "Iota/Kappa", "Iota/Kappa/Lambda", "Iota/Mu"]
    assert sum(isinstance(i, TrueFalseItem) for i in items) == 4
    assert sum(isinstance(i, EssayItem) for i in items) == 1
    (tf,) = _read("html-chars-in-idnumbers.crlf.xml").items
    assert tf.id == "T & F" and isinstance(tf, TrueFalseItem) and tf.answer.value is True

"""Every QTI corpus file (real exports from Canvas, Respondus, Blackboard, QTI editors) imports:
no crash, supported questions complete, everything else reported with file and line."""

from __future__ import annotations

from pathlib import Path

import pytest

from quizgen.importers.registry import get_importer
from tests.support import SHARED, require

CORPUS = SHARED / "corpus"
FORMAT_OF = {"qti12": "canvas-qti", "qti21": "qti21", "qti22": "qti21", "qti30": "qti30"}


def corpus_files() -> list[Path]:
    out: list[Path] = []
    for folder in FORMAT_OF:
        d = CORPUS / folder
        if d.is_dir():
            out += sorted(p for p in d.iterdir() if p.is_file() or p.is_dir())
    return out


def read(path: Path):  # type: ignore[no-untyped-def]
    fmt = FORMAT_OF[path.parent.name]
    imp = get_importer(fmt)
    if path.is_dir():
        return imp.read_path(path)  # type: ignore[attr-defined]
    return imp.read(path.read_bytes(), filename=path.name)


def by_id(result, ident: str):  # type: ignore[no-untyped-def]
    return next(i for i in result.items if i.id == ident)


def test_corpus_present() -> None:
    require(CORPUS.is_dir(), f"corpus not found at {CORPUS}")
    assert len(corpus_files()) >= 19


@pytest.mark.parametrize("path", corpus_files(), ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_file_imports_or_reports(path: Path) -> None:
    result = read(path)
    assert result.items or result.skipped
    for item in result.items:  # supported questions come in complete
        assert item.stem.strip()
        if item.type in ("single_choice", "multiple_choice"):
            assert len(item.options) >= 2 and any(o.correct for o in item.options)
            assert all(o.text.strip() for o in item.options)
    skips = [p for p in result.problems if p.message.startswith("item skipped")]
    assert len(skips) == result.skipped
    for p in skips:  # reported with file (zip member) and line
        assert p.location.file and p.location.line > 0, p


def _need() -> None:
    require(CORPUS.is_dir(), f"corpus not found at {CORPUS}")


def test_canvas_every_type() -> None:
    _need()
    res = read(CORPUS / "qti12" / "canvas-every-question-type.xml")
    types = {i.type for i in res.items}
    assert {"single_choice", "true_false", "short_answer", "numeric", "essay"} <= types
    mc = next(i for i in res.items if i.type == "single_choice")
    assert mc.options[mc.correct_index()].text == "C"
    assert all(o.feedback for o in mc.options) and "Neutral" in mc.general_feedback
    tf = next(i for i in res.items if i.type == "true_false")
    assert tf.answer.value is True and tf.feedback_true and tf.feedback_false
    num = next(i for i in res.items if i.type == "numeric")
    assert num.answer.value == 42.0 and num.answer.tolerance() == pytest.approx(0.5)
    reported = " ".join(p.message for p in res.problems)
    for t in ("calculated_question", "fill_in_multiple_blanks_question",
              "multiple_dropdowns_question"):
        assert t in reported


def test_canvas_export_folder() -> None:
    _need()
    res = read(CORPUS / "qti12" / "canvas-export-package")
    assert [i.type for i in res.items] == ["true_false", "single_choice", "multiple_choice",
                                           "essay"]
    assert not res.items[1].shuffle  # assessment_meta.xml: shuffle_answers false


def test_respondus_zip_images_and_scores() -> None:
    _need()
    res = read(CORPUS / "qti12" / "respondus-export.zip")
    assert len(res.files) == 2 and all(b.startswith(b"\x89PNG") for b in res.files.values())
    first = res.items[0]
    assert first.type == "true_false" and first.answer.value is False and first.assets
    ma = next(i for i in res.items if i.type == "multiple_choice")
    assert sum(o.correct for o in ma.options) >= 2


def test_respondus_declared_latin1_but_utf8() -> None:
    _need()
    res = read(CORPUS / "qti12" / "respondus-quiz-iso-8859-1.xml")
    text = " ".join(i.stem + " ".join(getattr(o, "text", "") for o in getattr(i, "options", []))
                    for i in res.items)
    assert "Ã" not in text and "\ufffd" not in text  # no mojibake
    assert len(res.items) == 5


def test_canvas_mathml_numeric() -> None:
    _need()
    res = read(CORPUS / "qti12" / "canvas-numeric-with-mathml.xml")
    assert "\\frac{1}{2}" in res.items[1].stem and res.items[1].answer.value == 4321.0


def test_qti21_choice_cyrillic_feedback() -> None:
    _need()
    res = read(CORPUS / "qti21" / "choice-cyrillic.xml")
    (item,) = res.items
    assert "Санкт-Петербург" in item.stem and item.options[item.correct_index()].text == "интересный"
    assert "Yes, that is correct." in item.general_feedback


def test_qti21_unsupported_reported() -> None:
    _need()
    for name, needle in (("gap-match.xml", "gapMatchInteraction"),
                         ("mathassess-numerical-maxima-scriptrule.xml", "templated")):
        res = read(CORPUS / "qti21" / name)
        assert not res.items and res.skipped == 1
        assert needle in res.problems[0].message and res.problems[0].location.line > 0


def test_qti22_package_and_crlf_numeric() -> None:
    _need()
    res = read(CORPUS / "qti22" / "package-mixed-types.zip")
    types = sorted(i.type for i in res.items)
    assert {"essay", "multiple_choice", "single_choice", "true_false"} <= set(types)
    choice = next(i for i in res.items if i.id == "choice")
    assert choice.assets and choice.assets[0].path in res.files
    res = read(CORPUS / "qti22" / "onyx-textentry-numeric-german.xml")
    assert [i.answer.value for i in res.items] == [4.0, 2.0]
    assert "Länder" in res.items[0].stem


def test_qti22_mathml_prompt() -> None:
    _need()
    (item,) = read(CORPUS / "qti22" / "choice-mathml.xml").items
    assert "$E = m c^2$" in item.stem and item.options[item.correct_index()].text == "Einstein"


def test_qti30_files() -> None:
    _need()
    (item,) = read(CORPUS / "qti30" / "choice-mathml.xml").items
    assert "c^2" in item.stem
    (essay,) = read(CORPUS / "qti30" / "duo-biologie-extended-text-bom.xml").items
    assert essay.type == "essay" and "Leven in de sloot" in essay.stem
    res = read(CORPUS / "qti30" / "kennisnet-two-text-entries-whitespace-values.xml")
    assert [i.answer.accepted for i in res.items] == [["kat"], ["muizen"]]
    assert not res.items[0].answer.case_sensitive
    res = read(CORPUS / "qti30" / "multiple-inline-choice-dutch.xml")
    assert len(res.items) == 10
    assert all(i.options[i.correct_index()].text in ("juist", "onjuist") for i in res.items)

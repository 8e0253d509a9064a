"""Moodle XML import: each supported type, skips with lines, hostile input refused whole."""

from __future__ import annotations

import base64

import pytest

from quizgen.domain import (
    EssayItem,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.errors import ImportError_
from quizgen.exporters.common import MediaImportResult
from quizgen.importers.registry import get_importer

PNG = base64.b64encode(b"\x89PNG\r\n\x1a\nfake").decode()

DOC = f"""<?xml version="1.0" encoding="UTF-8"?>
<quiz>
  <question type="category"><category><text>$course$/top/Physics/Mechanics</text></category></question>
  <question type="multichoice">
    <name><text>Q1</text></name>
    <questiontext format="html"><text><![CDATA[<p>Find \\(v\\) if <b>m</b> = 2 &amp; x &lt; 3 <img src="@@PLUGINFILE@@/a%20b.png" alt="A plot"></p>]]></text>
      <file name="a b.png" path="/" encoding="base64">{PNG}</file></questiontext>
    <generalfeedback format="html"><text>Because \\(p = mv\\).</text></generalfeedback>
    <defaultgrade>2.0000000</defaultgrade>
    <idnumber>mech-1</idnumber>
    <single>true</single><shuffleanswers>0</shuffleanswers>
    <answer fraction="100" format="html"><text>\\(3\\)</text><feedback format="html"><text>Yes</text></feedback></answer>
    <answer fraction="-33.33333" format="html"><text>4</text></answer>
    <answer fraction="0" format="html"><text>5</text></answer>
    <tags><tag><text>kinematics</text></tag><tag><text>quizgen-difficulty:3</text></tag></tags>
  </question>
  <question type="multichoice">
    <name><text>Q2</text></name>
    <questiontext format="html"><text>Pick two</text></questiontext>
    <single>false</single>
    <answer fraction="50"><text>a</text></answer>
    <answer fraction="50"><text>b</text></answer>
    <answer fraction="-100"><text>c</text></answer>
  </question>
  <question type="cloze">
    <name><text>C</text></name>
    <questiontext><text>{{1:SHORTANSWER:=x}}</text></questiontext>
  </question>
  <question type="truefalse">
    <name><text>T</text></name>
    <questiontext format="moodle_auto_format"><text>Is it?</text></questiontext>
    <answer fraction="0"><text>true</text><feedback><text>No, false.</text></feedback></answer>
    <answer fraction="100"><text>false</text><feedback><text>Right.</text></feedback></answer>
  </question>
  <question type="numerical">
    <name><text>N</text></name>
    <questiontext format="html"><text>g?</text></questiontext>
    <answer fraction="100"><text>9.81</text><tolerance>0.01</tolerance></answer>
    <units><unit><multiplier>1</multiplier><unit_name>m/s^2</unit_name></unit></units>
  </question>
  <question type="shortanswer">
    <name><text>S</text></name>
    <questiontext format="plain_text"><text>Name * it</text></questiontext>
    <usecase>1</usecase>
    <answer fraction="100"><text>Newton</text></answer>
    <answer fraction="100"><text>I\\*N</text></answer>
  </question>
  <question type="matching">
    <name><text>M</text></name>
    <questiontext format="html"><text>Match</text></questiontext>
    <subquestion format="html"><text>a</text><answer><text>1</text></answer></subquestion>
    <subquestion format="html"><text>b</text><answer><text>2</text></answer></subquestion>
    <subquestion format="html"><text></text><answer><text>3</text></answer></subquestion>
  </question>
  <question type="essay">
    <name><text>E</text></name>
    <questiontext format="html"><text>Discuss.</text></questiontext>
    <minwordlimit>10</minwordlimit><maxwordlimit></maxwordlimit>
    <graderinfo format="html"><text>Look for <em>energy</em>.</text></graderinfo>
    <responsetemplate format="html"><text></text></responsetemplate>
  </question>
</quiz>
"""


def _read(doc: str | bytes, name: str = "bank.xml") -> MediaImportResult:
    data = doc.encode("utf-8") if isinstance(doc, str) else doc
    result = get_importer("moodle-xml").read(data, filename=name)
    assert isinstance(result, MediaImportResult)
    return result


def test_supported_types_import_and_cloze_is_reported() -> None:
    r = _read(DOC)
    assert [type(i) for i in r.items] == [SingleChoiceItem, MultipleChoiceItem, TrueFalseItem,
                                          NumericItem, ShortAnswerItem, MatchingItem, EssayItem]
    assert r.skipped == 1
    (p,) = [p for p in r.problems if "cloze" in p.message]
    assert p.location.file == "bank.xml" and p.location.line == 25


def test_multichoice_fields() -> None:
    sc = _read(DOC).items[0]
    assert isinstance(sc, SingleChoiceItem)
    assert sc.id == "mech-1" and sc.topic == "Physics/Mechanics" and sc.marks == 2
    assert sc.stem.startswith("Find $v$ if **m** = 2 & x < 3")
    assert sc.explanation == "Because $p = mv$."
    assert [o.text for o in sc.options] == ["$3$", "4", "5"]
    assert sc.options[0].correct and sc.options[0].feedback == "Yes"
    assert sc.options[1].fraction == pytest.approx(-33.33333)
    assert sc.shuffle is False and sc.tags == ["kinematics"] and sc.difficulty == 3


def test_embedded_image_becomes_asset() -> None:
    r = _read(DOC)
    (asset,) = r.items[0].assets
    assert asset.path.startswith("media/") and asset.path.endswith("a_b.png")
    assert asset.alt == "A plot" and asset.media_type == "image/png"
    assert r.assets[asset.path] == base64.b64decode(PNG)


def test_other_types() -> None:
    _, mc, tf, num, sa, match, essay = _read(DOC).items
    assert isinstance(mc, MultipleChoiceItem) and [o.correct for o in mc.options] == [True, True, False]
    assert isinstance(tf, TrueFalseItem) and tf.answer.value is False
    assert tf.feedback_true == "No, false." and tf.feedback_false == "Right."
    assert isinstance(num, NumericItem)
    assert (num.answer.value, num.answer.tolerance_abs, num.answer.unit) == (9.81, 0.01, "m/s^2")
    assert isinstance(sa, ShortAnswerItem) and sa.answer.accepted == ["Newton", "I*N"]
    assert sa.answer.case_sensitive and sa.stem == "Name \\* it"
    assert isinstance(match, MatchingItem) and match.answer.distractors == ["3"]
    assert [(p.prompt, p.match) for p in match.answer.pairs] == [("a", "1"), ("b", "2")]
    assert isinstance(essay, EssayItem) and essay.answer.min_words == 10
    assert essay.answer.grader_info == "Look for *energy*."


def test_invalid_question_is_reported_and_rest_imports() -> None:
    doc = DOC.replace('<answer fraction="100"><text>9.81</text>', '<answer fraction="100"><text>abc</text>')
    r = _read(doc)
    assert len(r.items) == 6 and r.skipped == 2
    assert any("numerical" in p.message and p.severity == "error" for p in r.problems)


@pytest.mark.parametrize(
    "doc",
    [
        b'<?xml version="1.0"?><!DOCTYPE quiz [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;">]><quiz>&b;</quiz>',
        b'<?xml version="1.0"?><!DOCTYPE quiz [<!ENTITY x SYSTEM "file:///etc/passwd">]><quiz>&x;</quiz>',
        b"<quiz><question type='truefalse'>",
        b"<html><body>not moodle</body></html>",
    ],
)
def test_hostile_or_malformed_files_are_refused_whole(doc: bytes) -> None:
    with pytest.raises(ImportError_):
        _read(doc)


def test_duplicate_ids_are_made_unique() -> None:
    q = ('<question type="truefalse"><name><text>T</text></name><questiontext><text>Same?</text>'
         '</questiontext><answer fraction="100"><text>true</text></answer>'
         '<answer fraction="0"><text>false</text></answer></question>')
    r = _read(f"<quiz>{q}{q}</quiz>")
    assert len({i.id for i in r.items}) == 2


def test_what_is_not_kept_is_reported_with_its_line_and_tags_are_read() -> None:
    """Combined feedback and hints that hold text (HTML written as elements counts, white
    space does not) are named in a warning at their question's line; quizgen's own tags set
    difficulty and Bloom level, any other tag (a malformed quizgen one too) stays a tag."""
    q = ('<question type="truefalse"><name><text>T</text></name>'
         '<questiontext><text>Is it?</text></questiontext>'
         '<answer fraction="100"><text>true</text></answer>'
         '<answer fraction="0"><text>false</text></answer>'
         '<correctfeedback format="html"><text>Well done</text></correctfeedback>'
         '<partiallycorrectfeedback format="html"><text> \n </text></partiallycorrectfeedback>'
         '<incorrectfeedback format="html"><text><p>Try</p></text></incorrectfeedback>'
         '<hint format="html"><text>   </text></hint><hint format="html"><text>Think</text></hint>'
         '<hint format="html"><text><b>More</b></text></hint>'
         '<tags><tag><text>quizgen-difficulty:4</text></tag><tag><text>quizgen-bloom:apply</text>'
         '</tag><tag><text> quizgen-bloom:guess </text></tag><tag><text>quizgen-difficulty:x</text>'
         '</tag><tag><text>  </text></tag><tag><text>quizgen-</text></tag></tags></question>')
    plain = ('<question type="truefalse"><name><text>P</text></name>'
             '<questiontext><text>Plain?</text></questiontext>'
             '<answer fraction="100"><text>true</text></answer>'
             '<correctfeedback><text></text></correctfeedback><hint><text/></hint></question>')
    r = _read(f"<quiz>\n{q}\n{plain}\n</quiz>")
    first, second = r.items
    assert (first.difficulty, first.bloom) == (4, "apply")
    assert first.tags == ["quizgen-bloom:guess", "quizgen-difficulty:x", "quizgen-"]
    assert (second.difficulty, second.bloom, second.tags) == (None, None, [])
    warnings = sorted((p.location.line, p.message) for p in r.problems)
    assert warnings == [
        (2, "2 hint(s) for interactive mode are not kept"),
        (2, "combined feedback (correctfeedback, incorrectfeedback) is not kept"),
    ]

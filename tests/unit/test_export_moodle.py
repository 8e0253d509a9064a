"""Moodle XML export, checked against the fields Moodle's XML importer
(``question/format/xml/format.php``) reads for each question type."""

from __future__ import annotations

import re

from lxml import etree
from tests.fixtures.export_items import (
    ALL_ITEMS,
    MC_THIRDS,
    NUM_ABS,
    NUM_REL,
    SC_BASIC,
    SC_LETTER_REFS,
    SC_NO_SHUFFLE,
    SC_PENALTY,
    VARIANT_ITEMS,
    check_golden,
    export_bytes,
)

from quizgen import markup
from quizgen.exporters.common import MOODLE_FRACTIONS

_ACCEPTED = {round(f, 5) for f in MOODLE_FRACTIONS} | {round(-f, 5) for f in MOODLE_FRACTIONS}
_NUMBERING = {"abc", "ABCD", "123", "iii", "IIII", "none"}
_RESPONSEFORMATS = {"editor", "editorfilepicker", "plain", "monospaced", "noinline"}


def _text(el: etree._Element, path: str) -> str:
    found = el.find(path)
    assert found is not None, f"missing <{path}> in {el.get('type')} question"
    return found.text or ""


def _bool(value: str) -> bool:
    assert value in ("true", "false", "1", "0"), value
    return value in ("true", "1")


def _answers(q: etree._Element) -> list[tuple[float, str]]:
    out = []
    for a in q.findall("answer"):
        frac = float(a.get("fraction", "x"))
        assert round(frac, 5) in _ACCEPTED, f"fraction {frac} is not one Moodle accepts"
        out.append((frac, _text(a, "text")))
    return out


def check_moodle_question(q: etree._Element) -> None:
    """The per-type fields Moodle's importer reads, with the values it accepts."""
    qtype = q.get("type")
    if qtype == "category":
        assert _text(q, "category/text").startswith("$course$/")
        return
    assert _text(q, "name/text").strip()
    qt = q.find("questiontext")
    assert qt is not None and qt.get("format") in ("html", "moodle_auto_format", "plain_text", "markdown")
    assert _text(q, "questiontext/text").strip()
    _text(q, "generalfeedback/text")
    assert float(_text(q, "defaultgrade")) >= 0
    assert 0 <= float(_text(q, "penalty")) <= 1
    assert _text(q, "hidden") in ("0", "1")
    assert 0 < len(_text(q, "idnumber")) <= 100
    for f in q.iter("file"):
        assert f.get("name") and f.get("encoding") == "base64"
        assert "@@PLUGINFILE@@/" + (f.get("name") or "") in _text(q, "questiontext/text")
    if qtype == "multichoice":
        single = _bool(_text(q, "single"))
        _bool(_text(q, "shuffleanswers"))
        assert _text(q, "answernumbering") in _NUMBERING
        for tag in ("correctfeedback", "partiallycorrectfeedback", "incorrectfeedback"):
            _text(q, f"{tag}/text")
        answers = _answers(q)
        assert len(answers) >= 2
        for a in q.findall("answer"):
            _text(a, "feedback/text")
        if single:
            assert max(f for f, _ in answers) == 100
        else:  # Moodle: positive grades must add up to 100 % (rounded to 2 decimals of 1)
            assert round(sum(f for f, _ in answers if f > 0) / 100, 2) == 1
    elif qtype == "truefalse":
        answers = _answers(q)
        assert sorted(t for _, t in answers) == ["false", "true"]
        assert sorted(f for f, _ in answers) == [0, 100]
    elif qtype == "numerical":
        answers = _answers(q)
        assert any(f == 100 for f, _ in answers)
        for a in q.findall("answer"):
            float(_text(a, "text"))
            assert float(_text(a, "tolerance")) >= 0
        for u in q.findall("units/unit"):
            float(_text(u, "multiplier"))
            assert _text(u, "unit_name").strip()
        assert _text(q, "unitgradingtype") in ("0", "1", "2")
        assert _text(q, "showunits") in ("0", "1", "2", "3")
    elif qtype == "shortanswer":
        assert _text(q, "usecase") in ("0", "1")
        assert any(f == 100 and t.strip() for f, t in _answers(q))
    elif qtype == "matching":
        _bool(_text(q, "shuffleanswers"))
        subs = q.findall("subquestion")
        real = [s for s in subs if _text(s, "text").strip()]
        assert len(real) >= 2 and len(subs) >= 3
        assert all(_text(s, "answer/text").strip() for s in subs)
    elif qtype == "essay":
        assert _text(q, "responseformat") in _RESPONSEFORMATS
        int(_text(q, "responsefieldlines"))
        int(_text(q, "attachments"))
        _text(q, "graderinfo/text")
        _text(q, "responsetemplate/text")
    else:
        raise AssertionError(f"unexpected question type {qtype}")


def _questions(data: bytes) -> list[etree._Element]:
    root = etree.fromstring(data)
    assert root.tag == "quiz"
    return root.findall("question")


def _by_id(data: bytes) -> dict[str, etree._Element]:
    return {q.findtext("idnumber") or "": q for q in _questions(data) if q.get("type") != "category"}


def test_every_question_has_the_fields_moodle_reads() -> None:
    data, report = export_bytes("moodle-xml", ALL_ITEMS)
    qs = _questions(data)
    for q in qs:
        check_moodle_question(q)
    assert report.items_written == len(ALL_ITEMS)  # type: ignore[attr-defined]
    assert sorted(_by_id(data)) == sorted(i.id for i in ALL_ITEMS)


def test_types_map_to_moodle_types() -> None:
    qs = _by_id(export_bytes("moodle-xml", ALL_ITEMS)[0])
    expected = {"single_choice": "multichoice", "multiple_choice": "multichoice",
                "true_false": "truefalse", "numeric": "numerical", "short_answer": "shortanswer",
                "matching": "matching", "essay": "essay"}
    for item in ALL_ITEMS:
        assert qs[item.id].get("type") == expected[item.type]


def test_thirds_are_snapped_to_moodle_grades() -> None:
    q = _by_id(export_bytes("moodle-xml", [MC_THIRDS])[0])[MC_THIRDS.id]
    fracs = [a.get("fraction") for a in q.findall("answer")]
    assert fracs == ["33.33333", "33.33333", "33.33333", "-33.33333"]  # model default: -share
    assert q.findtext("single") == "false"


def test_single_choice_penalty_becomes_negative_fractions() -> None:
    q = _by_id(export_bytes("moodle-xml", [SC_PENALTY])[0])[SC_PENALTY.id]
    assert [a.get("fraction") for a in q.findall("answer")] == ["100", "-25", "-33.33333"]
    assert q.findtext("defaultgrade") == "2"


def test_cdata_terminator_is_split_and_text_survives() -> None:
    data, _ = export_bytes("moodle-xml", ALL_ITEMS)
    assert b"]]]]><![CDATA[>" in data or b"]]&gt;" in data
    q = _by_id(data)[SC_BASIC.id]
    text = q.findtext("questiontext/text") or ""
    assert "]]&gt;" in text and "&amp; &lt; &gt;" in text and "中" in text


def test_math_is_tex_filter_delimited() -> None:
    q = _by_id(export_bytes("moodle-xml", [SC_BASIC])[0])[SC_BASIC.id]
    text = q.findtext("questiontext/text") or ""
    assert "\\(\\omega\\)" in text and "$" not in text
    general = q.findtext("generalfeedback/text") or ""
    assert "\\[\\omega = \\sqrt{\\frac{k}{m}}.\\]" in general  # worked solution


def test_letter_references_switch_shuffling_off() -> None:
    qs = _by_id(export_bytes("moodle-xml", [SC_LETTER_REFS, SC_NO_SHUFFLE, SC_BASIC])[0])
    assert qs[SC_LETTER_REFS.id].findtext("shuffleanswers") == "false"
    assert qs[SC_NO_SHUFFLE.id].findtext("shuffleanswers") == "false"
    assert qs[SC_BASIC.id].findtext("shuffleanswers") == "true"


def test_numerical_tolerance_and_units() -> None:
    qs = _by_id(export_bytes("moodle-xml", [NUM_ABS, NUM_REL])[0])
    a = qs[NUM_ABS.id].find("answer")
    assert a is not None and a.findtext("text") == "4.9" and a.findtext("tolerance") == "0.05"
    assert qs[NUM_ABS.id].findtext("units/unit/unit_name") == "m/s^2"
    rel = qs[NUM_REL.id].find("answer")
    assert rel is not None and float(rel.findtext("tolerance") or 0) == 0.06


def test_categories_from_topics_and_generator_variants() -> None:
    data, _ = export_bytes("moodle-xml", [SC_BASIC, *VARIANT_ITEMS], category="Physics 1")
    cats = [q.findtext("category/text") for q in _questions(data) if q.get("type") == "category"]
    assert cats == [
        "$course$/Physics 1/classical-mechanics/lagrange/oscillator",
        "$course$/Physics 1/classical-mechanics/particle/linear-momentum/gen:fixture.momentum",
    ]
    qs = _questions(data)
    variant_qs = qs[qs.index(next(q for q in qs if q.findtext("category/text", "").endswith("momentum"))) + 1 :]
    assert [q.findtext("idnumber") for q in variant_qs] == [i.id for i in VARIANT_ITEMS]


def test_tags_and_metadata_tags() -> None:
    q = _by_id(export_bytes("moodle-xml", [SC_BASIC])[0])[SC_BASIC.id]
    tags = [t.findtext("text") for t in q.findall("tags/tag")]
    assert tags == ["oscillator", "fx:colon", "quizgen-difficulty:2", "quizgen-bloom:apply"]


def test_figure_is_embedded_svg() -> None:
    from tests.fixtures.export_items import FIGURE_ITEM

    q = _by_id(export_bytes("moodle-xml", [FIGURE_ITEM])[0])[FIGURE_ITEM.id]
    f = q.find("questiontext/file")
    assert f is not None and (f.get("name") or "").endswith(".svg")
    import base64

    assert base64.b64decode(f.text or "").startswith(b"<svg")


def test_per_answer_feedback() -> None:
    q = _by_id(export_bytes("moodle-xml", [SC_BASIC])[0])[SC_BASIC.id]
    fbs = [a.findtext("feedback/text") or "" for a in q.findall("answer")]
    assert fbs[0] == markup.to_html(SC_BASIC.options[0].feedback)


def test_no_invalid_xml_characters_leak() -> None:
    data, _ = export_bytes("moodle-xml", ALL_ITEMS)
    assert not re.search(rb"[\x00-\x08\x0b\x0c\x0e-\x1f]", data)


def test_golden() -> None:
    # figures are left out: their SVG comes from the renderer, which has goldens of its own
    data, _ = export_bytes("moodle-xml", [i for i in ALL_ITEMS if i.figure is None], category="quizgen")
    check_golden("moodle.xml", data)


def test_html_shortcut_matches_the_shared_parser() -> None:
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from quizgen.exporters.common import to_html

    @settings(max_examples=400, deadline=None, derandomize=True)
    @given(st.text(alphabet=st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=30)
           | st.text(alphabet="ab ,.:;{}()'\"%=-+1é中\u00a0", max_size=20))
    def check(text: str) -> None:
        assert to_html(text) == markup.to_html(text)
        assert to_html(text, inline=True) == markup.to_html(text, inline=True)

    check()

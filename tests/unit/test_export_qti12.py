"""QTI 1.2 exporter and its Canvas preset: package layout, DTD validity, Canvas conventions."""

from __future__ import annotations

import io
import zipfile
from urllib.parse import unquote

import lxml.html
import pytest
from lxml import etree
from tests.fixtures.export_items import (
    ALL_ITEMS,
    FIGURE_ITEM,
    MC_WEIGHTED,
    NUM_ABS,
    SA_CASE,
    SC_BASIC,
    SC_LETTER_REFS,
    SC_NO_SHUFFLE,
    SC_PENALTY,
    export_bytes,
)
from tests.qti_support import assert_zip_valid, check_zip_golden, need_validator

from quizgen.domain.items import Option, SingleChoiceItem
from quizgen.errors import ExportError
from quizgen.exporters.qti12 import Qti12Exporter
from quizgen.exporters.registry import get_exporter
from quizgen.markup import math_sources

Q = "{http://www.imsglobal.org/xsd/ims_qtiasiv1p2}"


def members(data: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        return {n: zf.read(n) for n in zf.namelist()}


def assessment(data: bytes) -> etree._Element:
    name = next(n for n, b in members(data).items()
                if n.endswith(".xml") and b"questestinterop" in b[:400])
    return etree.fromstring(members(data)[name])


def items_by_ident(data: bytes) -> dict[str, etree._Element]:
    return {i.get("ident"): i for i in assessment(data).iter(Q + "item")}


def meta(item: etree._Element) -> dict[str, str]:
    return {f.findtext(Q + "fieldlabel"): f.findtext(Q + "fieldentry")
            for f in item.iter(Q + "qtimetadatafield")}


@pytest.fixture(scope="module")
def canvas() -> bytes:
    return export_bytes("canvas-qti", ALL_ITEMS)[0]


@pytest.fixture(scope="module")
def plain() -> bytes:
    return export_bytes("qti12", ALL_ITEMS)[0]


def test_canvas_is_a_preset_of_qti12() -> None:
    a, b = get_exporter("qti12"), get_exporter("canvas-qti")
    assert isinstance(a, Qti12Exporter) and type(a) is type(b)
    assert b.settings.canvas and not a.settings.canvas


def test_canvas_layout(canvas: bytes) -> None:
    names = members(canvas)
    man = etree.fromstring(names["imsmanifest.xml"])
    assert etree.QName(man).namespace == "http://www.imsglobal.org/xsd/imsccv1p1/imscp_v1p1"
    hrefs = [f.get("href") for f in man.iter("{*}file")] + [
        r.get("href") for r in man.iter("{*}resource") if r.get("href")]
    assert hrefs and all(h in names for h in hrefs), hrefs
    quiz = next(r for r in man.iter("{*}resource") if r.get("type") == "imsqti_xmlv1p2")
    qid = quiz.get("identifier")
    assert f"{qid}/{qid}.xml" in names and f"{qid}/assessment_meta.xml" in names
    meta_root = etree.fromstring(names[f"{qid}/assessment_meta.xml"])
    assert etree.QName(meta_root).namespace == "http://canvas.instructure.com/xsd/cccv1p0"
    assert meta_root.findtext("{*}shuffle_answers") == "false"  # some items need fixed order
    assert any(n.startswith("web_resources/") and n.endswith(".svg") for n in names)


def test_schema_valid(canvas: bytes, plain: bytes) -> None:
    need_validator()
    statuses = assert_zip_valid(canvas, may_skip=("assessment_meta.xml",))
    assert sorted(statuses.values()).count("skip") == 1
    assert set(assert_zip_valid(plain).values()) == {"ok"}


def test_canvas_metadata_and_ascii_idents(canvas: bytes) -> None:
    expected = {"single_choice": "multiple_choice_question",
                "multiple_choice": "multiple_answers_question", "true_false": "true_false_question",
                "numeric": "numerical_question", "short_answer": "short_answer_question",
                "matching": "matching_question", "essay": "essay_question"}
    items = items_by_ident(canvas)
    for it in ALL_ITEMS:
        m = meta(items[it.id])
        assert m["question_type"] == expected[it.type]
        assert float(m["points_possible"]) == it.marks
    odd = SingleChoiceItem(id="q-ünï código/1", stem="x?", options=[
        Option(text="a", correct=True), Option(text="b")])
    data, _ = export_bytes("canvas-qti", [odd])
    for el in assessment(data).iter():
        for attr in ("ident", "respident", "linkrefid"):
            if el.get(attr) is not None:
                assert el.get(attr).isascii()


def test_canvas_numeric_range(canvas: bytes) -> None:
    item = items_by_ident(canvas)[NUM_ABS.id]
    assert float(item.findtext(f".//{Q}vargte")) == pytest.approx(4.85)
    assert float(item.findtext(f".//{Q}varlte")) == pytest.approx(4.95)
    assert float(item.findtext(f".//{Q}varequal")) == 4.9


def test_canvas_equation_images(canvas: bytes) -> None:
    item = items_by_ident(canvas)[SC_BASIC.id]
    html = item.find(f"{Q}presentation/{Q}material/{Q}mattext").text
    imgs = lxml.html.fragment_fromstring(html, create_parent="div").findall(".//img")
    eqs = [i for i in imgs if "equation_image" in i.get("class", "")]
    assert [i.get("data-equation-content") for i in eqs] == math_sources(SC_BASIC.stem)
    for img in eqs:
        tex = img.get("data-equation-content")
        assert img.get("alt") == f"LaTeX: {tex}"
        src = img.get("src")
        assert src.startswith("/equation_images/")
        assert unquote(unquote(src.split("/equation_images/")[1].split("?")[0])) == tex
    assert "$" not in html


def test_plain_qti12_keeps_tex_and_penalties(plain: bytes) -> None:
    item = items_by_ident(plain)[SC_PENALTY.id]
    sets = [float(s.text) for s in item.iter(Q + "setvar")]
    assert 100.0 in sets and -25.0 in sets
    html = items_by_ident(plain)[SC_BASIC.id].find(f".//{Q}mattext").text
    assert "\\(m\\)" in html


def test_shuffle_rules(plain: bytes) -> None:
    items = items_by_ident(plain)
    rc = items[SC_LETTER_REFS.id].find(f".//{Q}render_choice")
    assert rc.get("shuffle") == "No"
    assert [lab.get("rshuffle") for lab in rc] == [None, None, "No", "No"]
    assert items[SC_NO_SHUFFLE.id].find(f".//{Q}render_choice").get("shuffle") == "No"
    assert items[SC_BASIC.id].find(f".//{Q}render_choice").get("shuffle") == "Yes"


def test_canvas_losses_warned_and_strict() -> None:
    _, report = export_bytes("canvas-qti", [SC_PENALTY, MC_WEIGHTED, SA_CASE])
    got = {(w.item_id, w.feature) for w in report.warnings}
    assert {(SC_PENALTY.id, "negative_marks"), (MC_WEIGHTED.id, "partial_credit"),
            (SA_CASE.id, "case_sensitive")} <= got
    with pytest.raises(ExportError):
        export_bytes("canvas-qti", [SA_CASE], strict=True)
    _, report = export_bytes("qti12", [SC_PENALTY, MC_WEIGHTED, SA_CASE])
    assert not [w for w in report.warnings if w.feature != "metadata"]


def test_figure_in_package(plain: bytes) -> None:
    names = members(plain)
    assert f"media/{FIGURE_ITEM.id}.svg" in names
    html = items_by_ident(plain)[FIGURE_ITEM.id].find(f".//{Q}mattext").text
    assert f'src="media/{FIGURE_ITEM.id}.svg"' in html


def test_goldens(canvas: bytes, plain: bytes) -> None:
    check_zip_golden("canvas-qti", canvas)
    check_zip_golden("qti12", plain)

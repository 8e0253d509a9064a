"""QTI 1.2 / Canvas importer: Canvas conventions, Respondus scoring, charsets, hostile input."""

from __future__ import annotations

import io
import zipfile

import pytest

from quizgen.errors import ImportError_
from quizgen.importers.registry import get_importer

NS = "http://www.imsglobal.org/xsd/ims_qtiasiv1p2"


def doc(items: str, encoding: str = "UTF-8") -> str:
    return (f'<?xml version="1.0" encoding="{encoding}"?>\r\n<questestinterop xmlns="{NS}">'
            f'<assessment ident="A" title="T"><section ident="root_section">{items}'
            "</section></assessment></questestinterop>")


CANVAS_MC = """<item ident="q1" title="Q"><itemmetadata><qtimetadata>
<qtimetadatafield><fieldlabel>question_type</fieldlabel><fieldentry>multiple_choice_question</fieldentry></qtimetadatafield>
<qtimetadatafield><fieldlabel>points_possible</fieldlabel><fieldentry>2.0</fieldentry></qtimetadatafield>
</qtimetadata></itemmetadata><presentation><material><mattext texttype="text/html">&lt;div&gt;&lt;p&gt;Solve &lt;img class="equation_image" title="x^2" src="/equation_images/x%255E2?scale=1" alt="LaTeX: x^2" data-equation-content="x^2" /&gt; \\(y\\) caf\u00e9&lt;/p&gt;&lt;/div&gt;</mattext></material>
<response_lid ident="response1" rcardinality="Single"><render_choice>
<response_label ident="11"><material><mattext texttype="text/plain">one</mattext></material></response_label>
<response_label ident="22"><material><mattext texttype="text/plain">two</mattext></material></response_label>
</render_choice></response_lid></presentation><resprocessing><outcomes>
<decvar maxvalue="100" minvalue="0" varname="SCORE" vartype="Decimal"/></outcomes>
<respcondition continue="Yes"><conditionvar><varequal respident="response1">11</varequal></conditionvar>
<displayfeedback feedbacktype="Response" linkrefid="11_fb"/></respcondition>
<respcondition continue="No"><conditionvar><varequal respident="response1">22</varequal></conditionvar>
<setvar action="Set" varname="SCORE">100</setvar></respcondition></resprocessing>
<itemfeedback ident="11_fb"><flow_mat><material><mattext texttype="text/html">&lt;p&gt;no&lt;/p&gt;</mattext></material></flow_mat></itemfeedback>
<itemfeedback ident="general_fb"><flow_mat><material><mattext texttype="text/html">&lt;p&gt;see notes&lt;/p&gt;</mattext></material></flow_mat></itemfeedback>
</item>"""
CALC = """<item ident="q2" title="C"><itemmetadata><qtimetadata><qtimetadatafield>
<fieldlabel>question_type</fieldlabel><fieldentry>calculated_question</fieldentry>
</qtimetadatafield></qtimetadata></itemmetadata><presentation><material><mattext>x</mattext>
</material></presentation></item>"""


def test_canvas_item_with_equation_image_and_feedback() -> None:
    res = get_importer("canvas-qti").read(doc(CANVAS_MC + CALC).encode(), filename="q.xml")
    (item,) = res.items
    assert item.stem == "Solve $x^2$ $y$ café" and item.marks == 2.0
    assert [o.text for o in item.options] == ["one", "two"] and item.options[1].correct
    assert item.options[0].feedback == "no" and item.general_feedback == "see notes"
    (skip,) = [p for p in res.problems if "calculated_question" in p.message]
    assert skip.location.file == "q.xml" and skip.location.line > 1 and res.skipped == 1


def test_declared_latin1_is_decoded() -> None:
    data = doc(CANVAS_MC).encode("utf-8").replace(b"UTF-8", b"ISO-8859-1", 1)
    data = data.replace("café".encode(), "café".encode("latin-1"))
    (item,) = get_importer("qti12").read(data, filename="q.xml").items
    assert item.stem.endswith("café")


RESPONDUS_MA = """<item ident="QUE_1" title="t"><presentation><material><mattext texttype="text/html">
<![CDATA[Pick <b>two</b>]]></mattext></material><response_lid ident="RL" rcardinality="Multiple">
<render_choice shuffle="No"><response_label ident="A"><material><mattext>a</mattext></material>
</response_label><response_label ident="B"><material><mattext>b</mattext></material></response_label>
<response_label ident="C"><material><mattext>c</mattext></material></response_label></render_choice>
</response_lid></presentation><resprocessing><outcomes><decvar varname="que_score" vartype="Decimal"/>
</outcomes><respcondition><conditionvar><varequal respident="RL">A</varequal></conditionvar>
<setvar varname="que_score" action="Add">3</setvar></respcondition><respcondition><conditionvar>
<varequal respident="RL">B</varequal></conditionvar><setvar varname="que_score" action="Add">1</setvar>
</respcondition><respcondition><conditionvar><varequal respident="RL">C</varequal></conditionvar>
<setvar varname="que_score" action="Add">-2</setvar></respcondition></resprocessing></item>"""


def test_respondus_weighted_multiple_answer() -> None:
    (item,) = get_importer("qti12").read(doc(RESPONDUS_MA).encode(), filename="r.xml").items
    assert item.type == "multiple_choice" and item.stem == "Pick **two**" and not item.shuffle
    assert item.fractions() == [75.0, 25.0, -50.0] and item.marks == 4.0


def test_zip_and_refusals() -> None:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("quiz.xml", doc(CANVAS_MC))
    assert len(get_importer("canvas-qti").read(buf.getvalue(), filename="p.zip").items) == 1
    with pytest.raises(ImportError_, match="holds no items"):
        get_importer("qti12").read(doc("").encode(), filename="e.xml")
    with pytest.raises(ImportError_, match="not a QTI 1.2"):
        get_importer("qti12").read(b"<quiz/>", filename="m.xml")
    with pytest.raises(ImportError_, match="entities"):
        get_importer("qti12").read(b'<!DOCTYPE q [<!ENTITY e SYSTEM "file:///etc/passwd">]>'
                                   b"<questestinterop>&e;</questestinterop>", filename="x.xml")


def test_solution_in_general_feedback_comes_back() -> None:
    """The generic package puts the solution into ``general_fb``; it imports as the solution."""
    from tests.fixtures.export_items import SC_BASIC, export_bytes

    data, _ = export_bytes("qti12", [SC_BASIC])
    (item,) = get_importer("qti12").read(data, filename="p.zip").items
    assert item.explanation.startswith("Newton:")
    assert item.general_feedback.startswith("See the oscillator notes")
    assert "Newton" not in item.general_feedback

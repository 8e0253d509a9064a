"""The test-side QTI evaluators follow the specifications' own examples and defaults.

These pin the evaluators (tests/qti_rp_eval.py, tests/qti12_rp_eval.py) to the spec text, so
the scoring tests that rely on them check the exporters against QTI, not against themselves.
"""

from __future__ import annotations

import pytest
from lxml import etree
from tests.qti12_rp_eval import Qti12Item, Unsupported
from tests.qti_rp_eval import QtiItem
from tests.qti_rp_eval import Unsupported as Unsupported2

V21 = "http://www.imsglobal.org/xsd/imsqti_v2p1"
V30 = "http://www.imsglobal.org/xsd/imsqtiasi_v3p0"


def item21(decl: str, rp: str, outcome: str = "") -> QtiItem:
    return QtiItem.parse(f"""<assessmentItem xmlns="{V21}" identifier="x" title="x"
 adaptive="false" timeDependent="false">{decl}
 <outcomeDeclaration identifier="SCORE" cardinality="single" baseType="float"/>{outcome}
 <responseProcessing>{rp}</responseProcessing></assessmentItem>""".encode())


MAP_RP = """<responseCondition><responseIf><isNull><variable identifier="RESPONSE"/></isNull>
<setOutcomeValue identifier="SCORE"><baseValue baseType="float">0</baseValue></setOutcomeValue>
</responseIf><responseElse><setOutcomeValue identifier="SCORE">
<mapResponse identifier="RESPONSE"/></setOutcomeValue></responseElse></responseCondition>"""


def test_map_response_counts_each_value_once() -> None:
    """The spec's example: A,B,C,D → 0,1,0.5,0; {C,B} → 1.5 and {B,B,C} → 1.5, not 2.5."""
    q = item21("""<responseDeclaration identifier="RESPONSE" cardinality="multiple"
 baseType="identifier"><mapping defaultValue="0"><mapEntry mapKey="A" mappedValue="0"/>
 <mapEntry mapKey="B" mappedValue="1"/><mapEntry mapKey="C" mappedValue="0.5"/>
 <mapEntry mapKey="D" mappedValue="0"/></mapping></responseDeclaration>""", MAP_RP)
    assert q.score(["C"]) == 0.5 and q.score(["C", "B"]) == 1.5
    assert q.score(["B", "B", "C"]) == 1.5 and q.score(None) == 0


def test_mapping_bounds_default_and_case() -> None:
    q = item21("""<responseDeclaration identifier="RESPONSE" cardinality="multiple"
 baseType="identifier"><mapping defaultValue="-1" lowerBound="0" upperBound="2">
 <mapEntry mapKey="A" mappedValue="2"/><mapEntry mapKey="B" mappedValue="1.5"/></mapping>
 </responseDeclaration>""", MAP_RP)
    assert q.score(["A", "B"]) == 2 and q.score(["Z"]) == 0 and q.score(["A", "Z"]) == 1
    s = item21("""<responseDeclaration identifier="RESPONSE" cardinality="single"
 baseType="string"><mapping defaultValue="0"><mapEntry mapKey="Lagrange" mappedValue="1"
 caseSensitive="false"/><mapEntry mapKey="L" mappedValue="1" caseSensitive="true"/></mapping>
 </responseDeclaration>""", MAP_RP)
    assert s.score("lagrange") == 1 and s.score("L") == 1 and s.score("l") == 0


def _cond(expr: str) -> str:
    return (f"<responseCondition><responseIf>{expr}<setOutcomeValue identifier=\"SCORE\">"
            "<baseValue baseType=\"float\">1</baseValue></setOutcomeValue></responseIf>"
            "<responseElse><setOutcomeValue identifier=\"SCORE\"><baseValue baseType=\"float\">"
            "0</baseValue></setOutcomeValue></responseElse></responseCondition>")


FLOAT = """<responseDeclaration identifier="RESPONSE" cardinality="single" baseType="float">
<correctResponse><value>-10</value></correctResponse></responseDeclaration>"""


def test_equal_tolerance_window_is_around_the_first_operand() -> None:
    def eq(mode: str, tol: str, first: str, second: str, extra: str = "") -> QtiItem:
        return item21(FLOAT, _cond(f'<equal toleranceMode="{mode}" tolerance="{tol}" {extra}>'
                                   f"{first}{second}</equal>"))

    var, key = '<variable identifier="RESPONSE"/>', '<correct identifier="RESPONSE"/>'
    around_key = eq("relative", "10", key, var)  # [-10 * 0.9, -10 * 1.1] = [-9, -11]: empty
    assert around_key.score("-10") == 0 and around_key.score("-9.5") == 0
    absolute = eq("absolute", "1 2", key, var)  # [-11, -8]
    assert [absolute.score(x) for x in ("-11", "-8", "-11.01", "-7.99")] == [1, 1, 0, 0]
    open_ends = eq("absolute", "1", key, var, 'includeLowerBound="false"')
    assert open_ends.score("-11") == 0 and open_ends.score("-9") == 1


def test_null_logic() -> None:
    var = '<variable identifier="RESPONSE"/>'
    gte = f'<gte>{var}<baseValue baseType="float">0</baseValue></gte>'
    false = '<baseValue baseType="boolean">false</baseValue>'
    true = '<baseValue baseType="boolean">true</baseValue>'
    # and(NULL, false) is false, and(NULL, true) is NULL (not true): both score 0 on no answer
    assert item21(FLOAT, _cond(f"<and>{gte}{false}</and>")).score(None) == 0
    assert item21(FLOAT, _cond(f"<and>{gte}{true}</and>")).score(None) == 0
    assert item21(FLOAT, _cond(f"<or>{gte}{true}</or>")).score(None) == 1  # or(NULL, true)
    assert item21(FLOAT, _cond(f"<not>{gte}</not>")).score(None) == 0  # not(NULL) is NULL
    assert item21(FLOAT, _cond(f"<isNull>{var}</isNull>")).score(None) == 1


def test_v3_names_and_unknown_operators() -> None:
    q = QtiItem.parse(f"""<qti-assessment-item xmlns="{V30}" identifier="x" title="x"
 adaptive="false" time-dependent="false"><qti-response-declaration identifier="RESPONSE"
 cardinality="single" base-type="float"/><qti-outcome-declaration identifier="SCORE"
 cardinality="single" base-type="float"/><qti-response-processing><qti-response-condition>
 <qti-response-if><qti-lte><qti-variable identifier="RESPONSE"/><qti-base-value
 base-type="float">-2.5</qti-base-value></qti-lte><qti-set-outcome-value identifier="SCORE">
 <qti-base-value base-type="float">2</qti-base-value></qti-set-outcome-value></qti-response-if>
 </qti-response-condition></qti-response-processing></qti-assessment-item>""".encode())
    assert q.score("-2.5") == 2 and q.score("-2.4") == 0
    with pytest.raises(Unsupported2):
        item21(FLOAT, _cond('<roundTo figures="2"><variable identifier="RESPONSE"/></roundTo>'
                            )).score("1")


# --- QTI 1.2 --------------------------------------------------------------------------------


def item12(body: str) -> Qti12Item:
    return Qti12Item.parse(etree.fromstring(f"""<item ident="i"><presentation>
<response_lid ident="r1" rcardinality="Single"/><response_lid ident="r2" rcardinality="Single"/>
</presentation><resprocessing><outcomes><decvar varname="SCORE" vartype="Decimal"
 maxvalue="100" minvalue="0"/></outcomes>{body}</resprocessing></item>""".encode()))


def test_qti12_continue_defaults_to_no() -> None:
    rules = ("<respcondition><conditionvar><varequal respident=\"r1\">A</varequal>"
             "</conditionvar><setvar action=\"Add\">50</setvar></respcondition>"
             "<respcondition><conditionvar><varequal respident=\"r2\">B</varequal>"
             "</conditionvar><setvar action=\"Add\">50</setvar></respcondition>")
    assert item12(rules).score({"r1": "A", "r2": "B"}) == 50  # stops after the first match
    assert item12(rules.replace("<respcondition>", '<respcondition continue="Yes">')).score(
        {"r1": "A", "r2": "B"}) == 100


def test_qti12_tests_side_by_side_must_all_hold() -> None:
    both = ("<respcondition><conditionvar><varequal respident=\"r1\">A</varequal>"
            "<varequal respident=\"r1\">B</varequal></conditionvar>"
            "<setvar>100</setvar></respcondition>")
    assert item12(both).score({"r1": "A"}) == 0
    either = both.replace("<conditionvar>", "<conditionvar><or>").replace(
        "</conditionvar>", "</or></conditionvar>")
    assert item12(either).score({"r1": "a"}) == 100  # case="No" by default
    assert item12(either.replace('">A<', '" case="Yes">A<')).score({"r1": "a"}) == 0


def test_qti12_limits_and_other() -> None:
    rules = ('<respcondition continue="Yes"><conditionvar><other/></conditionvar>'
             '<setvar action="Add">150</setvar><displayfeedback linkrefid="general_fb"/>'
             '</respcondition><respcondition><conditionvar><not><varequal respident="r1">A'
             '</varequal></not></conditionvar><setvar action="Subtract">500</setvar>'
             '</respcondition>')
    out = item12(rules).run({"r1": "A"})
    assert out.score == 100 and out.feedback == ["general_fb"]  # held to maxvalue
    assert item12(rules).score({"r1": "B"}) == 0  # held to minvalue
    with pytest.raises(Unsupported):
        item12("<respcondition><conditionvar><varsubset respident=\"r1\">A</varsubset>"
               "</conditionvar></respcondition>").score({"r1": "A"})

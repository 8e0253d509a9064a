"""Exported QTI items score right in a spec-following engine (the evaluators in tests/).

Every numeric item is probed at its key, at both bounds and just inside and outside each
bound (negative keys, absolute, relative and combined tolerances, tiny and large values);
choice, true/false, short-answer and matching items are checked the same way, in QTI 2.1,
3.0, 1.2 and the Canvas preset.
"""

from __future__ import annotations

import io
import zipfile

import pytest
from lxml import etree
from tests.fixtures.export_items import ALL_ITEMS, ESSAY_ITEM, MATCH_ITEM, SA_ITEM, export_bytes
from tests.qti12_rp_eval import Qti12Item
from tests.qti_rp_eval import QtiItem
from tests.qti_scoring import check_qti12, check_v2, numeric_probes, qti12_items, v2_items

from quizgen.domain.items import (
    Item,
    MatchingAnswer,
    MatchingItem,
    MatchPair,
    NumericAnswer,
    NumericItem,
    Option,
    SingleChoiceItem,
)
from quizgen.exporters.qti_common import ncname, plain_title


def _num(ident: str, value: float, *, abs_tol: float | None = None,
         rel_tol: float | None = None, marks: float = 1.0) -> NumericItem:
    return NumericItem(id=ident, stem=f"Find the value ({ident}).", marks=marks,
                       answer=NumericAnswer(value=value, tolerance_abs=abs_tol,
                                            tolerance_rel=rel_tol))


NUMERIC = [
    _num("n-rel-16", 16, rel_tol=0.01),
    _num("n-rel-neg", -3.0, rel_tol=0.02),
    _num("n-abs-neg", -4.9, abs_tol=0.05, marks=2),
    _num("n-abs-pos", 4.9, abs_tol=0.05),
    _num("n-zero-abs", 0.0, abs_tol=0.1),
    _num("n-tiny-neg-rel", -1.602e-19, rel_tol=0.01),
    _num("n-tiny-abs", 6.674e-11, abs_tol=1e-13),
    _num("n-large-rel", 2.998e8, rel_tol=0.005),
    _num("n-exact-neg", -7),
    _num("n-exact-frac", 0.1),
    _num("n-both", -2.5, abs_tol=0.01, rel_tol=0.02),
    _num("n-sigfig", 38.1013, rel_tol=0.01),
]
MATCH_FOUR = MatchingItem(
    id="m-four", stem="Match each quantity with its unit.",
    answer=MatchingAnswer(pairs=[MatchPair(prompt="force", match="N"),
                                 MatchPair(prompt="energy", match="J"),
                                 MatchPair(prompt="power", match="W"),
                                 MatchPair(prompt="momentum", match="kg m/s")],
                          distractors=["Pa"]))
ITEMS: list[Item] = [*ALL_ITEMS, *NUMERIC, MATCH_FOUR]


@pytest.mark.parametrize("fmt", ["qti21", "qti30"])
def test_v2_items_score_right(fmt: str) -> None:
    data, _ = export_bytes(fmt, ITEMS)
    runs, bad = check_v2(ITEMS, data, lambda i: ncname(i.id))
    assert runs > 200
    assert not bad, "\n".join(map(str, bad[:20]))


@pytest.mark.parametrize("fmt", ["qti12", "canvas-qti"])
def test_qti12_items_score_right(fmt: str) -> None:
    data, _ = export_bytes(fmt, ITEMS)
    runs, bad = check_qti12(ITEMS, data, canvas=fmt == "canvas-qti")
    assert runs > 150
    assert not bad, "\n".join(map(str, bad[:20]))


@pytest.mark.parametrize("fmt", ["qti21", "qti30"])
def test_issue_example_key_16_one_percent(fmt: str) -> None:
    """Key 16 at 1 %: 15.84 and 16.16 are right, 15.83 and 16.1608 are wrong."""
    data, _ = export_bytes(fmt, [NUMERIC[0]])
    q = v2_items(data)["n-rel-16"]
    assert [q.score(r) for r in ("15.84", "16.16", "15.83", "16.1608", "16")] == [1, 1, 0, 0, 1]


def test_negative_key_can_be_right() -> None:
    for fmt in ("qti21", "qti30"):
        data, _ = export_bytes(fmt, [NUMERIC[1]])
        q = v2_items(data)["n-rel-neg"]
        assert q.score("-3") == 1 and q.score("-3.06") == 1 and q.score("-2.94") == 1
        assert q.score("-3.07") == 0 and q.score("3") == 0


def test_probes_cover_both_sides() -> None:
    probes = numeric_probes(NUMERIC[1].answer)
    assert sum(ok for _, ok in probes) == 5 and sum(not ok for _, ok in probes) == 2
    assert ("-3.06", True) in probes and ("-2.94", True) in probes


_RELATIVE_AROUND_RESPONSE = b"""<assessmentItem xmlns="http://www.imsglobal.org/xsd/imsqti_v2p1"
 identifier="x" title="x" adaptive="false" timeDependent="false">
<responseDeclaration identifier="RESPONSE" cardinality="single" baseType="float">
<correctResponse><value>16</value></correctResponse></responseDeclaration>
<outcomeDeclaration identifier="SCORE" cardinality="single" baseType="float"/>
<responseProcessing><responseCondition><responseIf>
<equal toleranceMode="relative" tolerance="1"><variable identifier="RESPONSE"/>
<correct identifier="RESPONSE"/></equal>
<setOutcomeValue identifier="SCORE"><baseValue baseType="float">1</baseValue></setOutcomeValue>
</responseIf></responseCondition></responseProcessing></assessmentItem>"""


def test_evaluator_builds_the_tolerance_window_around_the_first_operand() -> None:
    """The spec's ``equal``: the window is around the first expression, as engines do it."""
    q = QtiItem.parse(_RELATIVE_AROUND_RESPONSE)
    assert q.score("15.84") == 0 and q.score("16.1608") == 1  # the issue's engine results


# --- QTI 1.2 details ----------------------------------------------------------------------------


def _qti12(fmt: str, items: list[Item]) -> list[Qti12Item]:
    data, _ = export_bytes(fmt, items)
    return qti12_items(data)


@pytest.mark.parametrize("fmt", ["qti12", "canvas-qti"])
def test_qti12_matching_full_marks_and_short_answer_alternatives(fmt: str) -> None:
    match, sa = _qti12(fmt, [MATCH_FOUR, SA_ITEM])
    right = {f"response_{k + 1}": str(1001 + k) for k in range(4)}
    assert match.score(right) == 100
    for acc in SA_ITEM.answer.accepted:
        assert sa.score({"response1": acc}) == 100


def test_qti12_solution_shown_as_general_feedback() -> None:
    items = [i for i in ALL_ITEMS if i.explanation.strip()]
    assert len(items) >= 4
    for fmt in ("qti12", "canvas-qti"):
        for item, q in zip(items, _qti12(fmt, items), strict=True):
            outcome = q.run({})
            assert "general_fb" in outcome.feedback, (fmt, item.id)
            text = q.feedback_text("general_fb")
            first_words = item.explanation.split("$")[0].split()[:2]
            assert " ".join(first_words) in " ".join(text.split()), (fmt, item.id, text)
            assert not [e for e in q.item.iter() if isinstance(e.tag, str)
                        and etree.QName(e).localname == "solution"]


# --- titles, manifest, essays --------------------------------------------------------------------

LONG_FORMULA = SingleChoiceItem(
    id="t-formula",
    stem="A bead slides on a rotating hoop of radius $R$ with the Lagrangian "
         "$L = \\frac{1}{2} m R^2 (\\dot\\theta^2 + \\omega^2 \\sin^2\\theta) + m g R \\cos\\theta$ "
         "**for all** times; find the equilibria.",
    options=[Option(text="one", correct=True), Option(text="two")])


def test_titles_are_plain_text_cut_at_a_word() -> None:
    title = plain_title(LONG_FORMULA)
    assert "$" not in title and "\\" not in title and "*" not in title
    assert title.endswith("…") and len(title) <= 80
    assert title == "A bead slides on a rotating hoop of radius R with the Lagrangian…"
    short = plain_title(SingleChoiceItem(id="s", stem="Is $\\omega^2 = k/m$ **right**?",
                                         options=[Option(text="a", correct=True),
                                                  Option(text="b")]))
    assert short == "Is ω² = k/m right?"


@pytest.mark.parametrize("fmt", ["qti12", "canvas-qti", "qti21", "qti30"])
def test_exported_titles_are_plain(fmt: str) -> None:
    data, _ = export_bytes(fmt, [LONG_FORMULA, *ALL_ITEMS])
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        titles = [el.get("title") or "" for n in zf.namelist() if n.endswith(".xml")
                  for el in etree.fromstring(zf.read(n)).iter()
                  if isinstance(el.tag, str) and etree.QName(el).localname in (
                      "item", "assessmentItem", "qti-assessment-item")]
    assert len(titles) == len(ALL_ITEMS) + 1
    for t in titles:
        assert "$" not in t and "\\" not in t and len(t) <= 80, t


def test_qti21_manifest_declares_xsi() -> None:
    data, _ = export_bytes("qti21", [MATCH_ITEM])
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        raw = zf.read("imsmanifest.xml")
    root = etree.fromstring(raw)
    assert root.nsmap.get("xsi") == "http://www.w3.org/2001/XMLSchema-instance"
    assert b'xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"' in raw.split(b">", 2)[1]


def test_qti30_essay_is_human_scored() -> None:
    data, _ = export_bytes("qti30", [ESSAY_ITEM, MATCH_ITEM])
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        essay = etree.fromstring(zf.read(f"items/{ESSAY_ITEM.id}.xml"))
        match = etree.fromstring(zf.read(f"items/{MATCH_ITEM.id}.xml"))

    def score_decl(root: etree._Element) -> etree._Element:
        return next(e for e in root if etree.QName(e).localname == "qti-outcome-declaration"
                    and e.get("identifier") == "SCORE")

    assert score_decl(essay).get("external-scored") == "human"
    assert score_decl(match).get("external-scored") is None

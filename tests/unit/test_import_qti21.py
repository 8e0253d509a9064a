"""QTI 2.1/2.2 importer: items, packages, folders, unsupported constructs, hostile input."""

from __future__ import annotations

import base64
import io
import zipfile
from pathlib import Path

import pytest
from tests.fixtures.export_items import ALL_ITEMS, SC_BASIC, export_bytes

from quizgen.errors import ImportError_
from quizgen.importers.registry import get_importer

NS21 = "http://www.imsglobal.org/xsd/imsqti_v2p1"
NS22 = "http://www.imsglobal.org/xsd/imsqti_v2p2"
PNG = base64.b64encode(b"\x89PNG\r\n\x1a\n" + b"\0" * 16).decode()


def choice_item(ns: str = NS21, body_extra: str = "", ident: str = "it1") -> bytes:
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<assessmentItem xmlns="{ns}" xmlns:m="http://www.w3.org/1998/Math/MathML" identifier="{ident}"
  title="t" adaptive="false" timeDependent="false">
  <responseDeclaration identifier="RESPONSE" cardinality="single" baseType="identifier">
    <correctResponse><value>B</value></correctResponse>
  </responseDeclaration>
  <outcomeDeclaration identifier="SCORE" cardinality="single" baseType="float"/>
  <itemBody>
    <p>Which is <em>right</em> for <m:math><m:msup><m:mi>x</m:mi><m:mn>2</m:mn></m:msup></m:math>?
    {body_extra}</p>
    <choiceInteraction responseIdentifier="RESPONSE" shuffle="true" maxChoices="1">
      <prompt>Pick one.</prompt>
      <simpleChoice identifier="A">alpha</simpleChoice>
      <simpleChoice identifier="B">beta &amp; gamma</simpleChoice>
      <simpleChoice identifier="C" fixed="true">none of these</simpleChoice>
    </choiceInteraction>
  </itemBody>
  <responseProcessing template="http://www.imsglobal.org/question/qti_v2p1/rptemplates/match_correct"/>
</assessmentItem>""".encode()


GAP = f"""<assessmentItem xmlns="{NS21}" identifier="gap" title="g" adaptive="false"
 timeDependent="false"><responseDeclaration identifier="RESPONSE" cardinality="multiple"
 baseType="directedPair"/><itemBody><gapMatchInteraction responseIdentifier="RESPONSE">
 <gapText identifier="W" matchMax="1">w</gapText><p>a <gap identifier="G1"/></p>
 </gapMatchInteraction></itemBody></assessmentItem>""".encode()


def zip_of(members: dict[str, bytes]) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        for n, d in members.items():
            zf.writestr(n, d)
    return buf.getvalue()


def test_single_item_file() -> None:
    res = get_importer("qti21").read(choice_item(), filename="it.xml")
    (item,) = res.items
    assert item.type == "single_choice" and item.id == "it1"
    assert item.stem.startswith("Which is *right* for $x^2$?")
    assert "Pick one." in item.stem
    assert [o.text for o in item.options] == ["alpha", "beta & gamma", "none of these"]
    assert item.correct_index() == 1 and item.options[2].fixed_position
    assert any("approximately" in p.message for p in res.problems)  # MathML without TeX


def test_qti22_namespace_accepted() -> None:
    res = get_importer("qti21").read(choice_item(NS22), filename="it.xml")
    assert len(res.items) == 1


def test_base64_image_becomes_asset_with_bytes() -> None:
    img = f'<img src="data:image/png;base64,{PNG}" alt="a plot"/>'
    res = get_importer("qti21").read(choice_item(body_extra=img), filename="it.xml")
    (item,) = res.items
    (asset,) = item.assets
    assert asset.alt == "a plot" and asset.media_type == "image/png"
    assert res.files[asset.path].startswith(b"\x89PNG")


def test_package_with_unsupported_item_imports_the_rest() -> None:
    data = zip_of({"a.xml": choice_item(), "b/gap.xml": GAP})
    res = get_importer("qti21").read(data, filename="pkg.zip")
    assert [i.id for i in res.items] == ["it1"] and res.skipped == 1
    (prob,) = [p for p in res.problems if "gapMatchInteraction" in p.message]
    assert prob.location.file == "pkg.zip!b/gap.xml" and prob.location.line > 0


def test_folder_import(tmp_path: Path) -> None:
    data, _ = export_bytes("qti21", ALL_ITEMS)
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        zf.extractall(tmp_path)  # test fixture written by us, not an untrusted import
    res = get_importer("qti21").read_path(tmp_path)
    assert [i.id for i in res.items] == [i.id for i in ALL_ITEMS]
    assert next(i for i in res.items if i.id == SC_BASIC.id).explanation == SC_BASIC.explanation


@pytest.mark.parametrize("data,match", [
    (b'<?xml version="1.0"?><!DOCTYPE a [<!ENTITY x "y">]><a>&x;</a>', "entities"),
    (b"<assessmentItem xmlns='http://www.imsglobal.org/xsd/imsqti_v2p1'><oops>", "well-formed"),
    (b"<root/>", "not a QTI"),
    (b"\x00\x01garbage", "well-formed|not a QTI"),
])
def test_hostile_or_malformed_refused(data: bytes, match: str) -> None:
    with pytest.raises(ImportError_, match=match):
        get_importer("qti21").read(data, filename="bad.xml")


def test_zip_slip_refused_whole() -> None:
    data = zip_of({"a.xml": choice_item(), "../evil.xml": choice_item()})
    with pytest.raises(ImportError_, match="climbs"):
        get_importer("qti21").read(data, filename="pkg.zip")


def test_billion_laughs_in_package_refused() -> None:
    bomb = (b'<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
            b'<!ENTITY lol2 "&lol;&lol;">]><lolz>&lol2;</lolz>')
    with pytest.raises(ImportError_, match="entities"):
        get_importer("qti21").read(zip_of({"a.xml": bomb}), filename="pkg.zip")


def test_numeric_bounds_read_as_key_and_tolerance() -> None:
    """Explicit ``gte``/``lte`` bounds (what quizgen writes) give the key ± the half-width."""
    from quizgen.domain.items import NumericAnswer, NumericItem

    items = [NumericItem(id=f"b{k}", stem="Find it.", answer=a) for k, a in enumerate([
        NumericAnswer(value=-3.0, tolerance_rel=0.02),
        NumericAnswer(value=4.9, tolerance_abs=0.05),
        NumericAnswer(value=-1.602e-19, tolerance_rel=0.01),
        NumericAnswer(value=7.0),
    ])]
    for fmt in ("qti21", "qti30"):
        data, _ = export_bytes(fmt, items)
        back = {i.id: i.answer for i in get_importer(fmt).read(data, filename="p.zip").items}
        assert back["b0"].value == -3.0 and back["b0"].tolerance_abs == pytest.approx(0.06)
        assert back["b1"].value == 4.9 and back["b1"].tolerance_abs == pytest.approx(0.05)
        assert back["b2"].tolerance_abs == pytest.approx(1.602e-21, rel=1e-9)
        assert back["b3"].value == 7.0 and not back["b3"].tolerance_abs
        assert not any(a.tolerance_rel for a in back.values())


def test_numeric_range_without_correct_response() -> None:
    """Another tool's item with only ``gte``/``lte`` bounds: the midpoint is the key."""
    xml = f"""<assessmentItem xmlns="{NS21}" identifier="rng" title="r" adaptive="false"
 timeDependent="false"><responseDeclaration identifier="RESPONSE" cardinality="single"
 baseType="float"/><outcomeDeclaration identifier="SCORE" cardinality="single"
 baseType="float"/><itemBody><p>g in m/s^2?</p><p><textEntryInteraction
 responseIdentifier="RESPONSE"/></p></itemBody><responseProcessing><responseCondition>
 <responseIf><and><gte><variable identifier="RESPONSE"/><baseValue baseType="float">-9.9
 </baseValue></gte><lte><variable identifier="RESPONSE"/><baseValue baseType="float">-9.7
 </baseValue></lte></and><setOutcomeValue identifier="SCORE"><baseValue
 baseType="float">1</baseValue></setOutcomeValue></responseIf></responseCondition>
 </responseProcessing></assessmentItem>""".encode()
    (item,) = get_importer("qti21").read(xml, filename="r.xml").items
    assert item.answer.value == pytest.approx(-9.8)
    assert item.answer.tolerance_abs == pytest.approx(0.1)


def test_item_walks_equal_a_plain_walk_of_the_tree() -> None:
    """The reader's walks (each element's name read once, each subtree walked once) find
    what a walk of the tree calling ``localname`` on every node finds, in the same order;
    comments, processing instructions and entities are not elements in either."""
    from lxml import etree

    from quizgen.importers import qti21 as reader
    from quizgen.importers.qti_common import QtiImportResult, localname

    package, _ = export_bytes("qti30", ALL_ITEMS)
    with zipfile.ZipFile(io.BytesIO(package)) as zf:
        bodies = [zf.read(n) for n in zf.namelist() if n.startswith("items/")]
    bodies.append(choice_item(body_extra="<!-- a comment --><?pi x?>"))
    names = 0
    for body in bodies:
        root = etree.fromstring(body)
        r = reader.ItemReader(root, where="x", member="m.xml", archive=None,
                              result=QtiImportResult(), used_ids=set())
        for el in root.iter(etree.Element):
            plain = [(c, localname(c)) for c in el.iter() if isinstance(c.tag, str)]
            assert r.walk(el) == plain
            assert r.walk(el) is r.walk(el)  # walked once
            for name in {n for _, n in plain}:
                found = [c for c, n in plain if n == name]
                assert r.findall(el, name) == found
                assert r.find(el, name) is found[0]
                assert reader._find(el, name) is found[0]
                assert reader._findall(el, name) == found
                names += 1
        assert r.find(root, "noSuchElement") is None
    assert names > 1000

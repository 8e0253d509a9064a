"""QTI 3.0 exporter: qti- vocabulary, namespaces, schema validity, references, MathML."""

from __future__ import annotations

import io
import zipfile

import pytest
from lxml import etree
from tests.fixtures.export_items import (
    ALL_ITEMS,
    ESSAY_ITEM,
    MATCH_ITEM,
    SC_BASIC,
    SC_LETTER_REFS,
    export_bytes,
)
from tests.qti_support import assert_zip_valid, check_zip_golden, need_validator, v2_integrity

from quizgen.exporters.registry import get_exporter
from quizgen.render.mathml import tex_from_mathml

NS = "http://www.imsglobal.org/xsd/imsqtiasi_v3p0"
Q = f"{{{NS}}}"
M = "{http://www.w3.org/1998/Math/MathML}"


def members(data: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        return {n: zf.read(n) for n in zf.namelist()}


@pytest.fixture(scope="module")
def package() -> bytes:
    data, _ = export_bytes("qti30", ALL_ITEMS)
    return data


def item(package: bytes, ident: str) -> etree._Element:
    return etree.fromstring(members(package)[f"items/{ident}.xml"])


def test_vocabulary_and_namespaces(package: bytes) -> None:
    root = item(package, SC_BASIC.id)
    assert root.tag == Q + "qti-assessment-item"
    assert root.get("time-dependent") == "false"
    names = {etree.QName(e).localname for e in root.iter() if isinstance(e.tag, str)
             and etree.QName(e).namespace == NS}
    qti = {n for n in names if n not in {"p", "em", "strong", "code", "ul", "li", "img"}}
    assert all(n.startswith("qti-") for n in qti), qti
    assert {"qti-choice-interaction", "qti-simple-choice", "qti-modal-feedback"} <= qti
    man = etree.fromstring(members(package)["imsmanifest.xml"])
    assert etree.QName(man).namespace == "http://www.imsglobal.org/xsd/qti/qtiv3p0/imscp_v1p1"
    assert {r.get("type") for r in man.iter("{*}resource")} == {
        "imsqti_item_xmlv3p0", "imsqti_test_xmlv3p0"}
    assert get_exporter("qti30").capabilities.math == "mathml"


def test_schema_valid(package: bytes) -> None:
    need_validator()
    assert set(assert_zip_valid(package).values()) == {"ok"}


def test_no_data_attributes(package: bytes) -> None:
    # the bundled SBAC-profile XSD rejects data-* attributes; keep output portable
    for name, body in members(package).items():
        if name.endswith(".xml"):
            assert b" data-" not in body, name


def test_referential_integrity(package: bytes) -> None:
    assert v2_integrity(package) == []


def test_mathml_annotation_and_shuffle(package: bytes) -> None:
    root = item(package, SC_BASIC.id)
    assert "\\omega" in [tex_from_mathml(m) for m in root.iter(M + "math")]
    ci = next(item(package, SC_LETTER_REFS.id).iter(Q + "qti-choice-interaction"))
    assert ci.get("shuffle") == "false"
    assert [c.get("fixed") for c in ci] == [None, None, "true", "true"]


def test_match_and_essay(package: bytes) -> None:
    root = item(package, MATCH_ITEM.id)
    sets = list(root.iter(Q + "qti-simple-match-set"))
    assert len(sets) == 2 and len(sets[1]) == 5  # 3 matches + 2 distractors
    root = item(package, ESSAY_ITEM.id)
    rb = next(root.iter(Q + "qti-rubric-block"))
    assert rb.get("view") == "scorer" and rb[0].tag == Q + "qti-content-body"


def test_golden(package: bytes) -> None:
    check_zip_golden("qti30", package)

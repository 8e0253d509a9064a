"""QTI 2.1 exporter: package layout, schema validity, references, MathML, shuffle, losses."""

from __future__ import annotations

import io
import zipfile

import pytest
from lxml import etree
from tests.fixtures.export_items import (
    ALL_ITEMS,
    ESSAY_ITEM,
    FIGURE_ITEM,
    NUM_ABS,
    NUM_REL,
    SC_BASIC,
    SC_LETTER_REFS,
    SC_PENALTY,
    VARIANT_ITEMS,
    export_bytes,
)
from tests.qti_support import assert_zip_valid, check_zip_golden, need_validator, v2_integrity

from quizgen.errors import ExportError
from quizgen.exporters.registry import get_exporter
from quizgen.markup import math_sources
from quizgen.render.mathml import tex_from_mathml

FMT = "qti21"
NS = "http://www.imsglobal.org/xsd/imsqti_v2p1"
Q = f"{{{NS}}}"
M = "{http://www.w3.org/1998/Math/MathML}"


def members(data: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        return {n: zf.read(n) for n in zf.namelist()}


def item_root(data: bytes, ident: str) -> etree._Element:
    return etree.fromstring(members(data)[f"items/{ident}.xml"])


@pytest.fixture(scope="module")
def package() -> bytes:
    data, _ = export_bytes(FMT, ALL_ITEMS)
    return data


def test_layout_one_item_per_file(package: bytes) -> None:
    names = members(package)
    assert "imsmanifest.xml" in names and "assessment.xml" in names
    assert sorted(n for n in names if n.startswith("items/")) == sorted(
        f"items/{i.id}.xml" for i in ALL_ITEMS)
    assert get_exporter(FMT).capabilities.math == "mathml"


def test_manifest_declares_the_xsi_namespace(package: bytes) -> None:
    """The manifest's root declares ``xmlns:xsi`` itself (a QTI 2.1 → 3.0 converter copies
    the root's declarations and wrote a broken manifest without it)."""
    raw = members(package)["imsmanifest.xml"]
    root_tag = raw[raw.index(b"<manifest"):raw.index(b">", raw.index(b"<manifest"))]
    assert b'xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"' in root_tag
    assert b"xsi:schemaLocation=" in root_tag


def test_schema_valid(package: bytes) -> None:
    need_validator()
    statuses = assert_zip_valid(package)
    assert all(s == "ok" for s in statuses.values())


def test_referential_integrity(package: bytes) -> None:
    assert v2_integrity(package) == []


def test_math_is_mathml_with_tex_annotation(package: bytes) -> None:
    root = item_root(package, SC_BASIC.id)
    body = root.find(Q + "itemBody")
    stem_tex = [tex_from_mathml(m) for m in body.iter(M + "math")]
    assert stem_tex[: len(math_sources(SC_BASIC.stem))] == math_sources(SC_BASIC.stem)
    assert "$" not in "".join(body.itertext()), "TeX delimiters must not leak into the body"


def test_scores_and_feedback(package: bytes) -> None:
    root = item_root(package, SC_PENALTY.id)
    mapping = root.find(f"{Q}responseDeclaration/{Q}mapping")
    assert mapping.get("defaultValue") == "-0.25"
    values = {e.get("mapKey"): float(e.get("mappedValue")) for e in mapping}
    assert values["choice_1"] == 2.0 and values["choice_2"] == -0.5
    root = item_root(package, SC_BASIC.id)
    fb = {m.get("identifier") for m in root.iter(Q + "modalFeedback")}
    assert {"choice_1", "choice_2", "GENERAL", "SOLUTION"} <= fb


def test_letter_references_turn_shuffle_off(package: bytes) -> None:
    ci = item_root(package, SC_LETTER_REFS.id).find(f"{Q}itemBody/{Q}choiceInteraction")
    assert ci.get("shuffle") == "false"
    fixed = [c.get("fixed") == "true" for c in ci.iter(Q + "simpleChoice")]
    assert fixed == [False, False, True, True]
    ci = item_root(package, SC_BASIC.id).find(f"{Q}itemBody/{Q}choiceInteraction")
    assert ci.get("shuffle") == "true"


def test_numeric_tolerance_and_unit(package: bytes) -> None:
    def bounds(ident: str) -> list[str]:
        both = next(item_root(package, ident).iter(Q + "and"))
        return [(cmp.tag, cmp.find(Q + "baseValue").text) for cmp in both]

    assert bounds(NUM_ABS.id) == [(Q + "gte", "4.85"), (Q + "lte", "4.95")]
    assert "m/s^2" in "".join(item_root(package, NUM_ABS.id).find(Q + "itemBody").itertext())
    assert bounds(NUM_REL.id) == [(Q + "gte", "-3.06"), (Q + "lte", "-2.94")]  # key -3, 2 %
    assert not list(item_root(package, NUM_REL.id).iter(Q + "equal"))


def test_figure_packaged_as_svg(package: bytes) -> None:
    names = members(package)
    assert names[f"media/{FIGURE_ITEM.id}.svg"].lstrip().startswith(b"<svg")
    img = next(item_root(package, FIGURE_ITEM.id).iter(Q + "img"))
    assert img.get("src") == f"../media/{FIGURE_ITEM.id}.svg" and img.get("alt")


def test_variants_are_concrete_items_with_stable_ids() -> None:
    a, _ = export_bytes(FMT, VARIANT_ITEMS)
    b, _ = export_bytes(FMT, VARIANT_ITEMS)
    assert a == b
    assert sorted(n for n in members(a) if n.startswith("items/")) == [
        f"items/fx-var-{k}.xml" for k in range(3)]


def test_losses_reported_and_strict_fails() -> None:
    _, report = export_bytes(FMT, [ESSAY_ITEM])
    features = {(w.item_id, w.feature) for w in report.warnings}
    assert (ESSAY_ITEM.id, "word_limits") in features
    with pytest.raises(ExportError) as exc:
        export_bytes(FMT, [ESSAY_ITEM], strict=True)
    assert any("word limits" in str(p) for p in exc.value.problems)


def test_golden(package: bytes) -> None:
    check_zip_golden("qti21", package)

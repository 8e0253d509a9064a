"""QTI 2.1/3.0 writing shortcuts give the bytes of the plain way: each formula's MathML
spliced into its slot (not parsed with the text around it; no user text can pose as a slot),
and declarations shared by many items copied (not built element by element)."""

from __future__ import annotations

import io
import re
import zipfile

import pytest
from lxml import etree
from tests.fixtures.export_items import ALL_ITEMS, SC_BASIC, export_bytes

from quizgen.domain import Item, parse_item
from quizgen.exporters import qti21
from quizgen.generators.registry import generate_variants, list_generators

M = "{http://www.w3.org/1998/Math/MathML}"


def members(data: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        return {n: zf.read(n) for n in zf.namelist()}


def _items() -> list[Item]:
    """The exporters' fixture items and one variant of every generator's every form (the
    formulas of the shipped content: fractions, units, vectors, display maths, feedback)."""
    out = list(ALL_ITEMS)
    for gen in list_generators():
        for form in gen.forms:
            out.extend(generate_variants(gen.id, 11, 1, form))
    return out


def _parsed_with_the_text(self: qti21._Builder, tex: str, display: bool) -> str:
    return self.math(tex, display)  # the MathML inline in the fragment: no slot at all


@pytest.mark.parametrize("fmt", ["qti21", "qti30"])
def test_spliced_items_equal_items_parsed_whole(fmt: str,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    items = _items()
    spliced, report = export_bytes(fmt, items)
    with monkeypatch.context() as mp:
        mp.setattr(qti21._Builder, "slot", _parsed_with_the_text)
        whole, whole_report = export_bytes(fmt, items)
    a, b = members(spliced), members(whole)
    assert list(a) == list(b)
    differ = [name for name in a if a[name] != b[name]]
    assert not differ, differ[:5]
    assert report.warnings == whole_report.warnings
    maths = sum(len(list(etree.fromstring(body).iter(M + "math")))
                for name, body in a.items() if name.startswith("items/"))
    assert maths > 100  # the comparison covered formulas, not only plain text
    assert b"urn:x-quizgen:math-slot" not in b"".join(a.values())


@pytest.mark.parametrize("fmt", ["qti21", "qti30"])
def test_the_fallback_writes_the_same_bytes(fmt: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """Were a slot not found in the serialised item, the tree is mended instead."""
    items = _items()[:40]
    spliced, _ = export_bytes(fmt, items)
    with monkeypatch.context() as mp:
        mp.setattr(qti21, "_SLOT_BYTES", re.compile(rb"<never-written/>"))
        mended, _ = export_bytes(fmt, items)
    assert members(spliced) == members(mended)


def test_user_text_spelling_a_slot_stays_text() -> None:
    slot = '<qzm:m xmlns:qzm="urn:x-quizgen:math-slot" n="0"/>'
    data = SC_BASIC.model_dump(mode="json")
    data.update(id="slot-text", stem=f"Is {slot} a slot? Take $x^2$ and {slot}.")
    data["options"][0]["text"] = f"{slot} n=\"1\""
    item = parse_item(data)
    for fmt in ("qti21", "qti30"):
        package, _ = export_bytes(fmt, [item])
        body = members(package)["items/slot-text.xml"]
        root = etree.fromstring(body)
        text = "".join(root.itertext())
        assert text.count(slot) == 3  # as the author wrote it, three times
        stem = next(el for el in root.iter() if etree.QName(el).localname == "p")
        assert len(list(stem.iter(M + "math"))) == 1  # and the stem's formula is MathML
        assert len(list(root.iter("{urn:x-quizgen:math-slot}m"))) == 0


@pytest.mark.parametrize("fmt", ["qti21", "qti30"])
def test_shared_declarations_copied_equal_declarations_built(
        fmt: str, monkeypatch: pytest.MonkeyPatch) -> None:
    items = _items()
    copied, _ = export_bytes(fmt, items)
    with monkeypatch.context() as mp:
        mp.setattr(qti21, "_MAX_SHARED", 0)  # nothing kept: every item builds its own
        built, _ = export_bytes(fmt, items)
    assert members(copied) == members(built)
    marks = {item.marks for item in items}
    assert len(marks) > 1  # items of different marks: their declarations must differ

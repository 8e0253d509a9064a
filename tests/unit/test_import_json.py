"""Native JSON import: lossless, per-item problems, malformed files refused."""

from __future__ import annotations

import json

import pytest
from tests.fixtures.export_items import ALL_ITEMS, export_bytes

from quizgen.errors import ImportError_
from quizgen.importers.registry import get_importer


def test_reads_back_what_was_written() -> None:
    data, _ = export_bytes("json", ALL_ITEMS)
    r = get_importer("json").read(data, filename="i.json")
    assert r.items == ALL_ITEMS and not r.problems


def test_bare_array_and_bad_item_reported_with_line() -> None:
    good = {"id": "a", "type": "true_false", "stem": "x?", "answer": {"value": True}}
    bad = {"id": "b", "type": "true_false", "stem": "", "answer": {"value": True}}
    text = "[\n" + json.dumps(good) + ",\n" + json.dumps(bad) + "\n]"
    r = get_importer("json").read(text.encode(), filename="i.json")
    assert [i.id for i in r.items] == ["a"] and r.skipped == 1
    assert r.problems[0].location.line == 3 and "items[1]" in r.problems[0].message


@pytest.mark.parametrize("data", [b"{not json", b'{"schema": "other/1", "items": []}',
                                  b'{"schema": "quizgen-items/1"}', b"[" * 100_000 + b"]" * 100_000])
def test_refused(data: bytes) -> None:
    with pytest.raises(ImportError_):
        get_importer("json").read(data, filename="i.json")


def _file(*stems: str, ids: tuple[str, ...] = ()) -> str:
    items = [{"type": "essay", "stem": s, **({"id": ids[k]} if k < len(ids) else {})}
             for k, s in enumerate(stems)]
    return json.dumps({"schema": "quizgen-items/1", "items": items}, ensure_ascii=False,
                      indent=1)


@pytest.mark.parametrize(("data", "stems"), [
    # UTF-8, with one byte order mark or two: read from the bytes as they are
    (_file("café", "naïve").encode(), ["café", "naïve"]),
    (b"\xef\xbb\xbf" + _file("café").encode(), ["café"]),
    (b"\xef\xbb\xbf\xef\xbb\xbf" + _file("two marks").encode(), ["two marks"]),
    # not UTF-8: Windows-1252, as every text format is read (and Latin-1 where it has gaps)
    (_file("café", "€ 5").encode("cp1252"), ["café", "€ 5"]),
    (_file("x \x81 y").encode("latin-1"), ["x \x81 y"]),
    # UTF-16 with its mark, and a surrogate written in UTF-8 (not UTF-8): decoded as text
    (_file("Grüße").encode("utf-16"), ["Grüße"]),
    (_file("a").encode().replace(b'"a"', b'"a \xed\xa0\x80"'), ["a \xed\xa0\u20ac"]),
])
def test_every_encoding_reads_as_text_files_do(data: bytes, stems: list[str]) -> None:
    from quizgen.importers.safexml import read_text

    r = get_importer("json").read(data, filename="e.json")
    assert [i.stem for i in r.items] == stems and not r.problems
    # the same items as the decoded text gives, read on the item-by-item path
    text = read_text(data, filename="e.json").lstrip("\ufeff")
    assert [i.stem for i in r.items] == [i["stem"] for i in json.loads(text)["items"]]


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_a_duplicate_id_is_reported_at_its_line_whatever_the_line_ends(newline: str) -> None:
    text = _file("one", "two", "three", ids=("a", "b", "a")).replace("\n", newline)
    r = get_importer("json").read(text.encode(), filename="d.json")
    assert [i.id for i in r.items] == ["a", "b", "a-2"]
    (warning,) = r.problems
    assert "duplicate id 'a'" in warning.message
    starts = [n + 1 for n, line in enumerate(text.replace(newline, "\n").split("\n"))
              if line == "  {"]
    assert warning.location.line == starts[2]


def test_binary_and_oversized_files_are_refused_before_parsing() -> None:
    from quizgen.importers.safexml import MAX_BYTES

    with pytest.raises(ImportError_, match="binary data"):
        get_importer("json").read(b"[\x00\x00\x00]", filename="b.json")
    with pytest.raises(ImportError_, match="larger than the import limit"):
        get_importer("json").read(b"[" + b" " * MAX_BYTES + b"]", filename="big.json")

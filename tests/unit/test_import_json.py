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

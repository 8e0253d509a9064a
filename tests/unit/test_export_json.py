"""Native JSON export: the schema wrapper, lossless items, streamed output."""

from __future__ import annotations

import json

from tests.fixtures.export_items import ALL_ITEMS, check_golden, export_bytes

from quizgen.domain import parse_item


def test_schema_and_lossless_items() -> None:
    data, report = export_bytes("json", ALL_ITEMS)
    doc = json.loads(data)
    assert doc["schema"] == "quizgen-items/1"
    assert [parse_item(d) for d in doc["items"]] == ALL_ITEMS
    assert not report.warnings  # type: ignore[attr-defined]


def test_empty_export_is_valid_json() -> None:
    data, _ = export_bytes("json", [])
    assert json.loads(data) == {"schema": "quizgen-items/1", "items": []}


def test_golden() -> None:
    data, _ = export_bytes("json", ALL_ITEMS)
    check_golden("items.json", data)

"""Round trip native JSON: lossless — export → import gives equal items."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from tests.fixtures.export_items import ALL_ITEMS, export_bytes, items_strategy

from quizgen.domain import Item
from quizgen.importers.registry import get_importer

COUNT = {"items": 0}


def roundtrip(items: list[Item]) -> list[Item]:
    data, _ = export_bytes("json", items)
    result = get_importer("json").read(data, filename="rt.json")
    assert not result.problems
    return result.items


def test_fixture_items_round_trip() -> None:
    assert roundtrip(ALL_ITEMS) == ALL_ITEMS


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(items_strategy())
def test_generated_items_round_trip(items: list[Item]) -> None:
    COUNT["items"] += len(items)
    assert roundtrip(items) == items


def test_enough_items_were_generated() -> None:
    if COUNT["items"]:
        assert COUNT["items"] >= 300

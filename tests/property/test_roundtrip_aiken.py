"""Round trip Aiken: single-choice items come back with the same text (as plain text with
TeX), options and key — everything Aiken holds."""

from __future__ import annotations

from typing import Any

from hypothesis import HealthCheck, given, settings
from tests.fixtures.export_items import ALL_ITEMS, export_bytes, items_strategy

from quizgen import markup
from quizgen.domain import Item, SingleChoiceItem
from quizgen.importers.registry import get_importer

COUNT = {"items": 0}


def _plain(text: str) -> str:
    return " ".join(markup.to_plain(text).split())


def project(item: Item) -> dict[str, Any]:
    assert isinstance(item, SingleChoiceItem)
    return {"stem": _plain(item.stem), "options": [_plain(o.text) for o in item.options],
            "key": item.correct_index()}


def roundtrip(items: list[Item]) -> list[Item]:
    data, _ = export_bytes("aiken", items)
    result = get_importer("aiken").read(data, filename="rt.txt")
    assert not result.problems, [str(p) for p in result.problems]
    return result.items


def test_fixture_items_round_trip() -> None:
    src = [i for i in ALL_ITEMS if i.type == "single_choice" and i.id != "fx-sc-letters"]
    assert [project(i) for i in roundtrip(src)] == [project(i) for i in src]


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(items_strategy(("single_choice",)))
def test_generated_items_round_trip(items: list[Item]) -> None:
    COUNT["items"] += len(items)
    assert [project(i) for i in roundtrip(items)] == [project(i) for i in items]


def test_enough_items_were_generated() -> None:
    if COUNT["items"]:
        assert COUNT["items"] >= 300

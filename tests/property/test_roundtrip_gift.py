"""Round trip GIFT: export → import gives the same items for everything GIFT holds
(no marks, units, case sensitivity, shuffle control or essay settings in GIFT; tags,
difficulty and Bloom level travel in Moodle's ``// [tag:…]`` comments; numeric answers as
their scoring window)."""

from __future__ import annotations

from typing import Any

from hypothesis import HealthCheck, given, settings
from tests.fixtures.export_items import ALL_ITEMS, as_scored, export_bytes, items_strategy
from tests.property.test_roundtrip_moodle import project as moodle_project

from quizgen.domain import Item
from quizgen.importers.registry import get_importer

COUNT = {"items": 0}


def project(item: Item) -> dict[str, Any]:
    d = moodle_project(item)
    for key in ("marks", "shuffle"):
        d.pop(key, None)
    if item.type == "numeric":
        d["answer"] = d["answer"][:2]
    elif item.type == "short_answer":
        d["answer"] = d["answer"][0]
    elif item.type == "essay":
        d.pop("answer")
    return d


def roundtrip(items: list[Item]) -> list[Item]:
    data, _ = export_bytes("gift", items)
    result = get_importer("gift").read(data, filename="rt.gift")
    assert not result.problems, [str(p) for p in result.problems]
    return result.items


def test_fixture_items_round_trip() -> None:
    src = [i for i in ALL_ITEMS if i.figure is None and i.id != "fx-sc-letters"]
    assert [project(i) for i in roundtrip(src)] == [project(as_scored(i)) for i in src]


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(items_strategy())
def test_generated_items_round_trip(items: list[Item]) -> None:
    COUNT["items"] += len(items)
    assert [project(i) for i in roundtrip(items)] == [project(as_scored(i)) for i in items]


def test_enough_items_were_generated() -> None:
    if COUNT["items"]:
        assert COUNT["items"] >= 300

"""Round trip Moodle XML: export → import gives the same items, for all Moodle holds.

What Moodle XML does not hold is projected away on both sides: tolerance becomes one absolute
value, ``fixed_position`` becomes "no shuffling", a single-choice penalty becomes negative
grades, matching answers are plain text, and licence/source/variant metadata are not kept.
"""

from __future__ import annotations

from typing import Any

from hypothesis import HealthCheck, given, settings
from tests.fixtures.export_items import ALL_ITEMS, as_scored, export_bytes, items_strategy

from quizgen import markup
from quizgen.domain import Item
from quizgen.exporters.common import keep_order, normalized_tree, snap_fraction
from quizgen.importers.registry import get_importer

COUNT = {"items": 0}


def _t(text: str) -> Any:
    return normalized_tree(text)


def _plain(text: str) -> str:
    return " ".join(markup.to_plain(text).split())


def project(item: Item) -> dict[str, Any]:
    """The part of an item that Moodle XML holds, in comparable form."""
    d: dict[str, Any] = {
        "id": item.id, "type": item.type, "stem": _t(item.stem), "explanation": _t(item.explanation),
        "general_feedback": _t(item.general_feedback), "marks": item.marks, "topic": item.topic,
        "tags": item.tags, "difficulty": item.difficulty, "bloom": item.bloom,
    }
    opts = getattr(item, "options", None)
    if opts is not None:
        d["shuffle"] = not keep_order(item)
        if item.type == "single_choice":
            pen = item.negative_marks / item.marks * 100 if item.marks and item.negative_marks else 0
            fr = [100.0 if o.correct else (o.fraction if o.fraction is not None else -pen) for o in opts]
        else:
            fr = item.fractions()  # type: ignore[union-attr]
        d["options"] = [(_t(o.text), o.correct, _t(o.feedback), round(snap_fraction(f)[0], 4))
                        for o, f in zip(opts, fr, strict=True)]
    a = getattr(item, "answer", None)
    if item.type == "true_false":
        d["answer"] = (a.value, _t(item.feedback_true), _t(item.feedback_false))  # type: ignore[union-attr]
    elif item.type == "numeric":
        d["answer"] = (a.value, round(a.tolerance(), 12), a.unit)  # type: ignore[union-attr]
    elif item.type == "short_answer":
        d["answer"] = (a.accepted, a.case_sensitive)  # type: ignore[union-attr]
    elif item.type == "matching":
        d["shuffle"] = item.shuffle  # type: ignore[union-attr]
        d["answer"] = ([(_t(p.prompt), _plain(p.match)) for p in a.pairs],  # type: ignore[union-attr]
                       [_plain(x) for x in a.distractors])  # type: ignore[union-attr]
    elif item.type == "essay":
        d["answer"] = (_t(a.grader_info), _t(a.response_template), a.min_words or None,  # type: ignore[union-attr]
                       a.max_words or None)  # type: ignore[union-attr]
    return d


def roundtrip(items: list[Item]) -> list[Item]:
    data, _ = export_bytes("moodle-xml", items)
    result = get_importer("moodle-xml").read(data, filename="rt.xml")
    assert not result.errors, [str(p) for p in result.problems]
    return result.items


def test_fixture_items_round_trip() -> None:
    back = roundtrip([i for i in ALL_ITEMS if i.figure is None])
    assert [project(i) for i in back] == [project(as_scored(i)) for i in ALL_ITEMS
                                          if i.figure is None]


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(items_strategy())
def test_generated_items_round_trip(items: list[Item]) -> None:
    COUNT["items"] += len(items)
    back = roundtrip(items)
    assert [project(i) for i in back] == [project(as_scored(i)) for i in items]


def test_enough_items_were_generated() -> None:
    if COUNT["items"]:  # only meaningful when the property ran in this session
        assert COUNT["items"] >= 300

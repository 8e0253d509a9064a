"""The question model's rejection rules, answer checks and the identity rules."""

from __future__ import annotations

import unicodedata
from typing import Any

import pydantic
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from quizgen.domain import (
    ITEM_ADAPTER,
    MultipleChoiceItem,
    NumericAnswer,
    SingleChoiceItem,
    derive_id,
    ensure_id,
    item_content_hash,
    item_to_json_dict,
    parse_item,
    with_updates,
)


def single(**over: Any) -> dict[str, Any]:
    data: dict[str, Any] = {
        "type": "single_choice",
        "stem": "Which quantity is conserved when the net external force vanishes?",
        "options": [
            {"text": "force"},
            {"text": "linear momentum", "correct": True},
            {"text": "energy"},
        ],
    }
    data.update(over)
    return data


def multiple(fractions: list[float | None], correct: list[bool]) -> dict[str, Any]:
    opts = []
    for i, (f, c) in enumerate(zip(fractions, correct, strict=True)):
        o: dict[str, Any] = {"text": f"option {i}", "correct": c}
        if f is not None:
            o["fraction"] = f
        opts.append(o)
    return {"type": "multiple_choice", "stem": "Select all that apply.", "options": opts}


def rejects(data: dict[str, Any], fragment: str) -> None:
    with pytest.raises(pydantic.ValidationError) as info:
        parse_item(data)
    assert fragment in str(info.value)


# ---------------------------------------------------------------- rejection rules


def test_valid_single_choice_parses() -> None:
    item = parse_item(single())
    assert isinstance(item, SingleChoiceItem)
    assert item.correct_index() == 1


def test_single_choice_without_a_correct_option_is_rejected() -> None:
    data = single(options=[{"text": "a"}, {"text": "b"}])
    rejects(data, "none is marked")


def test_single_choice_with_two_correct_options_is_rejected() -> None:
    data = single(options=[{"text": "a", "correct": True}, {"text": "b", "correct": True}])
    rejects(data, "2 are marked")


@pytest.mark.parametrize("kind", ["single_choice", "multiple_choice"])
def test_duplicate_option_texts_are_rejected(kind: str) -> None:
    data = single(
        type=kind,
        options=[{"text": "same", "correct": True}, {"text": "  same "}, {"text": "other"}],
    )
    rejects(data, "duplicate option text")


def test_multiple_choice_fractions_must_sum_to_100_for_the_correct_set() -> None:
    rejects(multiple([50, 40, None], [True, True, False]), "sum to 90 %")
    ok = parse_item(multiple([50, 50, -100], [True, True, False]))
    assert isinstance(ok, MultipleChoiceItem)
    assert ok.fractions() == [50, 50, -100]


def test_multiple_choice_fractions_given_for_all_correct_or_none() -> None:
    rejects(multiple([100, None, None], [True, True, False]), "every correct option or for none")
    item = parse_item(multiple([None, None, None, None], [True, True, True, False]))
    assert isinstance(item, MultipleChoiceItem)
    assert item.fractions()[:3] == pytest.approx([100 / 3] * 3)


def test_wrong_option_cannot_carry_positive_credit() -> None:
    rejects(multiple([100, 10], [True, False]), "cannot carry positive credit")


@pytest.mark.parametrize("stem", ["", "   ", "\n\t"])
def test_empty_stem_is_rejected(stem: str) -> None:
    rejects(single(stem=stem), "stem must not be empty")


@pytest.mark.parametrize(
    "data",
    [
        single(colour="blue"),
        single(options=[{"text": "a", "correct": True, "weight": 2}, {"text": "b"}]),
        {"type": "numeric", "stem": "x?", "answer": {"value": 1, "tolerance": 0.1}},
    ],
)
def test_unknown_fields_are_rejected(data: dict[str, Any]) -> None:
    rejects(data, "Extra inputs are not permitted")


def test_unknown_type_is_rejected() -> None:
    rejects({"type": "essay-ish", "stem": "x"}, "does not match any of the expected tags")


def test_items_are_frozen() -> None:
    item = parse_item(single())
    with pytest.raises(pydantic.ValidationError):
        item.stem = "changed"  # type: ignore[misc]


def test_difficulty_range_and_topic_segments() -> None:
    rejects(single(difficulty=6), "less than or equal to 5")
    rejects(single(topic="classical-mechanics//atwood"), "empty segment")
    assert parse_item(single(topic="/a/b/")).topic == "a/b"


# Every Unicode space but the control characters (refused in any text, for XML's sake).
_WHITESPACE = [ch for ch in map(chr, range(0x110000))
               if ch.isspace() and (ch in "\t\n\r" or unicodedata.category(ch) != "Cc")]


@settings(max_examples=400, deadline=None)
@given(st.text(alphabet=st.sampled_from(["a", "/", *_WHITESPACE]), max_size=10))
def test_a_topic_is_refused_exactly_when_a_segment_is_blank(topic: str) -> None:
    # The definition: surrounding whitespace and slashes dropped, then a segment that is
    # empty or only whitespace (as str.strip sees it: every Unicode space) is refused.
    path = topic.strip().strip("/")
    blank = bool(path) and any(not seg.strip() for seg in path.split("/"))
    try:
        stored = parse_item(single(topic=topic)).topic
    except pydantic.ValidationError as exc:
        assert blank and "empty segment" in str(exc), topic
    else:
        assert not blank and stored == path


def test_option_references_and_ids_are_checked_against_the_items_own_options() -> None:
    # A numeric item declares no options: a reference in its explanation names none.
    numeric = {"type": "numeric", "stem": "g in m/s^2?", "answer": {"value": 9.8}}
    assert parse_item(numeric).explanation == ""
    rejects({**numeric, "explanation": "as {{opt:1}} says"}, "names no option (the item "
            "has no options)")
    # A choice item's references resolve against its options, by place or by id.
    named = single()
    named["options"] = [{**o, "id": f"o{k}"} for k, o in enumerate(named["options"])]
    ok = parse_item({**named, "explanation": "{{opt:2}}, i.e. {{opt:o1}}, is right"})
    assert "{{opt:o1}}" in ok.explanation
    rejects({**named, "explanation": "{{opt:4}}"}, "names no option (the item has 3 options)")
    twice = [{**o, "id": "same"} for o in named["options"]]
    rejects({**named, "options": twice}, "option ids must be distinct")


# ---------------------------------------------------------------- answers of other types


def test_numeric_tolerance_absolute_and_relative() -> None:
    ans = NumericAnswer(value=9.8, tolerance_abs=0.05)
    assert ans.accepts(9.84) and ans.accepts(9.75)
    assert not ans.accepts(9.86)
    rel = NumericAnswer(value=200.0, tolerance_rel=0.01)  # ±2
    assert rel.accepts(201.9) and not rel.accepts(202.5)
    both = NumericAnswer(value=10.0, tolerance_abs=0.5, tolerance_rel=0.01)  # the wider rule wins
    assert both.tolerance() == pytest.approx(0.5)
    exact = NumericAnswer(value=3.0)
    assert exact.accepts(3.0) and not exact.accepts(3.001)


def test_numeric_answer_must_be_finite_and_tolerances_non_negative() -> None:
    rejects({"type": "numeric", "stem": "g?", "answer": {"value": float("inf")}}, "finite")
    rejects(
        {"type": "numeric", "stem": "g?", "answer": {"value": 1, "tolerance_abs": -1}},
        "greater than or equal to 0",
    )


def test_matching_needs_two_distinct_prompts() -> None:
    pairs = [
        {"prompt": "holonomic", "match": "f(q, t) = 0"},
        {"prompt": "rheonomous", "match": "t"},
    ]
    item = parse_item({"type": "matching", "stem": "Match.", "answer": {"pairs": pairs}})
    assert item.type == "matching"
    rejects(
        {"type": "matching", "stem": "Match.", "answer": {"pairs": pairs[:1]}},
        "at least 2 items",
    )
    rejects(
        {"type": "matching", "stem": "Match.", "answer": {"pairs": [pairs[0], pairs[0]]}},
        "prompts must be distinct",
    )


def test_short_answer_rejects_empty_accepted_answers() -> None:
    rejects({"type": "short_answer", "stem": "Name it.", "answer": {"accepted": []}}, "at least 1")
    rejects({"type": "short_answer", "stem": "Name it.", "answer": {"accepted": [" "]}}, "empty")


def test_asset_paths_stay_inside_the_bank() -> None:
    for bad in ["/etc/passwd", "../x.png", "a/../../b.png", "C:/x.png"]:
        rejects(single(assets=[{"path": bad}]), "relative to the bank folder")


# ---------------------------------------------------------------- identity and versions


def test_reimport_gives_the_same_id() -> None:
    a = ensure_id(parse_item(single()))
    b = ensure_id(parse_item(single()))
    assert a.id.startswith("q-") and a.id == b.id
    # whitespace differences do not change identity
    c = ensure_id(
        parse_item(
            single(stem="Which  quantity is conserved when the net external\nforce vanishes?")
        )
    )
    assert c.id == a.id


def test_id_depends_on_defining_fields_only() -> None:
    base = ensure_id(parse_item(single()))
    retagged = ensure_id(parse_item(single(tags=["momentum"], explanation="because")))
    assert retagged.id == base.id
    other_key = single(
        options=[
            {"text": "force", "correct": True},
            {"text": "linear momentum"},
            {"text": "energy"},
        ]
    )
    assert ensure_id(parse_item(other_key)).id != base.id
    moved = single(source={"document": "seed.txt", "position": 2})
    assert ensure_id(parse_item(moved)).id != base.id


def test_same_text_at_two_positions_gets_two_ids() -> None:
    """The seed prints two questions labelled 13: position keeps them apart."""
    a = ensure_id(parse_item(single(source={"document": "s.txt", "label": "13", "position": 13})))
    b = ensure_id(parse_item(single(source={"document": "s.txt", "label": "13", "position": 14})))
    assert a.id != b.id


def test_edit_keeps_id_and_changes_content_hash() -> None:
    item = ensure_id(parse_item(single()))
    edited = with_updates(item, {"stem": "Which quantity is conserved if no net force acts?"})
    assert edited.id == item.id
    assert item_content_hash(edited) != item_content_hash(item)
    # a version bump or timestamps alone are not a new version
    bumped = with_updates(item, {"version": 2, "updated": "2026-01-01T00:00:00Z"})
    assert item_content_hash(bumped) == item_content_hash(item)


def test_explicit_id_is_kept() -> None:
    item = ensure_id(parse_item(single(id="cm-seed-05")))
    assert item.id == "cm-seed-05"


def test_derive_id_matches_documented_rule() -> None:
    """Independent re-computation of the documented rule: q- + sha256(canonical defining)[:16]."""
    import hashlib
    import json

    data = item_to_json_dict(parse_item(single()))
    defining = {
        "type": "single_choice",
        "stem": data["stem"],
        "options": [
            {"text": o["text"], "correct": o.get("correct", False)} for o in data["options"]
        ],
    }
    expected = hashlib.sha256(
        json.dumps(defining, sort_keys=True, separators=(",", ":"), ensure_ascii=False).encode()
    ).hexdigest()[:16]
    assert derive_id(data) == "q-" + expected


def test_json_round_trip_is_lossless() -> None:
    item = ensure_id(parse_item(single(tags=["a"], difficulty=2, bloom="remember")))
    again = ITEM_ADAPTER.validate_json(ITEM_ADAPTER.dump_json(item))
    assert again == item
    assert parse_item(item_to_json_dict(item)) == item


def test_infinite_marks_and_tolerances_are_rejected() -> None:
    inf = float("inf")
    rejects(single(marks=inf), "finite number")
    rejects(single(negative_marks=inf), "finite number")
    for key in ("tolerance_abs", "tolerance_rel"):
        rejects({"type": "numeric", "stem": "g?", "answer": {"value": 9.8, key: inf}}, "finite")


def test_matching_prompts_and_matches_must_not_be_empty() -> None:
    pairs = [{"prompt": " ", "match": "a"}, {"prompt": "b", "match": "c"}]
    rejects({"type": "matching", "stem": "Match.", "answer": {"pairs": pairs}}, "must not be empty")
    pairs = [{"prompt": "a", "match": ""}, {"prompt": "b", "match": "c"}]
    rejects({"type": "matching", "stem": "Match.", "answer": {"pairs": pairs}}, "must not be empty")

"""Property tests: any valid item survives JSON and bank-YAML round trips with a stable identity."""

from __future__ import annotations

from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from quizgen.bank import dump_yaml, items_file_text, load_items_text, load_yaml
from quizgen.domain import (
    ITEM_ADAPTER,
    Item,
    derive_id,
    ensure_id,
    item_content_hash,
    item_to_json_dict,
    parse_item,
)

# Text as authors and importers produce it: any printable or whitespace character, including
# LaTeX, YAML-significant punctuation, quotes, tabs, newlines, and non-ASCII letters; not the
# characters an item refuses (XML 1.0's forbidden controls, U+FFFE/U+FFFF: domain.limits).
_chars = st.characters(
    codec="utf-8",
    exclude_characters="".join(chr(c) for c in [*range(0x09), 0x0B, 0x0C, *range(0x0E, 0x20),
                                                0xFFFE, 0xFFFF]),
)
_text = st.text(_chars, max_size=60)
_nonblank = _text.filter(lambda s: s.strip() != "")
_latexish = st.sampled_from(
    [
        "$\\ddot{x}+\\frac{g}{l}\\sin\\theta=0$",
        "yes",
        "No",
        "~",
        "null",
        "0o17",
        "1e3",
        "- x",
        "a: b",
        "#x",
        "*alias",
        "&anchor",
        "!tag",
        "'q'",
        '"dq"',
        "line\nbreak\n",
        "  lead",
        "½ ∂L",
    ]
)
_stem = st.one_of(_nonblank, _latexish)
_slug = st.from_regex(r"[a-z][a-z0-9-]{0,8}", fullmatch=True)
_topic = st.lists(_slug, min_size=0, max_size=3).map("/".join)
_finite = st.floats(-1e100, 1e100, allow_nan=False, allow_infinity=False, width=64)  # domain.limits


def _distinct_texts(n_min: int = 2, n_max: int = 5) -> st.SearchStrategy[list[str]]:
    return st.lists(
        st.one_of(_nonblank, _latexish),
        min_size=n_min,
        max_size=n_max,
        unique_by=lambda s: " ".join(s.split()),
    ).filter(lambda xs: all(" ".join(x.split()) for x in xs))


@st.composite
def _meta(draw: st.DrawFn) -> dict[str, Any]:
    data: dict[str, Any] = {"stem": draw(_stem)}
    if draw(st.booleans()):
        data["explanation"] = draw(_text)
    if draw(st.booleans()):
        data["topic"] = draw(_topic)
    if draw(st.booleans()):
        data["tags"] = draw(st.lists(_nonblank, max_size=3))
    if draw(st.booleans()):
        data["difficulty"] = draw(st.integers(1, 5))
    if draw(st.booleans()):
        data["bloom"] = draw(st.sampled_from(["remember", "understand", "apply", "analyze"]))
    if draw(st.booleans()):
        data["marks"] = draw(st.floats(0, 100, allow_nan=False))
    if draw(st.booleans()):
        data["source"] = {
            "document": draw(_text),
            "label": draw(_text),
            "position": draw(st.integers(1, 10_000)),
        }
    if draw(st.booleans()):
        data["id"] = draw(st.from_regex(r"[a-z][a-z0-9-]{2,20}", fullmatch=True))
    return data


@st.composite
def _single(draw: st.DrawFn) -> dict[str, Any]:
    texts = draw(_distinct_texts())
    key = draw(st.integers(0, len(texts) - 1))
    options = [
        {
            "text": t,
            "correct": i == key,
            "feedback": draw(_text),
            "fixed_position": draw(st.booleans()),
        }
        for i, t in enumerate(texts)
    ]
    return {"type": "single_choice", "options": options, **draw(_meta())}


@st.composite
def _multiple(draw: st.DrawFn) -> dict[str, Any]:
    texts = draw(_distinct_texts())
    flags = draw(st.lists(st.booleans(), min_size=len(texts), max_size=len(texts)))
    if not any(flags):
        flags[0] = True
    n = sum(flags)
    explicit = draw(st.booleans())
    options = []
    for t, c in zip(texts, flags, strict=True):
        o: dict[str, Any] = {"text": t, "correct": c}
        if explicit:
            o["fraction"] = 100 / n if c else -draw(st.floats(0, 100, allow_nan=False))
        options.append(o)
    if explicit:  # make the shares sum to exactly 100 in floating point
        correct = [o for o in options if o["correct"]]
        correct[-1]["fraction"] = 100 - sum(o["fraction"] for o in correct[:-1])
    return {"type": "multiple_choice", "options": options, **draw(_meta())}


@st.composite
def _numeric(draw: st.DrawFn) -> dict[str, Any]:
    answer: dict[str, Any] = {"value": draw(_finite)}
    if draw(st.booleans()):
        answer["tolerance_abs"] = draw(st.floats(0, 1e6, allow_nan=False))
    if draw(st.booleans()):
        answer["tolerance_rel"] = draw(st.floats(0, 1, allow_nan=False))
    if draw(st.booleans()):
        answer["unit"] = draw(st.sampled_from(["m/s^2", "kg", "N m", "J", "rad/s", ""]))
    if draw(st.booleans()):
        answer["sig_figs"] = draw(st.integers(1, 15))
    return {"type": "numeric", "answer": answer, **draw(_meta())}


@st.composite
def _other(draw: st.DrawFn) -> dict[str, Any]:
    kind = draw(st.sampled_from(["true_false", "short_answer", "matching", "essay"]))
    answer: dict[str, Any]
    if kind == "true_false":
        answer = {"value": draw(st.booleans())}
    elif kind == "short_answer":
        answer = {
            "accepted": draw(st.lists(_nonblank, min_size=1, max_size=3)),
            "case_sensitive": draw(st.booleans()),
        }
    elif kind == "matching":
        prompts = draw(_distinct_texts(2, 4))
        answer = {
            "pairs": [{"prompt": p, "match": draw(_nonblank)} for p in prompts],
            "distractors": draw(st.lists(_nonblank, max_size=2)),
        }
    else:
        answer = {"grader_info": draw(_text), "min_words": draw(st.integers(0, 50))}
    return {"type": kind, "answer": answer, **draw(_meta())}


items = st.one_of(_single(), _multiple(), _numeric(), _other()).map(parse_item)

SETTINGS = settings(
    max_examples=250,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


@SETTINGS
@given(items)
def test_json_round_trip(item: Item) -> None:
    assert ITEM_ADAPTER.validate_json(ITEM_ADAPTER.dump_json(item)) == item
    assert parse_item(item_to_json_dict(item)) == item


@SETTINGS
@given(items)
def test_bank_yaml_round_trip_keeps_items_ids_and_versions(item: Item) -> None:
    with_id = ensure_id(item)
    text = items_file_text([with_id])
    (again,) = load_items_text(text)
    assert again == with_id
    assert again.id == with_id.id
    assert item_content_hash(again) == item_content_hash(with_id)


@SETTINGS
@given(items)
def test_derived_ids_are_stable(item: Item) -> None:
    anonymous = item.model_copy(update={"id": ""})
    first = ensure_id(anonymous)
    # same content → same id, also after a trip through YAML and JSON without the id
    data = item_to_json_dict(anonymous)
    data.pop("id")
    through_yaml = load_yaml(dump_yaml(data)).data
    assert ensure_id(parse_item(through_yaml)).id == first.id
    # the rule: derive_id over the JSON form without default-valued fields
    assert derive_id(item_to_json_dict(first)) == first.id
    # metadata that does not define the question does not change the id
    retagged = anonymous.model_copy(update={"tags": ["x"], "explanation": "changed"})
    assert ensure_id(retagged).id == first.id


@settings(max_examples=500, deadline=None, derandomize=True)
@given(
    st.one_of(
        st.text(st.characters(codec="utf-8"), max_size=40),
        # long lines with YAML-significant characters: exercises the dumper's line folding
        st.text(st.sampled_from(list(" \t\nab:#-'\"\\$é\x85")), min_size=80, max_size=400),
    )
)
def test_any_string_survives_the_bank_yaml_dumper(value: str) -> None:
    """Found by the item property: PyYAML mangled NEL / U+2028 outside double quotes."""
    data = {"s": value, "l": [value, {"k": value}]}
    assert load_yaml(dump_yaml(data)).data == data


@given(items)
def test_json_dict_is_pydantics_json_mode_dump(item: Item) -> None:
    """The fast serialisation gives what ``model_dump(mode="json")`` gives, key order too,
    so content hashes of stored items do not change."""
    expected = {"id": item.id, "type": item.type,
                **item.model_dump(mode="json", exclude_defaults=True)}
    if item.figure is not None:
        expected["figure"] = item.figure.model_dump(mode="json")
    if item.variant is not None:
        expected["variant"] = item.variant.model_dump(mode="json")
    got = item_to_json_dict(item)
    assert got == expected and list(got) == list(expected)

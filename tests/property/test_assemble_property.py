"""Hypothesis properties of assembly: no duplicates, balanced letters, fixed options, rewrites."""

from __future__ import annotations

import re
from collections import Counter

from hypothesis import given, settings
from hypothesis import strategies as st

from quizgen.assemble import LETTERS, assemble
from quizgen.domain import Item, SingleChoiceItem, parse_item
from quizgen.papers.spec import PaperSpec

_REF = re.compile(r"\(([a-e])\)")


@st.composite
def mcq(draw: st.DrawFn, k: int) -> Item:
    """A 4-option item; sometimes with a fixed "Both (a) and (b)" / "None of these" last."""
    kind = draw(st.sampled_from(["plain", "both", "none", "plain"]))
    texts = [f"option {k}-{j}" for j in range(4)]
    fixed: set[int] = set()
    if kind == "both":
        texts[3] = "Both (a) and (b)"
        fixed = {3}
    elif kind == "none":
        texts[3] = "None of these"
        fixed = {3}
    correct = draw(st.integers(0, 3))
    return parse_item({
        "id": f"p{k}", "type": "single_choice", "stem": f"Question {k}?",
        "options": [{"text": t, "correct": j == correct, "fixed_position": j in fixed}
                    for j, t in enumerate(texts)],
    })


@st.composite
def bank(draw: st.DrawFn) -> list[Item]:
    n = draw(st.integers(4, 16))
    return [draw(mcq(k)) for k in range(n)]


def _spec(n: int, sets: int, seed: int, count: int) -> PaperSpec:
    return PaperSpec.model_validate({
        "title": "P", "sets": sets, "seed": seed,
        "sections": [{"bank": "b", "count": min(count, n)}],
    })


@settings(max_examples=60, deadline=None)
@given(items=bank(), sets=st.integers(1, 4), seed=st.integers(0, 2**32), count=st.integers(1, 16))
def test_every_set_is_a_valid_shuffle(items: list[Item], sets: int, seed: int, count: int) -> None:
    paper = assemble(_spec(len(items), sets, seed, count), {"b": items})
    first = sorted(q.source.id for q in paper.sets[0].questions)
    assert len(first) == len(set(first)) == min(count, len(items))
    for s in paper.sets:
        assert sorted(q.source.id for q in s.questions) == first
        for q in s.questions:
            src, shown = q.source, q.item
            assert isinstance(src, SingleChoiceItem) and isinstance(shown, SingleChoiceItem)
            assert sorted(q.permutation) == list(range(len(src.options)))
            for pos, opt in enumerate(src.options):
                if opt.fixed_position:  # fixed options never move
                    assert q.permutation[pos] == pos
            # the key names the option that was correct
            key = LETTERS.index(q.key)
            assert q.permutation[key] == src.correct_index() and shown.options[key].correct
            for pos, opt in enumerate(shown.options):
                source_opt = src.options[q.permutation[pos]]
                if "(a)" in source_opt.text:
                    # "Both (a) and (b)": the letters name the options that moved there
                    named = {shown.options[LETTERS.index(x)].text
                             for x in _REF.findall(opt.text)}
                    assert named == {src.options[0].text, src.options[1].text}
                else:
                    assert opt.text == source_opt.text


@settings(max_examples=60, deadline=None)
@given(items=bank(), sets=st.integers(1, 4), seed=st.integers(0, 2**32))
def test_letters_within_one_of_uniform_when_the_mix_allows(
    items: list[Item], sets: int, seed: int
) -> None:
    paper = assemble(_spec(len(items), sets, seed, len(items)), {"b": items})
    any_fixed = any(o.fixed_position for it in items for o in it.options)  # type: ignore[union-attr]
    for s in paper.sets:
        counts = Counter(q.key for q in s.questions)
        if not any_fixed:  # every letter reachable by every question: full balance
            values = [counts.get(x, 0) for x in "abcd"]
            assert max(values) - min(values) <= 1, values
        else:
            # A fixed last option pins only "d"; a-c stay reachable by every question
            # (least-used-letter assignment keeps them within one of each other).
            abc = [counts.get(x, 0) for x in "abc"]
            assert max(abc) - min(abc) <= 1, abc


@settings(max_examples=30, deadline=None)
@given(items=bank(), seed=st.integers(0, 2**32))
def test_assembly_is_deterministic(items: list[Item], seed: int) -> None:
    spec = _spec(len(items), 3, seed, len(items))
    a = assemble(spec, {"b": items})
    b = assemble(spec, {"b": items})
    assert [[(q.source.id, q.permutation) for q in s.questions] for s in a.sets] == [
        [(q.source.id, q.permutation) for q in s.questions] for s in b.sets
    ]

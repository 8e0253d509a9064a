"""Assembly: determinism, selection, marks precedence, option moves, keys, generator sections."""

from __future__ import annotations

import re
from collections import Counter
from typing import Any

import pytest
from tests.golden.papers.paper_fixtures import (
    BANK,
    ITEMS,
    FakeGenerator,
    FakeRegistry,
    by_id,
    small_spec_data,
)

from quizgen.assemble import LETTERS, Paper, assemble, rewrite_references
from quizgen.domain import MultipleChoiceItem, SingleChoiceItem, canonical_json
from quizgen.errors import AssemblyError
from quizgen.papers.spec import PaperSpec

REG = FakeRegistry(FakeGenerator())


def build(**overrides: Any) -> Paper:
    return assemble(PaperSpec.model_validate(small_spec_data(**overrides)), {BANK: ITEMS},
                    generators=REG)


def signature(paper: Paper) -> list[list[tuple[str, str, tuple[int, ...]]]]:
    return [[(q.source.id, q.key, q.permutation) for q in s.questions] for s in paper.sets]


def test_same_seed_same_paper_and_new_seed_new_order() -> None:
    assert signature(build()) == signature(build())
    assert signature(build(seed=8)) != signature(build())


def test_sets_hold_the_same_questions_in_other_orders() -> None:
    paper = build(sets=4)
    ids = [sorted(q.source.id for q in s.questions) for s in paper.sets]
    assert all(x == ids[0] for x in ids)
    orders = {tuple(q.source.id for q in s.questions) for s in paper.sets}
    assert len(orders) > 1
    for s in paper.sets:
        assert [q.number for q in s.questions] == list(range(1, len(s.questions) + 1))
        assert len({q.source.id for q in s.questions}) == len(s.questions)


def test_sections_keep_their_order() -> None:
    paper = build()
    for s in paper.sets:
        sections = [q.section for q in s.questions]
        assert sections == sorted(sections)


def test_impossible_section_names_section_and_count() -> None:
    spec = small_spec_data(sections=[
        {"title": "Mechanics", "bank": BANK, "types": ["single_choice"], "count": 30}
    ])
    with pytest.raises(AssemblyError) as info:
        assemble(PaperSpec.model_validate(spec), {BANK: ITEMS}, generators=REG)
    n = sum(isinstance(it, SingleChoiceItem) for it in ITEMS)
    msg = str(info.value)
    assert "section 1 ('Mechanics')" in msg and "30" in msg and f"only {n} match" in msg


def test_items_are_not_reused_across_sections() -> None:
    n = sum(isinstance(it, SingleChoiceItem) for it in ITEMS)
    spec = small_spec_data(sections=[
        {"bank": BANK, "types": ["single_choice"], "count": n},
        {"bank": BANK, "types": ["single_choice"], "count": 1},
    ])
    with pytest.raises(AssemblyError, match="already used by earlier sections"):
        assemble(PaperSpec.model_validate(spec), {BANK: ITEMS}, generators=REG)


def test_unknown_bank_and_generator_are_assembly_errors() -> None:
    with pytest.raises(AssemblyError, match="bank 'nope' was not provided"):
        build(sections=[{"bank": "nope", "count": 1}])
    with pytest.raises(AssemblyError, match="no generator"):
        build(sections=[{"generator": "nope", "count": 1}])


def test_filters_select_matching_items() -> None:
    paper = build(sections=[{"bank": BANK, "tags": ["collisions"], "count": 1},
                            {"bank": BANK, "difficulty": [2], "types": ["single_choice"],
                             "count": 2}])
    ids = sorted(q.source.id for q in paper.sets[0].questions)
    assert ids == ["t-both", "t-symbols", "t-theta"]
    paper = build(sections=[{"bank": BANK, "ids": ["t-tf", "t-num"], "count": 2}])
    assert {q.source.id for q in paper.sets[0].questions} == {"t-tf", "t-num"}


def test_marks_precedence() -> None:
    paper = build(negative_marking=None, sections=[{"bank": BANK, "ids": ["t-tf"], "count": 1}])
    q = paper.sets[0].questions[0]
    assert (q.marks, q.negative_marks) == (by_id("t-tf").marks, by_id("t-tf").negative_marks)
    paper = build(negative_marking={"fraction": 0.5},
                  sections=[{"bank": BANK, "ids": ["t-tf", "t-essay"], "count": 2, "marks": 4}])
    marks = {q.source.id: (q.marks, q.negative_marks) for q in paper.sets[0].questions}
    assert marks == {"t-tf": (4.0, 2.0), "t-essay": (4.0, 0.0)}  # essays are not objective
    assert paper.total_marks == 8


def test_fixed_options_stay_and_letter_references_follow() -> None:
    item = by_id("t-both")
    assert isinstance(item, SingleChoiceItem)
    seen_orders = set()
    for seed in range(12):
        paper = build(seed=seed, sets=3)
        for s in paper.sets:
            q = next(q for q in s.questions if q.source.id == "t-both")
            shown = q.item
            assert isinstance(shown, SingleChoiceItem)
            assert shown.options[2].fixed_position and q.permutation[2:] == (2, 3)
            # "Both (a) and (b)" still names the options holding Momentum and Kinetic energy.
            refs = [LETTERS.index(c) for c in re.findall(r"\(([a-d])\)", shown.options[2].text)]
            assert {shown.options[r].text for r in refs} == {"Momentum", "Kinetic energy"}
            assert q.key == "c"
            seen_orders.add(tuple(o.text for o in shown.options[:2]))
    assert len(seen_orders) == 2  # the two movable options did swap in some set


def test_unshuffled_items_keep_their_order() -> None:
    for seed in range(5):
        q = next(q for q in build(seed=seed).sets[1].questions if q.source.id == "t-order")
        assert q.permutation == (0, 1, 2) and q.key == "b"
    q = next(q for q in build(shuffle_options=False).sets[1].questions
             if q.source.id == "t-symbols")
    assert q.permutation == (0, 1, 2, 3)


def test_keys_point_at_the_correct_options() -> None:
    for s in build(sets=3).sets:
        for q in s.questions:
            item = q.item
            if isinstance(item, SingleChoiceItem):
                assert item.options[LETTERS.index(q.key)].correct
                assert item.options[LETTERS.index(q.key)].text == q.key_value
            elif isinstance(item, MultipleChoiceItem):
                letters = q.key.split(",")
                assert {item.options[LETTERS.index(x)].text for x in letters} == {"mass", "energy"}
            elif q.source.id == "t-num":
                assert q.key == "19.6 N"
            elif q.source.id == "t-tf":
                assert q.key == "True"
            elif q.source.id == "t-match":
                matches = ["N", "J", "W"]
                shown = [matches[i] for i in q.match_order]
                for pair in q.key.split(", "):
                    num, letter = pair.split("-")
                    assert shown[LETTERS.index(letter)] == matches[int(num) - 1]


def test_letters_are_balanced_in_every_set() -> None:
    for seed in range(6):
        for s in build(seed=seed, sets=4).sets:
            counts = Counter(s.letter_counts())
            values = [counts.get(x, 0) for x in "abcd"]
            assert max(values) - min(values) <= 1, (seed, s.letter, values)


def test_generator_sections_vary_by_set_only_when_asked() -> None:
    def variants(paper: Paper) -> list[set[str]]:
        return [{canonical_json(q.source.variant.params) for q in s.questions if q.source.variant}
                for s in paper.sets]

    same = variants(build(sets=3))
    assert all(v == same[0] for v in same) and len(same[0]) == 2
    differ = variants(build(sets=3, vary="variants"))
    assert all(len(v) == 2 for v in differ)
    assert len(set.union(*differ)) == 6  # 18 distinct parameter sets: no repeats across sets


def test_no_two_variants_share_parameters_and_small_grids_fail() -> None:
    paper = build(sections=[{"generator": "fake.drop", "count": 18}], sets=1)
    params = [canonical_json(q.source.variant.params) for q in paper.sets[0].questions
              if q.source.variant]
    assert len(params) == len(set(params)) == 18
    with pytest.raises(AssemblyError, match="only 18 distinct"):
        build(sections=[{"title": "Too many", "generator": "fake.drop", "count": 19}], sets=1)


def test_variants_mode_reuses_across_sets_only_when_the_grid_is_exhausted() -> None:
    paper = build(sections=[{"generator": "fake.drop", "count": 10}], sets=2, vary="variants")
    for s in paper.sets:
        params = [canonical_json(q.source.variant.params) for q in s.questions if q.source.variant]
        assert len(params) == len(set(params)) == 10


def test_rewrite_references() -> None:
    # source options: a=X, b=Y, c="Both (a) and (b)"; after the move X is at d and Y at a.
    assert rewrite_references("Both (a) and (b)", {0: 3, 1: 0, 2: 2}, 4) == "Both (a) and (d)"
    assert rewrite_references("Neither (A) nor (B)", {0: 1, 1: 0}, 2) == "Neither (A) nor (B)"
    assert rewrite_references("see (z) and (a)", {0: 2}, 3) == "see (z) and (c)"

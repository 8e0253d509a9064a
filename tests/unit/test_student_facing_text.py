"""What students read (stems, options, feedback, solutions) carries no remarks on provenance.

Remarks such as "the seed writes $\\sum_i$" or "the key is kept because it is the seed's"
belong in the bank's NOTES.md; shipped items and the questions of the shipped papers are
checked here, every set and every generated variant included.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path

import pytest

from quizgen.assemble import assemble
from quizgen.bank.files import load_bank
from quizgen.domain import Item
from quizgen.generators import registry
from quizgen.papers.spec import load_spec

REPO = Path(__file__).resolve().parents[2]
BANK_DIR = REPO / "banks" / "classical-mechanics"
PROVENANCE = re.compile(
    r"\bthe seed\b|\bseed's\b|\bseed chapter\b|\bOCR\b|misprint|typesetting error"
    r"|\bkept as\b.*\bbecause\b|\bas printed\b|\bthe source (writes|prints|says)\b",
    re.IGNORECASE,
)


def student_texts(item: Item) -> Iterator[tuple[str, str]]:
    yield "stem", item.stem
    yield "explanation", item.explanation
    yield "general_feedback", item.general_feedback
    for k, o in enumerate(getattr(item, "options", None) or []):
        yield f"option {k + 1}", o.text
        yield f"feedback {k + 1}", o.feedback
    for name in ("feedback_true", "feedback_false"):
        yield name, getattr(item, name, "")
    answer = getattr(item, "answer", None)
    for pair in getattr(answer, "pairs", None) or []:
        yield "pair", f"{pair.prompt} {pair.match}"


def remarks(items: list[Item]) -> list[str]:
    return [f"{it.id} {field}: {m.group(0)!r}" for it in items for field, text in student_texts(it)
            for m in PROVENANCE.finditer(text)]


def test_shipped_bank_items_carry_no_provenance_remarks() -> None:
    assert remarks(load_bank(BANK_DIR).items) == []


@pytest.mark.parametrize("spec_path", sorted((BANK_DIR / "papers").glob("*.yaml")),
                         ids=lambda p: p.stem)
def test_shipped_papers_carry_no_provenance_remarks(spec_path: Path) -> None:
    bank = load_bank(BANK_DIR)
    paper = assemble(load_spec(spec_path), {bank.name: bank.items})
    printed = [q.item for s in paper.sets for q in s.questions]
    assert remarks(printed) == []


def test_generated_questions_carry_no_provenance_remarks() -> None:
    items = [gen.generate(seed, 0, form) for gen in registry.list_generators()
             for form in gen.forms for seed in range(3)]
    assert remarks(items) == []


def test_the_pattern_finds_the_remarks_it_is_for() -> None:
    from quizgen.domain import parse_item

    item = parse_item({"id": "x", "type": "true_false", "stem": "S", "answer": {"value": True},
                       "explanation": "(The seed writes $F_i$.) The answer is kept as (d) "
                                      "because it is the seed's key."})
    assert len(remarks([item])) == 3


def test_sign_sentences_appear_only_when_they_apply() -> None:
    gen = registry.get_generator("momentum.collision-inelastic")
    signs = set()
    for seed in range(60):
        item = gen.generate(seed, 0, "numeric")
        p = {k: float(v) for k, v in item.variant.params.items()}  # type: ignore[union-attr]
        velocity = (p["m1"] * p["v1"] - p["m2"] * p["v2"]) / (p["m1"] + p["m2"])  # B moves at −v2
        negative = velocity < 0
        signs.add(negative)
        assert ("is negative" in item.explanation) == negative, (p, item.explanation)
        assert ("is positive" in item.explanation) == (not negative)
    assert signs == {True, False}  # both cases were generated
    yaml_gen = registry.get_generator("momentum.collision-inelastic-declarative")
    seen = set()
    for seed in range(80):
        item = yaml_gen.generate(seed, 0, "mcq")
        v2 = float(item.variant.params["v2"])  # type: ignore[union-attr]
        seen.add(v2 < 0)
        assert ("negative sign" in item.stem) == (v2 < 0), item.stem
        assert ("at rest" in item.stem) == (v2 == 0)
    assert seen == {True, False}

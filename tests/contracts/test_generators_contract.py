"""Contract every registered generator (Python and YAML) must honour."""

from __future__ import annotations

import json
import math

import pytest

from quizgen.domain import NumericItem, SingleChoiceItem, canonical_json, parse_item
from quizgen.errors import GenerationError
from quizgen.generators.base import Generator, variant_id
from quizgen.generators.distractors import CATALOGUE
from quizgen.generators.registry import generate_variants, get_generator, list_generators

TOPICS = {
    "classical-mechanics/particle/linear-momentum",
    "classical-mechanics/particle/angular-momentum",
    "classical-mechanics/particle/work-energy",
    "classical-mechanics/particle/conservative-forces",
    "classical-mechanics/particle/energy-conservation",
    "classical-mechanics/system/centre-of-mass",
    "classical-mechanics/system/conservation-laws",
    "classical-mechanics/constraints/classification",
    "classical-mechanics/constraints/degrees-of-freedom",
    "classical-mechanics/virtual-work",
    "classical-mechanics/dalembert",
    "classical-mechanics/lagrange/equations",
    "classical-mechanics/lagrange/pendulum",
    "classical-mechanics/lagrange/oscillator",
    "classical-mechanics/lagrange/atwood",
}
IDS = [g.id for g in list_generators()]
SEEDS = (0, 1, 7, 123456789)


def _on_grid(gen: Generator, name: str, value: object) -> bool:
    p = next(q for q in gen.params if q.name == name)
    if p.choices:
        return value in p.choices
    assert p.low is not None and p.high is not None and p.step is not None
    assert isinstance(value, int | float)
    k = (float(value) - p.low) / p.step
    return p.low - 1e-9 <= float(value) <= p.high + 1e-9 and abs(k - round(k)) < 1e-6


def test_enough_generators_registered() -> None:
    assert len(IDS) >= 20
    assert len(set(IDS)) == len(IDS)


@pytest.mark.parametrize("gen_id", IDS)
def test_declaration(gen_id: str) -> None:
    gen = get_generator(gen_id)
    assert gen.id and gen.version and gen.title
    assert gen.topic in TOPICS, gen.topic
    assert gen.forms and set(gen.forms) <= {"mcq", "numeric"}
    json.dumps(gen.info())  # the CLI's `generators list --json` must serialise
    for p in gen.params:
        assert p.size >= 1


@pytest.mark.parametrize("gen_id", IDS)
def test_items_valid_deterministic_and_tagged(gen_id: str) -> None:
    gen = get_generator(gen_id)
    for form in gen.forms:
        for seed in SEEDS:
            a = gen.generate(seed, 0, form)
            b = gen.generate(seed, 0, form)
            da, db = a.model_dump(mode="json"), b.model_dump(mode="json")
            assert canonical_json(da) == canonical_json(db), "not deterministic"
            assert parse_item(da).model_dump(mode="json") == da, "item does not re-validate"
            assert a.id and a.topic == gen.topic
            v = a.variant
            assert v is not None
            assert (v.generator, v.version, v.seed, v.index, v.form) == (
                gen.id, gen.version, seed, 0, form)
            assert v.variant_id == variant_id(gen.identity, gen.version, v.params, form)
            assert set(v.params) == {p.name for p in gen.params}
            for name, value in v.params.items():
                assert _on_grid(gen, name, value), (name, value)
            if form == "numeric":
                assert isinstance(a, NumericItem)
                assert math.isfinite(a.answer.value)
            else:
                assert isinstance(a, SingleChoiceItem)
                assert sum(o.correct for o in a.options) == 1
                for o in a.options:
                    if not o.correct:
                        assert o.misconception in CATALOGUE, o
                        assert o.feedback.strip()


@pytest.mark.parametrize("gen_id", IDS)
def test_forms_honoured(gen_id: str) -> None:
    gen = get_generator(gen_id)
    for form in ("mcq", "numeric"):
        if form not in gen.forms:
            with pytest.raises(GenerationError):
                gen.generate(0, 0, form)  # type: ignore[arg-type]


@pytest.mark.parametrize("gen_id", IDS)
def test_variants_prefix_stable_and_distinct_seeds(gen_id: str) -> None:
    gen = get_generator(gen_id)
    form = gen.forms[0]
    short = generate_variants(gen_id, 5, 3, form)
    long = generate_variants(gen_id, 5, 6, form)
    assert [i.model_dump(mode="json") for i in short] == [
        i.model_dump(mode="json") for i in long[:3]]
    assert [i.variant.index for i in long if i.variant] == list(range(6))


@pytest.mark.parametrize("gen_id", IDS)
def test_param_override_respected(gen_id: str) -> None:
    gen = get_generator(gen_id)
    base = gen.generate(3, 0, gen.forms[0])
    assert base.variant is not None
    again = gen.generate(3, 0, gen.forms[0], params=dict(base.variant.params))
    assert again.model_dump(mode="json") == base.model_dump(mode="json")

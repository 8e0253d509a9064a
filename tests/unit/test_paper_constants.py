"""A paper's instructions quote the g its generated questions use, recomputed independently."""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from pathlib import Path

import pytest

from quizgen.assemble import Paper, assemble
from quizgen.bank.files import load_bank
from quizgen.domain import NumericItem, SingleChoiceItem
from quizgen.errors import AssemblyError
from quizgen.generators import registry
from quizgen.papers.spec import PaperSpec, load_spec

REPO = Path(__file__).resolve().parents[2]
BANK_DIR = REPO / "banks" / "classical-mechanics"
G_TEXT = re.compile(r"(?<![\w\\])g\s*=\s*(\d+(?:\.\d+)?)")
Formula = Callable[[Mapping[str, float], float], float]


def _sin(deg: float) -> float:
    return math.sin(math.radians(deg))


# The answer from the parameters and g, written from the physics (not from the generators).
FORMULAS: dict[str, Formula] = {
    "atwood.acceleration": lambda p, g: (p["m1"] - p["m2"]) * g / (p["m1"] + p["m2"]),
    "atwood.tension": lambda p, g: 2 * p["m1"] * p["m2"] * g / (p["m1"] + p["m2"]),
    "atwood.speed": lambda p, g: math.sqrt(2 * p["d"] * (p["m1"] - p["m2"]) * g / (p["m1"] + p["m2"])),
    "pendulum.small-angle-period": lambda p, g: 2 * math.pi * math.sqrt(p["l"] / g),
    "energy.incline-speed": lambda p, g: math.sqrt(p["v0"] ** 2 + 2 * g * p["d"] * _sin(p["alpha"])),
    "virtual-work.lever": lambda p, g: p["m"] * g * p["a"] / p["b"],
    "virtual-work.pulley": lambda p, g: p["m"] * g / p["n"],
    "atwood.acceleration-declarative": lambda p, g: (p["m1"] - p["m2"]) * g / (p["m1"] + p["m2"]),
    "atwood.tension-declarative": lambda p, g: 2 * p["m1"] * p["m2"] * g / (p["m1"] + p["m2"]),
    "energy.free-fall-speed": lambda p, g: math.sqrt(2 * g * p["h"]),
    "pendulum.small-angle-period-declarative": lambda p, g: 2 * math.pi * math.sqrt(p["l"] / g),
    "atwood.heavier-mass": lambda p, g: p["m2"] * (g + p["a"]) / (g - p["a"]),
}


def _number(tex: str) -> float:
    """The value of an option such as ``$2.29\\ \\mathrm{s}$`` or ``$1.6 \\times 10^{-3}\\,…$``."""
    m = re.search(r"(-?\d+(?:\.\d+)?)(?:\s*\\times\s*10\^\{?(-?\d+)\}?)?", tex)
    assert m, tex
    return float(m.group(1)) * (10 ** int(m.group(2)) if m.group(2) else 1)


def key_number(item: object) -> tuple[float, float]:
    """(printed key, relative tolerance it is printed to)."""
    if isinstance(item, NumericItem):
        return item.answer.value, item.answer.tolerance_rel or 0.01
    assert isinstance(item, SingleChoiceItem)
    return _number(item.options[item.correct_index()].text), 0.006  # 3 figures shown


def instruction_g(paper: Paper) -> float:
    found = {float(m) for t in paper.spec.instructions for m in G_TEXT.findall(t)}
    assert len(found) == 1, paper.spec.instructions
    return found.pop()


def check_questions(paper: Paper) -> int:
    """Every generated question agrees with the instructions' g; returns how many were
    recomputed from their own formula."""
    g = instruction_g(paper)
    recomputed = 0
    for pset in paper.sets:
        for q in pset.questions:
            v = q.source.variant
            if v is None:
                continue
            for stated in G_TEXT.findall(q.item.stem):
                assert float(stated) == g, (v.generator, q.item.stem)
            formula = FORMULAS.get(v.generator)
            if formula is not None:
                params = {k: float(x) for k, x in v.params.items()}
                want = formula(params, g)
                got, tol = key_number(q.item)
                assert math.isclose(got, want, rel_tol=tol), (v.generator, params, got, want)
                recomputed += 1
    return recomputed


def _paper(gen_id: str, form: str, seed: int) -> Paper:
    spec = PaperSpec.model_validate({
        "title": "g", "sets": 2, "seed": seed, "vary": "variants",
        "instructions": [r"Use $g = {{const:g}}\ \mathrm{m\,s^{-2}}$ where needed."],
        "sections": [{"generator": gen_id, "form": form, "count": 3}],
    })
    return assemble(spec, {})


def _g_generators() -> list[str]:
    return sorted(g.id for g in registry.list_generators() if "g" in g.constants(
        g.generate(0, 0, g.forms[0]).variant.params))  # type: ignore[union-attr]


@pytest.mark.parametrize("gen_id", _g_generators())
def test_instructions_quote_the_g_every_generator_answers_with(gen_id: str) -> None:
    gen = registry.get_generator(gen_id)
    recomputed = 0
    for form in gen.forms:
        for seed in (1, 2, 3):
            recomputed += check_questions(_paper(gen_id, form, seed))
    assert recomputed > 0 or gen_id not in FORMULAS


def test_every_generator_that_prints_g_reports_it() -> None:
    quoting = set(_g_generators())
    assert len(quoting & set(FORMULAS)) >= 10
    for gen in registry.list_generators():
        for seed in range(3):
            item = gen.generate(seed, 0, gen.forms[0])
            if G_TEXT.search(item.stem) and gen.id not in quoting:
                pytest.fail(f"{gen.id} prints g in its stem but reports no g constant")


def test_the_end_term_paper_states_the_g_of_its_questions() -> None:
    bank = load_bank(BANK_DIR)
    paper = assemble(load_spec(BANK_DIR / "papers" / "end-term-mixed.yaml"),
                     {bank.name: bank.items})
    assert check_questions(paper) >= 8  # every set's pendulum, Atwood and incline questions


def test_a_stated_g_other_than_the_questions_is_refused() -> None:
    spec = {
        "title": "g", "sets": 1, "seed": 1,
        "instructions": [r"Use $g = 9.8\ \mathrm{m\,s^{-2}}$."],
        "sections": [{"generator": "pendulum.small-angle-period", "count": 1}],
    }
    with pytest.raises(AssemblyError, match=r"g = 9.8 but the questions use g = 9.81"):
        assemble(PaperSpec.model_validate(spec), {})
    spec["instructions"] = [r"Use $g = {{const:g}}$."]
    spec["sections"] = [{"generator": "oscillator.period", "count": 1}]
    with pytest.raises(AssemblyError, match="no generated question"):
        assemble(PaperSpec.model_validate(spec), {})

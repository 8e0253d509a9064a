"""Wrong-option feedback is about the question asked: it explains that option's slip in that
question (an Atwood option does not talk about inelastic collisions, a static lever not about
accelerating masses, a differentiation slip not about integration)."""

from __future__ import annotations

import re

import pytest

from quizgen.domain import SingleChoiceItem
from quizgen.generators.distractors import CATALOGUE
from quizgen.generators.registry import get_generator, list_generators

MCQ = [g.id for g in list_generators() if "mcq" in g.forms]
SEEDS = 120

#: A feedback that names one of these subjects must be on an item about it: (words in the
#: feedback, words one of which the stem, options or solution must contain).
SUBJECTS: tuple[tuple[tuple[str, ...], tuple[str, ...]], ...] = (
    (("collision", "inelastic"), ("collid", "collision", "stick together")),
    (("explosion", "fragment"), ("explod", "fragment", "piece")),
    (("spring",), ("spring",)),
    (("slope", "incline"), ("slope", "incline")),
    (("tension",), ("tension", "string", "rope")),
    (("∫", "integrat", "antiderivative"), ("\\int", "integral", "work")),
    (("pendulum", "bob"), ("pendulum", "bob")),
    (("centre of mass",), ("centre of mass",)),
    (("atwood",), ("atwood",)),
    (("rigid body",), ("rigid bod",)),
    (("lever",), ("lever",)),
    (("magnetic", "lorentz"), ("magnetic",)),
    (("kinetic energy", "½mv²", "spring energy"), ("energy", "lagrangian", "t =", "l =", "speed")),
)


def _variants(gen_id: str) -> list[SingleChoiceItem]:
    gen = get_generator(gen_id)
    out = []
    for seed in range(SEEDS):
        item = gen.generate(seed, 0, "mcq")
        assert isinstance(item, SingleChoiceItem)
        out.append(item)
    return out


@pytest.mark.parametrize("gen_id", MCQ)
def test_every_wrong_option_has_feedback_written_for_its_question(gen_id: str) -> None:
    """No wrong option falls back on the catalogue's generic sentence (the documented
    near-miss ladder excepted): each generator explains its own distractors."""
    for item in _variants(gen_id):
        for o in item.options:
            if o.correct or o.misconception == "near-miss":
                continue
            assert o.misconception in CATALOGUE
            assert o.feedback.strip(), (gen_id, o.text)
            assert o.feedback != CATALOGUE[o.misconception].feedback_template, (
                gen_id, o.misconception, o.feedback)


@pytest.mark.parametrize("gen_id", MCQ)
def test_feedback_names_only_subjects_of_its_question(gen_id: str) -> None:
    for item in _variants(gen_id):
        context = " ".join([item.stem, item.explanation or "", *(o.text for o in item.options)])
        context = context.lower()
        for o in item.options:
            if o.correct:
                continue
            fb = o.feedback.lower()
            for said, needed in SUBJECTS:
                if any(w in fb for w in said):
                    assert any(w in context for w in needed), (gen_id, o.misconception, o.feedback)


def test_small_angle_feedback_quotes_the_exact_period_correctly() -> None:
    """The exact period is 4√(l/g) K(m) with the parameter m = sin²(θ₀/2), not K(sin(θ₀/2))."""
    for item in _variants("pendulum.large-amplitude-period"):
        for o in item.options:
            assert not re.search(r"K\(sin\(θ₀/2\)\)", o.feedback), o.feedback

"""YAML generators: determinism, solve-for-any-unknown, keys re-derived independently, FILE:LINE errors."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from quizgen.domain import NumericItem, SingleChoiceItem
from quizgen.errors import GenerationError, ParseError, QuizgenError
from quizgen.generators.declarative import (
    DeclarativeGenerator,
    load_yaml_generator,
    load_yaml_generators,
    shipped_files,
)

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "generators"
SEEDS = range(300)

Params = Mapping[str, float]


def _sqrt(x: float) -> float:
    return math.sqrt(x)


# Each shipped generator's key, written directly from the physics (numpy/math, not the model).
INDEPENDENT: dict[str, Callable[[Params], float]] = {
    "atwood.acceleration-declarative": lambda p: (p["m1"] - p["m2"]) * p["g"] / (p["m1"] + p["m2"]),
    "atwood.tension-declarative": lambda p: 2 * p["m1"] * p["m2"] * p["g"] / (p["m1"] + p["m2"]),
    # inverse problem: the key is whatever mass makes the *forward* Newton solution give `a`
    "atwood.heavier-mass": lambda p: float(
        __import__("scipy.optimize", fromlist=["brentq"]).brentq(
            lambda m1: (m1 - p["m2"]) * p["g"] / (m1 + p["m2"]) - p["a"], p["m2"], 1e6
        )
    ),
    "oscillator.period-declarative": lambda p: 2 * math.pi * _sqrt(p["m"] / p["k"]),
    "oscillator.spring-constant": lambda p: (2 * math.pi / p["T"]) ** 2 * (p["m"] / 1000),
    "pendulum.small-angle-period-declarative": lambda p: 2 * math.pi * _sqrt(p["l"] / p["g"]),
    "momentum.collision-inelastic-declarative": lambda p: (p["m1"] * p["v1"] + p["m2"] * p["v2"])
    / (p["m1"] + p["m2"]),
    "momentum.explosion-declarative": lambda p: p["m1"] * p["v1"] / (p["M"] - p["m1"]),
    "com.two-particles": lambda p: float(
        np.average([p["x1"], p["x2"]], weights=[p["m1"], p["m2"]])
    ),
    "energy.spring-launch-speed": lambda p: (p["x"] / 100) * _sqrt(p["k"] / p["m"]),
    "energy.free-fall-speed": lambda p: _sqrt(2 * p["g"] * p["h"]),
}


@pytest.fixture(scope="module")
def gens() -> list[DeclarativeGenerator]:
    return load_yaml_generators()


def test_at_least_six_shipped_covering_sections(gens: list[DeclarativeGenerator]) -> None:
    assert len(gens) >= 6
    # named by topic like the Python families; the first published "yaml." id stays an alias
    assert all(not g.id.startswith("yaml.") and g.identity.startswith("yaml.") for g in gens)
    topics = {g.topic for g in gens}
    assert len(topics) >= 5
    assert {g.id for g in gens} == set(INDEPENDENT), "every shipped generator needs a check here"
    assert len(shipped_files()) == len(gens)


def _key_from_options(item: SingleChoiceItem) -> str:
    return item.options[item.correct_index()].text


@pytest.mark.parametrize("gen_id", sorted(INDEPENDENT))
def test_every_shipped_generator_over_300_seeds(gens: list[DeclarativeGenerator], gen_id: str) -> None:
    from quizgen.generators.distractors import CATALOGUE
    from quizgen.generators.options import validate_option_set
    from quizgen.symbolic.numeric import latex_quantity, relative_gap, round_sig

    gen = next(g for g in gens if g.id == gen_id)
    independent = INDEPENDENT[gen_id]
    slots = [0, 0, 0, 0]
    for seed in SEEDS:
        audit = gen.audit(seed, 0, "mcq")
        item = audit.item
        assert isinstance(item, SingleChoiceItem)
        params = {k: float(v) for k, v in item.variant.params.items()}  # type: ignore[union-attr]
        expected = independent(params)
        assert audit.answer == pytest.approx(expected, rel=1e-9), (seed, params)
        a = gen.compiled.spec.answer
        assert _key_from_options(item) == f"${latex_quantity(audit.answer, a.unit, a.sig_figs)}$"
        shown = round_sig(audit.answer, a.sig_figs)
        half_ulp = 0.5 * 10 ** (math.floor(math.log10(abs(expected))) - a.sig_figs + 1)
        assert abs(shown - expected) <= half_ulp * (1 + 1e-9)
        assert len(item.options) == 4
        assert validate_option_set(audit.option_set) == []
        values = audit.option_set.values
        for i, v in enumerate(values):
            assert math.isfinite(v) and v > 0
            if i != audit.option_set.key_index:
                assert abs(v - values[audit.option_set.key_index]) > 0.01 * abs(expected)
            for j in range(i):
                assert relative_gap(v, values[j]) >= 0.02
        for o in item.options:
            assert o.correct or o.misconception in CATALOGUE
        assert item.topic == gen.topic and item.explanation and "$$" in item.explanation
        slots[item.correct_index()] += 1
        if seed % 30 == 0:
            num = gen.generate(seed, 0, "numeric")
            assert isinstance(num, NumericItem)
            assert num.answer.value == pytest.approx(expected, rel=1e-9)
            assert num.answer.unit == a.unit and num.answer.sig_figs == a.sig_figs
            assert num.answer.accepts(expected * 1.005) and not num.answer.accepts(expected * 1.02)
    # key position uniform (χ² with p < 0.001 as in `generators check`)
    assert stats.chisquare(slots).pvalue > 0.001, slots


def test_pendulum_key_against_rk4_within_the_stated_approximation(
    gens: list[DeclarativeGenerator],
) -> None:
    """θ₀ ≤ 10°: the small-angle period is within 0.2 % of the true (integrated) period."""
    gen = next(g for g in gens if g.id == "pendulum.small-angle-period-declarative")
    for seed in range(4):
        item = gen.generate(seed, 0, "numeric")
        assert isinstance(item, NumericItem)
        p = item.variant.params  # type: ignore[union-attr]
        l_, g_, th0 = float(p["l"]), float(p["g"]), math.radians(float(p["theta0"]))
        state = np.array([th0, 0.0])
        dt = 1e-3 * math.sqrt(l_ / g_)
        t, prev = 0.0, state.copy()
        crossings: list[float] = []
        w2 = g_ / l_

        def f(s: np.ndarray, w2: float = w2) -> np.ndarray:
            return np.array([s[1], -w2 * math.sin(s[0])])

        while len(crossings) < 2:
            k1 = f(state)
            k2 = f(state + dt / 2 * k1)
            k3 = f(state + dt / 2 * k2)
            k4 = f(state + dt * k3)
            prev, state = state, state + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += dt
            if prev[1] < 0 <= state[1] or prev[1] > 0 >= state[1]:  # turning points
                frac = prev[1] / (prev[1] - state[1])
                crossings.append(t - dt + frac * dt)
        period = 2 * (crossings[1] - crossings[0])
        assert item.answer.value == pytest.approx(period, rel=2e-3)


def test_determinism_same_seed_same_json(gens: list[DeclarativeGenerator]) -> None:
    for gen in gens:
        for form in gen.forms:
            a = gen.generate(11, 3, form).model_dump_json()
            b = gen.generate(11, 3, form).model_dump_json()
            assert a == b
        assert gen.generate(11, 3).model_dump_json() != gen.generate(11, 4).model_dump_json()


def test_determinism_across_processes() -> None:
    code = (
        "from quizgen.generators.declarative import load_yaml_generators\n"
        "print('|'.join(g.generate(5, 2, f).model_dump_json() "
        "for g in load_yaml_generators() for f in g.forms))\n"
    )
    runs = [
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                       env={"PYTHONHASHSEED": str(seed), "PATH": "/usr/bin:/bin",
                            **{k: v for k, v in os.environ.items() if k == "PYTHONPATH"}}).stdout
        for seed in (7,)
    ]
    assert runs[0].strip()
    here = "|".join(
        g.generate(5, 2, f).model_dump_json() for g in load_yaml_generators() for f in g.forms
    )
    assert runs[0].strip() == here


def test_solve_for_any_unknown_roots_substitute_back() -> None:
    gen = load_yaml_generator(FIXTURES / "good-inline.yaml", trusted=True)
    assert gen.compiled.unknown == "m1" and gen.version == "2"
    for seed in range(100):
        params = gen.sample(np.random.default_rng(seed))
        sol = gen.solve(params)
        a, m2, g = (float(params[n]) for n in ("a", "m2", "g"))
        m1 = float(sol.answer)
        # substitute back into the forward relations, written here directly
        assert (m1 - m2) * g / (m1 + m2) == pytest.approx(a, rel=1e-9)
        assert sol.values["T"] == pytest.approx(2 * m1 * m2 * g / (m1 + m2), rel=1e-9)
        assert m1 > m2 > 0


def test_positive_root_chosen_and_ambiguity_reported() -> None:
    text = (FIXTURES / "two-roots.yaml").read_text()
    with pytest.raises(GenerationError) as info:
        load_yaml_generator(text.replace("VALID_IF_PLACEHOLDER", ""), filename="two-roots.yaml",
                            trusted=True)
    assert str(info.value).startswith("two-roots.yaml:15:")
    assert "2 valid solutions" in str(info.value) and "valid_if" in str(info.value)
    gen = load_yaml_generator(text.replace("VALID_IF_PLACEHOLDER", 'valid_if: ["v < 0"]'),
                              filename="two-roots.yaml", trusted=True)
    for seed in range(20):
        item = gen.generate(seed, 0, "numeric")
        assert isinstance(item, NumericItem)
        p = item.variant.params  # type: ignore[union-attr]
        assert item.answer.value == pytest.approx(-math.sqrt(2 * float(p["g"]) * float(p["h"])))
    # the spring launcher's model has ±v roots; `positive: [v]` picks the + one
    spring = next(g for g in load_yaml_generators() if g.id == "energy.spring-launch-speed")
    assert len(spring.compiled.roots) == 2  # v = ±x√(k/m)
    for seed in range(20):
        params = spring.sample(np.random.default_rng(seed))
        sol = spring.solve(params)
        k, x, m = (float(params[n]) for n in ("k", "x", "m"))
        assert sol.answer == pytest.approx(x / 100 * math.sqrt(k / m), rel=1e-9)
        chosen = spring.compiled.roots[sol.values["_root"]].values["v"]
        assert not chosen.could_extract_minus_sign()


BAD = [
    ("bad-unknown-field.yaml", ParseError, 9, "params.1.lo: unknown field"),
    ("bad-expression.yaml", ParseError, 12, "implicit multiplication"),
    ("bad-dimension.yaml", GenerationError, 13, "the left side has dimensions"),
    ("bad-answer-unit.yaml", GenerationError, 11, "declared unit 'm'"),
    ("bad-misconception.yaml", ParseError, 15, "unknown misconception 'no-such-error'"),
    ("bad-template.yaml", ParseError, 14, "unknown variable 'omega_q'"),
    ("bad-syntax.yaml", ParseError, 6, "YAML syntax error"),
    ("bad-given.yaml", ParseError, 8, "has no parameter"),
    ("bad-figure.yaml", ParseError, 16, "must not show what the question asks for"),
]


@pytest.mark.parametrize(("name", "exc_type", "line", "fragment"), BAD)
def test_bad_yaml_reports_file_and_line(
    name: str, exc_type: type[QuizgenError], line: int, fragment: str
) -> None:
    with pytest.raises(exc_type) as info:
        load_yaml_generator(FIXTURES / name, filename=name, trusted=True)
    msg = str(info.value)
    assert msg.startswith(f"{name}:{line}: "), msg
    assert fragment in msg


@pytest.mark.parametrize(("name", "exc_type", "line", "fragment"), BAD[:3])
def test_bad_yaml_untrusted_path_reports_the_same(
    name: str, exc_type: type[QuizgenError], line: int, fragment: str
) -> None:
    with pytest.raises(exc_type) as info:
        load_yaml_generator((FIXTURES / name).read_text(), filename=name, timeout_s=20)
    assert str(info.value).startswith(f"{name}:{line}: ") and fragment in str(info.value)


def test_untrusted_generator_matches_trusted() -> None:
    text = (FIXTURES / "good-inline.yaml").read_text()
    trusted = load_yaml_generator(text, filename="u.yaml", trusted=True)
    untrusted = load_yaml_generator(text, filename="u.yaml", timeout_s=20)
    assert not untrusted.trusted
    for seed in range(3):
        assert (
            trusted.generate(seed).model_dump_json() == untrusted.generate(seed).model_dump_json()
        )


def test_stem_and_worked_solution(gens: list[DeclarativeGenerator]) -> None:
    gen = next(g for g in gens if g.id == "energy.spring-launch-speed")
    item = gen.generate(0, 0, "mcq")
    p = item.variant.params  # type: ignore[union-attr]
    assert f"{float(p['x']):.1f}\\,\\mathrm{{cm}}" in item.stem
    # the substituted step shows x converted to metres, then the answer with its unit
    assert f"{float(p['x']) / 100:.3g}" in item.explanation
    assert "**Answer:** $v = " in item.explanation and "\\mathrm{m/s}" in item.explanation
    info = gen.info()
    assert info["source"] == "yaml" and info["unknown"] == "v"
    assert [q["name"] for q in info["params"]] == ["k", "x", "m"]


def test_param_override_and_forms(gens: list[DeclarativeGenerator]) -> None:
    gen = next(g for g in gens if g.id == "atwood.acceleration-declarative")
    item = gen.generate(0, 0, "numeric", params={"m1": 5.0, "m2": 3.0})
    assert isinstance(item, NumericItem)
    assert item.answer.value == pytest.approx(2 * 9.81 / 8)
    with pytest.raises(GenerationError):
        gen.generate(0, 0, "numeric", params={"m1": 3.0, "m2": 3.0})  # breaks m1 >= m2 + 0.5
    data = json.loads(item.model_dump_json())
    assert data["variant"]["generator"] == "atwood.acceleration-declarative"


def test_figures_from_parameters(gens: list[DeclarativeGenerator]) -> None:
    with_figure = {g.id for g in gens if g.compiled.spec.figure is not None}
    assert {"atwood.acceleration-declarative", "pendulum.small-angle-period-declarative",
            "oscillator.period-declarative"} <= with_figure
    gen = next(g for g in gens if g.id == "atwood.acceleration-declarative")
    item = gen.generate(4, 0, "mcq")
    p = item.variant.params  # type: ignore[union-attr]
    assert item.figure is not None
    labels = [e.text for e in item.figure.elements if getattr(e, "kind", "") == "label"]
    assert any(f"{float(p['m1']):g}" in t for t in labels)


def test_real_root_chosen_among_complex_ones() -> None:
    """x³ + x = y has one real root and two complex ones; only the real one is valid."""
    gen = load_yaml_generator(FIXTURES / "cubic.yaml", trusted=True)
    assert len(gen.compiled.roots) == 3
    for seed in range(30):
        item = gen.generate(seed, 0, "numeric")
        assert isinstance(item, NumericItem)
        y = float(item.variant.params["y"])  # type: ignore[union-attr]
        real = [r.real for r in np.roots([1, 0, 1, -y]) if abs(r.imag) < 1e-9]
        assert item.answer.value == pytest.approx(real[0], rel=1e-9)

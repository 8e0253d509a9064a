"""The misconception catalogue and MCQ option assembly (validity for every variant)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import chisquare

from quizgen.errors import GenerationError
from quizgen.generators.base import make_rng
from quizgen.generators.distractors import CATALOGUE, NEAR_MISS_FACTORS, feedback_for
from quizgen.generators.options import (
    NumericCandidate,
    NumericRules,
    SymbolicCandidate,
    TextCandidate,
    numeric_options,
    rel_gap,
    shuffled,
    symbolic_options,
    text_options,
    validate_numeric_set,
    validate_option_set,
)

REQUIRED = {
    "sum-for-difference", "forgot-2pi", "inverted-ratio", "sign-of-V-in-L", "dropped-dot",
    "sin-cos-swap", "degrees-for-radians", "wrong-power", "unit-prefix-slip", "missing-half",
    "doubled", "forgot-gravity-component", "wrong-sign", "r-cross-p-order", "torque-r-cross-p",
    "small-angle-used-at-large-amplitude", "period-for-frequency", "mass-not-weighted",
    "momentum-not-vector", "3N-plus-k", "rigid-body-3-dof",
    "velocity-dependent-means-nonconservative", "holonomic-vs-scleronomous", "near-miss",
}


def test_catalogue_documents_every_required_error() -> None:
    assert REQUIRED <= set(CATALOGUE)
    assert len(CATALOGUE) >= 20
    for name, m in CATALOGUE.items():
        assert m.name == name and m.title and m.description and m.feedback_template
    assert "1 ± 0.1" in CATALOGUE["near-miss"].description
    assert feedback_for("forgot-2pi")


def test_unknown_misconception_is_named() -> None:
    with pytest.raises(KeyError, match="no-such"):
        feedback_for("no-such")


def _values_from(oset) -> list[float]:  # type: ignore[no-untyped-def]
    return list(oset.values)


@settings(max_examples=300, deadline=None)
@given(
    key=st.floats(0.01, 1e4),
    factors=st.lists(st.floats(-3, 3), max_size=6),
    seed=st.integers(0, 2**32),
    sig=st.integers(2, 4),
)
def test_numeric_options_always_valid(key: float, factors: list[float], seed: int, sig: int) -> None:
    rules = NumericRules(sig=sig)
    cands = [NumericCandidate(key * f, "doubled") for f in factors]
    oset = numeric_options(key, cands, "m/s", make_rng(seed), rules=rules)
    assert validate_option_set(oset) == []
    vals = _values_from(oset)
    assert len(vals) == 4 and all(v > 0 for v in vals)
    for i in range(4):
        for j in range(i):
            assert rel_gap(vals[i], vals[j]) >= 0.02
    texts = [o.text for o in oset.options]
    assert len(set(texts)) == 4
    assert oset.options[oset.key_index].correct


def test_candidates_inside_tolerance_or_too_close_are_dropped() -> None:
    key = 10.0
    cands = [
        NumericCandidate(10.05, "doubled"),    # inside 1 % tolerance
        NumericCandidate(-5.0, "wrong-sign"),  # negative where physics forbids
        NumericCandidate(math.nan, "wrong-power"),
        NumericCandidate(20.0, "doubled"),
        NumericCandidate(20.2, "missing-half"),  # < 2 % from 20.0
    ]
    oset = numeric_options(key, cands, "N", make_rng(1))
    names = [o.misconception for o in oset.options if not o.correct]
    assert names[0] == "doubled" and names.count("near-miss") == 2
    assert validate_option_set(oset) == []


def test_near_miss_fills_from_documented_ladder() -> None:
    oset = numeric_options(5.0, [], "kg", make_rng(0))
    wrong = sorted(v for i, v in enumerate(oset.values) if i != oset.key_index)
    allowed = {round(5.0 * f, 9) for f in NEAR_MISS_FACTORS}
    assert all(round(v, 9) in allowed for v in wrong)


def test_impossible_option_set_raises() -> None:
    rules = NumericRules(lower=0.0, upper=1.0, integer=True, strict_lower=False)
    with pytest.raises(GenerationError):
        numeric_options(1.0, [], "", make_rng(0), rules=rules)


def test_validate_numeric_set_detects_problems() -> None:
    r = NumericRules()
    assert validate_numeric_set([1.0, 1.005, 2.0, 3.0], 0, r)  # within tolerance
    assert validate_numeric_set([1.0, 2.0, 2.01, 3.0], 0, r)  # < 2 % apart
    assert validate_numeric_set([1.0, -2.0, 2.5, 3.0], 0, r)  # negative
    assert validate_numeric_set([1.0, 2.0, 2.5, 3.0], 0, r) == []


def test_key_position_uniform() -> None:
    counts = [0, 0, 0, 0]
    for seed in range(2000):
        oset = numeric_options(3.0, [NumericCandidate(6.0, "doubled")], "m", make_rng(seed))
        counts[oset.key_index] += 1
    assert chisquare(counts).pvalue > 0.001


def test_symbolic_options_drop_equivalent_candidates() -> None:
    x, k, m = sp.symbols("x k m", positive=True)
    key = SymbolicCandidate("k x^2/2", k * x**2 / 2)
    cands = [
        SymbolicCandidate("x^2 k / 2", x**2 * k / 2, "doubled"),   # same expression
        SymbolicCandidate("k x^2", k * x**2, "missing-half"),
        SymbolicCandidate("k x", k * x, "wrong-power"),
        SymbolicCandidate("-k x^2/2", -k * x**2 / 2, "wrong-sign"),
    ]
    oset = symbolic_options(key, cands, make_rng(0))
    shown = {o.text for o in oset.options}
    assert "$x^2 k / 2$" not in shown and len(shown) == 4


def test_symbolic_equations_equal_up_to_a_factor() -> None:
    q, qdd, g, length = sp.symbols("q qddot g l", positive=True)
    key = SymbolicCandidate("eq", qdd + g / length * sp.sin(q))
    scaled = SymbolicCandidate("scaled", length * qdd + g * sp.sin(q), "doubled")
    others = [SymbolicCandidate(f"o{i}", qdd + i * sp.cos(q), "sin-cos-swap") for i in (1, 2, 3)]
    oset = symbolic_options(key, [scaled, *others], make_rng(0), variables=("q", "qdot", "qddot"))
    assert "$scaled$" not in {o.text for o in oset.options}


def test_symbolic_options_raise_when_not_enough() -> None:
    x = sp.Symbol("x")
    with pytest.raises(GenerationError):
        symbolic_options(SymbolicCandidate("x", x), [SymbolicCandidate("x+0", x + 0, "doubled")],
                         make_rng(0))


def test_text_options_distinct() -> None:
    oset = text_options("A", [TextCandidate("A"), TextCandidate("B", "doubled"),
                              TextCandidate("C", "doubled"), TextCandidate("D", "doubled")],
                        make_rng(0))
    assert sorted(o.text for o in oset.options) == ["A", "B", "C", "D"]


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**32), n=st.integers(0, 12))
def test_shuffled_is_a_permutation(seed: int, n: int) -> None:
    items = list(range(n))
    out = shuffled(make_rng(seed), items)
    assert sorted(out) == items
    assert shuffled(make_rng(seed), items) == out


def test_near_miss_ladder_is_spread() -> None:
    f = np.array(NEAR_MISS_FACTORS)
    assert np.all(np.abs(f - 1) >= 0.1 - 1e-9)

"""Property: whatever text comes in, the parser returns a sympy object or raises ParseError.

Two generators: sequences of grammar tokens (mostly near-valid expressions, so the deep parts
of the parser are exercised) and arbitrary unicode text. 2000 + 600 examples, < 30 s.
"""

from __future__ import annotations

import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from quizgen.errors import ParseError
from quizgen.symbolic.parse import parse_equation, parse_expression, parse_relation

NAMES = ["x", "y", "m1", "thetadot", "e"]
TOKENS = [
    "x", "y", "m1", "thetadot", "e", "pi", "zz", "sin", "cos", "sqrt", "atan2", "log", "exp",
    "abs", "0", "1", "2", "9", "10", "0.5", "1e3", "1e-3", "3.", ".5", "1e400", "99999999999",
    "+", "-", "*", "/", "^", "**", "(", ")", ",", "=", "<", ">=", " ", "_", "$", "−", "×", "²",
    "9**9", "2^1000", "\x00", "é",
]  # fmt: skip

token_text = st.lists(st.sampled_from(TOKENS), min_size=0, max_size=40).map("".join)
raw_text = st.text(max_size=80)


def _check(text: str) -> None:
    try:
        out = parse_expression(text, NAMES)
    except ParseError as exc:
        assert exc.column >= 0
        return
    assert isinstance(out, sp.Basic)


@settings(max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(token_text)
def test_only_parse_error_escapes_token_soup(text: str) -> None:
    _check(text)


@settings(max_examples=400, deadline=None)
@given(raw_text)
def test_only_parse_error_escapes_random_unicode(text: str) -> None:
    _check(text)


@settings(max_examples=200, deadline=None)
@given(token_text)
def test_equations_and_relations_raise_only_parse_error(text: str) -> None:
    for fn in (parse_equation, parse_relation):
        try:
            fn(text, NAMES)
        except ParseError:
            pass


@settings(max_examples=300, deadline=None)
@given(
    st.recursive(
        st.sampled_from(["x", "y", "m1", "2", "3", "0.5"]),
        lambda inner: st.one_of(
            st.tuples(inner, st.sampled_from(["+", "-", "*", "/"]), inner).map(
                lambda t: f"({t[0]} {t[1]} {t[2]})"
            ),
            inner.map(lambda s: f"sin({s})"),
            inner.map(lambda s: f"-{s}"),
        ),
        max_leaves=12,
    )
)
def test_well_formed_text_parses(text: str) -> None:
    try:
        parse_expression(text, NAMES)
    except ParseError as exc:
        assert "division by zero" in exc.message or "zero raised" in exc.message

"""The safe expression parser: good input against sympy-built references, every error with its column."""

from __future__ import annotations

import time

import pytest
import sympy as sp

from quizgen.errors import ParseError
from quizgen.symbolic.parse import (
    parse_equation,
    parse_expression,
    parse_relation,
    relation_holds,
    tokenize,
)

NAMES = ["m", "m1", "m2", "g", "l", "k", "x", "theta", "thetadot", "theta_0", "omega", "a", "e"]
m, m1, m2, g, l, k, x, theta, thetadot, theta_0, omega, a = sp.symbols(  # noqa: E741
    "m m1 m2 g l k x theta thetadot theta_0 omega a"
)


def P(text: str) -> sp.Expr:  # noqa: N802 - short helper
    return parse_expression(text, NAMES)


GOOD = [
    (
        "1/2*m*l^2*thetadot^2 - m*g*l*(1 - cos(theta))",
        sp.Rational(1, 2) * m * l**2 * thetadot**2 - m * g * l * (1 - sp.cos(theta)),
    ),
    ("(m1 - m2)*g/(m1 + m2)", (m1 - m2) * g / (m1 + m2)),
    ("2*m1*m2*g/(m1 + m2)", 2 * m1 * m2 * g / (m1 + m2)),
    ("2*pi*sqrt(m/k)", 2 * sp.pi * sp.sqrt(m / k)),
    ("x**2", x**2),
    ("x^2", x**2),
    ("-x^2", -(x**2)),
    ("2^-1", sp.Rational(1, 2)),
    ("2^3^2", sp.Integer(2**9)),  # right-associative
    ("-(-x)", x),
    ("+x", x),
    ("9.81", sp.Rational(981, 100)),
    ("1.5e-3*x", sp.Rational(3, 2000) * x),
    ("2E3", sp.Integer(2000)),
    (".5*m", m / 2),
    ("atan2(x, l)", sp.atan2(x, l)),
    ("ln(x) + log(m)", sp.log(x) + sp.log(m)),
    ("abs(x) + exp(-k*x)", sp.Abs(x) + sp.exp(-k * x)),
    ("sinh(x)*cosh(x)*tanh(x)", sp.sinh(x) * sp.cosh(x) * sp.tanh(x)),
    ("asin(x)+acos(x)+atan(x)+tan(x)", sp.asin(x) + sp.acos(x) + sp.atan(x) + sp.tan(x)),
    ("theta_0 * omega", theta_0 * omega),
    ("m1 − m2", m1 - m2),  # unicode minus
    ("m1 × m2 · g ÷ 2", m1 * m2 * g / 2),
    ("  x  \t+\n 1 ", x + 1),
    ("((((x))))", x),
]


@pytest.mark.parametrize(("text", "expected"), GOOD)
def test_good_expressions_match_references(text: str, expected: sp.Expr) -> None:
    got = P(text)
    assert sp.srepr(got) == sp.srepr(expected), (got, expected)


def test_declared_symbol_shadows_constant_e() -> None:
    assert P("e*x") == sp.Symbol("e") * x
    assert parse_expression("e", ["x"]) == sp.E
    assert parse_expression("pi", ["x"]) == sp.pi


def test_mapping_of_symbols_keeps_assumptions() -> None:
    mp = sp.Symbol("m", positive=True)
    got = parse_expression("sqrt(m^2)", {"m": mp})
    assert got == mp


def test_equation_and_relation() -> None:
    eq = parse_equation("a = (m1 - m2)*g/(m1 + m2)", NAMES)
    assert isinstance(eq, sp.Equality)
    assert eq.lhs == a and sp.simplify(eq.rhs - (m1 - m2) * g / (m1 + m2)) == 0
    assert parse_equation("1 = 1", NAMES) != sp.true  # unevaluated
    op, lhs, rhs = parse_relation("m1 >= m2 + 0.5", NAMES)
    assert op == ">=" and lhs == m1 and rhs == m2 + sp.Rational(1, 2)
    assert relation_holds("<", 1, 2) and not relation_holds(">", 1, 2)
    assert relation_holds("<=", 2, 2) and relation_holds(">=", 2, 2)


ERRORS = [
    ("2x", 2, "implicit multiplication"),
    ("m g", 3, "implicit multiplication"),
    ("(m)(g)", 4, "implicit multiplication"),
    ("2(x)", 2, "implicit multiplication"),
    ("x 2", 3, "implicit multiplication"),
    ("foo + 1", 1, "unknown name 'foo'"),
    ("x + foo", 5, "unknown name 'foo'"),
    ("bar(x)", 1, "unknown function 'bar'"),
    ("sin(1, 2)", 1, "takes 1 argument"),
    ("atan2(x)", 1, "takes 2 arguments"),
    ("sin x", 1, "needs parentheses"),
    ("x +", 4, "unexpected end"),
    ("", 1, "empty"),
    ("x + * 2", 5, "unexpected '*'"),
    ("(x", 3, "expected ')'"),
    ("x)", 2, "unbalanced"),
    ("x $ 2", 3, "unexpected character '$'"),
    ("x == 2", 3, "not allowed"),
    ("1..2", 3, "malformed number"),
    ("1e", 2, "malformed exponent"),
    ("1e400", 1, "decimal exponent"),
    ("9**9**9", 2, "exponent 387420489"),
    ("x^1001", 2, "exponent 1001"),
    ("2^1000*2^1000*2^1000*2^1000*2^1000", 21, "too large"),
    ("1/0", 2, "division by zero"),
    ("0^-1", 2, "zero raised"),
    ("x = 1", 3, "not allowed in an expression"),
    ("x < 1", 3, "not allowed in an expression"),
    ("_x", 1, "unexpected character '_'"),
    ("x²", 2, "unexpected character '²'"),
    ("٣", 1, "unexpected character"),  # a non-ASCII digit
]


@pytest.mark.parametrize(("text", "column", "fragment"), ERRORS)
def test_errors_carry_the_column(text: str, column: int, fragment: str) -> None:
    with pytest.raises(ParseError) as info:
        P(text)
    assert info.value.column == column, str(info.value)
    assert fragment in str(info.value)
    assert f"column {column}" in str(info.value)


def test_limits() -> None:
    with pytest.raises(ParseError, match="longer than"):
        P("x+" * 1001 + "x")
    with pytest.raises(ParseError, match="nested deeper"):
        P("(" * 61 + "x" + ")" * 61)
    with pytest.raises(ParseError, match="nested deeper"):
        P("-" * 100 + "x")
    with pytest.raises(ParseError, match="more than 50 tokens"):
        parse_expression("x+" * 30 + "x", NAMES, max_tokens=50)
    with pytest.raises(ParseError, match="digits"):
        P("1" * 301)
    assert P("(" * 20 + "x" + ")" * 20) == x
    with pytest.raises(ParseError, match="larger in magnitude than 10"):
        parse_expression("x^11", NAMES, max_exponent=10)


def test_huge_work_is_refused_instantly() -> None:
    start = time.perf_counter()
    for text in ["9**9**9", "10^300^300", "(10^300)^1000", "2^(2^(2^(2^(2^2))))", "1e300^1000"]:
        with pytest.raises(ParseError):
            P(text)
    assert time.perf_counter() - start < 10  # hang guard; speed lives in benchmarks/


def test_equation_errors() -> None:
    with pytest.raises(ParseError, match="needs '='") as info:
        parse_equation("a + 1", NAMES)
    assert info.value.column == 6
    with pytest.raises(ParseError, match="exactly one") as info:
        parse_equation("a = 1 = 2", NAMES)
    assert info.value.column == 7
    with pytest.raises(ParseError, match="expected '='"):
        parse_equation("a < 1", NAMES)
    with pytest.raises(ParseError, match="needs one of"):
        parse_relation("a", NAMES)
    with pytest.raises(ParseError, match="not '='"):
        parse_relation("a = 1", NAMES)
    with pytest.raises(ParseError, match="chained"):
        parse_relation("0 < a < 1", NAMES)


def test_symbol_table_validation() -> None:
    with pytest.raises(ParseError, match="reserved"):
        parse_expression("x", ["sin"])
    with pytest.raises(ParseError, match="invalid symbol"):
        parse_expression("x", ["x y"])
    with pytest.raises(ParseError, match="text"):
        parse_expression(123, NAMES)  # type: ignore[arg-type]


def test_tokenizer_columns() -> None:
    toks = tokenize("m1 ** 2")
    assert [(t.kind, t.text, t.column) for t in toks] == [
        ("name", "m1", 1),
        ("op", "^", 4),
        ("num", "2", 7),
        ("end", "", 8),
    ]


def test_parser_source_never_uses_eval() -> None:
    import ast
    import inspect

    import quizgen.symbolic.parse as mod

    tree = ast.parse(inspect.getsource(mod))
    used = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    used |= {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
    for banned in ("eval", "exec", "sympify", "parse_expr", "lambdify"):
        assert banned not in used, banned

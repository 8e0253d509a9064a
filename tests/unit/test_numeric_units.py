"""Significant figures, formatting, tolerances, units and dimension checks."""

from __future__ import annotations

import math

import pytest
import sympy as sp

from quizgen.errors import GenerationError, ParseError
from quizgen.symbolic import numeric as N
from quizgen.symbolic import units as U
from quizgen.symbolic.parse import parse_expression


@pytest.mark.parametrize(
    ("x", "n", "expected"),
    [(9.8066, 3, 9.81), (0.0012345, 2, 0.0012), (123456, 2, 120000), (-2.555, 2, -2.6),
     (0.0, 3, 0.0), (1.0, 1, 1.0)],
)  # fmt: skip
def test_round_sig(x: float, n: int, expected: float) -> None:
    assert N.round_sig(x, n) == pytest.approx(expected, rel=1e-12)


def test_round_sig_edge_cases() -> None:
    assert math.isinf(N.round_sig(math.inf, 3))
    with pytest.raises(ValueError):
        N.round_sig(1.0, 0)


@pytest.mark.parametrize(
    ("x", "sig", "text"),
    [
        (9.81, 3, "9.81"),
        (9.80665, 3, "9.81"),
        (2e-3, 2, "2.0 × 10⁻³"),
        (0.05, 3, "5.00 × 10⁻²") if N.SCI_LOW > 0.05 else (0.05, 3, "0.0500"),
        (0.25, 2, "0.25"),
        (123456, 3, "1.23 × 10⁵"),
        (99999.9, 3, "1.00 × 10⁵"),
        (1234.5, 3, "1230"),
        (12.0, 3, "12.0"),
        (-0.0001234, 3, "−1.23 × 10⁻⁴"),  # a real minus sign (U+2212)
        (0.0, 3, "0.00"),
        (6.02e23, 3, "6.02 × 10²³"),
    ],
)
def test_format_number(x: float, sig: int, text: str) -> None:
    assert N.format_number(x, sig) == text


def test_format_quantity_and_latex() -> None:
    assert N.format_quantity(9.81, "m/s^2") == "9.81 m/s²"
    assert N.format_quantity(2.0e-3, "kg", 2) == "2.0 × 10⁻³ kg"
    assert N.format_quantity(3, "N m") == "3.00 N·m"
    assert N.format_quantity(3, "N*m") == "3.00 N·m"
    assert N.format_quantity(3, "kg*m^2/s") == "3.00 kg·m²/s"
    assert N.format_quantity(30, "deg", 2) == "30°"
    assert N.format_quantity(1.5, "") == "1.50"
    assert N.format_quantity(4.0, "s^-1") == "4.00 s⁻¹"
    assert N.latex_number(2e-3, 2) == "2.0 \\times 10^{-3}"
    assert N.latex_quantity(9.81, "m/s^2") == "9.81\\,\\mathrm{m/s^{2}}"
    assert N.latex_quantity(3, "N m") == "3.00\\,\\mathrm{N\\,m}"
    assert N.latex_quantity(30, "deg", 2) == "30^{\\circ}"
    with pytest.raises(ValueError):
        N.format_number(math.nan)


def test_tolerances_and_gaps() -> None:
    assert N.tolerance_interval(10.0, None, 0.01) == pytest.approx((9.9, 10.1))
    assert N.tolerance_interval(10.0, 0.5, 0.01) == pytest.approx((9.5, 10.5))
    assert N.tolerance_interval(-10.0, 0.0, 0.1) == pytest.approx((-11.0, -9.0))
    assert N.relative_gap(1.0, 1.02) == pytest.approx(0.02 / 1.02)
    assert N.relative_gap(0.0, 0.0) == 0.0
    assert N.relative_gap(1.0, math.nan) == math.inf
    assert N.distinct_at_precision([1.231, 1.239, 2.0], 3)
    assert not N.distinct_at_precision([1.2341, 1.2344], 3)
    assert N.min_pairwise_gap([1.0, 2.0, 1.1]) == pytest.approx(0.1 / 1.1)


def test_interval_agrees_with_numeric_answer() -> None:
    from quizgen.domain import NumericAnswer

    ans = NumericAnswer(value=7.5, tolerance_rel=0.02, tolerance_abs=0.1)
    lo, hi = N.tolerance_interval(7.5, 0.1, 0.02)
    assert ans.accepts(lo) and ans.accepts(hi)
    assert not ans.accepts(lo - 1e-6) and not ans.accepts(hi + 1e-6)


# -- units ------------------------------------------------------------------------------------


def test_parse_unit_and_dimensionality() -> None:
    assert U.dimensionality("N") == "[length]·[mass]·[time]^-2"
    assert U.dimensionality("m/s²") == U.dimensionality("m/s^2") == "[length]·[time]^-2"
    assert U.dimensionality("") == "dimensionless"
    assert U.dimensionality("rad") == "dimensionless"
    assert U.same_dimension("J", "N m")
    assert U.same_dimension("N/m", "kg/s^2")
    assert not U.same_dimension("N", "J")


@pytest.mark.parametrize(
    "bad", ["__import__('os')", "kg; rm", "m/s^999", "blorb", "m" * 65, "kg[0]", "m\\s", "1/0"]
)
def test_parse_unit_rejects_garbage(bad: str) -> None:
    with pytest.raises(ParseError):
        U.parse_unit(bad)


def test_convert() -> None:
    assert U.convert(1, "km", "m") == pytest.approx(1000)
    assert U.convert(250, "g", "kg") == pytest.approx(0.25)
    assert U.convert(180, "deg", "rad") == pytest.approx(math.pi)
    assert U.convert(1, "N m", "J") == pytest.approx(1)
    with pytest.raises(GenerationError, match="cannot convert"):
        U.convert(1, "kg", "m")


SYM_UNITS = {"m1": "kg", "m2": "kg", "g": "m/s^2", "m": "kg", "k": "N/m", "l": "m",
             "theta": "rad", "x": "m", "v": "m/s", "t": "s"}  # fmt: skip


def _p(text: str) -> sp.Expr:
    return parse_expression(text, list(SYM_UNITS))


@pytest.mark.parametrize(
    ("text", "unit"),
    [
        ("(m1 - m2)*g/(m1 + m2)", "m/s^2"),
        ("2*m1*m2*g/(m1 + m2)", "N"),
        ("2*pi*sqrt(m/k)", "s"),
        ("1/2*k*x^2", "J"),
        ("m*g*l*(1 - cos(theta))", "J"),
        ("sqrt(g/l)", "rad/s"),
        ("x*exp(-k*t^2/m)", "m"),
        ("atan2(x, l)", "rad"),
        ("abs(v)*t", "m"),
    ],
)
def test_check_dimension_accepts(text: str, unit: str) -> None:
    U.check_dimension(_p(text), SYM_UNITS, unit, context="test")


@pytest.mark.parametrize(
    ("text", "unit", "fragment"),
    [
        ("m1*g", "m/s^2", "has dimensions [length]·[mass]·[time]^-2"),
        ("m1 + g", "m/s^2", "cannot add"),
        ("sin(x)", "", "needs a dimensionless argument"),
        ("exp(m)", "", "needs a dimensionless argument"),
        ("g^m", "", "exponent m must be dimensionless"),
        ("2*pi*sqrt(k/m)", "s", "declared unit 's'"),
        ("atan2(x, t)", "", "atan2"),
        ("q*x", "m", "no declared unit"),
    ],
)
def test_check_dimension_rejects(text: str, unit: str, fragment: str) -> None:
    expr = parse_expression(text, [*SYM_UNITS, "q"])
    with pytest.raises(GenerationError) as info:
        U.check_dimension(expr, SYM_UNITS, unit, context="answer a")
    assert fragment in str(info.value)
    assert str(info.value).startswith("answer a:")


def test_equation_dimensions() -> None:
    U.check_equation_dimensions(_p("1/2*k*x^2"), _p("1/2*m*v^2"), SYM_UNITS, context="eq")
    with pytest.raises(GenerationError, match="left side"):
        U.check_equation_dimensions(_p("k*x"), _p("m*v^2"), SYM_UNITS, context="eq")


def test_unit_parser_is_eval_free() -> None:
    """pint's unit parser must not reach Python's eval (it did before pint 0.10)."""
    import builtins

    real_eval = builtins.eval
    calls: list[str] = []

    def spy(*args: object, **kwargs: object) -> object:
        calls.append(str(args[0])[:40])
        return real_eval(*args, **kwargs)  # type: ignore[call-overload]

    U.parse_unit.cache_clear()
    builtins.eval = spy
    try:
        U.parse_unit("kg*m^2/s^3")
        U.parse_unit("N m / (kg s)")
    finally:
        builtins.eval = real_eval
    assert calls == []


# -- LaTeX helpers for worked solutions ---------------------------------------------------------


def test_readable_form_and_substitution_template() -> None:
    from quizgen.symbolic.latex import placeholder, readable_form, substitution_template

    g, h, l, m1, v1, M = sp.symbols("g h l m1 v1 M", positive=True)  # noqa: E741, N806
    assert sp.latex(readable_form(sp.sqrt(2) * sp.sqrt(g) * sp.sqrt(h))) == "\\sqrt{2 g h}"
    assert sp.latex(readable_form(-m1 * v1 / (m1 - M))) == "\\frac{m_{1} v_{1}}{M - m_{1}}"
    assert sp.latex(readable_form(2 * sp.pi * sp.sqrt(l) / sp.sqrt(g))) == (
        "2 \\pi \\sqrt{\\frac{l}{g}}"
    )
    # placeholders sort like the names they stand for, and never end in a LaTeX modifier
    names = ["M", "a", "m1", "m2", "theta", "v1"]
    marks = [placeholder(i) for i in range(len(names))]
    assert marks == sorted(marks) and all(p.endswith("X") for p in marks)
    text, ph = substitution_template(m1 * v1 / (M - m1), ["M", "m1", "v1"])
    filled = text
    for name, value in {"M": "10", "m1": "2", "v1": "3"}.items():
        filled = filled.replace(ph[name], value)
    assert filled == "\\frac{2 \\cdot 3}{10 - 2}"

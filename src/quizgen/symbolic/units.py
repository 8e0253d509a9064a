"""Units (pint, one module-level registry) and dimensional analysis of sympy expressions.

Unit text is checked against a small alphabet before pint sees it (pint's own parser is
eval-free since 0.10, but there is no reason to hand it arbitrary text). Dimensions of an
expression are computed by walking the sympy tree with exact rational exponents, so a wrong
model (``a = m1*g`` declared in m/s²) is refused when the generator is loaded, with a message
naming the offending sub-expression; functions (sin, exp, log, …) need dimensionless
arguments and exponents must be dimensionless numbers.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from fractions import Fraction
from functools import lru_cache
from typing import Any

import pint
import sympy

from quizgen.errors import GenerationError, ParseError

UREG: Any = pint.UnitRegistry()
UREG.formatter.default_format = "~"

MAX_UNIT_LENGTH = 64
_UNIT_TEXT_RE = re.compile(r"[A-Za-z0-9 /*^.()²³·µΩ°-]*\Z")
_EXP_RE = re.compile(r"\d{3,}")

Dims = dict[str, Fraction]


def _normalise(text: str) -> str:
    t = text.strip()
    t = t.replace("²", "^2").replace("³", "^3").replace("·", "*").replace("µ", "u")
    t = t.replace("Ω", "ohm").replace("°", "deg")
    return t


@lru_cache(maxsize=512)
def parse_unit(text: str) -> pint.Unit:
    """A pint unit from validated text (``m/s^2``, ``N m``, ``kg*m^2``, ``1/s``, ``deg``, ``""``)."""
    if not isinstance(text, str):
        raise ParseError("unit must be text")
    if len(text) > MAX_UNIT_LENGTH:
        raise ParseError(f"unit longer than {MAX_UNIT_LENGTH} characters")
    if not _UNIT_TEXT_RE.match(text):
        bad = next(ch for ch in text if not _UNIT_TEXT_RE.match(ch))
        raise ParseError(f"unit {text!r} contains {bad!r}, which is not allowed in a unit")
    t = _normalise(text)
    if _EXP_RE.search(t):
        raise ParseError(f"unit {text!r} has a number with too many digits")
    if not t:
        dimensionless: pint.Unit = UREG.dimensionless
        return dimensionless
    try:
        unit: pint.Unit = UREG.parse_units(t)
    except Exception as exc:  # pint raises several unrelated types
        raise ParseError(f"unknown unit {text!r}: {exc}") from None
    return unit


def unit_dims(text: str) -> Dims:
    """Base dimensions of a unit, e.g. ``N`` → {[mass]: 1, [length]: 1, [time]: -2}."""
    unit = parse_unit(text)
    dims: Mapping[Any, Any] = unit.dimensionality
    return {str(k): Fraction(float(v)).limit_denominator(1000) for k, v in dims.items()}


def format_dims(dims: Mapping[str, Fraction]) -> str:
    """Readable dimensions: ``[length]·[time]^-2``; ``dimensionless`` when empty."""
    parts = []
    for k in sorted(dims):
        v = dims[k]
        if v == 0:
            continue
        parts.append(k if v == 1 else f"{k}^{v}")
    return "·".join(parts) or "dimensionless"


def dimensionality(unit_text: str) -> str:
    """The dimensions of ``unit_text`` as text (``[length]·[time]^-2``)."""
    return format_dims(unit_dims(unit_text))


def same_dimension(a: str, b: str) -> bool:
    return _clean(unit_dims(a)) == _clean(unit_dims(b))


def convert(value: float, from_unit: str, to_unit: str) -> float:
    """``value`` in ``from_unit`` expressed in ``to_unit`` (GenerationError if incompatible)."""
    return float(value) * conversion_factor(from_unit, to_unit)


@lru_cache(maxsize=512)
def conversion_factor(from_unit: str, to_unit: str) -> float:
    """Multiplicative factor from one unit to another (offset units such as °C are refused)."""
    src, dst = parse_unit(from_unit), parse_unit(to_unit)
    try:
        q = UREG.Quantity(1.0, src).to(dst)
    except pint.DimensionalityError:
        raise GenerationError(
            f"cannot convert {from_unit!r} ({dimensionality(from_unit)}) to "
            f"{to_unit!r} ({dimensionality(to_unit)})"
        ) from None
    except pint.errors.OffsetUnitCalculusError:
        raise GenerationError(f"offset units are not supported: {from_unit!r}") from None
    return float(q.magnitude)


# -- dimensional analysis of sympy expressions --------------------------------------------


def _clean(d: Mapping[str, Fraction]) -> Dims:
    return {k: v for k, v in d.items() if v != 0}


def _mul(a: Mapping[str, Fraction], b: Mapping[str, Fraction], k: Fraction = Fraction(1)) -> Dims:
    out = dict(a)
    for name, v in b.items():
        out[name] = out.get(name, Fraction(0)) + k * v
    return _clean(out)


class _DimensionMismatch(Exception):
    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message


def _short(expr: sympy.Basic) -> str:
    text = str(sympy.sstr(expr))
    return text if len(text) <= 60 else text[:57] + "..."


def expr_dims(expr: sympy.Basic, symbol_dims: Mapping[str, Dims]) -> Dims:
    """Dimensions of ``expr`` given each free symbol's dimensions (raises on inconsistency)."""
    if isinstance(expr, sympy.Symbol):
        if expr.name not in symbol_dims:
            raise _DimensionMismatch(f"symbol {expr.name!r} has no declared unit")
        return _clean(symbol_dims[expr.name])
    if isinstance(expr, sympy.Number) or getattr(expr, "is_number", False):
        return {}  # any constant (2, π, e, I, √3, sin 1) is dimensionless
    if isinstance(expr, sympy.Add):
        dims = [expr_dims(a, symbol_dims) for a in expr.args]
        first = dims[0]
        for arg, d in zip(expr.args[1:], dims[1:], strict=True):
            if d != first:
                raise _DimensionMismatch(
                    f"cannot add {_short(expr.args[0])} ({format_dims(first)}) "
                    f"and {_short(arg)} ({format_dims(d)})"
                )
        return first
    if isinstance(expr, sympy.Mul):
        out: Dims = {}
        for a in expr.args:
            out = _mul(out, expr_dims(a, symbol_dims))
        return out
    if isinstance(expr, sympy.Pow):
        base, exponent = expr.args
        exp_dims = expr_dims(exponent, symbol_dims)
        if exp_dims:
            raise _DimensionMismatch(
                f"exponent {_short(exponent)} must be dimensionless, has {format_dims(exp_dims)}"
            )
        base_dims = expr_dims(base, symbol_dims)
        if not base_dims:
            return {}
        if not isinstance(exponent, sympy.Rational):
            raise _DimensionMismatch(
                f"{_short(base)} ({format_dims(base_dims)}) is raised to a non-numeric power"
            )
        k = Fraction(int(exponent.p), int(exponent.q))
        return _mul({}, base_dims, k)
    if isinstance(expr, sympy.Abs):
        return expr_dims(expr.args[0], symbol_dims)
    if isinstance(expr, sympy.atan2):
        a, b = (expr_dims(x, symbol_dims) for x in expr.args)
        if a != b:
            raise _DimensionMismatch(f"atan2 arguments differ in dimension in {_short(expr)}")
        return {}
    if isinstance(expr, sympy.Function):
        for a in expr.args:
            d = expr_dims(a, symbol_dims)
            if d:
                raise _DimensionMismatch(
                    f"{type(expr).__name__}() needs a dimensionless argument; "
                    f"{_short(a)} has {format_dims(d)}"
                )
        return {}
    if isinstance(expr, sympy.NumberSymbol):
        return {}
    raise _DimensionMismatch(f"cannot analyse the dimensions of {_short(expr)}")


def symbol_dimensions(symbol_units: Mapping[str, str]) -> dict[str, Dims]:
    return {name: unit_dims(unit) for name, unit in symbol_units.items()}


def check_dimension(
    expr: sympy.Basic,
    symbol_units: Mapping[str, str],
    expected_unit: str,
    *,
    context: str,
) -> None:
    """Raise GenerationError unless ``expr`` has the dimensions of ``expected_unit``."""
    try:
        dims = expr_dims(expr, symbol_dimensions(symbol_units))
    except _DimensionMismatch as exc:
        raise GenerationError(f"{context}: {exc.message}") from None
    except ParseError as exc:
        raise GenerationError(f"{context}: {exc.message}") from None
    expected = _clean(unit_dims(expected_unit))
    if dims != expected:
        raise GenerationError(
            f"{context}: {_short(expr)} has dimensions {format_dims(dims)} but the declared unit "
            f"{expected_unit or 'dimensionless'!r} has {format_dims(expected)}"
        )


def check_equation_dimensions(
    lhs: sympy.Basic, rhs: sympy.Basic, symbol_units: Mapping[str, str], *, context: str
) -> None:
    """Both sides of an equation must carry the same dimensions."""
    dims = symbol_dimensions(symbol_units)
    try:
        left = expr_dims(lhs, dims)
        right = expr_dims(rhs, dims)
    except _DimensionMismatch as exc:
        raise GenerationError(f"{context}: {exc.message}") from None
    if left != right:
        raise GenerationError(
            f"{context}: the left side has dimensions {format_dims(left)} but the right side "
            f"has {format_dims(right)}"
        )

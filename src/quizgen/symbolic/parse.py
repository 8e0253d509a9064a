"""Safe expression parser: text → sympy objects, by a whitelist grammar.

Text from YAML generators and users is never handed to ``eval``, ``sympify``, ``parse_expr``
or ``lambdify``. A hand-written tokenizer and a precedence-climbing parser build sympy
objects directly, so only numbers, *declared* symbols, ``+ - * / ^ **``, unary signs,
parentheses and a fixed set of functions and constants can appear.

Grammar (``^`` and ``**`` are the same operator and associate to the right)::

    relation := expr (('<' | '>' | '<=' | '>=') expr)?
    equation := expr '=' expr
    expr     := term (('+' | '-') term)*
    term     := unary (('*' | '/') unary)*
    unary    := ('-' | '+') unary | power
    power    := atom (('^' | '**') unary)?
    atom     := NUMBER | NAME | FUNC '(' expr (',' expr)* ')' | '(' expr ')'

``-x^2`` is ``-(x^2)``; ``2^-1`` is ``1/2``. Implicit multiplication (``2x``, ``m g``,
``(a)(b)``) is refused with a clear message. Decimal literals become exact rationals
(``9.81`` → 981/100) so that solving and simplification stay exact.

Limits (all give :class:`~quizgen.errors.ParseError` with a 1-based column): text length,
token count, nesting depth, digits per literal, the magnitude of any numeric exponent, and
the size of exact numeric intermediate results (so ``9**9**9`` is refused instantly).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import sympy

from quizgen.errors import ParseError

MAX_LENGTH = 2000
MAX_DEPTH = 60
MAX_EXPONENT = 1000
MAX_TOKENS = 1000
MAX_LITERAL_DIGITS = 300
MAX_RESULT_BITS = 4000  # exact numbers beyond ~1200 decimal digits are refused
MAX_NAME_LENGTH = 64

NAME_RE = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")

_FUNCTIONS: dict[str, tuple[Callable[..., Any], int]] = {
    "sin": (sympy.sin, 1),
    "cos": (sympy.cos, 1),
    "tan": (sympy.tan, 1),
    "asin": (sympy.asin, 1),
    "acos": (sympy.acos, 1),
    "atan": (sympy.atan, 1),
    "atan2": (sympy.atan2, 2),
    "sinh": (sympy.sinh, 1),
    "cosh": (sympy.cosh, 1),
    "tanh": (sympy.tanh, 1),
    "exp": (sympy.exp, 1),
    "log": (sympy.log, 1),
    "ln": (sympy.log, 1),
    "sqrt": (sympy.sqrt, 1),
    "abs": (sympy.Abs, 1),
}
FUNCTION_NAMES = frozenset(_FUNCTIONS)
_CONSTANTS: dict[str, sympy.Expr] = {"pi": sympy.pi, "e": sympy.E}
CONSTANT_NAMES = frozenset(_CONSTANTS)

# unicode operators people paste from documents
_ALIASES = {"−": "-", "×": "*", "·": "*", "⋅": "*", "÷": "/"}
_SINGLE = set("+-*/^(),=<>")


@dataclass(frozen=True)
class Token:
    kind: str  # "num", "name", "op", "end"
    text: str
    column: int  # 1-based


def _err(message: str, column: int) -> ParseError:
    where = f" (column {column})" if column else ""
    return ParseError(message + where, column=column)


def tokenize(text: str, *, max_tokens: int = MAX_TOKENS) -> list[Token]:
    """Split ``text`` into tokens; anything outside the grammar's alphabet is an error."""
    tokens: list[Token] = []
    i, n = 0, len(text)
    while i < n:
        ch = _ALIASES.get(text[i], text[i])
        col = i + 1
        if ch in " \t\r\n":
            i += 1
            continue
        if len(tokens) >= max_tokens:
            raise _err(f"expression has more than {max_tokens} tokens", col)
        if ch.isascii() and (ch.isdigit() or (ch == "." and i + 1 < n and text[i + 1].isdigit())):
            j = i
            while j < n and text[j].isascii() and text[j].isdigit():
                j += 1
            if j < n and text[j] == ".":
                j += 1
                while j < n and text[j].isascii() and text[j].isdigit():
                    j += 1
            if j < n and text[j] in "eE":
                k = j + 1
                if k < n and text[k] in "+-":
                    k += 1
                if k < n and text[k].isascii() and text[k].isdigit():
                    while k < n and text[k].isascii() and text[k].isdigit():
                        k += 1
                    j = k
                else:
                    raise _err("malformed exponent in number", j + 1)
            if j < n and text[j] == ".":
                raise _err("malformed number (second decimal point)", j + 1)
            tokens.append(Token("num", text[i:j], col))
            i = j
            continue
        if ch.isascii() and ch.isalpha():
            j = i
            while j < n and text[j].isascii() and (text[j].isalnum() or text[j] == "_"):
                j += 1
            name = text[i:j]
            if len(name) > MAX_NAME_LENGTH:
                raise _err(f"name longer than {MAX_NAME_LENGTH} characters", col)
            tokens.append(Token("name", name, col))
            i = j
            continue
        two = text[i : i + 2]
        if two in ("**", "<=", ">=", "==", "!="):
            if two in ("==", "!="):
                raise _err(f"operator {two!r} is not allowed; use '=' for an equation", col)
            tokens.append(Token("op", "^" if two == "**" else two, col))
            i += 2
            continue
        if ch in _SINGLE:
            tokens.append(Token("op", ch, col))
            i += 1
            continue
        raise _err(f"unexpected character {text[i]!r}", col)
    tokens.append(Token("end", "", n + 1))
    return tokens


def _symbol_table(
    symbols: Iterable[str] | Mapping[str, sympy.Symbol],
) -> dict[str, sympy.Symbol]:
    if isinstance(symbols, Mapping):
        table = dict(symbols)
    else:
        table = {name: sympy.Symbol(name) for name in symbols}
    for name in table:
        if not isinstance(name, str) or not NAME_RE.match(name) or len(name) > MAX_NAME_LENGTH:
            raise ParseError(f"invalid symbol name {name!r}")
        if name in FUNCTION_NAMES:
            raise ParseError(f"symbol name {name!r} is reserved for a function")
    return table


class _Parser:
    def __init__(
        self,
        tokens: list[Token],
        table: Mapping[str, sympy.Symbol],
        *,
        max_depth: int,
        max_exponent: int,
    ) -> None:
        self.tokens = tokens
        self.pos = 0
        self.table = table
        self.max_depth = max_depth
        self.max_exponent = max_exponent
        self.depth = 0

    # -- helpers ----------------------------------------------------------------------------
    @property
    def tok(self) -> Token:
        return self.tokens[self.pos]

    def advance(self) -> Token:
        t = self.tokens[self.pos]
        self.pos += 1
        return t

    def at_op(self, *ops: str) -> bool:
        return self.tok.kind == "op" and self.tok.text in ops

    def expect(self, op: str) -> Token:
        if not self.at_op(op):
            raise _err(f"expected {op!r} but found {self._describe(self.tok)}", self.tok.column)
        return self.advance()

    @staticmethod
    def _describe(t: Token) -> str:
        return "end of expression" if t.kind == "end" else repr(t.text)

    def enter(self, column: int) -> None:
        self.depth += 1
        if self.depth > self.max_depth:
            raise _err(f"expression nested deeper than {self.max_depth} levels", column)

    def leave(self) -> None:
        self.depth -= 1

    def check_size(self, value: sympy.Expr, column: int) -> sympy.Expr:
        """Refuse exact numbers whose numerator or denominator is absurdly large."""
        if isinstance(value, sympy.Rational):
            if max(abs(int(value.p)).bit_length(), int(value.q).bit_length()) > MAX_RESULT_BITS:
                raise _err("numeric value too large", column)
        elif isinstance(value, sympy.Float) and not value.is_finite:
            raise _err("numeric value overflows", column)
        return value

    # -- grammar ----------------------------------------------------------------------------
    def expr(self) -> sympy.Expr:
        col = self.tok.column
        self.enter(col)
        terms = [self.term()]
        while self.at_op("+", "-"):
            op = self.advance()
            rhs = self.term()
            terms.append(rhs if op.text == "+" else sympy.Mul(sympy.S.NegativeOne, rhs))
        self.leave()
        return self.check_size(sympy.Add(*terms), col)

    def term(self) -> sympy.Expr:
        col = self.tok.column
        result = self.unary()
        while True:
            if self.at_op("*", "/"):
                op = self.advance()
                rhs = self.unary()
                if op.text == "/":
                    if rhs == 0:
                        raise _err("division by zero", op.column)
                    rhs = sympy.Pow(rhs, sympy.S.NegativeOne)
                result = self.check_size(sympy.Mul(result, rhs), op.column)
                continue
            if self.tok.kind in ("num", "name") or self.at_op("("):
                raise _err(
                    f"implicit multiplication is not allowed: write '*' before "
                    f"{self._describe(self.tok)}",
                    self.tok.column,
                )
            break
        return self.check_size(result, col)

    def unary(self) -> sympy.Expr:
        if self.at_op("-", "+"):
            op = self.advance()
            self.enter(op.column)
            operand = self.unary()
            self.leave()
            if op.text == "-":
                return sympy.Mul(sympy.S.NegativeOne, operand)
            return operand
        return self.power()

    def power(self) -> sympy.Expr:
        base = self.atom()
        if self.at_op("^"):
            op = self.advance()
            self.enter(op.column)
            exponent = self.unary()
            self.leave()
            return self.make_power(base, exponent, op.column)
        return base

    def make_power(self, base: sympy.Expr, exponent: sympy.Expr, column: int) -> sympy.Expr:
        if isinstance(exponent, sympy.Number):
            if not exponent.is_finite or abs(exponent) > self.max_exponent:
                raise _err(
                    f"exponent {exponent} is larger in magnitude than {self.max_exponent}", column
                )
            if base == 0 and exponent.is_negative:
                raise _err("zero raised to a negative power", column)
            if isinstance(base, sympy.Rational) and isinstance(exponent, sympy.Rational):
                bits = max(abs(int(base.p)).bit_length(), int(base.q).bit_length())
                if bits * abs(float(exponent)) > MAX_RESULT_BITS:
                    raise _err("numeric value too large", column)
        return self.check_size(sympy.Pow(base, exponent), column)

    def atom(self) -> sympy.Expr:
        t = self.tok
        if t.kind == "num":
            self.advance()
            return self.number(t)
        if t.kind == "name":
            self.advance()
            if t.text in _FUNCTIONS:
                return self.call(t)
            if t.text in self.table:
                symbol: sympy.Expr = self.table[t.text]
                return symbol
            if t.text in _CONSTANTS:
                return _CONSTANTS[t.text]
            if self.at_op("("):
                raise _err(f"unknown function {t.text!r}", t.column)
            raise _err(f"unknown name {t.text!r}", t.column)
        if self.at_op("("):
            self.advance()
            inner = self.expr()
            self.expect(")")
            return inner
        if t.kind == "end":
            raise _err("unexpected end of expression", t.column)
        raise _err(f"unexpected {t.text!r}", t.column)

    def number(self, t: Token) -> sympy.Expr:
        text = t.text
        mantissa, _, exp_text = text.lower().partition("e")
        digits = mantissa.replace(".", "").lstrip("0")
        if len(digits) > MAX_LITERAL_DIGITS:
            raise _err(f"number has more than {MAX_LITERAL_DIGITS} digits", t.column)
        exp10 = int(exp_text) if exp_text else 0
        if abs(exp10) > MAX_LITERAL_DIGITS:
            raise _err(f"decimal exponent larger than {MAX_LITERAL_DIGITS}", t.column)
        whole, _, frac = mantissa.partition(".")
        numerator = int((whole + frac) or "0")
        exp10 -= len(frac)
        if exp10 >= 0:
            return sympy.Integer(numerator * 10**exp10)
        return sympy.Rational(numerator, 10**-exp10)

    def call(self, name_tok: Token) -> sympy.Expr:
        fn, arity = _FUNCTIONS[name_tok.text]
        if not self.at_op("("):
            raise _err(f"function {name_tok.text!r} needs parentheses", name_tok.column)
        self.advance()
        self.enter(name_tok.column)
        args = [self.expr()]
        while self.at_op(","):
            self.advance()
            args.append(self.expr())
        self.expect(")")
        self.leave()
        if len(args) != arity:
            raise _err(
                f"{name_tok.text}() takes {arity} argument{'s' if arity > 1 else ''}, "
                f"got {len(args)}",
                name_tok.column,
            )
        try:
            result: sympy.Expr = fn(*args)
        except (ValueError, TypeError, ZeroDivisionError, ArithmeticError) as exc:
            raise _err(f"cannot apply {name_tok.text}(): {exc}", name_tok.column) from None
        return result

    def finish(self) -> None:
        t = self.tok
        if t.kind != "end":
            if t.kind in ("num", "name") or (t.kind == "op" and t.text == "("):
                raise _err(
                    f"implicit multiplication is not allowed: write '*' before {t.text!r}",
                    t.column,
                )
            if t.text == ")":
                raise _err("unbalanced ')'", t.column)
            raise _err(f"unexpected {t.text!r}", t.column)


def _prepare(
    text: str,
    symbols: Iterable[str] | Mapping[str, sympy.Symbol],
    max_length: int,
    max_depth: int,
    max_exponent: int,
    max_tokens: int,
) -> _Parser:
    if not isinstance(text, str):
        raise ParseError("expression must be text")
    if len(text) > max_length:
        raise _err(f"expression longer than {max_length} characters", max_length + 1)
    if not text.strip():
        raise _err("empty expression", 1)
    tokens = tokenize(text, max_tokens=max_tokens)
    return _Parser(tokens, _symbol_table(symbols), max_depth=max_depth, max_exponent=max_exponent)


def _guard(run: Callable[[], Any]) -> Any:
    try:
        return run()
    except ParseError:
        raise
    except RecursionError:
        raise ParseError("expression nested too deeply") from None
    except Exception as exc:  # sympy may raise anything while simplifying a node
        raise ParseError(f"cannot build expression: {type(exc).__name__}") from None


def parse_expression(
    text: str,
    symbols: Iterable[str] | Mapping[str, sympy.Symbol],
    *,
    max_length: int = MAX_LENGTH,
    max_depth: int = MAX_DEPTH,
    max_exponent: int = MAX_EXPONENT,
    max_tokens: int = MAX_TOKENS,
) -> sympy.Expr:
    """Parse one expression in the declared ``symbols`` (names, or names → sympy symbols)."""
    p = _prepare(text, symbols, max_length, max_depth, max_exponent, max_tokens)

    def run() -> sympy.Expr:
        if p.at_op("=", "<", ">", "<=", ">="):
            raise _err(f"unexpected {p.tok.text!r}", p.tok.column)
        e = p.expr()
        if p.at_op("=", "<", ">", "<=", ">="):
            raise _err(f"{p.tok.text!r} is not allowed in an expression", p.tok.column)
        p.finish()
        return e

    result: sympy.Expr = _guard(run)
    return result


def parse_equation(
    text: str,
    symbols: Iterable[str] | Mapping[str, sympy.Symbol],
    *,
    max_length: int = MAX_LENGTH,
    max_depth: int = MAX_DEPTH,
    max_exponent: int = MAX_EXPONENT,
    max_tokens: int = MAX_TOKENS,
) -> sympy.Eq:
    """Parse ``lhs = rhs`` into an unevaluated ``sympy.Eq``."""
    p = _prepare(text, symbols, max_length, max_depth, max_exponent, max_tokens)

    def run() -> sympy.Eq:
        lhs = p.expr()
        if not p.at_op("="):
            if p.tok.kind == "end":
                raise _err("an equation needs '='", p.tok.column)
            if p.at_op("<", ">", "<=", ">="):
                raise _err(f"expected '=' but found {p.tok.text!r}", p.tok.column)
            p.finish()
        p.advance()
        rhs = p.expr()
        if p.at_op("="):
            raise _err("an equation has exactly one '='", p.tok.column)
        p.finish()
        return sympy.Eq(lhs, rhs, evaluate=False)

    result: sympy.Eq = _guard(run)
    return result


_RELATIONS: dict[str, type[sympy.core.relational.Relational]] = {
    "<": sympy.StrictLessThan,
    ">": sympy.StrictGreaterThan,
    "<=": sympy.LessThan,
    ">=": sympy.GreaterThan,
}


def parse_relation(
    text: str,
    symbols: Iterable[str] | Mapping[str, sympy.Symbol],
    *,
    max_length: int = MAX_LENGTH,
    max_depth: int = MAX_DEPTH,
    max_exponent: int = MAX_EXPONENT,
    max_tokens: int = MAX_TOKENS,
) -> tuple[str, sympy.Expr, sympy.Expr]:
    """Parse ``lhs OP rhs`` with OP in ``< > <= >=``; returns ``(op, lhs, rhs)``.

    A tuple rather than a sympy relational, because sympy evaluates ``2 > 1`` to ``True``.
    """
    p = _prepare(text, symbols, max_length, max_depth, max_exponent, max_tokens)

    def run() -> tuple[str, sympy.Expr, sympy.Expr]:
        lhs = p.expr()
        if not p.at_op(*_RELATIONS):
            if p.tok.kind == "end":
                raise _err("a constraint needs one of < > <= >=", p.tok.column)
            if p.at_op("="):
                raise _err("a constraint uses < > <= >=, not '='", p.tok.column)
            p.finish()
        op = p.advance().text
        rhs = p.expr()
        if p.at_op(*_RELATIONS, "="):
            raise _err("chained comparisons are not allowed", p.tok.column)
        p.finish()
        return op, lhs, rhs

    result: tuple[str, sympy.Expr, sympy.Expr] = _guard(run)
    return result


def relation_holds(op: str, lhs: float, rhs: float) -> bool:
    """Evaluate a parsed relation's operator on numbers."""
    if op == "<":
        return lhs < rhs
    if op == ">":
        return lhs > rhs
    if op == "<=":
        return lhs <= rhs
    if op == ">=":
        return lhs >= rhs
    raise ValueError(op)

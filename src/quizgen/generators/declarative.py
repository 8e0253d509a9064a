"""Declarative generators: a question family written as YAML, with no Python.

A file declares parameters, a physical **model** (variables with units and equations, parsed
by :mod:`quizgen.symbolic.parse`), which variables are ``given`` and which one is the
``unknown``, the answer's unit and precision, sandboxed jinja2 templates for the stem and
worked solution, and distractor rules named after the misconception catalogue::

    schema: quizgen-generator/1
    id: atwood.heavier-mass
    model: atwood                 # a shipped model (yaml/models/atwood.yaml) or inline
    given: [a, m2, g]
    unknown: m1                   # "solve for any unknown" of the model
    answer: {unit: kg, sig_figs: 3, tolerance_rel: 0.01}
    stem: "... {{ a_tex }} ..."
    distractors:
      - {misconception: inverted-ratio, expression: "m2*(g - a)/(g + a)"}

At load time (once): the model equations are parsed and dimension-checked, ``sympy.solve``
finds every root for the unknown (and the other non-given variables) in terms of the given
ones, the answer's dimension is checked against its declared unit, templates are checked
against the construct whitelist, and everything is compiled. Per variant only compiled
functions run: each root is evaluated, the physically valid one is chosen (real, positive
where the model says so, ``valid_if`` holds; exactly one must remain) and checked by
substituting every value back into every equation.

Errors name ``FILE:LINE``. User-uploaded (untrusted) generators are parsed, solved and
rendered in a forked worker with time and memory limits (:func:`run_limited`).
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pydantic
import sympy
from pydantic import BaseModel, ConfigDict, Field

from quizgen import forksafe
from quizgen.bank.yaml_safe import YamlDoc, load_yaml
from quizgen.domain import Figure, Item, NumericAnswer, NumericItem, SingleChoiceItem
from quizgen.domain.limits import text_problem
from quizgen.errors import GenerationError, LimitExceeded, ParseError, QuizgenError
from quizgen.generators.base import (
    MAX_CONSTRAINT_RETRIES,
    Audit,
    Form,
    Generator,
    Param,
    ParamValue,
    Solution,
    make_rng,
)
from quizgen.generators.template_sandbox import CompiledTemplate, check_template
from quizgen.symbolic import numeric, units
from quizgen.symbolic.latex import readable_form, substitution_template
from quizgen.symbolic.mechanics import compile_expr
from quizgen.symbolic.parse import (
    FUNCTION_NAMES,
    NAME_RE,
    parse_equation,
    parse_expression,
    parse_relation,
    relation_holds,
)

SCHEMA = "quizgen-generator/1"
MODEL_SCHEMA = "quizgen-model/1"
YAML_DIR = Path(__file__).resolve().parent / "yaml"
MODELS_DIR = YAML_DIR / "models"
MAX_FILE_BYTES = 256 * 1024
MAX_ALIASES = 20
MAX_NODES = 5_000
UNTRUSTED_TIMEOUT_S = 1.5
UNTRUSTED_MEMORY_MB = 256
MAX_EXPR_OPS = 2_000  # a solved expression bigger than this is refused (runaway algebra)
CHECK_RTOL = 1e-8

Path_ = tuple[str | int, ...]


# -- schema ------------------------------------------------------------------------------------


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class ParamSpec(_Strict):
    name: str
    unit: str = ""
    low: float | None = None
    high: float | None = None
    step: float | None = Field(default=None, gt=0)
    choices: list[float] = Field(default_factory=list)
    symbol: str = ""
    decimals: int | None = Field(default=None, ge=0, le=10)
    description: str = ""


class ModelSpec(_Strict):
    name: str
    variables: dict[str, str] = Field(description="variable name → unit")
    equations: list[str] = Field(min_length=1, max_length=20)
    positive: list[str] = Field(default_factory=list, description="variables that are > 0")
    symbols: dict[str, str] = Field(default_factory=dict, description="LaTeX per variable")
    description: str = ""


class ModelFile(ModelSpec):
    schema_: Literal["quizgen-model/1"] = Field(alias="schema")


class AnswerSpec(_Strict):
    unit: str = ""
    sig_figs: int = Field(default=3, ge=1, le=8)
    tolerance_rel: float | None = Field(default=0.01, ge=0, le=0.5)
    tolerance_abs: float | None = Field(default=None, ge=0)
    allow_negative: bool = False


class DistractorSpec(_Strict):
    misconception: str
    expression: str
    feedback: str = ""


def _both_forms() -> list[Literal["mcq", "numeric"]]:
    return ["mcq", "numeric"]


FIGURE_KINDS = ("pendulum", "atwood", "spring_mass", "incline")


class FigureSpec(_Strict):
    """A figure from :mod:`quizgen.generators.figures`; each argument names a parameter or
    model variable (model units; parameters not in the model as given) or is a number."""

    kind: Literal["pendulum", "atwood", "spring_mass", "incline"]
    args: dict[str, str | float] = Field(default_factory=dict)


class GeneratorSpec(_Strict):
    schema_: Literal["quizgen-generator/1"] = Field(alias="schema")
    id: str = Field(pattern=r"^[a-z0-9][a-z0-9._-]{0,79}$")
    aliases: list[str] = Field(
        default_factory=list, max_length=8,
        description="former ids, oldest first; ids and option order derive from the first")
    version: str = "1"
    title: str
    topic: str
    difficulty: int = Field(default=2, ge=1, le=5)
    bloom: Literal["remember", "understand", "apply", "analyze", "evaluate", "create"] = "apply"
    tags: list[str] = Field(default_factory=list)
    forms: list[Literal["mcq", "numeric"]] = Field(default_factory=_both_forms)
    params: list[ParamSpec] = Field(min_length=1, max_length=20)
    constraints: list[str] = Field(default_factory=list, max_length=20)
    model: ModelSpec | str
    given: list[str] | None = None
    unknown: str
    valid_if: list[str] = Field(default_factory=list, max_length=20)
    answer: AnswerSpec
    stem: str
    explanation: str = ""
    distractors: list[DistractorSpec] = Field(default_factory=list, max_length=12)
    figure: FigureSpec | None = None

    @pydantic.field_validator("version", mode="before")
    @classmethod
    def _version_text(cls, v: Any) -> Any:
        return str(v) if isinstance(v, int) and not isinstance(v, bool) else v


def json_schema() -> dict[str, Any]:
    """JSON Schema of a YAML generator document (for editors and the schema command)."""
    schema: dict[str, Any] = GeneratorSpec.model_json_schema(by_alias=True)
    return schema


# -- errors with FILE:LINE ---------------------------------------------------------------------


def _located(exc_type: type[QuizgenError], file: str, line: int, message: str) -> QuizgenError:
    where = f"{file or '<input>'}:{line}" if line else (file or "<input>")
    text = f"{where}: {message}"
    if exc_type is ParseError:
        return ParseError(text, file=file, line=line)
    return exc_type(text)


class _Ctx:
    """The document being compiled: turns a path into a line for error messages."""

    def __init__(self, doc: YamlDoc, file: str) -> None:
        self.doc = doc
        self.file = file

    def line(self, path: Path_) -> int:
        return self.doc.line_of(path)

    def fail(self, path: Path_, message: str, exc_type: type[QuizgenError] = ParseError) -> QuizgenError:
        return _located(exc_type, self.file, self.line(path), message)

    def wrap(self, path: Path_, exc: QuizgenError, what: str = "") -> QuizgenError:
        col = getattr(exc, "column", 0)
        extra = f" (column {col} of the expression)" if col and "column" not in exc.message else ""
        prefix = f"{what}: " if what else ""
        return _located(type(exc), self.file, self.line(path), prefix + exc.message + extra)


def _check_texts(ctx: _Ctx, data: Any) -> None:
    """Every string (and key) of the document can be stored and shown: no lone surrogates
    (YAML's ``"\\ud800"``) or control characters, each within the item text limit."""
    stack: list[tuple[Any, Path_]] = [(data, ())]
    while stack:
        node, path = stack.pop()
        if isinstance(node, str):
            why = text_problem(node)
            if why:
                raise ctx.fail(path, f"{'.'.join(map(str, path)) or 'text'}: the text {why}")
        elif isinstance(node, dict):
            for k, v in node.items():
                if isinstance(k, str) and text_problem(k):
                    raise ctx.fail(path, "a key holds a character that cannot be stored")
                stack.append((v, (*path, k)))
        elif isinstance(node, list):
            stack.extend((v, (*path, i)) for i, v in enumerate(node))


def _pydantic_error(exc: pydantic.ValidationError, ctx: _Ctx) -> QuizgenError:
    err = exc.errors()[0]
    loc = tuple(x for x in err["loc"] if isinstance(x, str | int))
    # pydantic adds union-branch names ("ModelSpec", "str") into loc; drop what isn't a path
    path: list[str | int] = []
    node: Any = ctx.doc.data
    for part in loc:
        if isinstance(node, dict) and part in node:
            path.append(part)
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and part < len(node):
            path.append(part)
            node = node[part]
    field_name = ".".join(str(p) for p in loc if p not in ("ModelSpec", "str")) or "document"
    field_name = field_name.replace("schema_", "schema")
    message = err["msg"]
    if err["type"] == "missing":
        message = "required field is missing"
    elif err["type"] == "extra_forbidden":
        message = "unknown field"
    return ctx.fail(tuple(path), f"{field_name}: {message}")


# -- the compiled (picklable) form -------------------------------------------------------------


@dataclass(frozen=True)
class Root:
    """One solution branch: every non-given variable as an expression of the given ones."""

    values: Mapping[str, sympy.Expr]
    tex: str  # LaTeX of the unknown's expression
    sub_tex: str  # the same with placeholders for the given values


@dataclass(frozen=True)
class CompiledSpec:
    """Everything derived from the YAML once (sympy objects only: it crosses a process pipe)."""

    spec: GeneratorSpec
    file: str
    model: ModelSpec
    var_units: Mapping[str, str]
    positive: frozenset[str]
    given: tuple[str, ...]
    unknown: str
    roots: tuple[Root, ...]
    residuals: tuple[tuple[sympy.Expr, sympy.Expr], ...]  # (lhs, rhs) of every model equation
    valid_if: tuple[tuple[str, sympy.Expr, sympy.Expr], ...]
    constraints: tuple[tuple[str, sympy.Expr, sympy.Expr], ...]
    distractors: tuple[tuple[str, sympy.Expr, str], ...]
    param_factor: Mapping[str, float]  # parameter unit → model unit
    answer_factor: float  # model unit of the unknown → answer unit
    placeholders: Mapping[str, str]  # given variable → placeholder in sub_tex
    power_bases: frozenset[str]  # given variables shown in parentheses when substituted
    var_tex: Mapping[str, str]
    template_names: frozenset[str]
    unknown_line: int = 0


def _load_model_file(name: str) -> tuple[ModelSpec, str, YamlDoc]:
    if not NAME_RE.match(name.replace("-", "_")):
        raise ParseError(f"invalid model name {name!r}")
    path = MODELS_DIR / f"{name}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in MODELS_DIR.glob("*.yaml"))
        raise GenerationError(f"no shipped model {name!r} (known: {', '.join(known)})")
    text = path.read_text(encoding="utf-8")
    doc = load_yaml(text, file=str(path), max_bytes=MAX_FILE_BYTES, max_aliases=MAX_ALIASES,
                    max_nodes=MAX_NODES)
    ctx = _Ctx(doc, str(path))
    if not isinstance(doc.data, dict):
        raise ctx.fail((), "a model file must be a mapping")
    try:
        spec = ModelFile.model_validate(doc.data)
    except pydantic.ValidationError as exc:
        raise _pydantic_error(exc, ctx) from None
    return ModelSpec(**spec.model_dump(exclude={"schema_"})), str(path), doc


def compile_document(doc: YamlDoc, file: str) -> CompiledSpec:
    """Validate, parse, solve and check one generator document (raises FILE:LINE errors)."""
    ctx = _Ctx(doc, file)
    data = doc.data
    if not isinstance(data, dict):
        raise ctx.fail((), "a generator file must be a mapping")
    if data.get("schema") != SCHEMA:
        raise ctx.fail(("schema",), f"schema must be {SCHEMA!r}")
    _check_texts(ctx, data)
    try:
        spec = GeneratorSpec.model_validate(data)
    except pydantic.ValidationError as exc:
        raise _pydantic_error(exc, ctx) from None

    # -- model --------------------------------------------------------------------------------
    if isinstance(spec.model, str):
        try:
            model, model_file, model_doc = _load_model_file(spec.model)
        except QuizgenError as exc:
            raise ctx.wrap(("model",), exc) from None
        mctx = _Ctx(model_doc, model_file)
        mpath: Path_ = ()
    else:
        model, mctx, mpath = spec.model, ctx, ("model",)

    for name in model.variables:
        if not NAME_RE.match(name) or name in FUNCTION_NAMES or name in ("pi",):
            raise mctx.fail((*mpath, "variables", name), f"invalid variable name {name!r}")
    var_units: dict[str, str] = {}
    for name, unit in model.variables.items():
        try:
            units.parse_unit(unit)
        except QuizgenError as exc:
            raise mctx.wrap((*mpath, "variables", name), exc, f"variable {name}") from None
        var_units[name] = unit
    for i, name in enumerate(model.positive):
        if name not in var_units:
            raise mctx.fail((*mpath, "positive", i), f"{name!r} is not a model variable")
    positive = frozenset(model.positive)
    table = {
        n: sympy.Symbol(n, positive=True) if n in positive else sympy.Symbol(n, real=True)
        for n in var_units
    }
    residuals: list[tuple[sympy.Expr, sympy.Expr]] = []
    for i, text in enumerate(model.equations):
        path = (*mpath, "equations", i)
        try:
            eq = parse_equation(text, table)
            _finite_constants(eq.lhs, eq.rhs)
        except QuizgenError as exc:
            raise mctx.wrap(path, exc, "equation") from None
        try:
            units.check_equation_dimensions(eq.lhs, eq.rhs, var_units, context=f"equation {text!r}")
        except QuizgenError as exc:
            raise mctx.wrap(path, exc) from None
        residuals.append((eq.lhs, eq.rhs))

    # -- parameters -----------------------------------------------------------------------------
    param_names = [p.name for p in spec.params]
    seen: set[str] = set()
    param_factor: dict[str, float] = {}
    for i, p in enumerate(spec.params):
        path = ("params", i)
        if not NAME_RE.match(p.name) or p.name in FUNCTION_NAMES:
            raise ctx.fail((*path, "name"), f"invalid parameter name {p.name!r}")
        if p.name in seen:
            raise ctx.fail((*path, "name"), f"duplicate parameter {p.name!r}")
        seen.add(p.name)
        if not p.choices and (p.low is None or p.high is None or p.step is None):
            raise ctx.fail(path, f"parameter {p.name}: give low, high and step, or choices")
        if p.choices and any(not math.isfinite(c) for c in p.choices):
            raise ctx.fail((*path, "choices"), "choices must be finite numbers")
        if not p.choices:
            assert p.low is not None and p.high is not None and p.step is not None
            if p.high < p.low:
                raise ctx.fail(path, f"parameter {p.name}: high < low")
            if (p.high - p.low) / p.step > 1_000_000:
                raise ctx.fail(path, f"parameter {p.name}: more than a million grid points")
        try:
            units.parse_unit(p.unit)
        except QuizgenError as exc:
            raise ctx.wrap((*path, "unit"), exc, f"parameter {p.name}") from None
        if p.name in var_units:
            try:
                param_factor[p.name] = units.conversion_factor(p.unit, var_units[p.name])
            except QuizgenError as exc:
                raise ctx.wrap((*path, "unit"), exc, f"parameter {p.name}") from None

    given = tuple(spec.given) if spec.given is not None else tuple(
        n for n in param_names if n in var_units
    )
    for i, name in enumerate(given):
        if name not in var_units:
            raise ctx.fail(("given", i), f"{name!r} is not a variable of model {model.name!r}")
        if name not in param_names:
            raise ctx.fail(("given", i), f"given variable {name!r} has no parameter")
    if spec.unknown not in var_units:
        raise ctx.fail(("unknown",), f"{spec.unknown!r} is not a variable of model {model.name!r}")
    if spec.unknown in given:
        raise ctx.fail(("unknown",), f"{spec.unknown!r} is both given and unknown")

    # -- relations and distractors --------------------------------------------------------------
    all_table = dict(table)
    for n in param_names:
        all_table.setdefault(n, sympy.Symbol(n, real=True))
    constraints = []
    for i, text in enumerate(spec.constraints):
        try:
            constraints.append(_finite_constants(*parse_relation(
                text, {n: all_table[n] for n in param_names})))
        except QuizgenError as exc:
            raise ctx.wrap(("constraints", i), exc, "constraint") from None
    valid_if = []
    for i, text in enumerate(spec.valid_if):
        try:
            valid_if.append(_finite_constants(*parse_relation(text, all_table)))
        except QuizgenError as exc:
            raise ctx.wrap(("valid_if", i), exc, "valid_if") from None
    distractors = []
    try:
        from quizgen.generators.distractors import CATALOGUE
    except ImportError:  # pragma: no cover - the catalogue ships with the package
        CATALOGUE = {}  # noqa: N806
    for i, d in enumerate(spec.distractors):
        if CATALOGUE and d.misconception not in CATALOGUE:
            raise ctx.fail(("distractors", i, "misconception"),
                           f"unknown misconception {d.misconception!r} (see quizgen.generators."
                           f"distractors.CATALOGUE)")
        try:
            expr = parse_expression(d.expression, all_table)
            _finite_constants(expr)
        except QuizgenError as exc:
            raise ctx.wrap(("distractors", i, "expression"), exc, "distractor") from None
        distractors.append((d.misconception, expr, d.feedback))

    # -- figure ---------------------------------------------------------------------------------
    if spec.figure is not None:
        import inspect

        from quizgen.generators import figures

        accepted = inspect.signature(getattr(figures, spec.figure.kind)).parameters
        for arg, value in spec.figure.args.items():
            if arg not in accepted:
                raise ctx.fail(("figure", "args", arg),
                               f"figure {spec.figure.kind!r} takes no argument {arg!r} "
                               f"(it takes {', '.join(accepted)})")
            if isinstance(value, str) and value not in given and value not in param_names:
                raise ctx.fail(("figure", "args", arg),
                               f"{value!r} is not a parameter: a figure must not show what "
                               "the question asks for")
        missing = [n for n, prm in accepted.items()
                   if prm.default is inspect.Parameter.empty and n not in spec.figure.args]
        if missing:
            raise ctx.fail(("figure",), f"figure {spec.figure.kind!r} needs {', '.join(missing)}")

    # -- templates ------------------------------------------------------------------------------
    names = _template_names(spec)
    for field_name in ("stem", "explanation"):
        source = getattr(spec, field_name)
        try:
            check_template(source, names=set(names), what=field_name)
        except ParseError as exc:
            base = ctx.line((field_name,))
            offset = 1 if "\n" in source and base else 0  # block scalars start on the next line
            line = base + offset + max(0, exc.line - 1) if base else exc.line
            raise _located(ParseError, file, line, exc.message) from None
    for i, d in enumerate(spec.distractors):
        if d.feedback:
            try:
                check_template(d.feedback, names=set(names), what="feedback")
            except ParseError as exc:
                raise ctx.wrap(("distractors", i, "feedback"), exc) from None

    # -- solve for the unknown ------------------------------------------------------------------
    solve_for = [table[n] for n in var_units if n not in given]
    involved = [lhs - rhs for lhs, rhs in residuals if (lhs - rhs).free_symbols & set(solve_for)]
    try:
        # check=False: every root is validated numerically per variant (real, positive where
        # declared, valid_if, and substituted back into every equation), which is stricter
        # than sympy's symbolic check and avoids its slow lazy imports
        solutions = sympy.solve(involved, solve_for, dict=True, check=False)
    except NotImplementedError:
        raise ctx.fail(("unknown",), f"sympy cannot solve the model for {spec.unknown}",
                       GenerationError) from None
    given_syms = {table[n] for n in given}
    roots: list[Root] = []
    var_tex = {n: model.symbols.get(n) or sympy.latex(table[n]) for n in var_units}
    placeholders: dict[str, str] = {}
    seen_roots: set[str] = set()
    for sol in solutions:
        u = sol.get(table[spec.unknown])
        if u is None or not u.free_symbols <= given_syms:
            continue
        if sympy.count_ops(u) > MAX_EXPR_OPS:
            raise ctx.fail(("unknown",), "the solved expression is too large", LimitExceeded)
        key = sympy.srepr(u)
        if key in seen_roots:
            continue
        seen_roots.add(key)
        values = {s.name: e for s, e in sol.items() if e.free_symbols <= given_syms}
        shown = readable_form(u)
        plain_tex = {sympy.Symbol(n): var_tex[n] for n in var_units}
        tex = sympy.latex(shown, symbol_names=plain_tex)
        sub_tex, placeholders = substitution_template(u, list(given))
        roots.append(Root(values=values, tex=tex, sub_tex=sub_tex))
    if not roots:
        raise ctx.fail(("unknown",), f"the model cannot be solved for {spec.unknown!r} from "
                       f"{', '.join(given)}", GenerationError)
    for r in roots:
        try:
            units.check_dimension(r.values[spec.unknown], var_units, spec.answer.unit,
                                  context=f"answer {spec.unknown}")
        except QuizgenError as exc:
            raise ctx.wrap(("answer", "unit"), exc) from None
    try:
        answer_factor = units.conversion_factor(var_units[spec.unknown], spec.answer.unit)
    except QuizgenError as exc:
        raise ctx.wrap(("answer", "unit"), exc) from None
    power_bases = frozenset(
        n for n in given
        if any(p.base == table[n] and p.exp not in (sympy.Rational(1, 2), -1, sympy.Rational(-1, 2))
               for r in roots for p in r.values[spec.unknown].atoms(sympy.Pow))
    )

    return CompiledSpec(
        spec=spec,
        file=file,
        model=model,
        var_units=var_units,
        positive=positive,
        given=given,
        unknown=spec.unknown,
        roots=tuple(roots),
        residuals=tuple(residuals),
        valid_if=tuple(valid_if),
        constraints=tuple(constraints),
        distractors=tuple(distractors),
        param_factor=param_factor,
        answer_factor=answer_factor,
        placeholders=placeholders,
        power_bases=power_bases,
        var_tex=var_tex,
        template_names=frozenset(names),
        unknown_line=ctx.line(("unknown",)),
    )


def _finite_constants(*parts: Any) -> Any:
    """``parts`` unchanged, if every constant subexpression fits a float; else ParseError.

    ``exp(exp(exp(exp(1000))))`` would otherwise reach sympy's ordering and ``evalf``, which
    work in arbitrary precision and never finish (or overflow deep inside mpmath).
    """
    for part in parts:
        if isinstance(part, sympy.Basic):
            bad = _overflowing_constant(part)
            if bad is not None:
                raise ParseError(f"the constant {str(bad)[:80]} is not a finite number "
                                 "in floating point")
    return parts if len(parts) != 1 else parts[0]


def _overflowing_constant(expr: sympy.Basic) -> sympy.Basic | None:
    stack = [expr]
    while stack:
        e = stack.pop()
        if not e.args:
            continue
        if not e.free_symbols:
            try:
                v = complex(sympy.lambdify([], e, modules="cmath")())
            except (OverflowError, ValueError, ZeroDivisionError, TypeError):
                return e
            if not (math.isfinite(v.real) and math.isfinite(v.imag)):
                return e
            continue
        stack.extend(e.args)
    return None


def _template_names(spec: GeneratorSpec) -> list[str]:
    out: list[str] = []
    for p in spec.params:
        out += [p.name, f"{p.name}_q", f"{p.name}_tex", f"{p.name}_unit"]
    return out


# -- the generator -----------------------------------------------------------------------------

Fn = Callable[..., Any]


def _params_key(params: Mapping[str, ParamValue]) -> tuple[tuple[str, ParamValue], ...]:
    return tuple(sorted(params.items()))


def _stable(x: float) -> float:
    return float(f"{x:.12g}") if math.isfinite(x) else x


def _choice_decimals(choices: Sequence[float]) -> int:
    """Display decimals of a choices parameter: as many as its most precise choice needs."""
    best = 0
    for c in choices:
        text = repr(float(c))
        if "e" in text:
            return 3
        best = max(best, len(text.split(".")[1].rstrip("0")))
    return min(best, 10)


def _call(fn: Fn, args: Sequence[float]) -> float:
    try:
        v = fn(*args)
    except (ValueError, TypeError, ZeroDivisionError, OverflowError):
        return math.nan  # outside the real domain (math.sqrt(-1), complex roots, overflow)
    if isinstance(v, complex):
        return v.real if abs(v.imag) <= 1e-12 * max(1.0, abs(v.real)) else math.nan
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _params_of(compiled: CompiledSpec) -> tuple[Param, ...]:
    return tuple(
        Param(
            name=p.name,
            unit=p.unit,
            low=p.low,
            high=p.high,
            step=p.step,
            choices=tuple(p.choices),
            symbol=p.symbol or compiled.var_tex.get(p.name, p.name),
            description=p.description,
            decimals=p.decimals if p.decimals is not None or not p.choices
            else _choice_decimals(p.choices),
        )
        for p in compiled.spec.params
    )


class _Described(Generator):
    """A generator whose description (id, title, parameters…) is read off a compiled spec."""

    compiled: CompiledSpec
    answer_unit: str

    def _describe(self, compiled: CompiledSpec) -> None:
        spec = compiled.spec
        self.compiled = compiled
        self.id = spec.id
        self.aliases = tuple(spec.aliases)
        self.version = spec.version
        self.title = spec.title
        self.topic = spec.topic
        self.difficulty = spec.difficulty
        self.bloom = spec.bloom
        self.tags = tuple(spec.tags)
        self.forms = tuple(dict.fromkeys(spec.forms))
        self.answer_unit = spec.answer.unit
        self.params = _params_of(compiled)


class DeclarativeGenerator(_Described):
    """A :class:`Generator` driven by a compiled YAML document."""

    def __init__(
        self,
        compiled: CompiledSpec,
        *,
        trusted: bool = True,
        timeout_s: float = UNTRUSTED_TIMEOUT_S,
        memory_mb: int = UNTRUSTED_MEMORY_MB,
    ) -> None:
        spec = compiled.spec
        self._describe(compiled)
        self.trusted = trusted
        self.limits = (timeout_s, memory_mb)  # for rendering untrusted templates
        self._param_by_name = {p.name: p for p in self.params}
        self._shown_cache: dict[tuple[str, float], tuple[str, str]] = {}
        self._last = threading.local()  # the solution sample() just found, reused by solve()
        args = compiled.given
        self._args = args
        self._roots: list[dict[str, Fn]] = [
            {n: compile_expr(e, args, backend="math") for n, e in r.values.items()}
            for r in compiled.roots
        ]
        names = tuple(compiled.var_units)
        self._all_names = names
        self._residuals = [
            (
                frozenset(s.name for s in (lhs - rhs).free_symbols),
                compile_expr(lhs, names, backend="math"),
                compile_expr(rhs, names, backend="math"),
            )
            for lhs, rhs in compiled.residuals
        ]
        pnames = tuple(p.name for p in spec.params)
        self._pnames = pnames
        self._constraints = [
            (op, compile_expr(lhs - rhs, pnames, backend="math"))
            for op, lhs, rhs in compiled.constraints
        ]
        wide = tuple(dict.fromkeys([*names, *pnames]))
        self._wide = wide
        self._valid_if = [
            (op, compile_expr(lhs - rhs, wide, backend="math")) for op, lhs, rhs in compiled.valid_if
        ]
        self._distractors = [
            (name, compile_expr(e, wide, backend="math"), fb) for name, e, fb in compiled.distractors
        ]
        names_set = set(compiled.template_names)
        self._stem = CompiledTemplate(spec.stem, names=names_set, what="stem")
        self._explanation = CompiledTemplate(spec.explanation, names=names_set, what="explanation")
        self._feedback = {
            i: CompiledTemplate(d.feedback, names=names_set, what="feedback")
            for i, d in enumerate(spec.distractors)
            if d.feedback
        }

    # -- solving ------------------------------------------------------------------------------
    def sample(self, rng: np.random.Generator) -> dict[str, ParamValue]:
        """Draw until the constraints hold and the model has exactly one valid solution."""
        reason = "the constraints never held"
        for _ in range(MAX_CONSTRAINT_RETRIES):
            values: dict[str, ParamValue] = {p.name: p.draw(rng) for p in self.params}
            if not self._constraints_hold(values):
                continue
            try:
                solved = self._solve_values(values)
            except GenerationError as exc:
                reason = exc.message
                continue
            self._last.solved = (_params_key(values), solved)
            return values
        raise GenerationError(
            f"{self.id}: no parameter set out of {MAX_CONSTRAINT_RETRIES} draws was usable; "
            f"last reason: {reason}"
        )

    def _constraints_hold(self, params: Mapping[str, ParamValue]) -> bool:
        pvals = [float(params[n]) for n in self._pnames]
        for op, fn in self._constraints:
            v = _call(fn, pvals)
            if not math.isfinite(v) or not relation_holds(op, v, 0.0):
                return False
        return True

    def constraints_ok(self, params: Mapping[str, ParamValue]) -> bool:
        if not self._constraints_hold(params):
            return False
        try:
            self._solve_values(params)
        except GenerationError:
            return False
        return True

    def _model_values(self, params: Mapping[str, ParamValue]) -> dict[str, float]:
        c = self.compiled
        return {n: float(params[n]) * c.param_factor[n] for n in c.given}

    def _solve_values(self, params: Mapping[str, ParamValue]) -> tuple[dict[str, float], int]:
        c = self.compiled
        given = self._model_values(params)
        gargs = [given[n] for n in self._args]
        valid: list[tuple[dict[str, float], int]] = []
        for k, root in enumerate(self._roots):
            vals = dict(given)
            ok = True
            for name, fn in root.items():
                v = _call(fn, gargs)
                if not math.isfinite(v) or (name in c.positive and v <= 0):
                    ok = False
                    break
                vals[name] = v
            if not ok or not self._satisfies_model(vals):
                continue
            if self._valid_if:
                wide = self._wide_args(vals, params)
                if not all(relation_holds(op, _call(fn, wide), 0.0) for op, fn in self._valid_if):
                    continue
            valid.append((vals, k))
        unique: list[tuple[dict[str, float], int]] = []
        for vals, k in valid:
            u = vals[c.unknown]
            if not any(numeric.relative_gap(u, w[c.unknown]) < 1e-9 for w, _ in unique):
                unique.append((vals, k))
        if not unique:
            raise GenerationError(f"{self.id}: no physically valid solution for {dict(params)}")
        if len(unique) > 1:
            raise GenerationError(
                f"{self.id}: {len(unique)} valid solutions for {c.unknown} with {dict(params)}; "
                "add a valid_if rule"
            )
        vals, k = unique[0]
        self._check_back(vals, params)
        return vals, k

    def _wide_args(self, vals: Mapping[str, float], params: Mapping[str, ParamValue]) -> list[float]:
        out = []
        for n in self._wide:
            if n in vals:
                out.append(vals[n])
            elif n in params:
                out.append(float(params[n]) * self.compiled.param_factor.get(n, 1.0))
            else:
                out.append(math.nan)
        return out

    def _satisfies_model(self, vals: Mapping[str, float]) -> bool:
        """Substitute every value into every model equation: both sides must agree."""
        args = [vals.get(n, math.nan) for n in self._all_names]
        for names, f_lhs, f_rhs in self._residuals:
            if not names <= vals.keys():
                continue  # the equation involves a variable this question does not determine
            lhs, rhs = _call(f_lhs, args), _call(f_rhs, args)
            scale = max(abs(lhs), abs(rhs), 1e-300)
            if not (math.isfinite(lhs) and math.isfinite(rhs)) or abs(lhs - rhs) > CHECK_RTOL * scale:
                return False
        return True

    def _check_back(self, vals: Mapping[str, float], params: Mapping[str, ParamValue]) -> None:
        if not self._satisfies_model(vals):
            raise GenerationError(f"{self.id}: the solution does not satisfy the model")

    def solve(self, params: Mapping[str, ParamValue]) -> Solution:
        c = self.compiled
        last = getattr(self._last, "solved", None)
        if last is not None and last[0] == _params_key(params):
            vals, k = last[1]  # solved (and checked) a moment ago by sample()
        else:
            vals, k = self._solve_values(params)
        # 12 significant digits: ulp-level libm differences between machines never show,
        # not even when a displayed value sits exactly on a rounding tie
        answer = _stable(vals[c.unknown] * c.answer_factor)
        return Solution(answer=answer, unit=c.spec.answer.unit, values={**vals, "_root": k},
                        steps=self._steps(vals, k, answer, params))

    # -- presentation -------------------------------------------------------------------------
    def _shown(self, name: str, value: float) -> tuple[str, str]:
        """(text, LaTeX) of a parameter value at its display precision (cached)."""
        key = (name, value)
        hit = self._shown_cache.get(key)
        if hit is None:
            if len(self._shown_cache) > 50_000:
                self._shown_cache.clear()
            hit = self._shown_cache[key] = self._format_param(name, value)
        return hit

    def _format_param(self, name: str, value: float) -> tuple[str, str]:
        p = self._param_by_name[name]
        text = numeric.format_decimals(value, p.display_decimals)
        if abs(value) >= 1e5 or (value != 0 and abs(value) < 1e-3):
            text_q = numeric.format_quantity(value, p.unit, 3)
            tex = numeric.latex_quantity(value, p.unit, 3)
            return text_q, tex
        unit_text = numeric.pretty_unit(p.unit)
        if not p.unit:
            return text, text
        if unit_text == "°":
            return text + "°", text + "^{\\circ}"
        return f"{text} {unit_text}", f"{text}\\,\\mathrm{{{numeric.latex_unit(p.unit)}}}"

    def _context(self, params: Mapping[str, ParamValue]) -> dict[str, Any]:
        ctx: dict[str, Any] = {}
        for p in self.params:
            v = float(params[p.name])
            text, tex = self._shown(p.name, v)
            ctx[p.name] = v
            ctx[f"{p.name}_q"] = text
            ctx[f"{p.name}_tex"] = tex
            ctx[f"{p.name}_unit"] = p.unit
        return ctx

    def _steps(
        self, vals: Mapping[str, float], k: int, answer: float, params: Mapping[str, ParamValue]
    ) -> list[str]:
        c = self.compiled
        root = c.roots[k]
        sub = root.sub_tex
        for n in c.given:
            v = vals[n]
            unit = c.var_units[n]
            if self._param_by_name[n].unit == unit:
                tex = self._shown(n, v)[1]  # as the stem shows it
            else:  # converted to the model's unit (e.g. cm → m)
                tex = numeric.latex_quantity(v, unit, 3) if unit else numeric.latex_number(v, 3)
            if v < 0 or n in c.power_bases or "\\times" in tex:
                tex = f"\\left({tex}\\right)"
            sub = sub.replace(c.placeholders[n], tex)
        lhs = c.var_tex[c.unknown]
        result = numeric.latex_quantity(answer, c.spec.answer.unit, c.spec.answer.sig_figs)
        return [
            f"$$\n{lhs} = {root.tex}\n$$",
            f"$$\n{lhs} = {sub} = {result}\n$$",
            f"**Answer:** ${lhs} = {result}$",
        ]

    def render(self, params: Mapping[str, ParamValue], steps: Sequence[str]) -> tuple[str, str, dict[int, str]]:
        """Stem, explanation and distractor feedback texts (in a limited worker if untrusted)."""
        ctx = self._context(params)
        if self.trusted:
            return _render_all(self, ctx, tuple(steps))
        from quizgen.symbolic.sandbox import run_limited

        return run_limited(_render_all, self, ctx, tuple(steps), timeout_s=self.limits[0],
                           memory_mb=self.limits[1])

    def _build(
        self,
        params: Mapping[str, ParamValue],
        solution: Solution,
        form: Form,
        rng: np.random.Generator,
    ) -> tuple[Item, Any]:
        from quizgen.generators.options import NumericCandidate, NumericRules, numeric_options

        c = self.compiled
        a = c.spec.answer
        key = float(solution.answer)
        stem, explanation, feedback = self.render(params, solution.steps)
        fig = self._figure(params, solution)
        meta: dict[str, Any] = {
            "topic": self.topic,
            "tags": list(self.tags),
            "difficulty": self.difficulty,
            "bloom": self.bloom,
            "figure": fig,
        }
        if form == "numeric":
            answer = NumericAnswer(
                value=key,
                tolerance_rel=a.tolerance_rel,
                tolerance_abs=a.tolerance_abs,
                unit=a.unit,
                sig_figs=a.sig_figs,
            )
            return NumericItem(stem=stem, answer=answer, explanation=explanation, **meta), None
        vals = {k: v for k, v in solution.values.items() if isinstance(v, float)}
        wide = self._wide_args(vals, params)
        cands = []
        for i, (name, fn, _) in enumerate(self._distractors):
            v = _stable(_call(fn, wide) * c.answer_factor)
            cands.append(NumericCandidate(v, name, feedback.get(i, "")))
        negative_ok = a.allow_negative and c.unknown not in c.positive
        rules = NumericRules(
            sig=a.sig_figs,
            tol_rel=a.tolerance_rel or 0.0,
            tol_abs=a.tolerance_abs or 0.0,
            lower=None if negative_ok else 0.0,
        )
        symbol = c.var_tex[c.unknown]
        key_tex = numeric.latex_quantity(key, a.unit, a.sig_figs)
        oset = numeric_options(key, cands, a.unit, rng, rules=rules,
                               key_feedback=f"Correct: ${symbol} = {key_tex}$.")
        item = SingleChoiceItem(stem=stem, options=oset.options, explanation=explanation, **meta)
        return item, oset

    def _figure(self, params: Mapping[str, ParamValue], solution: Solution) -> Figure | None:
        spec = self.compiled.spec.figure
        if spec is None:
            return None
        from quizgen.generators import figures

        args: dict[str, float] = {}
        for arg, ref in spec.args.items():
            if not isinstance(ref, str):
                args[arg] = float(ref)
            elif ref in self.compiled.given:
                args[arg] = float(solution.values[ref])  # given model variable, model units
            else:
                args[arg] = float(params[ref])  # a parameter outside the model, as drawn
        fig: Figure = getattr(figures, spec.kind)(**args)
        return fig

    def build(
        self,
        params: Mapping[str, ParamValue],
        solution: Solution,
        form: Form,
        rng: np.random.Generator,
    ) -> Item:
        return self._build(params, solution, form, rng)[0]

    def audit(self, seed: int, index: int = 0, form: Form = "mcq") -> Audit:
        rng = make_rng(seed, index)
        chosen = self.sample(rng)
        solution = self.solve(chosen)
        _, oset = self._build(chosen, solution, form, rng)
        item = self.generate(seed, index, form)
        return Audit(item=item, option_set=oset, answer=float(solution.answer))

    def info(self) -> dict[str, Any]:
        d = super().info()
        d["source"] = "yaml"
        d["model"] = self.compiled.model.name
        d["unknown"] = self.compiled.unknown
        return d


def _render_all(
    gen: DeclarativeGenerator, ctx: Mapping[str, Any], steps: tuple[str, ...]
) -> tuple[str, str, dict[int, str]]:
    stem = gen._stem.render(ctx).strip()
    expl = gen._explanation.render(ctx).strip()
    explanation = "\n\n".join([x for x in (expl, *steps) if x])
    feedback = {i: t.render(ctx).strip() for i, t in gen._feedback.items()}
    return stem, explanation, feedback


# -- loading -----------------------------------------------------------------------------------


def _read(path_or_text: str | Path, filename: str) -> tuple[str | bytes, str]:
    if isinstance(path_or_text, Path):
        size = path_or_text.stat().st_size
        if size > MAX_FILE_BYTES:
            raise LimitExceeded(f"{filename or path_or_text}: file larger than {MAX_FILE_BYTES} bytes")
        return path_or_text.read_bytes(), filename or str(path_or_text)
    return path_or_text, filename


def _load_and_compile(source: str | bytes, filename: str) -> CompiledSpec:
    try:
        doc = load_yaml(source, file=filename, max_bytes=MAX_FILE_BYTES, max_aliases=MAX_ALIASES,
                        max_nodes=MAX_NODES)
    except (ParseError, LimitExceeded) as exc:
        line = getattr(exc, "line", 0) or next(
            (p.location.line for p in exc.problems if p.location.line), 0
        )
        message = exc.problems[0].message if exc.problems else exc.message
        raise _located(type(exc), filename, line, message) from None
    return compile_document(doc, filename)


def load_yaml_generator(
    path_or_text: str | Path,
    *,
    filename: str = "",
    trusted: bool = False,
    timeout_s: float = UNTRUSTED_TIMEOUT_S,
    memory_mb: int = UNTRUSTED_MEMORY_MB,
) -> DeclarativeGenerator | SandboxedGenerator:
    """One generator from a ``Path`` or from YAML text.

    ``trusted=False`` (the default, for anything a user uploaded) parses, solves and checks
    the document in a forked worker under time and memory limits and returns a
    :class:`SandboxedGenerator`, whose every evaluation runs in such a worker too; the
    shipped generators load with ``trusted=True``.
    """
    source, name = _read(path_or_text, filename)
    if trusted:
        gen = DeclarativeGenerator(_load_and_compile(source, name))
        _smoke_test(gen)
        return gen
    from quizgen.symbolic.sandbox import run_limited

    warm_up()
    try:
        compiled = run_limited(_compile_untrusted, source, name,
                               timeout_s=timeout_s, memory_mb=memory_mb)
        # a second worker, with its own time limit: one variant of each form
        run_limited(_try_untrusted, compiled, timeout_s=timeout_s * SMOKE_TEST_FACTOR,
                    memory_mb=memory_mb)
    except LimitExceeded as exc:
        if exc.message.startswith(f"{name or '<input>'}:"):
            raise
        raise _located(LimitExceeded, name, 0, f"loading the generator: {exc.message}") from None
    return SandboxedGenerator(compiled, timeout_s=timeout_s, memory_mb=memory_mb)


SMOKE_TEST_FACTOR = 2.0


def _try_untrusted(compiled: CompiledSpec) -> None:
    try:
        _smoke_test(DeclarativeGenerator(compiled))
    except (QuizgenError, MemoryError, RecursionError):
        raise
    except Exception as exc:  # sympy or numeric failure on user input: the file's fault
        raise _located(GenerationError, compiled.file, 0, "the generator cannot be compiled: "
                       f"{type(exc).__name__}: {str(exc)[:200]}") from None


def _compile_untrusted(source: str | bytes, name: str) -> CompiledSpec:
    """In the limited worker: parse, solve and check the document."""
    try:
        compiled = _load_and_compile(source, name)
    except (QuizgenError, MemoryError, RecursionError):
        raise
    except Exception as exc:  # sympy or numeric failure on user input: the file's fault
        raise _located(GenerationError, name, 0, "the generator cannot be compiled: "
                       f"{type(exc).__name__}: {str(exc)[:200]}") from None
    return compiled


def _generate_in_worker(compiled: CompiledSpec, seed: int, indices: tuple[int, ...], form: Form,
                        params: Mapping[str, ParamValue] | None) -> list[Item]:
    try:
        gen = DeclarativeGenerator(compiled)
        return [gen.generate(seed, k, form, params) for k in indices]
    except (QuizgenError, MemoryError, RecursionError):
        raise
    except Exception as exc:  # numeric failure on user input: the generator's fault
        raise GenerationError(f"{compiled.spec.id}: {type(exc).__name__}: {str(exc)[:200]}") \
            from None


def _audit_in_worker(compiled: CompiledSpec, seed: int, index: int, form: Form) -> Audit:
    return DeclarativeGenerator(compiled).audit(seed, index, form)


class SandboxedGenerator(_Described):
    """An uploaded (untrusted) generator.

    Its description (id, title, parameters…) lives in this process; everything that
    evaluates its expressions — compiling them, drawing and solving, distractors, option
    checks, templates — runs in the limited worker (:func:`run_limited`: a forked child with
    CPU and memory limits, killed at its deadline), one worker per call of
    :meth:`generate_many`. A distractor such as ``sin(exp(exp(exp(3))))`` therefore costs
    one worker its time limit, never the server.
    """

    PER_VARIANT_S = 0.02  # added to the worker's time limit for each variant requested

    def __init__(self, compiled: CompiledSpec, *, timeout_s: float = UNTRUSTED_TIMEOUT_S,
                 memory_mb: int = UNTRUSTED_MEMORY_MB) -> None:
        self._describe(compiled)
        self.trusted = False
        self.limits = (timeout_s, memory_mb)

    def _limited(self, fn: Callable[..., Any], *args: Any, n: int = 1) -> Any:
        from quizgen.symbolic.sandbox import run_limited

        timeout_s, memory_mb = self.limits
        return run_limited(fn, *args, timeout_s=timeout_s + self.PER_VARIANT_S * n,
                           memory_mb=memory_mb)

    def generate_many(self, seed: int, indices: Sequence[int], form: Form = "mcq",
                      params: Mapping[str, ParamValue] | None = None) -> list[Item]:
        if form not in self.forms:
            raise GenerationError(f"{self.id} cannot produce form {form!r}; it offers {self.forms}")
        items: list[Item] = self._limited(_generate_in_worker, self.compiled, seed,
                                          tuple(indices), form, dict(params or {}) or None,
                                          n=len(indices))
        return items

    def generate(self, seed: int, index: int = 0, form: Form = "mcq",
                 params: Mapping[str, ParamValue] | None = None) -> Item:
        return self.generate_many(seed, [index], form, params)[0]

    def audit(self, seed: int, index: int = 0, form: Form = "mcq") -> Audit:
        audit: Audit = self._limited(_audit_in_worker, self.compiled, seed, index, form)
        return audit

    def constraints_ok(self, params: Mapping[str, ParamValue]) -> bool:
        ok: bool = self._limited(_constraints_in_worker, self.compiled, dict(params))
        return ok

    def solve(self, params: Mapping[str, ParamValue]) -> Solution:
        solution: Solution = self._limited(_solve_in_worker, self.compiled, dict(params))
        return solution

    def build(self, params: Mapping[str, ParamValue], solution: Solution, form: Form,
              rng: np.random.Generator) -> Item:
        raise GenerationError(f"{self.id}: an uploaded generator builds items only through "
                              "generate()")

    def info(self) -> dict[str, Any]:
        d = super().info()
        d["source"] = "yaml"
        d["model"] = self.compiled.model.name
        d["unknown"] = self.compiled.unknown
        return d


def _constraints_in_worker(compiled: CompiledSpec, params: Mapping[str, ParamValue]) -> bool:
    return DeclarativeGenerator(compiled).constraints_ok(params)


def _solve_in_worker(compiled: CompiledSpec, params: Mapping[str, ParamValue]) -> Solution:
    return DeclarativeGenerator(compiled).solve(params)


_WARM = forksafe.lock()
_warmed = False


def warm_up() -> None:
    """Load one shipped generator in-process, once, before any untrusted one is forked.

    sympy imports its solvers lazily and builds caches on first use; without this every
    forked worker would redo that work (about a second) inside its time limit. Servers may
    call it at start-up.
    """
    global _warmed
    with _WARM:
        if _warmed:
            return
        _warmed = True
        import sympy.physics.units  # noqa: F401 - sympy imports it lazily inside solve()

        files = shipped_files()
        if files:
            gen = DeclarativeGenerator(_load_and_compile(files[0].read_bytes(), files[0].name))
            gen.generate(0, 0, gen.forms[0])


def _smoke_test(gen: DeclarativeGenerator) -> None:
    """Generate one variant of each form now, so a broken file fails at load, not in use."""
    line = gen.compiled.unknown_line or 1
    try:
        for form in gen.forms:
            gen.generate(0, 0, form)
    except QuizgenError as exc:
        if exc.message.startswith(gen.compiled.file + ":"):
            raise
        raise _located(type(exc), gen.compiled.file, line, exc.message) from None


def shipped_files() -> list[Path]:
    return sorted(YAML_DIR.glob("*.yaml"))


def load_yaml_generators() -> list[DeclarativeGenerator]:
    """Every shipped YAML generator (``src/quizgen/generators/yaml/*.yaml``), sorted by id."""
    gens = [_load_trusted(p) for p in shipped_files()]
    ids = [g.id for g in gens]
    dupes = sorted({i for i in ids if ids.count(i) > 1})
    if dupes:
        raise GenerationError(f"duplicate YAML generator ids: {dupes}")
    return sorted(gens, key=lambda g: g.id)


def _load_trusted(path: Path) -> DeclarativeGenerator:
    source, name = _read(path, _display_name(path))
    gen = DeclarativeGenerator(_load_and_compile(source, name))
    _smoke_test(gen)
    return gen


def _display_name(p: Path) -> str:
    parts = p.parts
    if "quizgen" in parts:
        i = len(parts) - 1 - parts[::-1].index("quizgen")
        return "/".join(parts[i:])
    return str(p)


__all__ = [
    "CompiledSpec",
    "DeclarativeGenerator",
    "SandboxedGenerator",
    "GeneratorSpec",
    "compile_document",
    "json_schema",
    "load_yaml_generator",
    "load_yaml_generators",
    "shipped_files",
    "warm_up",
]

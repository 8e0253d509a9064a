"""Templates for Python generator families — the pattern every family module follows.

Three templates, each a :class:`~quizgen.generators.base.Generator`:

* :class:`FormulaGenerator` — numeric answers (``mcq`` or ``numeric`` form). Subclasses
  ``derive(structure)`` sympy expressions once per *structure* (cached, compiled with
  ``quizgen.symbolic.mechanics.compile_expr``): ``"answer"`` plus ``"d:<misconception>"``
  distractor formulas; the answer is dimension-checked against ``answer_unit`` once, when
  the generator is prepared (first use), never per variant. Per variant only compiled
  functions run. Hooks: ``stem``, ``worked``, ``figure``, ``extra_distractors``, ``si_args``.
* :class:`SymbolicChoiceGenerator` — choose the right equation / Lagrangian (``mcq`` only):
  ``choices(params)`` returns the key and catalogue-tagged candidates; options drop any
  candidate equivalent to the key.
* :class:`ConceptChoiceGenerator` — choose the right classification (text options).

To add a generator (e.g. in ``lagrange.py``): subclass one template, set ``id``, ``title``,
``topic``, ``params``, ``answer_unit``/``answer_symbol``; implement ``derive`` (or
``choices``) and ``stem``/``worked``; list the class in the module's ``GENERATORS`` tuple and
add the module to :data:`quizgen.generators.builtin.FAMILY_MODULES`.
"""

from __future__ import annotations

import hashlib
import math
import time
from abc import abstractmethod
from collections.abc import Callable, Hashable, Mapping
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Any

import numpy as np

from quizgen.domain import Figure, Item, NumericAnswer, NumericItem, SingleChoiceItem
from quizgen.errors import GenerationError
from quizgen.generators.base import Audit, Form, Generator, ParamValue, Solution, make_rng
from quizgen.generators.options import (
    NumericCandidate,
    NumericRules,
    OptionSet,
    SymbolicCandidate,
    TextCandidate,
    numeric_options,
    shuffled,
    symbolic_options,
    text_options,
)
from quizgen.generators.solution import Worked, qty

AnyFn = Callable[..., Any]


@dataclass(frozen=True)
class Compiled:
    """A derivation for one structure: sympy expressions and their compiled functions."""

    exprs: Mapping[str, Any]
    funcs: Mapping[str, AnyFn]
    args: tuple[str, ...]
    seconds: float = 0.0
    problems: tuple[str, ...] = ()


@lru_cache(maxsize=1024)
def unit_tex(unit: str) -> str:
    """``m/s^2`` → ``\\mathrm{m/s^{2}}`` (for parameters quoted in stems)."""
    if not unit:
        return ""
    out: list[str] = []
    i = 0
    while i < len(unit):
        ch = unit[i]
        if ch == "^":
            j = i + 1
            while j < len(unit) and (unit[j].isdigit() or unit[j] == "-"):
                j += 1
            out.append("^{" + unit[i + 1 : j] + "}")
            i = j
            continue
        out.append("\\," if ch == " " else ch)
        i += 1
    return "\\mathrm{" + "".join(out) + "}"


@lru_cache(maxsize=65536)
def _show(value: float, unit: str, decimals: int) -> str:
    text = f"{value:.{decimals}f}"
    return f"{text}\\ {unit_tex(unit)}" if unit else text


def integer_figures(x: float) -> int:
    """Significant figures that show a count as an integer (9, not 9.00; 33, not 33.0)."""
    return max(1, len(str(abs(round(x)))))


def key_value(x: float) -> float:
    """The stored answer: 12 significant digits, so ulp-level libm differences never show."""
    return float(f"{x:.12g}")


class PhysicsGenerator(Generator):
    """Shared plumbing: option-set exposure for :meth:`audit`, parameter display."""

    answer_symbol: str = "x"
    with_figure: bool = False
    #: Feedback per misconception, written for this generator's question (a candidate's own
    #: feedback wins; the catalogue's generic text is the last resort).
    feedback: Mapping[str, str] = {}

    def option_feedback(self, params: Mapping[str, ParamValue]) -> Mapping[str, str]:
        """Feedback per misconception for this variant (default: :attr:`feedback`)."""
        return self.feedback

    def _fill_feedback(self, params: Mapping[str, ParamValue], cands: list[Any]) -> list[Any]:
        table = self.option_feedback(params)
        if not table:
            return cands
        return [c if c.feedback or c.misconception not in table
                else replace(c, feedback=table[c.misconception]) for c in cands]

    @abstractmethod
    def _build(
        self, params: Mapping[str, ParamValue], solution: Solution, form: Form,
        rng: np.random.Generator,
    ) -> tuple[Item, OptionSet | None]:
        """Provided by each generator family."""

    def build(
        self, params: Mapping[str, ParamValue], solution: Solution, form: Form,
        rng: np.random.Generator,
    ) -> Item:
        return self._build(params, solution, form, rng)[0]

    def prepare(self) -> tuple[str, ...]:
        """Derive and self-check once; returns any problems (e.g. a failed dimension check)."""
        return ()

    def option_rng(self, rng: np.random.Generator) -> np.random.Generator:
        """A stream for option order and key slot, keyed by this generator's id as well.

        Without it, generators that consume the same number of parameter draws would put the
        key in the same slot for the same seed (a paper built from one seed would read
        "c, c, c…"). Still uniform and deterministic: one raw draw mixed with a hash of the
        generator's :attr:`identity` (its first published id, so a rename keeps the order).
        """
        salt = self.__dict__.get("_salt")
        if salt is None:
            salt = int(hashlib.sha256(self.identity.encode()).hexdigest()[:16], 16)
            self.__dict__["_salt"] = salt
        raw = int(rng.bit_generator.random_raw())
        return np.random.Generator(np.random.PCG64(np.random.SeedSequence([raw, salt])))

    def audit(self, seed: int, index: int = 0, form: Form = "mcq") -> Audit:
        rng = make_rng(seed, index)
        chosen = self.sample(rng)
        solution = self.solve(chosen)
        _, oset = self._build(chosen, solution, form, rng)
        item = self.generate(seed, index, form)
        answer = solution.answer if isinstance(solution.answer, float) else None
        return Audit(item=item, option_set=oset, answer=answer, problems=self.prepare())

    def show(self, params: Mapping[str, ParamValue], name: str) -> str:
        """A parameter as LaTeX with its unit, at its declared display precision."""
        v = params[name]
        if isinstance(v, str):
            return v
        by_name = self.__dict__.get("_param_by_name")
        if by_name is None:
            by_name = {q.name: (q.unit, q.display_decimals) for q in self.params}
            self.__dict__["_param_by_name"] = by_name
        unit, decimals = by_name[name]
        return _show(float(v), unit, decimals)

    def given(self, params: Mapping[str, ParamValue], name: str) -> str:
        """A parameter's number as the stem prints it, without its unit (for substitutions)."""
        v = params[name]
        if isinstance(v, str):
            return v
        decimals = next(q.display_decimals for q in self.params if q.name == name)
        return _show(float(v), "", decimals)

    def _meta(self) -> dict[str, Any]:
        return {
            "topic": self.topic,
            "tags": list(self.tags),
            "difficulty": self.difficulty,
            "bloom": self.bloom,
        }


class FormulaGenerator(PhysicsGenerator):
    """A numeric question whose answer and distractors are compiled sympy formulas."""

    symbol_units: Mapping[str, str] = {}
    sig: int = 3
    tol_rel: float = 0.01
    rules: NumericRules = NumericRules()

    def __init__(self) -> None:
        self._compiled: dict[Hashable, Compiled] = {}

    # -- hooks -----------------------------------------------------------------------------
    def structure(self, params: Mapping[str, ParamValue]) -> Hashable:
        """What changes the derivation (default: nothing, one derivation per generator)."""
        return None

    @abstractmethod
    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        """Sympy expressions (``answer``, ``d:<misconception>``, others) and argument names."""

    def si_args(self, params: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        """Argument values in SI (default: the parameters of the same names, as floats)."""
        return tuple(float(params[a]) for a in args)

    def extra_distractors(
        self, params: Mapping[str, ParamValue], values: Mapping[str, float]
    ) -> list[NumericCandidate]:
        return []

    @abstractmethod
    def stem(self, params: Mapping[str, ParamValue], values: Mapping[str, float]) -> str:
        """Provided by each generator family."""

    @abstractmethod
    def worked(self, params: Mapping[str, ParamValue], values: Mapping[str, float]) -> Worked:
        """Provided by each generator family."""

    def figure(self, params: Mapping[str, ParamValue]) -> Figure | None:
        return None

    # -- machinery -------------------------------------------------------------------------
    def compiled(self, structure: Hashable = None) -> Compiled:
        c = self._compiled.get(structure)
        if c is None:
            c = self._compile(structure)
            self._compiled[structure] = c
        return c

    def _compile(self, structure: Hashable) -> Compiled:
        from quizgen.symbolic.mechanics import compile_expr

        t0 = time.perf_counter()
        exprs, args = self.derive(structure)
        if "answer" not in exprs:
            raise GenerationError(f"{self.id}: derive() gave no 'answer'")
        funcs: dict[str, AnyFn] = {}
        for name, e in exprs.items():
            funcs[name] = compile_expr(e, args, backend="math")
        problems = self._check_dimension(exprs["answer"], structure)
        return Compiled(exprs, funcs, args, time.perf_counter() - t0, problems)

    def _check_dimension(self, expr: Any, structure: Hashable) -> tuple[str, ...]:
        if not self.symbol_units:
            return ()
        from quizgen.symbolic.units import check_dimension

        units = {str(k): v for k, v in self.symbol_units.items()}
        try:
            check_dimension(expr, units, self.answer_unit, context=f"{self.id} answer")
        except Exception as exc:  # a wrong dimension is reported by `generators check`
            return (f"dimension check failed for {structure!r}: {exc}",)
        return ()

    def option_rules(self) -> NumericRules:
        """``rules`` with the item's own precision and tolerance (``sig``, ``tol_rel``)."""
        r = self.__dict__.get("_option_rules")
        if r is None:
            r = replace(self.rules, sig=self.sig, tol_rel=self.tol_rel)
            self.__dict__["_option_rules"] = r
        return r

    def structures(self) -> tuple[Hashable, ...]:
        """Every structure this generator can take (compiled and checked by :meth:`prepare`)."""
        return (None,)

    def prepare(self) -> tuple[str, ...]:
        out: list[str] = []
        for s in self.structures():
            out.extend(self.compiled(s).problems)
        return tuple(out)

    def evaluate(self, params: Mapping[str, ParamValue]) -> dict[str, float]:
        c = self.compiled(self.structure(params))
        args = self.si_args(params, c.args)
        out: dict[str, float] = {}
        for name, f in c.funcs.items():
            try:
                out[name] = float(f(*args))
            except (ValueError, ZeroDivisionError, OverflowError, TypeError):
                out[name] = math.nan  # e.g. a distractor formula outside its domain
        return out

    def solve(self, params: Mapping[str, ParamValue]) -> Solution:
        values = self.evaluate(params)
        answer = values["answer"]
        if not math.isfinite(answer):
            raise GenerationError(f"{self.id}: non-finite answer for {dict(params)}")
        return Solution(answer=answer, unit=self.answer_unit, values=values)

    def candidates(
        self, params: Mapping[str, ParamValue], values: Mapping[str, float]
    ) -> list[NumericCandidate]:
        out = [
            NumericCandidate(v, name[2:]) for name, v in values.items() if name.startswith("d:")
        ]
        return self._fill_feedback(params, out + self.extra_distractors(params, values))

    def _build(
        self, params: Mapping[str, ParamValue], solution: Solution, form: Form,
        rng: np.random.Generator,
    ) -> tuple[Item, OptionSet | None]:
        values = solution.values
        key = float(solution.answer)
        stem = self.stem(params, values)
        worked = self.worked(params, values).render()
        fig = self.figure(params) if self.with_figure else None
        rules = self.option_rules()
        if form == "numeric":
            answer = NumericAnswer(
                value=key_value(key), tolerance_rel=self.tol_rel, unit=self.answer_unit,
                sig_figs=integer_figures(key) if rules.integer else self.sig,
            )
            item: Item = NumericItem(stem=stem, answer=answer, explanation=worked, figure=fig,
                                     **self._meta())
            return item, None
        shown = (qty(key, self.answer_unit, integer_figures(key)) if rules.integer
                 else qty(key, self.answer_unit, rules.sig))
        oset = numeric_options(
            key, self.candidates(params, values), self.answer_unit, self.option_rng(rng),
            rules=rules, key_feedback=f"Correct: ${self.answer_symbol} = {shown}$.",
        )
        item = SingleChoiceItem(stem=stem, options=oset.options, explanation=worked, figure=fig,
                                **self._meta())
        return item, oset


class SymbolicChoiceGenerator(PhysicsGenerator):
    """Choose the right equation / expression; distractors are transformed key expressions."""

    forms: tuple[Form, ...] = ("mcq",)
    bloom = "understand"

    def equation_variables(self, params: Mapping[str, ParamValue]) -> tuple[str, ...] | None:
        """For equation options (``expr = 0``): the dynamical variables (see ``equivalent_equations``)."""
        return None

    @abstractmethod
    def choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        """Provided by each generator family."""

    @abstractmethod
    def stem(self, params: Mapping[str, ParamValue]) -> str:
        """Provided by each generator family."""

    @abstractmethod
    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        """Provided by each generator family."""

    def figure(self, params: Mapping[str, ParamValue]) -> Figure | None:
        return None

    def choice_key(self, params: Mapping[str, ParamValue]) -> Hashable:
        """When ``choices`` depends only on this key, results are cached (None: no caching)."""
        return None

    def solve(self, params: Mapping[str, ParamValue]) -> Solution:
        ck = self.choice_key(params)
        cache: dict[Hashable, Any] = self.__dict__.setdefault("_choice_cache", {})
        if ck is not None and ck in cache:
            key, cands = cache[ck]
        else:
            key, cands = self.choices(params)
            if ck is not None:
                cache[ck] = (key, tuple(cands))
        return Solution(answer=key.expr, values={"key": key, "candidates": list(cands)})

    def _build(
        self, params: Mapping[str, ParamValue], solution: Solution, form: Form,
        rng: np.random.Generator,
    ) -> tuple[Item, OptionSet | None]:
        key: SymbolicCandidate = solution.values["key"]
        rng = self.option_rng(rng)
        # shuffle first so every catalogue distractor appears across variants
        cands = shuffled(rng, self._fill_feedback(params, solution.values["candidates"]))
        oset = symbolic_options(key, cands, rng,
                                variables=self.equation_variables(params),
                                key_feedback="Correct.")
        fig = self.figure(params) if self.with_figure else None
        item = SingleChoiceItem(stem=self.stem(params), options=oset.options,
                                explanation=self.worked(params).render(), figure=fig,
                                **self._meta())
        return item, oset


class ConceptChoiceGenerator(PhysicsGenerator):
    """Choose the right classification or statement among text options."""

    forms: tuple[Form, ...] = ("mcq",)
    bloom = "understand"

    @abstractmethod
    def choices(self, params: Mapping[str, ParamValue]) -> tuple[str, list[TextCandidate]]:
        """Provided by each generator family."""

    @abstractmethod
    def stem(self, params: Mapping[str, ParamValue]) -> str:
        """Provided by each generator family."""

    @abstractmethod
    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        """Provided by each generator family."""

    def solve(self, params: Mapping[str, ParamValue]) -> Solution:
        key, cands = self.choices(params)
        return Solution(answer=key, values={"candidates": cands})

    def _build(
        self, params: Mapping[str, ParamValue], solution: Solution, form: Form,
        rng: np.random.Generator,
    ) -> tuple[Item, OptionSet | None]:
        rng = self.option_rng(rng)
        cands = shuffled(rng, self._fill_feedback(params, solution.values["candidates"]))
        oset = text_options(str(solution.answer), cands, rng,
                            key_feedback="Correct.")
        item = SingleChoiceItem(stem=self.stem(params), options=oset.options,
                                explanation=self.worked(params).render(), **self._meta())
        return item, oset


@dataclass
class Timing:
    """Cold derivation time per generator (filled by :func:`cold_derivation_seconds`)."""

    seconds: dict[str, float] = field(default_factory=dict)


def cold_derivation_seconds(gen: Generator, seed: int = 0) -> float:
    """Time of the first variant's derivation work (after clearing the generator's caches)."""
    if isinstance(gen, FormulaGenerator):
        gen._compiled.clear()
    t0 = time.perf_counter()
    gen.generate(seed, 0, gen.forms[0])
    return time.perf_counter() - t0

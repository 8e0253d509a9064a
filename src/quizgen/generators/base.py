"""The generator protocol: declared parameters → ``sample(rng)`` → ``solve`` → ``build`` → item.

Determinism: (generator id, version, seed, index, form) gives the same item on every machine
and numpy 2.x version, because

* the random stream is ``PCG64(SeedSequence([seed, index]))`` — both algorithms are frozen
  by numpy's stability policy — and
* parameters are drawn only through :func:`draw_index`, which consumes the bit generator's
  raw 64-bit integers (``random_raw``), never distribution methods whose streams may change;
  each parameter takes a value on its declared grid (low + k·step, or one of its choices).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Literal

import numpy as np

from quizgen.domain import Item, Variant, canonical_json, derive_id
from quizgen.errors import GenerationError

Form = Literal["mcq", "numeric"]
ParamValue = float | int | str
Params = dict[str, ParamValue]

MAX_CONSTRAINT_RETRIES = 200


def make_rng(seed: int, index: int = 0) -> np.random.Generator:
    """The random stream of variant ``index`` of a request with ``seed``."""
    if seed < 0 or index < 0:
        raise GenerationError("seed and index must be non-negative integers")
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, index])))


def draw_index(rng: np.random.Generator, n: int) -> int:
    """A uniform integer in ``[0, n)`` from raw 64-bit draws (rejection sampling, no bias)."""
    if n <= 0:
        raise GenerationError("cannot draw from an empty grid")
    if n == 1:
        return 0
    limit = (2**64 // n) * n
    while True:
        raw = int(rng.bit_generator.random_raw())
        if raw < limit:
            return raw % n


@dataclass(frozen=True)
class Param:
    """A declared input: a value on the grid ``low, low+step, …, high`` or one of ``choices``."""

    name: str
    unit: str = ""
    low: float | None = None
    high: float | None = None
    step: float | None = None
    choices: tuple[ParamValue, ...] = ()
    symbol: str = ""  # LaTeX, e.g. "m_1"
    description: str = ""
    decimals: int | None = None  # display precision; defaults from step

    def __post_init__(self) -> None:
        if self.choices:
            return
        if self.low is None or self.high is None or self.step is None:
            raise GenerationError(f"parameter {self.name}: give low, high and step, or choices")
        if self.step <= 0 or self.high < self.low:
            raise GenerationError(f"parameter {self.name}: need step > 0 and high >= low")

    @cached_property
    def size(self) -> int:
        if self.choices:
            return len(self.choices)
        assert self.low is not None and self.high is not None and self.step is not None
        return int(math.floor((self.high - self.low) / self.step + 1e-9)) + 1

    @cached_property
    def display_decimals(self) -> int:
        if self.decimals is not None:
            return self.decimals

        def places(x: float) -> int:
            text = f"{x:.10f}".rstrip("0")
            return len(text.split(".")[1]) if "." in text else 0

        if self.step is None:  # choices: as many places as the most precise numeric choice
            nums = [c for c in self.choices if isinstance(c, float)]
            return max((places(c) for c in nums), default=0)
        return places(self.step)

    def value_at(self, k: int) -> ParamValue:
        if self.choices:
            return self.choices[k]
        assert self.low is not None and self.step is not None
        return round(self.low + k * self.step, self.display_decimals + 6)

    def draw(self, rng: np.random.Generator) -> ParamValue:
        return self.value_at(draw_index(rng, self.size))

    def info(self) -> dict[str, Any]:
        d: dict[str, Any] = {"name": self.name, "unit": self.unit, "symbol": self.symbol}
        if self.choices:
            d["choices"] = list(self.choices)
        else:
            d.update(low=self.low, high=self.high, step=self.step)
        if self.description:
            d["description"] = self.description
        return d


@dataclass(frozen=True)
class Solution:
    """What ``solve`` found: the answer, every intermediate value, and the derivation steps."""

    answer: Any  # a float for numeric answers, a sympy expression / str for symbolic ones
    unit: str = ""
    values: Mapping[str, Any] = field(default_factory=dict)
    steps: Sequence[str] = ()  # LaTeX/Markdown lines of the worked solution


@dataclass(frozen=True)
class Audit:
    """One variant with what the stress check needs beyond the item itself.

    ``option_set`` is a :class:`quizgen.generators.options.OptionSet` for MCQs built through
    :mod:`~quizgen.generators.options` (None when the generator does not expose it);
    ``answer`` is the numeric key (None for symbolic or concept questions);
    ``problems`` lists any failed self-check (dimension check, bounds).
    """

    item: Item
    option_set: Any = None
    answer: float | None = None
    problems: tuple[str, ...] = ()


STANDARD_GRAVITY = 9.81  # m/s²: the g of every built-in generator (a paper quotes it: {{const:g}})


class Generator(ABC):
    """A question family. Subclasses declare ``id``, ``version``, ``title``, ``topic``, ``params``."""

    id: str = ""
    version: str = "1"
    title: str = ""
    topic: str = ""
    params: tuple[Param, ...] = ()
    forms: tuple[Form, ...] = ("mcq", "numeric")
    answer_unit: str = ""
    difficulty: int = 2
    bloom: str = "apply"
    tags: tuple[str, ...] = ()
    #: Former ids, oldest first; the registry resolves them to this generator. The first one is
    #: the id it was published under: variant ids, item ids and the option order derive from
    #: :attr:`identity`, so a rename never changes an item stored, exported or in an LMS.
    aliases: tuple[str, ...] = ()

    @property
    def identity(self) -> str:
        """The id the generator was first published under (its first alias, else its id)."""
        return self.aliases[0] if self.aliases else self.id

    # -- hooks -------------------------------------------------------------------------------
    def constants(self, params: Mapping[str, ParamValue]) -> dict[str, float]:
        """Physical constants a variant's answer uses, by symbol, so that a paper's
        instructions can quote the same value (``{{const:g}}``). Default: ``g`` when it is a
        parameter, or the standard ``g`` when the generator's formulas have the symbol."""
        if "g" in params:
            return {"g": float(params["g"])}
        if "g" in getattr(self, "symbol_units", {}):
            return {"g": STANDARD_GRAVITY}
        return {}

    def constraints_ok(self, params: Mapping[str, ParamValue]) -> bool:
        """Relations between parameters (e.g. m1 > m2). Default: none."""
        return True

    def sample(self, rng: np.random.Generator) -> Params:
        for _ in range(MAX_CONSTRAINT_RETRIES):
            values: Params = {p.name: p.draw(rng) for p in self.params}
            if self.constraints_ok(values):
                return values
        raise GenerationError(f"{self.id}: no parameter set satisfied the constraints")

    @abstractmethod
    def solve(self, params: Mapping[str, ParamValue]) -> Solution:
        """Compute the answer (via the symbolic core) from the parameters."""

    @abstractmethod
    def build(
        self,
        params: Mapping[str, ParamValue],
        solution: Solution,
        form: Form,
        rng: np.random.Generator,
    ) -> Item:
        """Make the item: stem, options (for MCQ), answer, explanation, figure."""

    # -- driver ------------------------------------------------------------------------------
    def generate(
        self,
        seed: int,
        index: int = 0,
        form: Form = "mcq",
        params: Mapping[str, ParamValue] | None = None,
    ) -> Item:
        """One variant: deterministic in (id, version, seed, index, form[, params])."""
        if form not in self.forms:
            raise GenerationError(f"{self.id} cannot produce form {form!r}; it offers {self.forms}")
        rng = make_rng(seed, index)
        chosen = self.sample(rng)
        if params:
            chosen = self.override(chosen, params)
        solution = self.solve(chosen)
        item = self.build(chosen, solution, form, rng)
        variant = Variant(
            generator=self.id,
            version=self.version,
            seed=seed,
            index=index,
            form=form,
            params=dict(chosen),
            variant_id=variant_id(self.identity, self.version, chosen, form),
        )
        item = item.model_copy(update={"variant": variant, "topic": item.topic or self.topic})
        data = item.model_dump(mode="json", exclude_defaults=True)
        data["type"] = item.type
        data["variant"] = {**variant.model_dump(mode="json"), "generator": self.identity}
        return item.model_copy(update={"id": item.id or derive_id(data)})

    def generate_many(self, seed: int, indices: Sequence[int], form: Form = "mcq",
                      params: Mapping[str, ParamValue] | None = None) -> list[Item]:
        """Variants ``indices`` of ``seed`` (one call: an uploaded generator runs them all in
        one limited worker)."""
        return [self.generate(seed, k, form, params) for k in indices]

    def audit(self, seed: int, index: int = 0, form: Form = "mcq") -> Audit:
        """Generate a variant for QA; subclasses may expose option sets and answers too."""
        return Audit(item=self.generate(seed, index, form))

    def override(self, chosen: Params, given: Mapping[str, ParamValue]) -> Params:
        """Replace drawn values with caller-given ones, checked against the declared grid."""
        by_name = {p.name: p for p in self.params}
        out = dict(chosen)
        for name, value in given.items():
            if name not in by_name:
                raise GenerationError(f"{self.id}: unknown parameter {name!r}")
            p = by_name[name]
            if p.choices:
                if value not in p.choices:
                    raise GenerationError(f"{self.id}: {name} must be one of {list(p.choices)}")
            else:
                assert p.low is not None and p.high is not None
                if not isinstance(value, int | float) or not (p.low <= float(value) <= p.high):
                    raise GenerationError(f"{self.id}: {name} must be in [{p.low}, {p.high}]")
                value = round(float(value), p.display_decimals + 6)
            out[name] = value
        if not self.constraints_ok(out):
            raise GenerationError(f"{self.id}: the given parameters break its constraints")
        return out

    def info(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "aliases": list(self.aliases),
            "version": self.version,
            "title": self.title,
            "topic": self.topic,
            "forms": list(self.forms),
            "answer_unit": self.answer_unit,
            "params": [p.info() for p in self.params],
        }


def variant_id(generator: str, version: str, params: Mapping[str, ParamValue], form: str) -> str:
    """Content hash of a variant: same generator, version, rounded params and form → same id."""
    import hashlib

    body = canonical_json({"g": generator, "v": version, "p": dict(params), "f": form})
    return "v-" + hashlib.sha256(body.encode()).hexdigest()[:16]

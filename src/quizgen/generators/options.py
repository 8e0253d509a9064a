"""MCQ option assembly with validity guaranteed for every variant (shared by Python and YAML generators).

Public API
----------
* :class:`NumericRules` — display precision, tolerance, minimum gap, physical bounds.
* :func:`numeric_options(key, candidates, unit, rng, rules=..., n_options=4)` → :class:`OptionSet`
  — keeps the valid catalogue candidates, fills up with documented ``near-miss`` values,
  places the key in a uniformly drawn slot (``draw_index``).
* :func:`symbolic_options(key, candidates, rng, n_options=4, variables=None)` → :class:`OptionSet`
  — drops candidates equivalent to the key or to each other (``quizgen.symbolic.equivalence``).
* :func:`text_options(key, candidates, rng, n_options=4)` → :class:`OptionSet` (concept choices).
* :func:`shuffled(rng, items)` — deterministic shuffle of candidates (``draw_index``).
* :func:`validate_numeric_set(values, key_index, rules)` / :func:`validate_option_set(oset)` →
  list of problems (empty when valid); ``quizgen generators check`` calls these.

Every function raises :class:`~quizgen.errors.GenerationError` when no valid set exists.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from itertools import chain
from typing import Any, Literal

import numpy as np

from quizgen.domain import Option
from quizgen.errors import GenerationError
from quizgen.generators.base import draw_index
from quizgen.generators.distractors import CATALOGUE, NEAR_MISS_FACTORS

OptionKind = Literal["numeric", "symbolic", "text"]


@dataclass(frozen=True)
class NumericCandidate:
    value: float
    misconception: str
    feedback: str = ""  # overrides the catalogue's feedback when given


@dataclass(frozen=True)
class SymbolicCandidate:
    """A LaTeX option with the sympy object it shows (``expr`` None: compare text only)."""

    tex: str
    expr: Any
    misconception: str = ""
    feedback: str = ""


@dataclass(frozen=True)
class TextCandidate:
    text: str
    misconception: str = ""
    feedback: str = ""


@dataclass(frozen=True)
class NumericRules:
    """What makes a numeric option set valid for one item."""

    sig: int = 3
    tol_rel: float = 0.01  # the item's accepted relative tolerance
    tol_abs: float = 0.0
    min_gap: float = 0.02  # every pair of options differs by >= 2 % (relative)
    lower: float | None = 0.0  # physics forbids values below (exclusive when strict_lower)
    strict_lower: bool = True
    upper: float | None = None
    integer: bool = False  # counts (degrees of freedom): options are integers

    def tolerance(self, key: float) -> float:
        return max(self.tol_abs, self.tol_rel * abs(key))

    def in_bounds(self, v: float) -> bool:
        if not math.isfinite(v):
            return False
        if self.lower is not None and (v < self.lower or (self.strict_lower and v <= self.lower)):
            return False
        return not (self.upper is not None and v > self.upper)


@dataclass(frozen=True)
class OptionSet:
    """The assembled options, the key's slot and (for numeric sets) the displayed values."""

    options: list[Option]
    key_index: int
    kind: OptionKind
    values: tuple[float, ...] = ()
    rules: NumericRules | None = None
    misconceptions: tuple[str, ...] = field(default=())


def shuffled(rng: np.random.Generator, items: Sequence[Any]) -> list[Any]:
    """A Fisher–Yates shuffle driven by :func:`draw_index` (stable across numpy versions)."""
    out = list(items)
    for i in range(len(out) - 1, 0, -1):
        j = draw_index(rng, i + 1)
        out[i], out[j] = out[j], out[i]
    return out


# -- formatting (cached: the same displayed values recur across variants) ----------------------


@lru_cache(maxsize=65536)
def _display(value: float, unit: str, sig: int, integer: bool) -> tuple[float, str]:
    from quizgen.symbolic.numeric import latex_quantity, round_sig

    if integer:
        n = round(value)
        text = f"{n}" if not unit else f"{n}\\ \\mathrm{{{unit}}}"
        return float(n), f"${text}$"
    shown = float(round_sig(value, sig))
    return shown, f"${latex_quantity(shown, unit, sig)}$"


def rel_gap(a: float, b: float) -> float:
    """|a − b| / max(|a|, |b|) (0 when both are 0)."""
    scale = max(abs(a), abs(b))
    return abs(a - b) / scale if scale else 0.0


def _feedback(name: str, custom: str) -> str:
    if custom:
        return custom
    entry = CATALOGUE.get(name)
    return entry.feedback_template if entry else ""


def _place(
    rng: np.random.Generator, key: Option, wrong: list[Option], n_options: int
) -> tuple[list[Option], int]:
    slot = draw_index(rng, n_options)
    return wrong[:slot] + [key] + wrong[slot:], slot


def _wrong(text: str, misconception: str, feedback: str) -> Option:
    return Option.model_construct(
        text=text,
        correct=False,
        fraction=None,
        feedback=_feedback(misconception, feedback),
        misconception=misconception or None,
        fixed_position=False,
    )


def _key_option(text: str, feedback: str) -> Option:
    return Option.model_construct(
        text=text,
        correct=True,
        fraction=None,
        feedback=feedback,
        misconception=None,
        fixed_position=False,
    )


# -- numeric -----------------------------------------------------------------------------------


def _near_miss(key: float, rules: NumericRules) -> Iterator[NumericCandidate]:
    """The documented fallback ladder, produced lazily (usually never reached)."""
    if rules.integer:
        for step in (1, -1, 2, -2, 3, -3, 4, 5, 6):
            yield NumericCandidate(float(round(key) + step), "near-miss",
                                   f"This count is off by {abs(step)}: recount the coordinates "
                                   "and the constraints one by one.")
        return
    for f in NEAR_MISS_FACTORS:
        yield NumericCandidate(key * f, "near-miss")


def numeric_options(
    key: float,
    candidates: Sequence[NumericCandidate],
    unit: str,
    rng: np.random.Generator,
    rules: NumericRules = NumericRules(),  # noqa: B008 - frozen dataclass, safe default
    n_options: int = 4,
    key_feedback: str = "",
) -> OptionSet:
    """Key plus ``n_options − 1`` valid wrong values, each shown at ``rules.sig`` figures."""
    if not math.isfinite(key):
        raise GenerationError(f"the key {key!r} is not finite")
    key_shown, key_text = _display(float(key), unit, rules.sig, rules.integer)
    if not rules.in_bounds(key_shown):
        raise GenerationError(f"the key {key_shown!r} lies outside the physical bounds")
    tol = rules.tolerance(key_shown)
    shown: list[float] = [key_shown]
    texts: set[str] = {key_text}
    wrong: list[Option] = []
    names: list[str] = []
    for cand in chain(candidates, _near_miss(key, rules)):
        if len(wrong) == n_options - 1:
            break
        v = cand.value
        if not isinstance(v, float | int) or not math.isfinite(v):
            continue
        v_shown, text = _display(float(v), unit, rules.sig, rules.integer)
        if not rules.in_bounds(v_shown) or text in texts:
            continue
        if abs(v_shown - key_shown) <= tol:
            continue
        if rules.integer:
            if any(v_shown == s for s in shown):
                continue
        elif any(rel_gap(v_shown, s) < rules.min_gap for s in shown):
            continue
        shown.append(v_shown)
        texts.add(text)
        names.append(cand.misconception)
        wrong.append(_wrong(text, cand.misconception, cand.feedback))
    if len(wrong) < n_options - 1:
        raise GenerationError(f"cannot build {n_options} valid options around the key {key_text}")
    options, slot = _place(rng, _key_option(key_text, key_feedback), wrong, n_options)
    values = tuple(shown[1:slot + 1]) + (key_shown,) + tuple(shown[slot + 1:])
    return OptionSet(options, slot, "numeric", values, rules, tuple(names))


def validate_numeric_set(values: Sequence[float], key_index: int, rules: NumericRules) -> list[str]:
    """Problems with a numeric option set (empty list: valid)."""
    problems: list[str] = []
    key = values[key_index]
    tol = rules.tolerance(key)
    for i, v in enumerate(values):
        if not rules.in_bounds(v):
            problems.append(f"option {i} = {v!r} is outside the physical bounds")
        if i != key_index and abs(v - key) <= tol:
            problems.append(f"option {i} = {v!r} lies within the tolerance of the key {key!r}")
        for j in range(i):
            if rules.integer:
                if values[j] == v:
                    problems.append(f"options {j} and {i} are equal")
            elif rel_gap(values[j], v) < rules.min_gap:
                problems.append(f"options {j} and {i} differ by less than {rules.min_gap:.0%}")
    return problems


# -- symbolic ----------------------------------------------------------------------------------


@lru_cache(maxsize=4096)
def _equivalent(a: Any, b: Any, variables: tuple[str, ...] | None) -> bool:
    from quizgen.symbolic.equivalence import equivalent, equivalent_equations

    if variables is None:
        return bool(equivalent(a, b))
    return bool(equivalent_equations(a, b, variables=variables))


def symbolic_options(
    key: SymbolicCandidate,
    candidates: Sequence[SymbolicCandidate],
    rng: np.random.Generator,
    n_options: int = 4,
    variables: tuple[str, ...] | None = None,
    key_feedback: str = "",
) -> OptionSet:
    """Key plus valid symbolic distractors.

    With ``variables`` (e.g. ``("theta", "thetadot", "thetaddot")``) options are equations
    ``expr = 0`` and two are the same when they differ by a factor free of those variables.
    """
    kept: list[SymbolicCandidate] = [key]
    wrong: list[Option] = []
    names: list[str] = []
    for cand in candidates:
        if len(wrong) == n_options - 1:
            break
        text = f"${cand.tex}$"
        if any(text == f"${k.tex}$" for k in kept):
            continue
        if cand.expr is not None and any(
            k.expr is not None and _equivalent(cand.expr, k.expr, variables) for k in kept
        ):
            continue
        kept.append(cand)
        names.append(cand.misconception)
        wrong.append(_wrong(text, cand.misconception, cand.feedback))
    if len(wrong) < n_options - 1:
        raise GenerationError("not enough non-equivalent symbolic distractors")
    options, slot = _place(rng, _key_option(f"${key.tex}$", key_feedback), wrong, n_options)
    return OptionSet(options, slot, "symbolic", (), None, tuple(names))


def text_options(
    key: str,
    candidates: Sequence[TextCandidate],
    rng: np.random.Generator,
    n_options: int = 4,
    key_feedback: str = "",
) -> OptionSet:
    """Key plus distinct text distractors (concept questions)."""
    seen = {" ".join(key.split())}
    wrong: list[Option] = []
    names: list[str] = []
    for cand in candidates:
        if len(wrong) == n_options - 1:
            break
        norm = " ".join(cand.text.split())
        if norm in seen:
            continue
        seen.add(norm)
        names.append(cand.misconception)
        wrong.append(_wrong(cand.text, cand.misconception, cand.feedback))
    if len(wrong) < n_options - 1:
        raise GenerationError("not enough distinct text distractors")
    options, slot = _place(rng, _key_option(key, key_feedback), wrong, n_options)
    return OptionSet(options, slot, "text", (), None, tuple(names))


def validate_option_set(oset: OptionSet) -> list[str]:
    """Every rule the option set must satisfy, re-checked independently of how it was built."""
    problems: list[str] = []
    texts = [" ".join(o.text.split()) for o in oset.options]
    if len(set(texts)) != len(texts):
        problems.append("duplicate option texts")
    correct = [i for i, o in enumerate(oset.options) if o.correct]
    if correct != [oset.key_index]:
        problems.append(f"correct options {correct} != key slot {oset.key_index}")
    for o in oset.options:
        if not o.correct and (not o.misconception or o.misconception not in CATALOGUE):
            problems.append(f"wrong option {o.text!r} has no catalogue misconception")
    if oset.kind == "numeric" and oset.rules is not None:
        problems.extend(validate_numeric_set(oset.values, oset.key_index, oset.rules))
    return problems

"""Stress QA for generators: the checks behind ``quizgen generators check`` and the stress test.

For every seed and form: the item validates as the domain model, carries its variant record,
has a finite in-bounds answer, passes the generator's self-checks (dimension check), and —
for MCQs — has a valid option set (:func:`~quizgen.generators.options.validate_option_set`).
Over all seeds the key's slot must be uniform (χ² test, failing at p < 0.001).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from quizgen.domain import NumericItem, SingleChoiceItem, parse_item
from quizgen.generators.base import Form, Generator
from quizgen.generators.distractors import CATALOGUE
from quizgen.generators.options import OptionSet, validate_option_set

CHI2_P_MIN = 0.001
MAX_REPORTED = 10


@dataclass
class CheckResult:
    generator: str
    form: str
    seeds: int
    failures: list[str] = field(default_factory=list)
    failed_seeds: int = 0
    key_counts: list[int] = field(default_factory=list)
    chi2_p: float | None = None
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return self.failed_seeds == 0 and not self.failures

    def as_dict(self) -> dict[str, Any]:
        return {
            "generator": self.generator,
            "form": self.form,
            "seeds": self.seeds,
            "ok": self.ok,
            "failed_seeds": self.failed_seeds,
            "failures": self.failures[:MAX_REPORTED],
            "key_counts": self.key_counts,
            "chi2_p": self.chi2_p,
            "seconds": round(self.seconds, 3),
            "items_per_second": round(self.seeds / self.seconds, 1) if self.seconds else None,
        }


def chi2_uniform_p(counts: Sequence[int]) -> float:
    """p-value of the χ² goodness-of-fit test against a uniform key position."""
    from scipy.stats import chisquare

    if len(counts) < 2 or sum(counts) == 0:
        return 1.0
    return float(chisquare(list(counts)).pvalue)


def _bounds_problem(gen: Generator, answer: float) -> str | None:
    rules = gen.option_rules() if hasattr(gen, "option_rules") else getattr(gen, "rules", None)
    if not math.isfinite(answer):
        return f"non-finite answer {answer!r}"
    if rules is not None and hasattr(rules, "in_bounds") and not rules.in_bounds(answer):
        return f"answer {answer!r} outside the declared physical bounds"
    return None


def _choice_problems(item: SingleChoiceItem, oset: OptionSet | None) -> list[str]:
    if oset is not None:
        problems = validate_option_set(oset)
        texts = [o.text for o in item.options]
        if texts != [o.text for o in oset.options]:
            problems.append("the audited option set differs from the generated item")
        return problems
    problems = []
    for o in item.options:
        if not o.correct and (not o.misconception or o.misconception not in CATALOGUE):
            problems.append(f"wrong option {o.text!r} has no catalogue misconception")
    return problems


def check_one(gen: Generator, seed: int, form: Form) -> tuple[list[str], int | None, int]:
    """Problems of one variant, the key's slot (choice items) and the number of options."""
    audit = gen.audit(seed, 0, form)
    item = audit.item
    problems = list(audit.problems)
    data = item.model_dump(mode="json")
    reparsed = parse_item(data)  # full validation, including options built with model_construct
    if reparsed.model_dump(mode="json") != data:
        problems.append("item changes when re-validated")
    v = item.variant
    if v is None or v.generator != gen.id or v.seed != seed or not v.variant_id:
        problems.append("missing or wrong variant record")
    elif v.form != form:
        problems.append(f"variant form {v.form} != requested {form}")
    if audit.answer is not None:
        msg = _bounds_problem(gen, float(audit.answer))
        if msg:
            problems.append(msg)
    slot: int | None = None
    n = 0
    if isinstance(item, NumericItem):
        msg = _bounds_problem(gen, item.answer.value)
        if msg:
            problems.append(msg)
    elif isinstance(item, SingleChoiceItem):
        problems.extend(_choice_problems(item, audit.option_set))
        slot = item.correct_index()
        n = len(item.options)
    return problems, slot, n


def check_generator(
    gen: Generator,
    seeds: int = 1000,
    forms: Sequence[Form] | None = None,
    progress: Callable[[int], None] | None = None,
) -> list[CheckResult]:
    """Run every check over ``seeds`` seeds for each form the generator offers."""
    results: list[CheckResult] = []
    for form in forms or gen.forms:
        if form not in gen.forms:
            continue
        res = CheckResult(gen.id, form, seeds)
        counts: dict[int, int] = {}
        n_options = 0
        t0 = time.perf_counter()
        for seed in range(seeds):
            try:
                problems, slot, n = check_one(gen, seed, form)
            except Exception as exc:  # every exception is a finding, reported per seed
                problems, slot, n = [f"{type(exc).__name__}: {exc}"], None, 0
            if slot is not None:
                counts[slot] = counts.get(slot, 0) + 1
                n_options = max(n_options, n)
            if problems:
                res.failed_seeds += 1
                if len(res.failures) < MAX_REPORTED:
                    res.failures.append(f"seed {seed}: " + "; ".join(problems))
            if progress is not None:
                progress(1)
        res.seconds = time.perf_counter() - t0
        if n_options:
            res.key_counts = [counts.get(i, 0) for i in range(n_options)]
            res.chi2_p = chi2_uniform_p(res.key_counts)
            if seeds >= 20 * n_options and res.chi2_p < CHI2_P_MIN:
                res.failures.append(
                    f"key position not uniform: counts {res.key_counts}, p = {res.chi2_p:.2g}"
                )
        results.append(res)
    return results

"""Helpers for the independent generator checks (they never call a generator's solve path)."""

from __future__ import annotations

import re
from collections.abc import Iterator
from typing import Any

from quizgen.domain import NumericItem, SingleChoiceItem
from quizgen.generators.registry import get_generator
from quizgen.symbolic.numeric import latex_quantity, round_sig


def numeric_variants(gen_id: str, n: int = 40) -> Iterator[tuple[dict[str, Any], float, str]]:
    """(params, key, unit) of ``n`` numeric variants."""
    gen = get_generator(gen_id)
    for seed in range(n):
        item = gen.generate(seed, 0, "numeric")
        assert isinstance(item, NumericItem) and item.variant is not None
        yield dict(item.variant.params), item.answer.value, item.answer.unit


def mcq_variants(gen_id: str, n: int = 40) -> Iterator[tuple[dict[str, Any], SingleChoiceItem]]:
    gen = get_generator(gen_id)
    for seed in range(n):
        item = gen.generate(seed, 0, "mcq")
        assert isinstance(item, SingleChoiceItem) and item.variant is not None
        yield dict(item.variant.params), item


def correct_text(item: SingleChoiceItem) -> str:
    return item.options[item.correct_index()].text


def assert_close(key: float, expected: float, rel: float = 1e-6) -> None:
    assert abs(key - expected) <= rel * max(abs(expected), 1e-12), (key, expected)


def check_mcq_key(gen_id: str, expected: Any, n: int = 25, sig: int = 3) -> None:
    """The MCQ's correct option shows ``expected(params)`` at ``sig`` significant figures."""
    gen = get_generator(gen_id)
    for params, item in mcq_variants(gen_id, n):
        value = expected(params)
        # an independent value may sit 1e-10 away from a rounding boundary (25.25 → 25.2/25.3)
        shown = {
            f"${latex_quantity(round_sig(v, sig), gen.answer_unit, sig)}$"
            for v in (value * (1 - 1e-9), value, value * (1 + 1e-9))
        }
        assert correct_text(item) in shown, (params, correct_text(item), shown)


_PRINTED = r"(-?\d+(?:\.\d+)?)(?:\s*\\times\s*10\^\{(-?\d+)\})?"


def printed_value(stem: str, symbol: str) -> float:
    """The number the stem prints as ``$symbol = …$`` (e.g. ``m = 6.645 \\times 10^{-27}``)."""
    m = re.search(r"\$" + re.escape(symbol) + r"\s*=\s*" + _PRINTED, stem)
    assert m, (symbol, stem)
    return float(m.group(1)) * (10.0 ** int(m.group(2)) if m.group(2) else 1.0)

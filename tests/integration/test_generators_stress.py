"""Stress QA: the same checks as ``quizgen generators check`` with 1000 seeds per generator
and form (exceptions, non-finite/out-of-range answers, dimension checks, option validity,
key-position uniformity by χ², p < 0.001). Budget: ~10 s per generator on 2 cores."""

from __future__ import annotations

import time

import pytest

from quizgen.generators.qa import check_generator
from quizgen.generators.registry import get_generator, list_generators

SEEDS = 1000
IDS = [g.id for g in list_generators()]


@pytest.mark.slow
@pytest.mark.parametrize("gen_id", IDS)
def test_generator_survives_1000_seeds(gen_id: str) -> None:
    gen = get_generator(gen_id)
    t0 = time.process_time()  # CPU time: other jobs on a shared runner do not count
    results = check_generator(gen, SEEDS)
    elapsed = time.process_time() - t0
    assert results, "no form was checked"
    for r in results:
        assert r.ok, (r.form, r.failed_seeds, r.failures[:5], r.key_counts)
        if r.key_counts:
            assert sum(r.key_counts) == SEEDS
    assert elapsed < 30, f"{gen_id} used {elapsed:.1f} CPU s for {SEEDS} seeds per form"

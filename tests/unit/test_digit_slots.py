"""Formulas made from shared stand-in layouts equal the formulas laid out as themselves."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.support import REPO

from quizgen.render import digit_slots, formula_cache
from quizgen.render.formula_cache import FormulaCache
from quizgen.render.mathtext import REFERENCE_SIZE, MathBox, layout_uncached

TRICKY = [
    r"x_{1}^{2} = 0.5",  # the superscript is emitted before the subscript
    r"x^{2}_{1} + y_{10}^{31}",
    r"\underset{12}{x}+\sqrt[3]{27}",
    r"\frac{7}{5} + \frac{1}{2}",  # single digits: their own heights set the fraction
    r"10^{7} \times 5^{2}",  # a digit carries the superscript
    r"v = 12.5\ \mathrm{m\,s^{-1}}",
    r"\mathbf{3}+ 1234567890123",
    r"\dfrac{2.45}{9.8} = 0.25\ \mathrm{s}",
    r"\sqrt{\frac{2 \times 77.5}{9.81}}",
    r"\left(\frac{57}{75}\right)^{2}",
    r"\dot{3} + \vec{x}_2",  # accents centre on ink width: laid out as itself
    r"\mathsf{12} + \mathtt{47}",  # other fonts: laid out as itself
]


def _slotted(tex: str) -> MathBox:
    return FormulaCache(None)._reference(tex)


def _same(a: MathBox, b: MathBox) -> bool:
    """Same glyphs, fonts and sizes; positions equal to 1e-9 pt (sums in another order)."""
    def close(x: float, y: float) -> bool:
        return abs(x - y) <= 1e-9

    return (
        len(a.glyphs) == len(b.glyphs) and len(a.rules) == len(b.rules)
        and all(close(x, y) for x, y in [(a.width, b.width), (a.height, b.height),
                                          (a.depth, b.depth)])
        and all(g[:3] == h[:3] and close(g[3], h[3]) and close(g[4], h[4])
                for g, h in zip(a.glyphs, b.glyphs, strict=True))
        and all(close(x, y) for r, q in zip(a.rules, b.rules, strict=True)
                for x, y in zip(r, q, strict=True))
    )


@pytest.mark.parametrize("tex", TRICKY)
def test_tricky_formulas_equal_their_own_layout(tex: str) -> None:
    assert _same(_slotted(tex), layout_uncached(tex, REFERENCE_SIZE))


def test_digits_of_the_layout_fonts_share_advance_and_kerning() -> None:
    metrics = digit_slots.digit_metrics()
    assert metrics is not None, "digits differ in advance or kerning: slots are off"
    # the ink heights do differ ("7" does not dip below the baseline, "0" does)
    assert metrics.shape["7"] != metrics.shape["0"]
    assert metrics.stand_in(["7", "0"]) in {"0", "3", "6", "8", "9"}


@settings(max_examples=60, deadline=None)
@given(
    template=st.sampled_from([
        r"a = \frac{(M1 - M2)\,g}{M1 + M2} = AA\ \mathrm{m\,s^{-2}}",
        r"T = 2\pi\sqrt{\frac{M1}{M2}} = AA\ \mathrm{s}",
        r"x_{M1}^{M2} + 10^{AA}",
        r"M1\times 10^{-M2}\ \mathrm{C} = \frac{AA}{2}",
    ]),
    numbers=st.tuples(*[st.floats(0.001, 99999, allow_nan=False) for _ in range(3)]),
    places=st.tuples(*[st.integers(0, 4) for _ in range(3)]),
)
def test_random_numbers_in_generator_like_formulas(
    template: str, numbers: tuple[float, ...], places: tuple[int, ...]
) -> None:
    m1, m2, a = (f"{x:.{p}f}" for x, p in zip(numbers, places, strict=True))
    tex = template.replace("M1", m1).replace("M2", m2).replace("AA", a)
    assert _same(_slotted(tex), layout_uncached(tex, REFERENCE_SIZE))


def test_variants_of_one_formula_share_their_layouts(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[str] = []
    real = layout_uncached

    def counting(tex: str, size: float) -> MathBox:
        calls.append(tex)
        return real(tex, size)

    monkeypatch.setattr(digit_slots, "layout_uncached", counting)
    monkeypatch.setattr(formula_cache, "layout_uncached", counting)
    cache = FormulaCache(None)
    rng = np.random.default_rng(7)
    texs = {rf"a = \frac{{{m:.2f}\,g}}{{{m + n:.2f}}} = {m / (m + n) * 9.8:.3f}"
            for m, n in rng.uniform(1.0, 9.9, size=(200, 2))}
    for tex in texs:
        assert _same(cache._reference(tex), real(tex, REFERENCE_SIZE))
    laid_out_by_cache = len(calls) - len(texs)  # minus the reference layouts above
    assert len(texs) >= 150
    assert laid_out_by_cache <= 25, f"{laid_out_by_cache} layouts for {len(texs)} variants"


def test_every_formula_of_the_shipped_papers_equals_its_own_layout() -> None:
    from quizgen.assemble import assemble
    from quizgen.papers.build import paper_formulas, resolve_candidates
    from quizgen.papers.spec import load_spec

    texs: list[str] = []
    for spec_file in sorted((REPO / "banks").glob("*/papers/*.yaml")):
        spec = load_spec(Path(spec_file)).model_copy(update={"seed": 4242, "sets": 2})
        candidates, _ = resolve_candidates(spec)
        texs += paper_formulas(assemble(spec, candidates))
    slotted = [t for t in dict.fromkeys(texs) if digit_slots.plan(t) is not None]
    assert len(slotted) > 100
    mismatched = [t for t in slotted if not _same(_slotted(t), layout_uncached(t, REFERENCE_SIZE))]
    assert not mismatched, mismatched[:5]


def test_slotted_entries_survive_the_disk_cache(tmp_path: Path) -> None:
    tex = r"x_{1}^{2} = \frac{7.25}{3.5}"
    first = FormulaCache(tmp_path / "f.sqlite3")
    box = first._reference(tex)
    first.flush()
    second = FormulaCache(tmp_path / "f.sqlite3")
    other = r"x_{3}^{4} = \frac{7.25}{8.5}"
    assert second._reference(tex) == box
    assert _same(second._reference(other), layout_uncached(other, REFERENCE_SIZE))
    assert second.stats.misses == 0 or second.stats.disk_hits > 0


def test_a_forked_child_lays_out_with_fonts_of_its_own() -> None:
    """A FreeType face reads through the file descriptor it opened, whose offset a fork
    shares: a child that used its parent's faces read glyphs where a sibling had just moved
    the offset ("invalid outline", now and then, in a job's chunks). Each child opens its
    fonts afresh, and lays out as the parent does."""
    import os

    from quizgen.render import mathtext

    tex = r"\theta = \frac{a}{b}"
    parent_fonts = mathtext._fontset(REFERENCE_SIZE)
    expected = layout_uncached(tex, REFERENCE_SIZE)
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        ok = b"0"
        try:
            fresh = mathtext._fontset(REFERENCE_SIZE) is not parent_fonts
            same = layout_uncached(tex, REFERENCE_SIZE) == expected
            ok = b"1" if fresh and same else b"2"
        finally:
            os.write(write, ok)
            os._exit(0)
    os.close(write)
    os.waitpid(pid, 0)
    assert os.read(read, 1) == b"1"
    os.close(read)
    assert mathtext._fontset(REFERENCE_SIZE) is parent_fonts  # the parent keeps its own

"""Formulas that differ only in their numbers share layouts: the digits are slots.

Generated questions repeat one formula with other numbers (``a = 2.45\\ \\mathrm{m\\,s^{-2}}`` in
every set and variant), and a mathtext layout costs 10–30 ms. In the fonts quizgen sets digits in,
every digit has the same advance and no kerning pairs, so a digit moves nothing but through its
ink height and depth. mathtext reads those only as the maximum over a list of glyphs (the box a
number sits in) and, for the glyph that carries a sub- or superscript, on its own. So a number can
be replaced by a *stand-in* that keeps, in every such font, the number's maximal height and depth
and its last digit's own metrics (:func:`plan`), and the stand-in's layout is the number's layout
with other characters in the digit glyphs. The order the glyphs come out in depends only on the
formula's structure (``x_1^2`` emits the superscript first), so it is learnt once per structure,
with every digit a zero (:func:`emission_order`).

Formulas with accents (which centre on a glyph's ink width) or whose digits land in another font
are laid out as themselves. ``tests/unit/test_digit_slots.py`` compares both ways on every formula
of the shipped papers.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from quizgen.render.mathtext import REFERENCE_SIZE, MathBox, layout_uncached

_DIGIT = re.compile(r"[0-9]")
_NUMBER = re.compile(r"[0-9](?:[0-9.]*[0-9])?")
_ACCENTS = re.compile(
    r"\\(?:vec|hat|bar|dot|ddot|tilde|widehat|widetilde|overline|overrightarrow|overleftarrow"
    r"|acute|grave|breve|check|mathring)(?![A-Za-z])"
)
# the fonts mathtext sets digits in for the formulas quizgen writes (\mathcal, \mathsf and
# \mathtt digits have other metrics: formulas using them are laid out whole)
_FONT_NAMES = ("rm", "it", "bf", "bfit")


@dataclass(frozen=True)
class DigitMetrics:
    """Per digit, its (ink height, depth) in each font; None if digits are not interchangeable."""

    shape: dict[str, tuple[tuple[float, float], ...]]
    font_files: frozenset[str]

    def stand_in(self, run: list[str]) -> str | None:
        """A digit whose height and depth in every font are the maxima over ``run``."""
        n_fonts = len(self.shape["0"])
        target = tuple(
            (max(self.shape[d][f][0] for d in run), max(self.shape[d][f][1] for d in run))
            for f in range(n_fonts)
        )
        for d in "0123456789":
            if self.shape[d] == target:
                return d
        return None

    def twins(self, digit: str) -> str:
        """The digits with the same metrics as ``digit`` in every font, ``digit``'s class."""
        return "".join(d for d in "0123456789" if self.shape[d] == self.shape[digit])


@lru_cache(maxsize=1)
def digit_metrics() -> DigitMetrics | None:
    """Digit metrics of the layout fonts, or None where digits differ in advance or kerning."""
    from matplotlib import ft2font

    from quizgen.render.mathtext import _LOCK

    # the layout fonts are shared by every thread and are not thread-safe; under the lock
    # that is also held around every fork, no child inherits a font in the middle of a call
    with _LOCK:
        return _measure_digits(ft2font)


def _measure_digits(ft2font: Any) -> DigitMetrics | None:
    from quizgen.render.mathtext import _fontset

    kerning_mode = getattr(ft2font, "Kerning", None)
    mode = 0 if kerning_mode is None else kerning_mode.DEFAULT  # FT_KERNING_DEFAULT, as mathtext
    fonts = _fontset(REFERENCE_SIZE)
    shape: dict[str, list[tuple[float, float]]] = {d: [] for d in "0123456789"}
    files: set[str] = set()
    for name in _FONT_NAMES:
        infos = {d: fonts._get_info(name, name, d, REFERENCE_SIZE, 72) for d in shape}
        font = infos["0"].font
        files.add(str(font.fname).rsplit("/", 1)[-1])
        others = [g for g in (font.get_char_index(c) for c in range(0x21, 0x3D0)) if g]
        advances = {float(i.metrics.advance) for i in infos.values()}
        offsets = {float(i.offset) for i in infos.values()}
        slants = {bool(i.metrics.slanted) for i in infos.values()}
        if len(advances) != 1 or len(offsets) != 1 or len(slants) != 1:
            return None
        for d, info in infos.items():
            g = info.glyph_index
            if any(font.get_kerning(g, o, mode) or font.get_kerning(o, g, mode) for o in others):
                return None
            m = info.metrics
            shape[d].append((float(m.iceberg), float(m.height - m.iceberg)))  # height, depth
    return DigitMetrics({d: tuple(v) for d, v in shape.items()}, frozenset(files))


@dataclass(frozen=True)
class SlotPlan:
    """How to get a formula's layout from shared ones.

    In the stand-in, the k-th digit of each metric class is written as that class's
    (k mod size)-th twin, so the stand-in's own layout tells which source digit each emitted
    digit glyph is, unless a class holds more digits than twins (``spelled`` is False): then
    the order is learnt from the structure.
    """

    stand_in: str  # the formula with each number replaced by its stand-in
    structure: str  # the formula with every digit a zero
    digits: str  # the formula's digits in source order
    spelled: bool


def _accent_on_digit(tex: str) -> bool:
    from quizgen.render.mathtext import _arg

    for m in _ACCENTS.finditer(tex):
        arg = _arg(tex, m.end())
        if arg is None or _DIGIT.search(arg[0]):
            return True
    return False


def plan(tex: str) -> SlotPlan | None:
    """The shared layouts ``tex`` can be made from, or None to lay it out as itself.

    Memoised for formulas of ordinary length: a paper build plans each formula when it
    pre-warms the formula cache and again when it typesets it."""
    if len(tex) > _MEMO_MAX_CHARS:
        return _plan(tex)
    return _plan_memo(tex)


_MEMO_MAX_CHARS = 1000


def _plan(tex: str) -> SlotPlan | None:
    if not _DIGIT.search(tex) or _accent_on_digit(tex):
        return None
    metrics = digit_metrics()
    if metrics is None:
        return None
    classes: list[str] = []  # per source digit of the stand-in: its class

    def replace(m: re.Match[str]) -> str:
        run = m.group(0)
        body = metrics.stand_in([c for c in run if c.isdigit()])
        if body is None:
            raise _NoStandIn
        last = len(run) - 1
        out = []
        for i, c in enumerate(run):
            if c.isdigit():
                classes.append(metrics.twins(c if i == last else body))
                out.append("\x00")
            else:
                out.append(c)
        return "".join(out)

    try:
        marked = _NUMBER.sub(replace, tex)
    except _NoStandIn:
        return None
    seen: dict[str, int] = {}
    spelled = True
    chars = []
    for cls in classes:
        rank = seen.get(cls, 0)
        seen[cls] = rank + 1
        if rank >= len(cls):
            spelled = False
        chars.append(cls[rank % len(cls)])
    it = iter(chars)
    stand_in = re.sub("\x00", lambda _m: next(it), marked)
    return SlotPlan(stand_in, _DIGIT.sub("0", tex), "".join(_DIGIT.findall(tex)), spelled)


_plan_memo = lru_cache(maxsize=8192)(_plan)


class _NoStandIn(Exception):
    """A number whose maximal height and depth no single digit has."""


def spelled_order(stand_in: MathBox, slots: SlotPlan,
                  metrics: DigitMetrics) -> EmissionOrder | None:
    """The emission order read off a spelled stand-in's own digit glyphs."""
    index: dict[str, int] = {}
    for k, c in enumerate(_DIGIT.findall(slots.stand_in)):
        index[c] = k  # spelled: every stand-in digit character is unique within its class...
    # ...only if no class repeats a twin; ``spelled`` guarantees that
    positions = tuple(i for i, g in enumerate(stand_in.glyphs) if g[2] in "0123456789")
    if len(positions) != len(slots.digits) or len(index) != len(slots.digits):
        return None
    source = tuple(index[stand_in.glyphs[i][2]] for i in positions)
    if sorted(source) != list(range(len(slots.digits))):
        return None
    return EmissionOrder(positions, source)


@dataclass(frozen=True)
class EmissionOrder:
    """Where the digits of a structure land: glyph positions and their source digit index."""

    positions: tuple[int, ...]
    source_index: tuple[int, ...]

    def to_data(self) -> dict[str, list[int]]:
        return {"pos": list(self.positions), "src": list(self.source_index)}

    @classmethod
    def from_data(cls, data: dict[str, list[int]]) -> EmissionOrder:
        return cls(tuple(int(i) for i in data["pos"]), tuple(int(i) for i in data["src"]))


def emission_order(structure: str) -> EmissionOrder | None:
    """Learn, from layouts with coded digits, which source digit each digit glyph shows."""
    n = len(_DIGIT.findall(structure))
    rounds = max(1, math.ceil(math.log10(n))) if n > 1 else 1
    positions: tuple[int, ...] | None = None
    codes: list[list[int]] = []
    for r in range(rounds):
        probe = _coded(structure, r)
        box = layout_uncached(probe, REFERENCE_SIZE)
        here = tuple(i for i, g in enumerate(box.glyphs) if g[2] in "0123456789")
        if positions is None:
            positions = here
        if here != positions or len(here) != n:
            return None
        codes.append([int(box.glyphs[i][2]) for i in here])
    assert positions is not None
    source = tuple(sum(codes[r][k] * 10**r for r in range(rounds)) for k in range(n))
    if sorted(source) != list(range(n)):
        return None
    return EmissionOrder(positions, source)


def _coded(structure: str, place: int) -> str:
    """The structure with its k-th digit written as decimal place ``place`` of k."""
    counter = iter(range(len(structure)))

    def code(_: re.Match[str]) -> str:
        return str((next(counter) // 10**place) % 10)

    return _DIGIT.sub(code, structure)


def fill(stand_in: MathBox, order: EmissionOrder, digits: str,
         font_files: frozenset[str]) -> MathBox | None:
    """The stand-in's layout with the formula's own digits; None if it does not fit."""
    glyphs = list(stand_in.glyphs)
    if len(digits) != len(order.source_index):
        return None
    for pos, src in zip(order.positions, order.source_index, strict=True):
        if pos >= len(glyphs):
            return None
        f, s, c, x, y = glyphs[pos]
        if c not in "0123456789" or f not in font_files:
            return None
        glyphs[pos] = (f, s, digits[src], x, y)
    return MathBox(stand_in.width, stand_in.height, stand_in.depth, tuple(glyphs), stand_in.rules)

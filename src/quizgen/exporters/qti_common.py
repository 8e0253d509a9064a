"""Pieces every QTI exporter shares: identifiers, loss reports, shuffle rules, text, figures.

The QTI writers differ in vocabulary (1.2 ``questestinterop``, 2.1 camelCase, 3.0 ``qti-``
kebab-case) but agree on what they cannot hold and on how an option that refers to other
options by letter freezes the option order. Text is always rendered by :mod:`quizgen.markup`
(``to_html``) so formulas are found the same way as in every other renderer.
"""

from __future__ import annotations

import hashlib
import re
import threading
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from decimal import Decimal, localcontext
from typing import Any, BinaryIO

from lxml import etree

from quizgen.domain.items import (
    ChoiceItem,
    EssayItem,
    Item,
    MultipleChoiceItem,
    NumericAnswer,
    NumericItem,
    SingleChoiceItem,
)
from quizgen.errors import ExportError, Problem
from quizgen.exporters.base import ExportOptions, ExportReport, ExportWarning
from quizgen.markup import to_html, to_plain
from quizgen.symbolic.numeric import outward_bounds

_NCNAME_BAD = re.compile(r"[^A-Za-z0-9_.-]")
# "Both (a) and (b)", "(a) and (c)", "a and b", "options A and B", "neither a nor b"
_LETTER_REF = re.compile(
    r"(\(\s*[a-hA-H]\s*\))|(\b(both|neither|either|options?|answers?|choices?)\s+\(?[a-hA-H]\)?"
    r"(\s*(,|and|or|nor|&)\s*\(?[a-hA-H]\)?)+)|(\b[a-hA-H]\s+(and|or|nor|&)\s+[a-hA-H]\b)",
)
_ALL_NONE = re.compile(
    r"\b(all|none|neither|both)\b\s*(of\s+)?(these|the\s+above|the\s+others|of\s+them|above)?",
    re.IGNORECASE,
)


def ncname(raw: str, *, prefix: str = "i") -> str:
    """An ASCII XML NCName from an item id: unsafe characters replaced, stable, short enough.

    When characters had to be replaced a short hash of the original is appended so two
    different ids never collide.
    """
    clean = _NCNAME_BAD.sub("_", raw)
    if not clean or not (clean[0].isalpha() or clean[0] == "_"):
        clean = prefix + clean
    if clean != raw or len(clean) > 64:
        digest = hashlib.sha256(raw.encode("utf-8")).hexdigest()[:8]
        clean = clean[:55] + "_" + digest
    return clean


def item_key(item: Item, index: int) -> str:
    """The item's id, or a stable position-based fallback for an item without one."""
    return item.id or f"item-{index + 1}"


def refers_by_letter(text: str) -> bool:
    return bool(_LETTER_REF.search(text))


def refers_to_all(text: str) -> bool:
    """'All of these', 'None of the above', ... — only meaningful at a fixed place."""
    t = " ".join(text.lower().split())
    return bool(re.fullmatch(r"(all|none|neither|both)(\s+of)?(\s+(these|them|the above|the others|above))?\.?", t)) or \
        bool(re.match(r"^(all|none) of the (above|others)\b", t))


@dataclass(frozen=True)
class ShufflePlan:
    shuffle: bool
    fixed: tuple[bool, ...]


def shuffle_plan(item: ChoiceItem) -> ShufflePlan:
    """Which options stay in place: fixed_position ones, 'All of these' ones; and whether the
    whole item must stop shuffling because an option names others by letter."""
    shuffle = item.shuffle
    fixed: list[bool] = []
    for opt in item.options:
        fixed.append(opt.fixed_position or refers_to_all(opt.text))
        if refers_by_letter(opt.text):
            shuffle = False
    return ShufflePlan(shuffle, tuple(fixed))


@dataclass
class Losses:
    """Collects loss warnings; in strict mode :meth:`finish` raises them as one ExportError."""

    report: ExportReport
    options: ExportOptions
    seen: set[tuple[str, str, str]] = field(default_factory=set)

    def warn(self, item_id: str, feature: str, message: str) -> None:
        key = (item_id, feature, message)
        if key in self.seen:
            return
        self.seen.add(key)
        self.report.warnings.append(ExportWarning(item_id, feature, message))

    def finish(self) -> ExportReport:
        if self.options.strict and self.report.warnings:
            problems = [Problem(str(w)) for w in self.report.warnings]
            raise ExportError(
                f"{self.report.format}: {len(problems)} feature(s) cannot be exported without "
                "loss (strict mode)",
                problems=problems,
            )
        return self.report


def check_common(item: Item, key: str, losses: Losses, *, metadata: bool) -> None:
    """Warnings for model fields no QTI flavour carries."""
    if not metadata:
        names = [n for n in ("topic", "tags", "difficulty", "bloom", "outcomes", "licence", "source")
                 if getattr(item, n)]
        if names:
            losses.warn(key, "metadata", f"{', '.join(names)} not exported in this format")
    if item.assets:
        losses.warn(key, "figures", "attached asset files are not packaged (only figures are)")
    if isinstance(item, NumericItem):
        ans = item.answer
        if ans.tolerance_abs and ans.tolerance_rel:
            losses.warn(key, "tolerance", "absolute and relative tolerance combined into one "
                        f"absolute range of ±{ans.tolerance():g}")
        if ans.sig_figs:
            losses.warn(key, "sig_figs", "significant-figure rule is not exported")
    if isinstance(item, EssayItem) and (item.answer.min_words or item.answer.max_words):
        losses.warn(key, "word_limits", "essay word limits are not exported")
    if item.negative_marks and not isinstance(item, SingleChoiceItem):
        losses.warn(key, "negative_marks", "negative marking is not exported for this item type")


def choice_scores(item: ChoiceItem) -> list[float]:
    """Per-option credit in percent (single choice: 100 / fraction or 0)."""
    if isinstance(item, MultipleChoiceItem):
        return item.fractions()
    out: list[float] = []
    for opt in item.options:
        if opt.correct:
            out.append(100.0)
        else:
            out.append(opt.fraction or 0.0)
    return out


def wrong_penalty(item: ChoiceItem) -> float:
    """Marks lost for a wrong single-choice answer (item.negative_marks), as percent."""
    if item.marks <= 0:
        return 0.0
    return 100.0 * item.negative_marks / item.marks


def fmt_num(x: float) -> str:
    """Shortest round-tripping decimal, never exponent-free surprises like '1e-05'."""
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    r = repr(float(x))
    if "e" in r or "E" in r:
        r = f"{x:.15f}".rstrip("0").rstrip(".")
        if float(r) != x:
            r = repr(float(x))
    return r


def _decimal(x: float) -> Decimal:
    """The decimal an author wrote for ``x`` (its shortest round-tripping form)."""
    return Decimal(repr(float(x)))


def _decimal_text(d: Decimal) -> str:
    text = format(d.normalize(), "f")
    return "0" if text in ("-0", "0") else text


def numeric_bounds(answer: NumericAnswer) -> tuple[str, str] | None:
    """``(lower, upper)`` of the accepted interval as decimal strings, ``None`` for an exact
    answer; rounded outward by less than 1/2000 of the half-width (``outward_bounds``), so
    generated keys give short bounds.

    Scoring writes these bounds (``lower <= response <= upper``) instead of a tolerance mode,
    so every engine accepts the same interval whatever the key's sign. The bounds are worked
    out in decimal from the figures the author wrote, so a response typed exactly at a bound
    is accepted (``4.9 - 0.05`` is ``4.85``, not binary ``4.8500000000000005``).
    """
    with localcontext() as ctx:
        ctx.prec = 60
        key = _decimal(answer.value)
        tol = Decimal(0)
        if answer.tolerance_abs:
            tol = _decimal(answer.tolerance_abs)
        if answer.tolerance_rel:
            tol = max(tol, _decimal(answer.tolerance_rel) * abs(key))
        if not tol:
            return None
        lower, upper = outward_bounds(key - tol, key + tol)
        return _decimal_text(lower), _decimal_text(upper)


TITLE_MAX = 80
_FORMULA = "\x02"  # marks a formula in the plain text while a title is cut
_FORMULA_SPACE = "\x03"


def plain_title(item: Item, limit: int = TITLE_MAX) -> str:
    """A readable item title: the stem as plain Unicode text (formulas as text, no markup),
    cut at a word boundary with an ellipsis and never inside a formula."""
    from quizgen.render.texplain import tex_to_unicode

    def formula(tex: str, _display: bool) -> str:
        inner = " ".join(tex_to_unicode(tex).split())
        return _FORMULA + inner.replace(" ", _FORMULA_SPACE) + _FORMULA

    words = to_plain(item.stem, formula).split()
    if not words:
        return item.id or "item"

    def shown(word: str) -> str:
        return word.replace(_FORMULA, "").replace(_FORMULA_SPACE, " ")

    full = shown(" ".join(words))  # the marks are single characters, never a space
    if len(full) <= limit:
        return full
    kept: list[str] = []
    size = 0
    for word in words:
        text = shown(word)
        extra = len(text) + (1 if kept else 0)
        if size + extra > limit - 1:
            break
        kept.append(text)
        size += extra
    if not kept:  # one word or formula longer than the limit: keep it whole
        return shown(words[0]) + ("…" if len(words) > 1 else "")
    return " ".join(kept).rstrip(",;:.") + "…"


MathFn = Callable[[str, bool], str]


def html(text: str, math: MathFn | None, *, inline: bool = False) -> str:
    return to_html(text, math, inline=inline)


_PARSERS = threading.local()


def xml_parser() -> etree.XMLParser:
    """One fragment parser per thread (a parser is reused, not shared across threads)."""
    parser: etree.XMLParser | None = getattr(_PARSERS, "parser", None)
    if parser is None:
        parser = etree.XMLParser(resolve_entities=False, no_network=True, huge_tree=True)
        _PARSERS.parser = parser
    return parser


def append_xhtml(parent: etree._Element, fragment: str, ns: str) -> None:
    """Parse an XHTML fragment (from ``to_html``) into ``parent`` in namespace ``ns``."""
    if "<" not in fragment and "&" not in fragment:  # plain text: no parse needed
        if len(parent):
            parent[-1].tail = (parent[-1].tail or "") + fragment
        else:
            parent.text = (parent.text or "") + fragment
        return
    wrapper = etree.fromstring(f'<wrap xmlns="{ns}">{fragment}</wrap>'.encode(), xml_parser())
    if wrapper.text:
        if len(parent):
            parent[-1].tail = (parent[-1].tail or "") + wrapper.text
        else:
            parent.text = (parent.text or "") + wrapper.text
    for child in wrapper:
        parent.append(child)


def figure_svg(item: Item) -> bytes | None:
    """The item's figure as SVG bytes (None if it has none)."""
    if item.figure is None:
        return None
    from quizgen.render.svg import figure_to_svg

    return figure_to_svg(item.figure).encode("utf-8")


def figure_alt(item: Item) -> str:
    fig = item.figure
    if fig is None:
        return ""
    return fig.alt or fig.caption or "figure"


_LEVEL = 1  # fast deflate: XML still shrinks ~8×, and writing stays well inside the time targets


class ZipWriter:
    """A deflated zip on a (possibly unseekable) binary stream, written member by member."""

    def __init__(self, out: BinaryIO) -> None:
        self.zf = zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=_LEVEL)
        self.names: set[str] = set()

    def write(self, name: str, data: bytes) -> None:
        info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))  # reproducible bytes
        info.compress_type = zipfile.ZIP_DEFLATED
        info.external_attr = 0o644 << 16
        self.zf.writestr(info, data, compress_type=zipfile.ZIP_DEFLATED, compresslevel=_LEVEL)
        self.names.add(name)

    def open(self, name: str) -> BinaryIO:
        info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
        info.compress_type = zipfile.ZIP_DEFLATED
        info.external_attr = 0o644 << 16
        self.names.add(name)
        return self.zf.open(info, "w", force_zip64=False)  # type: ignore[return-value]

    def close(self) -> None:
        self.zf.close()


def nsmap_of(mapping: dict[str | None, str]) -> Any:
    """lxml takes ``None`` as the default-namespace key; its stubs do not say so."""
    return mapping


def xml_bytes(el: etree._Element) -> bytes:
    return etree.tostring(el, xml_declaration=True, encoding="UTF-8")

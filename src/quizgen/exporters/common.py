"""Pieces shared by the file-format exporters and importers.

* :class:`LossLog` collects loss warnings per item and feature; ``finish`` raises in strict mode.
* Moodle's grade list and :func:`snap_fraction` (Moodle rejects 33.33, accepts 33.33333).
* Option cross-references ("Both (a) and (b)", fixed "None of these") and their rewrite;
  symbolic references (``{{opt:3}}``) resolved per format by :func:`with_option_texts`.
* :func:`html_to_markdown`: imported HTML back to our Markdown + ``$…$`` text, the inverse of
  :func:`quizgen.markup.to_html` for the constructs it writes (importers of every HTML-bearing
  format share it).
* Category paths from topic paths and generator variants.
"""

from __future__ import annotations

import base64
import hashlib
import re
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, TypeVar

from quizgen import markup
from quizgen.domain import Item, NumericItem
from quizgen.domain.option_refs import with_quoted_texts
from quizgen.errors import ExportError, Problem
from quizgen.exporters.base import Capabilities, ExportOptions, ExportReport, ExportWarning
from quizgen.importers.registry import ImportResult
from quizgen.symbolic.numeric import ScoringWindow, scoring_window

# ------------------------------------------------------------------ loss warnings


class LossLog:
    """Collects what an export could not hold; every warning names item and feature."""

    def __init__(self, fmt: str, options: ExportOptions) -> None:
        self.report = ExportReport(format=fmt)
        self.options = options

    def warn(self, item: Item | str, feature: str, message: str) -> None:
        item_id = item if isinstance(item, str) else item.id or "<no id>"
        self.report.warnings.append(ExportWarning(item_id, feature, message))

    def written(self) -> None:
        self.report.items_written += 1

    def skipped(self, item: Item, feature: str, message: str) -> None:
        self.report.items_skipped += 1
        self.warn(item, feature, message)

    def finish(self) -> ExportReport:
        if self.options.strict and self.report.warnings:
            n = len(self.report.warnings)
            raise ExportError(
                f"{self.report.format}: {n} loss warning{'s' if n != 1 else ''} in strict mode",
                problems=[Problem(str(w), severity="error") for w in self.report.warnings],
            )
        return self.report


def check_metadata(item: Item, log: LossLog, caps: Capabilities, *, kept: Iterable[str] = ()) -> None:
    """Warn about metadata fields set on ``item`` that the format does not carry."""
    keep = set(kept)
    lost: list[str] = []
    checks: list[tuple[str, Any]] = [
        ("difficulty", item.difficulty),
        ("bloom", item.bloom),
        ("outcomes", item.outcomes),
        ("licence", item.licence),
        ("source", item.source),
        ("tags", item.tags),
        ("topic", item.topic),
        ("variant", item.variant),
        ("language", item.language if item.language != "en" else None),
    ]
    for name, value in checks:
        if value and name not in keep:
            lost.append(name)
    if lost:
        log.warn(item, "metadata", "not carried by this format: " + ", ".join(lost))


# ------------------------------------------------------------------ text → HTML

_NEEDS_PARSER = frozenset("$*_`\\[]<>&#|!~\n\r\t")
_BLOCK_START = frozenset("-+=0123456789 ")


@lru_cache(maxsize=16384)  # pure: cached by text (feedback and option texts repeat)
def to_html(text: str, *, inline: bool = False) -> str:
    """:func:`quizgen.markup.to_html`, with a shortcut for text the parser would only wrap.

    A single line without any Markdown or math character (no ``$ * _ ` \\ [ ] < > & # | ! ~``,
    no line break or non-printable character, no list/heading marker at its start) parses to one paragraph of literal
    text; its HTML is the text itself. Everything else goes through the one shared parser.
    """
    t = text.strip(" ")
    if not t or t[0] in _BLOCK_START or not t.isprintable() or not _NEEDS_PARSER.isdisjoint(t):
        return markup.to_html(text, inline=inline)
    return t if inline else f"<p>{t}</p>"


# ------------------------------------------------------------------ Moodle grades

MOODLE_FRACTIONS: tuple[float, ...] = (
    100.0, 90.0, 83.33333, 80.0, 75.0, 70.0, 66.66667, 60.0, 50.0, 40.0, 33.33333, 30.0,
    25.0, 20.0, 16.66667, 14.28571, 12.5, 11.11111, 10.0, 5.0, 0.0,
)
_ALL_FRACTIONS = tuple(sorted({*MOODLE_FRACTIONS, *(-f for f in MOODLE_FRACTIONS)}))


@lru_cache(maxsize=1024)
def snap_fraction(pct: float) -> tuple[float, bool]:
    """The nearest grade Moodle accepts, and whether it equals ``pct`` (within 0.01 %).

    Cached: items use a handful of distinct grades (100, 0, -33.3…)."""
    best = min(_ALL_FRACTIONS, key=lambda f: abs(f - pct))
    return best, abs(best - pct) <= 0.01


def fmt_number(x: float) -> str:
    """Shortest round-tripping text for a float (``4.9``, ``-3``, ``1e-05``)."""
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return repr(float(x))


def scoring(item: NumericItem) -> ScoringWindow:
    """The key, tolerance and bounds an LMS scores ``item`` with (short machine numbers that
    accept every response the item accepts); write them with :func:`machine_text`."""
    a = item.answer
    return scoring_window(a.value, a.tolerance(), a.sig_figs)


# ------------------------------------------------------------------ option cross-references

_LETTER_REF = re.compile(r"\(([a-hA-H])\)")
_POSITIONAL = re.compile(
    r"\b(all|none|neither|both|each)\s+(of\s+)?(these|the\s+above|above|the\s+others|of\s+them)\b"
    r"|\bboth\b.*\band\b|\babove\b|\bbelow\b",
    re.IGNORECASE,
)


def refers_to_options(item: Item) -> bool:
    """True when an option's meaning depends on the order of the others."""
    options = getattr(item, "options", None)
    if not options:
        return False
    for o in options:
        if o.fixed_position or _LETTER_REF.search(o.text) or _POSITIONAL.search(o.text):
            return True
    return False


def keep_order(item: Item) -> bool:
    """Whether the exported item must not shuffle its options."""
    return not getattr(item, "shuffle", True) or refers_to_options(item)


def rewrite_letter_refs(texts: list[str]) -> tuple[list[str], bool]:
    """Replace ``(a)``-style references by the referred option's text in quotes.

    Returns the new texts and whether anything changed. References to a letter beyond the
    option list are left alone.
    """
    changed = False
    out: list[str] = []
    for own, t in enumerate(texts):

        def sub(m: re.Match[str], own: int = own) -> str:
            nonlocal changed
            k = ord(m.group(1).lower()) - ord("a")
            if 0 <= k < len(texts) and k != own:
                changed = True
                return "“" + markup.to_plain(texts[k]).strip() + "”"
            return m.group(0)

        out.append(_LETTER_REF.sub(sub, t))
    return out, changed


def option_texts_for_shuffled(item: Item, log: LossLog, fmt: str) -> list[str]:
    """Option texts for a format that cannot stop shuffling: letter references rewritten to
    the referred text; fixed positions and ``shuffle=False`` warned about."""
    options = getattr(item, "options", [])
    texts = [o.text for o in options]
    if refers_to_options(item):
        texts, changed = rewrite_letter_refs(texts)
        if any(o.fixed_position for o in options) or not changed:
            log.warn(item, "shuffle", f"{fmt} cannot keep options in place; the LMS may shuffle "
                     "options such as 'None of these'")
    elif not getattr(item, "shuffle", True):
        log.warn(item, "shuffle", f"{fmt} cannot switch option shuffling off for one question")
    return texts


def with_option_texts(items: Iterable[Item]) -> Iterator[Item]:
    """Items whose symbolic option references name the option by its text in quotes.

    For every format whose LMS shuffles the options itself or labels them with no letters
    (GIFT, Aiken, Blackboard, QTI): a letter written into the file would name whichever
    option the LMS happens to show there.
    """
    for item in items:
        yield with_quoted_texts(item)


# ------------------------------------------------------------------ categories


def _cat_segment(seg: str) -> str:
    return seg.replace("/", "//")  # Moodle escapes a slash inside a category name by doubling


def category_path(item: Item, root: str = "") -> list[str]:
    """Category path segments (without ``$course$``): root, topic, generator for variants."""
    segs: list[str] = [s for s in root.split("/") if s] if root else []
    if item.topic:
        segs.extend(item.topic.split("/"))
    if item.variant is not None:
        segs.append("gen:" + item.variant.generator)
    return [_cat_segment(s) for s in segs]


def split_category(path: str) -> list[str]:
    """Split a Moodle category path (``//`` is an escaped slash), dropping context prefixes."""
    segs = [s.replace("\x00", "/").strip() for s in path.replace("//", "\x00").split("/")]
    segs = [s for s in segs if s]
    while segs and (segs[0].startswith("$") and segs[0].endswith("$")):
        segs.pop(0)
    if segs and segs[0] == "top":
        segs.pop(0)
    return [s for s in segs if not s.startswith("gen:")]


# ------------------------------------------------------------------ figures and assets


def figure_svg(item: Item) -> str | None:
    """The item's figure as SVG text (or None if it has none)."""
    if item.figure is None:
        return None
    from quizgen.render.svg import figure_to_svg

    return figure_to_svg(item.figure)


def data_uri(media_type: str, data: bytes) -> str:
    return f"data:{media_type};base64,{base64.b64encode(data).decode('ascii')}"


def media_name(name: str, data: bytes) -> str:
    """A safe asset path for imported media: ``media/<hash8>-<basename>``."""
    base = re.sub(r"[^A-Za-z0-9._-]+", "_", name.replace("\\", "/").rsplit("/", 1)[-1]).strip("._")
    digest = hashlib.sha256(data).hexdigest()[:8]
    return f"media/{digest}-{base or 'file'}"


MEDIA_TYPES = {
    "png": "image/png",
    "jpg": "image/jpeg",
    "jpeg": "image/jpeg",
    "gif": "image/gif",
    "svg": "image/svg+xml",
    "webp": "image/webp",
    "mp3": "audio/mpeg",
    "ogg": "audio/ogg",
    "wav": "audio/wav",
    "mp4": "video/mp4",
    "pdf": "application/pdf",
}


def media_type_of(name: str) -> str:
    ext = name.rsplit(".", 1)[-1].lower() if "." in name else ""
    return MEDIA_TYPES.get(ext, "application/octet-stream")


# ------------------------------------------------------------------ imported media


@dataclass
class MediaImportResult(ImportResult):
    """An import result that also carries the bytes of imported media.

    Items refer to media through ``Item.assets`` (``path`` = ``media/<hash8>-<name>``, relative
    to the bank folder); ``assets`` maps each such path to its bytes, for the caller to write
    next to the bank (or inline as a ``data:`` URI via :func:`data_uri`).
    """

    assets: dict[str, bytes] = field(default_factory=dict)

    def media_files(self) -> dict[str, bytes]:
        return self.assets


def first_error(exc: Any) -> str:
    """A one-line message for a pydantic ValidationError (first error, with its field path)."""
    errors = exc.errors() if hasattr(exc, "errors") else []
    if not errors:
        return str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    err = errors[0]
    loc = ".".join(str(p) for p in err.get("loc", ()))
    msg = str(err.get("msg", ""))
    return f"{loc}: {msg}" if loc else msg


def source_line(el: Any) -> int:
    """1-based source line of an lxml element (0 when unknown)."""
    line = getattr(el, "sourceline", None)
    return line if isinstance(line, int) else 0


class UsedIds(set[str]):
    """The ids given out so far, with the next free ``-k`` suffix of each repeated id."""

    def __init__(self) -> None:
        super().__init__()
        self.next_suffix: dict[str, int] = {}


def fresh_id(ident: str, used: set[str]) -> str:
    """``ident``, or ``ident-2``, ``ident-3``… if taken; recorded in ``used``.

    With :class:`UsedIds` each call costs O(1) amortised: 16,000 copies of one question take
    16,000 steps, not 128 million (the counter of each repeated id is remembered). With a plain
    set, the first free suffix is found by galloping and bisection, O(log n) per call.
    """
    if ident not in used:
        used.add(ident)
        return ident
    counters = getattr(used, "next_suffix", None)
    if counters is not None:
        k = counters.get(ident, 2)
        while f"{ident}-{k}" in used:
            k += 1
    else:
        hi = 2
        while f"{ident}-{hi}" in used:
            hi *= 2
        lo = hi // 2 if hi > 2 else 1  # ident-lo taken (or lo = 1: ident itself)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if f"{ident}-{mid}" in used:
                lo = mid
            else:
                hi = mid
        k = hi
    new = f"{ident}-{k}"
    used.add(new)
    if counters is not None:
        counters[ident] = k + 1
    return new


def unique_id(item: Item, seen: set[str]) -> Item:
    """``item`` with ``-2``, ``-3``… appended to its id if the id was already used; records it."""
    new_id = fresh_id(item.id, seen)
    return item if new_id == item.id else item.model_copy(update={"id": new_id})


# ------------------------------------------------------------------ HTML → Markdown

_MD_SPECIAL = re.compile(r"([\\`*_$])")
_LINE_START = re.compile(r"^(\s*)([#+\-=>]|\d+[.)])", re.MULTILINE)
_ENTITY_LIKE = re.compile(r"&(?=#?[A-Za-z0-9]+;)")
_TEX_DELIMS = re.compile(r"\\\((.+?)\\\)|\\\[(.+?)\\\]|\$\$(.+?)\$\$", re.DOTALL)
_EDGE_BREAKS = re.compile(r"^(\s*\\\n)+|(\\\n\s*)+$")
_WS = re.compile(r"[ \t\r\n\f\v\u00a0]+")


# where any of the three substitutions of escape_markdown would change the text
_NEEDS_ESCAPE = re.compile(
    "|".join((_MD_SPECIAL.pattern, _ENTITY_LIKE.pattern, _LINE_START.pattern)), re.MULTILINE
)


def escape_markdown(text: str, *, line_start: bool = True) -> str:
    """Literal text as Markdown that parses back to exactly this text (no math, no markup).

    ``line_start=False`` for a piece that continues a line (block markers like ``#``, ``-``
    or ``1.`` only matter where a line begins). Most texts need no escape at all: one scan
    finds that, instead of three substitutions."""
    if _NEEDS_ESCAPE.search(text) is None:
        return text
    text = _MD_SPECIAL.sub(r"\\\1", text)
    text = _ENTITY_LIKE.sub(r"\\&", text)
    first = not line_start

    def sub(m: re.Match[str]) -> str:
        nonlocal first
        if first and m.start() == 0:
            first = False
            return m.group(0)
        return m.group(1) + "\\" + m.group(2)

    return _LINE_START.sub(sub, text)


def plain_to_markdown(text: str, *, line_start: bool = True) -> str:
    """Plain text that may contain ``\\( … \\)`` TeX: TeX becomes ``$…$``, the rest is literal."""
    if "\\" not in text and "$" not in text:  # every TeX delimiter holds one of them
        return escape_markdown(text, line_start=line_start)
    out: list[str] = []
    pos = 0
    for m in _TEX_DELIMS.finditer(text):
        out.append(escape_markdown(text[pos : m.start()], line_start=line_start and pos == 0))
        if m.group(1) is not None:
            out.append(f"${m.group(1).strip()}$")
        else:
            tex = (m.group(2) if m.group(2) is not None else m.group(3)).strip()
            out.append(f"$${tex}$$")
        pos = m.end()
    out.append(escape_markdown(text[pos:], line_start=line_start and pos == 0))
    return "".join(out)


@dataclass
class HtmlImages:
    """Images met while converting HTML: ``src`` and ``alt`` in document order."""

    found: list[tuple[str, str]] = field(default_factory=list)


_BLOCK_TAGS = {"p", "div", "blockquote", "section", "article", "center", "h1", "h2", "h3", "h4",
               "h5", "h6", "pre", "ul", "ol", "table", "hr", "li", "dl", "dt", "dd", "figure",
               "tr", "td", "th", "thead", "tbody", "caption", "figcaption"}


def _inline_md(el: Any, images: HtmlImages) -> str:
    """Markdown for the inline content of ``el`` (children included, tail excluded)."""
    parts: list[str] = []
    if el.text:
        parts.append(el.text)
    out: list[str] = []

    def flush() -> None:
        if parts:
            at_start = not out or out[-1].endswith("\n")
            out.append(plain_to_markdown(_WS.sub(" ", "".join(parts)), line_start=at_start))
            parts.clear()

    for child in el:
        tag = child.tag if isinstance(child.tag, str) else ""
        tag = tag.lower()
        flush()
        if tag in ("em", "i"):
            inner = _inline_md(child, images).strip()
            if inner:
                out.append(f"*{inner}*")
        elif tag in ("strong", "b"):
            inner = _inline_md(child, images).strip()
            if inner:
                out.append(f"**{inner}**")
        elif tag in ("code", "tt"):
            code = child.text_content()
            if code:
                fence = "``" if "`" in code else "`"
                pad = " " if code.startswith("`") or code.endswith("`") else ""
                out.append(f"{fence}{pad}{code}{pad}{fence}")
        elif tag == "br":
            out.append("\\\n")
        elif tag == "img":
            images.found.append((child.get("src") or "", child.get("alt") or ""))
        elif tag == "a" and (child.get("href") or "").startswith(("@@PLUGINFILE@@/", "data:")):
            images.found.append((child.get("href") or "", child.text_content().strip()))
            out.append(_inline_md(child, images))
        elif tag in ("script", "style") or not tag:
            pass  # comments, processing instructions, scripts: no text
        elif tag in _BLOCK_TAGS:
            parts.append(" " + child.text_content() + " ")
        else:
            out.append(_inline_md(child, images))
        if child.tail:
            parts.append(child.tail)
    flush()
    return "".join(out)


def _blocks_md(el: Any, images: HtmlImages) -> list[str]:
    """Markdown blocks for the children of ``el``; loose inline runs become paragraphs."""
    blocks: list[str] = []
    run: list[Any] = []  # pending inline content: text strings and inline elements

    def flush_run() -> None:
        if not run:
            return
        from lxml import html as lhtml

        holder = lhtml.Element("span")
        last: Any = None
        for piece in run:
            if isinstance(piece, str):
                if last is None:
                    holder.text = (holder.text or "") + piece
                else:
                    last.tail = (last.tail or "") + piece
            else:
                holder.append(piece)
                last = piece
        text = _EDGE_BREAKS.sub("", _inline_md(holder, images)).strip()
        if text:
            blocks.append(text)
        run.clear()

    if el.text:
        run.append(el.text)
    for child in list(el):
        tag = child.tag.lower() if isinstance(child.tag, str) else ""
        tail = child.tail
        if tag in _BLOCK_TAGS:
            flush_run()
            blocks.extend(_block_md(child, tag, images))
        elif tag:
            child.tail = None
            run.append(child)
        if tail:
            run.append(tail)
    flush_run()
    return blocks


def _block_md(el: Any, tag: str, images: HtmlImages) -> list[str]:
    if tag in ("h1", "h2", "h3", "h4", "h5", "h6"):
        text = _inline_md(el, images).strip()
        return [("#" * int(tag[1])) + " " + text] if text else []
    if tag == "pre":
        code = el.text_content().rstrip("\n")
        return ["```\n" + code + "\n```"]
    if tag in ("ul", "ol"):
        items: list[str] = []
        start = int(el.get("start", "1")) if (el.get("start") or "1").isdigit() else 1
        for k, li in enumerate(c for c in el if isinstance(c.tag, str) and c.tag.lower() == "li"):
            body = " ".join(_blocks_md(li, images)) or ""
            bullet = f"{start + k}." if tag == "ol" else "-"
            items.append(f"{bullet} {body}")
        return ["\n".join(items)] if items else []
    if tag == "table":
        rows = [
            [(_inline_md(c, images).strip() or " ").replace("|", "\\|") for c in tr
             if isinstance(c.tag, str) and c.tag.lower() in ("td", "th")]
            for tr in el.iter("tr")
        ]
        rows = [r for r in rows if r]
        if not rows:
            return []
        width = max(len(r) for r in rows)
        rows = [r + [" "] * (width - len(r)) for r in rows]
        lines = ["| " + " | ".join(rows[0]) + " |", "|" + "---|" * width]
        lines += ["| " + " | ".join(r) + " |" for r in rows[1:]]
        return ["\n".join(lines)]
    if tag == "hr":
        return []
    return _blocks_md(el, images)


def html_to_markdown(html_text: str, images: HtmlImages | None = None) -> str:
    """Convert an HTML fragment (from an LMS) to Markdown with ``$…$`` math.

    Parsed with lxml's HTML parser (no entity or network access). Images are collected in
    ``images`` and left out of the text; links keep their text; unknown tags keep their text.
    The conversion is pure, so it is cached by the fragment (with the images it found):
    a bank repeats feedback and option texts many times.
    """
    text, found = html_to_markdown_found(html_text)
    if images is not None:
        images.found.extend(found)
    return text


_Found = tuple[tuple[str, str], ...]
_CACHE_MAX_CHARS = 4096


def html_to_markdown_found(html_text: str) -> tuple[str, _Found]:
    """:func:`html_to_markdown` with the images it found as (src, alt) pairs."""
    if len(html_text) > _CACHE_MAX_CHARS:  # embedded images: rarely repeated, large keys
        return _convert(html_text)
    return _html_to_markdown_cached(html_text)


@lru_cache(maxsize=16384)
def _html_to_markdown_cached(html_text: str) -> tuple[str, _Found]:
    filled = by_number_template(html_text, _convert_html)
    # a media link's text is found as its alt, where a "0" may be a number placeholder
    if filled is not None and not any("0" in s for pair in filled[1] for s in pair):
        return filled
    return _by_image_holes(html_text) or _convert_html(html_text)


def _convert(html_text: str) -> tuple[str, _Found]:
    images = HtmlImages()
    text = _html_to_markdown(html_text, images)
    return text, tuple(images.found)


_convert_html = lru_cache(maxsize=4096)(_convert)  # also by template: shared by many fragments


# A figure's <img> carries digits in src and alt (hash, values), which rules out the number
# template. An image adds nothing to the text, only its (src, alt) to the images found, so a
# plain <img> tag (double-quoted attributes without < > &) is swapped for a lettered hole, the
# holed fragment goes through the number template, and each tag is converted on its own for
# its (src, alt). Only when the template found exactly the holes, in order, is that the answer.
_IMG_TAG = re.compile(r'<img(?:[ \t\n\r\f]+[A-Za-z-]+="[^"<>&]*")*[ \t\n\r\f]*/?>')
_HOLES = tuple(f'<img src="quizgen-hole-{c}">' for c in "abcdefghijklmnopqrstuvwxyz")
_HOLES_FOUND = tuple((f"quizgen-hole-{c}", "") for c in "abcdefghijklmnopqrstuvwxyz")


def _by_image_holes(html_text: str) -> tuple[str, _Found] | None:
    tags = _IMG_TAG.findall(html_text)
    if not tags or len(tags) > len(_HOLES) or html_text.lower().count("<img") != len(tags):
        return None
    holes = iter(_HOLES)
    filled = by_number_template(_IMG_TAG.sub(lambda _: next(holes), html_text), _convert_html)
    if filled is None or filled[1] != _HOLES_FOUND[: len(tags)]:
        return None
    found: list[tuple[str, str]] = []
    for tag in tags:  # not cached: a figure's tag is unique to its item
        image = _img_attributes(tag)
        if image is None:
            text, images = _convert(tag)
            if text or len(images) != 1:
                return None
            image = images[0]
        found.append(image)
    return filled[0], tuple(found)


_IMG_ATTRIBUTE = re.compile(r'([A-Za-z-]+)="([^"<>&]*)"')


def _img_attributes(tag: str) -> tuple[str, str] | None:
    """(src, alt) of a plain ``<img>`` tag (:data:`_IMG_TAG`), read as the HTML parser reads
    them (names in any case, the first of a repeated name), without parsing a document; None
    where a value holds a tab, line break, form feed or carriage return (left to the
    parser)."""
    src = alt = None
    for name, value in _IMG_ATTRIBUTE.findall(tag):
        if "\n" in value or "\r" in value or "\t" in value or "\f" in value:
            return None
        name = name.lower()
        if name == "src" and src is None:
            src = value
        elif name == "alt" and alt is None:
            alt = value
    return src or "", alt or ""


# Generated variants differ only in their numbers. Where no digit sits inside a tag (tag
# names such as h2, attributes such as start= or src=), no entity is present and no ordered
# list numbers its items, an HTML → Markdown conversion treats a digit run like any other
# text: so the fragment with every digit run as "0" is converted once and the numbers are put
# back in document order (the count of placeholders must match, else the ordinary path).
_DIGIT_RUN = re.compile(r"([0-9]+)")  # ASCII only: other digits stay in the template
_TAG_WITH_DIGIT = re.compile(r"<[^>]*[0-9]")
_ORDERED = re.compile(r"<\s*ol", re.IGNORECASE)
_Extra = TypeVar("_Extra")


def by_number_template(
    html_text: str, convert: Callable[[str], tuple[str, _Extra]]
) -> tuple[str, _Extra] | None:
    """``convert(html_text)`` computed from its number template, or None where that is unsafe.

    ``convert`` (cached by its argument) returns the Markdown and side results, which come
    back as the template's: fine for what tags carry (no tag holds a digit here), not for text
    (a side result holding a "0" may hold a placeholder; the caller must check).
    """
    if "&" in html_text or _TAG_WITH_DIGIT.search(html_text) or _ORDERED.search(html_text):
        return None
    pieces = _DIGIT_RUN.split(html_text)
    if len(pieces) == 1:
        return None
    numbers = pieces[1::2]
    text, extra = convert("0".join(pieces[0::2]))
    parts = text.split("0")
    if len(parts) != len(numbers) + 1:
        return None
    out = parts * 2  # the right length after the cut; every slot is overwritten
    del out[2 * len(numbers) + 1 :]
    out[0::2] = parts
    out[1::2] = numbers
    return "".join(out), extra


def _html_to_markdown(html_text: str, images: HtmlImages) -> str:
    if not html_text or not html_text.strip():
        return ""
    if "<" not in html_text and "&" not in html_text:
        return "\n\n".join(
            plain_to_markdown(_WS.sub(" ", p).strip())
            for p in re.split(r"\n\s*\n", html_text)
            if p.strip()
        )
    from lxml import html as lhtml

    try:
        root = lhtml.fragment_fromstring(html_text, create_parent="div")
    except Exception:  # lxml raises ParserError on content it cannot place; keep the text
        return plain_to_markdown(_WS.sub(" ", html_text).strip())
    return "\n\n".join(b for b in _blocks_md(root, images) if b.strip())


def split_feedback_html(raw: str) -> tuple[str, str] | None:
    """(general feedback, worked solution) as Markdown from the ``quizgen-feedback`` /
    ``quizgen-solution`` divs our exporters write; None when ``raw`` has no such divs."""
    if 'class="quizgen-feedback"' not in raw:
        return None
    from lxml import html as lhtml

    root = lhtml.fragment_fromstring(raw, create_parent="div")
    general = solution = ""
    for div in root.iter("div"):
        inner = (div.text or "") + "".join(lhtml.tostring(c, encoding="unicode") for c in div)
        if div.get("class") == "quizgen-feedback":
            general = html_to_markdown(inner)
        elif div.get("class") == "quizgen-solution":
            solution = html_to_markdown(inner)
    return general, solution


def normalized_tree(text: str) -> list[Any]:
    """Parse tree with whitespace runs collapsed: what round-trip tests compare."""

    def norm(x: Any) -> Any:
        if isinstance(x, str):
            return " ".join(x.split())
        if isinstance(x, list | tuple):
            return [norm(v) for v in x]
        if isinstance(x, dict):
            return {k: norm(v) for k, v in x.items()}
        return x

    data = markup.tree_as_data(text)
    out = norm(data)
    return [b for b in out if b != {"kind": "Paragraph", "inlines": []}] if isinstance(out, list) else []

"""The one parser for item text: Markdown (CommonMark subset) with LaTeX math in ``$…$``/``$$…$$``.

Every renderer and exporter walks the same small tree, so a formula is found the same way
everywhere. Supported: paragraphs, emphasis/strong, inline code, code blocks, bullet and
ordered lists, tables, headings, hard breaks, inline and display math. Raw HTML in the
source is *not* interpreted; it is kept as literal text (and escaped by HTML renderers).

>>> parse("Find $v$ if **m** = 2 kg.")
[Paragraph(inlines=(Text(text='Find '), Math(tex='v', display=False), Text(text=' if '), Strong(children=(Text(text='m'),)), Text(text=' = 2 kg.')))]
>>> math_sources("$a$ and $$b^2$$")
['a', 'b^2']
"""

from __future__ import annotations

import html
import re
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from markdown_it import MarkdownIt
from markdown_it.token import Token
from mdit_py_plugins.dollarmath import dollarmath_plugin

# --- tree -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Text:
    text: str


@dataclass(frozen=True)
class Math:
    tex: str
    display: bool = False


@dataclass(frozen=True)
class Code:
    text: str


@dataclass(frozen=True)
class Emph:
    children: tuple[Inline, ...]


@dataclass(frozen=True)
class Strong:
    children: tuple[Inline, ...]


@dataclass(frozen=True)
class LineBreak:
    pass


Inline = Text | Math | Code | Emph | Strong | LineBreak


@dataclass(frozen=True)
class Paragraph:
    inlines: tuple[Inline, ...]


@dataclass(frozen=True)
class Heading:
    level: int
    inlines: tuple[Inline, ...]


@dataclass(frozen=True)
class MathBlock:
    tex: str


@dataclass(frozen=True)
class CodeBlock:
    text: str


@dataclass(frozen=True)
class ListBlock:
    ordered: bool
    start: int
    items: tuple[tuple[Block, ...], ...]


@dataclass(frozen=True)
class Table:
    header: tuple[tuple[Inline, ...], ...]
    rows: tuple[tuple[tuple[Inline, ...], ...], ...]


Block = Paragraph | Heading | MathBlock | CodeBlock | ListBlock | Table

# --- parsing --------------------------------------------------------------------------------


def _md() -> MarkdownIt:
    md = MarkdownIt("commonmark", {"html": False, "linkify": False, "typographer": False})
    md.enable("table")
    md.disable(
        ["html_inline", "html_block", "image", "link", "autolink", "reference"], ignoreInvalid=True
    )
    md.use(dollarmath_plugin, allow_space=True, allow_digits=False, double_inline=True)
    return md


_MD = _md()


def _inlines(tokens: Sequence[Token]) -> tuple[Inline, ...]:
    out: list[Inline] = []
    stack: list[tuple[str, list[Inline]]] = []

    def emit(node: Inline) -> None:
        (stack[-1][1] if stack else out).append(node)

    for tok in tokens:
        t = tok.type
        if t == "text":
            emit(Text(tok.content))
        elif t == "math_inline":
            emit(Math(tok.content.strip(), False))
        elif t == "math_inline_double":
            emit(Math(tok.content.strip(), True))
        elif t == "code_inline":
            emit(Code(tok.content))
        elif t in ("softbreak",):
            emit(Text(" "))
        elif t == "hardbreak":
            emit(LineBreak())
        elif t in ("em_open", "strong_open"):
            stack.append((t, []))
        elif t in ("em_close", "strong_close"):
            if stack:
                kind, children = stack.pop()
                node: Inline = Emph(tuple(children)) if kind == "em_open" else Strong(tuple(children))
                emit(node)
        else:  # anything else: keep its literal content, never drop text
            if tok.content:
                emit(Text(tok.content))
    while stack:  # unbalanced (should not happen): flatten
        _, children = stack.pop()
        for c in children:
            emit(c)
    return _merge_text(out)


def _merge_text(nodes: list[Inline]) -> tuple[Inline, ...]:
    merged: list[Inline] = []
    for n in nodes:
        if isinstance(n, Text) and merged and isinstance(merged[-1], Text):
            merged[-1] = Text(merged[-1].text + n.text)
        else:
            merged.append(n)
    return tuple(merged)


def _blocks(
    tokens: list[Token], i: int, stop: str | None, lines: Sequence[str] = ()
) -> tuple[list[Block], int]:
    blocks: list[Block] = []
    while i < len(tokens):
        tok = tokens[i]
        t = tok.type
        if stop is not None and t == stop:
            return blocks, i + 1
        if t == "paragraph_open":
            blocks.append(Paragraph(_inlines(tokens[i + 1].children or [])))
            i += 3
        elif t == "heading_open":
            blocks.append(Heading(int(tok.tag[1:]), _inlines(tokens[i + 1].children or [])))
            i += 3
        elif t in ("math_block", "math_block_label"):
            blocks.append(MathBlock(tok.content.strip()))
            i += 1
        elif t in ("code_block", "fence"):
            blocks.append(CodeBlock(tok.content.rstrip("\n")))
            i += 1
        elif t in ("bullet_list_open", "ordered_list_open"):
            ordered = t == "ordered_list_open"
            start = int(str(tok.attrs.get("start", 1))) if ordered else 1
            close = "ordered_list_close" if ordered else "bullet_list_close"
            items: list[tuple[Block, ...]] = []
            i += 1
            while tokens[i].type != close:
                if tokens[i].type == "list_item_open":
                    inner, i = _blocks(tokens, i + 1, "list_item_close", lines)
                    items.append(tuple(inner))
                else:
                    i += 1
            blocks.append(ListBlock(ordered, start, tuple(items)))
            i += 1
        elif t == "table_open":
            table, i = _table(tokens, i + 1)
            blocks.append(table)
        elif t == "hr":  # a rule line is kept as its text: item text never loses characters
            src = lines[tok.map[0]].strip() if tok.map and lines else tok.markup
            blocks.append(Paragraph((Text(src),)))
            i += 1
        else:
            if tok.type == "inline":
                blocks.append(Paragraph(_inlines(tok.children or [])))
            i += 1
    return blocks, i


def _table(tokens: list[Token], i: int) -> tuple[Table, int]:
    header: list[tuple[Inline, ...]] = []
    rows: list[tuple[tuple[Inline, ...], ...]] = []
    current: list[tuple[Inline, ...]] = []
    in_head = False
    while tokens[i].type != "table_close":
        t = tokens[i].type
        if t == "thead_open":
            in_head = True
        elif t == "thead_close":
            in_head = False
        elif t == "tr_open":
            current = []
        elif t == "tr_close":
            if in_head:
                header = current
            else:
                rows.append(tuple(current))
        elif t == "inline":
            current.append(_inlines(tokens[i].children or []))
        i += 1
    return Table(tuple(header), tuple(rows)), i + 1


# One-line texts without block syntax (most option texts and many stems) are parsed as
# inline content only: the same tree as a full parse, at a fraction of the cost.
_BLOCK_START = re.compile(r"^(?:\s{4}|\s*(?:[#>*+|-]|\d+[.)](?:\s|$)|\$\$|```|~~~|=+\s*$))")


@lru_cache(maxsize=16384)
def _parse_cached(text: str) -> tuple[Block, ...]:
    filled = _parse_by_template(text)
    return filled if filled is not None else _parse_uncached(text)


# Generated items differ mostly in their numbers, and numbers never change Markdown structure
# here (ordered lists, fences and entities excepted: they take the full path). So every digit
# run is replaced by "0", the template is parsed once, and the numbers are put back in document
# order. The count of placeholders found must equal the count of numbers, else a full parse.
_DIGITS = re.compile(r"\d+")
_DIGITS_SPLIT = re.compile(r"(\d+)")
_LIST_NUMBER = re.compile(r"(?m)^[\s>*+|-]*\d+[.)]")  # "1." may start a list; "0." may not


def _template_of(text: str) -> tuple[str, list[str]] | None:
    """(template with every digit run as "0", the digit runs) when the template path applies."""
    if "&" in text or "```" in text or "~~~" in text or _LIST_NUMBER.search(text):
        return None
    pieces = _DIGITS_SPLIT.split(text)
    if len(pieces) == 1:
        return None
    return "0".join(pieces[0::2]), pieces[1::2]


def _parse_by_template(text: str) -> tuple[Block, ...] | None:
    found = _template_of(text)
    if found is None:
        return None
    template, numbers = found
    tree = _parse_template(template)
    it = iter(numbers)
    try:
        filled = tuple(_fill_block(b, it) for b in tree)
    except (StopIteration, _NoTemplateError):
        return None
    if next(it, None) is not None:
        return None
    return filled


class _NoTemplateError(Exception):
    pass


@lru_cache(maxsize=4096)
def _parse_template(template: str) -> tuple[Block, ...]:
    return _parse_uncached(template)


def _fill_str(s: str, it: Iterator[str]) -> str:
    if "0" not in s:
        return s
    parts = s.split("0")
    out = [parts[0]]
    for part in parts[1:]:
        out.append(next(it))
        out.append(part)
    return "".join(out)


def _fill_inl(n: Inline, it: Iterator[str]) -> Inline:
    if isinstance(n, Text):
        return Text(_fill_str(n.text, it))
    if isinstance(n, Math):
        return Math(_fill_str(n.tex, it), n.display)
    if isinstance(n, Code):
        return Code(_fill_str(n.text, it))
    if isinstance(n, Emph):
        return Emph(tuple(_fill_inl(c, it) for c in n.children))
    if isinstance(n, Strong):
        return Strong(tuple(_fill_inl(c, it) for c in n.children))
    return n


def _fill_block(b: Block, it: Iterator[str]) -> Block:
    if isinstance(b, Paragraph):
        return Paragraph(tuple(_fill_inl(n, it) for n in b.inlines))
    if isinstance(b, Heading):
        return Heading(b.level, tuple(_fill_inl(n, it) for n in b.inlines))
    if isinstance(b, MathBlock):
        return MathBlock(_fill_str(b.tex, it))
    if isinstance(b, CodeBlock):
        return CodeBlock(_fill_str(b.text, it))
    if isinstance(b, ListBlock):
        if b.ordered:  # the start number is structure, not text
            raise _NoTemplateError
        items = tuple(tuple(_fill_block(x, it) for x in item) for item in b.items)
        return ListBlock(False, b.start, items)
    return Table(
        tuple(tuple(_fill_inl(n, it) for n in cell) for cell in b.header),
        tuple(tuple(tuple(_fill_inl(n, it) for n in cell) for cell in row) for row in b.rows),
    )


def _parse_uncached(text: str) -> tuple[Block, ...]:
    stripped = text.strip()
    if not stripped:
        return ()
    if "\n" not in stripped and "\r" not in stripped and not _BLOCK_START.match(text):
        tokens = _MD.parseInline(stripped)
        return (Paragraph(_inlines(tokens[0].children or [])),) if tokens else ()
    blocks, _ = _blocks(_MD.parse(text), 0, None, text.splitlines())
    return tuple(blocks)


def parse(text: str) -> list[Block]:
    """Parse item text into blocks (cached by content)."""
    return list(_parse_cached(text))


# --- walking --------------------------------------------------------------------------------


def iter_inlines(blocks: Sequence[Block]) -> list[Inline]:
    """Every inline node in document order (descending into emphasis, lists and tables)."""
    out: list[Inline] = []
    _walk_blocks(blocks, out)
    return out


# The walkers and renderers below are module functions, not nested ones: a nested function
# that calls itself is a reference cycle (function -> cell -> function) that only the cyclic
# garbage collector frees, and exports render tens of thousands of texts.


def _walk_inlines(nodes: Sequence[Inline], out: list[Inline]) -> None:
    for n in nodes:
        out.append(n)
        if isinstance(n, Emph | Strong):
            _walk_inlines(n.children, out)


def _walk_blocks(bs: Sequence[Block], out: list[Inline]) -> None:
    for b in bs:
        if isinstance(b, Paragraph | Heading):
            _walk_inlines(b.inlines, out)
        elif isinstance(b, MathBlock):
            out.append(Math(b.tex, True))
        elif isinstance(b, CodeBlock):
            out.append(Code(b.text))
        elif isinstance(b, ListBlock):
            for item in b.items:
                _walk_blocks(item, out)
        elif isinstance(b, Table):
            for cell in b.header:
                _walk_inlines(cell, out)
            for row in b.rows:
                for cell in row:
                    _walk_inlines(cell, out)


def math_sources(text: str) -> list[str]:
    """TeX source of every formula in ``text``, in order."""
    return [n.tex for n in iter_inlines(parse(text)) if isinstance(n, Math)]


def has_math(text: str) -> bool:
    return "$" in text and bool(math_sources(text))


def to_plain(text: str, math: Callable[[str, bool], str] | None = None) -> str:
    """Text without Markdown markup; formulas via ``math(tex, display)`` or kept as ``$tex$``."""
    if math is None:
        return _plain_default(text)
    return _render_plain(parse(text), math)


MathFn = Callable[[str, bool], str]


def _plain_math(tex: str, display: bool) -> str:
    return f"$${tex}$$" if display else f"${tex}$"


def _render_plain(blocks: Sequence[Block], math: MathFn | None) -> str:
    return "\n".join(_plain_blocks(blocks, math or _plain_math))


def _plain_inlines(nodes: Sequence[Inline], m: MathFn) -> str:
    parts: list[str] = []
    for n in nodes:
        if isinstance(n, Text):
            parts.append(n.text)
        elif isinstance(n, Math):
            parts.append(m(n.tex, n.display))
        elif isinstance(n, Code):
            parts.append(n.text)
        elif isinstance(n, Emph | Strong):
            parts.append(_plain_inlines(n.children, m))
        elif isinstance(n, LineBreak):
            parts.append("\n")
    return "".join(parts)


def _plain_blocks(bs: Sequence[Block], m: MathFn) -> list[str]:
    lines: list[str] = []
    for b in bs:
        if isinstance(b, Paragraph | Heading):
            lines.append(_plain_inlines(b.inlines, m))
        elif isinstance(b, MathBlock):
            lines.append(m(b.tex, True))
        elif isinstance(b, CodeBlock):
            lines.append(b.text)
        elif isinstance(b, ListBlock):
            for k, item in enumerate(b.items):
                bullet = f"{b.start + k}." if b.ordered else "-"
                lines.append(f"{bullet} " + " ".join(_plain_blocks(item, m)))
        elif isinstance(b, Table):
            lines.append(" | ".join(_plain_inlines(c, m) for c in b.header))
            lines.extend(" | ".join(_plain_inlines(c, m) for c in row) for row in b.rows)
    return lines


def to_html(text: str, math: Callable[[str, bool], str] | None = None, *, inline: bool = False) -> str:
    """HTML for ``text``: all user text escaped; formulas via ``math(tex, display)``.

    The default math renderer emits ``\\( … \\)`` / ``\\[ … \\]`` (escaped TeX), which MathJax,
    KaTeX and Moodle's TeX filter understand. ``inline=True`` drops the outer ``<p>`` of a
    single paragraph (for option texts).
    """
    if math is None:
        return _html_default(text, inline)
    return _render_html(parse(text), math, inline)


def _render_html(blocks: Sequence[Block], math: MathFn | None, inline: bool) -> str:
    m = math or _html_math
    if inline and len(blocks) == 1 and isinstance(blocks[0], Paragraph):
        return _html_inlines(blocks[0].inlines, m)
    return _html_blocks(blocks, m)


def _html_math(tex: str, display: bool) -> str:
    esc = html.escape(tex, quote=False)
    return f"\\[{esc}\\]" if display else f"\\({esc}\\)"


def _html_inlines(nodes: Sequence[Inline], m: MathFn) -> str:
    parts: list[str] = []
    for n in nodes:
        if isinstance(n, Text):
            parts.append(html.escape(n.text, quote=False))
        elif isinstance(n, Math):
            parts.append(m(n.tex, n.display))
        elif isinstance(n, Code):
            parts.append(f"<code>{html.escape(n.text, quote=False)}</code>")
        elif isinstance(n, Emph):
            parts.append(f"<em>{_html_inlines(n.children, m)}</em>")
        elif isinstance(n, Strong):
            parts.append(f"<strong>{_html_inlines(n.children, m)}</strong>")
        elif isinstance(n, LineBreak):
            parts.append("<br/>")
    return "".join(parts)


def _html_blocks(bs: Sequence[Block], m: MathFn) -> str:
    parts: list[str] = []
    for b in bs:
        if isinstance(b, Paragraph):
            parts.append(f"<p>{_html_inlines(b.inlines, m)}</p>")
        elif isinstance(b, Heading):
            parts.append(f"<h{b.level}>{_html_inlines(b.inlines, m)}</h{b.level}>")
        elif isinstance(b, MathBlock):
            parts.append(f"<p>{m(b.tex, True)}</p>")
        elif isinstance(b, CodeBlock):
            parts.append(f"<pre><code>{html.escape(b.text, quote=False)}</code></pre>")
        elif isinstance(b, ListBlock):
            tag = "ol" if b.ordered else "ul"
            start = f' start="{b.start}"' if b.ordered and b.start != 1 else ""
            items = "".join(f"<li>{_html_blocks(item, m)}</li>" for item in b.items)
            parts.append(f"<{tag}{start}>{items}</{tag}>")
        elif isinstance(b, Table):
            head = "".join(f"<th>{_html_inlines(c, m)}</th>" for c in b.header)
            body = "".join(
                "<tr>" + "".join(f"<td>{_html_inlines(c, m)}</td>" for c in row) + "</tr>"
                for row in b.rows
            )
            parts.append(f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
    return "".join(parts)


# With the default math renderer, rendering never creates, drops or reorders a digit: a
# number-template's output, split at its "0" placeholders, is filled with the text's numbers
# in document order (the same order ``_fill_block`` uses). So variants that differ only in
# their numbers render their template once. Ordered lists (their start number) and a
# placeholder count that does not match take the ordinary path.


def _has_ordered_list(blocks: Sequence[Block]) -> bool:
    for b in blocks:
        if isinstance(b, ListBlock) and (b.ordered or any(_has_ordered_list(i) for i in b.items)):
            return True
    return False


@lru_cache(maxsize=4096)
def _template_pieces(template: str, html_out: bool, inline: bool) -> tuple[str, ...] | None:
    tree = _parse_template(template)
    if _has_ordered_list(tree):
        return None
    out = _render_html(tree, None, inline) if html_out else _render_plain(tree, None)
    return tuple(out.split("0"))


def _by_template(text: str, html_out: bool, inline: bool) -> str | None:
    found = _template_of(text)
    if found is None:
        return None
    template, numbers = found
    pieces = _template_pieces(template, html_out, inline)
    if pieces is None or len(pieces) != len(numbers) + 1:
        return None
    out = list(pieces) * 2  # any list of the right length; overwritten below
    del out[2 * len(numbers) + 1 :]
    out[0::2] = pieces
    out[1::2] = numbers
    return "".join(out)


@lru_cache(maxsize=16384)
def _html_default(text: str, inline: bool) -> str:
    filled = _by_template(text, True, inline)
    return filled if filled is not None else _render_html(parse(text), None, inline)


@lru_cache(maxsize=16384)
def _plain_default(text: str) -> str:
    filled = _by_template(text, False, False)
    return filled if filled is not None else _render_plain(parse(text), None)


def tree_as_data(text: str) -> list[Any]:
    """A JSON-friendly dump of the tree (for debugging and golden tests)."""
    from dataclasses import asdict

    return [{"kind": type(b).__name__, **asdict(b)} for b in parse(text)]

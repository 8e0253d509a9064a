"""Typesetting item text for reportlab: Markdown + math → flowables with math on the baseline.

reportlab's ``Paragraph`` cannot hold inline vector formulas, so item text is laid out here:
words and formulas are atoms, lines break greedily at spaces, and each formula's glyphs are
drawn as text in the embedded fonts (see :mod:`quizgen.render.mathtext`). Nothing from the
item is ever interpreted as reportlab markup — text is drawn with ``drawString`` — so user
text cannot inject markup. (Where ``Paragraph`` is used for our own header text, callers
escape it with :func:`esc`.)
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any
from xml.sax.saxutils import escape

from reportlab.lib.styles import ParagraphStyle
from reportlab.pdfbase import pdfmetrics
from reportlab.pdfbase.ttfonts import TTFont
from reportlab.pdfgen.canvas import Canvas
from reportlab.platypus import Flowable, Preformatted, Spacer, Table, TableStyle

from quizgen import markup
from quizgen.errors import RenderError
from quizgen.render.fonts import (
    MONO,
    SANS,
    SANS_BOLD,
    SERIF,
    SERIF_BOLD,
    SERIF_BOLD_ITALIC,
    SERIF_ITALIC,
    TEXT_FONTS,
    font_dir,
    register_text_font,
)
from quizgen.render.mathtext import (
    MathBox,
    display_style,
    inline_style,
    layout,
    split_lines,
)


def esc(text: str) -> str:
    """Escape text for reportlab paragraph markup."""
    return escape(text, {'"': "&quot;"})


@lru_cache(maxsize=1)
def register_fonts() -> None:
    """Register the DejaVu text fonts (embedded, subset) and the serif family."""
    from reportlab.lib.fonts import addMapping

    for name in TEXT_FONTS:
        register_text_font(name)
    addMapping(SERIF, 0, 0, SERIF)
    addMapping(SERIF, 1, 0, SERIF_BOLD)
    addMapping(SERIF, 0, 1, SERIF_ITALIC)
    addMapping(SERIF, 1, 1, SERIF_BOLD_ITALIC)


_MATH_FONTS: dict[str, str] = {}


def math_font(file_name: str) -> str:
    """The reportlab name of one of matplotlib's math font files (registered on first use)."""
    name = _MATH_FONTS.get(file_name)
    if name is None:
        path = font_dir() / file_name
        if not path.is_file() or "/" in file_name:
            raise RenderError(f"math font {file_name!r} is missing from matplotlib's data")
        name = "QZM-" + file_name.rsplit(".", 1)[0]
        pdfmetrics.registerFont(TTFont(name, str(path)))
        _MATH_FONTS[file_name] = name
    return name


def draw_math(canv: Canvas, box: MathBox, x: float, baseline: float) -> None:
    """Draw a laid-out formula with its baseline at ``baseline`` (glyphs as text)."""
    writer = _TextWriter(canv)
    writer.math(box, x, baseline)
    writer.finish()


class _TextWriter:
    """Collects words and glyphs into one PDF text object (fewer operators, faster files).

    Words in the same font that follow each other at a normal space are merged into one
    string, so the text layer reads naturally ("the pendulum swings", not "thependulum").
    """

    def __init__(self, canv: Canvas) -> None:
        self.canv = canv
        self.t = canv.beginText()
        self.font: tuple[str, float] | None = None
        self.run: list[str] = []
        self.run_font: tuple[str, float] | None = None
        self.run_start: tuple[float, float] = (0.0, 0.0)
        self.run_end = 0.0
        self.rules: list[tuple[float, float, float, float]] = []

    def _set_font(self, font: tuple[str, float]) -> None:
        if font != self.font:
            self.t.setFont(*font)
            self.font = font

    def flush(self) -> None:
        if self.run and self.run_font is not None:
            self._set_font(self.run_font)
            self.t.setTextOrigin(*self.run_start)
            self.t.textOut("".join(self.run))
        self.run = []
        self.run_font = None

    def word(self, text: str, font: str, size: float, x: float, y: float, width: float) -> None:
        key = (font, size)
        if self.run and key == self.run_font and abs(y - self.run_start[1]) < 0.01:
            gap = x - self.run_end
            space = pdfmetrics.stringWidth(" ", font, size)
            if abs(gap) < 0.05:
                self.run.append(text)
                self.run_end = x + width
                return
            if abs(gap - space) < 0.05:
                self.run.append(" " + text)
                self.run_end = x + width
                return
        self.flush()
        self.run = [text]
        self.run_font = key
        self.run_start = (x, y)
        self.run_end = x + width

    def math(self, box: MathBox, x: float, baseline: float) -> None:
        self.flush()
        for file_name, size, char, gx, gy in box.glyphs:
            self._set_font((math_font(file_name), size))
            self.t.setTextOrigin(x + gx, baseline + gy)
            self.t.textOut(char)
        for rx, ry, rw, rh in box.rules:
            self.rules.append((x + rx, baseline + ry, rw, max(rh, 0.4)))

    def finish(self) -> None:
        self.flush()
        if self.font is not None:
            self.canv.drawText(self.t)
        for rx, ry, rw, rh in self.rules:
            self.canv.rect(rx, ry, rw, rh, stroke=0, fill=1)


# --- styles ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class TextStyle:
    size: float = 10.5
    leading: float = 14.0
    font: str = SERIF
    bold: str = SERIF_BOLD
    italic: str = SERIF_ITALIC
    bold_italic: str = SERIF_BOLD_ITALIC
    align: str = "justify"  # left | justify | center
    space_after: float = 3.0

    @property
    def math_size(self) -> float:
        return self.size


BODY = TextStyle()
OPTION = TextStyle(size=10.5, leading=13.5, align="left", space_after=0.0)
SMALL = TextStyle(size=9.0, leading=11.5, align="left", space_after=2.0)


# --- atoms and lines ------------------------------------------------------------------------


@dataclass
class _Word:
    text: str
    font: str
    size: float
    width: float


@dataclass
class _Formula:
    box: MathBox

    @property
    def width(self) -> float:
        return self.box.width


@dataclass
class _Space:
    width: float


@dataclass
class _Break:
    pass


_Atom = _Word | _Formula | _Space | _Break


@dataclass
class _Line:
    atoms: list[tuple[float, _Word | _Formula]] = field(default_factory=list)
    width: float = 0.0
    ascent: float = 0.0
    descent: float = 0.0
    spaces: int = 0
    last: bool = False
    space_positions: list[int] = field(default_factory=list)


def _font_for(style: TextStyle, bold: bool, italic: bool) -> str:
    if bold and italic:
        return style.bold_italic
    if bold:
        return style.bold
    if italic:
        return style.italic
    return style.font


_SPLIT = re.compile(r"(\s+)")


def _atoms(inlines: Sequence[markup.Inline], style: TextStyle, context: str) -> list[_Atom]:
    """Atoms of a run of inlines (cached by content: stems repeat across sets and documents)."""
    try:
        return _atoms_cached(tuple(inlines), style)
    except RenderError as exc:
        raise RenderError(f"{context}: {exc.message}") from None


@lru_cache(maxsize=20000)
def _atoms_cached(inlines: tuple[markup.Inline, ...], style: TextStyle) -> list[_Atom]:
    out: list[_Atom] = []
    space_w = pdfmetrics.stringWidth(" ", style.font, style.size)

    def add_text(text: str, font: str, size: float) -> None:
        for part in _SPLIT.split(text):
            if not part:
                continue
            if part.isspace():
                if out and not isinstance(out[-1], _Space | _Break):
                    out.append(_Space(space_w))
            else:
                out.append(_Word(part, font, size, pdfmetrics.stringWidth(part, font, size)))

    def walk(nodes: Sequence[markup.Inline], bold: bool, italic: bool) -> None:
        for n in nodes:
            if isinstance(n, markup.Text):
                add_text(n.text, _font_for(style, bold, italic), style.size)
            elif isinstance(n, markup.Code):
                add_text(n.text, MONO, style.size * 0.92)
            elif isinstance(n, markup.Math):
                for k, line in enumerate(split_lines(n.tex)):
                    if k:
                        out.append(_Break())
                    out.append(_Formula(layout(inline_style(line), style.math_size)))
            elif isinstance(n, markup.Emph):
                walk(n.children, bold, True)
            elif isinstance(n, markup.Strong):
                walk(n.children, True, italic)
            elif isinstance(n, markup.LineBreak):
                out.append(_Break())

    walk(inlines, False, False)
    while out and isinstance(out[-1], _Space):
        out.pop()
    return out


def _metrics(atom: _Word | _Formula) -> tuple[float, float]:
    if isinstance(atom, _Word):
        face = pdfmetrics.getFont(atom.font).face
        return face.ascent / 1000 * atom.size * 0.92, -face.descent / 1000 * atom.size * 0.9
    return atom.box.height, atom.box.depth


_BREAK_CACHE: dict[tuple[int, float], tuple[list[_Atom], list[_Line]]] = {}


def _break_cached(atoms: list[_Atom], width: float) -> list[_Line]:
    """Line breaking memoised per atom list (shared by the atom cache) and width."""
    key = (id(atoms), round(width, 3))
    hit = _BREAK_CACHE.get(key)
    if hit is not None and hit[0] is atoms:
        return hit[1]
    lines = break_lines(atoms, width)
    if len(_BREAK_CACHE) > 50000:
        _BREAK_CACHE.clear()
    _BREAK_CACHE[key] = (atoms, lines)
    return lines


def break_lines(atoms: Sequence[_Atom], width: float) -> list[_Line]:
    """Greedy line breaking at spaces (a word or formula wider than the line overflows)."""
    lines: list[_Line] = []
    line = _Line()
    pending_space = 0.0
    # Build word groups: atoms joined without spaces must stay together ("$v$." or "(a)").
    groups: list[tuple[float, list[_Word | _Formula], bool]] = []  # (space before, atoms, brk)
    cur: list[_Word | _Formula] = []
    for a in atoms:
        if isinstance(a, _Space):
            if cur:
                groups.append((pending_space, cur, False))
                cur = []
            pending_space = a.width
        elif isinstance(a, _Break):
            if cur:
                groups.append((pending_space, cur, False))
                cur = []
            groups.append((0.0, [], True))
            pending_space = 0.0
        else:
            if not cur and not groups:
                pending_space = 0.0
            cur.append(a)
    if cur:
        groups.append((pending_space, cur, False))

    def finish(last: bool) -> None:
        nonlocal line
        line.last = last
        lines.append(line)
        line = _Line()

    for space, group, brk in groups:
        if brk:
            finish(True)
            continue
        gw = sum(a.width for a in group)
        lead = space if line.atoms else 0.0
        if line.atoms and line.width + lead + gw > width + 0.01:
            finish(False)
            lead = 0.0
        x = line.width + lead
        if lead:
            line.spaces += 1
            line.space_positions.append(len(line.atoms))
        for a in group:
            line.atoms.append((x, a))
            asc, desc = _metrics(a)
            line.ascent = max(line.ascent, asc)
            line.descent = max(line.descent, desc)
            x += a.width
        line.width = x
    if line.atoms or not lines:
        finish(True)
    return lines


def _draw_atom(out: _TextWriter, atom: _Word | _Formula, x: float, baseline: float) -> None:
    if isinstance(atom, _Word):
        out.word(atom.text, atom.font, atom.size, x, baseline, atom.width)
    else:
        out.math(atom.box, x, baseline)


# --- flowables ------------------------------------------------------------------------------


class RichParagraph(Flowable):  # type: ignore[misc]
    """One paragraph of item text, with optional hanging ``label`` and right-hand ``tag``."""

    def __init__(
        self,
        inlines: Sequence[markup.Inline],
        style: TextStyle = BODY,
        *,
        label: str = "",
        label_width: float = 0.0,
        tag: str = "",
        tag_width: float = 0.0,
        label_font: str | None = None,
        context: str = "text",
        center: bool = False,
    ) -> None:
        super().__init__()
        self.style = style
        self.label = label
        self.label_width = label_width
        self.tag = tag
        self.tag_width = tag_width
        self.label_font = label_font or style.bold
        self.center = center
        self._atoms = _atoms(inlines, style, context)
        self._lines: list[_Line] = []
        self._gaps: list[float] = []
        self.width = 0.0
        self.height = 0.0

    def natural_width(self) -> float:
        """Width of the text on one unbroken line (plus label)."""
        lines = break_lines(self._atoms, 1e9)
        return max((ln.width for ln in lines), default=0.0) + self.label_width + self.tag_width

    def has_break(self) -> bool:
        return any(isinstance(a, _Break) for a in self._atoms)

    def wrap(self, avail_width: float, avail_height: float) -> tuple[float, float]:
        text_width = max(avail_width - self.label_width - self.tag_width, 20.0)
        if self._lines and abs(text_width - getattr(self, "_text_width", -1.0)) < 1e-6:
            return self.width, self.height
        fixed: list[_Line] | None = getattr(self, "_fixed", None)
        self._lines = fixed if fixed is not None else _break_cached(self._atoms, text_width)
        st = self.style
        self._gaps = []
        total = 0.0
        for k, ln in enumerate(self._lines):
            asc = max(ln.ascent, st.size * 0.75)
            if k == 0:
                gap = max(asc, st.leading - st.size * 0.25)
            else:
                prev = self._lines[k - 1]
                prev_desc = max(prev.descent, st.size * 0.22)
                gap = max(st.leading, prev_desc + asc + 1.5)
            self._gaps.append(gap)
            total += gap
        last_desc = max(self._lines[-1].descent, st.size * 0.22) if self._lines else 0.0
        self.width = avail_width
        self.height = total + last_desc + 1.0
        self._text_width = text_width
        return self.width, self.height

    def split(self, avail_width: float, avail_height: float) -> list[Flowable]:
        """Split between lines (only paragraphs taller than what is left get here)."""
        self.wrap(avail_width, avail_height)
        used, n = 0.0, 0
        for gap in self._gaps:
            if used + gap + self.style.size * 0.3 > avail_height:
                break
            used += gap
            n += 1
        if n == 0 or n >= len(self._lines):
            return []
        first, rest = self._clone(self._lines[:n], True), self._clone(self._lines[n:], False)
        return [first, rest]

    def _clone(self, lines: list[_Line], keep_label: bool) -> RichParagraph:
        part = RichParagraph((), self.style, label=self.label if keep_label else "",
                             label_width=self.label_width, tag=self.tag if keep_label else "",
                             tag_width=self.tag_width, label_font=self.label_font,
                             center=self.center)
        part._fixed = lines
        return part

    def draw(self) -> None:
        canv: Canvas = self.canv
        canv.saveState()
        out = _TextWriter(canv)
        y = self.height
        x0 = self.label_width
        st = self.style
        for k, ln in enumerate(self._lines):
            y -= self._gaps[k]
            extra = 0.0
            shift = 0.0
            if self.center or st.align == "center":
                shift = max((self._text_width - ln.width) / 2, 0.0)
            elif st.align == "justify" and not ln.last and ln.spaces:
                slack = self._text_width - ln.width
                if 0 < slack < self._text_width * 0.2:
                    extra = min(slack / ln.spaces, st.size * 0.45)
            if k == 0 and self.label:  # first, so the text layer reads "1. The stem …"
                lw = pdfmetrics.stringWidth(self.label, self.label_font, st.size)
                out.word(self.label, self.label_font, st.size, 0, y, lw)
                out.flush()
            bump = 0.0
            next_space = 0
            for idx, (ax, atom) in enumerate(ln.atoms):
                while next_space < len(ln.space_positions) and ln.space_positions[next_space] <= idx:
                    bump += extra
                    next_space += 1
                _draw_atom(out, atom, x0 + shift + ax + bump, y)
            if k == 0 and self.tag:
                out.flush()
                tw = pdfmetrics.stringWidth(self.tag, st.font, st.size * 0.9)
                out.word(self.tag, st.font, st.size * 0.9, self.width - tw, y, tw)
                out.flush()
        out.finish()
        canv.restoreState()


class DisplayMath(Flowable):  # type: ignore[misc]
    """A display formula (one or more lines), centred in the text column."""

    def __init__(self, tex: str, style: TextStyle = BODY, *, indent: float = 0.0,
                 context: str = "text") -> None:
        super().__init__()
        self.indent = indent
        size = style.size * 1.04
        try:
            self.boxes = [layout(display_style(line), size) for line in split_lines(tex)]
        except RenderError as exc:
            raise RenderError(f"{context}: {exc.message}") from None
        self.gap = 4.0
        self.width = 0.0
        self.height = sum(b.height + b.depth + self.gap for b in self.boxes) + self.gap

    def wrap(self, avail_width: float, avail_height: float) -> tuple[float, float]:
        self.width = avail_width
        return self.width, self.height

    def draw(self) -> None:
        y = self.height - self.gap
        column = self.width - self.indent
        out = _TextWriter(self.canv)
        for b in self.boxes:
            y -= b.height
            x = self.indent + max((column - b.width) / 2, 0.0)
            out.math(b, x, y)
            y -= b.depth + self.gap
        out.finish()


def _code_style(style: TextStyle) -> ParagraphStyle:
    return ParagraphStyle("code", fontName=MONO, fontSize=style.size * 0.85,
                          leading=style.leading * 0.9)


def markup_flowables(
    text: str,
    style: TextStyle = BODY,
    *,
    context: str = "text",
    width: float | None = None,
    first_label: str = "",
    label_width: float = 0.0,
    first_tag: str = "",
    tag_width: float = 0.0,
) -> list[Flowable]:
    """Flowables for item text; the first paragraph may carry a hanging label and a tag."""
    register_fonts()
    return _render_blocks(
        markup.parse(text), style, context, first_label, label_width, first_tag, tag_width
    )


def _render_blocks(
    blocks: Sequence[markup.Block],
    style: TextStyle,
    context: str,
    first_label: str = "",
    label_width: float = 0.0,
    first_tag: str = "",
    tag_width: float = 0.0,
) -> list[Flowable]:
    out: list[Flowable] = []
    labelled = False

    def para(inlines: Sequence[markup.Inline], st: TextStyle = style) -> RichParagraph:
        nonlocal labelled
        kwargs: dict[str, Any] = {"label_width": label_width, "tag_width": tag_width}
        if not labelled:
            kwargs.update(label=first_label, tag=first_tag)
            labelled = True
        return RichParagraph(inlines, st, context=context, **kwargs)

    for block in blocks:
        if isinstance(block, markup.Paragraph):
            out.append(para(block.inlines))
        elif isinstance(block, markup.Heading):
            out.append(para((markup.Strong(block.inlines),)))
        elif isinstance(block, markup.MathBlock):
            if not labelled and (first_label or first_tag):
                out.append(para((markup.Text(""),)))
            out.append(DisplayMath(block.tex, style, indent=label_width, context=context))
        elif isinstance(block, markup.CodeBlock):
            out.append(Preformatted(block.text, _code_style(style), leftIndent=label_width))
        elif isinstance(block, markup.ListBlock):
            if not labelled and (first_label or first_tag):
                out.append(para((markup.Text(""),)))
            rows = []
            for k, item_blocks in enumerate(block.items):
                bullet = f"{block.start + k}." if block.ordered else "•"
                cell = _render_blocks(item_blocks, style, context)
                rows.append([RichParagraph((markup.Text(bullet),), style), cell])
            t = Table(rows, colWidths=[style.size * 1.8, None], hAlign="LEFT")
            t.setStyle(TableStyle([
                ("VALIGN", (0, 0), (-1, -1), "TOP"),
                ("LEFTPADDING", (0, 0), (-1, -1), 0),
                ("RIGHTPADDING", (0, 0), (-1, -1), 2),
                ("TOPPADDING", (0, 0), (-1, -1), 0),
                ("BOTTOMPADDING", (0, 0), (-1, -1), 1),
            ]))
            out.append(_Indented(t, label_width))
        elif isinstance(block, markup.Table):
            if not labelled and (first_label or first_tag):
                out.append(para((markup.Text(""),)))
            data = [[RichParagraph(c, SMALL, context=context) for c in block.header]]
            data += [[RichParagraph(c, SMALL, context=context) for c in row] for row in block.rows]
            t = Table(data, hAlign="CENTER", repeatRows=1)
            t.setStyle(TableStyle([
                ("GRID", (0, 0), (-1, -1), 0.5, "#444444"),
                ("BACKGROUND", (0, 0), (-1, 0), "#eeeeee"),
                ("VALIGN", (0, 0), (-1, -1), "MIDDLE"),
                ("TOPPADDING", (0, 0), (-1, -1), 2),
                ("BOTTOMPADDING", (0, 0), (-1, -1), 3),
            ]))
            out.append(_Indented(t, label_width))
        out.append(Spacer(1, style.space_after))
    if out and isinstance(out[-1], Spacer):
        out.pop()
    if not out and (first_label or first_tag):
        out.append(para((markup.Text(""),)))
    return out


class _Indented(Flowable):  # type: ignore[misc]
    """Shift a flowable right by ``indent`` points."""

    def __init__(self, inner: Flowable, indent: float) -> None:
        super().__init__()
        self.inner = inner
        self.indent = indent
        self.width = 0.0
        self.height = 0.0

    def wrap(self, avail_width: float, avail_height: float) -> tuple[float, float]:
        w, h = self.inner.wrap(avail_width - self.indent, avail_height)
        self.width, self.height = w + self.indent, h
        return self.width, self.height

    def draw(self) -> None:
        self.inner.drawOn(self.canv, self.indent, 0)


def inline_width(text: str, style: TextStyle = OPTION, context: str = "text") -> float | None:
    """Width of a one-paragraph text on a single line; None if it has blocks or breaks."""
    blocks = markup.parse(text)
    if len(blocks) != 1 or not isinstance(blocks[0], markup.Paragraph):
        return None
    p = RichParagraph(blocks[0].inlines, style, context=context)
    return None if p.has_break() else p.natural_width()


def label_atoms_width(text: str, style: TextStyle) -> tuple[list[tuple[float, Any]], float, float, float]:
    """Atoms of a one-line label (for figures): positions, width, ascent, descent."""
    register_fonts()
    blocks = markup.parse(text)
    inlines = blocks[0].inlines if blocks and isinstance(blocks[0], markup.Paragraph) else ()
    lines = break_lines(_atoms(inlines, style, "figure label"), 1e9)
    ln = lines[0]
    return list(ln.atoms), ln.width, ln.ascent, ln.descent


def draw_atoms(canv: Canvas, atoms: list[tuple[float, Any]], x: float, baseline: float) -> None:
    out = _TextWriter(canv)
    for ax, atom in atoms:
        _draw_atom(out, atom, x + ax, baseline)
    out.finish()

# the font names live in quizgen.render.fonts; renderers may import them from here too
__all__ = [
    "BODY", "MONO", "OPTION", "SANS", "SANS_BOLD", "SERIF", "SERIF_BOLD", "SERIF_BOLD_ITALIC",
    "SERIF_ITALIC", "SMALL", "TextStyle", "esc", "inline_width", "markup_flowables",
    "register_fonts",
]

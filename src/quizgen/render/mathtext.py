"""LaTeX → laid-out glyphs with matplotlib's mathtext engine, drawn as real text by reportlab.

``layout(tex, size)`` returns a :class:`MathBox`: each glyph's font file, size, character and
position relative to the baseline, plus the rules (fraction bars, radical tops). The PDF
renderer draws the glyphs with ``drawString`` in the embedded DejaVu/STIX TrueType fonts
matplotlib ships, so formulas are vector, searchable text (θ, ∂, ∇ …), never bitmaps and
never TeX source. Layouts are cached by content (:mod:`quizgen.render.formula_cache`).

mathtext covers a TeX subset; :func:`normalise` rewrites common constructs it lacks
(``\\dfrac``, ``\\left\\lvert``, ``\\textbf``, ``\\displaystyle``, ``\\le`` …). A formula that still
cannot be parsed raises :class:`RenderError` — raw TeX is never printed.
"""

from __future__ import annotations

import os
import re
import threading
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from quizgen.errors import RenderError

LAYOUT_VERSION = 6  # 6: kerning at each glyph pair's own size (see _fontset)
FONTSET = "dejavuserif"
REFERENCE_SIZE = 10.0  # every formula is laid out once at this size and scaled to others

Glyph = tuple[str, float, str, float, float]  # font file name, size, char, x, y (y up)
Rule = tuple[float, float, float, float]  # x, y, width, height (y up from baseline)


@dataclass(frozen=True)
class MathBox:
    """A laid-out formula in points; ``height`` above and ``depth`` below the baseline."""

    width: float
    height: float
    depth: float
    glyphs: tuple[Glyph, ...]
    rules: tuple[Rule, ...]

    def to_data(self) -> dict[str, Any]:
        return {
            "w": self.width,
            "h": self.height,
            "d": self.depth,
            "g": [list(g) for g in self.glyphs],
            "r": [list(r) for r in self.rules],
        }

    @classmethod
    def from_data(cls, data: dict[str, Any]) -> MathBox:
        return cls(
            width=float(data["w"]),
            height=float(data["h"]),
            depth=float(data["d"]),
            glyphs=tuple((str(f), float(s), str(c), float(x), float(y)) for f, s, c, x, y in data["g"]),
            rules=tuple((float(a), float(b), float(c), float(d)) for a, b, c, d in data["r"]),
        )

    def scaled(self, factor: float) -> MathBox:
        """The same layout magnified (formulas are laid out once, at REFERENCE_SIZE)."""
        if factor == 1.0:
            return self
        f = factor
        return MathBox(
            width=self.width * f,
            height=self.height * f,
            depth=self.depth * f,
            glyphs=tuple((n, sz * f, c, x * f, y * f) for n, sz, c, x, y in self.glyphs),
            rules=tuple((x * f, y * f, w * f, h * f) for x, y, w, h in self.rules),
        )

    def fonts(self) -> set[str]:
        return {g[0] for g in self.glyphs}

    def text(self) -> str:
        return "".join(g[2] for g in self.glyphs)


# --- normalisation --------------------------------------------------------------------------

_SIMPLE = [
    (re.compile(r"\\(?:displaystyle|textstyle|scriptstyle|limits|nolimits|nonumber|notag)(?![A-Za-z])"), ""),
    (re.compile(r"\\(?:tag|label)\{[^{}]*\}"), ""),
    (re.compile(r"\\tfrac(?![A-Za-z])"), r"\\frac"),
    (re.compile(r"\\(?:big|Big|bigg|Bigg)[lrm]?(?![A-Za-z])"), ""),
    (re.compile(r"\\(?:lvert|rvert|vert)(?![A-Za-z])"), "|"),
    (re.compile(r"\\(?:lVert|rVert)(?![A-Za-z])"), r"\\Vert "),
    (re.compile(r"\\textbf(?![A-Za-z])"), r"\\mathbf"),
    (re.compile(r"\\textit(?![A-Za-z])"), r"\\mathit"),
    (re.compile(r"\\(?:textrm|textup|textnormal|mbox)(?![A-Za-z])"), r"\\mathrm"),
    (re.compile(r"\\le(?![A-Za-z])"), r"\\leq "),
    (re.compile(r"\\ge(?![A-Za-z])"), r"\\geq "),
    (re.compile(r"\\implies(?![A-Za-z])"), r"\\Rightarrow "),
    (re.compile(r"\\iff(?![A-Za-z])"), r"\\Leftrightarrow "),
    (re.compile(r"\\(?:underbrace|overbrace)(?![A-Za-z])"), ""),
    (re.compile(r"\\(?:bm|pmb)(?![A-Za-z])"), r"\\boldsymbol"),
    (re.compile(r"\\ensuremath(?![A-Za-z])"), ""),
    (re.compile(r"\\(?:mathrm|text)\{\s*\}"), ""),
    (re.compile(r"\\ "), r"\\ "),
    (re.compile(r"~"), r"\\ "),
    (re.compile(r"\\begin\{(?:aligned|align\*?|gathered|split|array\}\{[^}]*)\}|\\end\{(?:aligned|align\*?|gathered|split|array)\}"), ""),
]


def _arg(s: str, i: int) -> tuple[str, int] | None:
    """The TeX argument at ``s[i:]`` (braced group or single token) and the index after it."""
    while i < len(s) and s[i] == " ":
        i += 1
    if i >= len(s):
        return None
    if s[i] == "{":
        depth = 0
        for j in range(i, len(s)):
            depth += {"{": 1, "}": -1}.get(s[j], 0)
            if depth == 0:
                return s[i + 1 : j], j + 1
        return None
    if s[i] == "\\":
        m = re.match(r"\\(?:[A-Za-z]+|.)", s[i:])
        if m is None:
            return None
        return m.group(0), i + len(m.group(0))
    return s[i], i + 1


_ONE_ARG = ("mathbf", "mathrm", "mathit", "mathsf", "mathtt", "mathcal", "mathbb", "mathfrak",
            "boldsymbol", "text", "operatorname", "overline", "vec", "hat", "bar", "dot", "ddot",
            "tilde", "widehat", "widetilde", "overrightarrow", "overleftarrow")
_NARGS = {"frac": 2, "dfrac": 2, "overset": 2, "underset": 2, "binom": 2, "xrightarrow": 1, "xleftarrow": 1,
          **dict.fromkeys(_ONE_ARG, 1)}


def _brace(tex: str) -> str:
    """Brace unbraced arguments (``\\frac12`` → ``\\frac{1}{2}``), rewrite ``\\xrightarrow``."""
    out: list[str] = []
    i = 0
    pattern = re.compile(r"\\(" + "|".join(_NARGS) + r")(?![A-Za-z])")
    while True:
        m = pattern.search(tex, i)
        if m is None:
            out.append(tex[i:])
            return "".join(out)
        out.append(tex[i : m.start()])
        name = m.group(1)
        j = m.end()
        args: list[str] = []
        for _ in range(_NARGS[name]):
            got = _arg(tex, j)
            if got is None:
                break
            args.append(_brace(got[0]))
            j = got[1]
        if len(args) < _NARGS[name]:
            out.append(tex[m.start() : j])
        elif name in ("xrightarrow", "xleftarrow"):
            arrow = "rightarrow" if name == "xrightarrow" else "leftarrow"
            out.append(f"\\overset{{{args[0]}}}{{\\{arrow}}}")
        else:
            out.append(f"\\{name}" + "".join(f"{{{a}}}" for a in args))
        i = j


def normalise(tex: str) -> str:
    """Rewrite TeX constructs mathtext lacks into ones it has."""
    out = tex.strip()
    for pattern, repl in _SIMPLE:
        out = pattern.sub(repl, out)
    out = _brace(out.replace("&", ""))
    return out.strip()


def display_style(tex: str) -> str:
    """TeX's display style for a display formula: outer fractions become ``\\dfrac``.

    Fraction arguments and sub/superscripts keep the smaller text style, as in TeX; groups
    such as ``\\sqrt{…}`` or ``\\left( … \\right)`` stay in display style.
    """
    out: list[str] = []
    i = 0
    while i < len(tex):
        m = re.match(r"\\d?frac(?![A-Za-z])", tex[i:])
        if m:
            a = _arg(tex, i + len(m.group(0)))
            b = _arg(tex, a[1]) if a else None
            if a and b:
                out.append(f"\\dfrac{{{a[0]}}}{{{b[0]}}}")
                i = b[1]
                continue
        ch = tex[i]
        if ch in "^_":
            a = _arg(tex, i + 1)
            if a:
                out.append(f"{ch}{{{a[0]}}}")
                i = a[1]
                continue
        if ch == "{":
            a = _arg(tex, i)
            if a:
                out.append("{" + display_style(a[0]) + "}")
                i = a[1]
                continue
        if ch == "\\":
            cmd = re.match(r"\\(?:[A-Za-z]+|.)", tex[i:])
            token = cmd.group(0) if cmd else ch
            out.append(token)
            i += len(token)
            continue
        out.append(ch)
        i += 1
    return "".join(out)


# commands after which a fraction is not multiplied by what follows (operators, spacing …)
_NOT_A_FACTOR = frozenset(
    "cdot times pm mp div leq geq le ge ne neq approx equiv sim simeq propto to rightarrow "
    "Rightarrow leftarrow quad qquad right rangle rvert rVert Vert mid , ; : ! text mathrm "
    "end".split()
)
_SUM_OPERATOR = re.compile(r"[+\-]|\\pm(?![A-Za-z])|\\mp(?![A-Za-z])")


def _top_level(tex: str) -> str:
    """``tex`` with the insides of braces and brackets emptied: its outermost level."""
    out: list[str] = []
    depth = 0
    for ch in tex:
        if ch in "{([":
            depth += 1
            if depth == 1:
                out.append(ch)
        elif ch in "})]":
            depth -= 1
            if depth == 0:
                out.append(ch)
        elif depth == 0:
            out.append(ch)
    return "".join(out)


def _wrapped(tex: str) -> bool:
    """Is the whole of ``tex`` one parenthesised group, ``(…)``?"""
    return tex.startswith("(") and tex.endswith(")") and _top_level(tex) == "()"


def _atoms(tex: str) -> list[str]:
    """The factors of a product at its outermost level (scripts stay with their base)."""
    atoms: list[str] = []
    i = 0
    while i < len(tex):
        ch = tex[i]
        if ch.isspace():
            i += 1
            continue
        if ch in "^_" and atoms:
            got = _arg(tex, i + 1)
            if got is None:
                break
            atoms[-1] += tex[i : got[1]]
            i = got[1]
            continue
        m = re.match(r"\\[A-Za-z]+|\\.|\d+(?:\.\d+)?|\{", tex[i:])
        if m is None:
            atoms.append(ch)
            i += 1
            continue
        token = m.group(0)
        if token == "{":
            got = _arg(tex, i)
            token = tex[i : got[1]] if got else tex[i:]
        elif token[1:] in _ONE_ARG:  # an accent or font command with its argument
            got = _arg(tex, i + len(token))
            if got is not None:
                token = tex[i : got[1]]
        if token.strip() in ("\\,", "\\;", "\\:", "\\!", "\\ "):
            i += len(token)
            continue
        atoms.append(token)
        i += len(token)
    return atoms


def _is_sum(tex: str) -> bool:
    """A sum or difference at the outermost level (a leading sign does not count)."""
    top = _top_level(tex).strip()
    for m in _SUM_OPERATOR.finditer(top):
        before = top[: m.start()].rstrip()
        if before and before[-1] not in "=<>,^_":
            return True
    return False


def _single_factor(tex: str) -> bool:
    """One symbol, number or group (a derivative's ``dt``, ``\\partial q_j`` counts as one)."""
    if _is_sum(tex) or re.search(r"\\(?:cdot|times)(?![A-Za-z])|/", _top_level(tex)):
        return False
    atoms = _atoms(tex)
    if len(atoms) == 2 and atoms[0].split("^")[0] in ("d", "\\partial", "\\mathrm{d}", "\\delta"):
        return True
    return len(atoms) <= 1


def _followed_by_factor(tex: str, j: int) -> bool:
    rest = tex[j:].lstrip()
    if not rest:
        return False
    if rest[0].isalnum() or rest[0] in "({[":
        return True
    m = re.match(r"\\([A-Za-z]+|.)", rest)
    return m is not None and m.group(1) not in _NOT_A_FACTOR


def inline_style(tex: str) -> str:
    """Inline fractions at full size, slashed: ``\\frac{a+b}{c}`` → ``(a+b)/c``.

    A text-style fraction shrinks its parts to 70 % of the body and their scripts to half of
    it — too small to read in an option (a Unicode ½ is smaller still). Inline math therefore
    writes every fraction with a solidus and the parentheses it needs: around a sum above it
    or a product below it, and around the whole when a factor follows (``(g/l) sin θ``).
    Display math keeps built-up fractions (:func:`display_style`).
    """
    if "frac" not in tex:
        return tex
    out: list[str] = []
    i = 0
    while i < len(tex):
        m = re.match(r"\\[dt]?frac(?![A-Za-z])", tex[i:])
        if m and not m.group(0).startswith("\\dfrac"):
            a = _arg(tex, i + len(m.group(0)))
            b = _arg(tex, a[1]) if a else None
            if a and b:
                num, den = inline_style(a[0]).strip(), inline_style(b[0]).strip()
                num = f"({num})" if _is_sum(num) and not _wrapped(num) else f"{{{num}}}"
                den = f"{{{den}}}" if _single_factor(den) or _wrapped(den) else f"({den})"
                piece = f"{num}/{den}"
                out.append(f"({piece})" if _followed_by_factor(tex, b[1]) else piece)
                i = b[1]
                continue
        out.append(tex[i])
        i += 1
    return "".join(out)


def split_lines(tex: str) -> list[str]:
    """Display math with ``\\\\`` line breaks (aligned environments) → one formula per line."""
    if len(tex) > _MEMO_MAX_CHARS:
        return list(_split_lines(tex))
    return list(_split_lines_memo(tex))


_MEMO_MAX_CHARS = 1000  # longer formulas are rare: not worth the memory of a cache entry


def _split_lines(tex: str) -> tuple[str, ...]:
    norm = normalise(tex)
    parts = [p.strip() for p in re.split(r"\\\\(?:\[[^\]]*\])?", norm)]
    return tuple(p for p in parts if p)


# A paper build asks for every formula's lines twice (pre-warming the cache, then typesetting)
_split_lines_memo = lru_cache(maxsize=8192)(_split_lines)


# --- layout ---------------------------------------------------------------------------------

_LOCK = threading.Lock()


def _after_fork_in_child() -> None:
    """A forked child opens its fonts afresh: a FreeType face reads its file through the
    descriptor it opened, whose offset a fork shares, so a face inherited from the parent
    read glyphs at the offsets its siblings (or the parent) had just moved to, now and then
    failing with "invalid outline". (matplotlib empties its own font cache the same way.)"""
    _LOCK.release()
    _fontset.cache_clear()


# No thread may be inside the parser when a limited worker is forked (the worker would
# inherit the lock held, and wait for it forever)
os.register_at_fork(before=_LOCK.acquire, after_in_parent=_LOCK.release,
                    after_in_child=_after_fork_in_child)


@lru_cache(maxsize=1)
def _parser() -> Any:
    from matplotlib import _mathtext

    return _mathtext.Parser()


@lru_cache(maxsize=1)
def _fonts_class() -> Any:
    """matplotlib's DejaVu Serif math fonts, kerning each pair at its own size.

    matplotlib asks FreeType for a pair's kerning at whatever size the shared font object was
    last set to: a glyph whose metrics are cached sets no size. That size is left by the last
    glyph looked up anywhere in the process (a superscript, another formula, a plot's text),
    so the same formula was laid out differently after different work — a paper built in a
    job's process differed from one built in the server. Here the size is set first."""
    from matplotlib import _mathtext

    class Fonts(_mathtext.DejaVuSerifFonts):
        def get_kern(self, font1: str, fontclass1: str, sym1: str, fontsize1: float,
                     font2: str, fontclass2: str, sym2: str, fontsize2: float,
                     dpi: float) -> float:
            if font1 != font2 or fontsize1 != fontsize2:
                return float(super().get_kern(font1, fontclass1, sym1, fontsize1, font2,
                                              fontclass2, sym2, fontsize2, dpi))
            key = (font1, fontclass1, sym1, fontclass2, sym2, fontsize1, dpi)
            kern = self._kerns.get(key)  # setting the size costs a tenth of a layout
            if kern is None:
                self._get_info(font1, fontclass1, sym1, fontsize1, dpi).font.set_size(
                    fontsize1, dpi)
                kern = self._kerns[key] = float(super().get_kern(
                    font1, fontclass1, sym1, fontsize1, font2, fontclass2, sym2, fontsize2,
                    dpi))
            return kern

        @property
        def _kerns(self) -> dict[tuple[Any, ...], float]:
            found: dict[tuple[Any, ...], float] | None = self.__dict__.get("_kern_memo")
            if found is None:
                found = self.__dict__["_kern_memo"] = {}
            return found

    return Fonts


@lru_cache(maxsize=16)
def _fontset(size: float) -> Any:
    from matplotlib.font_manager import FontProperties
    from matplotlib.ft2font import LoadFlags

    prop = FontProperties(size=size, math_fontfamily=FONTSET)
    return _fonts_class()(prop, LoadFlags.NO_HINTING)


def layout_uncached(tex: str, size: float) -> MathBox:
    """Lay out one formula (already on one line) at ``size`` points. 10–30 ms."""
    from matplotlib import _mathtext

    src = normalise(tex)
    if not src:
        return MathBox(0.0, 0.0, 0.0, (), ())
    with _LOCK:  # the pyparsing grammar and font objects are not thread-safe
        try:
            box = _parser().parse(f"${src}$", _fontset(size), size, 72)
        except Exception as exc:  # pyparsing / mathtext errors
            first = str(exc).splitlines()[-1] if str(exc) else type(exc).__name__
            raise RenderError(f"cannot typeset the formula ${tex}$: {first}") from None
        out = _mathtext.ship(box)
    height = float(out.box.height)
    glyphs: list[Glyph] = []
    for ox, oy, info in out.glyphs:
        font_file = Path(str(info.font.fname)).name
        glyphs.append(
            (font_file, float(info.fontsize), chr(info.num), float(ox), float(height - oy + info.offset))
        )
    rules = [
        (float(bx), float(height - (by + bh)), float(bw), float(bh)) for bx, by, bw, bh in out.rects
    ]
    return MathBox(
        width=float(out.box.width),
        height=height,
        depth=float(out.box.depth),
        glyphs=tuple(glyphs),
        rules=tuple(rules),
    )


def layout(tex: str, size: float) -> MathBox:
    """Laid-out formula, from the formula cache when seen before (memory, then disk)."""
    from quizgen.render.formula_cache import default_cache

    return default_cache().get_or_layout(tex, size)


def check_tex(tex: str) -> None:
    """Raise RenderError if a formula cannot be typeset (used by bank checks and tests)."""
    for line in split_lines(tex) or [""]:
        layout(line, 10.0)


def font_dir() -> Path:
    import matplotlib

    return Path(matplotlib.get_data_path()) / "fonts" / "ttf"

"""What the QTI importers share: HTML/XHTML → Markdown, MathML → TeX, images, reports.

Imported text becomes the Markdown + ``$…$`` source :mod:`quizgen.markup` reads: every
character Markdown would interpret is backslash-escaped, formulas come back from (in order
of preference) a TeX annotation in MathML, Canvas's ``data-equation-content``, ``\\(…\\)`` /
``\\[…\\]`` delimiters in text, or an approximate TeX reading of bare MathML. Images are
collected as :class:`~quizgen.domain.items.Asset` entries and their bytes (from the package
or a ``data:`` URI) as files, keyed by asset path.
"""

from __future__ import annotations

import base64
import binascii
import hashlib
import mimetypes
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache

from lxml import etree

from quizgen.domain.items import Asset
from quizgen.errors import Location, Problem
from quizgen.importers.registry import ImportResult
from quizgen.importers.safezip import Archive, join_member
from quizgen.render.mathml import tex_from_mathml

MATHML_NAMESPACES = ("http://www.w3.org/1998/Math/MathML", "http://www.w3.org/2010/Math/MathML")
_BLOCK = frozenset("p div blockquote h1 h2 h3 h4 h5 h6 ul ol li pre table thead tbody tfoot tr "
                   "hr dl dt dd address center section article header footer figure "
                   "figcaption".split())
_SKIP = frozenset({"script", "style", "head", "title", "object", "audio", "video", "iframe"})
_MD_SPECIAL = re.compile(r"([\\`*_\[$])|(&)(?=#?\w+;)")
_LINE_START = re.compile(r"^(\s*)([#>+=|-]|\d+[.)])")
_WS = re.compile(r"\s+")
_TEX_DELIM = re.compile(r"\\\((.+?)\\\)|\\\[(.+?)\\\]", re.DOTALL)


@dataclass
class QtiImportResult(ImportResult):
    """An import result that also carries the bytes of imported images, keyed by asset path."""

    files: dict[str, bytes] = field(default_factory=dict)

    def media_files(self) -> dict[str, bytes]:
        return self.files


def line_of(el: etree._Element) -> int:
    """The element's source line, 0 if unknown (lxml's stubs type it loosely)."""
    v = el.sourceline
    return v if isinstance(v, int) else 0


def localname(el: etree._Element) -> str:
    """Element name in QTI 2.x camelCase, also for QTI 3.0 ``qti-kebab-case`` elements."""
    tag = el.tag
    if not isinstance(tag, str):
        return ""
    return tag_localname(tag)


@lru_cache(maxsize=4096)
def tag_localname(tag: str) -> str:
    """Cached by the Clark-notation tag (``{ns}name``): a file uses a few dozen names."""
    name = tag.rsplit("}", 1)[-1]
    if name.startswith("qti-"):
        parts = name[4:].split("-")
        name = parts[0] + "".join(p[:1].upper() + p[1:] for p in parts[1:])
    return name


def attr(el: etree._Element, name: str, default: str | None = None) -> str | None:
    """Attribute in camelCase (2.x) or kebab-case (3.0) spelling."""
    v = el.get(name)
    if v is None:
        kebab = re.sub(r"(?<!^)([A-Z])", r"-\1", name).lower()
        v = el.get(kebab)
    return default if v is None else v


def escape_md(text: str) -> str:
    """Plain text as Markdown source that renders back to exactly this text."""
    return _MD_SPECIAL.sub(lambda m: "\\" + (m.group(1) or m.group(2)), text)


def _escape_line_starts(md: str) -> str:
    return "\n".join(_LINE_START.sub(lambda m: m.group(1) + "\\" + m.group(2), line, count=1)
                     for line in md.split("\n"))


_BREAK = re.compile(r"[ \t]*\\\n[ \t]*")


def _tidy_breaks(para: str) -> str:
    """Trim spaces around hard breaks and drop breaks at the paragraph's ends (where a
    trailing backslash would print literally)."""
    para = _BREAK.sub("\\\n", para).strip(" \t")
    while para.endswith("\\\n"):
        para = para[:-2].rstrip(" \t")
    while para.startswith("\\\n"):
        para = para[2:].lstrip(" \t")
    return para


def _is_mathml(el: etree._Element) -> bool:
    return isinstance(el.tag, str) and etree.QName(el).namespace in MATHML_NAMESPACES


# --- MathML without annotation → approximate TeX ---------------------------------------------

_MO_TEX = {"×": r"\times", "·": r"\cdot", "−": "-", "±": r"\pm", "≤": r"\le", "≥": r"\ge",
           "≠": r"\ne", "→": r"\to", "∞": r"\infty", "÷": r"\div", "⋅": r"\cdot", "∑": r"\sum",
           "∫": r"\int", "∂": r"\partial", "√": r"\sqrt{}", "≈": r"\approx"}
_MI_TEX = {"π": r"\pi", "α": r"\alpha", "β": r"\beta", "γ": r"\gamma", "δ": r"\delta",
           "θ": r"\theta", "λ": r"\lambda", "μ": r"\mu", "ω": r"\omega", "φ": r"\phi",
           "ρ": r"\rho", "σ": r"\sigma", "τ": r"\tau", "ε": r"\varepsilon", "Δ": r"\Delta",
           "Ω": r"\Omega"}


def mathml_to_tex(el: etree._Element) -> str:
    """A readable TeX rendering of presentation MathML (used only when no annotation exists)."""

    def txt(e: etree._Element) -> str:
        return " ".join("".join(str(t) for t in e.itertext()).split())

    def kids(e: etree._Element) -> list[etree._Element]:
        return [c for c in e if isinstance(c.tag, str)]

    def g(e: etree._Element) -> str:
        s = conv(e)
        return s if len(s) == 1 else "{" + s + "}"

    def conv(e: etree._Element) -> str:
        name = etree.QName(e).localname
        ch = kids(e)
        if name in ("mi", "mn", "mtext", "ms"):
            t = txt(e)
            if name == "mtext" and t:
                return r"\text{" + t + "}"
            return _MI_TEX.get(t, t)
        if name == "mo":
            t = txt(e)
            return _MO_TEX.get(t, t)
        if name == "mfrac" and len(ch) == 2:
            return r"\frac" + "{" + conv(ch[0]) + "}{" + conv(ch[1]) + "}"
        if name == "msqrt":
            return r"\sqrt{" + "".join(conv(c) for c in ch) + "}"
        if name == "mroot" and len(ch) == 2:
            return r"\sqrt[" + conv(ch[1]) + "]{" + conv(ch[0]) + "}"
        if name == "msup" and len(ch) == 2:
            return g(ch[0]) + "^" + g(ch[1])
        if name == "msub" and len(ch) == 2:
            return g(ch[0]) + "_" + g(ch[1])
        if name == "msubsup" and len(ch) == 3:
            return g(ch[0]) + "_" + g(ch[1]) + "^" + g(ch[2])
        if name in ("munder", "mover", "munderover") and ch:
            base = g(ch[0])
            if name == "mover" and len(ch) == 2:
                return r"\overset" + g(ch[1]) + base
            if name == "munder" and len(ch) == 2:
                return r"\underset" + g(ch[1]) + base
            if len(ch) == 3:
                return base + "_" + g(ch[1]) + "^" + g(ch[2])
        if name == "mfenced":
            return (e.get("open", "(") + ",".join(conv(c) for c in ch) + e.get("close", ")"))
        if name == "semantics" and ch:
            return conv(ch[0])
        if name in ("annotation", "annotation-xml", "none", "mprescripts"):
            return ""
        if name == "mspace":
            return r"\ "
        return " ".join(p for p in (conv(c) for c in ch) if p)

    return " ".join(conv(el).split())


# --- HTML → Markdown -------------------------------------------------------------------------


@dataclass(frozen=True)  # frozen: cached conversions hand the same images to many items
class Image:
    src: str
    alt: str
    line: int


class MarkdownWriter:
    """Converts one HTML/XHTML subtree to Markdown; collects images and approximations."""

    def __init__(self, *, skip: Callable[[etree._Element], str | None] | None = None) -> None:
        self.images: list[Image] = []
        self.approx_math = 0
        self.skip = skip  # returns replacement Markdown (or None) for special elements

    # text nodes may carry \( \) delimiters (QTI 1.2 / Moodle style TeX)
    def text(self, s: str | None) -> str:
        if not s:
            return ""
        s = _WS.sub(" ", s)
        out: list[str] = []
        pos = 0
        for m in _TEX_DELIM.finditer(s):
            out.append(escape_md(s[pos : m.start()]))
            if m.group(1) is not None:
                out.append(self.math(m.group(1).strip(), False))
            else:
                out.append(self.math(m.group(2).strip(), True))
            pos = m.end()
        out.append(escape_md(s[pos:]))
        return "".join(out)

    @staticmethod
    def math(tex: str, display: bool) -> str:
        tex = " ".join(tex.split())
        if not tex:
            return ""
        return f"$${tex}$$" if display else f"${tex}$"

    def inline(self, el: etree._Element) -> str:
        """Inline Markdown of ``el``'s content (its text, children and their tails)."""
        parts = [self.text(el.text)]
        for child in el:
            parts.append(self.inline_el(child))
            parts.append(self.text(child.tail))
        return "".join(parts)

    def inline_el(self, el: etree._Element) -> str:
        if not isinstance(el.tag, str):
            return ""
        if self.skip is not None:
            repl = self.skip(el)
            if repl is not None:
                return repl
        if _is_mathml(el):
            return self.mathml(el)
        name = etree.QName(el).localname.lower()
        if name in _SKIP:
            return ""
        if name == "br":
            return "\\\n"
        if name == "rt":  # ruby annotation: reading in parentheses
            inner = self.inline(el).strip()
            return f"({inner})" if inner else ""
        if name == "rp":
            return ""
        if name == "img":
            return self.img(el)
        if name in ("em", "i", "cite", "dfn", "var"):
            return self.wrap(self.inline(el), "*")
        if name in ("strong", "b"):
            return self.wrap(self.inline(el), "**")
        if name in ("code", "kbd", "samp", "tt"):
            return self.code("".join(str(t) for t in el.itertext()))
        if name == "span" and "math_equation_latex" in (el.get("class") or ""):
            tex = el.get("data-equation-content") or "".join(str(t) for t in el.itertext())
            return self.math(tex, False)
        if name in _BLOCK:
            return " ".join(self.blocks(el))
        return self.inline(el)

    @staticmethod
    def wrap(inner: str, mark: str) -> str:
        if not inner.strip():
            return inner
        lead = inner[: len(inner) - len(inner.lstrip())]
        trail = inner[len(inner.rstrip()) :]
        return f"{lead}{mark}{inner.strip()}{mark}{trail}"

    @staticmethod
    def code(text: str) -> str:
        text = " ".join(text.split("\n"))
        run = max((len(m) for m in re.findall(r"`+", text)), default=0)
        fence = "`" * (run + 1)
        pad = " " if text.startswith("`") or text.endswith("`") else ""
        return f"{fence}{pad}{text}{pad}{fence}"

    def mathml(self, el: etree._Element) -> str:
        display = (el.get("display") or "").lower() == "block"
        tex = tex_from_mathml(el)
        if tex is None:
            tex = mathml_to_tex(el)
            self.approx_math += 1
        return self.math(tex, display)

    def img(self, el: etree._Element) -> str:
        cls = el.get("class") or ""
        eq = el.get("data-equation-content")
        if eq is None and "equation_image" in cls:
            alt = el.get("alt") or el.get("title") or ""
            eq = alt[6:] if alt.lower().startswith("latex:") else alt
        if eq is not None:
            return self.math(eq.strip(), False)
        src = (el.get("src") or "").strip()
        if src:
            self.images.append(Image(src, (el.get("alt") or "").strip(), line_of(el)))
        return ""

    def blocks(self, el: etree._Element) -> list[str]:
        """Markdown blocks for ``el``'s content; inline runs become paragraphs."""
        out: list[str] = []
        buf: list[str] = [self.text(el.text)]

        def flush() -> None:
            para = _tidy_breaks("".join(buf))
            buf.clear()
            if para:
                out.append(_escape_line_starts(para))

        for child in el:
            if not isinstance(child.tag, str):
                buf.append(self.text(child.tail))
                continue
            name = etree.QName(child).localname.lower()
            special = self.skip(child) if self.skip is not None else None
            if special is not None:
                buf.append(special)
            elif not _is_mathml(child) and name in _BLOCK:
                flush()
                out.extend(self.block(child, name))
            else:
                buf.append(self.inline_el(child))
            buf.append(self.text(child.tail))
        flush()
        return out

    def block(self, el: etree._Element, name: str) -> list[str]:
        if name in ("p", "div", "center", "section", "article", "header", "footer", "figure",
                    "figcaption", "address", "dd", "dt", "dl", "li", "tr", "thead", "tbody",
                    "tfoot"):
            if name == "p" and self._only_display_math(el):
                return [self.inline(el).strip()]
            return self.blocks(el)
        if name == "blockquote":
            return ["\n".join("> " + line if line else ">" for line in b.split("\n"))
                    for b in self.blocks(el)]
        if name.startswith("h") and len(name) == 2 and name[1].isdigit():
            text = self.inline(el).strip().replace("\\\n", " ")
            return ["#" * int(name[1]) + " " + text] if text else []
        if name == "hr":
            return []
        if name == "pre":
            text = "".join(str(t) for t in el.itertext()).strip("\n")
            run = max((len(m) for m in re.findall(r"`{3,}", text)), default=2)
            fence = "`" * (run + 1)
            return [f"{fence}\n{text}\n{fence}"]
        if name in ("ul", "ol"):
            return [self.list_block(el, name == "ol")]
        if name == "table":
            return [self.table(el)]
        return self.blocks(el)

    @staticmethod
    def _only_display_math(el: etree._Element) -> bool:
        kids = [c for c in el if isinstance(c.tag, str)]
        return (len(kids) == 1 and _is_mathml(kids[0]) and not (el.text or "").strip()
                and not (kids[0].tail or "").strip())

    def list_block(self, el: etree._Element, ordered: bool) -> str:
        start = 1
        if ordered:
            try:
                start = int(el.get("start", "1"))
            except ValueError:
                start = 1
        lines: list[str] = []
        n = start
        for li in el:
            if not isinstance(li.tag, str) or etree.QName(li).localname.lower() != "li":
                continue
            marker = f"{n}. " if ordered else "- "
            n += 1
            inner = self.blocks(li) or [""]
            indent = " " * len(marker)
            body = ("\n\n".join(inner)).replace("\n", "\n" + indent)
            lines.append(marker + body)
        return "\n".join(lines)

    def table(self, el: etree._Element) -> str:
        rows: list[list[str]] = []
        for tr in el.iter():
            if isinstance(tr.tag, str) and etree.QName(tr).localname.lower() == "tr":
                cells = [c for c in tr if isinstance(c.tag, str)
                         and etree.QName(c).localname.lower() in ("td", "th")]
                rows.append([self.inline(c).strip().replace("\\\n", " ").replace("|", "\\|")
                             for c in cells])
        if not rows:
            return ""
        width = max(len(r) for r in rows)
        rows = [r + [""] * (width - len(r)) for r in rows]
        lines = ["| " + " | ".join(rows[0]) + " |", "|" + "---|" * width]
        lines += ["| " + " | ".join(r) + " |" for r in rows[1:]]
        return "\n".join(lines)


def join_blocks(blocks: list[str]) -> str:
    return "\n\n".join(b for b in blocks if b.strip()).strip()


def html_fragment_to_markdown(fragment: str, writer: MarkdownWriter) -> str:
    """An HTML string (QTI 1.2 ``mattext``) to Markdown; HTML is parsed leniently."""
    import lxml.html

    if "<" not in fragment and "&" not in fragment:
        return join_blocks([_escape_line_starts(writer.text(fragment).strip())])
    parser = lxml.html.HTMLParser(no_network=True, remove_comments=True, remove_pis=True)
    root = lxml.html.fragment_fromstring(fragment, create_parent="div", parser=parser)
    return join_blocks(writer.blocks(root))


# --- images ---------------------------------------------------------------------------------


def collect_images(images: list[Image], *, base: str, archive: Archive | None, item_id: str,
                   result: QtiImportResult, where: str,
                   rewrite: Callable[[str], str] | None = None) -> list[Asset]:
    """Assets (and file bytes) for images found in an item; unreachable ones are reported."""
    assets: list[Asset] = []
    for img in images:
        src = rewrite(img.src) if rewrite else img.src
        data: bytes | None = None
        path = ""
        if src.startswith("data:"):
            head, _, payload = src.partition(",")
            mime = head[5:].split(";")[0] or "application/octet-stream"
            try:
                data = base64.b64decode(payload, validate=False) if ";base64" in head else \
                    payload.encode()
            except (binascii.Error, ValueError):
                data = None
            ext = mimetypes.guess_extension(mime) or ".bin"
            if data is not None:
                path = f"media/{item_id}-{hashlib.sha256(data).hexdigest()[:10]}{ext}"
        else:
            member = join_member(base, src)
            if archive is not None and (member is None or member not in archive):
                member = _find_member(archive, src)
            if member is not None and archive is not None and member in archive:
                data = archive.read(member)
                path = member
        if data is None or not path:
            result.problems.append(Problem(
                f"image {img.src!r} is not in the package; not imported",
                Location(where, img.line), "warning"))
            continue
        result.files[path] = data
        mime = mimetypes.guess_type(path)[0] or ""
        try:
            assets.append(Asset(path=path, media_type=mime, alt=img.alt))
        except ValueError:
            result.problems.append(Problem(f"image path {path!r} is not usable",
                                           Location(where, img.line), "warning"))
    return assets


def _find_member(archive: Archive, src: str) -> str | None:
    """Fallbacks for tools that write package-root paths or drop a folder prefix."""
    root = join_member("", src)
    if root is None:
        return None
    if root in archive:
        return root
    hits = [n for n in archive.names() if n.endswith("/" + root)]
    return hits[0] if len(hits) == 1 else None


def dedupe_id(ident: str, used: set[str]) -> str:
    from quizgen.exporters.common import fresh_id

    return fresh_id(ident, used)


def parse_float(text: str | None) -> float | None:
    if text is None:
        return None
    try:
        return float(text.strip().replace(",", "."))
    except ValueError:
        return None

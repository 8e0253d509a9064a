"""TeX → MathML for the QTI 2.1 / 3.0 exporters (latex2mathml, cached by formula).

QTI 2.1 embeds the MathML 2 schema and QTI 3.0 MathML 3, both in the namespace
``http://www.w3.org/1998/Math/MathML``. latex2mathml writes a few attributes and values those
schemas reject, so its output is cleaned here against an allow-list. The TeX source always
travels along as ``<annotation encoding="application/x-tex">`` inside ``<semantics>``, so an
importer recovers the exact formula. A formula latex2mathml cannot convert becomes an
``<mtext>`` holding its TeX source, and the failure is returned as a warning, never raised.
"""

from __future__ import annotations

import html
import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from lxml import etree

MATHML_NS = "http://www.w3.org/1998/Math/MathML"
TEX_ENCODING = "application/x-tex"
_M = f"{{{MATHML_NS}}}"

# Presentation elements valid in both MathML 2 and MathML 3 (QTI 2.1 / 3.0 schemas).
_ELEMENTS = frozenset(
    "mi mn mo mtext mspace ms mrow mfrac msqrt mroot mstyle merror mpadded mphantom mfenced "
    "menclose msub msup msubsup munder mover munderover mmultiscripts mprescripts none mtable "
    "mtr mlabeledtr mtd maligngroup malignmark maction semantics annotation math".split()
)
# Attributes the MathML 2 schema accepts on the elements latex2mathml emits (MathML 3 accepts
# a superset of these). Anything else (e.g. ``stretchy`` on ``mover``) is dropped.
_COMMON = frozenset({"mathvariant", "mathsize", "mathcolor", "mathbackground", "class", "id"})
_ATTRS: dict[str, frozenset[str]] = {
    "math": frozenset({"display"}),
    "mo": frozenset(
        {"fence", "separator", "stretchy", "symmetric", "largeop", "movablelimits", "accent",
         "lspace", "rspace", "minsize", "maxsize", "form"}
    ),
    "mspace": frozenset({"width", "height", "depth", "linebreak"}),
    "mstyle": frozenset({"displaystyle", "scriptlevel", "mathvariant", "mathcolor",
                         "mathbackground", "mathsize"}),
    "mfrac": frozenset({"linethickness", "bevelled", "numalign", "denomalign"}),
    "mover": frozenset({"accent"}),
    "munder": frozenset({"accentunder"}),
    "munderover": frozenset({"accent", "accentunder"}),
    "mtable": frozenset({"columnalign", "rowalign", "rowspacing", "columnspacing", "rowlines",
                         "columnlines", "frame", "displaystyle", "equalrows", "equalcolumns",
                         "align", "width"}),
    "mtr": frozenset({"columnalign", "rowalign"}),
    "mtd": frozenset({"columnalign", "rowalign", "columnspan", "rowspan"}),
    "menclose": frozenset({"notation"}),
    "mpadded": frozenset({"width", "height", "depth", "lspace"}),
    "mfenced": frozenset({"open", "close", "separators"}),
    "annotation": frozenset({"encoding"}),
    "semantics": frozenset(),
}
_NO_COMMON = frozenset({"annotation", "semantics", "math", "mprescripts", "none"})
_LENGTH_ATTRS = frozenset({"width", "height", "depth", "lspace", "rspace", "minsize", "maxsize"})
_BOOL_ATTRS = frozenset({"fence", "separator", "stretchy", "symmetric", "largeop",
                         "movablelimits", "accent", "accentunder", "displaystyle", "bevelled"})
_CHARREF = re.compile(r"&#(?:[xX]([0-9A-Fa-f]+)|([0-9]+));")
_NAMED_SPACES = {
    "veryverythinmathspace": 0.0556, "verythinmathspace": 0.1111, "thinmathspace": 0.1667,
    "mediummathspace": 0.2222, "thickmathspace": 0.2778, "verythickmathspace": 0.3333,
    "veryverythickmathspace": 0.3889,
}
_MATHVARIANTS = frozenset(
    "normal bold italic bold-italic double-struck bold-fraktur script bold-script fraktur "
    "sans-serif bold-sans-serif sans-serif-italic sans-serif-bold-italic monospace".split()
)


def _ns(mapping: dict[str | None, str]) -> Any:
    """lxml takes ``None`` as the default-namespace key; its stubs do not say so."""
    return mapping


@dataclass(frozen=True)
class MathResult:
    """One converted formula: the ``<math>`` element as a string and a warning, if any."""

    xml: str
    warning: str | None = None


def _clean_length(value: str) -> str | None:
    """MathML 2 lengths need a unit or a named space; latex2mathml writes e.g. ``0.167em``."""
    v = value.strip()
    if not v:
        return None
    sign = -1.0 if v.startswith("negative") else 1.0
    named = _NAMED_SPACES.get(v.removeprefix("negative"))
    if named is not None:  # MathML 2 has no negative named spaces: use em everywhere
        return f"{sign * named:g}em"
    if v.endswith(("em", "ex", "px", "in", "cm", "mm", "pt", "pc", "%")):
        return v
    try:
        float(v)
    except ValueError:
        return None
    return v + "em"


def _clean(el: etree._Element) -> None:
    for node in list(el.iter()):
        if not isinstance(node.tag, str):  # comments / processing instructions
            parent = node.getparent()
            if parent is not None:
                parent.remove(node)
            continue
        local = etree.QName(node).localname
        if local not in _ELEMENTS:  # unknown element: keep its text as mtext
            text = "".join(str(t) for t in node.itertext())
            node.tag = _M + "mtext"
            for child in list(node):
                node.remove(child)
            node.text = text
            node.attrib.clear()
            continue
        allowed = _ATTRS.get(local, frozenset())
        if local not in _NO_COMMON:
            allowed = allowed | _COMMON
        for raw_name in list(node.attrib):
            name = str(raw_name)
            value = str(node.attrib[name])
            keep = name in allowed
            if keep and name in _LENGTH_ATTRS:
                cleaned = _clean_length(value)
                if cleaned is None:
                    keep = False
                else:
                    node.attrib[name] = cleaned
            if keep and name in _BOOL_ATTRS and value not in ("true", "false"):
                keep = False
            if keep and name == "mathvariant" and value not in _MATHVARIANTS:
                keep = False
            if keep and name == "display" and value not in ("block", "inline"):
                keep = False
            if keep and name == "form" and value not in ("prefix", "infix", "postfix"):
                keep = False
            if not keep:
                del node.attrib[name]


def _semantics(math: etree._Element, tex: str) -> None:
    """Wrap the presentation children in ``<semantics>`` with the TeX as an annotation."""
    children = list(math)
    for child in children:
        math.remove(child)
    sem = etree.SubElement(math, _M + "semantics")
    if len(children) == 1 and not (math.text or "").strip():
        sem.append(children[0])
    else:
        row = etree.SubElement(sem, _M + "mrow")
        for child in children:
            row.append(child)
    math.text = None
    ann = etree.SubElement(sem, _M + "annotation", encoding=TEX_ENCODING)
    ann.text = tex


def _fallback(tex: str, display: bool) -> etree._Element:
    math = etree.Element(_M + "math", nsmap=_ns({None: MATHML_NS}))
    math.set("display", "block" if display else "inline")
    mtext = etree.SubElement(math, _M + "mtext")
    mtext.text = tex
    return math


# ``\mathrm{N}``: one character in braces, which latex2mathml writes as an italic ``<mi>``
_MATHRM_ONE = re.compile(r"\\mathrm\s*\{\s*([^{}\\\s])\s*\}")


def upright_units(tex: str) -> str:
    """TeX in which every ``\\mathrm`` argument comes out upright from latex2mathml.

    latex2mathml marks ``\\mathrm{kg}`` ``mathvariant="normal"`` but drops it for a single
    character (``\\mathrm{N}``, ``\\mathrm{d}``), which MathML then shows italic as a
    one-letter ``<mi>``; written ``\\mathrm N`` it keeps the variant.
    """
    return _MATHRM_ONE.sub(lambda m: f"\\mathrm {m.group(1)}", tex) if "mathrm" in tex else tex


def _latex2mathml(tex: str, display: bool) -> etree._Element:
    """latex2mathml's element tree, with its ``&#x…;`` strings made characters.

    Its string API leaves ``&`` and ``<`` from the TeX unescaped (``a & b``, ``\\text{<}``);
    going through the element API and decoding only numeric references avoids that.
    """
    import xml.etree.ElementTree as ET

    from latex2mathml.converter import convert_to_element

    root = convert_to_element(upright_units(tex), display="block" if display else "inline")
    for node in root.iter():
        if node.text and "&#" in node.text:
            node.text = _CHARREF.sub(_charref, node.text)
        if node.tail and "&#" in node.tail:
            node.tail = _CHARREF.sub(_charref, node.tail)
    raw = ET.tostring(root, encoding="unicode")
    return etree.fromstring(raw.encode("utf-8"), etree.XMLParser(resolve_entities=False,
                                                                 no_network=True))


def _charref(m: re.Match[str]) -> str:
    code = int(m.group(1), 16) if m.group(1) else int(m.group(2))
    return chr(code)


# A number the template cache may replace: not glued to a command, a script or other digits.
_NUMBER = re.compile(
    r"(?<![A-Za-z\\.\d])(?:(?<=[\^_])\d(?![\d.])|(?<![\^_])\d+(?:\.\d+)?(?![\d.]))"
)
_DIGIT = re.compile(r"\d")


_SLOT = re.compile(r"<mn>([1-9])</mn>")
_ANN_OPEN = f'<annotation encoding="{TEX_ENCODING}">'


@lru_cache(maxsize=4096)
def _template(template: str, count: int, display: bool) -> tuple[str, str] | None:
    """(head, tail) of the finished ``<math>`` string for a placeholder formula, or None when
    its placeholders do not come back as exactly one ``<mn>k</mn>`` each (see below)."""
    math = _latex2mathml(template, display)
    _clean(math)
    math.set("display", "block" if display else "inline")
    slots = 0
    for node in math.iter():
        for text in (node.text, node.tail):
            if text and _DIGIT.search(text) and not (
                    text is node.text and etree.QName(node).localname == "mn" and len(text) == 1):
                return None
        if etree.QName(node).localname == "mn" and node.text and node.text.isdigit():
            if node.attrib:
                return None
            slots += 1
    if slots != count:
        return None
    _semantics(math, "")
    etree.cleanup_namespaces(math, top_nsmap=_ns({None: MATHML_NS}))
    xml = etree.tostring(math, encoding="unicode")
    head, sep, tail = xml.rpartition(_ANN_OPEN)
    if not sep or any(xml.count(f"<mn>{k}</mn>") != 1 for k in range(1, count + 1)):
        return None
    tail = tail.removeprefix("</annotation>").removeprefix("/>")
    return head + _ANN_OPEN, "</annotation>" + tail if not tail.startswith("</annotation>") \
        else tail


def _via_template(tex: str, display: bool) -> str | None:
    """``tex`` converted through a cached placeholder formula, or None if that is not safe.

    Generated items differ mostly in their numbers and latex2mathml costs milliseconds per
    formula, so numbers are replaced by the placeholder digits 1…9, the placeholder formula is
    converted once, and the numbers go back into its ``<mn>`` elements. This is used only when
    it gives the same tree: every digit of the TeX was replaced, at most nine numbers, and each
    placeholder comes back as exactly one plain ``<mn>`` with no other digit in any text.
    """
    numbers = [m.group(0) for m in _NUMBER.finditer(tex)]
    if not numbers or len(numbers) > 9:
        return None
    counter = iter(range(1, 10))
    template = _NUMBER.sub(lambda m: str(next(counter)), tex)
    if len(_DIGIT.findall(template)) != len(numbers):
        return None
    parts = _template(template, len(numbers), display)
    if parts is None:
        return None
    head, tail = parts
    # one pass, so an inserted number is never taken for a later placeholder
    head = _SLOT.sub(lambda m: f"<mn>{numbers[int(m.group(1)) - 1]}</mn>", head)
    return head + html.escape(tex, quote=False) + tail


@lru_cache(maxsize=4096)
def convert_tex(tex: str, display: bool = False) -> MathResult:
    """Convert one formula; failures give an ``<mtext>`` fallback and a warning."""
    warning: str | None = None
    try:
        fast = _via_template(tex, display)
    except Exception:  # latex2mathml failed on the placeholder form: take the slow path
        fast = None
    if fast is not None:
        return MathResult(fast)
    try:
        math = _latex2mathml(tex, display)
        if etree.QName(math).localname != "math":
            raise ValueError("converter did not return a <math> element")
        _clean(math)
        math.set("display", "block" if display else "inline")
    except Exception as exc:  # latex2mathml raises many kinds of errors on bad TeX
        warning = f"formula {tex!r} could not be converted to MathML ({type(exc).__name__}); " \
            "kept as TeX text"
        math = _fallback(tex, display)
    _semantics(math, tex)
    etree.cleanup_namespaces(math, top_nsmap=_ns({None: MATHML_NS}))
    return MathResult(etree.tostring(math, encoding="unicode"), warning)


def tex_to_mathml(tex: str, display: bool = False) -> str:
    """The ``<math>`` element for ``tex`` as a string (see :func:`convert_tex` for warnings)."""
    return convert_tex(tex, display).xml


def tex_from_mathml(math: etree._Element) -> str | None:
    """The TeX annotation of a ``<math>`` element, if it carries one."""
    for ann in math.iter(_M + "annotation", "{http://www.w3.org/2010/Math/MathML}annotation",
                         "annotation"):
        if (ann.get("encoding") or "").lower() in (TEX_ENCODING, "latex", "tex",
                                                    "application/x-latex", "text/x-tex"):
            return (ann.text or "").strip()
    return None

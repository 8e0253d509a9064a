"""LaTeX → readable Unicode text, for places with no math engine (SVG labels, CSV keys, alt text).

Deliberately small: Greek letters, common operators, sub/superscripts, ``\\frac`` as ``a/b``,
accents dropped to their base. It never returns a backslash command verbatim.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache

SYMBOLS: dict[str, str] = {
    "alpha": "α", "beta": "β", "gamma": "γ", "delta": "δ", "epsilon": "ε", "varepsilon": "ε",
    "zeta": "ζ", "eta": "η", "theta": "θ", "vartheta": "ϑ", "iota": "ι", "kappa": "κ",
    "lambda": "λ", "mu": "μ", "nu": "ν", "xi": "ξ", "pi": "π", "rho": "ρ", "sigma": "σ",
    "tau": "τ", "upsilon": "υ", "phi": "φ", "varphi": "φ", "chi": "χ", "psi": "ψ",
    "omega": "ω", "Gamma": "Γ", "Delta": "Δ", "Theta": "Θ", "Lambda": "Λ", "Xi": "Ξ",
    "Pi": "Π", "Sigma": "Σ", "Phi": "Φ", "Psi": "Ψ", "Omega": "Ω",
    "partial": "∂", "nabla": "∇", "times": "×", "cdot": "·", "sum": "∑", "int": "∫",
    "oint": "∮", "prod": "∏", "infty": "∞", "pm": "±", "mp": "∓", "leq": "≤", "le": "≤",
    "geq": "≥", "ge": "≥", "neq": "≠", "ne": "≠", "approx": "≈", "equiv": "≡", "sim": "∼",
    "propto": "∝", "to": "→", "rightarrow": "→", "leftarrow": "←", "Rightarrow": "⇒",
    "Leftrightarrow": "⇔", "mapsto": "↦", "in": "∈", "notin": "∉", "forall": "∀",
    "exists": "∃", "hbar": "ħ", "ell": "ℓ", "circ": "∘", "degree": "°", "prime": "′",
    "ldots": "…", "cdots": "⋯", "dots": "…", "langle": "⟨", "rangle": "⟩", "quad": " ",
    "qquad": "  ", "sqrt": "√", "perp": "⊥", "parallel": "∥", "angle": "∠", "div": "÷",
    "sin": "sin", "cos": "cos", "tan": "tan", "ln": "ln", "log": "log", "exp": "exp",
    "lvert": "|", "rvert": "|", "vert": "|", "Vert": "‖", "{": "{", "}": "}", "%": "%",
    ",": " ", ";": " ", ":": " ", "!": "", " ": " ", "&": "&", "_": "_", "#": "#", "$": "$",
}
SUB = str.maketrans("0123456789+-=()aeoxhklmnpstijruv", "₀₁₂₃₄₅₆₇₈₉₊₋₌₍₎ₐₑₒₓₕₖₗₘₙₚₛₜᵢⱼᵣᵤᵥ")
SUP = str.maketrans("0123456789+-=()ni", "⁰¹²³⁴⁵⁶⁷⁸⁹⁺⁻⁼⁽⁾ⁿⁱ")
_DROP_WRAPPERS = (
    "mathrm", "text", "mathbf", "mathit", "boldsymbol", "vec", "hat", "bar", "tilde",
    "operatorname", "mathcal", "mathsf", "mathtt", "textrm", "textbf", "textit", "overline",
    "underline", "left", "right", "big", "Big", "bigg", "Bigg", "displaystyle", "tfrac",
    "dfrac", "frac", "dot", "ddot", "sqrt", "widehat", "overrightarrow", "unit", "si",
)
_FUNCS = frozenset({"sin", "cos", "tan", "ln", "log", "exp", "cot", "sec", "csc", "sinh", "cosh",
                    "tanh", "arcsin", "arccos", "arctan", "min", "max", "det", "lim"})
_DEGREE_LIKE = {"∘": "°", "°": "°", "′": "′", "′′": "″"}
_ACCENT = {"dot": "\u0307", "ddot": "\u0308", "hat": "\u0302", "bar": "\u0304", "vec": "\u20d7",
           "tilde": "\u0303"}


def _group(s: str, i: int) -> tuple[str, int]:
    """The argument starting at ``s[i]``: a braced group or one token."""
    while i < len(s) and s[i] == " ":
        i += 1
    if i >= len(s):
        return "", i
    if s[i] == "{":
        depth = 0
        for j in range(i, len(s)):
            if s[j] == "{":
                depth += 1
            elif s[j] == "}":
                depth -= 1
                if depth == 0:
                    return s[i + 1 : j], j + 1
        return s[i + 1 :], len(s)
    if s[i] == "\\":
        m = re.match(r"\\([A-Za-z]+|.)", s[i:])
        assert m is not None
        return m.group(0), i + len(m.group(0))
    return s[i], i + 1


def _script(text: str, table: dict[int, int], marker: str) -> str:
    if text and all(ord(ch) in table for ch in text):
        return text.translate(table)
    return f"{marker}{text}" if len(text) == 1 else f"{marker}({text})"


@lru_cache(maxsize=8192)
def tex_to_unicode(tex: str) -> str:
    """A plain-text rendering of a formula (lossy, but readable and free of TeX commands)."""
    out: list[str] = []
    i = 0
    s = tex
    while i < len(s):
        ch = s[i]
        if ch == "\\":
            m = re.match(r"\\([A-Za-z]+|.)", s[i:])
            if m is None:
                i += 1
                continue
            name = m.group(1)
            i += len(m.group(0))
            if name in ("frac", "dfrac", "tfrac"):
                a, i = _group(s, i)
                b, i = _group(s, i)
                ua, ub = tex_to_unicode(a), tex_to_unicode(b)
                ua = ua if len(ua) <= 1 or ua.isalnum() else f"({ua})"
                ub = ub if len(ub) <= 1 or ub.isalnum() else f"({ub})"
                out.append(f"{ua}/{ub}")
            elif name == "sqrt":
                a, i = _group(s, i)
                out.append(f"√({tex_to_unicode(a)})")
            elif name in _ACCENT:
                a, i = _group(s, i)
                base = tex_to_unicode(a)
                out.append(base + _ACCENT[name] if len(base) == 1 else base)
            elif name in _DROP_WRAPPERS:
                if name in ("left", "right", "big", "Big", "bigg", "Bigg"):
                    nxt, i = _group(s, i)
                    out.append("" if nxt == "." else tex_to_unicode(nxt))
                elif name == "displaystyle":
                    continue
                else:
                    a, i = _group(s, i)
                    out.append(tex_to_unicode(a))
            elif name in _FUNCS:
                nxt = s[i : i + 1]
                before = " " if out and out[-1][-1:].isalnum() else ""
                out.append(before + name + (" " if nxt.isalnum() or nxt == "\\" else ""))
            elif name in SYMBOLS:
                out.append(SYMBOLS[name])
            else:
                out.append(name)
        elif ch in "_^":
            a, i = _group(s, i + 1)
            inner = tex_to_unicode(a)
            if ch == "^" and inner in _DEGREE_LIKE:  # 40^\circ is 40°, f^\prime is f′
                out.append(_DEGREE_LIKE[inner])
            else:
                out.append(_script(inner, SUB if ch == "_" else SUP, ch))
        elif ch in "{}":
            i += 1
        elif ch == "~":
            out.append(" ")
            i += 1
        else:
            out.append(ch)
            i += 1
    return "".join(out)


@lru_cache(maxsize=8192)
def markup_to_unicode(text: str) -> str:
    """Item text (Markdown + math) as plain Unicode text."""
    from quizgen.markup import to_plain

    return to_plain(text, lambda tex, _display: tex_to_unicode(tex))


# --- styled runs, for figure labels ----------------------------------------------------------

_UPRIGHT_WRAPPERS = frozenset({"mathrm", "text", "textrm", "operatorname", "mathup", "unit"})


@dataclass(frozen=True)
class Run:
    """A piece of label text in one style: italic (a variable) or upright, raised or lowered
    when a script has no Unicode sub/superscript form."""

    text: str
    italic: bool = False
    shift: int = 0  # +1 superscript, -1 subscript, 0 on the baseline


def _split_by_class(text: str, shift: int = 0) -> list[Run]:
    """Letters italic (variables), digits, operators, function names and units upright."""
    out: list[Run] = []
    letters = "A-Za-zα-ωΑ-Ω\u0300-\u036f\u20d0-\u20ff"  # with combining accents (ẋ, F⃗)
    for m in re.finditer(f"[{letters}]+|[^{letters}]+", text):
        word = m.group(0)
        italic = word[0].isalpha() and word not in _FUNCS
        if out and out[-1].italic == italic:
            out[-1] = Run(out[-1].text + word, italic, shift)
        else:
            out.append(Run(word, italic, shift))
    return out


def tex_runs(tex: str) -> list[Run]:
    """A formula as styled Unicode runs, with no TeX left (``m_1 = 7.6\\,\\mathrm{kg}`` →
    *m*, "₁ = 7.6 kg"; ``40^\\circ`` → "40°"; ``x^{ab}`` → *x*, raised *ab*)."""
    runs: list[Run] = []
    buf: list[str] = []

    def flush() -> None:
        if buf:
            runs.extend(_split_by_class(tex_to_unicode("".join(buf))))
            buf.clear()

    i = 0
    while i < len(tex):
        ch = tex[i]
        if ch == "\\":
            m = re.match(r"\\([A-Za-z]+|.)", tex[i:])
            assert m is not None
            if m.group(1) in _UPRIGHT_WRAPPERS:
                flush()
                arg, i = _group(tex, i + len(m.group(0)))
                runs.append(Run(tex_to_unicode(arg)))
                continue
            buf.append(m.group(0))
            i += len(m.group(0))
        elif ch == "{":
            arg, i = _group(tex, i)
            buf.append("{" + arg + "}")
        elif ch in "_^":
            arg, j = _group(tex, i + 1)
            inner = tex_to_unicode(arg)
            table = SUB if ch == "_" else SUP
            if (ch == "^" and inner in _DEGREE_LIKE) or (
                    inner and all(ord(c) in table for c in inner)):
                buf.append(tex[i:j])  # tex_to_unicode gives its Unicode form
                i = j
                continue
            flush()
            runs.extend(_split_by_class(inner, 1 if ch == "^" else -1))
            i = j
        else:
            buf.append(ch)
            i += 1
    flush()
    return [r for r in runs if r.text]


def markup_runs(text: str) -> list[Run]:
    """Item text (Markdown + ``$…$``) as styled runs: prose upright, math as :func:`tex_runs`."""
    from quizgen import markup

    runs: list[Run] = []
    for node in markup.iter_inlines(markup.parse(text)):
        if isinstance(node, markup.Math):
            runs.extend(tex_runs(node.tex))
        elif isinstance(node, markup.Text):
            runs.append(Run(node.text))
    return runs

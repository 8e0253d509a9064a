"""siunitx's ``\\num{…}``, ``\\si{…}`` and ``\\SI{…}{…}`` as plain LaTeX.

text2qti quizzes (and LaTeX-minded authors) write numbers and units the siunitx way; quizgen's
formula layout knows plain LaTeX only, so they are rewritten on import: ``\\SI{9.81}{m/s^2}``
becomes ``$9.81\\,\\mathrm{m/s^2}$`` (in math mode; already inside ``$…$`` it stays there).
"""

from __future__ import annotations

import re

_SI_UNITS = {r"\degree": r"^\circ", r"\celsius": r"^\circ\mathrm{C}",
             r"\fahrenheit": r"^\circ\mathrm{F}", r"\ohm": r"\Omega", r"\micro": r"\mu"}
_SIUNITX = re.compile(r"\\(?P<cmd>num|si|SI)\{(?P<a>[^{}]*)\}(?:\{(?P<b>[^{}]*)\})?")
_NUMBER = re.compile(r"^([+-]?[\d.]+)(?:[eE]([+-]?\d+))?$")


def _si_number(text: str) -> str:
    m = _NUMBER.match(text.strip())
    if m is None:
        return text
    mant, exp = m.group(1), m.group(2)
    if exp is None:
        return mant
    exp = str(int(exp))
    return rf"10^{{{exp}}}" if mant in ("1", "1.0") else rf"{mant}\times 10^{{{exp}}}"


def _si_unit(text: str) -> str:
    t = text
    for macro, tex in _SI_UNITS.items():
        t = t.replace(macro, f"\x00{tex}\x00")
    pieces = t.split("\x00")
    out = []
    for k, piece in enumerate(pieces):
        if k % 2:
            out.append(piece)
        elif piece.strip():
            unit = re.sub(r"\s+", r"\\,", piece.strip())  # a space separates two units
            out.append(r"\mathrm{" + unit.replace(".", r"\cdot ").replace("~", r"\,") + "}")
    return "".join(out)


def siunitx_to_latex(text: str) -> str:
    """siunitx ``\\num{…}``, ``\\si{…}``, ``\\SI{…}{…}`` as plain LaTeX, in math mode."""
    if "\\num{" not in text and "\\si{" not in text and "\\SI{" not in text:
        return text
    out: list[str] = []
    last = 0
    for m in _SIUNITX.finditer(text):
        cmd, a, b = m.group("cmd"), m.group("a"), m.group("b")
        if cmd == "SI" and b is None:
            continue
        if cmd == "num":
            tex = _si_number(a)
            rest = f"{{{b}}}" if b is not None else ""
        elif cmd == "si":
            tex = _si_unit(a)
            rest = f"{{{b}}}" if b is not None else ""
        else:
            tex = rf"{_si_number(a)}\,{_si_unit(b or '')}"
            rest = ""
        inside = text[:m.start()].replace("\\$", "").count("$") % 2 == 1
        out.append(text[last:m.start()])
        out.append((tex if inside else f"${tex}$") + rest)
        last = m.end()
    out.append(text[last:])
    return "".join(out)

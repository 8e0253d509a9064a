"""Significant figures, number/quantity formatting (Unicode text and LaTeX) and tolerances.

Text forms use Unicode (``9.81 m/s²``, ``2.0 × 10⁻³ kg``) so they read well in every renderer
and LMS; LaTeX forms (``2.0 \\times 10^{-3}``, ``9.81\\,\\mathrm{m/s^{2}}``) go inside ``$…$``.
Scientific notation is used when the rounded magnitude is below 1e-2 or at least 1e5.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from functools import lru_cache

SCI_LOW = 1e-2  # so 2.0e-3 prints as 2.0 × 10⁻³ (the issue's own example)
SCI_HIGH = 1e5

_SUPERSCRIPT = str.maketrans("0123456789-+.", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺·")


def round_sig(x: float, n: int) -> float:
    """``x`` rounded to ``n`` significant figures (0, inf and nan pass through)."""
    if n < 1:
        raise ValueError("need at least one significant figure")
    x = float(x)
    if x == 0 or not math.isfinite(x):
        return x
    return float(f"{x:.{n - 1}e}")


def _split(x: float, sig: int) -> tuple[str, int]:
    """Mantissa digits (with sign and point, ``sig`` figures) and decimal exponent."""
    text = f"{float(x):.{sig - 1}e}"
    mantissa, _, exp = text.partition("e")
    return mantissa, int(exp)


def _use_scientific(x: float, sig: int) -> bool:
    r = abs(round_sig(x, sig))
    return r != 0 and (r < SCI_LOW or r >= SCI_HIGH)


def _fixed(x: float, sig: int) -> str:
    if x == 0:
        return "0" if sig == 1 else "0." + "0" * (sig - 1)
    _, exp = _split(x, sig)
    decimals = max(0, sig - 1 - exp)
    text = f"{round_sig(x, sig):.{decimals}f}"
    return "0" if text in ("-0", "-0.0") else text


def _check(x: float, sig: int) -> float:
    if sig < 1:
        raise ValueError("need at least one significant figure")
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"cannot format non-finite number {x}")
    return x


def format_number(x: float, sig: int = 3) -> str:
    """``9.81``, ``0.0500``, ``2.0 × 10⁻³`` (``sig`` significant figures, trailing zeros kept)."""
    x = _check(x, sig)
    if _use_scientific(x, sig):
        mantissa, exp = _split(x, sig)
        return f"{mantissa} × 10{str(exp).translate(_SUPERSCRIPT)}"
    return _fixed(x, sig)


def latex_number(x: float, sig: int = 3) -> str:
    """LaTeX form of :func:`format_number`: ``2.0 \\times 10^{-3}``."""
    x = _check(x, sig)
    if _use_scientific(x, sig):
        mantissa, exp = _split(x, sig)
        return f"{mantissa} \\times 10^{{{exp}}}"
    return _fixed(x, sig)


def format_decimals(x: float, decimals: int) -> str:
    """Fixed-point with ``decimals`` places (how parameters on a grid are shown)."""
    text = f"{float(x):.{max(0, decimals)}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


# -- units --------------------------------------------------------------------------------

_UNIT_NAMES = {"deg": "°", "degree": "°", "degrees": "°", "ohm": "Ω", "micro": "µ"}
_POWER_RE = re.compile(r"\^\(?(-?\d+(?:\.\d+)?)\)?")
_TOKEN_RE = re.compile(r"[A-Za-zµΩ°]+")


def _normalise_unit(unit: str) -> str:
    u = unit.strip().replace("**", "^").replace("·", "*").replace("⋅", "*")
    u = re.sub(r"\s*\*\s*", "*", u)
    u = re.sub(r"\s*/\s*", "/", u)
    u = re.sub(r"\s+", "*", u)
    return u


@lru_cache(maxsize=1024)
def pretty_unit(unit: str) -> str:
    """Unicode unit text: ``m/s^2`` → ``m/s²``, ``N*m`` / ``N m`` → ``N·m``, ``deg`` → ``°``."""
    u = _normalise_unit(unit)
    u = _POWER_RE.sub(lambda m: m.group(1).translate(_SUPERSCRIPT), u)
    u = _TOKEN_RE.sub(lambda m: _UNIT_NAMES.get(m.group(0), m.group(0)), u)
    return u.replace("*", "·")


@lru_cache(maxsize=1024)
def latex_unit(unit: str) -> str:
    """LaTeX unit body (for ``\\mathrm{…}``): ``m/s^2`` → ``m/s^{2}``, ``N*m`` → ``N\\,m``."""
    u = _normalise_unit(unit)
    u = _POWER_RE.sub(lambda m: "^{" + m.group(1) + "}", u)
    u = re.sub(r"\b(deg|degrees?)\b", r"{}^{\\circ}", u)
    return u.replace("*", "\\,")


def format_quantity(x: float, unit: str, sig: int = 3) -> str:
    """``9.81 m/s²``; the degree sign sticks to its number (``30°``)."""
    number = format_number(x, sig)
    u = pretty_unit(unit) if unit else ""
    if not u:
        return number
    if u == "°":
        return number + u
    return f"{number} {u}"


def latex_quantity(x: float, unit: str, sig: int = 3) -> str:
    """``9.81\\,\\mathrm{m/s^{2}}`` (use inside ``$…$``)."""
    number = latex_number(x, sig)
    if not unit.strip():
        return number
    if unit.strip() in ("deg", "degree", "degrees"):
        return number + "^{\\circ}"
    return f"{number}\\,\\mathrm{{{latex_unit(unit)}}}"


# -- tolerances and option spacing --------------------------------------------------------


def tolerance_halfwidth(value: float, abs_tol: float | None, rel_tol: float | None) -> float:
    """Half-width of the accepted interval: the larger of the absolute and relative rules."""
    return max(abs_tol or 0.0, (rel_tol or 0.0) * abs(float(value)))


def tolerance_interval(
    value: float, abs_tol: float | None, rel_tol: float | None
) -> tuple[float, float]:
    """``(lo, hi)`` accepted around ``value`` (same rule as ``NumericAnswer.tolerance``)."""
    h = tolerance_halfwidth(value, abs_tol, rel_tol)
    return (float(value) - h, float(value) + h)


def relative_gap(a: float, b: float) -> float:
    """``|a − b| / max(|a|, |b|)``; 0 when both are 0; inf when a value is not finite."""
    a, b = float(a), float(b)
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.inf
    scale = max(abs(a), abs(b))
    if scale == 0:
        return 0.0
    return abs(a - b) / scale


def distinct_at_precision(values: Iterable[float], sig: int) -> bool:
    """True when no two values print the same at ``sig`` significant figures."""
    texts = [format_number(v, sig) for v in values]
    return len(set(texts)) == len(texts)


def min_pairwise_gap(values: Sequence[float]) -> float:
    """Smallest :func:`relative_gap` over all pairs (inf for fewer than two values)."""
    best = math.inf
    for i in range(len(values)):
        for j in range(i + 1, len(values)):
            best = min(best, relative_gap(values[i], values[j]))
    return best

"""Significant figures, number/quantity formatting (Unicode text and LaTeX) and tolerances.

Text forms use Unicode (``9.81 m/s²``, ``2.0 × 10⁻³ kg``) so they read well in every renderer
and LMS; LaTeX forms (``2.0 \\times 10^{-3}``, ``9.81\\,\\mathrm{m/s^{2}}``) go inside ``$…$``.
Scientific notation is used when the rounded magnitude is below 1e-2 or at least 1e5.
Typeset text carries a real minus sign (U+2212); LaTeX keeps ``-`` (TeX typesets it as one).

Two kinds of numbers leave quizgen: *shown* ones (keys, solutions, feedback), written at the
item's significant figures by :func:`format_key` / :func:`format_number`, and *machine* ones
(the answer and tolerance an LMS scores with), chosen by :func:`scoring_window` and written
by :func:`machine_text` in positional notation, short, and never narrower than the item's
own window.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from decimal import ROUND_CEILING, ROUND_FLOOR, Decimal
from functools import lru_cache
from typing import NamedTuple

SCI_LOW = 1e-2  # so 2.0e-3 prints as 2.0 × 10⁻³ (the issue's own example)
SCI_HIGH = 1e5

_SUPERSCRIPT = str.maketrans("0123456789-+.", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺·")
MINUS = "\u2212"  # the typeset minus sign; a hyphen is not one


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


def _typeset_minus(text: str) -> str:
    return MINUS + text[1:] if text.startswith("-") else text


def format_number(x: float, sig: int = 3) -> str:
    """``9.81``, ``0.0500``, ``2.0 × 10⁻³``, ``−1.96`` (``sig`` significant figures, trailing
    zeros kept, a real minus sign)."""
    x = _check(x, sig)
    if _use_scientific(x, sig):
        return _scientific(x, sig)
    return _typeset_minus(_fixed(x, sig))


def _scientific(x: float, sig: int) -> str:
    mantissa, exp = _split(x, sig)
    return f"{_typeset_minus(mantissa)} × 10{str(exp).translate(_SUPERSCRIPT)}"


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


# -- numbers as people read them, and as an LMS scores them -----------------------------------

MAX_SIG = 15


def _digits(x: float) -> int:
    """Significant digits of the shortest text that reads back as ``x`` (1 for 0)."""
    if x == 0 or not math.isfinite(x):
        return 1
    mantissa = f"{Decimal(repr(float(x))).normalize():e}".partition("e")[0]
    return max(1, len(mantissa.lstrip("-").replace(".", "")))


def shown_sig(value: float, sig_figs: int | None, halfwidth: float = 0.0) -> int:
    """Significant figures a key is shown with: the item's ``sig_figs`` (without them, the
    digits the value was written with, at most 4); more only where the shown key would
    otherwise lie outside the item's own tolerance, so a student who copies it scores."""
    n = sig_figs or min(_digits(value), 4)
    while n < MAX_SIG and halfwidth > 0 and abs(round_sig(value, n) - value) > halfwidth:
        n += 1
    return n


def tolerance_sig(halfwidth: float) -> int:
    """1 significant figure for a tolerance, 2 when it starts with a 1 or a 2 (± 0.16, ± 0.4)."""
    if halfwidth <= 0 or not math.isfinite(halfwidth):
        return 1
    lead = int(f"{halfwidth:.1e}"[0])
    return 2 if lead in (1, 2) else 1


def format_tolerance(halfwidth: float, unit: str = "", *, scientific: bool | None = None) -> str:
    """``± 0.16 kg·m/s``: the half-width at 1–2 significant figures (trailing zeros dropped);
    in scientific notation as its key is (``scientific``), else when it is tiny or huge."""
    n = tolerance_sig(halfwidth)
    r = round_sig(halfwidth, n)
    if scientific is None:
        scientific = r < SCI_LOW or r >= SCI_HIGH
    if r != 0 and scientific:
        text = _scientific(r, n)
    else:
        text = _positional(Decimal(repr(r)))
    u = pretty_unit(unit) if unit.strip() else ""
    return f"± {text}" + ((u if u == "°" else f" {u}") if u else "")


def format_key(value: float, unit: str = "", sig_figs: int | None = None,
               halfwidth: float = 0.0, *, with_tolerance: bool = True) -> str:
    """The one way a numeric key is shown: ``38.1 N (± 0.4 N)``, ``−1.602 × 10⁻⁹ J``.

    The value at :func:`shown_sig` figures, a real minus sign, the tolerance rounded."""
    sig = shown_sig(value, sig_figs, halfwidth)
    text = format_quantity(value, unit, sig)
    if with_tolerance and halfwidth > 0:
        text += f" ({format_tolerance(halfwidth, unit, scientific=_use_scientific(value, sig))})"
    return text


# machine numbers ------------------------------------------------------------------------------

SHIFT_SHARE = 0.01  # the machine key may sit at most 1 % of the tolerance away from the key
TOL_SIG = 3  # figures of a machine tolerance (rounded up)


class ScoringWindow(NamedTuple):
    """What an LMS scores with: the key, the half-width, and the bounds they make."""

    value: float
    halfwidth: float
    lower: float
    upper: float


def _clean(x: float) -> Decimal:
    """``x`` without binary noise (``0.027530000000000002`` → ``0.02753``)."""
    return Decimal(f"{float(x):.12g}")


def _ceil_sig(x: Decimal, n: int) -> Decimal:
    if x == 0:
        return x
    exp = x.adjusted() - (n - 1)
    return x.quantize(Decimal(1).scaleb(exp), rounding=ROUND_CEILING)


def scoring_window(value: float, halfwidth: float, sig_figs: int | None = None) -> ScoringWindow:
    """The key and tolerance to give an LMS: short numbers that accept every response the
    item accepts (``[value ± halfwidth]`` lies inside ``[key ± tolerance]``) and hardly more.

    The key is ``value`` at the fewest figures (from the item's own) that keep it within
    1 % of the tolerance of ``value``; the tolerance is the rest, rounded *up* to 3 figures.
    With no tolerance the key is ``value`` itself (exact comparison)."""
    value, halfwidth = float(value), abs(float(halfwidth))
    if not math.isfinite(value) or not math.isfinite(halfwidth):
        raise ValueError("cannot score with a non-finite key or tolerance")
    v = Decimal(repr(value))
    if halfwidth == 0:
        return ScoringWindow(value, 0.0, value, value)
    key = v
    for n in range(max(1, sig_figs or 1), MAX_SIG + 1):
        candidate = Decimal(f"{value:.{n - 1}e}")
        if abs(candidate - v) <= Decimal(repr(halfwidth)) * Decimal(repr(SHIFT_SHARE)):
            key = candidate
            break
    need = Decimal(repr(halfwidth)) + abs(key - v)
    tol = _ceil_sig(_clean(float(need)), TOL_SIG)
    if tol < need:  # cleaning dropped a last digit: round up from the exact sum instead
        tol = _ceil_sig(need, TOL_SIG)
    return ScoringWindow(float(key), float(tol), float(key - tol), float(key + tol))


BOUND_SHARE = 2000  # bounds move outward by less than 1/2000 of the window's half-width


def outward_bounds(lower: Decimal, upper: Decimal) -> tuple[Decimal, Decimal]:
    """``lower`` rounded down and ``upper`` up at the coarsest power of ten that moves each
    by less than 1/2000 of the half-width: short bounds (``10.9946`` for ``10.994603773626``)
    that accept every response inside the exact window and only a sliver more."""
    half = (upper - lower) / 2
    if half <= 0:
        return lower, upper
    quantum = Decimal(1).scaleb((half / BOUND_SHARE).adjusted())
    down = lower.quantize(quantum, rounding=ROUND_FLOOR)
    up = upper.quantize(quantum, rounding=ROUND_CEILING)
    return down, up


def _positional(d: Decimal) -> str:
    text = f"{d.normalize():f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def machine_text(x: float) -> str:
    """A machine-read number in plain positional notation (``-0.000000001602``, ``11.1``,
    ``86800``): no exponent, which some readers (the GIFT grammar) refuse, and the shortest
    digits that read back as ``x``."""
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"cannot write non-finite number {x}")
    return _positional(Decimal(repr(x)))

"""The numbers an LMS scores with: short, and never narrower than the item's own window.

Checked with exact decimal arithmetic on the written text (what the LMS reads), not on the
floats the function returns."""

from __future__ import annotations

import math
from decimal import Decimal

from hypothesis import assume, given, settings
from hypothesis import strategies as st

from quizgen.symbolic.numeric import format_key, machine_text, round_sig, scoring_window

finite = st.floats(min_value=-1e12, max_value=1e12, allow_nan=False, allow_infinity=False)
magnitudes = st.builds(lambda m, e: m * 10.0**e, st.floats(-9.99, 9.99), st.integers(-12, 12))
values = st.one_of(finite, magnitudes)
rel = st.sampled_from([0.001, 0.005, 0.01, 0.02, 0.05, 0.1])


def _sig_digits(text: str) -> int:
    digits = text.lstrip("-").replace(".", "").lstrip("0")
    if "." not in text:
        digits = digits.rstrip("0")
    return max(1, len(digits))


@settings(max_examples=600, deadline=None)
@given(values, rel, st.one_of(st.none(), st.integers(1, 6)))
def test_machine_window_holds_the_items_window(value: float, rel_tol: float,
                                               sig: int | None) -> None:
    half = rel_tol * abs(value)
    assume(abs(value) > 1e-300 and half > 1e-300)  # not subnormal floats (no digits to spare)
    win = scoring_window(value, half, sig)
    key_text, tol_text = machine_text(win.value), machine_text(win.halfwidth)
    assert "e" not in key_text.lower() and "e" not in tol_text.lower()
    key, tol = Decimal(key_text), Decimal(tol_text)
    v, h = Decimal(repr(value)), Decimal(repr(half))
    # the machine key lies inside its own item's window (within 1 % of the tolerance)
    assert abs(key - v) <= h / 100
    # every response the item accepts is accepted: [v - h, v + h] inside [key - tol, key + tol]
    assert key - tol <= v - h and v + h <= key + tol
    # and hardly more: the window grows by at most 3 %
    assert tol <= h * Decimal("1.03")
    # short: a 3-figure tolerance and a key of few more figures than the item shows
    assert _sig_digits(tol_text) <= 3
    needed = 1 + math.ceil(math.log10(5 / rel_tol * 100))  # figures a 1 %-of-tol shift needs
    assert _sig_digits(key_text) <= max(sig or 1, needed)
    # the bounds written are exactly key ± tol
    assert Decimal(machine_text(win.lower)) == key - tol
    assert Decimal(machine_text(win.upper)) == key + tol


@settings(max_examples=300, deadline=None)
@given(values, rel, st.integers(2, 6))
def test_the_shown_key_scores(value: float, rel_tol: float, sig: int) -> None:
    """A student who copies the key as shown (at the item's figures) is marked right."""
    half = rel_tol * abs(value)
    assume(half > 0 and math.isfinite(half))
    shown = round_sig(value, sig)
    assume(abs(shown - value) <= half)
    win = scoring_window(value, half, sig)
    assert win.lower <= shown <= win.upper


def test_no_tolerance_keeps_the_value() -> None:
    win = scoring_window(1.56391304348, 0.0, 3)
    assert (win.value, win.halfwidth) == (1.56391304348, 0.0)


def test_examples_from_the_issue() -> None:
    assert format_key(38.1013, "N", 3, 0.381013) == "38.1 N (± 0.4 N)"
    assert format_key(-0.0727, "m", 3, 0.000727) == "−0.0727 m (± 0.0007 m)"
    assert format_key(-1.602e-9, "J", 4, 1.602e-11) == "−1.602 × 10⁻⁹ J (± 1.6 × 10⁻¹¹ J)"
    assert format_key(16.4, "kg m/s", 2, 0.164) == "16.4 kg·m/s (± 0.16 kg·m/s)"  # 16 would fail
    win = scoring_window(38.1013, 0.381013, 3)
    assert (machine_text(win.value), machine_text(win.halfwidth)) == ("38.1", "0.383")
    win = scoring_window(-1.602e-9, 1.602e-11, 4)
    assert machine_text(win.value) == "-0.000000001602"
    assert machine_text(win.halfwidth) == "0.0000000000161"

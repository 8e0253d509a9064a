"""Independent checks: pendulum (RK4), oscillator, Atwood (Newton's second law), symbolic MCQs
against the seed chapter's printed answers (Q15–Q20)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tests.unit._gen_helpers import (
    assert_close,
    check_mcq_key,
    correct_text,
    mcq_variants,
    numeric_variants,
)

G = 9.81


def rk4_periods(theta0_deg: np.ndarray, dtau: float = 2e-3) -> np.ndarray:
    """Dimensionless periods τ_T (T = τ_T √(l/g)) of θ'' = −sin θ released from rest at θ₀.

    Integrates all amplitudes at once with classical RK4 and finds the first zero of θ
    (a quarter period) by linear interpolation — θ'' = 0 there, so the error is third order.
    """
    th = np.radians(np.asarray(theta0_deg, dtype=float))
    om = np.zeros_like(th)
    quarter = np.full_like(th, np.nan)
    tau = 0.0
    while np.isnan(quarter).any():
        k1t, k1o = om, -np.sin(th)
        k2t, k2o = om + 0.5 * dtau * k1o, -np.sin(th + 0.5 * dtau * k1t)
        k3t, k3o = om + 0.5 * dtau * k2o, -np.sin(th + 0.5 * dtau * k2t)
        k4t, k4o = om + dtau * k3o, -np.sin(th + dtau * k3t)
        nth = th + dtau / 6 * (k1t + 2 * k2t + 2 * k3t + k4t)
        nom = om + dtau / 6 * (k1o + 2 * k2o + 2 * k3o + k4o)
        crossed = np.isnan(quarter) & (th > 0) & (nth <= 0)
        quarter[crossed] = tau + dtau * th[crossed] / (th[crossed] - nth[crossed])
        th, om, tau = nth, nom, tau + dtau
        if tau > 100:  # pragma: no cover - safety net
            raise AssertionError("no zero crossing")
    return 4 * quarter


def test_rk4_reference_is_accurate() -> None:
    # the integrator itself reproduces 2π for a tiny amplitude
    assert abs(rk4_periods(np.array([0.01]))[0] - 2 * math.pi) < 1e-6


def test_small_angle_period_within_stated_accuracy() -> None:
    rows = list(numeric_variants("pendulum.small-angle-period", 60))
    taus = rk4_periods(np.array([p["theta0"] for p, _, _ in rows]))
    for (p, key, unit), tau in zip(rows, taus, strict=True):
        assert unit == "s" and p["theta0"] <= 10
        exact = tau * math.sqrt(p["l"] / G)
        assert abs(key - exact) / exact <= 0.002  # the stem promises < 0.2 %
        assert_close(key, 2 * math.pi * math.sqrt(p["l"] / G))  # the stated approximation
    check_mcq_key("pendulum.small-angle-period", lambda p: 2 * math.pi * math.sqrt(p["l"] / G))


def test_large_amplitude_period_matches_rk4() -> None:
    rows = list(numeric_variants("pendulum.large-amplitude-period", 40))
    taus = rk4_periods(np.array([p["theta0"] for p, _, _ in rows]))
    for (p, key, _), tau in zip(rows, taus, strict=True):
        assert p["theta0"] >= 40
        assert_close(key, tau * math.sqrt(p["l"] / G), rel=1e-6)


def test_large_amplitude_mcq_key() -> None:
    for p, item in mcq_variants("pendulum.large-amplitude-period", 10):
        tau = rk4_periods(np.array([p["theta0"]]))[0]
        shown = correct_text(item)
        value = float(shown.strip("$").split("\\")[0])
        assert abs(value - tau * math.sqrt(p["l"] / G)) <= 0.0006 * value  # 4 significant figures


def test_oscillator_timing() -> None:
    for gen_id, f in (
        ("oscillator.angular-frequency", lambda p: math.sqrt(p["k"] / p["m"])),
        ("oscillator.frequency", lambda p: math.sqrt(p["k"] / p["m"]) / (2 * math.pi)),
        ("oscillator.period", lambda p: 2 * math.pi * math.sqrt(p["m"] / p["k"])),
    ):
        for p, key, _ in numeric_variants(gen_id):
            assert_close(key, f(p))
        check_mcq_key(gen_id, f)


def test_oscillator_energy_from_simulation() -> None:
    # velocity Verlet on m x'' = −k x: the energy at the equilibrium point is ½ m v_max²
    for p, key, _ in numeric_variants("oscillator.energy", 10):
        m, k, A = p["m"], p["k"], p["A"] / 100
        x, v, dt = A, 0.0, 1e-4 * math.sqrt(m / k)
        vmax = 0.0
        for _ in range(int(2 * math.pi / dt * math.sqrt(m / k) / 4) + 50):
            a = -k * x / m
            x += v * dt + 0.5 * a * dt * dt
            v += 0.5 * (a - k * x / m) * dt
            vmax = max(vmax, abs(v))
        assert abs(key - 0.5 * m * vmax**2) <= 1e-6 * key
    check_mcq_key("oscillator.energy", lambda p: 0.5 * p["k"] * (p["A"] / 100) ** 2)


def _newton(p: dict) -> tuple[float, float]:
    """Free-body diagrams: m1 g − T = m1 a, T − m2 g = m2 a (solved as a 2×2 system)."""
    m1, m2 = p["m1"], p["m2"]
    a, T = np.linalg.solve(np.array([[m1, 1.0], [m2, -1.0]]), np.array([m1 * G, -m2 * G]))
    return float(a), float(T)


def test_atwood_newton_second_law() -> None:
    for p, key, _ in numeric_variants("atwood.acceleration"):
        assert_close(key, _newton(p)[0])
    for p, key, _ in numeric_variants("atwood.tension"):
        assert_close(key, _newton(p)[1])
    for p, key, _ in numeric_variants("atwood.speed"):
        assert_close(key, math.sqrt(2 * _newton(p)[0] * p["d"]))
    check_mcq_key("atwood.acceleration", lambda p: _newton(p)[0])
    check_mcq_key("atwood.tension", lambda p: _newton(p)[1])
    check_mcq_key("atwood.speed", lambda p: math.sqrt(2 * _newton(p)[0] * p["d"]))


COORD_TEX = {"theta": r"\theta", "phi": r"\phi", "psi": r"\psi"}

# The seed chapter's printed answers (Q15–Q20), with the coordinate renamed per variant.
SEED_KEYS = {
    "pendulum.equation": lambda q: rf"$\ddot{{{COORD_TEX[q]}}} + \frac{{g}}{{l}}\sin{COORD_TEX[q]} = 0$",
    "pendulum.lagrangian": lambda q: (rf"$L = \frac{{1}}{{2}} m l^{{2}} \dot{{{COORD_TEX[q]}}}^{{2}} - "
                                      rf"m g l (1 - \cos{COORD_TEX[q]})$"),
    "oscillator.equation": lambda q: rf"$m\ddot{{{q}}} + k{q} = 0$",
    "oscillator.lagrangian": lambda q: rf"$L = \frac{{1}}{{2}} m\dot{{{q}}}^{{2}} - \frac{{k{q}^{{2}}}}{{2}}$",
    "atwood.equation": lambda q: rf"$\ddot{{{q}}} = \frac{{(m_{{1}} - m_{{2}}) g}}{{(m_{{1}} + m_{{2}})}}$",
}


@pytest.mark.parametrize("gen_id", sorted(SEED_KEYS))
def test_symbolic_mcq_key_is_the_seed_answer(gen_id: str) -> None:
    names: set[str] = set()
    for p, item in mcq_variants(gen_id, 30):
        assert correct_text(item) == SEED_KEYS[gen_id](p["coord"])
        wrong = [o for o in item.options if not o.correct]
        assert len(wrong) == 3
        names.update(o.misconception or "" for o in wrong)
    assert len(names) >= 3  # several named errors appear across variants


def test_seed_q15_distractor_pattern_reproducible() -> None:
    # Q15: dropped dot, inverted g/l, sin → cos
    seen = set()
    for _, item in mcq_variants("pendulum.equation", 40):
        seen.update(o.misconception for o in item.options if not o.correct)
    assert {"dropped-dot", "inverted-ratio", "sin-cos-swap"} <= seen


def test_pendulum_figure_from_params() -> None:
    for p, item in mcq_variants("pendulum.small-angle-period", 3):
        assert item.figure is not None
        labels = " ".join(e.text for e in item.figure.elements if e.kind == "label")
        assert f"{p['theta0']:g}" in labels and f"{p['l']:g}" in labels

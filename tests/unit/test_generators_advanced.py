"""Independent checks: generalised force, D'Alembert, generated EOM, bead on a rotating wire,
charged particle in a magnetic field."""

from __future__ import annotations

import math
import re

import numpy as np
from tests.unit._gen_helpers import (
    assert_close,
    check_mcq_key,
    correct_text,
    mcq_variants,
    numeric_variants,
    printed_value,
)

from quizgen.domain import NumericItem
from quizgen.generators.registry import get_generator

G = 9.81
CODATA = {  # independent reference values: mass (kg), charge (C)
    "proton": (1.67262192369e-27, 1.602176634e-19),
    "alpha": (6.6446573357e-27, 2 * 1.602176634e-19),
    "deuteron": (3.3435837724e-27, 1.602176634e-19),
}


def _q_theta(p: dict) -> float:
    """Q = F·∂r/∂θ with ∂r/∂θ by central differences of the bob's position."""
    th, length, h = math.radians(p["theta"]), p["l"], 1e-6

    def pos(a: float) -> np.ndarray:
        return np.array([length * math.sin(a), -length * math.cos(a)])

    dr = (pos(th + h) - pos(th - h)) / (2 * h)
    return float(np.dot([p["F"], -p["m"] * G], dr))


def test_generalised_force_finite_difference() -> None:
    for p, key, _ in numeric_variants("generalised-force.pendulum"):
        assert_close(key, _q_theta(p), rel=1e-7)
    check_mcq_key("generalised-force.pendulum", _q_theta)


def _table(p: dict) -> float:
    # Newton: m1 a = T, m2 g − T = m2 a
    a, _ = np.linalg.solve(np.array([[p["m1"], -1.0], [p["m2"], 1.0]]), np.array([0.0, p["m2"] * G]))
    return float(a)


def test_dalembert_table_pulley_newton() -> None:
    for p, key, _ in numeric_variants("dalembert.table-pulley"):
        assert_close(key, _table(p))
    check_mcq_key("dalembert.table-pulley", _table)


def test_principles_match_the_seed() -> None:
    for p, item in mcq_variants("dalembert.principle", 10):
        key = correct_text(item)
        if p["ask"] == "dalembert":  # seed Q13 (b)
            assert r"- \dot{\vec p}_i" in key and "^{(a)}" not in key
        else:  # seed Q12 (a)
            assert "^{(a)}" in key and r"\dot" not in key


def _poly(text: str):  # type: ignore[no-untyped-def]
    """'15 x^{2} + 2 x - 3' → callable (integer coefficients, as the stems print them)."""
    terms = []
    for sign, coef, var, exp in re.findall(r"([+-]?)\s*(\d*)\s*(x?)(?:\^\{(\d+)\})?", text):
        if not coef and not var:
            continue
        c = float(coef) if coef else 1.0
        n = (int(exp) if exp else 1) if var else 0
        terms.append(((-c if sign == "-" else c), n))
    return lambda x: sum(c * x**n for c, n in terms)


def test_generated_eom_key_is_m_xddot_plus_dV() -> None:
    pts = np.array([-1.3, -0.4, 0.7, 1.9])
    for _, item in mcq_variants("lagrange.eom-generated", 40):
        V = _poly(re.search(r"- \\left\((.*?)\\right\)\$", item.stem).group(1))  # type: ignore[union-attr]
        key = correct_text(item)
        assert key.startswith(r"$m\ddot{x} + \left(")
        dV = _poly(re.search(r"\\left\((.*)\\right\)", key).group(1))  # type: ignore[union-attr]
        h = 1e-5
        for x in pts:
            fd = (V(x + h) - V(x - h)) / (2 * h)
            assert abs(dV(x) - fd) <= 1e-5 * max(1.0, abs(fd))


def _bead_rk4(p: dict, steps: int = 4000) -> float:
    w, r, v = p["omega"], p["r0"], 0.0
    dt = p["t"] / steps
    for _ in range(steps):
        k1r, k1v = v, w * w * r
        k2r, k2v = v + 0.5 * dt * k1v, w * w * (r + 0.5 * dt * k1r)
        k3r, k3v = v + 0.5 * dt * k2v, w * w * (r + 0.5 * dt * k2r)
        k4r, k4v = v + dt * k3v, w * w * (r + dt * k3r)
        r += dt / 6 * (k1r + 2 * k2r + 2 * k3r + k4r)
        v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return r


def test_bead_rotating_wire_rk4() -> None:
    for p, key, _ in numeric_variants("rotating-bead.distance", 15):
        assert_close(key, _bead_rk4(p), rel=1e-6)


def _orbit_radius(p: dict, m: float, q: float) -> float:
    """Integrate m dv/dt = q v × B with RK4, then take the circumradius of three orbit points."""
    wc = q * p["B"] / m
    state = np.array([0.0, 0.0, p["v"], 0.0])

    def f(s: np.ndarray) -> np.ndarray:
        return np.array([s[2], s[3], wc * s[3], -wc * s[2]])

    period = 2 * math.pi / wc
    dt = period / 3000
    pts = [state[:2].copy()]
    for k in range(1, 1001):
        k1 = f(state)
        k2 = f(state + 0.5 * dt * k1)
        k3 = f(state + 0.5 * dt * k2)
        k4 = f(state + dt * k3)
        state = state + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if k in (500, 1000):
            pts.append(state[:2].copy())
    a, b, c = (np.linalg.norm(pts[i] - pts[j]) for i, j in ((0, 1), (1, 2), (0, 2)))
    u, w = pts[1] - pts[0], pts[2] - pts[0]
    area = abs(u[0] * w[1] - u[1] * w[0]) / 2
    return float(a * b * c / (4 * area))


def test_cyclotron_radius_from_lorentz_motion() -> None:
    """From the mass and charge the stem prints: the printed data give the key exactly."""
    gen = get_generator("charged-particle.cyclotron-radius")
    for seed in range(15):
        item = gen.generate(seed, 0, "numeric")
        assert isinstance(item, NumericItem) and item.variant is not None
        p = dict(item.variant.params)
        m, q = printed_value(item.stem, "m"), printed_value(item.stem, "q")
        ref_m, ref_q = CODATA[p["particle"]]
        assert abs(m / ref_m - 1) < 1e-4 and abs(q / ref_q - 1) < 1e-4  # rounded CODATA
        assert_close(item.answer.value, _orbit_radius(p, m, q), rel=1e-6)

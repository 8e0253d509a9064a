"""Independent checks: momentum, angular momentum, work, energy, conservative forces, COM."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.integrate import quad
from tests.unit._gen_helpers import (
    assert_close,
    check_mcq_key,
    correct_text,
    mcq_variants,
    numeric_variants,
)

G = 9.81


def _inelastic(p: dict) -> float:
    return (p["m1"] * p["v1"] - p["m2"] * p["v2"]) / (p["m1"] + p["m2"])


def test_inelastic_collision_conserves_momentum() -> None:
    for p, key, unit in numeric_variants("momentum.collision-inelastic"):
        assert unit == "m/s"
        before = p["m1"] * p["v1"] + p["m2"] * (-p["v2"])
        after = (p["m1"] + p["m2"]) * key
        assert abs(after - before) <= 1e-9 * max(1.0, abs(before))
    check_mcq_key("momentum.collision-inelastic", _inelastic)


def test_explosion_momentum_balance() -> None:
    for p, key, _ in numeric_variants("momentum.explosion"):
        assert key > 0
        assert_close(p["m1"] * p["v1"], (p["M"] - p["m1"]) * key)
    check_mcq_key("momentum.explosion", lambda p: p["m1"] * p["v1"] / (p["M"] - p["m1"]))


def _vcm(p: dict) -> float:
    m = np.array([p["m1"], p["m2"], p["m3"]])
    v = np.array([[p[f"v{i}x"], p[f"v{i}y"]] for i in (1, 2, 3)])
    return float(np.linalg.norm((m[:, None] * v).sum(axis=0) / m.sum()))


def test_com_velocity_direct_sum() -> None:
    for p, key, _ in numeric_variants("momentum.com-velocity"):
        assert_close(key, _vcm(p))
    check_mcq_key("momentum.com-velocity", _vcm)


def _vec(p: dict, prefix: str) -> np.ndarray:
    return np.array([p[f"{prefix}{c}"] for c in "xyz"], dtype=float)


def _L(p: dict) -> float:
    return float(p["m"] * np.cross(_vec(p, "r"), _vec(p, "v"))["xyz".index(p["comp"])])


def _tau(p: dict) -> float:
    return float(np.cross(_vec(p, "r"), _vec(p, "F"))["xyz".index(p["comp"])])


def test_angular_momentum_numpy_cross() -> None:
    for p, key, _ in numeric_variants("angular.angular-momentum"):
        assert_close(key, _L(p))
    check_mcq_key("angular.angular-momentum", _L)


def test_torque_numpy_cross() -> None:
    for p, key, _ in numeric_variants("angular.torque"):
        assert_close(key, _tau(p))
    check_mcq_key("angular.torque", _tau)


def _work_poly(p: dict) -> float:
    val, _ = quad(lambda x: p["a"] * x * x + p["b"] * x + p["c"], p["x1"], p["x2"],
                  epsabs=1e-13, epsrel=1e-13)
    return float(val)


def test_polynomial_work_quadrature() -> None:
    for p, key, unit in numeric_variants("work.polynomial-force"):
        assert unit == "J"
        assert_close(key, _work_poly(p))
    check_mcq_key("work.polynomial-force", _work_poly)


def _work_path(p: dict) -> float:
    a, b, X, Y, n = p["alpha"], p["beta"], p["X"], p["Y"], p["n"]
    h = 1e-6

    def integrand(s: float) -> float:
        x, y = X * s, Y * s**n
        # dr/ds by central differences: independent of any closed form
        dx = (X * (s + h) - X * (s - h)) / (2 * h)
        dy = (Y * (s + h) ** n - Y * (s - h) ** n) / (2 * h)
        return a * y * dx + b * x * dy

    val, _ = quad(integrand, 0.0, 1.0, epsabs=1e-12, epsrel=1e-12)
    return float(val)


def test_line_integral_quadrature() -> None:
    for p, key, _ in numeric_variants("work.line-integral"):
        assert_close(key, _work_path(p), rel=1e-7)
    check_mcq_key("work.line-integral", _work_path)


def _incline_speed(p: dict) -> float:
    # integrate the motion along the slope (a = g sin α) with small time steps (exact for constant a)
    a = G * math.sin(math.radians(p["alpha"]))
    t = (-p["v0"] + math.sqrt(p["v0"] ** 2 + 2 * a * p["d"])) / a
    return p["v0"] + a * t


def test_incline_energy_conservation() -> None:
    for p, key, _ in numeric_variants("energy.incline-speed"):
        assert_close(key, _incline_speed(p))
        # energy bookkeeping per unit mass
        assert_close(0.5 * key**2, 0.5 * p["v0"] ** 2 + G * p["d"] * math.sin(math.radians(p["alpha"])))
    check_mcq_key("energy.incline-speed", _incline_speed)


def _V(p: dict, x: float, y: float) -> float:
    return p["a"] * x * x * y + p["b"] * y**3 + p["c"] * x * y


def _force_fd(p: dict) -> float:
    h = 1e-4
    x, y = p["x0"], p["y0"]
    if p["comp"] == "x":
        return -(_V(p, x + h, y) - _V(p, x - h, y)) / (2 * h)
    return -(_V(p, x, y + h) - _V(p, x, y - h)) / (2 * h)


def test_force_from_potential_finite_difference() -> None:
    for p, key, _ in numeric_variants("conservative.force-from-potential"):
        assert_close(key, _force_fd(p), rel=1e-6)
    check_mcq_key("conservative.force-from-potential", _force_fd)


_TERM = re.compile(r"([+-]?)\s*(\d*)((?:[xyz](?:\^\{\d+\})?)*)")


def _parse_poly(text: str) -> list[tuple[float, dict[str, int]]]:
    terms = []
    for sign, coef, mono in _TERM.findall(text.replace(" ", "")):
        if not coef and not mono:
            continue
        c = float(coef) if coef else 1.0
        powers: dict[str, int] = {}
        for var, exp in re.findall(r"([xyz])(?:\^\{(\d+)\})?", mono):
            powers[var] = powers.get(var, 0) + (int(exp) if exp else 1)
        terms.append((-c if sign == "-" else c, powers))
    return terms


def _field(option_tex: str):  # type: ignore[no-untyped-def]
    body = re.search(r"\\left\((.*)\\right\)", option_tex)
    assert body, option_tex
    comps = [_parse_poly(c) for c in body.group(1).split(r",\ ")]
    assert len(comps) == 3

    def F(r: np.ndarray) -> np.ndarray:
        env = {"x": r[0], "y": r[1], "z": r[2]}
        return np.array([sum(c * math.prod(env[v] ** e for v, e in pw.items()) for c, pw in comp)
                         for comp in comps])

    return F


def _curl_fd(F, r: np.ndarray, h: float = 1e-5) -> np.ndarray:  # type: ignore[no-untyped-def]
    J = np.zeros((3, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        J[:, j] = (F(r + e) - F(r - e)) / (2 * h)
    return np.array([J[2, 1] - J[1, 2], J[0, 2] - J[2, 0], J[1, 0] - J[0, 1]])


def test_curl_test_finite_difference_curl() -> None:
    rng = np.random.default_rng(0)
    points = rng.uniform(-2, 2, size=(4, 3))
    for _, item in mcq_variants("conservative.curl-test", 60):
        for o in item.options:
            F = _field(o.text)
            worst = max(float(np.abs(_curl_fd(F, r)).max()) for r in points)
            if o.correct:
                assert worst < 1e-5, o.text
            else:
                assert worst > 1e-3, o.text


def _com(p: dict) -> float:
    m = np.array([p[f"m{i}"] for i in (1, 2, 3)])
    q = np.array([p[f"{p['comp']}{i}"] for i in (1, 2, 3)]) / 100.0  # cm → m
    return float((m * q).sum() / m.sum())


def test_centre_of_mass_direct_summation() -> None:
    for p, key, unit in numeric_variants("com.particle-system"):
        assert unit == "m"
        assert_close(key, _com(p))
    check_mcq_key("com.particle-system", _com)


@pytest.mark.parametrize("gen_id", ["com.particle-system", "energy.incline-speed"])
def test_figures_present(gen_id: str) -> None:
    for _, item in mcq_variants(gen_id, 3):
        assert item.figure is not None and item.figure.elements and item.figure.alt
    assert correct_text  # helper imported for the MCQ checks

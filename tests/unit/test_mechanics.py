"""Lagrangian core: equations match hand derivations; accelerations match Newton's law directly."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import sympy as sp

from quizgen.errors import GenerationError
from quizgen.symbolic import mechanics as M
from quizgen.symbolic.equivalence import equivalent, equivalent_equations

m, l, g, k, b, F = sp.symbols("m l g k b F", positive=True)  # noqa: E741
theta, thetadot, thetaddot = sp.symbols("theta thetadot thetaddot", real=True)
x, xdot, xddot = sp.symbols("x xdot xddot", real=True)
RNG = np.random.default_rng(7)


def _pendulum() -> M.LagrangianModel:
    return M.LagrangianModel(["theta"], m * l**2 * thetadot**2 / 2, -m * g * l * sp.cos(theta))


def test_pendulum_equation_acceleration_energy_omega() -> None:
    model = _pendulum()
    (eq,) = model.euler_lagrange()
    assert equivalent(eq.lhs - eq.rhs, m * l**2 * thetaddot + m * g * l * sp.sin(theta))
    acc = model.accelerations()["theta"]
    assert equivalent(acc, -g / l * sp.sin(theta))
    assert equivalent(
        model.hamiltonian_energy(), m * l**2 * thetadot**2 / 2 - m * g * l * sp.cos(theta)
    )
    assert sp.simplify(model.small_oscillation_omega2({"theta": 0}) - g / l) == 0
    assert model.energy_conserved()
    assert model.conserved_momenta() == {}
    # inverted position is unstable: ω² < 0
    assert sp.simplify(model.small_oscillation_omega2({"theta": sp.pi}) + g / l) == 0
    with pytest.raises(GenerationError, match="not an equilibrium"):
        model.small_oscillation_omega2({"theta": 1.0})


def test_pendulum_newton_and_energy_conservation_along_rk4() -> None:
    """Independent: Newton's tangential law m l θ̈ = −m g sin θ, and h constant on a trajectory."""
    model = _pendulum()
    f = M.compile_expr(model.accelerations()["theta"], ["theta", "thetadot", "g", "l", "m"])
    h = M.compile_expr(model.hamiltonian_energy(), ["theta", "thetadot", "g", "l", "m"])
    gv, lv, mv = 9.81, 1.3, 0.7
    th = RNG.uniform(-3, 3, 50)
    assert np.allclose(f(th, 0.0, gv, lv, mv), -gv / lv * np.sin(th), rtol=1e-12)
    state = np.array([0.9, 0.0])
    dt = 1e-3

    def rhs(s: np.ndarray) -> np.ndarray:
        return np.array([s[1], f(s[0], s[1], gv, lv, mv)])

    e0 = h(state[0], state[1], gv, lv, mv)
    for _ in range(3000):
        k1 = rhs(state)
        k2 = rhs(state + dt / 2 * k1)
        k3 = rhs(state + dt / 2 * k2)
        k4 = rhs(state + dt * k3)
        state = state + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert h(state[0], state[1], gv, lv, mv) == pytest.approx(e0, rel=1e-9)


def test_harmonic_oscillator() -> None:
    model = M.LagrangianModel(["x"], m * xdot**2 / 2, k * x**2 / 2)
    assert equivalent(model.accelerations()["x"], -k * x / m)
    assert sp.simplify(model.small_oscillation_omega2({"x": 0}) - k / m) == 0
    assert equivalent(model.hamiltonian_energy(), m * xdot**2 / 2 + k * x**2 / 2)
    assert equivalent_equations(
        model.euler_lagrange()[0], sp.Eq(xddot + k / m * x, 0), variables=["x", "xddot"]
    )
    assert model.normal_mode_omega2({"x": 0}) == [k / m]


def test_atwood_matches_free_body_diagrams() -> None:
    m1, m2 = sp.symbols("m1 m2", positive=True)
    model = M.LagrangianModel(["x"], (m1 + m2) * xdot**2 / 2, -(m1 - m2) * g * x)
    acc = M.compile_expr(model.accelerations()["x"], ["m1", "m2", "g"])
    for _ in range(20):
        a1, a2, gv = RNG.uniform(0.5, 10), RNG.uniform(0.5, 10), 9.81
        # Newton on each body: m1 a = m1 g − T ; m2 a = T − m2 g  → solve for (a, T)
        A = np.array([[a1, 1.0], [a2, -1.0]])  # noqa: N806
        rhs = np.array([a1 * gv, -a2 * gv])
        a_newton, _ = np.linalg.solve(A, rhs)
        assert acc(a1, a2, gv) == pytest.approx(a_newton, rel=1e-12)
    assert model.conserved_momenta() == {}


def test_bead_on_rotating_wire_is_rheonomous_but_autonomous() -> None:
    r, rdot, omega = sp.symbols("r rdot omega", real=True)
    model = M.LagrangianModel(["r"], m * (rdot**2 + r**2 * omega**2) / 2, 0)
    acc = model.accelerations()["r"]
    # independent: smooth wire → no radial force in the inertial frame: r̈ − r θ̇² = 0, θ̇ = ω
    assert equivalent(acc, r * omega**2)
    # the energy function (not the total energy) is conserved: h = ½m(ṙ² − ω²r²)
    assert equivalent(model.hamiltonian_energy(), m * (rdot**2 - omega**2 * r**2) / 2)
    assert model.energy_conserved()
    assert sp.simplify(model.small_oscillation_omega2({"r": 0}) + omega**2) == 0


def test_explicit_time_pendulum_with_driven_support() -> None:
    t, a, Om = sp.symbols("t a Omega", positive=True)  # noqa: N806
    ys = a * sp.cos(Om * t)
    # Cartesian bob position, velocities differentiated by hand (θ → θ(t))
    xdot_b = l * sp.cos(theta) * thetadot
    ydot_b = sp.diff(ys, t) + l * sp.sin(theta) * thetadot
    T = m * (xdot_b**2 + ydot_b**2) / 2  # noqa: N806
    V = m * g * (ys - l * sp.cos(theta))  # noqa: N806
    model = M.LagrangianModel(["theta"], T, V)
    assert model.derivation.explicit_time
    assert not model.energy_conserved()
    # independent: in the support frame gravity is g + ÿs:  l θ̈ = −(g + ÿs) sin θ
    expected = -(g + sp.diff(ys, t, 2)) * sp.sin(theta) / l
    assert equivalent(model.accelerations()["theta"], expected)


def test_charged_particle_velocity_dependent_potential_matches_lorentz_force() -> None:
    q, B, E0 = sp.symbols("q B E0", positive=True)
    X, Y, Z = sp.symbols("x y z", real=True)  # noqa: N806
    Xd, Yd, Zd = sp.symbols("xdot ydot zdot", real=True)  # noqa: N806
    A = (-B * Y / 2, B * X / 2, 0)  # uniform B along z  # noqa: N806
    phi = -E0 * X  # uniform E along x
    U = q * phi - q * (Xd * A[0] + Yd * A[1] + Zd * A[2])  # noqa: N806
    model = M.LagrangianModel(["x", "y", "z"], m * (Xd**2 + Yd**2 + Zd**2) / 2, 0, U=U)
    acc = model.accelerations()
    args = ["x", "y", "z", "xdot", "ydot", "zdot", "m", "q", "B", "E0"]
    fns = [M.compile_expr(acc[c], args) for c in ("x", "y", "z")]
    for _ in range(10):
        vals = RNG.uniform(0.3, 3, len(args))
        pos, vel = vals[:3], vals[3:6]
        mv, qv, Bv, Ev = vals[6:]  # noqa: N806
        lorentz = qv * (np.array([Ev, 0, 0]) + np.cross(vel, [0, 0, Bv])) / mv
        got = [f(*vals) for f in fns]
        assert np.allclose(got, lorentz, rtol=1e-12)
        del pos
    assert set(model.conserved_momenta()) == {"z"}
    assert equivalent(model.conserved_momenta()["z"], m * Zd)


def test_cyclic_coordinate_in_central_potential() -> None:
    r, rdot, ph, phdot = sp.symbols("r rdot phi phidot", real=True)
    model = M.LagrangianModel(["r", "phi"], m * (rdot**2 + r**2 * phdot**2) / 2, -k / r)
    assert set(model.conserved_momenta()) == {"phi"}
    assert equivalent(model.conserved_momenta()["phi"], m * r**2 * phdot)
    # independent: radial Newton  m(r̈ − r φ̇²) = −k/r²
    assert equivalent(model.accelerations()["r"], r * phdot**2 - k / (m * r**2))
    assert equivalent(model.accelerations()["phi"], -2 * rdot * phdot / r)


def test_generalised_forces() -> None:
    # a horizontal force F on the bob at (l sin θ, −l cos θ): Q = F l cos θ
    Q = M.generalised_force([(l * sp.sin(theta), -l * sp.cos(theta))], [(F, 0)], theta)  # noqa: N806
    assert equivalent(Q, F * l * sp.cos(theta))
    damped = M.LagrangianModel(
        ["theta"], m * l**2 * thetadot**2 / 2, -m * g * l * sp.cos(theta), Q={"theta": -b * thetadot}
    )
    assert equivalent(
        damped.accelerations()["theta"], -g / l * sp.sin(theta) - b * thetadot / (m * l**2)
    )
    assert not damped.energy_conserved()
    with pytest.raises(GenerationError):
        M.generalised_force([(l,)], [], theta)


def test_double_pendulum_normal_modes() -> None:
    t1, t2, t1d, t2d = sp.symbols("theta1 theta2 theta1dot theta2dot", real=True)
    T = m * l**2 * t1d**2 + m * l**2 * t2d**2 / 2 + m * l**2 * t1d * t2d * sp.cos(t1 - t2)  # noqa: N806
    V = -2 * m * g * l * sp.cos(t1) - m * g * l * sp.cos(t2)  # noqa: N806
    model = M.LagrangianModel(["theta1", "theta2"], T, V)
    modes = sorted(model.normal_mode_omega2({"theta1": 0, "theta2": 0}), key=lambda e: float(e.subs({g: 1, l: 1})))
    # textbook: ω² = (2 ∓ √2) g/l for equal masses and lengths
    assert sp.simplify(modes[0] - (2 - sp.sqrt(2)) * g / l) == 0
    assert sp.simplify(modes[1] - (2 + sp.sqrt(2)) * g / l) == 0


def test_derivation_cache_and_timings() -> None:
    M.clear_cache()
    models = {
        "pendulum": (["theta"], m * l**2 * thetadot**2 / 2, -m * g * l * sp.cos(theta)),
        "sho": (["x"], m * xdot**2 / 2, k * x**2 / 2),
    }
    for coords, T, V in models.values():  # noqa: N806
        d1 = M.derive(coords, T, V)
        assert d1.seconds > 0  # timing figures are reported by benchmarks/generators.py
        assert M.derive(coords, T, V) is d1  # cached by structure
    other = M.derive(["x"], m * xdot**2 / 2, 2 * k * x**2 / 2)
    assert other is not M.derive(["x"], m * xdot**2 / 2, k * x**2 / 2)


def test_compile_expr_scalar_and_batched() -> None:
    expr = -g / l * sp.sin(theta)
    f = M.compile_expr(expr, ["theta", "g", "l"])
    assert f(0.5, 9.81, 2.0) == pytest.approx(-9.81 / 2 * math.sin(0.5))
    th = np.linspace(0, 1, 100_000)
    out = f(th, 9.81, 2.0)
    assert out.shape == th.shape and np.allclose(out, -9.81 / 2 * np.sin(th))
    fm = M.compile_expr(expr, [sp.Symbol("theta"), "g", "l"], backend="math")
    assert fm(0.5, 9.81, 2.0) == pytest.approx(f(0.5, 9.81, 2.0))
    const = M.compile_expr(sp.pi * 2, ["x"])
    assert const(1.0) == pytest.approx(2 * math.pi)
    assert np.allclose(const(np.zeros(5)), 2 * math.pi) and const(np.zeros(5)).shape == (5,)
    assert M.compile_expr(expr, ["theta", "g", "l"]) is f  # cached
    with pytest.raises(GenerationError, match="not among the arguments"):
        M.compile_expr(expr, ["theta", "g"])
    assert M.evaluate(expr, {"theta": 0.5, "g": 9.81, "l": 2.0}) == pytest.approx(f(0.5, 9.81, 2.0))


def test_model_input_validation() -> None:
    with pytest.raises(GenerationError, match="parse text first"):
        M.LagrangianModel(["x"], "m*xdot**2/2", 0)  # type: ignore[arg-type]
    with pytest.raises(GenerationError, match="at least one"):
        M.LagrangianModel([], m, 0)
    with pytest.raises(GenerationError, match="singular"):
        M.LagrangianModel(["x"], m * x**2, 0).accelerations()
    with pytest.raises(GenerationError, match="unknown coordinates"):
        M.LagrangianModel(["x"], m * xdot**2, 0, Q={"y": F})


# -- equivalence (used to prove wrong symbolic options differ from the key) -------------------


def test_equivalence_by_sampling_and_exact_fallback() -> None:
    y = sp.Symbol("y", positive=True)
    assert equivalent(sp.sin(x) ** 2 + sp.cos(x) ** 2, 1)
    assert equivalent((x + y) ** 2, x**2 + 2 * x * y + y**2)
    assert not equivalent(x / y, y / x)
    assert not equivalent(sp.sin(theta), sp.cos(theta))
    assert not equivalent(2 * sp.pi * sp.sqrt(l / g), sp.sqrt(l / g))
    # a difference far below any sampling tolerance is still detected
    assert not equivalent(x, x + sp.Rational(1, 10**6))
    # sqrt of a negative quantity on the whole sampled box: sampling gives nan → sympy decides
    assert equivalent(sp.sqrt(x - 10) * 2, 2 * sp.sqrt(x - 10))
    assert equivalent(sp.log(x * y), sp.log(x) + sp.log(y))  # positive y, sampled x > 0
    assert equivalent(3, sp.Integer(3)) and not equivalent(3, 3.5)
    # equations: same up to a factor that may depend on parameters, not on the variables
    a_eq = sp.Eq(m * l**2 * thetaddot + m * g * l * sp.sin(theta), 0)
    b_eq = sp.Eq(thetaddot + g / l * sp.sin(theta), 0)
    dyn = ["theta", "thetadot", "thetaddot"]
    assert equivalent_equations(a_eq, b_eq, variables=dyn)
    assert not equivalent_equations(a_eq, b_eq)  # factor m l² is not a pure constant
    assert not equivalent_equations(a_eq, sp.Eq(thetaddot + g / l * sp.cos(theta), 0), variables=dyn)
    assert not equivalent_equations(a_eq, sp.Eq(thetaddot - g / l * sp.sin(theta), 0), variables=dyn)


def test_equivalence_is_fast_and_cached() -> None:
    start = time.perf_counter()
    for i in range(1, 60):
        assert not equivalent(i * sp.sin(x) * m, sp.cos(x) * m)
    assert time.perf_counter() - start < 60  # hang guard
    start = time.perf_counter()
    for i in range(1, 60):
        equivalent(i * sp.sin(x) * m, sp.cos(x) * m)
    assert time.perf_counter() - start < 30  # hang guard

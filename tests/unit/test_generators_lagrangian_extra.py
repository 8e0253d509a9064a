"""Generalised force, D'Alembert, generated Lagrange equations, bead on a rotating wire and
charged particle generators: validity over many seeds, determinism, and keys checked by an
independent method (finite differences, Newton's laws, numerical integration, Lorentz force)."""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.stats import chisquare
from tests.unit._gen_helpers import printed_value

from quizgen.domain import NumericItem, SingleChoiceItem
from quizgen.generators import builtin, charged_particle, generalised, registry, rotating_bead
from quizgen.generators.base import Generator, make_rng
from quizgen.generators.options import SymbolicCandidate, validate_option_set
from quizgen.generators.qa import check_one
from quizgen.symbolic.equivalence import equivalent, equivalent_equations
from quizgen.symbolic.numeric import round_sig
from quizgen.symbolic.parse import parse_expression

MODULES = (generalised, rotating_bead, charged_particle)
CLASSES: list[type[Generator]] = [c for mod in MODULES for c in mod.GENERATORS]
GENS: dict[str, Generator] = {c.id: c() for c in CLASSES}
SEEDS = 300
G = 9.81


def gen(gen_id: str) -> Generator:
    return GENS[gen_id]


def numeric_items(gen_id: str, n: int = SEEDS) -> list[NumericItem]:
    out = []
    for seed in range(n):
        item = gen(gen_id).generate(seed, 0, "numeric")
        assert isinstance(item, NumericItem)
        out.append(item)
    return out


def mcq_key_value(gen_id: str, seed: int) -> tuple[float, Mapping[str, Any]]:
    """The displayed value of the key option and the variant's parameters."""
    g = gen(gen_id)
    audit = g.audit(seed, 0, "mcq")
    oset = audit.option_set
    assert oset is not None and oset.kind == "numeric"
    assert audit.item.variant is not None
    return oset.values[oset.key_index], audit.item.variant.params


def candidates(gen_id: str, params: Mapping[str, Any]) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
    g = gen(gen_id)
    sol = g.solve(params)
    return sol.values["key"], list(sol.values["candidates"])


def shown(gen_id: str, seed: int) -> tuple[SingleChoiceItem, SymbolicCandidate, list[SymbolicCandidate]]:
    """An MCQ variant with its key and the candidates that appear among its wrong options."""
    item = gen(gen_id).generate(seed, 0, "mcq")
    assert isinstance(item, SingleChoiceItem) and item.variant is not None
    key, cands = candidates(gen_id, item.variant.params)
    texts = {o.text for o in item.options if not o.correct}
    assert item.options[item.correct_index()].text == f"${key.tex}$"
    wrong = [c for c in cands if f"${c.tex}$" in texts]
    assert len(wrong) == len(item.options) - 1
    return item, key, wrong


# -- every generator: validity, determinism, key position ---------------------------------------


@pytest.mark.parametrize("gen_id", sorted(GENS))
def test_items_validate_over_seeds(gen_id: str) -> None:
    g = gen(gen_id)
    for form in g.forms:
        for seed in range(SEEDS):
            problems, slot, n = check_one(g, seed, form)
            assert problems == [], (gen_id, form, seed, problems)
            if form == "mcq":
                assert slot is not None and n == 4
        audit = g.audit(7, 0, form)
        if audit.option_set is not None:
            assert validate_option_set(audit.option_set) == []
        assert audit.item.explanation and "$$" in audit.item.explanation


@pytest.mark.parametrize("gen_id", sorted(GENS))
def test_deterministic_and_seed_sensitive(gen_id: str) -> None:
    cls = type(gen(gen_id))
    for form in cls.forms:
        fresh = cls()
        a = [fresh.generate(s, 0, form).model_dump(mode="json") for s in range(12)]
        b = [gen(gen_id).generate(s, 0, form).model_dump(mode="json") for s in range(12)]
        assert a == b
        assert len({d["variant"]["variant_id"] for d in a}) > 1
        # the same variant id for the same parameters, different index
        item = gen(gen_id).generate(3, 0, form)
        assert item.variant is not None
        again = gen(gen_id).generate(99, 0, form, params=item.variant.params)
        assert again.variant is not None and again.variant.variant_id == item.variant.variant_id


def test_key_position_uniform() -> None:
    for gen_id, g in sorted(GENS.items()):
        counts = [0, 0, 0, 0]
        for seed in range(1000):
            item = g.generate(seed, 0, "mcq")
            assert isinstance(item, SingleChoiceItem)
            counts[item.correct_index()] += 1
        p = float(chisquare(counts).pvalue)
        assert p > 0.001, (gen_id, counts, p)


def test_registered_through_family_modules(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(builtin, "FAMILY_MODULES", ("generalised", "rotating_bead", "charged_particle"))
    monkeypatch.setattr(registry, "_REGISTRY", {})
    monkeypatch.setattr(registry, "_LOADED", False)
    ids = {g.id for g in registry.list_generators()}
    assert set(GENS) <= ids
    for gen_id in GENS:
        info = registry.get_generator(gen_id).info()
        assert info["topic"].startswith("classical-mechanics/")
        three = registry.generate_variants(gen_id, 11, 3)
        five = registry.generate_variants(gen_id, 11, 5)
        assert [i.model_dump() for i in three] == [i.model_dump() for i in five[:3]]


def test_at_least_five_generators_with_topics_from_the_brief() -> None:
    topics = {
        "classical-mechanics/lagrange/equations",
        "classical-mechanics/dalembert",
        "classical-mechanics/constraints/classification",
    }
    assert len(GENS) >= 5
    assert {g.topic for g in GENS.values()} <= topics
    for g in GENS.values():
        assert set(g.forms) <= {"mcq", "numeric"} and g.params


# -- generalised force: F · ∂r/∂q by numerical differentiation of r(q) ---------------------------


def _position(scenario: str, p: Mapping[str, Any]) -> tuple[Callable[[float], np.ndarray], float, np.ndarray]:
    """r(q) as a numpy function, the value of q, and the applied force (independent of the code)."""
    ang = math.radians(float(p["angle"]))
    length, mass = float(p["length"]), float(p["m"])
    f1, f2 = float(p["F1"]), float(p["F2"])
    if scenario == "polar-theta":
        return (lambda q: np.array([length * math.cos(q), length * math.sin(q)])), ang, np.array([f1, f2])
    if scenario == "polar-r":
        return (lambda q: np.array([q * math.cos(ang), q * math.sin(ang)])), length, np.array([f1, f2])
    if scenario == "pendulum":
        return (lambda q: np.array([length * math.sin(q), -length * math.cos(q)])), ang, \
            np.array([f1, -mass * G])
    return (lambda q: np.array([q * math.cos(ang), q * math.sin(ang)])), 0.7, np.array([f1, -mass * G])


@pytest.mark.parametrize("gen_id", ["generalised-force.angular", "generalised-force.linear"])
def test_generalised_force_by_finite_differences(gen_id: str) -> None:
    h = 1e-5
    seen = set()
    for item in numeric_items(gen_id):
        assert item.variant is not None
        p = item.variant.params
        seen.add(p["scenario"])
        pos, q0, force = _position(str(p["scenario"]), p)
        dr = (pos(q0 + h) - pos(q0 - h)) / (2 * h)
        q_expected = float(force @ dr)
        assert item.answer.value == pytest.approx(q_expected, rel=1e-8, abs=1e-9)
    assert seen == set(type(gen(gen_id)).scenarios)  # type: ignore[attr-defined]
    for seed in range(60):
        value, mp = mcq_key_value(gen_id, seed)
        pos, q0, force = _position(str(mp["scenario"]), mp)
        dr = (pos(q0 + h) - pos(q0 - h)) / (2 * h)
        assert value == round_sig(float(force @ dr), 3)


def test_generalised_force_conservative_part_is_minus_grad_v() -> None:
    """For the pendulum, gravity's share of Q_θ equals −∂V/∂θ with V = −m g l cos θ."""
    g = gen("generalised-force.angular")
    for seed in range(200):
        item = g.generate(seed, 0, "numeric")
        assert isinstance(item, NumericItem) and item.variant is not None
        p = item.variant.params
        if p["scenario"] != "pendulum":
            continue
        th, length, mass, f = (math.radians(float(p["angle"])), float(p["length"]),
                               float(p["m"]), float(p["F1"]))
        h = 1e-6

        def w_minus_v(q: float, m_: float = mass, l_: float = length, f_: float = f) -> float:
            # W = F l sin θ is the work potential of the constant F, V = −m g l cos θ
            return f_ * l_ * math.sin(q) + m_ * G * l_ * math.cos(q)

        expected = (w_minus_v(th + h) - w_minus_v(th - h)) / (2 * h)
        assert item.answer.value == pytest.approx(expected, rel=1e-7)


# -- D'Alembert: Newton's second law on free-body diagrams ---------------------------------------


def _newton(p: Mapping[str, Any]) -> tuple[float, float]:
    m1, m2 = float(p["m1"]), float(p["m2"])
    a, b = math.radians(float(p["alpha"])), math.radians(float(p["beta"]))
    if p["scenario"] == "incline-hanging":
        # block: T − m1 g sin α = m1 a ; hanging mass: m2 g − T = m2 a
        lhs = np.array([[m1, -1.0], [m2, 1.0]])
        rhs = np.array([-m1 * G * math.sin(a), m2 * G])
    else:
        # m1 (down its slope): m1 g sin α − T = m1 a ; m2 (up its slope): T − m2 g sin β = m2 a
        lhs = np.array([[m1, 1.0], [m2, -1.0]])
        rhs = np.array([m1 * G * math.sin(a), -m2 * G * math.sin(b)])
    acc, tension = np.linalg.solve(lhs, rhs)
    return float(acc), float(tension)


def test_dalembert_matches_newton() -> None:
    scenarios = set()
    for item in numeric_items("dalembert.inclines"):
        assert item.variant is not None
        p = item.variant.params
        scenarios.add(p["scenario"])
        acc, tension = _newton(p)
        assert acc > 0 and tension > 0
        assert item.answer.value == pytest.approx(acc, rel=1e-9)
    assert scenarios == {"incline-hanging", "double-incline"}
    for seed in range(60):
        value, mp = mcq_key_value("dalembert.inclines", seed)
        assert value == round_sig(_newton(mp)[0], 3)


# -- Lagrange's equation for a generated system ---------------------------------------------------


def _system(p: Mapping[str, Any]) -> tuple[Callable[[float], float], Callable[[float], float]]:
    """M(q) and V(q) written directly from the stem's description."""
    A, B, k, c = (float(p[n]) for n in ("A", "B", "k", "c"))  # noqa: N806
    quad = p["kinetic"] == "quadratic"

    def mass(q: float) -> float:
        return A + B * q * q if quad else A

    pot = {
        "harmonic": lambda q: k * q * q,
        "quartic": lambda q: k * q * q + c * q**4,
        "cubic": lambda q: k * q * q - c * q**3,
        "cosine": lambda q: -k * math.cos(q),
    }[str(p["potential"])]
    return mass, pot


def _euler_lagrange_fd(p: Mapping[str, Any], q: float, v: float, a: float) -> float:
    """d/dt ∂L/∂q̇ − ∂L/∂q by finite differences of L(q, q̇) along q(t) = q + v t + ½ a t²."""
    mass, pot = _system(p)

    def lag(qq: float, vv: float) -> float:
        return 0.5 * mass(qq) * vv * vv - pot(qq)

    def d5(f: Callable[[float], float], x: float, h: float) -> float:
        return (-f(x + 2 * h) + 8 * f(x + h) - 8 * f(x - h) + f(x - 2 * h)) / (12 * h)

    def p_of_t(t: float) -> float:
        return d5(lambda vv: lag(q + v * t + 0.5 * a * t * t, vv), v + a * t, 1e-3)

    return d5(p_of_t, 0.0, 1e-3) - d5(lambda qq: lag(qq, v), q, 1e-4)


_LAMBDIFIED: dict[str, Callable[..., float]] = {}


def _eom_fn(expr: sp.Expr, p: Mapping[str, Any]) -> Callable[..., float]:
    """The option's equation as f(q, q̇, q̈) with the variant's numbers (lambdified once per form)."""
    coord = str(p["coord"])
    syms = [sp.Symbol(n, positive=True) for n in ("A", "B", "k", "c")] + [
        sp.Symbol(coord, real=True), sp.Symbol(coord + "dot", real=True),
        sp.Symbol(coord + "ddot", real=True)]
    key = sp.srepr(expr)
    if key not in _LAMBDIFIED:
        _LAMBDIFIED[key] = sp.lambdify(syms, expr, "math")
    f = _LAMBDIFIED[key]
    nums = [float(p[n]) for n in ("A", "B", "k", "c")]
    return lambda q, v, a: float(f(*nums, q, v, a))


def _proportional(a: np.ndarray, b: np.ndarray, rtol: float) -> bool:
    ratio = a / b
    return bool(np.all(np.abs(ratio - ratio[0]) <= rtol * abs(ratio[0])))


def test_lagrangian_eom_key_by_finite_differences_and_distractors_differ() -> None:
    rng = np.random.default_rng(1)
    structures = set()
    for seed in range(200):
        _, key, wrong = shown("lagrange.eom-one-dof", seed)
        p = gen("lagrange.eom-one-dof").generate(seed).variant.params  # type: ignore[union-attr]
        structures.add((p["kinetic"], p["potential"]))
        pts = rng.uniform([-1.2, -1.5, -2.0], [1.2, 1.5, 2.0], size=(5, 3))
        el = np.array([_euler_lagrange_fd(p, *pt) for pt in pts])
        k = _eom_fn(key.expr, p)
        kv = np.array([k(*pt) for pt in pts])
        assert np.allclose(kv, el, rtol=1e-6, atol=1e-6), (seed, kv, el)
        for cand in wrong:
            f = _eom_fn(cand.expr, p)
            wv = np.array([f(*pt) for pt in pts])
            assert not _proportional(wv, el, 1e-3), (seed, cand.misconception)
    assert len(structures) == 8


def test_lagrangian_eom_options_distinct_on_the_whole_parameter_grid() -> None:
    """Options use structure-level expressions; check every (A, B, k, c) on the grid numerically."""
    A, B, k, c = np.meshgrid(np.arange(1, 7), np.arange(1, 6), np.arange(1, 10), np.arange(1, 6))  # noqa: N806
    coeffs = [a.ravel().astype(float) for a in (A, B, k, c)]
    pts = [(0.7, -0.4, 1.3), (-0.9, 1.1, 0.2), (0.3, 0.8, -1.7), (1.4, 0.5, 0.9)]
    for kinetic in generalised.KINETIC:
        for potential in generalised.POTENTIAL:
            forms = generalised.eom_structure(kinetic, potential, "q")
            syms = [sp.Symbol(n, positive=True) for n in ("A", "B", "k", "c")] + [
                sp.Symbol("q", real=True), sp.Symbol("qdot", real=True), sp.Symbol("qddot", real=True)]
            vals = {}
            for name, e in forms.items():
                f = sp.lambdify(syms, e, "numpy")
                vals[name] = np.array([np.broadcast_to(f(*coeffs, *pt), coeffs[0].shape) for pt in pts])
            for name, v in vals.items():
                if name == "key":
                    continue
                ratio = v / vals["key"]
                spread = np.max(np.abs(ratio - ratio[0]), axis=0) / np.abs(ratio[0])
                assert np.all(spread > 1e-3), (kinetic, potential, name)


def test_lagrangian_eom_energy_conserved_along_key_trajectory() -> None:
    for seed in range(0, 40):
        _, key, _ = shown("lagrange.eom-one-dof", seed)
        p = gen("lagrange.eom-one-dof").generate(seed).variant.params  # type: ignore[union-attr]
        f = _eom_fn(key.expr, p)
        mass, pot = _system(p)

        def rhs(t: float, y: np.ndarray, f: Callable[..., float] = f) -> list[float]:
            q, v = float(y[0]), float(y[1])
            f0, f1 = f(q, v, 0.0), f(q, v, 1.0)
            return [v, -f0 / (f1 - f0)]  # the key is linear in q̈

        q0 = 0.1  # inside the well for every cubic potential on the grid
        sol = solve_ivp(rhs, (0.0, 2.0), [q0, 0.0], rtol=1e-10, atol=1e-12, dense_output=False)
        assert sol.success
        energy = [0.5 * mass(q) * v * v + pot(q) for q, v in sol.y.T]
        assert max(energy) - min(energy) <= 1e-6 * max(1.0, abs(energy[0]))
        assert np.ptp(sol.y[0]) > 1e-3  # it actually moved


def _tex_to_text(tex: str, replacements: list[tuple[str, str]]) -> str:
    text = tex.split("=", 1)[1] if tex.startswith(("m\\ddot", "L =")) else tex.rsplit("= 0", 1)[0]
    for old, new in replacements:
        text = re.sub(old, new, text)
    return text


def test_lagrangian_eom_displayed_options_match_expressions() -> None:
    reps = [(r"\\left\(", "("), (r"\\right\)", ")*"), (r"\\ddot\{(\w)\}", r"\1ddot"),
            (r"\\dot\{(\w)\}", r"\1dot"), (r"\\,", "*"), (r"\^\{(\d+)\}", r"^\1"),
            (r"\\tfrac\{(\d+)\}\{(\d+)\}", r"(\1/\2)*"), (r"\\(sin|cos) ([a-z])", r"\1(\2)"),
            (r"(\d)([a-z(])", r"\1*\2"), (r"\*\s*\*", "*"), (r"\*\s*([+\-]|$)", r" \1")]
    for seed in range(40):
        item, key, wrong = shown("lagrange.eom-one-dof", seed)
        p = item.variant.params  # type: ignore[union-attr]
        q = str(p["coord"])
        nums = {sp.Symbol(n, positive=True): int(float(p[n])) for n in ("A", "B", "k", "c")}
        for cand in [key, *wrong]:
            text = _tex_to_text(cand.tex, reps).strip()
            parsed = parse_expression(text, [q, q + "dot", q + "ddot"])
            expected = cand.expr.subs(nums)
            by_name = {sym.name: sym for sym in expected.free_symbols}
            parsed = parsed.xreplace({sym: by_name.get(sym.name, sym) for sym in parsed.free_symbols})
            assert equivalent(parsed, expected), (cand.tex, text)


# -- bead on a rotating wire -------------------------------------------------------------------


def _bead_position(scenario: str, w: float, alpha: float) -> Callable[[float, float], np.ndarray]:
    if scenario == "horizontal":
        return lambda r, t: np.array([r * math.cos(w * t), r * math.sin(w * t), 0.0])
    if scenario == "vertical":
        return lambda r, t: np.array([r * math.cos(w * t), 0.0, r * math.sin(w * t)])
    return lambda r, t: np.array([r * math.sin(alpha) * math.cos(w * t),
                                  r * math.sin(alpha) * math.sin(w * t), r * math.cos(alpha)])


def _bead_el(scenario: str, vals: Mapping[str, float], r: float, v: float, a: float, t: float) -> float:
    """Euler–Lagrange residual from L = ½ m |d(pos)/dt|² − m g z, by finite differences."""
    m, w, g, al = vals["m"], vals["omega"], vals["g"], vals["alpha"]
    pos = _bead_position(scenario, w, al)

    def lag(rr: float, vv: float, tt: float) -> float:
        h = 1e-5
        vel = (pos(rr + vv * h, tt + h) - pos(rr - vv * h, tt - h)) / (2 * h)
        return 0.5 * m * float(vel @ vel) - m * g * float(pos(rr, tt)[2])

    def d(f: Callable[[float], float], x: float, h: float) -> float:
        return (-f(x + 2 * h) + 8 * f(x + h) - 8 * f(x - h) + f(x - 2 * h)) / (12 * h)

    def p_of(s: float) -> float:
        return d(lambda vv: lag(r + v * s + 0.5 * a * s * s, vv, t + s), v + a * s, 1e-2)

    return d(p_of, 0.0, 1e-3) - d(lambda rr: lag(rr, v, t), r, 1e-3)


def test_radial_equation_key_by_finite_differences() -> None:
    rng = np.random.default_rng(5)
    for scenario in rotating_bead.SCENARIOS:
        key, cands = candidates("rotating-bead.radial-equation", {"scenario": scenario})
        syms = {s.name: s for s in key.expr.free_symbols}
        for _ in range(4):
            vals = {"m": rng.uniform(0.5, 2), "omega": rng.uniform(0.5, 3), "g": G,
                    "alpha": rng.uniform(0.3, 1.2)}
            pts = rng.uniform([0.2, -1, -1, 0], [2, 1, 1, 3], size=(5, 4))
            el = np.array([_bead_el(scenario, vals, *pt) for pt in pts])

            def ev(e: sp.Expr, pt: np.ndarray, vals: dict[str, float] = vals,
                   syms: dict[str, sp.Symbol] = syms) -> float:
                sub = {syms.get(n, sp.Symbol(n)): x for n, x in vals.items()}
                sub.update({sp.Symbol("r", real=True): pt[0], sp.Symbol("rdot", real=True): pt[1],
                            sp.Symbol("rddot", real=True): pt[2], sp.Symbol("t", real=True): pt[3]})
                return float(e.subs(sub))

            kv = np.array([ev(key.expr, pt) for pt in pts])
            assert _proportional(kv, el, 1e-5), (scenario, kv, el)
            for cand in cands:
                wv = np.array([ev(cand.expr, pt) for pt in pts])
                assert not _proportional(wv, el, 1e-3), (scenario, cand.misconception)


def _bead_tex_text(tex: str) -> str:
    reps = [(r"\\ddot r", "rddot"), (r"\\dot r", "rdot"), (r"\\omega\^\{2\} r", "omega^2*r"),
            (r"\\omega r", "omega*r"), (r"\\sin\^\{2\}\\alpha", "*sin(alpha)^2"),
            (r"\\cos\^\{2\}\\alpha", "*cos(alpha)^2"), (r"\\sin\\alpha", "*sin(alpha)"),
            (r"g\\cos\\alpha", "g*cos(alpha)"), (r"g\*sin\(alpha\)", "g*sin(alpha)"),
            (r"g\\sin\\omega t", "g*sin(omega*t)"), (r"g\\cos\\omega t", "g*cos(omega*t)")]
    return _tex_to_text(tex, reps).replace("g*sin(alpha)", "g*sin(alpha)").replace("r*", "r*")


def test_radial_equation_displayed_options_match_expressions() -> None:
    names = ["r", "rdot", "rddot", "omega", "alpha", "g", "t"]
    for scenario in rotating_bead.SCENARIOS:
        key, cands = candidates("rotating-bead.radial-equation", {"scenario": scenario})
        for cand in [key, *cands]:
            text = _bead_tex_text(cand.tex).replace(" *", "*")
            text = re.sub(r"(g)\s*\*", r"\1*", text)
            parsed = parse_expression(text, names)
            by_name = {s.name: s for s in cand.expr.free_symbols}
            parsed = parsed.xreplace({s: by_name.get(s.name, s) for s in parsed.free_symbols})
            assert equivalent_equations(parsed, cand.expr, variables=("r", "rdot", "rddot", "t")), (
                cand.tex, text)


def test_bead_position_matches_integrated_equation_of_motion() -> None:
    for item in numeric_items("rotating-bead.position", 120):
        assert item.variant is not None
        p = item.variant.params
        w, r0, t_end = float(p["omega"]), float(p["r0"]) / 100, float(p["t"])
        sol = solve_ivp(lambda t, y, w=w: [y[1], w * w * y[0]], (0.0, t_end), [r0, 0.0],
                        method="DOP853", rtol=1e-12, atol=1e-14)
        assert item.answer.value == pytest.approx(float(sol.y[0, -1]), rel=1e-7)


def test_bead_equilibrium_by_root_finding_and_is_unstable() -> None:
    for item in numeric_items("rotating-bead.equilibrium"):
        assert item.variant is not None
        p = item.variant.params
        a, w = math.radians(float(p["alpha"])), float(p["omega"])

        def along(r: float, a: float = a, w: float = w) -> float:
            # centripetal requirement vs gravity, projected on the wire (rotating frame)
            return w * w * (r * math.sin(a)) * math.sin(a) - G * math.cos(a)

        root = brentq(along, 1e-6, 100.0, xtol=1e-14)
        assert item.answer.value == pytest.approx(root, rel=1e-9)
        assert along(root * 1.01) > 0 > along(root * 0.99)  # pushed away: unstable


def test_constraint_class_key_follows_time_dependence() -> None:
    g = gen("rotating-bead.constraint-class")
    for seed in range(100):
        item = g.generate(seed)
        assert isinstance(item, SingleChoiceItem)
        key = item.options[item.correct_index()].text
        has_t = "\\omega t" in item.stem
        assert key.startswith("Holonomic")
        assert ("rheonomous" in key) == has_t and ("scleronomous" in key) == (not has_t)


# -- charged particle ----------------------------------------------------------------------------


def _lorentz(qv: float, mv: float, bv: float, ev: float, ef: str, v: np.ndarray) -> np.ndarray:
    e_vec = {"none": np.zeros(3), "x": np.array([ev, 0, 0]), "y": np.array([0, ev, 0])}[ef]
    return qv * (e_vec + np.cross(v, np.array([0.0, 0.0, bv]))) / mv


def test_cyclotron_period_from_integrated_lorentz_force() -> None:
    g = gen("charged-particle.cyclotron-frequency")
    for seed in range(8):
        item = g.generate(seed, 0, "numeric")
        assert isinstance(item, NumericItem) and item.variant is not None
        p = item.variant.params
        charge_number = {"electron": 1, "proton": 1, "deuteron": 1, "alpha": 2}[str(p["particle"])]
        # the data as printed: e and m from the stem, B in millitesla
        e_printed, mass = printed_value(item.stem, "e"), printed_value(item.stem, "m")
        assert abs(e_printed / 1.602176634e-19 - 1) < 1e-3
        qv, bv = charge_number * e_printed, float(p["B"]) / 1000
        omega_guess = item.answer.value
        scale = 1.0 / omega_guess  # integrate in units of the expected period scale

        def rhs(s: float, y: np.ndarray, qv: float = qv, bv: float = bv, mass: float = mass,
                scale: float = scale) -> np.ndarray:
            acc = _lorentz(qv, mass, bv, 0.0, "none", y[3:])
            return np.concatenate([y[3:], acc]) * scale

        y0 = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0])
        sol = solve_ivp(rhs, (0.0, 8.0), y0, rtol=1e-11, atol=1e-13, dense_output=True,
                        events=lambda s, y: y[4])
        crossings = sol.t_events[0]
        period = 2 * float(np.mean(np.diff(crossings[crossings > 1e-6]))) * scale
        assert 2 * math.pi / period == pytest.approx(item.answer.value, rel=1e-6)
        speeds = np.linalg.norm(sol.y[3:], axis=0)
        assert np.ptp(speeds) < 1e-8  # the magnetic force does no work


def _charged_state_values(rng: np.random.Generator) -> dict[str, float]:
    return {"m": rng.uniform(0.5, 2), "q": rng.uniform(0.5, 2), "B": rng.uniform(0.5, 2),
            "E": rng.uniform(0.5, 2)}


_CHARGED_ARGS = [sp.Symbol(n, real=True) for n in charged_particle.VARIABLES] + [
    sp.Symbol(n, positive=True) for n in ("m", "q", "B", "E")]


def _charged_fn(e: sp.Expr) -> Callable[[Mapping[str, float]], float]:
    f = sp.lambdify(_CHARGED_ARGS, e, "math")
    return lambda vals: float(f(*(vals[s.name] for s in _CHARGED_ARGS)))


def test_charged_equation_key_is_lorentz_force_and_distractors_are_not() -> None:
    rng = np.random.default_rng(3)
    for gauge in charged_particle.GAUGES:
        for ef in charged_particle.E_FIELDS:
            for comp in ("x", "y"):
                params = {"gauge": gauge, "efield": ef, "component": comp}
                key, cands = candidates("charged-particle.equation-of-motion", params)
                idx, accel = (0 if comp == "x" else 1), comp + "ddot"
                states = []
                for _ in range(4):
                    c = _charged_state_values(rng)
                    state = rng.uniform(-1, 1, 9)
                    vals = dict(zip(charged_particle.VARIABLES, state, strict=True), **c)
                    vals[accel] = float(_lorentz(c["q"], c["m"], c["B"], c["E"], ef, state[3:6])[idx])
                    states.append(vals)
                f_key = _charged_fn(key.expr)
                for vals in states:
                    assert f_key(vals) == pytest.approx(0.0, abs=1e-12)
                    assert abs(f_key(dict(vals, **{accel: vals[accel] + 1.0}))) > 1e-3
                for cand in cands:
                    # a wrong equation fails at some state, unless options.py drops it as
                    # equivalent to the key (as it does when it coincides with the key)
                    f = _charged_fn(cand.expr)
                    wrong_somewhere = any(abs(f(vals)) > 1e-9 for vals in states)
                    assert wrong_somewhere or equivalent(cand.expr, key.expr), (params, cand.misconception)


def _lagrange_residual_fd(lag: Callable[[np.ndarray, np.ndarray], float], x: np.ndarray,
                          v: np.ndarray, a: np.ndarray) -> np.ndarray:
    def d(f: Callable[[float], float], s: float, h: float) -> float:
        return (-f(s + 2 * h) + 8 * f(s + h) - 8 * f(s - h) + f(s - 2 * h)) / (12 * h)

    out = np.zeros(3)
    for j in range(3):
        e = np.eye(3)[j]

        def p_of(s: float, e: np.ndarray = e) -> float:
            xs, vs = x + v * s + 0.5 * a * s * s, v + a * s

            def along_v(h: float, e: np.ndarray = e) -> float:
                return lag(xs, vs + h * e)

            return d(along_v, 0.0, 1e-3)

        def along_x(h: float, e: np.ndarray = e) -> float:
            return lag(x + h * e, v)

        out[j] = d(p_of, 0.0, 1e-3) - d(along_x, 0.0, 1e-3)
    return out


def test_charged_lagrangian_key_gives_lorentz_force_and_distractors_do_not() -> None:
    rng = np.random.default_rng(8)
    order = [sp.Symbol(n, real=True) for n in ("x", "y", "z", "xdot", "ydot", "zdot")]
    for gauge in charged_particle.GAUGES:
        for ef in charged_particle.E_FIELDS:
            key, cands = candidates("charged-particle.lagrangian", {"gauge": gauge, "efield": ef})
            c = _charged_state_values(rng)
            consts = {sp.Symbol(n, positive=True): v for n, v in c.items()}

            def lag_of(e: sp.Expr, consts: dict[sp.Symbol, float] = consts
                       ) -> Callable[[np.ndarray, np.ndarray], float]:
                f = sp.lambdify(order, e.subs(consts), "math")
                return lambda xs, vs: float(f(*xs, *vs))

            x0, v0 = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)
            acc = _lorentz(c["q"], c["m"], c["B"], c["E"], ef, v0)
            res = _lagrange_residual_fd(lag_of(key.expr), x0, v0, acc)
            assert np.allclose(res, 0.0, atol=1e-6), (gauge, ef, res)
            for cand in cands:
                bad = max(float(np.max(np.abs(_lagrange_residual_fd(
                    lag_of(cand.expr), rng.uniform(-1, 1, 3), vv,
                    _lorentz(c["q"], c["m"], c["B"], c["E"], ef, vv))))) for vv in
                    [rng.uniform(-1, 1, 3) for _ in range(3)])
                assert bad > 1e-3, (gauge, ef, cand.misconception)


def _charged_tex_text(tex: str) -> str:
    reps = [(r"\\tfrac12 m\\left\(\\dot x\^\{2\} \+ \\dot y\^\{2\} \+ \\dot z\^\{2\}\\right\)",
             "m*(xdot^2 + ydot^2 + zdot^2)/2"),
            (r"m\\left\(\\dot x\^\{2\} \+ \\dot y\^\{2\} \+ \\dot z\^\{2\}\\right\)",
             "m*(xdot^2 + ydot^2 + zdot^2)"),
            (r"\\tfrac\{qB\}\{2\}\\left\(x\\dot y - y\\dot x\\right\)", "q*B/2*(x*ydot - y*xdot)"),
            (r"qB\\left\(x\\dot y - y\\dot x\\right\)", "q*B*(x*ydot - y*xdot)"),
            (r"\\tfrac\{(\d+)\}\{(\d+)\}", r"(\1/\2)*"),
            (r"qB\\,y\\dot x", "q*B*y*xdot"), (r"qB\\,x\\dot y", "q*B*x*ydot"),
            (r"qB\\,xy", "q*B*x*y"), (r"qE\\,([xy])", r"q*E*\1"),
            (r"qB\\dot ([xyz])", r"q*B*\1dot"), (r"qB([xyz])", r"q*B*\1"), (r"qE", "q*E")]
    return _tex_to_text(tex, reps)


def test_charged_displayed_options_match_expressions() -> None:
    names = ["x", "y", "z", "xdot", "ydot", "zdot", "xddot", "yddot", "m", "q", "B", "E"]
    for gauge in charged_particle.GAUGES:
        for ef in charged_particle.E_FIELDS:
            checks: list[tuple[SymbolicCandidate, sp.Expr | None]] = []
            key, cands = candidates("charged-particle.lagrangian", {"gauge": gauge, "efield": ef})
            checks += [(cand, None) for cand in [key, *cands]]
            for comp in ("x", "y"):
                key, cands = candidates("charged-particle.equation-of-motion",
                                        {"gauge": gauge, "efield": ef, "component": comp})
                acc = sp.Symbol(comp + "ddot", real=True)
                checks += [(cand, sp.Symbol("m", positive=True) * acc) for cand in [key, *cands]]
            for cand, lhs in checks:
                parsed = parse_expression(_charged_tex_text(cand.tex), names)
                by_name = {s.name: s for s in cand.expr.free_symbols}
                parsed = parsed.xreplace({s: by_name.get(s.name, s) for s in parsed.free_symbols})
                shown_expr = parsed if lhs is None else lhs.xreplace(
                    {s: by_name.get(s.name, s) for s in lhs.free_symbols}) - parsed
                assert equivalent(shown_expr, cand.expr), (cand.tex, _charged_tex_text(cand.tex))


def test_charged_explanations_state_the_seed_point() -> None:
    for gen_id in ("charged-particle.lagrangian", "charged-particle.equation-of-motion",
                   "charged-particle.cyclotron-frequency"):
        item = gen(gen_id).generate(2)
        assert "velocity-dependent" in item.explanation
        assert "does no work" in item.explanation
        assert item.explanation.index("$$") < item.explanation.rindex("$")


def test_worked_numeric_solutions_end_with_units() -> None:
    for gen_id, g in GENS.items():
        if "numeric" not in g.forms:
            continue
        item = g.generate(4, 0, "numeric")
        assert isinstance(item, NumericItem)
        assert "\\mathrm{" in item.explanation, gen_id
        assert item.answer.unit == g.answer_unit
        rng = make_rng(4)
        assert g.sample(rng) == item.variant.params  # type: ignore[union-attr]


def test_figures_for_the_pendulum_and_the_incline_only() -> None:
    seen = set()
    for gen_id in ("generalised-force.angular", "generalised-force.linear"):
        for seed in range(40):
            item = gen(gen_id).generate(seed, 0, "numeric")
            assert item.variant is not None
            scenario = item.variant.params["scenario"]
            seen.add(scenario)
            assert (item.figure is not None) == (scenario in ("pendulum", "incline"))
    assert seen == {"polar-theta", "polar-r", "pendulum", "incline"}

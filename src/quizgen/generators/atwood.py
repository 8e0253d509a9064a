"""Atwood machine from L = ½(m₁ + m₂)ẋ² + m₁gx + m₂g(l − x): acceleration, tension, speed after
a distance, and the equation of motion (seed Q20)."""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from functools import lru_cache
from typing import Any

import sympy as sp

from quizgen.domain import Figure
from quizgen.generators import figures
from quizgen.generators.base import STANDARD_GRAVITY, Param, ParamValue
from quizgen.generators.kit import FormulaGenerator, SymbolicChoiceGenerator
from quizgen.generators.options import NumericRules, SymbolicCandidate
from quizgen.generators.solution import Worked, num, qty
from quizgen.symbolic.mechanics import Derivation, LagrangianModel

TOPIC = "classical-mechanics/lagrange/atwood"
G = STANDARD_GRAVITY  # the g the stems print and the answers use (Generator.constants)
m1, m2, g, l_rope = sp.symbols("m1 m2 g l", positive=True)


@lru_cache(maxsize=4)
def atwood_model(q: str = "x") -> tuple[LagrangianModel, Derivation]:
    """The seed's model: x is the distance of m₁ below the pulley (derived once)."""
    x, xd = sp.Symbol(q, real=True), sp.Symbol(q + "dot", real=True)
    model = LagrangianModel(
        [q], T=(m1 + m2) * xd**2 / 2, V=-m1 * g * x - m2 * g * (l_rope - x)
    )
    return model, model.derivation


_MASSES = (
    Param("m1", "kg", 0.5, 10.0, 0.1, symbol="m_1"),
    Param("m2", "kg", 0.5, 10.0, 0.1, symbol="m_2"),
)


class _AtwoodNumeric(FormulaGenerator):
    topic = TOPIC
    with_figure = True
    params: tuple[Param, ...] = _MASSES
    symbol_units = {"m1": "kg", "m2": "kg", "g": "m/s^2", "d": "m"}

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        a, b = float(p["m1"]), float(p["m2"])
        return a - b >= 0.2 and (a - b) / (a + b) >= 0.02

    def si_args(self, params: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        return tuple(G if a == "g" else float(params[a]) for a in args)

    def base(self) -> tuple[Any, Any]:
        _, dv = atwood_model("x")
        a = dv.accelerations["x"]  # (m1 − m2) g / (m1 + m2)
        tension = sp.simplify(m1 * (g - a))  # Newton's law for m1, taking downward positive
        return a, tension

    def figure(self, params: Mapping[str, ParamValue]) -> Figure | None:
        return figures.atwood(float(params["m1"]), float(params["m2"]))

    def intro(self, p: Mapping[str, ParamValue]) -> str:
        return (
            f"Two masses $m_1 = {self.show(p, 'm1')}$ and $m_2 = {self.show(p, 'm2')}$ hang at the "
            "ends of a light inextensible string over a light frictionless pulley (Atwood's "
            f"machine) and are released from rest. Take $g = {G}\\ \\mathrm{{m/s^{{2}}}}$."
        )

    def derivation_steps(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return (
            Worked()
            .eq(r"L = \tfrac12 (m_1 + m_2)\dot x^2 + m_1 g x + m_2 g (l - x)")
            .eq(r"\frac{d}{dt}\left[(m_1 + m_2)\dot x\right] - (m_1 - m_2) g = 0 \quad\Rightarrow\quad "
                r"\ddot x = \frac{(m_1 - m_2) g}{m_1 + m_2}")
            .sub(r"\ddot x", rf"\frac{{({self.given(p, 'm1')} - {self.given(p, 'm2')})({G})}}"
                 rf"{{{self.given(p, 'm1')} + {self.given(p, 'm2')}}}", qty(v["a"], "m/s^2"))
        )


class AtwoodAcceleration(_AtwoodNumeric):
    id = "atwood.acceleration"
    feedback = {
        'sum-for-difference': (
            'With (m₁ + m₂) g as the driving force the masses cancel and a = g (free fall); the net force is (m₁ − m₂) g.'),
        'one-mass-only': (
            'The net force (m₁ − m₂) g accelerates both masses: divide by m₁ + m₂, not by m₁ alone.'),
        'doubled': (
            'This is twice the acceleration: a = (m₁ − m₂) g/(m₁ + m₂) has no factor 2.'),
        'missing-half': (
            'This is half the acceleration: a = (m₁ − m₂) g/(m₁ + m₂) has no factor ½ (½at² is a distance, not the acceleration).'),
    }
    title = "Atwood machine: acceleration of the masses"
    tags = ("atwood", "acceleration")
    answer_unit = "m/s^2"
    answer_symbol = "a"
    rules = NumericRules(upper=G)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        a, _ = self.base()
        return {
            "answer": a,
            "a": a,
            "d:sum-for-difference": (m1 + m2) * g / (m1 + m2),
            "d:one-mass-only": (m1 - m2) * g / m1,
            "d:doubled": 2 * a,
            "d:missing-half": a / 2,
        }, ("m1", "m2", "g")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return self.intro(p) + " Find the magnitude $a$ of the acceleration of the masses."

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return self.derivation_steps(p, v).answer("a", qty(v["answer"], "m/s^2"))


class AtwoodTension(_AtwoodNumeric):
    id = "atwood.tension"
    feedback = {
        'tension-equals-weight': (
            'This is m₁g, the weight of the heavier mass: m₁ accelerates downwards, so the tension is less than m₁g.'),
        'missing-factor-2': (
            'This is m₁m₂g/(m₁ + m₂): the factor 2 of T = 2m₁m₂g/(m₁ + m₂) is missing.'),
        'wrong-sign': (
            'This is m₁(g + a): m₁ accelerates downwards, so m₁g − T = m₁a gives T = m₁(g − a).'),
        'one-mass-only': (
            'This is m₂g, the weight of the lighter mass: m₂ accelerates upwards, so the tension exceeds m₂g.'),
    }
    title = "Atwood machine: tension in the string"
    tags = ("atwood", "tension")
    answer_unit = "N"
    answer_symbol = "T"

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        a, tension = self.base()
        return {
            "answer": tension,
            "a": a,
            "d:tension-equals-weight": m1 * g,
            "d:missing-factor-2": tension / 2,
            "d:wrong-sign": m1 * (g + a),
            "d:one-mass-only": m2 * g,
        }, ("m1", "m2", "g")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return self.intro(p) + " Find the tension $T$ in the string while the masses move."

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return (
            self.derivation_steps(p, v)
            .eq(r"m_1 g - T = m_1\ddot x \quad\Rightarrow\quad T = m_1(g - \ddot x) = \frac{2 m_1 m_2 g}{m_1 + m_2}")
            .answer("T", qty(v["answer"], "N"))
        )


class AtwoodSpeed(_AtwoodNumeric):
    id = "atwood.speed"
    feedback = {
        'wrong-power': 'This is v² = 2ad: take the square root to get the speed.',
        'missing-half': 'This is √(ad): from v² = 2ad the factor 2 under the root is missing.',
        'sum-for-difference': (
            'This is √(2gd), the free-fall speed: the masses accelerate at a = (m₁ − m₂) g/(m₁ + m₂), not at g.'),
        'doubled': 'This is twice the speed: v = √(2ad).',
    }
    title = "Atwood machine: speed after moving a distance d"
    tags = ("atwood", "kinematics")
    answer_unit = "m/s"
    answer_symbol = "v"
    params = (*_MASSES, Param("d", "m", 0.2, 3.0, 0.1, symbol="d"))

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        a, _ = self.base()
        d = sp.Symbol("d", positive=True)
        return {
            "answer": sp.sqrt(2 * a * d),
            "a": a,
            "d:wrong-power": 2 * a * d,
            "d:missing-half": sp.sqrt(a * d),
            "d:sum-for-difference": sp.sqrt(2 * g * d),
            "d:doubled": 2 * sp.sqrt(2 * a * d),
        }, ("m1", "m2", "g", "d")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return (self.intro(p) + f" Find the speed $v$ of the masses after each has moved "
                f"$d = {self.show(p, 'd')}$.")

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return (
            self.derivation_steps(p, v)
            .eq(r"v^2 = 2\ddot x\,d \quad\Rightarrow\quad v = \sqrt{2\ddot x d}")
            .sub("v", rf"\sqrt{{2({num(v['a'], 3)})({self.given(p, 'd')})}}", qty(v["answer"], "m/s"))
        )


class AtwoodEquation(SymbolicChoiceGenerator):
    id = "atwood.equation"
    feedback = {
        'sum-for-difference': (
            '(m₁ + m₂)g/(m₁ + m₂) = g is free fall: the driving force is (m₁ − m₂) g, the difference of the weights.'),
        'inverted-ratio': (
            'The fraction is upside down: the net force (m₁ − m₂) g is divided by the total mass m₁ + m₂.'),
        'dropped-dot': (
            'The equation of motion gives the acceleration (two dots), not the velocity.'),
        'wrong-sign': (
            'The coordinate is the depth of m₁, which the heavier m₁ increases: the acceleration is (m₁ − m₂) g/(m₁ + m₂), not (m₂ − m₁) g/(m₁ + m₂).'),
    }
    title = "Differential equation of motion of Atwood's machine (choose)"
    topic = TOPIC
    tags = ("atwood", "equation-of-motion")
    params = (Param("coord", choices=("x", "y")),)

    def choice_key(self, params: Mapping[str, ParamValue]) -> Hashable:
        return str(params["coord"])

    def equation_variables(self, params: Mapping[str, ParamValue]) -> tuple[str, ...] | None:
        q = str(params["coord"])
        return (q, q + "dot", q + "ddot")

    def choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        q = str(params["coord"])
        qd, qa = sp.Symbol(q + "dot", real=True), sp.Symbol(q + "ddot", real=True)
        _, d = atwood_model(q)
        a = d.accelerations[q]
        frac = r"\frac{{({}) g}}{{({})}}"
        diff, total = "m_{1} - m_{2}", "m_{1} + m_{2}"
        return SymbolicCandidate(rf"\ddot{{{q}}} = " + frac.format(diff, total), qa - a), [
            SymbolicCandidate(rf"\ddot{{{q}}} = " + frac.format(total, total), qa - g,
                              "sum-for-difference"),
            SymbolicCandidate(rf"\ddot{{{q}}} = " + frac.format(total, diff),
                              qa - (m1 + m2) * g / (m1 - m2), "inverted-ratio"),
            SymbolicCandidate(rf"\dot{{{q}}} = " + frac.format(diff, total), qd - a, "dropped-dot"),
            SymbolicCandidate(rf"\ddot{{{q}}} = " + frac.format("m_{2} - m_{1}", total), qa + a,
                              "wrong-sign"),
        ]

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        q = params["coord"]
        return (f"In Atwood's machine, masses $m_1$ and $m_2$ hang over a frictionless pulley and "
                f"${q}$ is the distance of $m_1$ below the pulley. The differential equation of "
                "motion is")

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        q = params["coord"]
        return (
            Worked()
            .eq(rf"L = \tfrac12 (m_1 + m_2)\dot{{{q}}}^2 + m_1 g {q} + m_2 g (l - {q})")
            .eq(rf"\frac{{\partial L}}{{\partial\dot{{{q}}}}} = (m_1 + m_2)\dot{{{q}}}, \qquad "
                rf"\frac{{\partial L}}{{\partial {q}}} = (m_1 - m_2) g")
            .eq(rf"(m_1 + m_2)\ddot{{{q}}} = (m_1 - m_2) g \quad\Rightarrow\quad "
                rf"\ddot{{{q}}} = \frac{{(m_1 - m_2) g}}{{m_1 + m_2}}")
        )


GENERATORS = (AtwoodAcceleration, AtwoodTension, AtwoodSpeed, AtwoodEquation)

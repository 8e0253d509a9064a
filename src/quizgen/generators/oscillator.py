"""Linear harmonic oscillator from L = ½mẋ² − ½kx²: ω, f, T, energy, equation (seed Q17) and
Lagrangian (seed Q18)."""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from functools import lru_cache
from typing import Any

import sympy as sp

from quizgen.domain import Figure
from quizgen.generators import figures
from quizgen.generators.base import Param, ParamValue
from quizgen.generators.kit import FormulaGenerator, SymbolicChoiceGenerator
from quizgen.generators.options import SymbolicCandidate
from quizgen.generators.solution import Worked, num, qty
from quizgen.symbolic.mechanics import Derivation, LagrangianModel

TOPIC = "classical-mechanics/lagrange/oscillator"
m, k = sp.symbols("m k", positive=True)
COORDS = ("x", "y", "z")


@lru_cache(maxsize=8)
def oscillator_model(q: str) -> tuple[LagrangianModel, Derivation]:
    """T = ½ m q̇², V = ½ k q²: derived once per coordinate name."""
    qs, qd = sp.Symbol(q, real=True), sp.Symbol(q + "dot", real=True)
    model = LagrangianModel([q], T=m * qd**2 / 2, V=k * qs**2 / 2)
    return model, model.derivation


def _syms(q: str) -> tuple[sp.Symbol, sp.Symbol, sp.Symbol]:
    return sp.Symbol(q, real=True), sp.Symbol(q + "dot", real=True), sp.Symbol(q + "ddot", real=True)


_MK = (
    Param("m", "kg", 0.1, 5.0, 0.1, symbol="m"),
    Param("k", "N/m", 5.0, 500.0, 5.0, symbol="k"),
)


class _OscillatorTiming(FormulaGenerator):
    """ω, f or T of a spring–mass oscillator; ω² comes from the derived small-oscillation limit."""

    topic = TOPIC
    with_figure = True
    params = _MK
    symbol_units = {"m": "kg", "k": "N/m"}
    ask = "T"

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        model, _ = oscillator_model("x")
        omega = sp.sqrt(model.small_oscillation_omega2({"x": 0}))  # √(k/m)
        inv = sp.sqrt(m / k)
        quantities = {"omega": omega, "f": omega / (2 * sp.pi), "T": 2 * sp.pi / omega}
        distractors = {
            "omega": {"d:period-for-frequency": omega / (2 * sp.pi), "d:inverted-ratio": inv,
                      "d:wrong-power": k / m, "d:forgot-2pi": 2 * sp.pi * omega},
            "f": {"d:forgot-2pi": omega, "d:period-for-frequency": 2 * sp.pi / omega,
                  "d:inverted-ratio": inv / (2 * sp.pi), "d:wrong-power": k / m / (2 * sp.pi)},
            "T": {"d:forgot-2pi": 1 / omega, "d:inverted-ratio": 2 * sp.pi / inv,
                  "d:period-for-frequency": omega / (2 * sp.pi), "d:wrong-power": 2 * sp.pi * m / k},
        }[self.ask]
        return {"answer": quantities[self.ask], "omega": omega, **distractors}, ("m", "k")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        what = {"omega": "angular frequency $\\omega$", "f": "frequency $f$",
                "T": "period $T$"}[self.ask]
        return (
            f"A block of mass $m = {self.show(p, 'm')}$ on a frictionless horizontal surface is "
            f"attached to a spring of force constant $k = {self.show(p, 'k')}$. Find the {what} "
            "of its oscillations."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        w = (
            Worked()
            .eq(r"L = \tfrac12 m\dot x^2 - \tfrac12 k x^2 \quad\Rightarrow\quad m\ddot x + k x = 0, "
                r"\qquad \omega = \sqrt{\frac{k}{m}}")
            .sub(r"\omega", rf"\sqrt{{\frac{{{self.given(p, 'k')}}}{{{self.given(p, 'm')}}}}}",
                 qty(v["omega"], "rad/s"))
        )
        if self.ask == "f":
            w.sub("f", r"\frac{\omega}{2\pi}", qty(v["answer"], "Hz"))
        elif self.ask == "T":
            w.sub("T", r"\frac{2\pi}{\omega}", qty(v["answer"], "s"))
        return w

    def figure(self, params: Mapping[str, ParamValue]) -> Figure | None:
        return figures.spring_mass(float(params["k"]), float(params["m"]))


class AngularFrequency(_OscillatorTiming):
    id = "oscillator.angular-frequency"
    feedback = {
        'period-for-frequency': (
            'This is f = ω/2π in Hz: the question asks for the angular frequency ω = √(k/m).'),
        'inverted-ratio': 'This is √(m/k) = 1/ω: the ratio under the root is upside down.',
        'wrong-power': 'This is k/m = ω²: take the square root.',
        'forgot-2pi': (
            'This is 2πω: ω = √(k/m) already is the angular frequency, with no factor 2π.'),
    }
    title = "Angular frequency of a spring–mass oscillator"
    tags = ("oscillator", "frequency")
    ask = "omega"
    answer_unit = "rad/s"
    answer_symbol = "\\omega"


class Frequency(_OscillatorTiming):
    id = "oscillator.frequency"
    feedback = {
        'forgot-2pi': 'This is ω = √(k/m) in rad/s: divide by 2π, f = ω/2π.',
        'period-for-frequency': 'This is the period T = 2π/ω: the frequency is its reciprocal.',
        'inverted-ratio': 'This uses √(m/k): the ratio under the root is upside down.',
        'wrong-power': 'This uses k/m without the square root: ω = √(k/m).',
    }
    title = "Frequency of a spring–mass oscillator"
    tags = ("oscillator", "frequency")
    ask = "f"
    answer_unit = "Hz"
    answer_symbol = "f"


class Period(_OscillatorTiming):
    id = "oscillator.period"
    feedback = {
        'forgot-2pi': 'This is 1/ω: the period is T = 2π/ω.',
        'inverted-ratio': 'This uses √(k/m): the period is T = 2π√(m/k).',
        'period-for-frequency': 'This is the frequency f = ω/2π: the period is its reciprocal.',
        'wrong-power': 'This uses m/k without the square root: T = 2π√(m/k).',
    }
    title = "Period of a spring–mass oscillator"
    tags = ("oscillator", "period")
    ask = "T"
    answer_unit = "s"
    answer_symbol = "T"


class Energy(FormulaGenerator):
    id = "oscillator.energy"
    feedback = {
        'missing-half': 'This is kA²: the spring energy at the turning point is ½kA².',
        'unit-prefix-slip': (
            'The amplitude is in centimetres: convert it to metres before squaring (1 cm = 0.01 m).'),
        'wrong-power': 'This is ½kA: the energy depends on the square of the amplitude.',
        'doubled': 'This is 2kA², four times the energy ½kA²; the mass does not enter.',
    }
    title = "Total energy of a harmonic oscillator from its amplitude (amplitude in cm)"
    topic = TOPIC
    tags = ("oscillator", "energy")
    with_figure = True
    params = (
        Param("k", "N/m", 10.0, 500.0, 10.0, symbol="k"),
        Param("A", "cm", 1.0, 30.0, 1.0, symbol="A"),
        Param("m", "kg", 0.1, 5.0, 0.1, symbol="m"),
    )
    answer_unit = "J"
    answer_symbol = "E"
    symbol_units = {"k": "N/m", "A": "m"}

    def si_args(self, params: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        return (float(params["k"]), float(params["A"]) / 100)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        model, d = oscillator_model("x")
        A = sp.Symbol("A", positive=True)
        x, xd, _ = _syms("x")
        E = d.energy.subs({xd: 0, x: A})  # h = T + V at a turning point
        return {
            "answer": E,
            "d:missing-half": 2 * E,
            "d:unit-prefix-slip": E * 10**4,
            "d:wrong-power": k * A / 2,
            "d:doubled": 4 * E,
        }, ("k", "A")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return (
            f"A block of mass ${self.show(p, 'm')}$ oscillates on a frictionless surface at the end "
            f"of a spring of force constant $k = {self.show(p, 'k')}$ with amplitude "
            f"$A = {self.show(p, 'A')}$. Find the total mechanical energy $E$ of the oscillator."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return (
            Worked()
            .text("The energy $h = T + V$ is conserved (L has no explicit time); at a turning "
                  "point $\\dot x = 0$ and $x = A$. The mass is not needed.")
            .eq(r"E = \tfrac12 m\dot x^2 + \tfrac12 k x^2 = \tfrac12 k A^2")
            .sub("E", rf"\tfrac12 ({self.given(p, 'k')})({num(float(p['A']) / 100, 3)})^2",
                 qty(v["answer"], "J"))
        )

    def figure(self, params: Mapping[str, ParamValue]) -> Figure | None:
        return figures.spring_mass(float(params["k"]), float(params["m"]), float(params["A"]) / 100)


class OscillatorEquation(SymbolicChoiceGenerator):
    id = "oscillator.equation"
    feedback = {
        'dropped-dot': (
            'm times the velocity is a momentum: the equation of motion has the acceleration (two dots).'),
        'wrong-sign': (
            '−ky is a restoring force: m times the acceleration equals −ky, so the equation reads … + ky = 0.'),
        'derivative-on-wrong-term': (
            'The acceleration belongs to the inertial term with m; the restoring term is k times the displacement.'),
        'inverted-ratio': (
            'Dividing by m gives the ratio k/m in front of the displacement: here it is upside down.'),
    }
    title = "Differential equation of motion of the harmonic oscillator (choose)"
    topic = TOPIC
    tags = ("oscillator", "equation-of-motion")
    params = (Param("coord", choices=COORDS),)

    def choice_key(self, params: Mapping[str, ParamValue]) -> Hashable:
        return str(params["coord"])

    def equation_variables(self, params: Mapping[str, ParamValue]) -> tuple[str, ...] | None:
        q = str(params["coord"])
        return (q, q + "dot", q + "ddot")

    def choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        q = str(params["coord"])
        qs, qd, qa = _syms(q)
        _, d = oscillator_model(q)
        key = d.equations[0].lhs - d.equations[0].rhs  # m q̈ + k q
        return SymbolicCandidate(rf"m\ddot{{{q}}} + k{q} = 0", key), [
            SymbolicCandidate(rf"m\dot{{{q}}} + k{q} = 0", key.subs(qa, qd), "dropped-dot"),
            SymbolicCandidate(rf"m\ddot{{{q}}} - k{q} = 0", m * qa - k * qs, "wrong-sign"),
            SymbolicCandidate(rf"m{q} + k\ddot{{{q}}} = 0", m * qs + k * qa,
                              "derivative-on-wrong-term"),
            SymbolicCandidate(rf"\ddot{{{q}}} + \frac{{m}}{{k}}{q} = 0", qa + m / k * qs,
                              "inverted-ratio"),
        ]

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        q = params["coord"]
        return (f"A particle of mass $m$ moves along the ${q}$-axis under the restoring force "
                f"$F = -k{q}$. Its differential equation of motion is")

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        q = params["coord"]
        return (
            Worked()
            .eq(rf"L = \tfrac12 m\dot{{{q}}}^2 - \tfrac12 k{q}^2, \qquad "
                rf"\frac{{\partial L}}{{\partial\dot{{{q}}}}} = m\dot{{{q}}}, \qquad "
                rf"\frac{{\partial L}}{{\partial {q}}} = -k{q}")
            .eq(rf"\frac{{d}}{{dt}}(m\dot{{{q}}}) + k{q} = 0 \quad\Rightarrow\quad m\ddot{{{q}}} + k{q} = 0")
        )


class OscillatorLagrangian(SymbolicChoiceGenerator):
    id = "oscillator.lagrangian"
    feedback = {
        'sign-of-V-in-L': 'T + V is the energy: the Lagrangian is L = T − V.',
        'extra-dot': (
            'The kinetic energy contains the velocity (one dot), not the acceleration.'),
        'derivative-on-wrong-term': (
            'The dot belongs to the kinetic term ½m(velocity)²; the potential ½k(displacement)² has none.'),
        'missing-half': (
            "The potential energy is ½k times the displacement squared: the ½ is missing."),
    }
    title = "Lagrangian of the harmonic oscillator (choose)"
    topic = TOPIC
    tags = ("oscillator", "lagrangian")
    params = (Param("coord", choices=COORDS),)

    def choice_key(self, params: Mapping[str, ParamValue]) -> Hashable:
        return str(params["coord"])

    def choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        q = str(params["coord"])
        qs, qd, qa = _syms(q)
        _, d = oscillator_model(q)
        L = d.lagrangian
        half = sp.Rational(1, 2)
        return SymbolicCandidate(rf"L = \frac{{1}}{{2}} m\dot{{{q}}}^{{2}} - \frac{{k{q}^{{2}}}}{{2}}", L), [
            SymbolicCandidate(rf"L = \frac{{1}}{{2}} m\dot{{{q}}}^{{2}} + \frac{{k{q}^{{2}}}}{{2}}",
                              half * m * qd**2 + half * k * qs**2, "sign-of-V-in-L"),
            SymbolicCandidate(rf"L = \frac{{1}}{{2}} m\ddot{{{q}}}^{{2}} - \frac{{k{q}^{{2}}}}{{2}}",
                              L.subs(qd, qa), "extra-dot"),
            SymbolicCandidate(rf"L = \frac{{1}}{{2}} m{q}^{{2}} - \frac{{k\ddot{{{q}}}^{{2}}}}{{2}}",
                              half * m * qs**2 - half * k * qa**2, "derivative-on-wrong-term"),
            SymbolicCandidate(rf"L = \frac{{1}}{{2}} m\dot{{{q}}}^{{2}} - k{q}^{{2}}",
                              half * m * qd**2 - k * qs**2, "missing-half"),
        ]

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        q = params["coord"]
        return (f"For a linear harmonic oscillator of mass $m$ and force constant $k$ moving along "
                f"the ${q}$-axis, the Lagrangian $L$ is")

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        q = params["coord"]
        return (
            Worked()
            .eq(rf"T = \tfrac12 m\dot{{{q}}}^2, \qquad V = -\int F\,d{q} = \tfrac12 k{q}^2")
            .eq(rf"L = T - V = \tfrac12 m\dot{{{q}}}^2 - \tfrac12 k{q}^2")
        )


GENERATORS = (AngularFrequency, Frequency, Period, Energy, OscillatorEquation, OscillatorLagrangian)

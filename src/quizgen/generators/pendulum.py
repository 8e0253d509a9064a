"""Simple pendulum from its Lagrangian: equation of motion (seed Q15), Lagrangian (Q16),
small-angle period and the exact large-amplitude period T = 4√(l/g) K(sin²(θ₀/2))."""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping
from functools import lru_cache
from typing import Any

import sympy as sp
from scipy.special import ellipk

from quizgen.domain import Figure
from quizgen.generators import figures
from quizgen.generators.base import STANDARD_GRAVITY, Param, ParamValue
from quizgen.generators.kit import FormulaGenerator, SymbolicChoiceGenerator
from quizgen.generators.options import SymbolicCandidate
from quizgen.generators.solution import Worked, num, qty
from quizgen.symbolic.mechanics import Derivation, LagrangianModel

TOPIC = "classical-mechanics/lagrange/pendulum"
G = STANDARD_GRAVITY  # the g the stems print and the answers use (Generator.constants)
COORDS = {"theta": r"\theta", "phi": r"\phi", "psi": r"\psi"}
m, g, l_ = sp.symbols("m g l", positive=True)


@lru_cache(maxsize=8)
def pendulum_model(q: str) -> tuple[LagrangianModel, Derivation]:
    """T = ½ m l² q̇², V = m g l (1 − cos q): derived once per coordinate name."""
    qs, qd = sp.Symbol(q, real=True), sp.Symbol(q + "dot", real=True)
    model = LagrangianModel([q], T=sp.Rational(1, 2) * m * l_**2 * qd**2,
                            V=m * g * l_ * (1 - sp.cos(qs)))
    return model, model.derivation


def _syms(q: str) -> tuple[sp.Symbol, sp.Symbol, sp.Symbol]:
    return sp.Symbol(q, real=True), sp.Symbol(q + "dot", real=True), sp.Symbol(q + "ddot", real=True)


class PendulumEquation(SymbolicChoiceGenerator):
    id = "pendulum.equation"
    feedback = {
        'dropped-dot': (
            'The equation of motion has the angular acceleration (two dots), not the angle itself.'),
        'inverted-ratio': 'g/l has the units 1/s² of an angular acceleration; l/g is upside down.',
        'sin-cos-swap': (
            'The restoring torque comes from V = m g l (1 − cos) and is proportional to sin of the angle, not cos.'),
        'sign-of-V-in-L': (
            'With this sign the pendulum would run away from the bottom, as from L = T + V: L = T − V gives + (g/l) sin.'),
    }
    title = "Differential equation of motion of the simple pendulum (choose)"
    topic = TOPIC
    tags = ("pendulum", "lagrange", "equation-of-motion")
    params = (Param("coord", choices=tuple(COORDS)),)

    def choice_key(self, params: Mapping[str, ParamValue]) -> Hashable:
        return str(params["coord"])

    def equation_variables(self, params: Mapping[str, ParamValue]) -> tuple[str, ...] | None:
        q = str(params["coord"])
        return (q, q + "dot", q + "ddot")

    def choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        q = str(params["coord"])
        c = COORDS[q]
        qs, _, qa = _syms(q)
        _, d = pendulum_model(q)
        key = qa - d.accelerations[q]  # q̈ − f(q) = 0, derived
        return SymbolicCandidate(rf"\ddot{{{c}}} + \frac{{g}}{{l}}\sin{c} = 0", key), [
            SymbolicCandidate(rf"{c} + \frac{{g}}{{l}}\sin{c} = 0", key.subs(qa, qs), "dropped-dot"),
            SymbolicCandidate(rf"\ddot{{{c}}} + \frac{{l}}{{g}}\sin{c} = 0",
                              qa + l_ / g * sp.sin(qs), "inverted-ratio"),
            SymbolicCandidate(rf"\ddot{{{c}}} + \frac{{g}}{{l}}\cos{c} = 0",
                              qa + g / l_ * sp.cos(qs), "sin-cos-swap"),
            SymbolicCandidate(rf"\ddot{{{c}}} - \frac{{g}}{{l}}\sin{c} = 0",
                              qa + d.accelerations[q], "sign-of-V-in-L"),
        ]

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        c = COORDS[str(params["coord"])]
        return (f"A simple pendulum of length $l$ swings in a vertical plane; ${c}$ is its angle "
                "from the downward vertical. Which is its differential equation of motion?")

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        c = COORDS[str(params["coord"])]
        return (
            Worked()
            .eq(rf"L = T - V = \tfrac12 m l^2 \dot{{{c}}}^2 - m g l (1 - \cos{c})")
            .eq(rf"\frac{{\partial L}}{{\partial \dot{{{c}}}}} = m l^2 \dot{{{c}}}, \qquad "
                rf"\frac{{\partial L}}{{\partial {c}}} = -m g l \sin{c}")
            .eq(rf"\frac{{d}}{{dt}}\left(m l^2 \dot{{{c}}}\right) + m g l\sin{c} = 0 \quad\Rightarrow\quad "
                rf"\ddot{{{c}}} + \frac{{g}}{{l}}\sin{c} = 0")
        )


class PendulumLagrangian(SymbolicChoiceGenerator):
    id = "pendulum.lagrangian"
    feedback = {
        'sign-of-V-in-L': (
            'T + V is the energy: L = T − V, so the potential enters with a minus sign.'),
        'dropped-dot': (
            'The kinetic energy ½ m l² (angular velocity)² needs the dot: the angle itself does not give a speed.'),
        'sin-cos-swap': "The bob's height above the lowest point is l(1 − cos), not l(1 − sin).",
        'wrong-power': (
            "The bob's speed is l times the angular velocity, so T = ½ m l² (…)²: l must be squared."),
        'missing-half': (
            'The kinetic energy is ½ m v² = ½ m l² (angular velocity)²: the ½ is missing.'),
    }
    title = "Lagrangian of the simple pendulum (choose)"
    topic = TOPIC
    tags = ("pendulum", "lagrangian")
    params = (Param("coord", choices=tuple(COORDS)),)

    def choice_key(self, params: Mapping[str, ParamValue]) -> Hashable:
        return str(params["coord"])

    def choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        q = str(params["coord"])
        c = COORDS[q]
        qs, qd, _ = _syms(q)
        _, d = pendulum_model(q)
        L = d.lagrangian
        V = m * g * l_ * (1 - sp.cos(qs))
        T = sp.Rational(1, 2) * m * l_**2 * qd**2
        return SymbolicCandidate(rf"L = \frac{{1}}{{2}} m l^{{2}} \dot{{{c}}}^{{2}} - m g l (1 - \cos{c})", L), [
            SymbolicCandidate(rf"L = \frac{{1}}{{2}} m l^{{2}} \dot{{{c}}}^{{2}} + m g l (1 - \cos{c})",
                              T + V, "sign-of-V-in-L"),
            SymbolicCandidate(rf"L = \frac{{1}}{{2}} m l^{{2}} {c}^{{2}} - m g l (1 - \cos{c})",
                              L.subs(qd, qs), "dropped-dot"),
            SymbolicCandidate(rf"L = \frac{{1}}{{2}} m l^{{2}} \dot{{{c}}}^{{2}} - m g l (1 - \sin{c})",
                              T - m * g * l_ * (1 - sp.sin(qs)), "sin-cos-swap"),
            SymbolicCandidate(rf"L = \frac{{1}}{{2}} m l \dot{{{c}}}^{{2}} - m g l (1 - \cos{c})",
                              T / l_ - V, "wrong-power"),
            SymbolicCandidate(rf"L = m l^{{2}} \dot{{{c}}}^{{2}} - m g l (1 - \cos{c})",
                              2 * T - V, "missing-half"),
        ]

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        c = COORDS[str(params["coord"])]
        return (f"For a simple pendulum of mass $m$ and length $l$, with ${c}$ the angle from the "
                "downward vertical and the potential energy zero at the lowest point, the "
                "Lagrangian $L$ is")

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        c = COORDS[str(params["coord"])]
        return (
            Worked()
            .eq(rf"v = l\dot{{{c}}} \quad\Rightarrow\quad T = \tfrac12 m l^2 \dot{{{c}}}^2")
            .eq(rf"V = m g\,(l - l\cos{c}) = m g l (1 - \cos{c})")
            .eq(rf"L = T - V = \tfrac12 m l^2 \dot{{{c}}}^2 - m g l (1 - \cos{c})")
        )


class _PendulumPeriod(FormulaGenerator):
    topic = TOPIC
    with_figure = True
    answer_unit = "s"
    answer_symbol = "T"

    def figure(self, params: Mapping[str, ParamValue]) -> Figure | None:
        theta0 = float(params["theta0"])
        return figures.pendulum(float(params["l"]), theta0, rod=needs_rod(theta0))


def needs_rod(theta0_deg: float) -> bool:
    """A string goes slack beyond 90°: its tension at release, m g cos θ₀, would be negative."""
    return theta0_deg > 90


def suspension(theta0_deg: float) -> tuple[str, str]:
    """(what the bob hangs on, a remark after the amplitude): a string up to 90°, a rod beyond."""
    if needs_rod(theta0_deg):
        return "A pendulum, a small bob on a light rigid rod", " (a string would go slack)"
    return "A simple pendulum, a small bob on a light inextensible string", ""


class SmallAnglePeriod(_PendulumPeriod):
    id = "pendulum.small-angle-period"
    feedback = {
        'forgot-2pi': 'This is √(l/g) = 1/ω: the period is T = 2π√(l/g).',
        'inverted-ratio': 'This uses √(g/l): the period is T = 2π√(l/g).',
        'period-for-frequency': 'This is the frequency f = 1/T in Hz: the question asks for the period.',
        'wrong-power': 'This is 2πl/g without the square root: T = 2π√(l/g).',
    }
    title = "Period of a simple pendulum in the small-angle approximation"
    tags = ("pendulum", "period", "small-angle")
    params = (
        Param("l", "m", 0.20, 3.00, 0.05, symbol="l"),
        Param("theta0", "deg", 2.0, 10.0, 1.0, symbol="\\theta_0"),
    )
    symbol_units = {"l": "m", "g": "m/s^2"}

    def si_args(self, params: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        return (float(params["l"]), G)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        model, _ = pendulum_model("theta")
        omega2 = model.small_oscillation_omega2({"theta": 0})  # g/l
        omega = sp.sqrt(omega2)
        return {
            "answer": 2 * sp.pi / omega,
            "omega": omega,
            "d:forgot-2pi": 1 / omega,
            "d:inverted-ratio": 2 * sp.pi * omega,
            "d:period-for-frequency": omega / (2 * sp.pi),
            "d:wrong-power": 2 * sp.pi / omega2,
        }, ("l", "g")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return (
            f"A simple pendulum of length $l = {self.show(p, 'l')}$ is released from rest at "
            rf"$\theta_0 = {float(p['theta0']):g}^\circ$. Using the small-angle approximation "
            r"$\sin\theta \approx \theta$ (for $\theta_0 \le 10^\circ$ it changes the period by less "
            rf"than 0.2 %), find the period $T$ of the oscillation ($g = {G}\ \mathrm{{m/s^{{2}}}}$)."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return (
            Worked()
            .eq(r"\ddot\theta + \frac{g}{l}\sin\theta = 0 \;\xrightarrow{\ \sin\theta\approx\theta\ }\; "
                r"\ddot\theta + \frac{g}{l}\theta = 0, \qquad \omega = \sqrt{\frac{g}{l}}")
            .sub(r"\omega", rf"\sqrt{{\frac{{{G}}}{{{self.given(p, 'l')}}}}}", qty(v["omega"], "rad/s"))
            .sub("T", r"\frac{2\pi}{\omega} = 2\pi\sqrt{\frac{l}{g}}", qty(v["answer"], "s"))
        )


def _k_values(theta0_deg: float) -> tuple[float, float, float]:
    """K(m) for m = sin²(θ₀/2) (correct), for the modulus k by mistake, and for θ₀ in degrees fed as radians."""
    k = math.sin(math.radians(theta0_deg) / 2)
    k_deg = math.sin(theta0_deg / 2)
    return float(ellipk(k * k)), float(ellipk(k)), float(ellipk(k_deg * k_deg))


class LargeAmplitudePeriod(_PendulumPeriod):
    id = "pendulum.large-amplitude-period"
    feedback = {
        'small-angle-used-at-large-amplitude': (
            'This is the small-angle period 2π√(l/g): at this amplitude sin θ ≈ θ fails and the exact period 4√(l/g) K(sin²(θ₀/2)) is longer.'),
        'modulus-for-parameter': (
            'K was given the modulus k = sin(θ₀/2): the formula takes the parameter m = k² = sin²(θ₀/2).'),
        'degrees-for-radians': 'sin(θ₀/2) was evaluated with θ₀ in degrees as if it were radians.',
        'missing-factor-2': (
            'A quarter swing takes √(l/g) K(m): the period is four quarter swings, 4√(l/g) K(m), not 2√(l/g) K(m).'),
    }
    title = "Exact period of a pendulum at large amplitude (complete elliptic integral)"
    tags = ("pendulum", "period", "elliptic-integral")
    difficulty = 4
    sig = 4
    tol_rel = 0.005
    params = (
        Param("l", "m", 0.20, 3.00, 0.05, symbol="l"),
        Param("theta0", "deg", 40.0, 170.0, 5.0, symbol="\\theta_0"),
    )
    symbol_units = {"l": "m", "g": "m/s^2", "K": "", "Kk": "", "Kdeg": ""}

    def si_args(self, params: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        K, Kk, Kdeg = _k_values(float(params["theta0"]))
        return (float(params["l"]), G, K, Kk, Kdeg)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        K, Kk, Kdeg = sp.symbols("K Kk Kdeg", positive=True)
        base = sp.sqrt(l_ / g)
        return {
            "answer": 4 * base * K,
            "K": K,
            "T0": 2 * sp.pi * base,
            "d:small-angle-used-at-large-amplitude": 2 * sp.pi * base,
            "d:modulus-for-parameter": 4 * base * Kk,
            "d:degrees-for-radians": 4 * base * Kdeg,
            "d:missing-factor-2": 2 * base * K,
        }, ("l", "g", "K", "Kk", "Kdeg")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        theta0 = float(p["theta0"])
        what, remark = suspension(theta0)
        return (
            f"{what} of length $l = {self.show(p, 'l')}$, is released from rest at "
            rf"$\theta_0 = {theta0:g}^\circ${remark}, far beyond the small-angle regime. The exact "
            r"period is $T = 4\sqrt{l/g}\,K(m)$ with $m = \sin^2(\theta_0/2)$ and "
            r"$K(m) = \int_0^{\pi/2} \frac{d\varphi}{\sqrt{1 - m\sin^2\varphi}}$. Find $T$ "
            rf"($g = {G}\ \mathrm{{m/s^{{2}}}}$)."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        t0 = float(p["theta0"])
        return (
            Worked()
            .text("Energy conservation, $\\tfrac12 m l^2\\dot\\theta^2 = m g l(\\cos\\theta - \\cos\\theta_0)$, "
                  "integrated over a quarter swing gives")
            .eq(r"T = 4\sqrt{\frac{l}{g}}\,K\!\left(\sin^2\frac{\theta_0}{2}\right)")
            .sub("m", rf"\sin^2 {t0 / 2:g}^\circ", num(math.sin(math.radians(t0) / 2) ** 2, 4))
            .sub("K(m)", r"\int_0^{\pi/2} \frac{d\varphi}{\sqrt{1 - m\sin^2\varphi}}", num(v["K"], 5))
            .sub("T", rf"4\sqrt{{\frac{{{self.given(p, 'l')}}}{{{G}}}}}\times {num(v['K'], 5)}",
                 qty(v["answer"], "s", 4))
            .text(f"The small-angle formula would give ${qty(v['T0'], 's', 4)}$, which is too short.")
        )


GENERATORS = (PendulumEquation, PendulumLagrangian, SmallAnglePeriod, LargeAmplitudePeriod)

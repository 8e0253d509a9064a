"""Bead on a rotating wire — a rheonomous constraint (θ = ωt) handled by Lagrange's equations."""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from functools import lru_cache
from typing import Any

import sympy as sp

from quizgen.errors import GenerationError
from quizgen.generators.base import Param, ParamValue
from quizgen.generators.kit import FormulaGenerator
from quizgen.generators.solution import Worked, qty
from quizgen.symbolic.mechanics import Derivation, LagrangianModel

TOPIC = "classical-mechanics/lagrange/equations"
m, omega, r0, t = sp.symbols("m omega r0 t", positive=True)
r, rd = sp.symbols("r rdot", real=True)


@lru_cache(maxsize=1)
def bead_model() -> Derivation:
    """Polar coordinates with θ = ωt imposed: T = ½m(ṙ² + ω²r²), V = 0 (horizontal wire)."""
    return LagrangianModel(["r"], T=m * (rd**2 + omega**2 * r**2) / 2, V=sp.S.Zero).derivation


class RotatingWire(FormulaGenerator):
    id = "rotating-bead.distance"
    aliases = ("bead.rotating-wire",)
    feedback = {
        'wrong-sign': (
            'r̈ = +ω²r grows like cosh ωt; r₀ cos ωt solves r̈ = −ω²r, an oscillation.'),
        'centrifugal-term-dropped': (
            'The bead does not stay at r₀: the rotating wire gives T the term ½mω²r², so r̈ = ω²r pushes it outwards.'),
        'constant-force-assumed': (
            'This is r₀ + ½ω²r₀t², as if the outward acceleration stayed ω²r₀: it grows with r, so r = r₀ cosh ωt.'),
        'doubled': (
            'This is r₀ e^{ωt}: cosh ωt = ½(e^{ωt} + e^{−ωt}), so the ½ and the decaying exponential are missing.'),
    }
    title = "Bead on a horizontal wire rotating at constant ω: distance from the axis at time t"
    topic = TOPIC
    tags = ("bead", "rheonomous", "lagrange")
    difficulty = 4
    params = (
        Param("omega", "rad/s", 0.5, 5.0, 0.5, symbol="\\omega"),
        Param("r0", "m", 0.05, 0.50, 0.05, symbol="r_0"),
        Param("t", "s", 0.2, 2.0, 0.1, symbol="t"),
    )
    answer_unit = "m"
    answer_symbol = "r"
    symbol_units = {"omega": "rad/s", "r0": "m", "t": "s"}

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        return 0.3 <= float(p["omega"]) * float(p["t"]) <= 4.0

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        acc = bead_model().accelerations["r"]  # ω² r
        solution = r0 * sp.cosh(omega * t)  # released at rest relative to the wire
        residual = sp.diff(solution, t, 2) - acc.subs(r, solution)
        if sp.simplify(residual) != 0:  # pragma: no cover - derivation self-check
            raise GenerationError(f"{self.id}: r0 cosh(ωt) does not solve r'' = {acc}")
        return {
            "answer": solution,
            "d:wrong-sign": r0 * sp.cos(omega * t),
            "d:centrifugal-term-dropped": r0,
            "d:constant-force-assumed": r0 + omega**2 * r0 * t**2 / 2,
            "d:doubled": r0 * sp.exp(omega * t),
        }, ("omega", "r0", "t")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return (
            "A smooth straight wire lies in a horizontal plane and is made to rotate about a "
            f"vertical axis through one end at constant angular speed $\\omega = {self.show(p, 'omega')}$. "
            f"A bead on the wire is released at rest relative to the wire at $r_0 = {self.show(p, 'r0')}$ "
            f"from the axis. Find its distance $r$ from the axis at $t = {self.show(p, 't')}$."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return (
            Worked()
            .text(r"The constraint $\theta = \omega t$ contains the time: it is rheonomous. "
                  "With $r$ as the generalised coordinate:")
            .eq(r"L = T = \tfrac12 m\left(\dot r^2 + \omega^2 r^2\right) \quad\Rightarrow\quad \ddot r = \omega^2 r")
            .eq(r"r(0) = r_0,\ \dot r(0) = 0 \quad\Rightarrow\quad r(t) = r_0\cosh(\omega t)")
            .sub("r", rf"{self.given(p, 'r0')}\cosh\left(({self.given(p, 'omega')})({self.given(p, 't')})\right)",
                 qty(v["answer"], "m"))
        )


GENERATORS = (RotatingWire,)

"""Charged particle in a uniform magnetic field: a velocity-dependent (generalised) potential
U = qφ − q v·A with A = ½ B × r, handled by Lagrange's equations."""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from functools import lru_cache
from typing import Any

import sympy as sp

from quizgen.errors import GenerationError
from quizgen.generators.base import Param, ParamValue
from quizgen.generators.kit import FormulaGenerator
from quizgen.generators.solution import Worked, qty

TOPIC = "classical-mechanics/lagrange/equations"
E = 1.6022e-19
#: name: (mass kg, charge C, how the stem names it) — CODATA 2018 rounded to the five figures
#: the stem prints; the answer is computed from these printed values.
PARTICLES = {
    "proton": (1.6726e-27, E, "A proton"),
    "alpha": (6.6447e-27, 2 * E, "An alpha particle"),
    "deuteron": (3.3436e-27, E, "A deuteron"),
}
m, q, B = sp.symbols("m q B", positive=True)
x, y, xd, yd = sp.symbols("x y xdot ydot", real=True)


@lru_cache(maxsize=1)
def cyclotron_omega() -> Any:
    """ω_c from the derived equations: ẍ = (qB/m) ẏ, so ω_c = ∂ẍ/∂ẏ."""
    from quizgen.symbolic.mechanics import LagrangianModel

    A = (-B * y / 2, B * x / 2)  # uniform B along z
    U = -q * (xd * A[0] + yd * A[1])  # generalised potential, φ = 0
    d = LagrangianModel(["x", "y"], T=m * (xd**2 + yd**2) / 2, V=sp.S.Zero, U=U).derivation
    w = sp.simplify(sp.diff(d.accelerations["x"], yd))
    if sp.simplify(sp.diff(d.accelerations["y"], xd) + w) != 0:  # pragma: no cover
        raise GenerationError("charged: the derived motion is not a rotation")
    return w


class CyclotronRadius(FormulaGenerator):
    id = "charged-particle.cyclotron-radius"
    aliases = ("charged.cyclotron-radius",)
    feedback = {
        'missing-half': (
            'This is mv/(2qB): with A = ½B × r the ½ cancels in the equation of motion, R = mv/(qB).'),
        'wrong-power': 'This is v²/ω_c, with units m²/s: R = v/ω_c.',
        'doubled': (
            'This is 2mv/(qB), the diameter of the orbit: the radius is R = mv/(qB).'),
        'forgot-2pi': 'This is 2πR, the circumference of the orbit: R = mv/(qB).',
    }
    title = "Charged particle in a uniform magnetic field (velocity-dependent potential): orbit radius"
    topic = TOPIC
    tags = ("charged-particle", "velocity-dependent-potential", "lagrange")
    difficulty = 4
    params = (
        Param("particle", choices=tuple(PARTICLES)),
        Param("B", "T", 0.1, 2.0, 0.1, symbol="B"),
        Param("v", "m/s", 1.0e5, 5.0e6, 1.0e5, symbol="v"),
    )
    answer_unit = "m"
    answer_symbol = "R"
    symbol_units = {"m": "kg", "q": "C", "B": "T", "v": "m/s"}

    def si_args(self, params: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        mass, charge, _ = PARTICLES[str(params["particle"])]
        vals = {"m": mass, "q": charge, "B": float(params["B"]), "v": float(params["v"])}
        return tuple(vals[a] for a in args)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        v = sp.Symbol("v", positive=True)
        w = cyclotron_omega()  # qB/m
        R = v / w
        return {
            "answer": R,
            "omega": w,
            "d:missing-half": R / 2,  # the ½ of A = ½ B × r carried into the force
            "d:wrong-power": v**2 / w,
            "d:doubled": 2 * R,
            "d:forgot-2pi": 2 * sp.pi * R,
        }, ("m", "q", "B", "v")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        mass, charge, name = PARTICLES[str(p["particle"])]
        return (
            f"{name} ($m = {qty(mass, 'kg', 5)}$, $q = {qty(charge, 'C', 5)}$) moves with speed "
            f"$v = {qty(float(p['v']), 'm/s', 2)}$ perpendicular to a uniform magnetic field "
            f"$B = {self.show(p, 'B')}$. Its Lagrangian is $L = \\tfrac12 m v^2 - U$ with the "
            r"velocity-dependent potential $U = q\phi - q\,\vec v\cdot\vec A$, $\phi = 0$ and "
            r"$\vec A = \tfrac12 \vec B\times\vec r$. Find the radius $R$ of its circular orbit."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return (
            Worked()
            .eq(r"L = \tfrac12 m(\dot x^2 + \dot y^2) + \tfrac{qB}{2}(x\dot y - y\dot x)")
            .eq(r"m\ddot x = qB\,\dot y, \qquad m\ddot y = -qB\,\dot x \quad\Rightarrow\quad "
                r"\omega_c = \frac{qB}{m}, \qquad R = \frac{v}{\omega_c} = \frac{m v}{qB}")
            .sub(r"\omega_c", r"\frac{qB}{m}", qty(v["omega"], "rad/s"))
            .sub("R", r"\frac{v}{\omega_c}", qty(v["answer"], "m"))
        )


GENERATORS = (CyclotronRadius,)

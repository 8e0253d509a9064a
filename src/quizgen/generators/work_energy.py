"""Work W = ∫F·dr (a polynomial force; a line integral along a curved path) and energy
conservation (speed at the bottom of a frictionless incline)."""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping
from typing import Any

import sympy as sp

from quizgen.domain import Figure
from quizgen.generators import figures
from quizgen.generators.base import STANDARD_GRAVITY, Param, ParamValue
from quizgen.generators.kit import FormulaGenerator
from quizgen.generators.options import NumericRules
from quizgen.generators.solution import Worked, num, qty

WORK = "classical-mechanics/particle/work-energy"
ENERGY = "classical-mechanics/particle/energy-conservation"
G = STANDARD_GRAVITY  # the g the stems print and the answers use (Generator.constants)


def _poly_tex(a: float, b: float, c: float) -> str:
    """``a x^2 + b x + c`` with signs tidied and zero terms dropped."""
    terms: list[str] = []
    for coef, mono in ((a, "x^{2}"), (b, "x"), (c, "")):
        if coef == 0:
            continue
        mag = f"{abs(coef):g}"
        body = mono if (mono and mag == "1") else f"{mag}{mono}"
        sign = "-" if coef < 0 else "+"
        terms.append(f"{sign} {body}" if terms else (f"-{body}" if coef < 0 else body))
    return " ".join(terms) if terms else "0"


class PolynomialWork(FormulaGenerator):
    id = "work.polynomial-force"
    feedback = {
        'work-integral-limits': 'This is the antiderivative at x₂ only: subtract its value at x₁.',
        'constant-force-assumed': (
            'This is F(x₂)(x₂ − x₁), as if the force were constant: integrate F(x) dx.'),
        'power-rule-slip': 'This integrates xⁿ as xⁿ⁺¹ without dividing by n + 1.',
        'wrong-sign': (
            'The sign is reversed: the work done by the force is +∫ F dx from x₁ to x₂.'),
    }
    title = "Work done by a position-dependent force F(x) = ax² + bx + c"
    topic = WORK
    tags = ("work", "integral")
    params = (
        Param("a", "N/m^2", -3.0, 3.0, 0.5, symbol="a"),
        Param("b", "N/m", -5.0, 5.0, 0.5, symbol="b"),
        Param("c", "N", -10.0, 10.0, 1.0, symbol="c"),
        Param("x1", "m", 0.0, 2.0, 0.5, symbol="x_1"),
        Param("x2", "m", 2.5, 6.0, 0.5, symbol="x_2"),
    )
    answer_unit = "J"
    answer_symbol = "W"
    symbol_units = {"a": "N/m^2", "b": "N/m", "c": "N", "x1": "m", "x2": "m"}
    rules = NumericRules(lower=None)

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        a, b, c, x1, x2 = (float(p[k]) for k in ("a", "b", "c", "x1", "x2"))

        def prim(x: float) -> float:
            return a * x**3 / 3 + b * x**2 / 2 + c * x

        return abs(prim(x2) - prim(x1)) >= 1.0 and (a != 0 or b != 0)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        a, b, c, x, x1, x2 = sp.symbols("a b c x x1 x2", real=True)
        force = a * x**2 + b * x + c
        prim = sp.integrate(force, x)
        work = sp.integrate(force, (x, x1, x2))
        return {
            "answer": work,
            "G1": prim.subs(x, x1),
            "G2": prim.subs(x, x2),
            "d:work-integral-limits": prim.subs(x, x2),
            "d:constant-force-assumed": force.subs(x, x2) * (x2 - x1),
            "d:power-rule-slip": (a * x**3 + b * x**2 + c * x).subs(x, x2)
            - (a * x**3 + b * x**2 + c * x).subs(x, x1),
            "d:wrong-sign": -work,
        }, ("a", "b", "c", "x1", "x2")

    def _force(self, p: Mapping[str, ParamValue]) -> str:
        return _poly_tex(float(p["a"]), float(p["b"]), float(p["c"]))

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return (
            f"A particle moves along the $x$-axis under the force $F(x) = ({self._force(p)})"
            r"\ \mathrm{N}$ ($x$ in metres). Find the work done by the force as the particle "
            f"moves from $x_1 = {self.show(p, 'x1')}$ to $x_2 = {self.show(p, 'x2')}$."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return (
            Worked()
            .eq(r"W_{12} = \int_{x_1}^{x_2} F(x)\,dx = \left[\frac{a x^3}{3} + \frac{b x^2}{2} + c x\right]_{x_1}^{x_2}")
            .sub("W_{12}", f"{qty(v['G2'], 'J')} - ({qty(v['G1'], 'J')})", qty(v["answer"], "J"))
            .text("By the work–energy theorem this equals the change in kinetic energy $T_2 - T_1$.")
        )


class PathWork(FormulaGenerator):
    id = "work.line-integral"
    feedback = {
        'assumed-path-independent': (
            'This is the work along another path: ∇ × F ≠ 0 here, so the work must be integrated along the given curve.'),
        'component-dropped': 'This is only ∫ αy dx: the term ∫ βx dy also contributes.',
        'power-rule-slip': 'This is XY(α + nβ) without dividing by n + 1: ∫₀¹ sⁿ ds = 1/(n + 1).',
        'missing-half': 'This is half the work: W = XY(α + nβ)/(n + 1), with no extra ½.',
    }
    title = "Work of F = (αy, βx) along the curve y = Y (x/X)ⁿ"
    topic = WORK
    tags = ("work", "line-integral", "path-dependence")
    difficulty = 3
    params = (
        Param("alpha", "N/m", 1.0, 6.0, 1.0, symbol="\\alpha"),
        Param("beta", "N/m", 1.0, 6.0, 1.0, symbol="\\beta"),
        Param("X", "m", 1.0, 4.0, 0.5, symbol="X"),
        Param("Y", "m", 1.0, 4.0, 0.5, symbol="Y"),
        Param("n", choices=(1, 2, 3), description="exponent of the path"),
    )
    answer_unit = "J"
    answer_symbol = "W"
    symbol_units = {"alpha": "N/m", "beta": "N/m", "X": "m", "Y": "m"}

    def structure(self, params: Mapping[str, ParamValue]) -> Hashable:
        return int(params["n"])

    def structures(self) -> tuple[Hashable, ...]:
        return (1, 2, 3)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        assert isinstance(structure, int)
        n = structure
        alpha, beta, X, Y, s = sp.symbols("alpha beta X Y s", positive=True)

        def along(power: int) -> Any:
            x, y = X * s, Y * s**power  # the path r(s), 0 <= s <= 1
            integrand = alpha * y * sp.diff(x, s) + beta * x * sp.diff(y, s)
            return sp.integrate(integrand, (s, 0, 1))

        x, y = X * s, Y * s**n
        work = along(n)
        return {
            "answer": work,
            "d:assumed-path-independent": along(1) if n != 1 else along(2),
            "d:component-dropped": sp.integrate(alpha * y * sp.diff(x, s), (s, 0, 1)),
            "d:power-rule-slip": alpha * X * Y + beta * n * X * Y,
            "d:missing-half": work / 2,
        }, ("alpha", "beta", "X", "Y")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        n = int(p["n"])
        path = r"y = Y\,\frac{x}{X}" if n == 1 else rf"y = Y\left(\frac{{x}}{{X}}\right)^{{{n}}}"
        return (
            rf"A particle moves in the $xy$-plane under the force $\vec F = (\alpha y,\ \beta x)$ "
            f"with $\\alpha = {self.show(p, 'alpha')}$ and $\\beta = {self.show(p, 'beta')}$. "
            f"Find the work done by $\\vec F$ as the particle goes from the origin to "
            f"$(X, Y) = ({self.show(p, 'X')},\\ {self.show(p, 'Y')})$ along the curve ${path}$."
        )

    @staticmethod
    def _sum(p: Mapping[str, ParamValue]) -> str:
        """α + nβ with the numbers (N/m) put in; n = 1 shows no factor."""
        n, a, b = int(p["n"]), f"{float(p['alpha']):g}", f"{float(p['beta']):g}"
        return f"{a} + {b}" if n == 1 else rf"{a} + {n}\times {b}"

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        n = int(p["n"])
        return (
            Worked()
            .text(r"Parametrise the path: $x = Xs$, $y = Y s^{n}$ for $0 \le s \le 1$.")
            .eq(r"W = \int_C \vec F\cdot d\vec r = \int_0^1 \left(\alpha y \frac{dx}{ds} + \beta x \frac{dy}{ds}\right) ds"
                r" = \frac{XY(\alpha + n\beta)}{n+1}")
            .sub("W", rf"\frac{{({self.show(p, 'X')})({self.show(p, 'Y')})({self._sum(p)})}}{{{n + 1}}}",
                 qty(v["answer"], "J"))
            .text(r"Since $\nabla\times\vec F = (\beta - \alpha)\,\hat k$, the result depends on the path "
                  r"unless $\alpha = \beta$.")
        )


class InclineDrop(FormulaGenerator):
    id = "energy.incline-speed"
    feedback = {
        'sin-cos-swap': (
            'The height dropped is d sin α; d cos α is the horizontal run of the slope.'),
        'forgot-gravity-component': (
            'This takes the whole length d as the height: the block drops only h = d sin α.'),
        'missing-half': (
            'From ½mv² = ½mv₀² + mgh, v² = v₀² + 2gh: the factor 2 in front of gh is missing.'),
        'speeds-added': 'Speeds do not add, energies do: v² = v₀² + 2gh, not v = v₀ + √(2gh).',
        'degrees-for-radians': 'sin α was evaluated with α in radians although it is given in degrees.',
    }
    title = "Energy conservation: speed at the bottom of a frictionless incline"
    topic = ENERGY
    tags = ("energy", "incline")
    with_figure = True
    params = (
        Param("d", "m", 1.0, 20.0, 0.5, symbol="d", description="length along the slope"),
        Param("alpha", "deg", 10.0, 60.0, 5.0, symbol="\\alpha"),
        Param("v0", "m/s", 0.0, 5.0, 0.5, symbol="v_0"),
    )
    answer_unit = "m/s"
    answer_symbol = "v"
    symbol_units = {"d": "m", "alpha": "", "v0": "m/s", "g": "m/s^2", "alpha_deg": ""}

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        d, alpha, v0, g, ad = sp.symbols("d alpha v0 g alpha_deg", positive=True)
        h = d * sp.sin(alpha)
        return {
            "answer": sp.sqrt(v0**2 + 2 * g * h),
            "h": h,
            "d:sin-cos-swap": sp.sqrt(v0**2 + 2 * g * d * sp.cos(alpha)),
            "d:forgot-gravity-component": sp.sqrt(v0**2 + 2 * g * d),
            "d:missing-half": sp.sqrt(v0**2 + g * h),
            "d:speeds-added": v0 + sp.sqrt(2 * g * h),
            "d:degrees-for-radians": sp.sqrt(v0**2 + 2 * g * d * sp.sin(ad)),
        }, ("d", "alpha", "v0", "g", "alpha_deg")

    def si_args(self, params: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        a = float(params["alpha"])
        return (float(params["d"]), math.radians(a), float(params["v0"]), G, a)

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        start = (
            "is released from rest"
            if float(p["v0"]) == 0
            else f"is given a speed $v_0 = {self.show(p, 'v0')}$ down the slope"
        )
        return (
            f"A small block {start} at the top of a frictionless incline of length "
            f"$d = {self.show(p, 'd')}$ inclined at $\\alpha = {float(p['alpha']):g}^\\circ$ "
            rf"to the horizontal. Using $g = {G}\ \mathrm{{m/s^{{2}}}}$, find its speed $v$ at the bottom."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return (
            Worked()
            .text("Only gravity does work (the normal force is perpendicular to the motion), so "
                  "$T_1 + V_1 = T_2 + V_2$:")
            .eq(r"\tfrac12 m v_0^2 + m g d\sin\alpha = \tfrac12 m v^2 \quad\Rightarrow\quad v = \sqrt{v_0^2 + 2 g d \sin\alpha}")
            .sub("h", rf"({self.show(p, 'd')})\sin {float(p['alpha']):g}^\circ", qty(v["h"], "m"))
            .sub("v", rf"\sqrt{{({self.given(p, 'v0')})^2 + 2({G})({num(v['h'], 3)})}}",
                 qty(v["answer"], "m/s"))
        )

    def figure(self, params: Mapping[str, ParamValue]) -> Figure | None:
        return figures.incline(float(params["alpha"]), height_m=None)


GENERATORS = (PolynomialWork, PathWork, InclineDrop)

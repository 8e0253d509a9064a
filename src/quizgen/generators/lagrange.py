"""General Lagrangian mechanics: generalised force Q_j, D'Alembert's principle (statement and a
worked system) and Lagrangian → equation of motion for a generated 1-D system."""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping
from functools import lru_cache
from typing import Any

import sympy as sp

from quizgen.errors import GenerationError
from quizgen.generators.base import STANDARD_GRAVITY, Param, ParamValue
from quizgen.generators.kit import ConceptChoiceGenerator, FormulaGenerator, SymbolicChoiceGenerator
from quizgen.generators.options import NumericRules, SymbolicCandidate, TextCandidate
from quizgen.generators.solution import Worked, qty
from quizgen.symbolic.mechanics import Derivation, LagrangianModel, generalised_force

EQUATIONS = "classical-mechanics/lagrange/equations"
DALEMBERT = "classical-mechanics/dalembert"
G = STANDARD_GRAVITY  # the g the stems print and the answers use (Generator.constants)


class GeneralisedForce(FormulaGenerator):
    id = "generalised-force.pendulum"
    aliases = ("lagrange.generalised-force",)
    feedback = {
        'wrong-sign': (
            'This is −Q_θ: F pushes towards increasing θ (+F l cos θ) and gravity pulls back (−m g l sin θ).'),
        'sin-cos-swap': (
            '∂r/∂θ = (l cos θ, l sin θ): with sin and cos swapped the result is F l sin θ − m g l cos θ.'),
        'component-dropped': "This is F l cos θ only: gravity's term −m g l sin θ was dropped.",
        'degrees-for-radians': 'θ was fed to sin and cos in degrees as if it were radians.',
    }
    title = "Generalised force Q_θ on a pendulum bob pushed by a horizontal force"
    topic = EQUATIONS
    tags = ("generalised-force", "lagrange")
    difficulty = 3
    params = (
        Param("m", "kg", 0.2, 5.0, 0.1, symbol="m"),
        Param("l", "m", 0.2, 2.0, 0.1, symbol="l"),
        Param("F", "N", 1.0, 30.0, 1.0, symbol="F"),
        Param("theta", "deg", 5.0, 80.0, 5.0, symbol="\\theta"),
    )
    answer_unit = "N m"
    answer_symbol = "Q_\\theta"
    symbol_units = {"m": "kg", "l": "m", "F": "N", "theta": "", "g": "m/s^2", "theta_deg": ""}
    rules = NumericRules(lower=None)

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        th = math.radians(float(p["theta"]))
        q = float(p["F"]) * float(p["l"]) * math.cos(th) - float(p["m"]) * G * float(p["l"]) * math.sin(th)
        return abs(q) >= 0.05 * float(p["F"]) * float(p["l"]) and abs(q) >= 0.1

    def si_args(self, params: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        t = float(params["theta"])
        vals = {"m": float(params["m"]), "l": float(params["l"]), "F": float(params["F"]),
                "theta": math.radians(t), "g": G, "theta_deg": t}
        return tuple(vals[a] for a in args)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        m, ln, F, g, th, thd = sp.symbols("m l F g theta theta_deg", real=True)
        bob = (ln * sp.sin(th), -ln * sp.cos(th))  # r(θ), origin at the pivot, y up
        Q = generalised_force([bob], [(F, -m * g)], th)  # Q = Σ F·∂r/∂θ
        return {
            "answer": Q,
            "QF": F * ln * sp.cos(th),
            "Qg": -m * g * ln * sp.sin(th),
            "d:wrong-sign": -Q,
            "d:sin-cos-swap": F * ln * sp.sin(th) - m * g * ln * sp.cos(th),
            "d:component-dropped": F * ln * sp.cos(th),
            "d:degrees-for-radians": Q.subs(th, thd),
        }, ("m", "l", "F", "g", "theta", "theta_deg")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return (
            f"A pendulum bob of mass ${self.show(p, 'm')}$ hangs from a light rod of length "
            f"$l = {self.show(p, 'l')}$. Besides gravity, a constant horizontal force "
            f"$F = {self.show(p, 'F')}$ pushes the bob in the direction of increasing $\\theta$ "
            "(the angle from the downward vertical). Find the generalised force $Q_\\theta$ at "
            rf"$\theta = {float(p['theta']):g}^\circ$ ($g = {G}\ \mathrm{{m/s^{{2}}}}$)."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return (
            Worked()
            .eq(r"Q_j = \sum_i \vec F_i\cdot\frac{\partial \vec r_i}{\partial q_j}, \qquad "
                r"\vec r = (l\sin\theta,\ -l\cos\theta), \qquad \vec F = (F,\ -mg)")
            .eq(r"Q_\theta = F\,l\cos\theta - m g\,l\sin\theta")
            .sub(r"Q_\theta", f"{qty(v['QF'], 'N m')} + ({qty(v['Qg'], 'N m')})",
                 qty(v["answer"], "N m"))
        )


class TablePulley(FormulaGenerator):
    id = "dalembert.table-pulley"
    feedback = {
        'inertia-force-omitted': (
            "This is g, as if the hanging mass fell freely: D'Alembert's principle includes the reversed effective forces −m₁a and −m₂a of both bodies."),
        'inverted-ratio': (
            'This is m₁g/(m₁ + m₂): the driving force is the weight of the hanging mass m₂, not of the block on the table.'),
        'one-mass-only': (
            'This is m₂g/m₁: both bodies are accelerated, so divide by m₁ + m₂, not by m₁ alone.'),
        'missing-half': 'This is half the acceleration: a = m₂g/(m₁ + m₂) has no factor ½.',
    }
    title = "D'Alembert's principle: block on a smooth table pulled by a hanging mass"
    topic = DALEMBERT
    tags = ("dalembert", "virtual-work")
    params = (
        Param("m1", "kg", 0.5, 10.0, 0.1, symbol="m_1", description="block on the table"),
        Param("m2", "kg", 0.2, 5.0, 0.1, symbol="m_2", description="hanging mass"),
    )
    answer_unit = "m/s^2"
    answer_symbol = "a"
    symbol_units = {"m1": "kg", "m2": "kg", "g": "m/s^2"}
    rules = NumericRules(upper=G)

    def si_args(self, params: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        return (float(params["m1"]), float(params["m2"]), G)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        m1, m2, g, a = sp.symbols("m1 m2 g a", positive=True)
        # Σ (F_i − m_i a_i)·δr_i = 0 with δx common to both bodies (the string is inextensible)
        virtual_work = (0 - m1 * a) + (m2 * g - m2 * a)
        acc = sp.solve(virtual_work, a)[0]
        return {
            "answer": acc,
            "d:inertia-force-omitted": g,
            "d:inverted-ratio": m1 * g / (m1 + m2),
            "d:one-mass-only": m2 * g / m1,
            "d:missing-half": acc / 2,
        }, ("m1", "m2", "g")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return (
            f"A block of mass $m_1 = {self.show(p, 'm1')}$ lies on a smooth horizontal table. A light "
            "string over a light frictionless pulley at the table's edge connects it to a hanging "
            f"mass $m_2 = {self.show(p, 'm2')}$. Using D'Alembert's principle, find the acceleration "
            rf"$a$ of the system ($g = {G}\ \mathrm{{m/s^{{2}}}}$)."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return (
            Worked()
            .text("Both bodies share the virtual displacement $\\delta x$ along the string; the "
                  "normal force and the tension do no net virtual work.")
            .eq(r"\sum_i (\vec F_i - \dot{\vec p}_i)\cdot\delta\vec r_i = "
                r"(0 - m_1 a)\,\delta x + (m_2 g - m_2 a)\,\delta x = 0")
            .eq(r"a = \frac{m_2 g}{m_1 + m_2}")
            .sub("a", rf"\frac{{({self.given(p, 'm2')})({G})}}{{{self.given(p, 'm1')} + "
                 rf"{self.given(p, 'm2')}}}", qty(v["answer"], "m/s^2"))
        )


_PRINCIPLES = {
    "virtual-work": r"$\sum_i \vec F_i^{(a)}\cdot\delta\vec r_i = 0$",
    "dalembert": r"$\sum_i \left(\vec F_i - \dot{\vec p}_i\right)\cdot\delta\vec r_i = 0$",
    "plus": r"$\sum_i \left(\vec F_i + \dot{\vec p}_i\right)\cdot\delta\vec r_i = 0$",
    "gradient": r"$\vec F = -\nabla V$",
    "lagrange-wrong": r"$\frac{d}{dt}\left(\frac{\partial T}{\partial q_j}\right) - \frac{\partial T}{\partial q_j} = Q_j$",
}


class Principles(ConceptChoiceGenerator):
    id = "dalembert.principle"
    title = "Virtual work vs D'Alembert's principle: choose the equation (seed Q12/Q13)"
    topic = DALEMBERT
    tags = ("dalembert", "virtual-work", "principles")
    params = (Param("ask", choices=("dalembert", "virtual-work")),)

    def option_feedback(self, params: Mapping[str, ParamValue]) -> Mapping[str, str]:
        if params["ask"] == "dalembert":
            return {
                "inertia-force-omitted": "That is the principle of virtual work, for equilibrium: "
                                         "D'Alembert adds the reversed effective force −ṗᵢ so that "
                                         "it holds for moving systems.",
                "wrong-sign": "The reversed effective force is −ṗᵢ: D'Alembert's principle reads "
                              "Σ(Fᵢ − ṗᵢ)·δrᵢ = 0.",
                "principle-confusion": "F = −∇V says that a conservative force derives from a "
                                       "potential; it is not a statement about virtual "
                                       "displacements.",
            }
        return {
            "wrong-sign": "This adds +ṗᵢ, a reversed effective force with the wrong sign; in "
                          "equilibrium there is no ṗᵢ term at all: Σ F⁽ᵃ⁾ᵢ·δrᵢ = 0.",
            "principle-confusion": "F = −∇V says that a conservative force derives from a "
                                   "potential; it is not a statement about virtual displacements.",
        }

    def choices(self, params: Mapping[str, ParamValue]) -> tuple[str, list[TextCandidate]]:
        if params["ask"] == "dalembert":
            return _PRINCIPLES["dalembert"], [
                TextCandidate(_PRINCIPLES["virtual-work"], "inertia-force-omitted"),
                TextCandidate(_PRINCIPLES["plus"], "wrong-sign"),
                TextCandidate(_PRINCIPLES["gradient"], "principle-confusion"),
            ]
        return _PRINCIPLES["virtual-work"], [
            TextCandidate(_PRINCIPLES["dalembert"], "principle-confusion",
                          "That is D'Alembert's principle, for systems in motion."),
            TextCandidate(_PRINCIPLES["plus"], "wrong-sign"),
            TextCandidate(_PRINCIPLES["gradient"], "principle-confusion"),
        ]

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        what = ("D'Alembert principle" if params["ask"] == "dalembert"
                else "principle of virtual work (for a system in equilibrium)")
        return f"The equation of the {what} is"

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        return (
            Worked()
            .text("In equilibrium the virtual work of the applied forces vanishes (constraint forces "
                  "do no virtual work):")
            .eq(r"\sum_i \vec F_i^{(a)}\cdot\delta\vec r_i = 0")
            .text("D'Alembert adds the reversed effective force $-\\dot{\\vec p}_i$, which extends "
                  "this to moving systems:")
            .eq(r"\sum_i \left(\vec F_i - \dot{\vec p}_i\right)\cdot\delta\vec r_i = 0")
        )


# -- Lagrangian → equation of motion for a generated 1-D system --------------------------------

_a, _b = sp.symbols("a b", positive=True)
_m = sp.Symbol("m", positive=True)
_x, _xd, _xdd = sp.symbols("x xdot xddot", real=True)
_POTENTIALS = (
    _a * _x**2 + _b * _x**4,
    _a * _x**2 + _b * _x**3,
    _a * _x**4,
    _a * _x**2 - _b * _x,
)
_NAMES = {_xd: r"\dot{x}", _xdd: r"\ddot{x}"}


@lru_cache(maxsize=8)
def _eom_model(family: int) -> Derivation:
    """Derived once per potential family (symbolic a, b); numbers are substituted per variant."""
    return LagrangianModel(["x"], T=_m * _xd**2 / 2, V=_POTENTIALS[family]).derivation


def _tex(e: Any) -> str:
    return str(sp.latex(e, symbol_names=_NAMES, order="grlex"))


@lru_cache(maxsize=1024)
def _eom_choices(
    family: int, a: int, b: int
) -> tuple[SymbolicCandidate, tuple[SymbolicCandidate, ...]]:
    """Key and distractors for one (family, a, b): built once, reused by every variant.

    Options show the numbers; the sympy objects they carry keep a and b symbolic, so the
    equivalence checks are done (and cached) once per family: an option that differs from
    the key for symbolic a, b > 0 differs for every a, b ≥ 1 on this grid as well (the
    distractors change a sign, a derivative or a power, never just a coefficient).
    """
    d = _eom_model(family)
    nums = {_a: sp.Integer(a), _b: sp.Integer(b)}
    Vs = _POTENTIALS[family]
    dVs = sp.expand(sp.diff(Vs, _x))
    key = sp.expand(d.equations[0].lhs - d.equations[0].rhs)  # m ẍ + V'(x), derived
    if sp.expand(key - (_m * _xdd + dVs)) != 0:  # pragma: no cover - derivation self-check
        raise GenerationError("lagrange.eom-generated: derived equation differs from m x'' + V'(x)")
    # power-rule slip: d(c xⁿ)/dx written as c xⁿ⁻¹ (the factor n forgotten)
    slip = sp.expand(sum(t / _x for t in sp.Add.make_args(sp.expand(Vs)) if t.has(_x)))

    def eq(lead: str, sign: str, rest: Any) -> str:
        return rf"{lead} {sign} \left({_tex(sp.expand(rest.subs(nums)))}\right) = 0"

    mxdd, mxd = r"m\ddot{x}", r"m\dot{x}"
    cands = (
        SymbolicCandidate(eq(mxdd, "-", dVs), _m * _xdd - dVs, "sign-of-V-in-L"),
        SymbolicCandidate(eq(mxd, "+", dVs), _m * _xd + dVs, "dropped-dot"),
        SymbolicCandidate(eq(mxdd, "+", slip), _m * _xdd + slip, "power-rule-slip"),
        SymbolicCandidate(eq(mxdd, "+", Vs), _m * _xdd + Vs, "potential-for-force"),
    )
    return SymbolicCandidate(eq(mxdd, "+", dVs), key), cands


class GeneratedEquationOfMotion(SymbolicChoiceGenerator):
    id = "lagrange.eom-generated"
    feedback = {
        'sign-of-V-in-L': (
            'This is the equation from L = T + V: with L = T − V, ∂L/∂x = −V′(x), so m ẍ + V′(x) = 0.'),
        'dropped-dot': (
            'd/dt(∂L/∂ẋ) = d/dt(m ẋ) = m ẍ: the time derivative of the momentum was not taken.'),
        'power-rule-slip': (
            'Differentiating c xⁿ gives n c xⁿ⁻¹: the factor n of the power rule is missing from V′(x).'),
        'potential-for-force': (
            "This contains V(x) itself: Lagrange's equation needs its derivative, ∂L/∂x = −V′(x)."),
    }
    title = "Equation of motion from a generated Lagrangian L = ½mẋ² − V(x)"
    topic = EQUATIONS
    tags = ("lagrange", "equation-of-motion")
    bloom = "apply"
    difficulty = 3
    params = (
        Param("family", choices=tuple(range(len(_POTENTIALS)))),
        Param("a", "", 1.0, 6.0, 1.0),
        Param("b", "", 1.0, 6.0, 1.0),
    )

    def equation_variables(self, params: Mapping[str, ParamValue]) -> tuple[str, ...] | None:
        return ("x", "xdot", "xddot")

    def choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        key, cands = _eom_choices(int(params["family"]), int(float(params["a"])),
                                  int(float(params["b"])))
        return key, list(cands)

    def _texts(self, params: Mapping[str, ParamValue]) -> tuple[str, str]:
        return _eom_texts(int(params["family"]), int(float(params["a"])), int(float(params["b"])))

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        return (f"A particle of mass $m$ moving on the $x$-axis has the Lagrangian "
                f"$L = \\frac{{1}}{{2}} m\\dot{{x}}^{{2}} - \\left({self._texts(params)[0]}\\right)$ "
                "(SI units). Its Lagrange equation of motion is")

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        dv = self._texts(params)[1]
        return (
            Worked()
            .eq(r"\frac{\partial L}{\partial\dot x} = m\dot x, \qquad \frac{\partial L}{\partial x} = "
                rf"-\frac{{dV}}{{dx}} = -\left({dv}\right)")
            .eq(rf"\frac{{d}}{{dt}}\left(m\dot x\right) + {dv} = 0")
        )


@lru_cache(maxsize=1024)
def _eom_texts(family: int, a: int, b: int) -> tuple[str, str]:
    """LaTeX of V(x) and V'(x) for one (family, a, b)."""
    V = _POTENTIALS[family].subs({_a: sp.Integer(a), _b: sp.Integer(b)})
    return _tex(V), _tex(sp.expand(sp.diff(V, _x)))


GENERATORS = (GeneralisedForce, TablePulley, Principles, GeneratedEquationOfMotion)

"""Generalised forces Q_j = Σ F_i·∂r_i/∂q_j, D'Alembert's principle Σ (F_i − m_i a_i)·δr_i = 0,
and Lagrange's equation for a generated one-degree-of-freedom system (seed §§ 4–6).

Every answer is derived by sympy once per *structure* (scenario, or kinetic/potential type
for the equation-of-motion family) and cached; variants only substitute numbers.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping, Sequence
from fractions import Fraction
from functools import lru_cache
from typing import Any

import sympy as sp

from quizgen.domain import Figure
from quizgen.generators import figures
from quizgen.generators.base import STANDARD_GRAVITY, Param, ParamValue
from quizgen.generators.kit import FormulaGenerator, SymbolicChoiceGenerator
from quizgen.generators.options import NumericCandidate, NumericRules, SymbolicCandidate
from quizgen.generators.solution import Worked, qty
from quizgen.symbolic.mechanics import LagrangianModel, generalised_force

EQUATIONS = "classical-mechanics/lagrange/equations"
DALEMBERT = "classical-mechanics/dalembert"
G = STANDARD_GRAVITY  # the g the stems print and the answers use (Generator.constants)

Fx, Fy, F, P = sp.symbols("F_x F_y F P", real=True)
r, ell, m, g, m1, m2 = sp.symbols("r l m g m1 m2", positive=True)
theta, alpha, beta, s, x = sp.symbols("theta alpha beta s x", real=True)

_JACOBIAN_FEEDBACK = (
    "∂r/∂θ has length r (the Jacobian factor): Q_θ = F·∂r/∂θ is a torque in N·m, not a force."
)
_SIGN_FEEDBACK = "Q_j = Σ F_i·∂r_i/∂q_j: keep the sign of each component and of ∂r_i/∂q_j."


def _rad(deg: ParamValue) -> float:
    return math.radians(float(deg))


# -- generalised force ---------------------------------------------------------------------------


@lru_cache(maxsize=8)
def force_model(scenario: str) -> tuple[sp.Expr, tuple[sp.Expr, ...], tuple[sp.Expr, ...], sp.Symbol]:
    """(Q_j derived by Σ F·∂r/∂q, position r(q), applied force F, coordinate q) of a scenario."""
    if scenario in ("polar-theta", "polar-r"):
        pos: tuple[sp.Expr, ...] = (r * sp.cos(theta), r * sp.sin(theta))
        force: tuple[sp.Expr, ...] = (Fx, Fy)
        q = theta if scenario == "polar-theta" else r
    elif scenario == "pendulum":
        pos, force, q = (ell * sp.sin(theta), -ell * sp.cos(theta)), (F, -m * g), theta
    elif scenario == "incline":
        pos, force, q = (s * sp.cos(alpha), s * sp.sin(alpha)), (P, -m * g), s
    else:  # pragma: no cover - structures are a closed set
        raise ValueError(scenario)
    return generalised_force([pos], [force], q), pos, force, q


@lru_cache(maxsize=8)
def force_steps(scenario: str) -> tuple[str, tuple[str, ...]]:
    """LaTeX of the coordinate and of the derivation steps (once per scenario)."""
    Q, pos, force, q = force_model(scenario)  # noqa: N806
    qtex = sp.latex(q)
    return qtex, (
        rf"Q_{{{qtex}}} = \sum_i \mathbf F_i\cdot\frac{{\partial \mathbf r_i}}{{\partial {qtex}}}",
        rf"\mathbf r = \left({sp.latex(pos[0])},\ {sp.latex(pos[1])}\right), \qquad "
        rf"\frac{{\partial \mathbf r}}{{\partial {qtex}}} = "
        rf"\left({sp.latex(sp.diff(pos[0], q))},\ {sp.latex(sp.diff(pos[1], q))}\right)",
        rf"\mathbf F = \left({sp.latex(force[0])},\ {sp.latex(force[1])}\right) "
        rf"\quad\Rightarrow\quad Q_{{{qtex}}} = {sp.latex(Q)}",
    )


class _GeneralisedForce(FormulaGenerator):
    topic = EQUATIONS
    tags = ("generalised-force", "lagrange")
    difficulty = 3
    answer_symbol = "Q"
    rules = NumericRules(lower=None)
    scenarios: tuple[str, ...] = ()
    symbol_units = {"F_x": "N", "F_y": "N", "F": "N", "P": "N", "r": "m", "l": "m", "m": "kg",
                    "g": "m/s^2", "theta": "", "alpha": "", "s": "m"}
    ARGS = ("F_x", "F_y", "F", "P", "r", "l", "m", "g", "theta", "alpha")

    def structure(self, params: Mapping[str, ParamValue]) -> Hashable:
        return str(params["scenario"])

    def structures(self) -> tuple[Hashable, ...]:
        return self.scenarios

    def si_args(self, p: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        values = {"F_x": float(p["F1"]), "F_y": float(p["F2"]), "F": float(p["F1"]),
                  "P": float(p["F1"]), "r": float(p["length"]), "l": float(p["length"]),
                  "m": float(p["m"]), "g": G, "theta": _rad(p["angle"]),
                  "alpha": _rad(p["angle"])}
        return tuple(values[a] for a in args)

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        v = self.evaluate(p)
        scale = abs(float(p["F1"])) + abs(float(p["F2"])) + float(p["m"]) * G
        if str(p["scenario"]) in ("polar-theta", "pendulum"):
            scale *= float(p["length"])
        return abs(v["answer"]) >= 0.1 * scale and abs(v["answer"]) >= 0.05

    def candidates(
        self, params: Mapping[str, ParamValue], values: Mapping[str, float]
    ) -> list[NumericCandidate]:
        feedback = {"wrong-power": _JACOBIAN_FEEDBACK, "wrong-sign": _SIGN_FEEDBACK}
        return self._fill_feedback(params, [NumericCandidate(v, name[2:], feedback.get(name[2:], ""))
                for name, v in values.items() if name.startswith("d:")])

    with_figure = True

    def figure(self, params: Mapping[str, ParamValue]) -> Figure | None:
        """The pendulum and the incline are drawn; the polar-coordinate particle is not."""
        scenario = str(params["scenario"])
        if scenario == "pendulum":
            return figures.pendulum(float(params["length"]), float(params["angle"]),
                                    float(params["m"]))
        if scenario == "incline":
            return figures.incline(float(params["angle"]), float(params["m"]))
        return None

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        scenario = str(p["scenario"])
        qtex, steps = force_steps(scenario)
        w = Worked()
        for step in steps:
            w.eq(step)
        if scenario in ("pendulum", "incline"):
            w.text("The tension (or normal reaction) is a force of constraint: it is perpendicular "
                   "to the virtual displacement and does no virtual work, so it does not enter Q.")
        w.sub(f"Q_{{{qtex}}}", self._numbers(p), qty(v["answer"], self.answer_unit))
        return w

    def _numbers(self, p: Mapping[str, ParamValue]) -> str:
        scenario = str(p["scenario"])
        a = f"{float(p['angle']):g}^\\circ"
        f1, f2 = self.given(p, "F1"), self.given(p, "F2")
        length, mass = self.given(p, "length"), self.given(p, "m")
        if scenario == "polar-theta":
            return rf"{length}\left[-({f1})\sin {a} + ({f2})\cos {a}\right]"
        if scenario == "polar-r":
            return rf"({f1})\cos {a} + ({f2})\sin {a}"
        if scenario == "pendulum":
            return rf"({f1})({length})\cos {a} - ({mass})({G})({length})\sin {a}"
        return rf"({f1})\cos {a} - ({mass})({G})\sin {a}"


class GeneralisedForceAngular(_GeneralisedForce):
    id = "generalised-force.angular"
    aliases = ("generalised.generalised-force",)
    feedback = {
        'sin-cos-swap': 'In ∂r/∂θ (perpendicular to r) sin and cos were swapped.',
        'component-confusion': (
            'This is Q_r = F·∂r/∂r, the generalised force for r: the question asks for Q_θ.'),
        'component-dropped': (
            "This keeps only the horizontal force's term F l cos θ: gravity also does virtual work, −m g l sin θ."),
        'mass-for-weight': 'The mass m was used where the weight m g belongs.',
    }
    title = "Generalised force Q_θ = Σ F·∂r/∂θ (polar coordinates; pendulum with a horizontal force)"
    answer_unit = "N m"
    scenarios = ("polar-theta", "pendulum")
    params = (
        Param("scenario", choices=scenarios),
        Param("F1", "N", -20.0, 20.0, 1.0, symbol="F_1", description="F_x (polar) or horizontal F"),
        Param("F2", "N", -20.0, 20.0, 1.0, symbol="F_2", description="F_y (polar)"),
        Param("length", "m", 0.2, 3.0, 0.1, symbol="r", description="r (polar) or l (pendulum)"),
        Param("m", "kg", 0.1, 3.0, 0.1, symbol="m", description="bob mass (pendulum)"),
        Param("angle", "deg", 5.0, 85.0, 5.0, symbol="\\theta"),
    )

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        if str(p["scenario"]) == "pendulum" and float(p["F1"]) <= 0:
            return False
        return super().constraints_ok(p)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        Q, _, _, q = force_model(str(structure))
        if structure == "polar-theta":
            extra = {
                "d:wrong-power": Q / r,  # forgot the Jacobian factor r
                "d:sin-cos-swap": r * (-Fx * sp.cos(theta) + Fy * sp.sin(theta)),
                "d:wrong-sign": -Q,
                "d:component-confusion": force_model("polar-r")[0],  # Q_r instead
            }
        else:
            extra = {
                "d:sin-cos-swap": F * ell * sp.sin(theta) - m * g * ell * sp.cos(theta),
                "d:wrong-power": Q / ell,
                "d:wrong-sign": F * ell * sp.cos(theta) + m * g * ell * sp.sin(theta),
                "d:component-dropped": F * ell * sp.cos(theta),
                "d:mass-for-weight": F * ell * sp.cos(theta) - m * ell * sp.sin(theta),
            }
        return {"answer": Q, **extra}, self.ARGS

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        a = rf"\theta = {float(p['angle']):g}^\circ"
        if str(p["scenario"]) == "polar-theta":
            return (
                "A particle moves in the $xy$-plane; its generalised coordinates are the polar "
                r"coordinates $(r, \theta)$ with $x = r\cos\theta$, $y = r\sin\theta$. At the instant "
                f"when $r = {self.show(p, 'length')}$ and ${a}$ it is acted on by the force "
                rf"$\mathbf F = ({self.given(p, 'F1')}\,\hat{{\mathbf x}} + "
                rf"{self.given(p, 'F2')}\,\hat{{\mathbf y}})\ \mathrm{{N}}$. Find the generalised "
                r"force $Q_\theta = \mathbf F\cdot\partial\mathbf r/\partial\theta$."
            ).replace("+ -", "- ")
        return (
            f"A simple pendulum of length $l = {self.show(p, 'length')}$ carries a bob of mass "
            f"$m = {self.show(p, 'm')}$. Besides gravity, a constant horizontal force "
            f"$F = {self.show(p, 'F1')}$ acts on the bob (in the direction of increasing $x$, where "
            r"$x = l\sin\theta$ and $y = -l\cos\theta$). Find the generalised force $Q_\theta$ "
            rf"at ${a}$ ($g = {G}\ \mathrm{{m/s^{{2}}}}$)."
        )


class GeneralisedForceLinear(_GeneralisedForce):
    id = "generalised-force.linear"
    aliases = ("generalised.generalised-force-linear",)
    feedback = {
        'sin-cos-swap': (
            "In ∂r/∂q (the unit vector along the coordinate's direction) sin and cos were swapped."),
        'component-confusion': (
            'This is F·θ̂, the component perpendicular to r: Q_r = F·∂r/∂r is the component along r.'),
        'forgot-gravity-component': (
            'This uses the full weight m g: only its component m g sin α acts along the slope.'),
        'component-dropped': (
            'This keeps only one term: every applied force (both components, or the push and gravity) contributes to Q.'),
        'mass-for-weight': 'The mass m was used where the weight m g belongs.',
    }
    title = "Generalised force for a length coordinate (polar Q_r; block on an incline)"
    answer_unit = "N"
    scenarios = ("polar-r", "incline")
    params = (
        Param("scenario", choices=scenarios),
        Param("F1", "N", -20.0, 20.0, 1.0, symbol="F_1", description="F_x (polar) or push P"),
        Param("F2", "N", -20.0, 20.0, 1.0, symbol="F_2", description="F_y (polar)"),
        Param("length", "m", 0.2, 3.0, 0.1, symbol="r", description="r (polar)"),
        Param("m", "kg", 0.1, 3.0, 0.1, symbol="m", description="block mass (incline)"),
        Param("angle", "deg", 5.0, 85.0, 5.0, symbol="\\theta"),
    )

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        if str(p["scenario"]) == "incline" and float(p["F1"]) <= 0:
            return False
        return super().constraints_ok(p)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        Q, _, _, _ = force_model(str(structure))
        if structure == "polar-r":
            extra = {
                "d:sin-cos-swap": Fx * sp.sin(theta) + Fy * sp.cos(theta),
                "d:component-confusion": -Fx * sp.sin(theta) + Fy * sp.cos(theta),  # F_θ
                "d:wrong-sign": -Q,
                "d:component-dropped": Fx * sp.cos(theta),
            }
        else:
            extra = {
                "d:sin-cos-swap": P * sp.sin(alpha) - m * g * sp.cos(alpha),
                "d:forgot-gravity-component": P * sp.cos(alpha) - m * g,
                "d:wrong-sign": P * sp.cos(alpha) + m * g * sp.sin(alpha),
                "d:component-dropped": P * sp.cos(alpha),
                "d:mass-for-weight": P * sp.cos(alpha) - m * sp.sin(alpha),
            }
        return {"answer": Q, **extra}, self.ARGS

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        angle = f"{float(p['angle']):g}^\\circ"
        if str(p["scenario"]) == "polar-r":
            return (
                "A particle moves in the $xy$-plane; its generalised coordinates are the polar "
                r"coordinates $(r, \theta)$ with $x = r\cos\theta$, $y = r\sin\theta$. At the instant "
                rf"when $r = {self.show(p, 'length')}$ and $\theta = {angle}$ it is acted on by the "
                rf"force $\mathbf F = ({self.given(p, 'F1')}\,\hat{{\mathbf x}} + "
                rf"{self.given(p, 'F2')}\,\hat{{\mathbf y}})\ \mathrm{{N}}$. Find the generalised "
                r"force $Q_r = \mathbf F\cdot\partial\mathbf r/\partial r$."
            ).replace("+ -", "- ")
        return (
            rf"A block of mass $m = {self.show(p, 'm')}$ lies on a smooth plane inclined at "
            rf"$\alpha = {angle}$ to the horizontal. Its position is given by the distance $s$ "
            r"measured up the slope, $\mathbf r = (s\cos\alpha,\ s\sin\alpha)$. A horizontal force "
            f"$P = {self.show(p, 'F1')}$ pushes it towards the slope (along $+x$). Find the "
            rf"generalised force $Q_s$ ($g = {G}\ \mathrm{{m/s^{{2}}}}$)."
        )


# -- D'Alembert ------------------------------------------------------------------------------------

Particle = tuple[sp.Expr, tuple[sp.Expr, ...], tuple[sp.Expr, ...]]  # mass, r(x), applied force


def dalembert_acceleration(particles: Sequence[Particle], coord: sp.Symbol) -> sp.Expr:
    """ẍ from Σ (F_i − m_i r̈_i)·∂r_i/∂x = 0 for a system with one coordinate and linear r_i(x).

    Forces of constraint (tension, normal reactions) are left out: their virtual work is zero.
    """
    xdd = sp.Symbol("xddot", real=True)
    total: sp.Expr = sp.S.Zero
    for mass, pos, force in particles:
        jac = [sp.diff(c, coord) for c in pos]
        if any(sp.diff(j, coord) != 0 for j in jac):
            raise ValueError("dalembert_acceleration needs positions linear in the coordinate")
        total += sum(((f - mass * j * xdd) * j for f, j in zip(force, jac, strict=True)), sp.S.Zero)
    (solution,) = sp.solve(total, xdd)
    out: sp.Expr = sp.simplify(solution)
    return out


@lru_cache(maxsize=4)
def dalembert_model(scenario: str) -> sp.Expr:
    if scenario == "incline-hanging":  # block m1 on the slope α, m2 hanging; x: m2 descends
        parts: list[Particle] = [
            (m1, (x * sp.cos(alpha), x * sp.sin(alpha)), (sp.S.Zero, -m1 * g)),
            (m2, (sp.S.One, -x), (sp.S.Zero, -m2 * g)),
        ]
    else:  # "double-incline": m1 on α slides down, m2 on β is pulled up; apex at the origin
        parts = [
            (m1, (-(1 + x) * sp.cos(alpha), -(1 + x) * sp.sin(alpha)), (sp.S.Zero, -m1 * g)),
            (m2, ((1 - x) * sp.cos(beta), -(1 - x) * sp.sin(beta)), (sp.S.Zero, -m2 * g)),
        ]
    return dalembert_acceleration(parts, x)


class DAlembert(FormulaGenerator):
    id = "dalembert.inclines"
    aliases = ("generalised.dalembert",)
    feedback = {
        'sin-cos-swap': (
            "Along a slope at angle α the weight's component is m g sin α; m g cos α is balanced by the normal reaction."),
        'sum-for-difference': (
            'The two driving forces act against each other along the string: subtract them, do not add them.'),
        'forgot-gravity-component': (
            'A block on a slope is driven only by the component m g sin(angle) of its weight along the slope, not by the full m g.'),
    }
    title = "D'Alembert's principle: acceleration of blocks on smooth inclines joined by a string"
    topic = DALEMBERT
    tags = ("dalembert", "virtual-work", "incline")
    difficulty = 3
    answer_unit = "m/s^2"
    answer_symbol = "a"
    scenarios = ("incline-hanging", "double-incline")
    params = (
        Param("scenario", choices=scenarios),
        Param("m1", "kg", 0.5, 10.0, 0.5, symbol="m_1"),
        Param("m2", "kg", 0.5, 10.0, 0.5, symbol="m_2"),
        Param("alpha", "deg", 10.0, 80.0, 5.0, symbol="\\alpha"),
        Param("beta", "deg", 10.0, 80.0, 5.0, symbol="\\beta", description="second slope"),
    )
    symbol_units = {"m1": "kg", "m2": "kg", "g": "m/s^2", "alpha": "", "beta": ""}

    def structure(self, params: Mapping[str, ParamValue]) -> Hashable:
        return str(params["scenario"])

    def structures(self) -> tuple[Hashable, ...]:
        return self.scenarios

    def si_args(self, p: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        return (float(p["m1"]), float(p["m2"]), G, _rad(p["alpha"]), _rad(p["beta"]))

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        return self.evaluate(p)["answer"] >= 0.2

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        a = dalembert_model(str(structure))
        total = m1 + m2
        if structure == "incline-hanging":
            d = {
                "d:sin-cos-swap": g * (m2 - m1 * sp.cos(alpha)) / total,
                "d:sum-for-difference": g * (m2 + m1 * sp.sin(alpha)) / total,
                "d:forgot-gravity-component": g * (m2 - m1) / total,
                "d:one-mass-only": g * (m2 - m1 * sp.sin(alpha)) / m2,
            }
        else:
            d = {
                "d:sin-cos-swap": g * (m1 * sp.cos(alpha) - m2 * sp.cos(beta)) / total,
                "d:sum-for-difference": g * (m1 * sp.sin(alpha) + m2 * sp.sin(beta)) / total,
                "d:forgot-gravity-component": g * (m1 - m2) / total,
                "d:one-mass-only": g * (m1 * sp.sin(alpha) - m2 * sp.sin(beta)) / m1,
            }
        return {"answer": a, **d}, ("m1", "m2", "g", "alpha", "beta")

    def candidates(
        self, params: Mapping[str, ParamValue], values: Mapping[str, float]
    ) -> list[NumericCandidate]:
        fb = {"one-mass-only": "The reversed effective force −mᵢaᵢ acts on every mass: the "
              "inertia is (m₁ + m₂), not one mass."}
        return self._fill_feedback(params, [NumericCandidate(v, name[2:], fb.get(name[2:], ""))
                for name, v in values.items() if name.startswith("d:")])

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        tail = (" Using D'Alembert's principle, find the magnitude of the acceleration $a$ of the "
                rf"blocks ($g = {G}\ \mathrm{{m/s^{{2}}}}$)."
                " The string is light and inextensible and the pulley is light and frictionless.")
        if str(p["scenario"]) == "incline-hanging":
            return (
                f"A block of mass $m_1 = {self.show(p, 'm1')}$ rests on a smooth plane inclined at "
                rf"$\alpha = {float(p['alpha']):g}^\circ$. A string parallel to the slope runs over a "
                f"pulley at the top of the plane to a hanging mass $m_2 = {self.show(p, 'm2')}$, "
                "which descends." + tail
            )
        return (
            "Two smooth planes meet at a common apex, inclined at "
            rf"$\alpha = {float(p['alpha']):g}^\circ$ and $\beta = {float(p['beta']):g}^\circ$ to "
            f"the horizontal. A block of mass $m_1 = {self.show(p, 'm1')}$ on the first plane is "
            f"tied to a block of mass $m_2 = {self.show(p, 'm2')}$ on the second by a string over a "
            "pulley at the apex; $m_1$ slides down." + tail
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        w = Worked().eq(r"\sum_i \left(\mathbf F_i - m_i\ddot{\mathbf r}_i\right)\cdot\delta\mathbf r_i = 0")
        w.text("The tension and the normal reactions are forces of constraint and do no virtual "
               "work; only gravity and the reversed effective forces $-m_i\\ddot{\\mathbf r}_i$ "
               "remain. With one coordinate $x$ (the distance each block moves along the string):")
        m1s, m2s = self.given(p, "m1"), self.given(p, "m2")
        a_s, b_s = f"{float(p['alpha']):g}^\\circ", f"{float(p['beta']):g}^\\circ"
        if str(p["scenario"]) == "incline-hanging":
            w.eq(r"\left[m_2 g - m_2\ddot x\right]\delta x + \left[-m_1 g\sin\alpha - m_1\ddot x\right]"
                 r"\delta x = 0 \;\Rightarrow\; a = \frac{(m_2 - m_1\sin\alpha)\,g}{m_1 + m_2}")
            nums = rf"\frac{{({m2s} - {m1s}\sin {a_s})({G})}}{{{m1s} + {m2s}}}"
        else:
            w.eq(r"\left[m_1 g\sin\alpha - m_1\ddot x\right]\delta x + \left[-m_2 g\sin\beta - "
                 r"m_2\ddot x\right]\delta x = 0 \;\Rightarrow\; "
                 r"a = \frac{(m_1\sin\alpha - m_2\sin\beta)\,g}{m_1 + m_2}")
            nums = rf"\frac{{({m1s}\sin {a_s} - {m2s}\sin {b_s})({G})}}{{{m1s} + {m2s}}}"
        return w.sub("a", nums, qty(v["answer"], "m/s^2"))


# -- Lagrange's equation for a generated 1-dof system ---------------------------------------------

KINETIC = ("constant", "quadratic")  # T = ½ A q̇²  or  T = ½ (A + B q²) q̇²
POTENTIAL = ("harmonic", "quartic", "cubic", "cosine")
COORD_NAMES = ("q", "x", "s")
A_, B_, k_, c_ = sp.symbols("A B k c", positive=True)
COEFFS = ("A", "B", "k", "c")


def _coord(name: str) -> tuple[sp.Symbol, sp.Symbol, sp.Symbol]:
    return (sp.Symbol(name, real=True), sp.Symbol(name + "dot", real=True),
            sp.Symbol(name + "ddot", real=True))


def _tv(kinetic: str, potential: str, q: sp.Symbol, qd: sp.Symbol) -> tuple[sp.Expr, sp.Expr]:
    mass = A_ + B_ * q**2 if kinetic == "quadratic" else A_
    V = {"harmonic": k_ * q**2, "quartic": k_ * q**2 + c_ * q**4,  # noqa: N806
         "cubic": k_ * q**2 - c_ * q**3, "cosine": -k_ * sp.cos(q)}[potential]
    return sp.Rational(1, 2) * mass * qd**2, V


@lru_cache(maxsize=32)
def eom_structure(kinetic: str, potential: str, coord: str) -> dict[str, sp.Expr]:
    """:func:`eom_forms` for the coordinate named ``coord`` (derived once, with ``q``, then renamed)."""
    if coord == "q":
        return eom_forms(kinetic, potential)
    rename = dict(zip(_coord("q"), _coord(coord), strict=True))
    return {name: e.xreplace(rename) for name, e in eom_forms(kinetic, potential).items()}


@lru_cache(maxsize=16)
def eom_forms(kinetic: str, potential: str, coord: str = "q") -> dict[str, sp.Expr]:
    """Key (derived by LagrangianModel) and misconception equations ``expr = 0``.

    The coefficients A, B, k, c stay symbolic (positive): everything here, including the
    equivalence checks of the options, is done once per structure (kinetic type, potential
    type, coordinate name); a variant only substitutes its numbers when it is displayed.
    Each distractor differs from the key for every positive A, B, k, c (see the test that
    checks the whole parameter grid numerically).
    """
    q, qd, qa = _coord(coord)
    T, V = _tv(kinetic, potential, q, qd)  # noqa: N806
    d = LagrangianModel([coord], T=T, V=V).derivation
    key = sp.expand(d.equations[0].lhs - d.equations[0].rhs)
    mass = sp.diff(T, qd, 2)  # M(q)
    dv = sp.diff(V, q)
    dm = sp.diff(mass, q)
    half = sp.Rational(1, 2)
    out: dict[str, sp.Expr] = {
        "key": key,
        "sign-of-V-in-L": mass * qa + half * dm * qd**2 - dv,
        "dropped-dot": mass * qd + half * dm * qd**2 + dv,
        "missing-half": 2 * mass * qa + dm * qd**2 + dv,
    }
    if potential == "cosine":
        out["sin-cos-swap"] = mass * qa + half * dm * qd**2 - k_ * sp.cos(q)
    else:  # d/dq qⁿ taken as qⁿ⁻¹: the factor n dropped
        slip = sum((term.subs(q, 1) * q ** (sp.degree(term, q) - 1)
                    for term in sp.Add.make_args(sp.expand(V))), sp.S.Zero)
        out["power-rule-slip" if potential != "harmonic" else "missing-factor-2"] = (
            mass * qa + half * dm * qd**2 + slip)
    if kinetic == "quadratic":
        out["wrong-sign"] = mass * qa + 3 * half * dm * qd**2 + dv  # +∂T/∂q instead of −∂T/∂q
        out["derivative-on-wrong-term"] = mass * qa + dm * qd**2 + dv  # ∂T/∂q dropped
    return {name: sp.expand(e) for name, e in out.items()}


@lru_cache(maxsize=32)
def eom_pieces(kinetic: str, potential: str, coord: str) -> tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr]:
    """M(q), V(q), ∂L/∂q̇ and ∂L/∂q of a structure (for the stem and the worked solution)."""
    q, qd, _ = _coord(coord)
    T, V = _tv(kinetic, potential, q, qd)  # noqa: N806
    L = T - V  # noqa: N806
    return sp.diff(T, qd, 2), V, sp.diff(L, qd), sp.diff(L, q)


# -- fast display: decomposed once per structure, numbers filled in per variant ----------------

_Term = tuple[Any, str, int]  # compiled coefficient f(A, B, k, c), LaTeX of the q-part, order
_Group = tuple[str, tuple[_Term, ...]]  # LaTeX of the velocity/acceleration factor, terms


def _qpart(qpart: sp.Expr, q: sp.Symbol) -> tuple[str, int]:
    if qpart == 1:
        return "", 0
    if qpart == q:
        return sp.latex(q), 1
    if isinstance(qpart, sp.Pow) and qpart.base == q:
        return f"{sp.latex(q)}^{{{qpart.exp}}}", int(qpart.exp)
    if isinstance(qpart, sp.sin | sp.cos) and qpart.args[0] == q:
        return rf"\{type(qpart).__name__} {sp.latex(q)}", 100 + (type(qpart) is sp.cos)
    return str(sp.latex(qpart)), 200 + len(str(qpart))


@lru_cache(maxsize=512)
def _decompose(e: sp.Expr, coord: str) -> tuple[_Group, ...]:
    from quizgen.symbolic.mechanics import compile_expr

    q, qd, qa = _coord(coord)
    rest = sp.expand(e)
    groups: list[_Group] = []
    for var, tex in ((qa, rf"\ddot{{{coord}}}"), (qd**2, rf"\dot{{{coord}}}^{{2}}"),
                     (qd, rf"\dot{{{coord}}}"), (sp.S.One, "")):
        coef = rest if var == 1 else rest.coeff(var)
        if coef == 0:
            continue
        rest = sp.expand(rest - coef * var)
        terms: list[_Term] = []
        for term in sp.Add.make_args(sp.expand(coef)):
            number, qpart = term.as_independent(q, as_Add=False)
            qtex, order = _qpart(qpart, q)
            terms.append((compile_expr(number, COEFFS, backend="math"), qtex, order))
        groups.append((tex, tuple(sorted(terms, key=lambda t: t[2]))))
    return tuple(groups)


def _fraction_tex(value: float) -> tuple[str, str]:
    """(sign, magnitude) of a rational coefficient: ``("-", "3")``, ``("+", "\\tfrac{3}{2}")``."""
    fr = Fraction(value).limit_denominator(1000)
    sign = "-" if fr < 0 else "+"
    fr = abs(fr)
    return sign, (str(fr.numerator) if fr.denominator == 1
                  else rf"\tfrac{{{fr.numerator}}}{{{fr.denominator}}}")


def _poly_tex(terms: Sequence[tuple[float, str]]) -> str:
    out = ""
    for value, qtex in terms:
        sign, mag = _fraction_tex(value)
        body = qtex if (mag == "1" and qtex) else (f"{mag}{qtex}" if not qtex or qtex[0] != "\\"
                                                   else rf"{mag}\,{qtex}")
        out += f" {sign} {body}"
    out = out.strip()
    return out[2:] if out.startswith("+ ") else out


def render(e: sp.Expr, coord: str, numbers: Sequence[float]) -> str:
    """LaTeX of ``e`` with the coefficients' numbers: M(q) q̈ first, then q̇², q̇, then f(q)."""
    pieces: list[str] = []
    for var_tex, terms in _decompose(e, coord):
        merged: dict[str, tuple[float, int]] = {}
        for fn, qtex, order in terms:
            v, _ = merged.get(qtex, (0.0, order))
            merged[qtex] = (v + float(fn(*numbers)), order)
        vals = [(v, qtex) for qtex, (v, order) in sorted(merged.items(), key=lambda kv: kv[1][1])
                if abs(v) > 1e-12]
        if not vals:
            continue
        if not var_tex:
            pieces.append(_poly_tex(vals))
        elif len(vals) == 1:
            sign, mag = _fraction_tex(vals[0][0])
            qtex = vals[0][1]
            coef = ("" if mag == "1" else mag) + (rf"{qtex}\," if qtex else "")
            pieces.append(("-" if sign == "-" else "") + coef + var_tex)
        else:
            pieces.append(rf"\left({_poly_tex(vals)}\right){var_tex}")
    text = " + ".join(pieces) if pieces else "0"
    return text.replace("+ -", "- ").replace("-  ", "- ")


_EOM_FEEDBACK = {
    "power-rule-slip": "d/dq qⁿ = n qⁿ⁻¹: the factor n is missing from ∂V/∂q.",
    "missing-factor-2": "d/dq (k q²) = 2k q: the factor 2 is missing from ∂V/∂q.",
    "missing-half": "T = ½ M(q) q̇²: without the ½ the kinetic terms are doubled.",
    "wrong-sign": "Lagrange's equation is d/dt(∂L/∂q̇) − ∂L/∂q = 0, and ∂L/∂q contains +∂T/∂q; "
                  "its sign is wrong here.",
    "derivative-on-wrong-term": "When T depends on q, ∂L/∂q contains ∂T/∂q = ½ M′(q) q̇²; that "
                                "term was dropped.",
}


class LagrangianEquation(SymbolicChoiceGenerator):
    id = "lagrange.eom-one-dof"
    aliases = ("generalised.lagrangian-eom",)
    feedback = {
        'dropped-dot': (
            'd/dt(∂L/∂q̇) = d/dt(M(q) q̇) contains M(q) q̈: the acceleration was replaced by the velocity.'),
        'sign-of-V-in-L': (
            'The potential term has the wrong sign, as from L = T + V: with L = T − V it enters as +∂V/∂q.'),
        'sin-cos-swap': 'd/dq(−k cos q) = +k sin q: the derivative of cos was taken as cos.',
    }
    title = "Lagrange's equation of motion for a generated one-degree-of-freedom system (choose)"
    topic = EQUATIONS
    tags = ("lagrange", "equation-of-motion")
    difficulty = 3
    bloom = "apply"
    params = (
        Param("kinetic", choices=KINETIC),
        Param("potential", choices=POTENTIAL),
        Param("coord", choices=COORD_NAMES),
        Param("A", "", 1.0, 6.0, 1.0, symbol="A"),
        Param("B", "", 1.0, 5.0, 1.0, symbol="B"),
        Param("k", "", 1.0, 9.0, 1.0, symbol="k"),
        Param("c", "", 1.0, 5.0, 1.0, symbol="c"),
    )

    @staticmethod
    def numbers(p: Mapping[str, ParamValue]) -> tuple[float, ...]:
        return tuple(float(p[n]) for n in COEFFS)

    def equation_variables(self, params: Mapping[str, ParamValue]) -> tuple[str, ...] | None:
        q = str(params["coord"])
        return (q, q + "dot", q + "ddot")

    def choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        """Options shown with the variant's numbers; ``expr`` is the structure-level equation."""
        coord = str(params["coord"])
        forms = eom_structure(str(params["kinetic"]), str(params["potential"]), coord)
        nums = self.numbers(params)
        key = SymbolicCandidate(render(forms["key"], coord, nums) + " = 0", forms["key"])
        cands = [SymbolicCandidate(render(e, coord, nums) + " = 0", e, name,
                                   _EOM_FEEDBACK.get(name, ""))
                 for name, e in forms.items() if name != "key"]
        return key, cands

    def _tv_tex(self, p: Mapping[str, ParamValue]) -> tuple[str, str]:
        coord = str(p["coord"])
        mass, V, _, _ = eom_pieces(str(p["kinetic"]), str(p["potential"]), coord)  # noqa: N806
        nums = self.numbers(p)
        mtex = render(mass, coord, nums)
        qdt = rf"\dot{{{coord}}}"
        if mass.is_number or str(p["kinetic"]) == "constant":  # ½A folded: q̇², 3/2 q̇², 2 q̇²
            half_a = render(mass / 2, coord, nums)
            t_tex = f"{qdt}^{{2}}" if half_a == "1" else f"{half_a}\\,{qdt}^{{2}}"
        else:
            t_tex = rf"\tfrac12\left({mtex}\right){qdt}^{{2}}"
        return t_tex, render(V, coord, nums)

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        t_tex, v_tex = self._tv_tex(params)
        q = params["coord"]
        return (f"A conservative system with one degree of freedom, generalised coordinate ${q}$, "
                f"has kinetic energy $T = {t_tex}$ and potential energy $V = {v_tex}$ (all "
                "quantities in SI units). Which is its Lagrange equation of motion?")

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        coord = str(params["coord"])
        _, _, dl_dqd, dl_dq = eom_pieces(str(params["kinetic"]), str(params["potential"]), coord)
        nums = self.numbers(params)
        t_tex, v_tex = self._tv_tex(params)
        key, _ = self.choices(params)
        return (
            Worked()
            .eq(rf"L = T - V = {t_tex} - \left({v_tex}\right)")
            .eq(rf"\frac{{\partial L}}{{\partial \dot{{{coord}}}}} = {render(dl_dqd, coord, nums)}, "
                rf"\qquad \frac{{\partial L}}{{\partial {coord}}} = {render(dl_dq, coord, nums)}")
            .eq(rf"\frac{{d}}{{dt}}\frac{{\partial L}}{{\partial \dot{{{coord}}}}} - "
                rf"\frac{{\partial L}}{{\partial {coord}}} = 0 \quad\Rightarrow\quad {key.tex}")
        )


GENERATORS = (GeneralisedForceAngular, GeneralisedForceLinear, DAlembert, LagrangianEquation)

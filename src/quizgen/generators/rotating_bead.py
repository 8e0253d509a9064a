"""Bead on a straight wire rotating with constant ω: a rheonomous (time-dependent) holonomic
constraint. Radial equation (choose), r(t) = r₀ cosh ωt, the equilibrium on a wire inclined
to the rotation axis, and the classification of the constraint."""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping
from functools import lru_cache
from typing import Any

import sympy as sp

from quizgen.generators.base import STANDARD_GRAVITY, Param, ParamValue
from quizgen.generators.kit import ConceptChoiceGenerator, FormulaGenerator, SymbolicChoiceGenerator
from quizgen.generators.options import NumericCandidate, SymbolicCandidate, TextCandidate
from quizgen.generators.solution import Worked, num, qty
from quizgen.symbolic.mechanics import Derivation, LagrangianModel

EQUATIONS = "classical-mechanics/lagrange/equations"
CLASSIFY = "classical-mechanics/constraints/classification"
G = STANDARD_GRAVITY  # the g the stems print and the answers use (Generator.constants)
SCENARIOS = ("horizontal", "vertical", "inclined")

m, omega, g, alpha, r0, tau = sp.symbols("m omega g alpha r0 tau", positive=True)
t = sp.Symbol("t", real=True)
r, rd, ra = sp.symbols("r rdot rddot", real=True)


@lru_cache(maxsize=4)
def bead_model(scenario: str) -> tuple[LagrangianModel, Derivation]:
    """T and V of the bead in the rotating frame's coordinate r (distance along the wire).

    * horizontal: wire turning in a horizontal plane about a vertical axis through one end;
    * vertical: wire turning in a vertical plane about a horizontal axis, at angle ωt from
      the horizontal (gravity depends explicitly on t);
    * inclined: wire at a fixed angle α to the vertical axis about which it turns (a cone).
    """
    half = sp.Rational(1, 2)
    if scenario == "horizontal":
        T, V = half * m * (rd**2 + omega**2 * r**2), sp.S.Zero
    elif scenario == "vertical":
        T, V = half * m * (rd**2 + omega**2 * r**2), m * g * r * sp.sin(omega * t)
    elif scenario == "inclined":
        T, V = half * m * (rd**2 + omega**2 * r**2 * sp.sin(alpha) ** 2), m * g * r * sp.cos(alpha)
    else:  # pragma: no cover - closed set
        raise ValueError(scenario)
    model = LagrangianModel(["r"], T=T, V=V)
    return model, model.derivation


_EQ_FEEDBACK = {
    "wrong-sign": "The centrifugal term pushes the bead outwards: r̈ = +ω²r…, it is not a "
                  "restoring (oscillator) term.",
    "rheonomous-scleronomous-swap": "The wire turns: ∂r/∂t ≠ 0 and T contains ½mω²r². Treating "
                                    "the constraint as fixed loses the ω² term.",
}


class RadialEquation(SymbolicChoiceGenerator):
    id = "rotating-bead.radial-equation"
    aliases = ("rotating_bead.radial-equation",)
    title = "Bead on a rotating wire: the radial equation of motion (choose)"
    topic = EQUATIONS
    tags = ("rotating-wire", "rheonomous", "lagrange", "equation-of-motion")
    difficulty = 3
    params = (Param("scenario", choices=SCENARIOS),)

    def equation_variables(self, params: Mapping[str, ParamValue]) -> tuple[str, ...] | None:
        return ("r", "rdot", "rddot", "t")

    def option_feedback(self, params: Mapping[str, ParamValue]) -> Mapping[str, str]:
        sc = str(params["scenario"])
        out = {
            "dropped-dot": "Lagrange's equation gives the acceleration r̈; ṙ is a velocity.",
            "sign-of-V-in-L": "The gravity term has the wrong sign, as from L = T + V: with "
                              "L = T − V, ∂L/∂r contains −∂V/∂r.",
        }
        if sc == "vertical":
            out["sin-cos-swap"] = ("The wire makes the angle ωt with the horizontal, so the bead's "
                                   "height is r sin ωt and gravity's term is g sin ωt, not g cos ωt.")
        else:
            out["sin-cos-swap"] = ("With α measured from the vertical axis, gravity's component "
                                   "along the wire is g cos α and the distance from the axis "
                                   "r sin α: sin and cos were swapped.")
        out["wrong-power"] = ("The bead's distance from the axis is r sin α, so the centrifugal "
                              "term is ω² r sin²α: sin α must be squared." if sc == "inclined"
                              else "The centrifugal term is ω² r: ω must be squared.")
        return out

    def choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        key, cands = cached_choices(type(self), tuple(sorted(params.items())))
        return key, list(cands)

    def make_choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        sc = str(params["scenario"])
        _, d = bead_model(sc)
        key = d.equations[0].lhs - d.equations[0].rhs

        def c(tex: str, e: sp.Expr, name: str) -> SymbolicCandidate:
            return SymbolicCandidate(tex + " = 0", e, name, _EQ_FEEDBACK.get(name, ""))

        w2r = omega**2 * r
        if sc == "horizontal":
            return c(r"\ddot r - \omega^{2} r", key, ""), [
                c(r"\ddot r + \omega^{2} r", ra + w2r, "wrong-sign"),
                c(r"\ddot r", ra, "rheonomous-scleronomous-swap"),
                c(r"\dot r - \omega^{2} r", rd - w2r, "dropped-dot"),
                c(r"\ddot r - \omega r", ra - omega * r, "wrong-power"),
            ]
        if sc == "vertical":
            gs = g * sp.sin(omega * t)
            return c(r"\ddot r - \omega^{2} r + g\sin\omega t", key, ""), [
                c(r"\ddot r - \omega^{2} r - g\sin\omega t", ra - w2r - gs, "sign-of-V-in-L"),
                c(r"\ddot r + \omega^{2} r + g\sin\omega t", ra + w2r + gs, "wrong-sign"),
                c(r"\ddot r - \omega^{2} r + g\cos\omega t", ra - w2r + g * sp.cos(omega * t),
                  "sin-cos-swap"),
                c(r"\ddot r + g\sin\omega t", ra + gs, "rheonomous-scleronomous-swap"),
            ]
        s2 = sp.sin(alpha) ** 2
        return c(r"\ddot r - \omega^{2} r\sin^{2}\alpha + g\cos\alpha", key, ""), [
            c(r"\ddot r - \omega^{2} r\cos^{2}\alpha + g\sin\alpha",
              ra - w2r * sp.cos(alpha) ** 2 + g * sp.sin(alpha), "sin-cos-swap"),
            c(r"\ddot r - \omega^{2} r\sin^{2}\alpha - g\cos\alpha",
              ra - w2r * s2 - g * sp.cos(alpha), "sign-of-V-in-L"),
            c(r"\ddot r + \omega^{2} r\sin^{2}\alpha + g\cos\alpha",
              ra + w2r * s2 + g * sp.cos(alpha), "wrong-sign"),
            c(r"\ddot r - \omega^{2} r\sin\alpha + g\cos\alpha",
              ra - w2r * sp.sin(alpha) + g * sp.cos(alpha), "wrong-power"),
        ]

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        sc = str(params["scenario"])
        where = {
            "horizontal": "a straight smooth wire that turns in a horizontal plane with constant "
                          r"angular velocity $\omega$ about a vertical axis through one end",
            "vertical": "a straight smooth wire that turns in a vertical plane with constant "
                        r"angular velocity $\omega$ about a horizontal axis through one end, so "
                        r"that it makes the angle $\omega t$ with the horizontal at time $t$",
            "inclined": r"a straight smooth wire fixed at the angle $\alpha$ to a vertical axis "
                        r"through its lower end, the wire turning about that axis with constant "
                        r"angular velocity $\omega$",
        }[sc]
        grav = "" if sc == "horizontal" else " under gravity $g$"
        return (f"A bead of mass $m$ slides{grav} on {where}. With $r$ the bead's distance along "
                "the wire from the axis end, which is the Lagrange equation for $r$?")

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        sc = str(params["scenario"])
        key, _ = self.choices(params)
        w = Worked().text(
            "The constraint (the bead stays on the wire, whose direction turns as $\\omega t$) "
            "contains the time explicitly: it is holonomic and **rheonomous**. The bead's "
            "velocity has a component $\\dot r$ along the wire and one perpendicular to it from "
            "the rotation."
        )
        if sc == "inclined":
            w.eq(r"T = \tfrac12 m\left(\dot r^{2} + \omega^{2} r^{2}\sin^{2}\alpha\right), \qquad "
                 r"V = m g r\cos\alpha")
        else:
            w.eq(r"T = \tfrac12 m\left(\dot r^{2} + \omega^{2} r^{2}\right), \qquad "
                 + (r"V = 0" if sc == "horizontal" else r"V = m g r\sin\omega t"))
        return w.eq(r"\frac{d}{dt}\frac{\partial L}{\partial \dot r} - \frac{\partial L}{\partial r}"
                    r" = 0 \quad\Rightarrow\quad " + key.tex)


class BeadPosition(FormulaGenerator):
    id = "rotating-bead.position"
    aliases = ("rotating_bead.position",)
    feedback = {
        'unit-prefix-slip': (
            'r₀ is given in centimetres: this is r in cm; convert r₀ to metres (1 cm = 0.01 m).'),
    }
    title = "Bead released on a horizontal rotating wire: r(t) = r₀ cosh ωt"
    topic = EQUATIONS
    tags = ("rotating-wire", "rheonomous", "lagrange")
    difficulty = 3
    answer_unit = "m"
    answer_symbol = "r"
    params = (
        Param("r0", "cm", 5.0, 50.0, 1.0, symbol="r_0"),
        Param("omega", "rad/s", 0.5, 5.0, 0.1, symbol="\\omega"),
        Param("t", "s", 0.1, 2.0, 0.1, symbol="t"),
    )
    symbol_units = {"r0": "m", "omega": "1/s", "tau": "s"}

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        x = float(p["omega"]) * float(p["t"])
        return 0.3 <= x <= 3.0

    def si_args(self, p: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        return (float(p["r0"]) / 100, float(p["omega"]), float(p["t"]))

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        _, d = bead_model("horizontal")
        rf = sp.Function("r")
        ode = sp.Eq(rf(tau).diff(tau, 2), d.accelerations["r"].subs(r, rf(tau)))
        sol = sp.dsolve(ode, rf(tau), ics={rf(0): r0, rf(tau).diff(tau).subs(tau, 0): 0})
        answer = sp.simplify(sol.rhs.rewrite(sp.cosh))
        wt = omega * tau
        return {
            "answer": answer,
            "d:wrong-sign": r0 * sp.cos(wt),
            "d:sin-cos-swap": r0 * sp.sinh(wt),
            "d:rheonomous-scleronomous-swap": r0 + 0 * tau,
            "d:unit-prefix-slip": 100 * answer,
            "d:missing-half": r0 * sp.exp(wt),
        }, ("r0", "omega", "tau")

    def candidates(
        self, params: Mapping[str, ParamValue], values: Mapping[str, float]
    ) -> list[NumericCandidate]:
        fb = {
            "wrong-sign": "r̈ = +ω²r has growing (hyperbolic) solutions; cos ωt would solve r̈ = −ω²r.",
            "sin-cos-swap": "ṙ(0) = 0 selects cosh ωt; r₀ sinh ωt starts at r = 0.",
            "rheonomous-scleronomous-swap": _EQ_FEEDBACK["rheonomous-scleronomous-swap"],
            "missing-half": "cosh ωt = ½(e^{ωt} + e^{−ωt}): the ½ and the decaying exponential are "
                            "missing.",
        }
        return self._fill_feedback(params, [NumericCandidate(v, name[2:], fb.get(name[2:], ""))
                for name, v in values.items() if name.startswith("d:")])

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return (
            "A straight smooth wire turns in a horizontal plane about a vertical axis through one "
            rf"end with constant angular velocity $\omega = {self.show(p, 'omega')}$. A bead is "
            f"released on the wire at rest relative to it, at $r_0 = {self.show(p, 'r0')}$ from "
            "the axis. How far from the axis is the bead (in metres) at "
            f"$t = {self.show(p, 't')}$?"
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        wt = float(p["omega"]) * float(p["t"])
        return (
            Worked()
            .eq(r"L = \tfrac12 m\left(\dot r^{2} + \omega^{2} r^{2}\right) \quad\Rightarrow\quad "
                r"\ddot r = \omega^{2} r")
            .eq(r"r(t) = A e^{\omega t} + B e^{-\omega t}, \quad r(0) = r_0,\ \dot r(0) = 0 "
                r"\quad\Rightarrow\quad r(t) = r_0\cosh\omega t")
            .sub("r", rf"{num(float(p['r0']) / 100, 3)}\,\mathrm{{m}}\times\cosh({num(wt, 3)})",
                 qty(v["answer"], "m"))
            .text("The wire's rotation is a rheonomous constraint: the normal force of the wire "
                  "does work on the bead, so its energy is not conserved, although "
                  "$h = \\tfrac12 m(\\dot r^2 - \\omega^2 r^2)$ is.")
        )


class BeadEquilibrium(FormulaGenerator):
    id = "rotating-bead.equilibrium"
    aliases = ("rotating_bead.equilibrium",)
    feedback = {
        'sin-cos-swap': (
            "With α measured from the vertical axis, gravity's component along the wire is g cos α and the distance from the axis r sin α: sin and cos were swapped."),
        'wrong-power': (
            'The distance from the axis is r sin α, so the centripetal term is ω² r sin²α: sin α must be squared.'),
        'forgot-gravity-component': (
            'Only the component g cos α of gravity acts along the wire, not the full g.'),
        'inverted-ratio': (
            'This is g cos α/ω²: the distance from the axis is r sin α, so the centripetal term is ω² r sin²α.'),
    }
    title = "Bead on a wire inclined to a rotating vertical axis: equilibrium distance"
    topic = EQUATIONS
    tags = ("rotating-wire", "rheonomous", "equilibrium")
    difficulty = 3
    answer_unit = "m"
    answer_symbol = "r_0"
    params = (
        Param("alpha", "deg", 20.0, 70.0, 5.0, symbol="\\alpha"),
        Param("omega", "rad/s", 2.0, 15.0, 0.5, symbol="\\omega"),
    )
    symbol_units = {"g": "m/s^2", "omega": "1/s", "alpha": ""}

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        a, w = math.radians(float(p["alpha"])), float(p["omega"])
        r_eq = G * math.cos(a) / (w * math.sin(a)) ** 2
        return 0.02 <= r_eq <= 3.0

    def si_args(self, p: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        return (G, float(p["omega"]), math.radians(float(p["alpha"])))

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        model, d = bead_model("inclined")
        (answer,) = sp.solve(sp.Eq(d.accelerations["r"], 0), r)
        omega2 = -sp.diff(d.accelerations["r"], r)  # < 0: unstable
        return {
            "answer": answer,
            "omega2": omega2,
            "d:sin-cos-swap": g * sp.sin(alpha) / (omega * sp.cos(alpha)) ** 2,
            "d:wrong-power": g * sp.cos(alpha) / (omega**2 * sp.sin(alpha)),
            "d:forgot-gravity-component": g / (omega * sp.sin(alpha)) ** 2,
            "d:inverted-ratio": g * sp.cos(alpha) / omega**2,
        }, ("g", "omega", "alpha")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return (
            "A straight smooth wire makes the fixed angle "
            rf"$\alpha = {float(p['alpha']):g}^\circ$ with a vertical axis through its lower end "
            rf"and turns about that axis with constant angular velocity $\omega = {self.show(p, 'omega')}$. "
            "At what distance $r_0$ along the wire from the lower end can a bead stay at rest "
            rf"relative to the wire ($g = {G}\ \mathrm{{m/s^{{2}}}}$)?"
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        a = f"{float(p['alpha']):g}^\\circ"
        w = float(p["omega"])
        return (
            Worked()
            .eq(r"L = \tfrac12 m\left(\dot r^{2} + \omega^{2} r^{2}\sin^{2}\alpha\right) - m g r\cos\alpha"
                r"\quad\Rightarrow\quad \ddot r = \omega^{2}\sin^{2}\alpha\, r - g\cos\alpha")
            .eq(r"\ddot r = 0 \quad\Rightarrow\quad r_0 = \frac{g\cos\alpha}{\omega^{2}\sin^{2}\alpha}")
            .sub("r_0", rf"\frac{{{G}\cos {a}}}{{({num(w, 3)})^{{2}}\sin^{{2}} {a}}}",
                 qty(v["answer"], "m"))
            .text("A displacement from $r_0$ grows ($\\ddot r \\propto +(r - r_0)$): the equilibrium "
                  "is unstable.")
        )


_HR, _HS = "Holonomic and rheonomous", "Holonomic and scleronomous"
_NR, _NS = "Non-holonomic and rheonomous", "Non-holonomic and scleronomous"


class BeadConstraintClass(ConceptChoiceGenerator):
    id = "rotating-bead.constraint-class"
    aliases = ("rotating_bead.constraint-class",)
    title = "Bead on a (rotating or fixed) wire: classify the constraint"
    topic = CLASSIFY
    tags = ("constraints", "rheonomous", "rotating-wire")
    params = (
        Param("scenario", choices=("horizontal", "inclined")),
        Param("motion", choices=("rotating", "fixed")),
    )

    def _equation(self, p: Mapping[str, ParamValue]) -> str:
        ang = r"\omega t" if p["motion"] == "rotating" else r"\varphi_0"
        if p["scenario"] == "horizontal":
            return rf"y\cos {ang} - x\sin {ang} = 0,\quad z = 0"
        return (rf"y\cos {ang} - x\sin {ang} = 0,\quad "
                r"z\tan\alpha = \sqrt{x^{2} + y^{2}}")

    def choices(self, params: Mapping[str, ParamValue]) -> tuple[str, list[TextCandidate]]:
        from quizgen.generators.constraints import classification_feedback

        rotating = params["motion"] == "rotating"
        time_fb, holo_fb = classification_feedback(True, rotating)
        if rotating:
            time_fb += " The wire's direction ωt changes with time."
        both = f"Both halves are wrong. {holo_fb} {time_fb}"
        if rotating:
            return _HR, [TextCandidate(_HS, "rheonomous-scleronomous-swap", time_fb),
                         TextCandidate(_NR, "holonomy-misjudged", holo_fb),
                         TextCandidate(_NS, "holonomic-vs-scleronomous", both)]
        return _HS, [TextCandidate(_HR, "rheonomous-scleronomous-swap", time_fb),
                     TextCandidate(_NS, "holonomy-misjudged", holo_fb),
                     TextCandidate(_NR, "holonomic-vs-scleronomous", both)]

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        if params["motion"] == "rotating":
            how = r"turns about the $z$-axis with constant angular velocity $\omega$"
        else:
            how = r"is held fixed at the azimuth $\varphi_0$"
        shape = ("lies in the horizontal $xy$-plane" if params["scenario"] == "horizontal"
                 else r"makes the fixed angle $\alpha$ with the vertical $z$-axis")
        return (f"A bead slides on a straight wire through the origin that {shape} and {how}. "
                f"The bead's coordinates satisfy ${self._equation(params)}$. This constraint is")

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        key, _ = self.choices(params)
        time = ("contains the time $t$ explicitly (through $\\omega t$), so it is **rheonomous**"
                if params["motion"] == "rotating"
                else "does not contain the time, so it is **scleronomous**")
        return (
            Worked()
            .eq(self._equation(params))
            .text("The constraint is a set of equations $f(x, y, z, t) = 0$ between the coordinates "
                  f"(no inequality, no non-integrable velocity relation): it is **holonomic**. It {time}.")
            .text(f"**Answer:** {key.lower()}.")
        )


@lru_cache(maxsize=256)
def cached_choices(
    cls: type[SymbolicChoiceGenerator], items: tuple[tuple[str, ParamValue], ...]
) -> tuple[SymbolicCandidate, tuple[SymbolicCandidate, ...]]:
    """Options of a structure, built once: these families' options depend only on the structure."""
    key, cands = cls().make_choices(dict(items))  # type: ignore[attr-defined]
    return key, tuple(cands)


GENERATORS = (RadialEquation, BeadPosition, BeadEquilibrium, BeadConstraintClass)

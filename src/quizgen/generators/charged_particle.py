"""Charged particle in uniform fields: the seed's Case II, a velocity-dependent (generalised)
potential U = qφ − q v·A with L = T − U. Lagrangian (choose), equation of motion (choose),
cyclotron angular frequency ω = |q|B/m (numeric, SI)."""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from functools import lru_cache
from typing import Any

import sympy as sp

from quizgen.generators.base import Param, ParamValue
from quizgen.generators.kit import FormulaGenerator, SymbolicChoiceGenerator
from quizgen.generators.options import NumericCandidate, SymbolicCandidate
from quizgen.generators.solution import Worked, num, qty
from quizgen.symbolic.mechanics import Derivation, LagrangianModel

TOPIC = "classical-mechanics/lagrange/equations"
GAUGES = ("symmetric", "landau-x", "landau-y")
E_FIELDS = ("none", "x", "y")

m, qc, B, E = sp.symbols("m q B E", positive=True)
x, y, z, xd, yd, zd = sp.symbols("x y z xdot ydot zdot", real=True)
xa, ya, za = sp.symbols("xddot yddot zddot", real=True)
VARIABLES = ("x", "y", "z", "xdot", "ydot", "zdot", "xddot", "yddot", "zddot")

#: A = (A_x, A_y, A_z) for B = B ẑ, and its LaTeX.
_A: dict[str, tuple[tuple[sp.Expr, sp.Expr, sp.Expr], str]] = {
    "symmetric": ((-B * y / 2, B * x / 2, sp.S.Zero),
                  r"\mathbf A = \tfrac12\,\mathbf B\times\mathbf r = \tfrac{B}{2}(-y,\ x,\ 0)"),
    "landau-x": ((-B * y, sp.S.Zero, sp.S.Zero), r"\mathbf A = (-B y,\ 0,\ 0)"),
    "landau-y": ((sp.S.Zero, B * x, sp.S.Zero), r"\mathbf A = (0,\ B x,\ 0)"),
}
#: q v·A and its LaTeX (as a signed term).
_VA_TEX = {"symmetric": r"+ \tfrac{qB}{2}\left(x\dot y - y\dot x\right)",
           "landau-x": r"- qB\,y\dot x", "landau-y": r"+ qB\,x\dot y"}
_RA_TEX = {"landau-x": r"- qB\,xy", "landau-y": r"+ qB\,xy"}  # q r·A (the dropped-dot error)


def _phi(efield: str) -> sp.Expr:
    """φ for E = E x̂ (φ = −E x) or E ŷ (φ = −E y)."""
    return {"none": sp.S.Zero, "x": -E * x, "y": -E * y}[efield]


def _e_tex(efield: str, sign: str = "+") -> str:
    return "" if efield == "none" else rf" {sign} qE\,{efield}"


def _t_expr() -> sp.Expr:
    return m * (xd**2 + yd**2 + zd**2) / 2


_T_TEX = r"\tfrac12 m\left(\dot x^{2} + \dot y^{2} + \dot z^{2}\right)"


def potential(gauge: str, efield: str) -> sp.Expr:
    """The generalised potential U = qφ − q v·A."""
    A = _A[gauge][0]  # noqa: N806
    return qc * _phi(efield) - qc * (xd * A[0] + yd * A[1] + zd * A[2])


@lru_cache(maxsize=16)
def charged_model(gauge: str, efield: str) -> Derivation:
    """L = T − U for B = B ẑ in the given gauge, derived once per (gauge, field) structure."""
    return LagrangianModel(["x", "y", "z"], T=_t_expr(), V=sp.S.Zero, U=potential(gauge, efield)).derivation


def _fields_text(gauge: str, efield: str) -> str:
    e = "" if efield == "none" else rf" and a uniform electric field $\mathbf E = E\,\hat{{\mathbf {efield}}}$ (potential $\phi = -E{efield}$)"
    return (r"a uniform magnetic field $\mathbf B = B\,\hat{\mathbf z}$, described by the vector "
            f"potential ${_A[gauge][1]}${e}")


def _seed_point() -> str:
    return ("The magnetic force is velocity-dependent, so it has no ordinary potential V(r); it "
            "comes from the *generalised potential* $U = q\\phi - q\\,\\mathbf v\\cdot\\mathbf A$ with "
            "$Q_j = -\\partial U/\\partial q_j + \\frac{d}{dt}\\,\\partial U/\\partial \\dot q_j$ "
            "(Case II), and $L = T - U$. The magnetic force $q\\,\\mathbf v\\times\\mathbf B$ is "
            "perpendicular to $\\mathbf v$ and does no work.")


def force_tex(rhs: sp.Expr) -> str:
    """LaTeX of a force that is a combination of qE and qB times a coordinate or velocity."""
    rhs = sp.expand(rhs)
    names = {xd: r"\dot x", yd: r"\dot y", zd: r"\dot z", x: "x", y: "y", z: "z"}
    parts: list[tuple[sp.Expr, str]] = [(rhs.coeff(qc * E), "qE")]
    rest = sp.expand(rhs - parts[0][0] * qc * E)
    for v, tex in names.items():
        c = rest.coeff(qc * B * v)
        parts.append((c, "qB" + tex))
        rest = sp.expand(rest - c * qc * B * v)
    if rest != 0:  # pragma: no cover - every force here is such a combination
        raise ValueError(f"cannot render the force {rhs}")
    out = ""
    for c, tex in parts:
        if c == 0:
            continue
        sign = "-" if c < 0 else "+"
        mag = abs(c)
        if mag == 1:
            body = tex
        elif isinstance(mag, sp.Rational) and mag.q != 1:
            body = rf"\tfrac{{{mag.p}}}{{{mag.q}}}{tex}"
        else:
            body = f"{sp.latex(mag)}{tex}"
        out += f" {sign} {body}"
    out = out.strip()
    if not out:
        return "0"
    return out[2:] if out.startswith("+ ") else out


class ChargedLagrangian(SymbolicChoiceGenerator):
    id = "charged-particle.lagrangian"
    aliases = ("charged_particle.lagrangian",)
    feedback = {
        'missing-half': 'The kinetic energy is ½ m v²: the ½ is missing.',
    }
    title = "Lagrangian of a charged particle with a velocity-dependent potential (choose)"
    topic = TOPIC
    tags = ("velocity-dependent-potential", "lagrangian", "lorentz-force")
    difficulty = 3
    params = (Param("gauge", choices=GAUGES), Param("efield", choices=E_FIELDS))

    def choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        key, cands = cached_choices(type(self), tuple(sorted(params.items())))
        return key, list(cands)

    def make_choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        gauge, ef = str(params["gauge"]), str(params["efield"])
        d = charged_model(gauge, ef)
        A = _A[gauge][0]  # noqa: N806
        T = _t_expr()  # noqa: N806
        qphi = qc * _phi(ef)
        qva = qc * (xd * A[0] + yd * A[1] + zd * A[2])
        qra = qc * (x * A[0] + y * A[1] + z * A[2])
        va, e_p, e_m = _VA_TEX[gauge], _e_tex(ef, "+"), _e_tex(ef, "-")
        flipped = ("- " if va.startswith("+") else "+ ") + va[2:]  # flip the leading sign only

        def c(tex: str, e: sp.Expr, name: str, fb: str = "") -> SymbolicCandidate:
            return SymbolicCandidate("L = " + tex, e, name, fb)

        key = c(f"{_T_TEX}{e_p} {va}", d.lagrangian, "")
        cands = [
            c(f"{_T_TEX}{e_m} {flipped}", T + qphi - qva, "sign-of-V-in-L",
              "L = T − U, not T + U: both the qφ and the −q v·A terms change sign."),
            c(f"{_T_TEX}{e_p} {flipped}", T - qphi - qva, "wrong-sign",
              "U = qφ − q v·A, so L = T − qφ + q v·A: the magnetic term enters with +q v·A."),
        ]
        if gauge == "symmetric":  # q r·A vanishes here; the common slip is the ½ of A = ½ B × r
            cands.append(c(rf"{_T_TEX}{e_p} + qB\left(x\dot y - y\dot x\right)", T - qphi + 2 * qva,
                           "missing-half", "A = ½ B × r: the factor ½ of the symmetric gauge is "
                           "missing."))
        else:
            cands.append(c(f"{_T_TEX}{e_p} {_RA_TEX[gauge]}", T - qphi + qra, "dropped-dot",
                           "The potential contains the velocity: −q v·A, not −q r·A."))
        cands.append(c(rf"m\left(\dot x^{{2}} + \dot y^{{2}} + \dot z^{{2}}\right){e_p} {va}",
                       2 * T - qphi + qva, "missing-half"))
        return key, cands

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        return (f"A particle of mass $m$ and charge $q$ moves in {_fields_text(str(params['gauge']), str(params['efield']))}. "
                r"With the generalised potential $U = q\phi - q\,\mathbf v\cdot\mathbf A$, its "
                "Lagrangian in Cartesian coordinates is")

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        gauge, ef = str(params["gauge"]), str(params["efield"])
        key, _ = self.choices(params)
        return (
            Worked()
            .text(_seed_point())
            .eq(_A[gauge][1] + (r",\qquad \phi = 0" if ef == "none" else rf",\qquad \phi = -E{ef}"))
            .eq(r"L = T - U = \tfrac12 m v^{2} - q\phi + q\,\mathbf v\cdot\mathbf A")
            .eq(key.tex)
        )


@lru_cache(maxsize=32)
def _partials_tex(gauge: str, efield: str, comp: str) -> tuple[str, str]:
    """LaTeX of ∂L/∂q̇ and ∂L/∂q for one coordinate (once per structure)."""
    d = charged_model(gauge, efield)
    qs = x if comp == "x" else y
    names = {xd: r"\dot x", yd: r"\dot y", zd: r"\dot z"}
    return (str(sp.latex(d.momenta[comp], symbol_names=names)),
            str(sp.latex(sp.diff(d.lagrangian, qs), symbol_names=names)))


class ChargedEquation(SymbolicChoiceGenerator):
    id = "charged-particle.equation-of-motion"
    aliases = ("charged_particle.equation-of-motion",)
    title = "Equation of motion of a charged particle from L = T − U (choose)"
    topic = TOPIC
    tags = ("velocity-dependent-potential", "equation-of-motion", "lorentz-force")
    difficulty = 4
    params = (Param("gauge", choices=GAUGES), Param("efield", choices=E_FIELDS),
              Param("component", choices=("x", "y")))

    def equation_variables(self, params: Mapping[str, ParamValue]) -> tuple[str, ...] | None:
        return VARIABLES

    def choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        key, cands = cached_choices(type(self), tuple(sorted(params.items())))
        return key, list(cands)

    def make_choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        gauge, ef, comp = str(params["gauge"]), str(params["efield"]), str(params["component"])
        d = charged_model(gauge, ef)
        idx = 0 if comp == "x" else 1
        qs = x if comp == "x" else y
        acc = xa if comp == "x" else ya
        key_e = sp.expand(d.equations[idx].lhs - d.equations[idx].rhs)
        lorentz = sp.expand(m * acc - key_e)  # the derived force: q(E + v × B) component
        e_term = qc * E if ef == comp else sp.S.Zero
        # magnetic force component: (v × B)_x = ẏB, (v × B)_y = −ẋB
        mag_v, mag_sign = (yd, 1) if comp == "x" else (xd, -1)
        other_v = xd if comp == "x" else yd
        pos = y if comp == "x" else x
        # Forgetting d/dt(∂U/∂q̇): U treated like an ordinary potential V(q).
        wrong_u = sp.expand(sp.diff(_t_expr(), qs) - sp.diff(potential(gauge, ef), qs))
        u_name = ("missing-factor-2" if sp.expand(wrong_u - e_term) != 0
                  and sp.expand(2 * (wrong_u - e_term) - (lorentz - e_term)) == 0
                  else "component-dropped")

        def eq(rhs: sp.Expr, name: str = "", fb: str = "") -> SymbolicCandidate:
            rhs = sp.expand(rhs)
            return SymbolicCandidate(rf"m\ddot {comp} = {force_tex(rhs)}", m * acc - rhs, name, fb)

        key = eq(lorentz)
        cands = [
            eq(e_term - mag_sign * qc * B * mag_v, "wrong-sign",
               "Lorentz force: F = q(E + v × B) with (v × B)_x = ẏB and (v × B)_y = −ẋB."),
            eq(e_term + mag_sign * qc * B * other_v, "component-confusion",
               "The magnetic force on the motion along one axis comes from the velocity along "
               "the other axis (v × B is perpendicular to v)."),
            eq(e_term + mag_sign * qc * B * pos, "dropped-dot",
               "The force comes from the velocity-dependent potential: it involves the velocity, "
               "not the position."),
            eq(wrong_u, u_name,
               "U depends on the velocity: Q_j = −∂U/∂q_j + d/dt(∂U/∂q̇_j); the d/dt(∂U/∂q̇_j) "
               "term was dropped."),
            eq(-lorentz, "sign-of-V-in-L", "L = T − U, not T + U: with T + U every force "
               "changes sign."),
        ]
        return key, cands

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        gauge, ef, comp = str(params["gauge"]), str(params["efield"]), str(params["component"])
        return (f"A particle of mass $m$ and charge $q$ moves in {_fields_text(gauge, ef)}. Its "
                r"Lagrangian is $L = T - U$ with $U = q\phi - q\,\mathbf v\cdot\mathbf A$. The "
                f"Lagrange equation for the coordinate ${comp}$ is")

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        gauge, ef, comp = str(params["gauge"]), str(params["efield"]), str(params["component"])
        p, dl = _partials_tex(gauge, ef, comp)
        key, _ = self.choices(params)
        return (
            Worked()
            .text(_seed_point())
            .eq(r"L = \tfrac12 m v^{2} - q\phi + q\,\mathbf v\cdot\mathbf A, \qquad " + _A[gauge][1])
            .eq(rf"\frac{{\partial L}}{{\partial \dot {comp}}} = {p}, \qquad "
                rf"\frac{{\partial L}}{{\partial {comp}}} = {dl}")
            .eq(rf"\frac{{d}}{{dt}}\frac{{\partial L}}{{\partial \dot {comp}}} - "
                rf"\frac{{\partial L}}{{\partial {comp}}} = 0 \quad\Rightarrow\quad {key.tex}")
            .text("This is the Lorentz force $q(\\mathbf E + \\mathbf v\\times\\mathbf B)$; the "
                  "equation is the same in every gauge.")
        )


#: (charge in units of e, mass in kg) as the stem prints them: CODATA 2018 rounded to four
#: figures. The answer is computed from these printed values, so a student who uses the data
#: of the question gets the key to its last figure.
E_CHARGE = 1.602e-19
PARTICLES: dict[str, tuple[int, float, str]] = {
    "electron": (-1, 9.109e-31, "an electron"),
    "proton": (1, 1.673e-27, "a proton"),
    "deuteron": (1, 3.344e-27, "a deuteron"),
    "alpha": (2, 6.645e-27, "an alpha particle"),
}


class CyclotronFrequency(FormulaGenerator):
    id = "charged-particle.cyclotron-frequency"
    aliases = ("charged_particle.cyclotron-frequency",)
    title = "Cyclotron angular frequency ω = |q|B/m from the velocity-dependent potential"
    topic = TOPIC
    tags = ("velocity-dependent-potential", "cyclotron", "lorentz-force")
    answer_unit = "rad/s"
    answer_symbol = "\\omega"
    params = (
        Param("particle", choices=tuple(PARTICLES)),
        Param("B", "mT", 10.0, 2000.0, 10.0, symbol="B"),
    )
    symbol_units = {"q": "C", "B": "T", "m": "kg"}

    def si_args(self, p: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        z_, mass, _ = PARTICLES[str(p["particle"])]
        return (abs(z_) * E_CHARGE, float(p["B"]) / 1000, mass)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        d = charged_model("symmetric", "none")
        # ẍ = (qB/m) ẏ, ÿ = −(qB/m) ẋ: circular motion at ω = ∂ẍ/∂ẏ
        w = sp.simplify(sp.diff(d.accelerations["x"], yd))
        return {
            "answer": w,
            "d:period-for-frequency": w / (2 * sp.pi),
            "d:forgot-2pi": 2 * sp.pi * w,
            "d:unit-prefix-slip": 1000 * w,
            "d:inverted-ratio": 1 / w,
            "d:missing-half": w / 2,
        }, ("q", "B", "m")

    def candidates(
        self, params: Mapping[str, ParamValue], values: Mapping[str, float]
    ) -> list[NumericCandidate]:
        fb = {
            "period-for-frequency": "ω/2π is the frequency f in Hz; the question asks for the "
                                    "angular frequency ω = |q|B/m.",
            "forgot-2pi": "ω = |q|B/m already is the angular frequency: no factor 2π.",
            "unit-prefix-slip": "B is given in millitesla: convert to tesla before substituting.",
            "inverted-ratio": "m/(|q|B) is 1/ω (a time): the ratio is upside down.",
            "missing-half": "With A = ½B × r the ½ cancels in the equation of motion: ω = |q|B/m.",
        }
        return self._fill_feedback(params, [NumericCandidate(v, name[2:], fb.get(name[2:], ""))
                for name, v in values.items() if name.startswith("d:")])

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        _, _, name = PARTICLES[str(p["particle"])]
        return (
            f"{name[0].upper()}{name[1:]} moves in a plane perpendicular to a uniform magnetic field "
            f"$B = {self.show(p, 'B')}$. Its Lagrangian is $L = T - U$ with the velocity-dependent "
            r"potential $U = -q\,\mathbf v\cdot\mathbf A$, $\mathbf A = \tfrac12\mathbf B\times\mathbf r$. "
            r"Find the angular frequency $\omega$ of its circular motion "
            rf"($e = {num(E_CHARGE, 4)}\ \mathrm{{C}}$, $m = {num(PARTICLES[str(p['particle'])][1], 4)}"
            r"\ \mathrm{kg}$)."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        z_, mass, _ = PARTICLES[str(p["particle"])]
        qv = abs(z_) * E_CHARGE
        return (
            Worked()
            .text(_seed_point())
            .eq(r"L = \tfrac12 m(\dot x^{2} + \dot y^{2}) + \tfrac{qB}{2}(x\dot y - y\dot x) "
                r"\quad\Rightarrow\quad m\ddot x = qB\dot y,\qquad m\ddot y = -qB\dot x")
            .eq(r"\ddot{\mathbf v} = -\left(\frac{qB}{m}\right)^{2}\mathbf v \quad\Rightarrow\quad "
                r"\omega = \frac{|q|B}{m}")
            .sub(r"\omega", rf"\frac{{({num(qv, 4)})({num(float(p['B']) / 1000, 3)})}}{{{num(mass, 4)}}}",
                 qty(v["answer"], "rad/s"))
            .text("The speed stays constant (the magnetic force does no work), so the orbit is a "
                  "circle traversed at this angular frequency, whatever the speed.")
        )


@lru_cache(maxsize=256)
def cached_choices(
    cls: type[SymbolicChoiceGenerator], items: tuple[tuple[str, ParamValue], ...]
) -> tuple[SymbolicCandidate, tuple[SymbolicCandidate, ...]]:
    """Options of a structure, built once: these families' options depend only on the structure."""
    key, cands = cls().make_choices(dict(items))  # type: ignore[attr-defined]
    return key, tuple(cands)


GENERATORS = (ChargedLagrangian, ChargedEquation, CyclotronFrequency)

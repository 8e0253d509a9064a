"""Angular momentum L = r × p and torque τ = r × F with 3-vectors (one component asked)."""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from typing import Any

import sympy as sp

from quizgen.generators.base import Param, ParamValue
from quizgen.generators.kit import FormulaGenerator
from quizgen.generators.options import NumericRules
from quizgen.generators.solution import Worked, qty

TOPIC = "classical-mechanics/particle/angular-momentum"
AXES = ("x", "y", "z")


def _vec(prefix: str, unit: str, lo: float, hi: float) -> tuple[Param, ...]:
    return tuple(Param(f"{prefix}{c}", unit, lo, hi, 1.0, symbol=f"{prefix}_{c}") for c in AXES)


def _cross(a: sp.Matrix, b: sp.Matrix) -> sp.Matrix:
    return a.cross(b)


def _show_vec(p: Mapping[str, ParamValue], prefix: str, unit: str) -> str:
    comps = ", ".join(str(int(float(p[f"{prefix}{c}"]))) for c in AXES)
    return f"({comps})\\ \\mathrm{{{unit}}}"


class _CrossComponent(FormulaGenerator):
    """Shared: one Cartesian component of r × (something); structure = the component."""

    rules = NumericRules(lower=None)
    other: str = ""  # the second vector's parameter prefix

    def structure(self, params: Mapping[str, ParamValue]) -> Hashable:
        return str(params["comp"])

    def structures(self) -> tuple[Hashable, ...]:
        return AXES


class AngularMomentum(_CrossComponent):
    id = "angular.angular-momentum"
    feedback = {
        'r-cross-p-order': (
            'This is (p × r) = −(r × p): the cross product was taken in the wrong order; L = r × p.'),
        'mass-omitted': 'This is the component of r × v: multiply by the mass, L = m (r × v).',
        'dot-for-cross': (
            'This is m (r · v), a scalar: angular momentum needs the cross product r × p.'),
        'component-confusion': (
            'This is another component of L = m (r × v); check which component the question asks for.'),
    }
    title = "Angular momentum L = r × p of a particle: one component"
    topic = TOPIC
    tags = ("angular-momentum", "vectors")
    params = (
        Param("m", "kg", 0.5, 4.0, 0.5, symbol="m"),
        *_vec("r", "m", -5.0, 5.0),
        *_vec("v", "m/s", -5.0, 5.0),
        Param("comp", choices=AXES, description="component asked for"),
    )
    answer_unit = "kg m^2/s"
    symbol_units = {"m": "kg", **{f"r{c}": "m" for c in AXES}, **{f"v{c}": "m/s" for c in AXES}}
    _ARGS = ("m", "rx", "ry", "rz", "vx", "vy", "vz")

    answer_symbol = "L"

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        r = [float(p[f"r{c}"]) for c in AXES]
        v = [float(p[f"v{c}"]) for c in AXES]
        m = float(p["m"])
        L = (r[1] * v[2] - r[2] * v[1], r[2] * v[0] - r[0] * v[2], r[0] * v[1] - r[1] * v[0])
        return abs(m * L[AXES.index(str(p["comp"]))]) >= 1.0

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        m, rx, ry, rz, vx, vy, vz = sp.symbols(" ".join(self._ARGS), real=True)
        r = sp.Matrix([rx, ry, rz])
        v = sp.Matrix([vx, vy, vz])
        L = m * _cross(r, v)
        k = AXES.index(str(structure))
        return {
            "answer": L[k],
            "Lx": L[0], "Ly": L[1], "Lz": L[2],
            "d:r-cross-p-order": -L[k],
            "d:mass-omitted": _cross(r, v)[k],
            "d:dot-for-cross": m * r.dot(v),
            "d:component-confusion": L[(k + 1) % 3],
        }, self._ARGS

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        c = p["comp"]
        return (
            f"A particle of mass ${self.show(p, 'm')}$ is at $\\vec r = {_show_vec(p, 'r', 'm')}$ "
            f"and moves with velocity $\\vec v = {_show_vec(p, 'v', 'm/s')}$. Find the "
            f"${c}$-component $L_{c}$ of its angular momentum about the origin."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        u = "kg m^2/s"
        c = p["comp"]
        return (
            Worked()
            .eq(r"\vec L = \vec r \times \vec p = m\,(\vec r \times \vec v)")
            .eq(r"\vec r \times \vec v = (r_y v_z - r_z v_y,\ r_z v_x - r_x v_z,\ r_x v_y - r_y v_x)")
            .sub(r"\vec L", rf"{self.show(p, 'm')} \times (\vec r \times \vec v)",
                 rf"({qty(v['Lx'], '', 3)},\ {qty(v['Ly'], '', 3)},\ {qty(v['Lz'], '', 3)})"
                 r"\ \mathrm{kg\,m^{2}/s}")
            .answer(f"L_{c}", qty(v["answer"], u))
        )


class Torque(_CrossComponent):
    id = "angular.torque"
    feedback = {
        'r-cross-p-order': (
            'This is (F × r) = −(r × F): the cross product was taken in the wrong order; τ = r × F.'),
        'torque-r-cross-p': (
            'This is a component of r × p, the angular momentum: torque is τ = r × F, and the velocity is not needed.'),
        'dot-for-cross': 'This is r · F, a scalar: torque needs the cross product r × F.',
        'component-confusion': (
            'This is another component of τ = r × F; check which component the question asks for.'),
    }
    title = "Torque τ = r × F on a particle: one component"
    topic = TOPIC
    tags = ("torque", "vectors")
    params = (
        Param("m", "kg", 0.5, 4.0, 0.5, symbol="m"),
        *_vec("r", "m", -4.0, 4.0),
        *_vec("F", "N", -6.0, 6.0),
        *_vec("v", "m/s", -5.0, 5.0),
        Param("comp", choices=AXES, description="component asked for"),
    )
    answer_unit = "N m"
    symbol_units = {
        "m": "kg",
        **{f"r{c}": "m" for c in AXES},
        **{f"F{c}": "N" for c in AXES},
        **{f"v{c}": "m/s" for c in AXES},
    }
    _ARGS = ("m", "rx", "ry", "rz", "Fx", "Fy", "Fz", "vx", "vy", "vz")

    answer_symbol = "\\tau"

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        r = [float(p[f"r{c}"]) for c in AXES]
        F = [float(p[f"F{c}"]) for c in AXES]
        t = (r[1] * F[2] - r[2] * F[1], r[2] * F[0] - r[0] * F[2], r[0] * F[1] - r[1] * F[0])
        return abs(t[AXES.index(str(p["comp"]))]) >= 1.0

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        m, rx, ry, rz, Fx, Fy, Fz, vx, vy, vz = sp.symbols(" ".join(self._ARGS), real=True)
        r = sp.Matrix([rx, ry, rz])
        F = sp.Matrix([Fx, Fy, Fz])
        v = sp.Matrix([vx, vy, vz])
        tau = _cross(r, F)
        k = AXES.index(str(structure))
        return {
            "answer": tau[k],
            "tx": tau[0], "ty": tau[1], "tz": tau[2],
            "d:r-cross-p-order": -tau[k],
            "d:torque-r-cross-p": m * _cross(r, v)[k],
            "d:dot-for-cross": r.dot(F),
            "d:component-confusion": tau[(k + 2) % 3],
        }, self._ARGS

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        c = p["comp"]
        return (
            f"A particle of mass ${self.show(p, 'm')}$ at $\\vec r = {_show_vec(p, 'r', 'm')}$ "
            f"moves with velocity $\\vec v = {_show_vec(p, 'v', 'm/s')}$ while a force "
            f"$\\vec F = {_show_vec(p, 'F', 'N')}$ acts on it. Find the ${c}$-component "
            f"$\\tau_{c}$ of the torque about the origin."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        c = p["comp"]
        return (
            Worked()
            .eq(r"\vec\tau = \vec r \times \vec F = \frac{d\vec L}{dt}")
            .text("The velocity is not needed: torque involves the force, not the momentum.")
            .sub(r"\vec\tau", rf"{_show_vec(p, 'r', 'm')} \times {_show_vec(p, 'F', 'N')}",
                 rf"({qty(v['tx'], '', 3)},\ {qty(v['ty'], '', 3)},\ {qty(v['tz'], '', 3)})"
                 r"\ \mathrm{N\,m}")
            .answer(f"\\tau_{c}", qty(v["answer"], "N m"))
        )


GENERATORS = (AngularMomentum, Torque)

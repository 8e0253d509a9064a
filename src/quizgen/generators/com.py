"""Centre of mass of a system of particles in the plane (positions given in centimetres)."""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from typing import Any

import sympy as sp

from quizgen.domain import Figure
from quizgen.generators import figures
from quizgen.generators.base import Param, ParamValue
from quizgen.generators.kit import FormulaGenerator
from quizgen.generators.options import NumericRules
from quizgen.generators.solution import Worked, qty

TOPIC = "classical-mechanics/system/centre-of-mass"
N = 3


class ParticleCentreOfMass(FormulaGenerator):
    id = "com.particle-system"
    feedback = {
        'mass-not-weighted': (
            'This is the plain average of the coordinates: weight each by its mass, R = Σmᵢxᵢ / Σmᵢ.'),
        'unit-prefix-slip': (
            'The positions are given in centimetres: this is the result in cm written as metres (1 cm = 0.01 m).'),
        'component-confusion': (
            'This is the other coordinate of the centre of mass; check which coordinate the question asks for.'),
        'total-momentum-for-velocity': 'This is Σmᵢxᵢ (in kg m): divide by the total mass M = Σmᵢ.',
    }
    title = "Centre of mass of three point masses in a plane"
    topic = TOPIC
    tags = ("centre-of-mass",)
    with_figure = True
    params = (
        *(Param(f"m{i}", "kg", 0.5, 5.0, 0.5, symbol=f"m_{i}") for i in range(1, N + 1)),
        *(Param(f"{c}{i}", "cm", -50.0, 50.0, 5.0, symbol=f"{c}_{i}")
          for i in range(1, N + 1) for c in "xy"),
        Param("comp", choices=("x", "y")),
    )
    answer_unit = "m"
    rules = NumericRules(lower=None)
    _ARGS = ("m1", "m2", "m3", "x1", "y1", "x2", "y2", "x3", "y3")
    symbol_units = {
        **{f"m{i}": "kg" for i in range(1, N + 1)},
        **{f"{c}{i}": "m" for i in range(1, N + 1) for c in "xy"},
    }

    answer_symbol = "R"

    def structure(self, params: Mapping[str, ParamValue]) -> Hashable:
        return str(params["comp"])

    def structures(self) -> tuple[Hashable, ...]:
        return ("x", "y")

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        m = [float(p[f"m{i}"]) for i in range(1, N + 1)]
        pts = {(float(p[f"x{i}"]), float(p[f"y{i}"])) for i in range(1, N + 1)}
        c = str(p["comp"])
        r = sum(m[i] * float(p[f"{c}{i + 1}"]) for i in range(N)) / sum(m)
        return len(pts) == N and abs(r) >= 2.0  # cm

    def si_args(self, params: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        return tuple(float(params[a]) * (0.01 if a[0] in "xy" else 1.0) for a in args)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        syms = sp.symbols(" ".join(self._ARGS), real=True)
        m = syms[:N]
        xs, ys = syms[N::2], syms[N + 1 :: 2]
        own, other = (xs, ys) if structure == "x" else (ys, xs)
        M = sum(m)
        moment = sum(mi * q for mi, q in zip(m, own, strict=True))
        R = moment / M
        return {
            "answer": R,
            "moment": moment,
            "M": M,
            "d:mass-not-weighted": sum(own) / N,
            "d:unit-prefix-slip": 100 * R,
            "d:component-confusion": sum(mi * q for mi, q in zip(m, other, strict=True)) / M,
            "d:total-momentum-for-velocity": moment,
        }, self._ARGS

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        parts = [
            f"$m_{i} = {self.show(p, f'm{i}')}$ at $({float(p[f'x{i}']):g},\\ {float(p[f'y{i}']):g})"
            r"\ \mathrm{cm}$"
            for i in range(1, N + 1)
        ]
        c = p["comp"]
        return (
            "Three point masses lie in the $xy$-plane: " + "; ".join(parts) + ". "
            f"Find the ${c}$-coordinate $R_{c}$ of their centre of mass, in metres."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        c = p["comp"]
        terms = " + ".join(
            f"({float(p[f'm{i}']):g})({float(p[f'{c}{i}']) / 100:g})" for i in range(1, N + 1)
        )
        return (
            Worked()
            .eq(r"\vec R = \frac{\sum_i m_i \vec r_i}{\sum_i m_i} = \frac{\sum_i m_i \vec r_i}{M}")
            .text("Convert the positions to metres first (1 cm = 0.01 m).")
            .sub(f"R_{c}", rf"\frac{{{terms}}}{{{qty(v['M'], 'kg')}}}", qty(v["answer"], "m"))
        )

    def figure(self, params: Mapping[str, ParamValue]) -> Figure | None:
        pts = [(float(params[f"x{i}"]) / 100, float(params[f"y{i}"]) / 100) for i in range(1, N + 1)]
        return figures.particle_system(pts, [float(params[f"m{i}"]) for i in range(1, N + 1)])


GENERATORS = (ParticleCentreOfMass,)

"""Principle of virtual work, Σ F⁽ᵃ⁾·δr = 0: equilibrium of a lever and of a block and tackle."""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from typing import Any

import sympy as sp

from quizgen.generators.base import STANDARD_GRAVITY, Param, ParamValue
from quizgen.generators.kit import FormulaGenerator
from quizgen.generators.solution import Worked, qty

TOPIC = "classical-mechanics/virtual-work"
G = STANDARD_GRAVITY  # the g the stems print and the answers use (Generator.constants)


class Lever(FormulaGenerator):
    id = "virtual-work.lever"
    feedback = {
        'lever-arm-inverted': 'The lever arms are swapped: F b = m g a, so F = m g a/b.',
        'mass-for-weight': (
            'This uses the mass in kg as a force: the load is the weight m g, in newtons.'),
        'tension-equals-weight': (
            "This is the load's weight m g: the lever multiplies force, F b = m g a, so F = m g a/b."),
        'doubled': 'This is twice the force: F b = m g a has no factor 2.',
    }
    title = "Virtual work: effort that balances a load on a lever"
    topic = TOPIC
    tags = ("virtual-work", "lever", "equilibrium")
    params = (
        Param("m", "kg", 1.0, 50.0, 1.0, symbol="m"),
        Param("a", "cm", 10.0, 100.0, 5.0, symbol="a", description="load arm"),
        Param("b", "cm", 20.0, 200.0, 10.0, symbol="b", description="effort arm"),
    )
    answer_unit = "N"
    answer_symbol = "F"
    symbol_units = {"m": "kg", "a": "m", "b": "m", "g": "m/s^2"}

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        a, b = float(p["a"]), float(p["b"])
        return abs(a - b) / max(a, b) >= 0.1

    def si_args(self, params: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        return (float(params["m"]), float(params["a"]) / 100, float(params["b"]) / 100, G)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        m, a, b, g = sp.symbols("m a b g", positive=True)
        return {
            "answer": m * g * a / b,
            "W": m * g,
            "d:lever-arm-inverted": m * g * b / a,
            "d:mass-for-weight": m * a / b,
            "d:tension-equals-weight": m * g,
            "d:doubled": 2 * m * g * a / b,
        }, ("m", "a", "b", "g")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return (
            f"A light rigid lever turns about a fixed fulcrum. A load of mass ${self.show(p, 'm')}$ "
            f"hangs at ${self.show(p, 'a')}$ from the fulcrum on one side. Using the principle of "
            f"virtual work, find the vertical force $F$ applied at ${self.show(p, 'b')}$ on the "
            rf"other side that keeps the lever in equilibrium ($g = {G}\ \mathrm{{m/s^{{2}}}}$)."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return (
            Worked()
            .text(r"Give the lever a virtual rotation $\delta\theta$: the load rises by "
                  r"$a\,\delta\theta$ while the effort's point moves down by $b\,\delta\theta$. "
                  "The fulcrum's reaction does no virtual work.")
            .eq(r"\delta W = F\,b\,\delta\theta - m g\,a\,\delta\theta = 0 \quad\Rightarrow\quad F = \frac{m g a}{b}")
            .sub("F", rf"\frac{{({qty(v['W'], 'N')})({self.show(p, 'a')})}}{{{self.show(p, 'b')}}}",
                 qty(v["answer"], "N"))
        )


class BlockAndTackle(FormulaGenerator):
    id = "virtual-work.pulley"
    feedback = {
        'inverted-ratio': (
            'This is n m g: with n strands the free end moves n times as far as the load, so F = m g/n.'),
        'tension-equals-weight': 'This is the whole weight m g: the n strands share it, F = m g/n.',
        'mass-for-weight': (
            'This uses the mass in kg as a force: the load is the weight m g, in newtons.'),
        'missing-half': 'This is m g/(2n): each strand carries m g/n; there is no factor ½.',
    }
    title = "Virtual work: effort on a block and tackle with n supporting strands"
    topic = TOPIC
    tags = ("virtual-work", "pulley", "equilibrium")
    params = (
        Param("m", "kg", 5.0, 200.0, 5.0, symbol="m"),
        Param("n", choices=(2, 3, 4, 5, 6), description="strands supporting the lower block"),
    )
    answer_unit = "N"
    answer_symbol = "F"
    symbol_units = {"m": "kg", "n": "", "g": "m/s^2"}

    def si_args(self, params: Mapping[str, ParamValue], args: tuple[str, ...]) -> tuple[float, ...]:
        return (float(params["m"]), float(params["n"]), G)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        m, n, g = sp.symbols("m n g", positive=True)
        return {
            "answer": m * g / n,
            "W": m * g,
            "d:inverted-ratio": m * g * n,
            "d:tension-equals-weight": m * g,
            "d:mass-for-weight": m / n,
            "d:missing-half": m * g / (2 * n),
        }, ("m", "n", "g")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return (
            f"A load of mass ${self.show(p, 'm')}$ hangs from the lower block of a frictionless "
            f"block and tackle in which {int(p['n'])} strands of one continuous rope support the "
            "lower block. Using the principle of virtual work, find the effort $F$ on the free end "
            rf"of the rope that holds the load in equilibrium ($g = {G}\ \mathrm{{m/s^{{2}}}}$)."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        n = int(p["n"])
        return (
            Worked()
            .text(rf"If the free end is pulled down by $\delta s$, each of the {n} strands shortens "
                  rf"by $\delta s/{n}$, so the load rises by $\delta s/{n}$.")
            .eq(rf"\delta W = F\,\delta s - m g\,\frac{{\delta s}}{{{n}}} = 0 \quad\Rightarrow\quad F = \frac{{m g}}{{n}}")
            .sub("F", rf"\frac{{{qty(v['W'], 'N')}}}{{{n}}}", qty(v["answer"], "N"))
        )


GENERATORS = (Lever, BlockAndTackle)

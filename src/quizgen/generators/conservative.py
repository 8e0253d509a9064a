"""Conservative forces: the curl test (which field is conservative?) and F = −∇V."""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from functools import lru_cache
from typing import Any

import numpy as np
import sympy as sp

from quizgen.errors import GenerationError
from quizgen.generators.base import Param, ParamValue, Solution
from quizgen.generators.kit import FormulaGenerator, SymbolicChoiceGenerator
from quizgen.generators.options import NumericRules, SymbolicCandidate, shuffled
from quizgen.generators.solution import Worked, qty

TOPIC = "classical-mechanics/particle/conservative-forces"
X, Y, Z = sp.symbols("x y z", real=True)

# Potential shapes V(a, b, c; x, y, z) with integer coefficients a, b, c.
_SHAPES = (
    lambda a, b, c: a * X**2 * Y + b * Y * Z + c * Z,
    lambda a, b, c: a * X * Y * Z + b * X**2 + c * Y**2,
    lambda a, b, c: a * X * Y**2 + b * Z**2 * X + c * Y,
    lambda a, b, c: a * X**2 + b * X * Y + c * Z**2 * Y,
)


def curl(F: sp.Matrix) -> sp.Matrix:
    return sp.Matrix([
        sp.diff(F[2], Y) - sp.diff(F[1], Z),
        sp.diff(F[0], Z) - sp.diff(F[2], X),
        sp.diff(F[1], X) - sp.diff(F[0], Y),
    ])


def _field_tex(F: sp.Matrix) -> str:
    return r"\vec F = \left(" + r",\ ".join(sp.latex(sp.expand(c)) for c in F) + r"\right)"


@lru_cache(maxsize=4096)
def _variant(shape: int, a: int, b: int, c: int) -> tuple[str, tuple[tuple[str, str], ...]]:
    """Key field (−∇V) and its non-conservative perturbations, each checked by its curl."""
    V = _SHAPES[shape](a, b, c)
    key = sp.Matrix([-sp.diff(V, v) for v in (X, Y, Z)])
    if any(sp.simplify(e) != 0 for e in curl(key)):  # pragma: no cover - −∇V is curl-free
        raise GenerationError("internal: the key field is not curl-free")
    perturbed: list[tuple[str, str]] = []
    for i in range(3):
        terms = sp.Add.make_args(sp.expand(key[i]))
        for t in terms:
            if t == 0:
                continue
            for factor, name in ((2, "curl-not-checked"), (-1, "curl-not-checked")):
                F = key.copy()
                F[i] = sp.expand(key[i] - t + factor * t)
                if any(sp.expand(e) != 0 for e in curl(F)):
                    perturbed.append((_field_tex(F), name))
    k = sp.Integer(max(a, b, c))
    rot = key + sp.Matrix([-k * Y, k * X, 0])  # adds a rotation: ∇×F = 2k ẑ
    perturbed.append((_field_tex(rot), "curl-not-checked"))
    seen: set[str] = {_field_tex(key)}
    unique = []
    for tex, name in perturbed:
        if tex not in seen:
            seen.add(tex)
            unique.append((tex, name))
    return _field_tex(key), tuple(unique)


class CurlTest(SymbolicChoiceGenerator):
    id = "conservative.curl-test"
    title = "Which force field is conservative? (curl test)"
    topic = TOPIC
    tags = ("conservative", "curl")
    params = (
        Param("shape", choices=(0, 1, 2, 3)),
        Param("a", "", 1.0, 5.0, 1.0),
        Param("b", "", 1.0, 5.0, 1.0),
        Param("c", "", 1.0, 5.0, 1.0),
    )

    def solve(self, params: Mapping[str, ParamValue]) -> Solution:
        key, perturbed = _variant(int(params["shape"]), int(float(params["a"])),
                                  int(float(params["b"])), int(float(params["c"])))
        cands = [
            SymbolicCandidate(tex, None, name,
                              "This field fails the curl test: its mixed partial derivatives differ.")
            for tex, name in perturbed
        ]
        return Solution(answer=key, values={"key": SymbolicCandidate(key, None),
                                            "candidates": cands})

    def _build(self, params: Mapping[str, ParamValue], solution: Solution, form: Any,
               rng: np.random.Generator) -> Any:
        # vary which perturbations appear, then assemble as usual
        solution = Solution(answer=solution.answer, values={
            "key": solution.values["key"],
            "candidates": shuffled(rng, solution.values["candidates"]),
        })
        return super()._build(params, solution, form, rng)

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        return ("Which of the following force fields, defined on all of space, is conservative "
                "(coordinates in metres, forces in newtons)?")

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        key, _ = _variant(int(params["shape"]), int(float(params["a"])),
                          int(float(params["b"])), int(float(params["c"])))
        V = _SHAPES[int(params["shape"])](int(float(params["a"])), int(float(params["b"])),
                                         int(float(params["c"])))
        return (
            Worked()
            .text("On a simply connected domain (all of space) a force is conservative exactly "
                  r"when $\nabla\times\vec F = 0$; then $\vec F = -\nabla V$.")
            .eq(r"\nabla\times\vec F = \left(\partial_y F_z - \partial_z F_y,\ \partial_z F_x - \partial_x F_z,\ \partial_x F_y - \partial_y F_x\right)")
            .text(f"Only ${key}$ has zero curl; it derives from $V = {sp.latex(V)}$. "
                  "Every other option has a non-zero component of the curl.")
        )


class ForceFromPotential(FormulaGenerator):
    id = "conservative.force-from-potential"
    title = "Force component from a potential, F = −∇V"
    topic = TOPIC
    tags = ("conservative", "gradient")
    params = (
        Param("a", "J/m^3", 1.0, 5.0, 0.5, symbol="a"),
        Param("b", "J/m^3", -3.0, 3.0, 0.5, symbol="b"),
        Param("c", "J/m^2", -4.0, 4.0, 1.0, symbol="c"),
        Param("x0", "m", -3.0, 3.0, 0.5, symbol="x_0"),
        Param("y0", "m", -3.0, 3.0, 0.5, symbol="y_0"),
        Param("comp", choices=("x", "y")),
    )
    answer_unit = "N"
    answer_symbol = "F"
    symbol_units = {"a": "J/m^3", "b": "J/m^3", "c": "J/m^2", "x0": "m", "y0": "m"}
    rules = NumericRules(lower=None)

    def structure(self, params: Mapping[str, ParamValue]) -> Hashable:
        return str(params["comp"])

    def structures(self) -> tuple[Hashable, ...]:
        return ("x", "y")

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        a, b, c, x, y = (float(p[k]) for k in ("a", "b", "c", "x0", "y0"))
        fx = -(2 * a * x * y + c * y)
        fy = -(a * x * x + 3 * b * y * y + c * x)
        return min(abs(fx), abs(fy)) >= 0.5

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        a, b, c, x0, y0 = sp.symbols("a b c x0 y0", real=True)
        V = a * X**2 * Y + b * Y**3 + c * X * Y
        at = {X: x0, Y: y0}
        own, other = (X, Y) if structure == "x" else (Y, X)
        return {
            "answer": -sp.diff(V, own).subs(at),
            "d:potential-gradient-sign": sp.diff(V, own).subs(at),
            "d:component-confusion": -sp.diff(V, other).subs(at),
            "d:potential-for-force": V.subs(at),
        }, ("a", "b", "c", "x0", "y0")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        c = p["comp"]
        return (
            "A particle moves in the potential $V(x, y) = a x^{2} y + b y^{3} + c\\,x y$ with "
            f"$a = {self.show(p, 'a')}$, $b = {self.show(p, 'b')}$ and $c = {self.show(p, 'c')}$. "
            f"Find the component $F_{c}$ of the force on it at $(x, y) = ({self.show(p, 'x0')},\\ "
            f"{self.show(p, 'y0')})$."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        c = p["comp"]
        deriv = r"2 a x y + c y" if c == "x" else r"a x^{2} + 3 b y^{2} + c x"
        return (
            Worked()
            .eq(r"\vec F = -\nabla V \quad\Rightarrow\quad F_%s = -\frac{\partial V}{\partial %s} = -(%s)" % (c, c, deriv))
            .answer(f"F_{c}", qty(v["answer"], "N"))
        )


GENERATORS = (CurlTest, ForceFromPotential)

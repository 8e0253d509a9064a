"""Conservative forces: the curl test (which field is conservative?) and F = −∇V."""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from functools import lru_cache
from typing import Any

import sympy as sp

from quizgen.errors import GenerationError
from quizgen.generators.base import Param, ParamValue, Solution
from quizgen.generators.kit import FormulaGenerator, SymbolicChoiceGenerator
from quizgen.generators.options import NumericRules, SymbolicCandidate
from quizgen.generators.solution import Worked, qty

TOPIC = "classical-mechanics/particle/conservative-forces"
X, Y, Z = sp.symbols("x y z", real=True)  # for F = −∇V (derived once, compiled)

# Integer polynomials in x, y, z as {(px, py, pz): coefficient}: the curl test runs per
# variant, so it uses this tiny exact algebra instead of sympy (≈100× faster, same result).
Poly = dict[tuple[int, int, int], int]
AXES = ("x", "y", "z")

# Potential shapes V(a, b, c): (coefficient index, monomial exponents) terms.
_SHAPES: tuple[tuple[tuple[int, tuple[int, int, int]], ...], ...] = (
    ((0, (2, 1, 0)), (1, (0, 1, 1)), (2, (0, 0, 1))),   # a x²y + b yz + c z
    ((0, (1, 1, 1)), (1, (2, 0, 0)), (2, (0, 2, 0))),   # a xyz + b x² + c y²
    ((0, (1, 2, 0)), (1, (1, 0, 2)), (2, (0, 1, 0))),   # a xy² + b xz² + c y
    ((0, (2, 0, 0)), (1, (1, 1, 0)), (2, (0, 1, 2))),   # a x² + b xy + c yz²
)


def potential(shape: int, a: int, b: int, c: int) -> Poly:
    coefs = (a, b, c)
    out: Poly = {}
    for idx, mono in _SHAPES[shape]:
        out[mono] = out.get(mono, 0) + coefs[idx]
    return out


def pdiff(p: Poly, axis: int) -> Poly:
    out: Poly = {}
    for mono, coef in p.items():
        if mono[axis] == 0:
            continue
        e = list(mono)
        e[axis] -= 1
        key = (e[0], e[1], e[2])
        out[key] = out.get(key, 0) + coef * mono[axis]
    return {k: v for k, v in out.items() if v != 0}


def _sub(p: Poly, q: Poly) -> Poly:
    out = dict(p)
    for k, v in q.items():
        out[k] = out.get(k, 0) - v
    return {k: v for k, v in out.items() if v != 0}


def curl(F: tuple[Poly, Poly, Poly]) -> tuple[Poly, Poly, Poly]:
    return (
        _sub(pdiff(F[2], 1), pdiff(F[1], 2)),
        _sub(pdiff(F[0], 2), pdiff(F[2], 0)),
        _sub(pdiff(F[1], 0), pdiff(F[0], 1)),
    )


def poly_tex(p: Poly) -> str:
    """``-2xy + 5z^{2}``: terms by falling degree, then x, y, z order."""
    if not p:
        return "0"
    parts: list[str] = []
    for mono in sorted(p, key=lambda m: (-sum(m), tuple(-e for e in m))):
        coef = p[mono]
        body = "".join(
            v if e == 1 else f"{v}^{{{e}}}" for v, e in zip(AXES, mono, strict=True) if e
        )
        mag = abs(coef)
        text = (str(mag) if mag != 1 or not body else "") + body
        if not parts:
            parts.append(("-" if coef < 0 else "") + text)
        else:
            parts.append(("- " if coef < 0 else "+ ") + text)
    return " ".join(parts)


def _field_tex(F: tuple[Poly, Poly, Poly]) -> str:
    return r"\vec F = \left(" + r",\ ".join(poly_tex(c) for c in F) + r"\right)"


@lru_cache(maxsize=4096)
def _variant(shape: int, a: int, b: int, c: int) -> tuple[str, tuple[tuple[str, str], ...]]:
    """Key field (−∇V) and its non-conservative perturbations, each checked by its curl."""
    V = potential(shape, a, b, c)
    key = tuple({m: -v for m, v in pdiff(V, i).items()} for i in range(3))
    assert len(key) == 3
    key3 = (key[0], key[1], key[2])
    if any(curl(key3)):  # pragma: no cover - −∇V is curl-free
        raise GenerationError("internal: the key field is not curl-free")
    perturbed: list[tuple[str, str]] = []
    for i in range(3):
        for mono, coef in sorted(key3[i].items()):
            for factor in (2, -1):
                comps = [dict(key3[0]), dict(key3[1]), dict(key3[2])]
                comps[i][mono] = coef * factor
                F = (comps[0], comps[1], comps[2])
                if any(curl(F)):
                    perturbed.append((_field_tex(F), "curl-not-checked"))
    k = max(a, b, c)
    rot = (_sub(key3[0], {(0, 1, 0): k}), _sub(key3[1], {(1, 0, 0): -k}), dict(key3[2]))
    perturbed.append((_field_tex(rot), "curl-not-checked"))  # adds a rotation: ∇×F = 2k ẑ
    seen: set[str] = {_field_tex(key3)}
    unique = []
    for tex, name in perturbed:
        if tex not in seen:
            seen.add(tex)
            unique.append((tex, name))
    return _field_tex(key3), tuple(unique)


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

    def choices(
        self, params: Mapping[str, ParamValue]
    ) -> tuple[SymbolicCandidate, list[SymbolicCandidate]]:
        key, perturbed = _variant(int(params["shape"]), int(float(params["a"])),
                                  int(float(params["b"])), int(float(params["c"])))
        cands = [
            SymbolicCandidate(tex, None, name,
                              "This field fails the curl test: its mixed partial derivatives differ.")
            for tex, name in perturbed
        ]
        return SymbolicCandidate(key, None), cands

    def solve(self, params: Mapping[str, ParamValue]) -> Solution:
        # the key is compared as text (no sympy object), so the answer is its LaTeX
        key, cands = self.choices(params)
        return Solution(answer=key.tex, values={"key": key, "candidates": cands})

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        return ("Which of the following force fields, defined on all of space, is conservative "
                "(coordinates in metres, forces in newtons)?")

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        key, _ = _variant(int(params["shape"]), int(float(params["a"])),
                          int(float(params["b"])), int(float(params["c"])))
        V = potential(int(params["shape"]), int(float(params["a"])), int(float(params["b"])),
                      int(float(params["c"])))
        return (
            Worked()
            .text("On a simply connected domain (all of space) a force is conservative exactly "
                  r"when $\nabla\times\vec F = 0$; then $\vec F = -\nabla V$.")
            .eq(r"\nabla\times\vec F = \left(\partial_y F_z - \partial_z F_y,\ \partial_z F_x - \partial_x F_z,\ \partial_x F_y - \partial_y F_x\right)")
            .text(f"Only ${key}$ has zero curl; it derives from $V = {poly_tex(V)}$. "
                  "Every other option has a non-zero component of the curl.")
        )


class ForceFromPotential(FormulaGenerator):
    id = "conservative.force-from-potential"
    feedback = {
        'potential-gradient-sign': (
            'This is +∂V/∂x (or +∂V/∂y): the force is F = −∇V, so its component has the opposite sign.'),
        'component-confusion': (
            'This is the other component of −∇V: differentiate with respect to the coordinate of the component asked for.'),
        'potential-for-force': (
            'This is the value of V at the point: the force component is minus the partial derivative of V (differentiate first, then evaluate).'),
    }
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
            .eq(rf"\vec F = -\nabla V \quad\Rightarrow\quad F_{c} = -\frac{{\partial V}}{{\partial {c}}} = -({deriv})")
            .answer(f"F_{c}", qty(v["answer"], "N"))
        )


GENERATORS = (CurlTest, ForceFromPotential)

"""Linear momentum: perfectly inelastic collisions, explosions, velocity of the centre of mass."""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from typing import Any

import sympy as sp

from quizgen.generators.base import Param, ParamValue
from quizgen.generators.kit import FormulaGenerator
from quizgen.generators.options import NumericRules
from quizgen.generators.solution import Worked, qty

LIN = "classical-mechanics/particle/linear-momentum"
SYS = "classical-mechanics/system/conservation-laws"


class InelasticCollision(FormulaGenerator):
    id = "momentum.collision-inelastic"
    feedback = {
        'momentum-not-vector': (
            'B moves towards A, so its velocity is negative: the momenta subtract, V = (m_A v_A − m_B v_B)/(m_A + m_B).'),
        'wrong-sign': (
            "The size is right, the sign is not: with A's direction positive, V has the sign of the total momentum m_A v_A − m_B v_B."),
        'elastic-inelastic-confusion': (
            "This is A's velocity after an elastic collision: here the trolleys stick together and share one velocity."),
        'one-mass-only': (
            'The trolleys move off together: divide the total momentum by m_A + m_B, not by m_A.'),
    }
    title = "Perfectly inelastic head-on collision: common velocity"
    topic = LIN
    tags = ("momentum", "collision")
    params = (
        Param("m1", "kg", 0.5, 5.0, 0.1, symbol="m_A"),
        Param("v1", "m/s", 1.0, 10.0, 0.5, symbol="v_A"),
        Param("m2", "kg", 0.5, 5.0, 0.1, symbol="m_B"),
        Param("v2", "m/s", 1.0, 10.0, 0.5, symbol="v_B", description="speed of B towards A"),
    )
    answer_unit = "m/s"
    answer_symbol = "V"
    symbol_units = {"m1": "kg", "m2": "kg", "v1": "m/s", "v2": "m/s"}
    rules = NumericRules(lower=None)

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        m1, v1, m2, v2 = (float(p[k]) for k in ("m1", "v1", "m2", "v2"))
        return abs(m1 * v1 - m2 * v2) / (m1 + m2) >= 0.3

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        m1, m2, v1, v2 = sp.symbols("m1 m2 v1 v2", positive=True)
        p = m1 * v1 - m2 * v2  # B moves towards A: its velocity is −v2
        return {
            "answer": p / (m1 + m2),
            "p": p,
            "d:momentum-not-vector": (m1 * v1 + m2 * v2) / (m1 + m2),
            "d:wrong-sign": -p / (m1 + m2),
            "d:elastic-inelastic-confusion": ((m1 - m2) * v1 - 2 * m2 * v2) / (m1 + m2),
            "d:one-mass-only": p / m1,
        }, ("m1", "m2", "v1", "v2")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return (
            f"A trolley A of mass ${self.show(p, 'm1')}$ moving at ${self.show(p, 'v1')}$ "
            f"collides head-on with a trolley B of mass ${self.show(p, 'm2')}$ moving towards it "
            f"at ${self.show(p, 'v2')}$. The trolleys stick together. Taking A's original "
            "direction of motion as positive, find the velocity $V$ of the pair just after "
            "the collision (no external horizontal force acts)."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        # the sign says which way the pair moves: only the sentence that applies is written
        direction = (
            "$V$ is negative: the pair moves in B's original direction."
            if v["answer"] < 0
            else "$V$ is positive: the pair moves on in A's original direction."
        )
        return (
            Worked()
            .text("No external force acts, so the total linear momentum is conserved:")
            .eq(r"m_A v_A + m_B(-v_B) = (m_A + m_B)\,V")
            .eq(r"V = \frac{m_A v_A - m_B v_B}{m_A + m_B}")
            .sub(
                "V",
                rf"\frac{{({self.show(p, 'm1')})({self.show(p, 'v1')}) - "
                rf"({self.show(p, 'm2')})({self.show(p, 'v2')})}}"
                rf"{{{self.show(p, 'm1')} + {self.show(p, 'm2')}}}",
                qty(v["answer"], "m/s"),
            )
            .text(direction)
        )


class Explosion(FormulaGenerator):
    id = "momentum.explosion"
    feedback = {
        'whole-mass-used': 'This divides by the whole mass M: the other fragment has mass M − m₁.',
        'inverted-ratio': 'The masses are swapped: m₁v₁ = (M − m₁)v₂ gives v₂ = m₁v₁/(M − m₁).',
        'doubled': (
            'This is twice the speed: the momenta m₁v₁ and (M − m₁)v₂ are equal, with no factor 2.'),
        'momentum-not-vector': (
            'Equal and opposite momenta, not equal speeds: the fragments have different masses.'),
    }
    title = "Explosion of a body at rest: speed of the second fragment"
    topic = LIN
    tags = ("momentum", "explosion")
    params = (
        Param("M", "kg", 2.0, 20.0, 0.5, symbol="M"),
        Param("m1", "kg", 0.5, 10.0, 0.5, symbol="m_1"),
        Param("v1", "m/s", 5.0, 50.0, 1.0, symbol="v_1"),
    )
    answer_unit = "m/s"
    answer_symbol = "v_2"
    symbol_units = {"M": "kg", "m1": "kg", "v1": "m/s"}

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        return float(p["m1"]) <= 0.8 * float(p["M"])

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        M, m1, v1 = sp.symbols("M m1 v1", positive=True)
        return {
            "answer": m1 * v1 / (M - m1),
            "d:whole-mass-used": m1 * v1 / M,
            "d:inverted-ratio": (M - m1) * v1 / m1,
            "d:doubled": 2 * m1 * v1 / (M - m1),
            "d:momentum-not-vector": v1,
        }, ("M", "m1", "v1")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return (
            f"A body of mass ${self.show(p, 'M')}$ at rest explodes into two fragments. "
            f"One fragment, of mass ${self.show(p, 'm1')}$, flies off at ${self.show(p, 'v1')}$. "
            "Find the speed $v_2$ of the other fragment."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return (
            Worked()
            .text("The momentum before the explosion is zero and no external force acts:")
            .eq(r"0 = m_1 \vec v_1 + (M - m_1)\,\vec v_2 \quad\Rightarrow\quad v_2 = \frac{m_1 v_1}{M - m_1}")
            .sub(
                "v_2",
                rf"\frac{{({self.show(p, 'm1')})({self.show(p, 'v1')})}}"
                rf"{{{self.show(p, 'M')} - {self.show(p, 'm1')}}}",
                qty(v["answer"], "m/s"),
            )
            .text("The second fragment moves opposite to the first.")
        )


class CentreOfMassVelocity(FormulaGenerator):
    id = "momentum.com-velocity"
    feedback = {
        'mass-not-weighted': (
            'This is the plain average of the velocities: weight each by its mass, V = Σmᵢvᵢ/Σmᵢ.'),
        'momentum-not-vector': (
            "This adds the particles' momenta as magnitudes: velocities are vectors, add their components."),
        'total-momentum-for-velocity': (
            'This is |P| = |Σmᵢvᵢ|: divide by the total mass M to get the speed of the centre of mass.'),
    }
    title = "Velocity of the centre of mass of three particles (2D)"
    topic = SYS
    tags = ("momentum", "centre-of-mass")
    params = (
        Param("m1", "kg", 0.5, 5.0, 0.5, symbol="m_1"),
        Param("m2", "kg", 0.5, 5.0, 0.5, symbol="m_2"),
        Param("m3", "kg", 0.5, 5.0, 0.5, symbol="m_3"),
        *(Param(f"v{i}{c}", "m/s", -6.0, 6.0, 1.0, symbol=f"v_{{{i}{c}}}")
          for i in (1, 2, 3) for c in ("x", "y")),
    )
    answer_unit = "m/s"
    answer_symbol = "V_{cm}"
    symbol_units = {
        **{f"m{i}": "kg" for i in (1, 2, 3)},
        **{f"v{i}{c}": "m/s" for i in (1, 2, 3) for c in "xy"},
    }

    _ARGS = ("m1", "m2", "m3", "v1x", "v1y", "v2x", "v2y", "v3x", "v3y")

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        m = [float(p[f"m{i}"]) for i in (1, 2, 3)]
        px = sum(m[i] * float(p[f"v{i + 1}x"]) for i in range(3))
        py = sum(m[i] * float(p[f"v{i + 1}y"]) for i in range(3))
        speeds = [abs(float(p[f"v{i}x"])) + abs(float(p[f"v{i}y"])) for i in (1, 2, 3)]
        return (px * px + py * py) ** 0.5 / sum(m) >= 0.3 and min(speeds) > 0

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        syms = sp.symbols(" ".join(self._ARGS), real=True)
        m = syms[:3]
        vx = syms[3::2]
        vy = syms[4::2]
        M = sum(m)
        px = sum(mi * v for mi, v in zip(m, vx, strict=True))
        py = sum(mi * v for mi, v in zip(m, vy, strict=True))
        speed_sum = sum(mi * sp.sqrt(a**2 + b**2) for mi, a, b in zip(m, vx, vy, strict=True))
        return {
            "answer": sp.sqrt(px**2 + py**2) / M,
            "Vx": px / M,
            "Vy": py / M,
            "d:mass-not-weighted": sp.sqrt(sum(vx) ** 2 + sum(vy) ** 2) / 3,
            "d:momentum-not-vector": speed_sum / M,
            "d:total-momentum-for-velocity": sp.sqrt(px**2 + py**2),
        }, self._ARGS

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        parts = []
        for i in (1, 2, 3):
            vx, vy = int(float(p[f"v{i}x"])), int(float(p[f"v{i}y"]))
            parts.append(
                f"$m_{i} = {self.show(p, f'm{i}')}$ with $\\vec v_{i} = ({vx}, {vy})\\ \\mathrm{{m/s}}$"
            )
        return (
            "Three particles move in the $xy$-plane: " + "; ".join(parts) + ". "
            "Find the speed $V_{cm}$ of their centre of mass."
        )

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return (
            Worked()
            .eq(r"\vec V_{cm} = \frac{\sum_i m_i \vec v_i}{\sum_i m_i} = \frac{\vec P}{M}")
            .sub(r"\vec V_{cm}", r"\frac{\vec P}{M}",
                 rf"({qty(v['Vx'], '', 3)},\ {qty(v['Vy'], '', 3)})\ \mathrm{{m/s}}")
            .sub("V_{cm}", r"\sqrt{V_x^2 + V_y^2}", qty(v["answer"], "m/s"))
        )


GENERATORS = (InelasticCollision, Explosion, CentreOfMassVelocity)

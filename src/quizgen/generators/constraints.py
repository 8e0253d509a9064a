"""Constraints: degrees of freedom (3N − k, rigid bodies 6) and classification of a generated
constraint (holonomic / non-holonomic × scleronomous / rheonomous)."""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping
from dataclasses import dataclass
from typing import Any

import sympy as sp

from quizgen.generators.base import STANDARD_GRAVITY, Param, ParamValue
from quizgen.generators.kit import ConceptChoiceGenerator, FormulaGenerator
from quizgen.generators.options import NumericCandidate, NumericRules, TextCandidate
from quizgen.generators.solution import Worked

DOF = "classical-mechanics/constraints/degrees-of-freedom"
CLASSIFY = "classical-mechanics/constraints/classification"

_SCENARIOS = ("space", "plane", "rigid")


#: Feedback per scenario: the counting rule of *this* system (3N − k in space, 2N − k in a
#: plane, 6 per free rigid body).
_DOF_FEEDBACK: dict[str, dict[str, str]] = {
    "space": {
        "3N-plus-k": "Each independent holonomic constraint removes one degree of freedom: "
                     "n = 3N − k, not 3N + k.",
        "constraints-ignored": "3N counts the coordinates of the free particles; the k "
                               "constraints must still be subtracted: n = 3N − k.",
        "plane-for-space": "The particles move in space, so each has 3 coordinates, not 2: "
                           "n = 3N − k.",
    },
    "plane": {
        "3N-plus-k": "Each independent holonomic constraint removes one degree of freedom: "
                     "n = 2N − k, not 2N + k.",
        "constraints-ignored": "2N counts the coordinates of the particles in the plane; the k "
                               "constraints must still be subtracted: n = 2N − k.",
        "space-for-plane": "The particles are confined to a plane, so each has 2 coordinates, "
                           "not 3: n = 2N − k.",
    },
    "rigid": {
        "rigid-body-3-dof": "A free rigid body has 6 degrees of freedom (3 translations and 3 "
                            "rotations), not 3 like a point particle: n = 6R + 3N − k.",
        "3N-plus-k": "Each independent holonomic constraint removes one degree of freedom: "
                     "n = 6R + 3N − k, not 6R + 3N + k.",
        "constraints-ignored": "6R + 3N counts the free coordinates of the bodies and "
                               "particles; the k constraints must still be subtracted: "
                               "n = 6R + 3N − k.",
    },
}


class DegreesOfFreedom(FormulaGenerator):
    id = "constraints.degrees-of-freedom"
    title = "Degrees of freedom: 3N − k (2N − k in a plane; 6 per rigid body)"
    topic = DOF
    tags = ("degrees-of-freedom", "constraints")
    bloom = "apply"
    params = (
        Param("scenario", choices=_SCENARIOS),
        Param("N", "", 1.0, 8.0, 1.0, symbol="N"),
        Param("R", "", 1.0, 4.0, 1.0, symbol="R", description="rigid bodies (scenario rigid)"),
        Param("k", "", 0.0, 6.0, 1.0, symbol="k"),
    )
    answer_unit = ""
    answer_symbol = "n"
    sig = 3
    tol_rel = 0.0
    rules = NumericRules(lower=0.0, strict_lower=True, integer=True)
    symbol_units = {"N": "", "R": "", "k": ""}

    def structure(self, params: Mapping[str, ParamValue]) -> Hashable:
        return str(params["scenario"])

    def structures(self) -> tuple[Hashable, ...]:
        return _SCENARIOS

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        n, r, k = int(float(p["N"])), int(float(p["R"])), int(float(p["k"]))
        coords = {"space": 3 * n, "plane": 2 * n, "rigid": 6 * r + 3 * n}[str(p["scenario"])]
        return k >= 1 and coords - k >= 1 and (str(p["scenario"]) != "plane" or n >= 2)

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        N, R, k = sp.symbols("N R k", nonnegative=True)
        if structure == "space":
            out = {"answer": 3 * N - k, "d:3N-plus-k": 3 * N + k,
                   "d:constraints-ignored": 3 * N, "d:plane-for-space": 2 * N - k}
        elif structure == "plane":
            out = {"answer": 2 * N - k, "d:3N-plus-k": 2 * N + k,
                   "d:constraints-ignored": 2 * N, "d:space-for-plane": 3 * N - k}
        else:
            out = {"answer": 6 * R + 3 * N - k, "d:rigid-body-3-dof": 3 * R + 3 * N - k,
                   "d:3N-plus-k": 6 * R + 3 * N + k, "d:constraints-ignored": 6 * R + 3 * N}
        return dict(out), ("N", "R", "k")

    def candidates(
        self, params: Mapping[str, ParamValue], values: Mapping[str, float]
    ) -> list[NumericCandidate]:
        fb = _DOF_FEEDBACK[str(params["scenario"])]
        return self._fill_feedback(params, [NumericCandidate(v, name[2:], fb[name[2:]])
                for name, v in values.items() if name.startswith("d:")])

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        n, r, k = int(float(p["N"])), int(float(p["R"])), int(float(p["k"]))
        s = "" if n == 1 else "s"
        cons = f"{k} independent holonomic constraint{'' if k == 1 else 's'}"
        if p["scenario"] == "space":
            body = f"A system of {n} particle{s} moving freely in space is subject to {cons}."
        elif p["scenario"] == "plane":
            body = f"A system of {n} particles confined to move in a plane is subject to {cons}."
        else:
            rb = "rigid body" if r == 1 else "rigid bodies"
            body = (f"A mechanical system consists of {r} free {rb} and {n} point particle{s} "
                    f"moving in space, subject to {cons}.")
        return body + " How many degrees of freedom (independent generalised coordinates) does it have?"

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        n, r, k = int(float(p["N"])), int(float(p["R"])), int(float(p["k"]))
        ans = int(round(v["answer"]))
        w = Worked().text("Each independent holonomic constraint removes one coordinate.")
        if p["scenario"] == "space":
            return w.sub("n", "3N - k", f"3({n}) - {k} = {ans}")
        if p["scenario"] == "plane":
            return w.sub("n", "2N - k", f"2({n}) - {k} = {ans}")
        return (w.text("A free rigid body has 6 degrees of freedom (3 translations, 3 rotations).")
                .sub("n", "6R + 3N - k", f"6({r}) + 3({n}) - {k} = {ans}"))


@dataclass(frozen=True)
class _Template:
    tex: Callable[[Mapping[str, ParamValue]], str]
    description: str
    holonomic: bool
    rheonomous: bool


def _f(p: Mapping[str, ParamValue], name: str) -> str:
    return f"{float(p[name]):g}"


def _omega_t(p: Mapping[str, ParamValue]) -> str:
    """ω t as printed: ``t`` alone when ω = 1 rad/s (never "1 t")."""
    w = float(p["omega"])
    return "t" if w == 1 else f"{w:g}\\,t"


def _coef(p: Mapping[str, ParamValue], name: str) -> str:
    """A coefficient as printed: nothing for 1."""
    v = float(p[name])
    return "" if v == 1 else f"{v:g}"


def _rate_t(p: Mapping[str, ParamValue], name: str) -> str:
    """u t as printed (``t`` alone for a coefficient 1)."""
    v = float(p[name])
    return "t" if v == 1 else f"{v:g}\\,t"


#: The shaken table: the particle stays on it (so z = L cos ωt holds) only while the table's
#: downward acceleration L ω² cos ωt never exceeds g, i.e. L ω² ≤ g.
SHAKEN_TABLE = 7
G = STANDARD_GRAVITY

_TEMPLATES: tuple[_Template, ...] = (
    _Template(lambda p: f"x^{{2}} + y^{{2}} - {_f(p, 'L')}^{{2}} = 0",
              "the bob of a pendulum on a rigid rod, moving in the $xy$-plane", True, False),
    _Template(lambda p: f"x^{{2}} + y^{{2}} + z^{{2}} - {_f(p, 'L')}^{{2}} = 0",
              "a bead held on the surface of a fixed sphere", True, False),
    _Template(lambda p: f"y - x\\tan({_omega_t(p)}) = 0",
              "a bead on a straight wire that turns about the $z$-axis", True, True),
    _Template(lambda p: f"x^{{2}} + y^{{2}} - ({_f(p, 'L')} + {_rate_t(p, 'u')})^{{2}} = 0",
              "a pendulum bob whose string is paid out at a steady rate", True, True),
    _Template(lambda p: f"x^{{2}} + y^{{2}} + z^{{2}} - {_f(p, 'L')}^{{2}} \\ge 0",
              "a particle placed on top of a fixed sphere, free to slide off", False, False),
    _Template(lambda p: f"dx - {_coef(p, 'L')}\\sin\\theta\\,d\\phi = 0,\\quad "
                        f"dy + {_coef(p, 'L')}\\cos\\theta\\,d\\phi = 0",
              "a vertical disc rolling without slipping on a horizontal plane", False, False),
    _Template(lambda p: f"x^{{2}} + y^{{2}} + z^{{2}} - ({_f(p, 'L')} + {_rate_t(p, 'u')})^{{2}} \\ge 0",
              "a particle outside a balloon that is being inflated", False, True),
    _Template(lambda p: f"z - {_f(p, 'L')}\\cos({_omega_t(p)}) = 0",
              "a particle resting on a horizontal table that is shaken up and down, gently "
              "enough that it never leaves the table", True, True),
    _Template(lambda p: f"y - x\\tan {_f(p, 'alpha')}^\\circ = 0",
              "a particle sliding on a fixed inclined plane", True, False),
)


def classification_feedback(holonomic: bool, rheonomous: bool) -> tuple[str, str]:
    """Feedback on misjudging (time dependence, holonomy) of *this* constraint."""
    time = ("The time t appears explicitly in this constraint, so it is rheonomous, not "
            "scleronomous." if rheonomous else
            "The time t does not appear in this constraint, so it is scleronomous, not "
            "rheonomous.")
    holo = ("This constraint is an equation between the coordinates (and t), "
            "f(r, t) = 0, so it is holonomic." if holonomic else
            "This constraint is an inequality or a non-integrable relation between "
            "differentials, not an equation f(r, t) = 0, so it is non-holonomic.")
    return time, holo


def _label(holonomic: bool, rheonomous: bool) -> str:
    return (("Holonomic" if holonomic else "Non-holonomic") + " and "
            + ("rheonomous" if rheonomous else "scleronomous"))


class ConstraintClassification(ConceptChoiceGenerator):
    id = "constraints.classification"
    title = "Classify a constraint: holonomic or not, scleronomous or rheonomous"
    topic = CLASSIFY
    tags = ("constraints", "classification")
    params = (
        Param("template", choices=tuple(range(len(_TEMPLATES)))),
        Param("L", "m", 0.5, 2.0, 0.1, symbol="L"),
        Param("omega", "rad/s", 0.5, 5.0, 0.5, symbol="\\omega"),
        Param("u", "m/s", 0.1, 1.0, 0.1, symbol="u"),
        Param("alpha", "deg", 15.0, 60.0, 5.0, symbol="\\alpha"),
    )

    def _t(self, p: Mapping[str, ParamValue]) -> _Template:
        return _TEMPLATES[int(p["template"])]

    def constraints_ok(self, p: Mapping[str, ParamValue]) -> bool:
        if int(p["template"]) == SHAKEN_TABLE:  # otherwise the particle leaves the table
            return float(p["L"]) * float(p["omega"]) ** 2 <= G
        return True

    def choices(self, params: Mapping[str, ParamValue]) -> tuple[str, list[TextCandidate]]:
        t = self._t(params)
        h, r = t.holonomic, t.rheonomous
        time_fb, holo_fb = classification_feedback(h, r)
        return _label(h, r), [
            TextCandidate(_label(h, not r), "rheonomous-scleronomous-swap", time_fb),
            TextCandidate(_label(not h, r), "holonomy-misjudged", holo_fb),
            TextCandidate(_label(not h, not r), "holonomic-vs-scleronomous",
                          f"Both halves are wrong. {holo_fb} {time_fb}"),
        ]

    def stem(self, params: Mapping[str, ParamValue]) -> str:
        t = self._t(params)
        return (f"The motion of {t.description} is restricted by "
                f"$${t.tex(params)}$$ "
                "(lengths in metres, $t$ the time). How is this constraint classified?")

    def worked(self, params: Mapping[str, ParamValue]) -> Worked:
        t = self._t(params)
        w = Worked()
        if t.holonomic:
            w.text("The constraint is an equation $f(\\vec r_1, \\vec r_2, \\dots, t) = 0$ between "
                   "the coordinates (and possibly time): it is **holonomic**.")
        else:
            w.text("The constraint is an inequality or a non-integrable relation between "
                   "differentials, not an equation $f(\\vec r, t) = 0$: it is **non-holonomic**.")
        if t.rheonomous:
            w.text("The time $t$ appears explicitly: it is **rheonomous**.")
        else:
            w.text("The time does not appear explicitly: it is **scleronomous**.")
        return w


GENERATORS = (DegreesOfFreedom, ConstraintClassification)

"""Small, fixed items and a fake generator for the paper tests (independent of the shipped bank)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from quizgen.domain import Item, parse_item
from quizgen.domain.figure import Arrow, Circle, Figure, Label, Line
from quizgen.errors import NotFoundError
from quizgen.generators.base import Form, Generator, Param, ParamValue, Solution


def _sc(id_: str, stem: str, options: list[str], correct: int, **extra: Any) -> Item:
    opts: list[dict[str, Any]] = [{"text": t, "correct": k == correct} for k, t in enumerate(options)]
    for k in extra.pop("fixed", ()):
        opts[k]["fixed_position"] = True
    return parse_item({"id": id_, "type": "single_choice", "stem": stem, "options": opts,
                       "topic": extra.pop("topic", "test/mechanics"), **extra})


ITEMS: list[Item] = [
    _sc("t-theta", "A pendulum obeys $\\ddot\\theta + \\frac{g}{l}\\theta = 0$. Its period is",
        ["$2\\pi\\sqrt{l/g}$", "$\\pi\\sqrt{l/g}$", "$2\\pi\\sqrt{g/l}$", "$\\sqrt{l/g}$"], 0,
        explanation="Compare with $\\ddot x + \\omega^2 x = 0$: $\\omega = \\sqrt{g/l}$.",
        difficulty=2, tags=["pendulum"]),
    _sc("t-both", "Which quantities are conserved in an elastic collision?",
        ["Momentum", "Kinetic energy", "Both (a) and (b)", "Neither (a) nor (b)"], 2,
        fixed=(2, 3), difficulty=1, tags=["collisions"]),
    _sc("t-symbols", "Which expression is the curl of $\\vec F$?",
        ["$\\nabla \\times \\vec{F}$", "$\\nabla \\cdot \\vec{F}$", "$\\partial F/\\partial t$",
         "$\\sum_i F_i$"], 0, difficulty=2),
    _sc("t-all", "A conservative force has",
        ["zero curl", "a potential", "path-independent work", "All of these"], 3,
        fixed=(3,), difficulty=1),
    _sc("t-order", "Rank from smallest to largest: the steps of the method are",
        ["first", "second", "third"], 1, shuffle=False),
    _sc("t-escape", "Text with <b>markup</b> & an ampersand <font size=30>x</font>",
        ["<i>one</i>", "two & three", "four", "five"], 1),
    parse_item({"id": "t-tf", "type": "true_false", "stem": "Holonomic constraints can be "
                "written as equations.", "answer": {"value": True}}),
    parse_item({"id": "t-num", "type": "numeric", "stem": "A $2\\,\\mathrm{kg}$ mass falls "
                "freely. Find its weight.", "answer": {"value": 19.6, "unit": "N",
                                                       "tolerance_rel": 0.01},
                "explanation": "$W = mg = 2 \\times 9.8 = 19.6\\,\\mathrm{N}$."}),
    parse_item({"id": "t-mc", "type": "multiple_choice", "stem": "Select the scalars.",
                "options": [{"text": "mass", "correct": True}, {"text": "velocity"},
                            {"text": "energy", "correct": True}, {"text": "force"}]}),
    parse_item({"id": "t-short", "type": "short_answer", "stem": "Name the principle that turns "
                "dynamics into statics.", "answer": {"accepted": ["D'Alembert's principle"]}}),
    parse_item({"id": "t-match", "type": "matching", "stem": "Match each quantity to its unit.",
                "answer": {"pairs": [{"prompt": "force", "match": "N"},
                                     {"prompt": "energy", "match": "J"},
                                     {"prompt": "power", "match": "W"}]}}),
    parse_item({"id": "t-essay", "type": "essay", "stem": "Derive Lagrange's equations from "
                "D'Alembert's principle.", "answer": {"grader_info": "Needs virtual work."}}),
]

BANK = "testbank"


def by_id(item_id: str) -> Item:
    return next(it for it in ITEMS if it.id == item_id)


class FakeGenerator(Generator):
    """A projectile-ish family on a small grid (6 × 3 = 18 distinct parameter sets)."""

    id = "fake.drop"
    version = "1"
    title = "Dropped ball"
    topic = "test/mechanics/falling"
    params = (Param("h", unit="m", low=1, high=6, step=1), Param("g", choices=(9.8, 9.81, 10.0)))

    def solve(self, params: Mapping[str, ParamValue]) -> Solution:
        h, g = float(params["h"]), float(params["g"])
        return Solution(answer=(2 * g * h) ** 0.5, unit="m/s", steps=("$v = \\sqrt{2gh}$",))

    def build(self, params: Mapping[str, ParamValue], solution: Solution, form: Form,
              rng: np.random.Generator) -> Item:
        h, g = params["h"], params["g"]
        v = float(solution.answer)
        fig = Figure(width=4, height=4, caption="Falling ball", elements=[
            Line(start=(0.5, 0.5), end=(3.5, 0.5), width=2),
            Circle(center=(2, 3.3), radius=0.25, fill="#888888"),
            Arrow(start=(2, 3), end=(2, 1)),
            Label(at=(2.3, 2), text=f"$h = {h}\\,\\mathrm{{m}}$", anchor="left"),
        ])
        stem = f"A ball is dropped from $h = {h}\\,\\mathrm{{m}}$ with $g = {g}$. Find its speed."
        expl = f"$v = \\sqrt{{2gh}} = {v:.3g}\\,\\mathrm{{m/s}}$."
        if form == "numeric":
            return parse_item({"type": "numeric", "stem": stem, "explanation": expl,
                               "answer": {"value": round(v, 4), "unit": "m/s",
                                          "tolerance_rel": 0.01}, "figure": fig.model_dump()})
        opts = [f"${v * f:.3g}\\,\\mathrm{{m/s}}$" for f in (1.0, 0.5, 2.0, 1.5)]
        return parse_item({"type": "single_choice", "stem": stem, "explanation": expl,
                           "figure": fig.model_dump(),
                           "options": [{"text": t, "correct": k == 0} for k, t in enumerate(opts)]})


class FakeRegistry:
    """Stands in for ``quizgen.generators.registry`` in assembly tests."""

    def __init__(self, *gens: Generator) -> None:
        self.gens = {g.id: g for g in gens}

    def get_generator(self, gen_id: str) -> Generator:
        try:
            return self.gens[gen_id]
        except KeyError:
            raise NotFoundError(f"no generator {gen_id!r}") from None


def small_spec_data(**overrides: Any) -> dict[str, Any]:
    data: dict[str, Any] = {
        "title": "Mechanics Quiz",
        "institution": "Test University",
        "course": "Physics 101",
        "paper_code": "PHY101",
        "duration_minutes": 20,
        "instructions": ["Answer **all** questions."],
        "sets": 2,
        "seed": 7,
        "negative_marking": {"fraction": 0.25},
        "sections": [
            {"title": "Objective", "bank": BANK, "count": len(ITEMS), "marks": 1},
            {"title": "Problems", "generator": "fake.drop", "count": 2, "marks": 2},
        ],
    }
    data.update(overrides)
    return data

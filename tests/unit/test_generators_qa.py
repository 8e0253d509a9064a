"""The stress checker catches what it must: wrong dimensions, biased key position, bad options;
figures and worked solutions are built from the variant's parameters."""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from typing import Any

import numpy as np
import sympy as sp

from quizgen.domain import Figure
from quizgen.generators import figures
from quizgen.generators.base import Param, ParamValue
from quizgen.generators.kit import FormulaGenerator
from quizgen.generators.options import OptionSet
from quizgen.generators.qa import check_generator, chi2_uniform_p
from quizgen.generators.solution import Worked


class _Toy(FormulaGenerator):
    id = "test.toy"
    title = "toy"
    topic = "classical-mechanics/virtual-work"
    params = (Param("m", "kg", 1.0, 9.0, 1.0), Param("g0", "m/s^2", 9.0, 10.0, 0.5))
    answer_unit = "N"
    symbol_units = {"m": "kg", "g0": "m/s^2"}

    def derive(self, structure: Hashable) -> tuple[dict[str, Any], tuple[str, ...]]:
        m, g0 = sp.symbols("m g0", positive=True)
        return {"answer": m * g0, "d:doubled": 2 * m * g0, "d:missing-half": m * g0 / 2,
                "d:mass-for-weight": m}, ("m", "g0")

    def stem(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> str:
        return f"Weight of {p['m']} kg?"

    def worked(self, p: Mapping[str, ParamValue], v: Mapping[str, float]) -> Worked:
        return Worked().eq("W = m g")


class _WrongUnit(_Toy):
    id = "test.wrong-unit"
    answer_unit = "m/s"  # m g0 is a force, not a speed


class _Biased(_Toy):
    id = "test.biased"

    def _build(self, params: Mapping[str, ParamValue], solution: Any, form: Any,
               rng: np.random.Generator) -> Any:
        item, oset = super()._build(params, solution, form, rng)
        if oset is None:
            return item, oset
        opts = sorted(oset.options, key=lambda o: not o.correct)  # key always first
        values = tuple(sorted(oset.values, key=lambda v: v != oset.values[oset.key_index]))
        return item.model_copy(update={"options": opts}), OptionSet(
            opts, 0, "numeric", values, oset.rules, oset.misconceptions)


def test_healthy_generator_passes() -> None:
    results = check_generator(_Toy(), 200)
    assert [r.form for r in results] == ["mcq", "numeric"]
    assert all(r.ok for r in results), [r.failures for r in results]


def test_dimension_error_is_reported() -> None:
    results = check_generator(_WrongUnit(), 5)
    assert not any(r.ok for r in results)
    assert "dimension" in results[0].failures[0]


def test_biased_key_position_fails_chi2() -> None:
    (mcq,) = check_generator(_Biased(), 200, forms=["mcq"])
    assert not mcq.ok and mcq.key_counts[0] == 200
    assert any("uniform" in f for f in mcq.failures)


def test_chi2_helper() -> None:
    assert chi2_uniform_p([250, 250, 250, 250]) > 0.99
    assert chi2_uniform_p([400, 200, 200, 200]) < 1e-6


def _labels(fig: Figure) -> str:
    return " ".join(e.text for e in fig.elements if e.kind == "label")


def test_figures_follow_parameters() -> None:
    assert "1.25" in _labels(figures.pendulum(1.25, 8.0)) and "8" in _labels(figures.pendulum(1.25, 8.0))
    at = figures.atwood(3.0, 1.5)
    assert "3" in _labels(at) and "1.5" in _labels(at)
    assert "250" in _labels(figures.spring_mass(250.0, 2.0, 0.05))
    assert "35" in _labels(figures.incline(35.0, 2.0, 1.0))
    ps = figures.particle_system([(0.1, 0.2), (-0.3, 0.0)], [1.0, 2.0], [(1.0, 0.0), (0.0, -1.0)])
    assert sum(e.kind == "circle" for e in ps.elements) == 2
    for fig in (at, ps):
        Figure.model_validate(fig.model_dump(mode="json"))
        assert fig.alt
        for e in fig.elements:
            for pt in [getattr(e, "start", None), getattr(e, "end", None), getattr(e, "center", None)]:
                if pt is not None:
                    assert -0.5 <= pt[0] <= fig.width + 0.5 and -0.5 <= pt[1] <= fig.height + 0.5


def test_worked_solution_has_equations_then_numbers() -> None:
    text = Worked().eq("a = b").sub("a", "2 + 3", "5").answer("a", "5").render()
    assert text.index("$$\na = b\n$$") < text.index("a = 2 + 3 = 5")
    assert text.endswith("**Answer:** $a = 5$")


def test_choice_params_display_their_own_precision() -> None:
    from quizgen.generators.base import Param as P

    assert P("g", "m/s^2", choices=(9.81,)).display_decimals == 2
    assert P("n", choices=(2, 3)).display_decimals == 0
    assert P("m", "kg", 0.5, 5.0, 0.5).display_decimals == 1


def test_key_slots_are_independent_across_generators() -> None:
    """Same seed, different generators: key slots agree about 1/4 of the time, not always."""
    from quizgen.domain import SingleChoiceItem
    from quizgen.generators.registry import get_generator

    a, b = get_generator("oscillator.equation"), get_generator("atwood.equation")
    same = 0
    for seed in range(200):
        ia, ib = a.generate(seed, 0, "mcq"), b.generate(seed, 0, "mcq")
        assert isinstance(ia, SingleChoiceItem) and isinstance(ib, SingleChoiceItem)
        same += ia.correct_index() == ib.correct_index()
    assert 20 <= same <= 80

"""Stress QA: the same checks as ``quizgen generators check`` with 1000 seeds per generator
and form (exceptions, non-finite/out-of-range answers, dimension checks, option validity,
key-position uniformity by χ², p < 0.001). Budget: ~10 s per generator on 2 cores."""

from __future__ import annotations

import time

import pytest

from quizgen.generators.qa import check_generator
from quizgen.generators.registry import get_generator, list_generators

SEEDS = 1000
IDS = [g.id for g in list_generators()]


@pytest.mark.slow
@pytest.mark.parametrize("gen_id", IDS)
def test_generator_survives_1000_seeds(gen_id: str) -> None:
    gen = get_generator(gen_id)
    t0 = time.process_time()  # CPU time: other jobs on a shared runner do not count
    results = check_generator(gen, SEEDS)
    elapsed = time.process_time() - t0
    assert results, "no form was checked"
    for r in results:
        assert r.ok, (r.form, r.failed_seeds, r.failures[:5], r.key_counts)
        if r.key_counts:
            assert sum(r.key_counts) == SEEDS
    assert elapsed < 30, f"{gen_id} used {elapsed:.1f} CPU s for {SEEDS} seeds per form"


# -- physical premises and rendering, checked on what the student reads ----------------------

import math  # noqa: E402
import re  # noqa: E402

from quizgen.domain import SingleChoiceItem  # noqa: E402
from quizgen.generators.kit import FormulaGenerator  # noqa: E402

G = 9.81
PREMISE_SEEDS = 400
_NUMBER = re.compile(r"(-?\s*\d+(?:\.\d+)?)(?:\s*\\times\s*10\^\{(-?\d+)\})?")


def _texts(item: object) -> list[str]:
    out = [getattr(item, "stem", ""), getattr(item, "explanation", "") or ""]
    for o in getattr(item, "options", None) or []:
        out += [o.text, o.feedback or ""]
    return out


def _printed_numbers(stem: str) -> list[float]:
    return [float(m.group(1).replace(" ", "")) * (10.0 ** int(m.group(2)) if m.group(2) else 1.0)
            for m in _NUMBER.finditer(stem)]


def _is_printed(value: float, printed: list[float]) -> bool:
    """``value`` is a printed number, up to a unit prefix, a degree→radian conversion or a
    small charge number (2e for an alpha particle); a coefficient ±1 is not printed."""
    if abs(value) == 1 or value == 0:
        return True
    for x in printed:
        for cand in [abs(x) * 10.0**k for k in range(-6, 7)] + [math.radians(abs(x)), 2 * abs(x)]:
            if math.isclose(cand, abs(value), rel_tol=1e-9):
                return True
    return False


#: Inputs the answer uses that the stem defines instead of printing (K(m) by its integral).
DERIVED_INPUTS = {"pendulum.large-amplitude-period": {"K"}}


@pytest.mark.slow
@pytest.mark.parametrize("gen_id", [g.id for g in list_generators()
                                    if isinstance(g, FormulaGenerator)])
def test_printed_data_reproduce_the_key(gen_id: str) -> None:
    """Every number the answer is computed from is printed in the stem as used, so a student
    working from the printed data gets the key to its last figure (not CODATA behind a
    rounded constant)."""
    gen = get_generator(gen_id)
    assert isinstance(gen, FormulaGenerator)
    form = "numeric" if "numeric" in gen.forms else "mcq"
    for seed in range(150):
        item = gen.generate(seed, 0, form)
        assert item.variant is not None
        p = dict(item.variant.params)
        compiled = gen.compiled(gen.structure(p))
        used = {str(s) for s in compiled.exprs["answer"].free_symbols} - DERIVED_INPUTS.get(
            gen_id, set())
        printed = _printed_numbers(item.stem)
        for name, value in zip(compiled.args, gen.si_args(p, compiled.args), strict=True):
            if name in used:
                assert _is_printed(value, printed), (seed, name, value, item.stem)


def test_cyclotron_frequency_from_the_printed_constants() -> None:
    """ω = |q|B/m from e, m and B as printed reproduces the key at its significant figures."""
    gen = get_generator("charged-particle.cyclotron-frequency")
    charge = {"electron": 1, "proton": 1, "deuteron": 1, "alpha": 2}
    for seed in range(200):
        item = gen.generate(seed, 0, "numeric")
        assert item.variant is not None and hasattr(item, "answer")
        e = re.search(r"\$e = " + _NUMBER.pattern, item.stem)
        m = re.search(r"\$m = " + _NUMBER.pattern, item.stem)
        b = re.search(r"\$B = (\d+(?:\.\d+)?)\\ \\mathrm\{mT\}", item.stem)
        assert e and m and b, item.stem
        ev = float(e.group(1)) * 10.0 ** int(e.group(2))
        mv = float(m.group(1)) * 10.0 ** int(m.group(2))
        omega = charge[str(item.variant.params["particle"])] * ev * float(b.group(1)) / 1000 / mv
        key = item.answer.value  # type: ignore[union-attr]
        sig = item.answer.sig_figs or 3  # type: ignore[union-attr]
        assert f"{omega:.{sig - 1}e}" == f"{key:.{sig - 1}e}", (seed, omega, key)


def test_pendulum_on_a_string_never_beyond_90_degrees() -> None:
    """A string's tension at release is m g cos θ₀: beyond 90° it would be negative (slack),
    so such amplitudes must be posed on a rigid rod."""
    gen = get_generator("pendulum.large-amplitude-period")
    rods = strings = 0
    for seed in range(PREMISE_SEEDS):
        item = gen.generate(seed, 0, "mcq")
        assert item.variant is not None
        theta0 = float(item.variant.params["theta0"])
        on_string, on_rod = "string" in item.stem.split("released")[0], "rigid rod" in item.stem
        assert on_string != on_rod, item.stem
        if on_string:
            strings += 1
            assert math.cos(math.radians(theta0)) >= -1e-12, (theta0, item.stem)
        else:
            rods += 1
        fig = item.figure
        assert fig is not None
        for el in fig.elements:  # the bob stays inside the figure, above the pivot too
            center = getattr(el, "center", None)
            if center is not None:
                assert 0 <= center[0] <= fig.width and 0 <= center[1] <= fig.height, (theta0, el)
    assert rods and strings


def test_shaken_table_keeps_the_particle_on_it() -> None:
    """z = L cos ωt holds (holonomic) only while the table's acceleration L ω² ≤ g."""
    gen = get_generator("constraints.classification")
    seen = 0
    for seed in range(PREMISE_SEEDS * 3):
        item = gen.generate(seed, 0, "mcq")
        m = re.search(r"z - (\d+(?:\.\d+)?)\\cos\((?:(\d+(?:\.\d+)?)\\,)?t\)", item.stem)
        if not m:
            continue
        seen += 1
        amplitude, omega = float(m.group(1)), float(m.group(2) or 1)
        assert amplitude * omega**2 <= G, (amplitude, omega, item.stem)
        assert isinstance(item, SingleChoiceItem)
        assert item.options[item.correct_index()].text == "Holonomic and rheonomous"
    assert seen >= 10


_BAD_RENDERING = {
    "½ times a bare number": re.compile(
        r"(\\tfrac\s*12|\\tfrac\{1\}\{2\}|\\frac\{1\}\{2\}|\\frac12|½)\s*(\\[,;!]|\\ |\s)*\d"),
    "coefficient 1 before a symbol": re.compile(
        r"(?<![\d.,_^{])1\s*(\\,|\\;|\\ )?\s*(t\b|[a-z]\b|\\dot|\\ddot|\\theta|\\omega|\\alpha"
        r"|\\beta|\\phi|\\cos|\\sin)(?!\s*=)"),  # "1 g = 0.001 kg" states a unit
    "a count with decimals": re.compile(r"\bn = \d+\.\d+"),
}


@pytest.mark.slow
@pytest.mark.parametrize("gen_id", IDS)
def test_no_unsimplified_rendering(gen_id: str) -> None:
    """No "½ 2 ṡ²", "1 t", "cos(1 t)" or "n = 9.00" in any stem, option, feedback or solution."""
    gen = get_generator(gen_id)
    for form in gen.forms:
        for seed in range(150):
            for text in _texts(gen.generate(seed, 0, form)):
                for name, pattern in _BAD_RENDERING.items():
                    hit = pattern.search(text)
                    assert not hit, (seed, form, name, text[max(0, hit.start() - 30):hit.end() + 30])


@pytest.mark.parametrize("gen_id", [g.id for g in list_generators()
                                    if type(g).__name__ == "DeclarativeGenerator"])
def test_declarative_stems_print_every_given_value_as_used(gen_id: str) -> None:
    """A YAML generator's answer is solved from its given parameters: each must be printed
    in the stem exactly as drawn (constants such as g are parameters too)."""
    gen = get_generator(gen_id)
    given = set(gen.compiled.spec.given or [p.name for p in gen.params])  # type: ignore[attr-defined]
    for seed in range(100):
        item = gen.generate(seed, 0, gen.forms[0])
        assert item.variant is not None
        printed = _printed_numbers(item.stem)
        for name, value in item.variant.params.items():
            if name in given and isinstance(value, int | float):
                assert any(math.isclose(float(value), x, rel_tol=1e-12) for x in printed) or \
                    _is_printed(float(value), printed), (seed, name, value, item.stem)

"""Hostile user-authored generators fail with an error within 2 s and harm nothing."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest
import sympy as sp

from quizgen.errors import LimitExceeded, ParseError, QuizgenError
from quizgen.generators.declarative import load_yaml_generator
from quizgen.symbolic.parse import parse_expression
from quizgen.symbolic.sandbox import run_limited

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "generators"
BUDGET_S = 2.0


@pytest.fixture(scope="module", autouse=True)
def _warm() -> None:
    """What a server does once at start-up (see ``declarative.warm_up``), outside the timings."""
    from quizgen.generators.declarative import warm_up
    from quizgen.symbolic.mechanics import warm_up as warm_mechanics

    warm_up()
    warm_mechanics()


def _children() -> set[int]:
    """PIDs of this process's living children (zombies included: not yet reaped)."""
    pids: set[int] = set()
    for task in Path(f"/proc/{os.getpid()}/task").iterdir():
        try:
            pids.update(int(p) for p in (task / "children").read_text().split())
        except OSError:
            continue
    return pids


def _no_children_left(before: set[int]) -> bool:
    """No child started since ``before`` is still there (a session's own servers may be)."""
    return not (_children() - before)


HOSTILE = [
    ("hostile-huge-exponent.yaml", ParseError, "exponent 387420489", 11),
    ("hostile-slow-solve.yaml", LimitExceeded, "longer than", 0),
    ("hostile-template-loop.yaml", ParseError, "loops not allowed", 13),
    ("hostile-attribute.yaml", ParseError, "attribute access not allowed", 12),
    ("hostile-alias-bomb.yaml", LimitExceeded, "YAML aliases", 8),
    ("hostile-grid.yaml", ParseError, "more than a million grid points", 6),
    ("hostile-distractor.yaml", ParseError, "unknown function 'factorial'", 14),
    ("hostile-unit.yaml", ParseError, "not allowed in a unit", 6),
]


@pytest.mark.parametrize(("name", "exc_type", "fragment", "line"), HOSTILE)
def test_hostile_generator_fails_fast(
    name: str, exc_type: type[QuizgenError], fragment: str, line: int
) -> None:
    source = (FIXTURES / name).read_text()
    before = _children()
    start = time.monotonic()
    with pytest.raises(exc_type) as info:
        load_yaml_generator(source, filename=name)  # untrusted: the default
    elapsed = time.monotonic() - start
    assert elapsed < BUDGET_S, f"{name} took {elapsed:.2f} s"
    msg = str(info.value)
    assert fragment in msg
    assert msg.startswith(f"{name}:{line}: " if line else f"{name}: "), msg
    assert _no_children_left(before)


def test_process_is_unharmed_afterwards() -> None:
    """After every hostile file, a normal user generator still loads and generates."""
    for name, *_ in HOSTILE:
        with pytest.raises(QuizgenError):
            load_yaml_generator((FIXTURES / name).read_text(), filename=name)
    gen = load_yaml_generator(
        (FIXTURES / "good-inline.yaml").read_text(), filename="ok.yaml", timeout_s=20
    )
    assert gen.generate(1).stem
    assert parse_expression("x + 1", ["x"]) == sp.Symbol("x") + 1


def test_oversized_file_is_refused() -> None:
    big = "schema: quizgen-generator/1\n" + "# pad\n" * 60_000
    start = time.monotonic()
    with pytest.raises(LimitExceeded, match="larger than"):
        load_yaml_generator(big, filename="big.yaml")
    assert time.monotonic() - start < BUDGET_S


# -- the sandbox itself ---------------------------------------------------------------------


def _power_tower() -> object:
    # what a model that slipped past the parser could ask for: 9**9**9 built by hand
    return sp.Integer(9) ** (sp.Integer(9) ** 9)


def _factorial() -> object:
    return sp.factorial(10**9).evalf(20)


def _allocate() -> object:
    return bytearray(8 * 1024**3)


def _spin() -> object:
    while True:
        pass


@pytest.mark.parametrize("fn", [_power_tower, _factorial, _allocate, _spin])
def test_run_limited_stops_runaway_work(fn: object) -> None:
    before = _children()
    start = time.monotonic()
    with pytest.raises(LimitExceeded):
        run_limited(fn, timeout_s=1.0, memory_mb=256)  # type: ignore[arg-type]
    assert time.monotonic() - start < 1.0 + 2.0  # stopped at its time box (slack for a loaded machine)
    assert _no_children_left(before)


def test_run_limited_stops_a_runaway_template_render() -> None:
    """The jinja2 sandbox has no time limit of its own; the worker does."""
    from jinja2.sandbox import ImmutableSandboxedEnvironment

    template = ImmutableSandboxedEnvironment().from_string(
        "{% for a in range(100000) %}{% for b in range(100000) %}{% endfor %}{% endfor %}"
    )
    start = time.monotonic()
    with pytest.raises(LimitExceeded):
        run_limited(template.render, timeout_s=1.0)
    assert time.monotonic() - start < 1.0 + 2.0  # stopped at its time box (slack for a loaded machine)


def test_run_limited_returns_results_and_reraises_quizgen_errors() -> None:
    assert run_limited(parse_expression, "x^2 + 1", ["x"]) == sp.Symbol("x") ** 2 + 1
    with pytest.raises(ParseError) as info:
        run_limited(parse_expression, "2x", ["x"])
    assert info.value.column == 2 and "implicit multiplication" in info.value.message
    with pytest.raises(LimitExceeded, match="ZeroDivisionError"):
        run_limited(lambda: 1 / 0)
    with pytest.raises(LimitExceeded, match="cannot be sent back"):
        run_limited(lambda: (lambda: 1))
    with pytest.raises(ValueError):
        run_limited(int, timeout_s=0)


def test_untrusted_generators_evaluate_only_in_the_worker(monkeypatch: pytest.MonkeyPatch) -> None:
    """Loading and generating an uploaded generator compiles and evaluates none of its
    expressions in this process: each call is one limited worker, and the spies below (which
    a forked worker inherits, but whose records stay in the worker) see nothing here."""
    import quizgen.generators.declarative as declarative
    import quizgen.symbolic.sandbox as sandbox

    calls: list[str] = []
    here: list[str] = []
    real = sandbox.run_limited
    real_compile = declarative.compile_expr
    real_call = declarative._call

    def spy(fn, *args, **kwargs):  # type: ignore[no-untyped-def]
        calls.append(getattr(fn, "__name__", "?"))
        return real(fn, *args, **kwargs)

    def compile_spy(*args, **kwargs):  # type: ignore[no-untyped-def]
        here.append("compile")
        return real_compile(*args, **kwargs)

    def call_spy(*args, **kwargs):  # type: ignore[no-untyped-def]
        here.append("evaluate")
        return real_call(*args, **kwargs)

    monkeypatch.setattr(sandbox, "run_limited", spy)
    monkeypatch.setattr(declarative, "compile_expr", compile_spy)
    monkeypatch.setattr(declarative, "_call", call_spy)
    gen = load_yaml_generator(
        (FIXTURES / "good-inline.yaml").read_text(), filename="u.yaml", timeout_s=20
    )
    assert calls == ["_compile_untrusted", "_try_untrusted"]
    calls.clear()
    items = gen.generate_many(3, range(5))
    assert calls == ["_generate_in_worker"] and len(items) == 5
    assert gen.generate(3, 4).model_dump_json() == items[4].model_dump_json()
    assert here == []


def test_hostile_distractor_never_runs_in_the_server() -> None:
    """``sin(exp(exp(exp(3))))`` once hung the server in sympy's arbitrary-precision evalf."""
    text = (FIXTURES / "good-inline.yaml").read_text().replace(
        'expression: "2*m2*(g + a)/(g - a)"', 'expression: "sin(exp(exp(exp(3))))"')
    with pytest.raises(ParseError, match=r"^u\.yaml:24: distractor: the constant sin"):
        load_yaml_generator(text, filename="u.yaml", timeout_s=20)
    for text in ("exp(exp(exp(exp(1000)))) > m2", "m2 > exp(exp(exp(exp(1000))))"):
        with pytest.raises(ParseError, match="not a finite number"):
            load_yaml_generator(
                (FIXTURES / "good-inline.yaml").read_text().replace(
                    "distractors:", f"constraints: [{text!r}]\ndistractors:"),
                filename="u.yaml", timeout_s=20)


def test_constant_expressions_compile_without_arbitrary_precision() -> None:
    """A constant too large for a float compiles to nan (evalf of it would never end)."""
    from quizgen.symbolic.mechanics import compile_expr

    def compiled_values() -> list[float]:
        e = sp.exp
        out = []
        for expr in (sp.sin(e(e(e(3)))), e(e(e(e(1000)))), sp.sqrt(2) * sp.pi):
            out.append(complex(compile_expr(expr, ["x"], backend="math")(1.0)).real)
        return out

    import math

    bad1, bad2, good = run_limited(compiled_values, timeout_s=10)
    assert math.isnan(bad1) and math.isnan(bad2)
    assert good == float(sp.N(sp.sqrt(2) * sp.pi, 17))


def test_user_authored_lagrangian_is_parsed_and_derived_in_the_worker() -> None:
    from quizgen.symbolic.mechanics import derive_text

    d = derive_text(["theta"], "1/2*m*l^2*thetadot^2", "-m*g*l*cos(theta)",
                    parameters=["m", "g", "l"], timeout_s=20)
    th, g, l = sp.symbols("theta g l", real=True)  # noqa: E741
    assert sp.simplify(d.accelerations["theta"] + g / l * sp.sin(th)) == 0
    for text, exc_type in [("9**9**9*thetadot^2", ParseError), ("m*thetadot^2 + 2x", ParseError),
                           ("m*thetadot^2*(1 + sin(theta)^2)^40*exp(cos(theta)*thetadot)^3"
                            " + (thetadot*sin(theta))^999", LimitExceeded)]:
        start = time.monotonic()
        with pytest.raises(exc_type):
            derive_text(["theta"], text, "-m*g*l*cos(theta)^50", parameters=["m", "g", "l"],
                        timeout_s=1.5)
        assert time.monotonic() - start < 1.5 + 3.0  # stopped at its time box, not after

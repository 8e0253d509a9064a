"""Generator benchmark: ``python benchmarks/generators.py [--quick]``.

Prints, side by side in one run:

* per generator: cold derivation time (caches cleared, first variant) and warm items/s per form
  (complete items: parameters drawn, answer evaluated, options validated, solution written);
* answer evaluation on the same expression: naive ``expr.subs(...).evalf()`` vs our compiled
  scalar path vs a numpy batch of 100k variants.
"""

from __future__ import annotations

import argparse
import importlib
import time
from typing import Any

import numpy as np
import sympy as sp


def _clear_derivation_caches() -> None:
    from quizgen.generators import builtin
    from quizgen.symbolic import mechanics

    mechanics.clear_cache()
    for name in builtin.FAMILY_MODULES:
        module = importlib.import_module(f"quizgen.generators.{name}")
        for attr in vars(module).values():
            clear = getattr(attr, "cache_clear", None)
            if callable(clear):
                clear()


CLOCK = time.process_time  # CPU seconds of this process: rates do not depend on other load


def _rate(fn, n: int) -> float:  # type: ignore[no-untyped-def]
    t0 = CLOCK()
    fn(n)
    return n / max(CLOCK() - t0, 1e-9)


def bench_generators(n_items: int) -> list[tuple[str, float, dict[str, float]]]:
    from quizgen.generators.kit import FormulaGenerator
    from quizgen.generators.registry import list_generators

    rows = []
    for gen in list_generators():
        _clear_derivation_caches()
        if isinstance(gen, FormulaGenerator):
            gen._compiled.clear()
        t0 = CLOCK()
        gen.generate(0, 0, gen.forms[0])
        cold = CLOCK() - t0
        rates: dict[str, float] = {}
        for form in gen.forms:
            gen.generate(1, 0, form)  # warm

            def run(n: int, form: str = form, gen: Any = gen) -> None:
                for k in range(n):
                    gen.generate(1000 + k, 0, form)

            rates[form] = _rate(run, n_items)
        rows.append((gen.id, cold, rates))
    return rows


def bench_evaluation(n_naive: int, n_scalar: int, n_batch: int) -> list[tuple[str, float, float, float]]:
    from quizgen.generators.atwood import atwood_model
    from quizgen.generators.pendulum import pendulum_model
    from quizgen.symbolic.mechanics import compile_expr

    _, atw = atwood_model("x")
    model, _ = pendulum_model("theta")
    period = 2 * sp.pi / sp.sqrt(model.small_oscillation_omega2({"theta": 0}))
    cases = [
        ("atwood a = (m1-m2)g/(m1+m2)", atw.accelerations["x"], ("m1", "m2", "g")),
        ("pendulum T = 2π√(l/g)", period, ("l", "g")),
    ]
    rng = np.random.default_rng(0)
    out = []
    for label, expr, args in cases:
        syms = {s.name: s for s in expr.free_symbols}
        vals = [dict(zip(args, (float(x) for x in rng.uniform(1, 10, len(args))), strict=True))
                for _ in range(max(n_naive, 1000))]

        def naive(n: int, vals: Any = vals, expr: Any = expr, syms: Any = syms,
                  args: Any = args) -> None:
            for i in range(n):
                v = vals[i % len(vals)]
                float(expr.subs({syms[a]: v[a] for a in args}).evalf())

        f = compile_expr(expr, args, backend="math")
        rows = [tuple(v[a] for a in args) for v in vals]

        def scalar(n: int, f: Any = f, rows: Any = rows) -> None:
            for i in range(n):
                f(*rows[i % len(rows)])

        fb = compile_expr(expr, args)
        batch = [rng.uniform(1, 10, n_batch) for _ in args]
        fb(*batch)
        t0 = CLOCK()
        reps = 20
        for _ in range(reps):
            fb(*batch)
        batched = reps * n_batch / (CLOCK() - t0)
        out.append((label, _rate(naive, n_naive), _rate(scalar, n_scalar), batched))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = ap.parse_args()
    n_items = 300 if args.quick else 2000
    print("rates per CPU second (time.process_time), so other load on the machine does not skew them")
    print(f"{'generator':<40} {'cold ms':>8} {'mcq items/s':>12} {'numeric items/s':>16}")
    rows = bench_generators(n_items)
    for gid, cold, rates in rows:
        mcq = f"{rates['mcq']:,.0f}" if "mcq" in rates else "-"
        num = f"{rates['numeric']:,.0f}" if "numeric" in rates else "-"
        print(f"{gid:<40} {cold * 1000:8.1f} {mcq:>12} {num:>16}")
    worst = max(c for _, c, _ in rows)
    print(f"\nslowest cold derivation: {worst * 1000:.0f} ms (target < 1000 ms)")
    numeric = sorted((r["numeric"], g) for g, _, r in rows if "numeric" in r)
    if numeric:
        below = [g for rate, g in numeric if rate < 5_000]
        print(f"numeric items/s: slowest {numeric[0][0]:,.0f} ({numeric[0][1]}), "
              f"median {numeric[len(numeric) // 2][0]:,.0f}, best {numeric[-1][0]:,.0f}; "
              f"target >= 5,000 judged on the slowest: {'met' if not below else 'NOT met'} "
              f"({len(below)} of {len(numeric)} below" + (f": {', '.join(below)})" if below else ")"))
    mcq = sorted((r["mcq"], g) for g, _, r in rows if "mcq" in r)
    if mcq:
        print(f"mcq items/s: slowest {mcq[0][0]:,.0f} ({mcq[0][1]}), "
              f"median {mcq[len(mcq) // 2][0]:,.0f}, best {mcq[-1][0]:,.0f}")
    print(f"\n{'expression':<32} {'subs().evalf()/s':>17} {'compiled/s':>12} {'speed-up':>9} "
          f"{'numpy 100k batch/s':>20}")
    for label, naive, scalar, batched in bench_evaluation(
            300 if args.quick else 3000, 20_000 if args.quick else 300_000, 100_000):
        print(f"{label:<32} {naive:17,.0f} {scalar:12,.0f} {scalar / naive:8.0f}× {batched:20,.0f}")
    print("targets: >= 100× naive per variant, >= 10M answers/s batched")


if __name__ == "__main__":
    main()

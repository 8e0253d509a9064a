"""Benchmark of paper builds: the shipped 30-question × 4-set example, cold and warm.

Run::

    python benchmarks/papers.py            # human-readable report
    python benchmarks/papers.py --json     # one JSON document on stdout
    python benchmarks/papers.py --batch 16 # also a 16-paper batch on 1 and on all cores

Measured (each in a fresh data dir, so the "cold" run really has an empty formula cache):

* cold      — new process, empty formula cache: assemble + every file (keys, solutions, HTML)
* warm-disk — new process, formula cache on disk from the cold run
* new seed  — the user's path for a new class: the same warm process builds the paper with
              another seed (new generator variants, new numbers), every file; reported as
              complete sets (paper, key, HTML, with the shared solutions and OMR sheet) per
              CPU-minute, and its formula-cache hit rate
* same seed — the same process building the same paper again: caches only (not a user's path)
* re-render — question-paper PDFs per minute re-rendering one assembled paper (cached figure)
* batch     — N papers (different seeds) built with a ProcessPoolExecutor, 1 worker vs all cores

``--sets 26`` builds the paper in 26 sets instead of the spec's four.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
SPEC = REPO / "banks" / "classical-mechanics" / "papers" / "end-term-mixed.yaml"


def _spec(seed: int | None = None) -> Any:
    from quizgen.papers.spec import load_spec

    spec = load_spec(SPEC)
    update: dict[str, Any] = {}
    if seed is not None:
        update["seed"] = seed
    if os.environ.get("QUIZGEN_BENCH_SETS"):
        update["sets"] = int(os.environ["QUIZGEN_BENCH_SETS"])
    return spec.model_copy(update=update) if update else spec


def _one_build(out: str, seed: int | None = None) -> dict[str, Any]:
    """Build the example once in this process; return timings (seconds) and cache stats."""
    from quizgen.papers.build import build_paper

    spec = _spec(seed)
    cpu0, kids0 = time.process_time(), _children_cpu()
    result = build_paper(spec, Path(out), answer_sheet=True)
    cpu = round(time.process_time() - cpu0 + _children_cpu() - kids0, 3)
    sets = len(result.paper.sets)
    return {**result.timings, "cpu_s": cpu, "files": len(result.files), "cache": result.cache,
            "sets": sets, "sets_per_cpu_minute": round(60 * sets / max(cpu, 1e-9), 1)}


def _children_cpu() -> float:
    """CPU seconds of finished child processes (the formula pre-warm workers)."""
    t = os.times()
    return t.children_user + t.children_system


def _child(mode: str, out: str) -> None:
    """Entry point of a fresh process (cold / warm-disk measurements)."""
    first = _one_build(out)
    report: dict[str, Any] = {"first": first}
    if mode == "with-warm":
        report["new_seed"] = _one_build(out + "-new", seed=_spec().seed + 1)
        report["warm"] = _one_build(out)
        report["pdf_per_minute"] = _pdf_rate(out)
    print(json.dumps(report))


def _pdf_rate(out: str, seconds: float = 3.0) -> dict[str, float]:
    """Question-paper PDFs per minute in this (warm) process, cycling through the sets."""
    from quizgen.assemble import assemble
    from quizgen.papers.build import resolve_candidates
    from quizgen.render.pdf import question_paper_pdf

    spec = _spec()
    candidates, folders = resolve_candidates(spec)
    paper = assemble(spec, candidates)
    letters = [s.letter for s in paper.sets]
    question_paper_pdf(paper, letters[0], roots=folders)
    n = 0
    t0 = time.perf_counter()
    c0 = time.process_time()
    while time.perf_counter() - t0 < seconds:
        question_paper_pdf(paper, letters[n % len(letters)], roots=folders)
        n += 1
    elapsed = time.perf_counter() - t0
    cpu = time.process_time() - c0
    return {"pdfs": n, "seconds": round(elapsed, 3), "per_minute": round(60 * n / elapsed, 1),
            "per_cpu_minute": round(60 * n / cpu, 1)}


def _run_child(mode: str, data_dir: str, out: str) -> tuple[dict[str, Any], float]:
    env = dict(os.environ, QUIZGEN_DATA_DIR=data_dir)
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, __file__, "--child", mode, "--out", out],
        env=env, capture_output=True, text=True, check=True,
    )
    wall = time.perf_counter() - t0
    return json.loads(proc.stdout.strip().splitlines()[-1]), wall


def _batch(n: int, workers: int, root: str) -> dict[str, float]:
    """N papers with different seeds (new generator variants each) via ``build_many``."""
    from quizgen.papers.build import build_many

    spec = _spec()
    jobs = [(spec.model_copy(update={"seed": 1000 * workers + k}), Path(root) / f"w{workers}-{k}")
            for k in range(n)]
    t0 = time.perf_counter()
    build_many(jobs, answer_sheet=True, workers=workers)
    elapsed = time.perf_counter() - t0
    return {"papers": n, "workers": workers, "seconds": round(elapsed, 2),
            "papers_per_minute": round(60 * n / elapsed, 1)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--json", action="store_true", help="print one JSON document")
    ap.add_argument("--batch", type=int, default=0, help="also build N papers on 1 and all cores")
    ap.add_argument("--sets", type=int, default=0, help="build in N sets instead of the spec's")
    ap.add_argument("--child", choices=["first", "with-warm"], help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _child(args.child, args.out)
        return
    if args.sets:
        os.environ["QUIZGEN_BENCH_SETS"] = str(args.sets)

    with tempfile.TemporaryDirectory(prefix="quizgen-bench-") as tmp:
        data_dir = os.path.join(tmp, "data")
        cold, cold_wall = _run_child("first", data_dir, os.path.join(tmp, "cold"))
        warm, warm_wall = _run_child("with-warm", data_dir, os.path.join(tmp, "warm"))
        report: dict[str, Any] = {
            "spec": str(SPEC.relative_to(REPO)),
            "cpu_count": os.cpu_count(),
            "cold": {**cold["first"], "process_wall_s": round(cold_wall, 2)},
            "warm_disk": {**warm["first"], "process_wall_s": round(warm_wall, 2)},
            "new_seed": warm["new_seed"],
            "warm": warm["warm"],
            "question_pdfs_per_minute_warm": warm["pdf_per_minute"],
        }
        if args.batch:
            os.environ["QUIZGEN_DATA_DIR"] = data_dir  # warm disk cache for the workers
            report["batch_1_core"] = _batch(args.batch, 1, tmp)
            report["batch_all_cores"] = _batch(args.batch, os.cpu_count() or 1, tmp)
    if args.json:
        print(json.dumps(report, indent=2))
        return
    c, wd, n, w = report["cold"], report["warm_disk"], report["new_seed"], report["warm"]
    print(f"paper: {report['spec']} (30 questions x {c['sets']} sets, keys, solutions, HTML, OMR)")
    rows = (("cold (empty caches)", c), ("warm disk cache, new process", wd),
            ("NEW SEED, warm process (a new class)", n), ("same seed again (caches only)", w))
    for name, r in rows:
        print(f"  {name:38s} total {r['total_s']:6.2f} s, cpu {r['cpu_s']:6.2f} s "
              f"(banks {r['load_s']:.2f} s, assemble {r['assemble_s']:.2f} s, "
              f"render+write {r['render_s']:.2f} s)  {r['sets_per_cpu_minute']:6.1f} complete "
              f"sets/CPU-min  formula cache hit rate {r['cache']['hit_rate']:.0%}")
    rate = report["question_pdfs_per_minute_warm"]
    print(f"  re-rendering one assembled paper (cached figure): {rate['per_minute']} question "
          f"PDFs/min ({rate['per_cpu_minute']} per CPU-minute)")
    slowest = max((c, wd, n), key=lambda r: r["cpu_s"])
    print(f"  slowest user path: {slowest['cpu_s']:.2f} CPU s for {slowest['sets']} complete sets")
    for key in ("batch_1_core", "batch_all_cores"):
        if key in report:
            b = report[key]
            print(f"  batch of {b['papers']} papers on {b['workers']} worker(s): {b['seconds']} s "
                  f"= {b['papers_per_minute']} papers/min")


if __name__ == "__main__":
    main()

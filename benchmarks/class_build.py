"""Benchmark of individual papers for a class: print.pdf for N students × 30 questions.

Run::

    python benchmarks/class_build.py                 # 50 and 500 students, human-readable
    python benchmarks/class_build.py --json          # one JSON document on stdout
    python benchmarks/class_build.py --students 120 --workers 1

Each class size is built in a fresh process (so its peak memory is its own) from the shipped
30-question end-term spec (``vary: variants``: every student draws their own generator
variants) with a generated roster, answer sheets inline. One data dir is shared by the runs,
so the formula cache is as warm as an instructor's second class; ``--cold`` gives each run an
empty one. Reported per run: wall time, CPU seconds of the main process and of the workers,
the peak resident memory of the main process (which joins print.pdf) and of the largest
worker (which renders copies), pages and sizes of the files.

Target (issue #14): 500 students in under 2 minutes on both cores, memory flat — the peaks at
50 and at 500 students should be about the same, since pages are streamed to print.pdf.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
SPEC = REPO / "banks" / "classical-mechanics" / "papers" / "end-term-mixed.yaml"


def _roster(n: int) -> list[dict[str, Any]]:
    return [{"id": f"B{23000 + k:05d}", "name": f"Student {k:03d}",
             "extra": {"section": "AB"[k % 2]}} for k in range(1, n + 1)]


def _child(students: int, workers: int, out: str) -> None:
    from quizgen.papers.individual import build_individual
    from quizgen.papers.spec import load_spec

    spec = load_spec(SPEC)
    spec = spec.model_copy(update={"sets": 1, "roster": None})
    spec = type(spec).model_validate({**spec.model_dump(mode="json"),
                                      "roster": _roster(students)})
    t0, cpu0 = time.perf_counter(), time.process_time()
    result = build_individual(spec, Path(out), workers=workers)
    wall = time.perf_counter() - t0
    self_ru = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    files = {p.name: p.stat().st_size for p in result.files}
    print(json.dumps({
        "students": students,
        "questions": spec.question_count,
        "workers": workers,
        "wall_s": round(wall, 2),
        "copies_per_s": round(students / wall, 2),
        "cpu_main_s": round(time.process_time() - cpu0, 2),
        "cpu_workers_s": round(kids.ru_utime + kids.ru_stime, 2),
        "peak_rss_main_mb": round(self_ru.ru_maxrss / 1024, 1),
        "peak_rss_worker_mb": round(kids.ru_maxrss / 1024, 1),
        "pages": result.pages,
        "bytes": files,
    }))


def _run(students: int, workers: int, data_dir: str, out: str) -> dict[str, Any]:
    env = dict(os.environ, QUIZGEN_DATA_DIR=data_dir)
    proc = subprocess.run([sys.executable, __file__, "--child", str(students), "--workers",
                           str(workers), "--out", out], env=env, capture_output=True, text=True,
                          check=False)
    if proc.returncode:
        sys.stderr.write(proc.stderr)
        raise SystemExit(f"the build of {students} students failed")
    result: dict[str, Any] = json.loads(proc.stdout.strip().splitlines()[-1])
    return result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--students", type=int, nargs="*", default=[50, 500])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--cold", action="store_true", help="an empty formula cache for each run")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--child", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _child(args.child, args.workers, args.out)
        return
    runs = []
    with tempfile.TemporaryDirectory(prefix="class-bench-") as root:
        shared = str(Path(root) / "data")
        for n in args.students:
            data_dir = str(Path(root) / f"data-{n}") if args.cold else shared
            runs.append(_run(n, args.workers, data_dir, str(Path(root) / f"out-{n}")))
            if not args.json:
                r = runs[-1]
                print(f"{r['students']:4d} students × {r['questions']} questions on "
                      f"{r['workers']} workers: {r['wall_s']:7.1f} s "
                      f"({r['copies_per_s']:.1f} papers/s), {r['pages']} pages, print.pdf "
                      f"{r['bytes']['print.pdf'] / 2**20:.1f} MB, manifest "
                      f"{r['bytes']['manifest.json'] / 2**20:.1f} MB; peak RSS main "
                      f"{r['peak_rss_main_mb']:.0f} MB, worker {r['peak_rss_worker_mb']:.0f} MB; "
                      f"CPU main {r['cpu_main_s']:.0f} s, workers {r['cpu_workers_s']:.0f} s",
                      flush=True)
    if args.json:
        print(json.dumps({"benchmark": "class_build", "cpus": os.cpu_count(), "runs": runs},
                         indent=2))


if __name__ == "__main__":
    main()

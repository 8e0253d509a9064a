"""Export/import benchmark: 10,000 items from the shipped banks and generators to each format.

Measures per format: export time, output size, peak traced memory while exporting
(``tracemalloc``, in a separate run so tracing does not distort the timing), the same peak for
a fifth of the items (streamed writing keeps it flat in the item count), the time to read the
file just written back into items, and the user's path: that import end to end, as
``quizgen import FILE --into BANK`` does it (read, validate, store into a new SQLite bank), in
CPU seconds of every process it used (a large import prepares its rows on every core) and in
wall seconds. Target: the end-to-end import at most 2× the export's CPU time, judged on the
slowest format. The export and the import end to end run in pairs, ``--repeat`` times (3), each
after every in-process cache is emptied (a first export and a first import, as a user's): the
figures are the medians, and each pair's ratio is kept beside them (these machines' CPU speed
drifts by half within minutes; a pair shares its minute), with the ratio of the fastest import
to the fastest export; the target is judged on the larger of that and the pairs' median.

    python benchmarks/exports.py                       # all formats, 10,000 items
    python benchmarks/exports.py --count 2000 --formats moodle-xml gift --json
    python benchmarks/exports.py --instructions --count 2000 --formats moodle-xml gift json

``--instructions`` counts, instead of timing, the instructions of one export and of one import
end to end (valgrind's callgrind, which must be installed): the same count on every run,
whatever else the machine is doing, so the import's ratio to the export can be read to the
last percent where CPU seconds wander by half. Each count is that of a process doing the whole
step less that of the same process stopping just before it (interpreter, modules, the items
or the file already loaded, a small warm-up export and import done in both). Instructions are
not seconds: an instruction that waits on memory costs more, and the import, building trees
and rows, waits more than the export; the time figures stay the ones the targets are judged
on.

Targets (issue 5): ≤ 1 s for moodle-xml, gift, aiken, blackboard, json; ≤ 10 s for qti21,
qti30, canvas-qti/qti12.
"""

from __future__ import annotations

import argparse
import gc
import io
import json
import os
import pickle
import shutil
import subprocess
import sys
import tempfile
import time
import tracemalloc
from concurrent.futures import ThreadPoolExecutor
from functools import partial
from pathlib import Path
from typing import Any

TARGETS = {"moodle-xml": 1.0, "gift": 1.0, "aiken": 1.0, "blackboard": 1.0, "json": 1.0,
           "qti12": 10.0, "canvas-qti": 10.0, "qti21": 10.0, "qti30": 10.0}


def build_items(count: int, seed: int = 2026) -> list[Any]:
    """Bank items first, then generator variants (every generator and form in turn)."""
    from quizgen.bank.files import load_bank, shipped_banks
    from quizgen.generators.registry import generate_variants, list_generators

    items: list[Any] = []
    for folder in shipped_banks():
        items.extend(load_bank(folder).items)
    combos = [(g.id, form) for g in list_generators() for form in g.forms]
    need = max(0, count - len(items))
    per = need // max(1, len(combos)) + 1
    for gen_id, form in combos:
        items.extend(generate_variants(gen_id, seed, per, form))
        if len(items) >= count:
            break
    return items[:count]


def _export(fmt: str, items: list[Any], path: Path) -> tuple[float, float, Any]:
    """(wall seconds, CPU seconds, report): CPU time is what counts on a busy shared machine."""
    from quizgen.exporters.base import ExportOptions
    from quizgen.exporters.registry import get_exporter

    exporter = get_exporter(fmt)
    gc.collect()
    t0, c0 = time.perf_counter(), time.process_time()
    with open(path, "wb") as fh:
        report = exporter.export(items, fh, ExportOptions())
    return time.perf_counter() - t0, time.process_time() - c0, report


def _peak(fmt: str, items: list[Any]) -> int:
    from quizgen.exporters.base import ExportOptions
    from quizgen.exporters.registry import get_exporter

    exporter = get_exporter(fmt)

    class Sink(io.RawIOBase):
        """Counts bytes and drops them, so the measured peak is the exporter's own memory."""

        def writable(self) -> bool:
            return True

        def write(self, b: Any) -> int:
            return len(b)

    gc.collect()
    tracemalloc.start()
    exporter.export(items, Sink(), ExportOptions())  # type: ignore[arg-type]
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak


def _import(fmt: str, path: Path) -> tuple[float | None, float | None, int]:
    from quizgen.errors import NotFoundError
    from quizgen.importers.registry import get_importer

    try:
        importer = get_importer(fmt)
    except NotFoundError:
        return None, None, 0
    data = path.read_bytes()
    gc.collect()
    t0, c0 = time.perf_counter(), time.process_time()
    result = importer.read(data, filename=path.name)
    return time.perf_counter() - t0, time.process_time() - c0, len(result.items)


def cpu_time() -> float:
    """CPU seconds of this process, its threads, and its waited-for children: the forked
    workers that prepare a large import's rows."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def _fresh_repository(fmt: str, db_dir: Path) -> Any:
    """A new SQLite database for ``fmt``'s import in ``db_dir``, at the newest schema."""
    from quizgen.bank.sql import SqlRepository
    from quizgen.db import upgrade

    db_dir.mkdir(parents=True, exist_ok=True)
    url = f"sqlite:///{db_dir / f'{fmt}.sqlite3'}"
    upgrade(url)
    return SqlRepository.from_url(url)


def _import_end_to_end(fmt: str, path: Path,
                       db_dir: Path) -> tuple[float | None, float | None, int]:
    """(CPU seconds, wall seconds, items stored) of ``quizgen import`` into a fresh SQLite
    bank: read, validate, store. The CPU time counts every core the import used (the forked
    row workers too, and the background threads that copy the log and build the search
    index): it is the work done; the wall time ends when the import's rows are committed and
    copied into the database file."""
    from quizgen.bank import service as svc
    from quizgen.errors import NotFoundError
    from quizgen.gc_pause import gc_paused
    from quizgen.importers.registry import get_importer

    try:
        importer = get_importer(fmt)
    except NotFoundError:
        return None, None, 0
    repo = _fresh_repository(fmt, db_dir)

    def read_and_store() -> int:
        result = importer.read(path.read_bytes(), filename=path.name)
        return svc.import_into(f"bench-{fmt}", result.items, repo=repo).added

    try:
        gc.collect()
        t0, c0 = time.perf_counter(), cpu_time()
        # As the command runs it: one pause of the collector from the read to the store,
        # ended once the items are freed (quizgen/cli/import_cmd.py).
        with gc_paused():
            added = read_and_store()
        repo.wait_for_checkpoint()
        wall = time.perf_counter() - t0
        # The search index is built on a background thread (searches work meanwhile): not
        # the user's wait, but the import's work, counted whole (not as much of it as ran
        # while the checkpoint was waited for).
        repo.wait_for_search_index()
        cpu = cpu_time() - c0
    finally:
        repo.engine.dispose()
    return cpu, wall, added


def _forget_caches() -> None:
    """Empty every in-process cache of quizgen's (its ``lru_cache`` functions and the layout
    caches), so that each repetition is a first export and a first import of these items, as
    a user's is, not a rerun served from what the one before it remembered."""
    import functools

    from quizgen.render.caches import release_layout_caches

    for obj in gc.get_objects():
        if (isinstance(obj, functools._lru_cache_wrapper)
                and str(getattr(obj, "__module__", "")).startswith("quizgen")):
            obj.cache_clear()
    release_layout_caches()


def _median(values: list[float]) -> float:
    ordered = sorted(values)
    mid = len(ordered) // 2
    return ordered[mid] if len(ordered) % 2 else (ordered[mid - 1] + ordered[mid]) / 2


def run(count: int, formats: list[str], repeat: int = 3) -> list[dict[str, Any]]:
    t0 = time.perf_counter()
    items = build_items(count)
    print(f"built {len(items)} items in {time.perf_counter() - t0:.1f} s "
          f"({sum(i.figure is not None for i in items)} with figures)", file=sys.stderr)
    small = items[: max(1, len(items) // 5)]
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for fmt in formats:
            path = Path(tmp) / f"bench-{fmt}"
            _export(fmt, small[:50], path)  # warm caches (markup parse, lazy imports)
            # Export and import end to end in pairs, ``repeat`` times: the CPU speed of these
            # machines drifts by half within minutes, and a pair shares its minute.
            exports: list[tuple[float, float]] = []
            imports: list[tuple[float | None, float | None, int]] = []
            for k in range(repeat):
                _forget_caches()
                _export(fmt, small[:50], path)  # the warm-up's first use, as above
                seconds, cpu, report = _export(fmt, items, path)
                exports.append((seconds, cpu))
                if k == 0:
                    size = path.stat().st_size
                    imp_seconds, imp_cpu, imported = _import(fmt, path)
                _forget_caches()
                imports.append(_import_end_to_end(fmt, path, Path(tmp) / str(k)))
            seconds = _median([e[0] for e in exports])
            cpu = _median([e[1] for e in exports])
            stored = imports[0][2]
            e2e_cpu = e2e_wall = None
            pair_ratios: list[float] = []
            if imports[0][0] is not None:
                e2e_cpu = _median([i[0] for i in imports if i[0] is not None])
                e2e_wall = _median([i[1] for i in imports if i[1] is not None])
                pair_ratios = [i[0] / e[1] for i, e in zip(imports, exports, strict=True)
                               if i[0] is not None]
            peak_small = _peak(fmt, small)
            peak_full = _peak(fmt, items)
            row = {
                "format": fmt,
                "items": len(items),
                "written": report.items_written,
                "warnings": len(report.warnings),
                "export_s": round(seconds, 3),
                "export_cpu_s": round(cpu, 3),
                "export_cpu_s_each": [round(e[1], 3) for e in exports],
                "target_s": TARGETS.get(fmt),
                "mb": round(size / 1e6, 2),
                "peak_mb": round(peak_full / 1e6, 2),
                "peak_mb_fifth": round(peak_small / 1e6, 2),
                "import_s": None if imp_seconds is None else round(imp_seconds, 3),
                "import_cpu_s": None if imp_cpu is None else round(imp_cpu, 3),
                "imported": imported,
                "import_end_to_end_cpu_s": None if e2e_cpu is None else round(e2e_cpu, 3),
                "import_end_to_end_cpu_s_each": [None if i[0] is None else round(i[0], 3)
                                                 for i in imports],
                "import_end_to_end_s": None if e2e_wall is None else round(e2e_wall, 3),
                "stored": stored,
                "end_to_end_over_export": None if e2e_cpu is None else round(e2e_cpu / cpu, 2),
                "end_to_end_over_export_each_pair": [round(r, 2) for r in pair_ratios],
                # Noise only ever adds time: the fastest export and the fastest import are
                # each the nearest to their cost, and their ratio does not depend on a pair
                # having shared a fast or a slow minute.
                "end_to_end_over_export_of_minima": (
                    None if e2e_cpu is None else round(
                        min(i[0] for i in imports if i[0] is not None)
                        / min(e[1] for e in exports), 2)),
                "end_to_end_wall_over_export": (None if e2e_wall is None
                                                else round(e2e_wall / seconds, 2)),
            }
            rows.append(row)
            spread = (f" (pairs {min(pair_ratios):.2f}–{max(pair_ratios):.2f}×)"
                      if len(pair_ratios) > 1 else "")
            print(f"{fmt:<11} export {seconds:6.2f} s (cpu {cpu:5.2f})  {size / 1e6:6.2f} MB  peak "
                  f"{peak_full / 1e6:6.1f} MB (1/5 of items: {peak_small / 1e6:5.1f} MB)  import "
                  + ("   n/a" if imp_seconds is None or imp_cpu is None
                     else f"{imp_seconds:6.2f} s (cpu {imp_cpu:5.2f}, {imported} items)")
                  + ("" if e2e_cpu is None or e2e_wall is None else
                     f"  end to end into SQLite cpu {e2e_cpu:5.2f} ({e2e_cpu / cpu:.2f}× export"
                     f"{spread}; minima {row['end_to_end_over_export_of_minima']:.2f}×), "
                     f"wall {e2e_wall:5.2f} ({e2e_wall / seconds:.2f}×)"),
                  file=sys.stderr)
    return rows


# ---------------------------------------------------------------- instructions (--instructions)
_STEPS = ("export-before", "export", "import-before", "import")


def _step(step: str, fmt: str, items_file: Path, path: Path, db_dir: Path) -> None:
    """One measured process of :func:`count_instructions`: everything up to ``step``'s work,
    and the work itself unless ``step`` ends in ``-before``."""
    from quizgen.importers.registry import get_importer

    with open(items_file, "rb") as fh:
        items = pickle.load(fh)  # noqa: S301 - written by this benchmark's own parent
    warm = db_dir / "warm"
    _export(fmt, items[:50], warm)  # lazy imports and first uses, as the timed runs warm up
    importer = get_importer(fmt)
    importer.read(warm.read_bytes(), filename=warm.name)
    _forget_caches()
    gc.collect()
    if step == "export":
        _export(fmt, items, db_dir / "out")
    elif step == "import":  # the timed runs' import, its search index built
        _import_end_to_end(fmt, path, db_dir)
    elif step == "import-before":  # all that call does besides the import
        repo = _fresh_repository(fmt, db_dir)
        gc.collect()
        repo.engine.dispose()


def _callgrind(step: str, fmt: str, items_file: Path, path: Path, tmp: Path) -> int:
    """Instructions of one :func:`_step` process (every thread), read off callgrind's file."""
    work = tmp / f"{fmt}-{step}"
    work.mkdir()
    out = work / "callgrind.out"
    env = dict(os.environ, PYTHONHASHSEED="0")  # the same dictionaries and sets every run
    done = subprocess.run(
        ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable,
         str(Path(__file__).resolve()), "--step", step, fmt, str(items_file), str(path),
         str(work)],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        tail = "\n".join(done.stderr.splitlines()[-5:])
        raise RuntimeError(f"counting {fmt} {step} failed (exit {done.returncode}):\n{tail}")
    for line in out.read_text().splitlines():
        if line.startswith(("summary:", "totals:")):
            return int(line.split()[1])
    raise RuntimeError(f"no instruction total in {out}")


def count_instructions(count: int, formats: list[str]) -> list[dict[str, Any]]:
    """Per format: instructions of the export of ``count`` items and of that file's import
    end to end (read, validate, store into a new SQLite bank, its search index built)."""
    if shutil.which("valgrind") is None:
        sys.exit("--instructions needs valgrind (apt-get install valgrind)")
    items = build_items(count)
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        items_file = tmp / "items.pickle"
        items_file.write_bytes(pickle.dumps(items))
        for fmt in formats:
            path = tmp / f"bench-{fmt}"
            _export(fmt, items, path)
            with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
                counts = dict(zip(_STEPS, pool.map(
                    partial(_callgrind, fmt=fmt, items_file=items_file, path=path, tmp=tmp),
                    _STEPS), strict=True))
            export = counts["export"] - counts["export-before"]
            imported = counts["import"] - counts["import-before"]
            rows.append({"format": fmt, "items": len(items), "export_instructions": export,
                         "import_end_to_end_instructions": imported,
                         "end_to_end_over_export": round(imported / export, 3)})
            print(f"{fmt:<11} export {export / 1e6:9.1f}M instructions  import end to end "
                  f"{imported / 1e6:9.1f}M ({imported / export:.2f}× export)", file=sys.stderr)
    return rows


def main() -> None:
    from quizgen.exporters.registry import exporter_names

    if sys.argv[1:2] == ["--step"]:  # one process of count_instructions
        step, fmt, items_file, path, work = sys.argv[2:7]
        _step(step, fmt, Path(items_file), Path(path), Path(work))
        return

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=10_000)
    parser.add_argument("--formats", nargs="*", default=None)
    parser.add_argument("--json", action="store_true", help="print the rows as JSON on stdout")
    parser.add_argument("--repeat", type=int, default=3,
                        help="export and import end to end this many times each, in pairs; "
                             "the medians are reported")
    parser.add_argument("--instructions", action="store_true",
                        help="count instructions (valgrind) instead of timing")
    args = parser.parse_args()
    formats = args.formats or exporter_names()
    if args.instructions:
        try:
            counted = count_instructions(args.count, formats)
        except RuntimeError as exc:
            sys.exit(str(exc))
        if args.json:
            json.dump(counted, sys.stdout, indent=2)
            sys.stdout.write("\n")
        return
    rows = run(args.count, formats, max(1, args.repeat))
    if args.json:
        json.dump(rows, sys.stdout, indent=2)
        sys.stdout.write("\n")
    # Judged on the larger of the two estimates (median of the pairs, ratio of the minima).
    ratios = [(max(r["end_to_end_over_export"], r["end_to_end_over_export_of_minima"]),
               r["format"]) for r in rows if r["end_to_end_over_export"] is not None]
    if ratios:
        worst = max(ratios)
        print(f"slowest import end to end: {worst[1]} at {worst[0]:.2f}× its export, the "
              "larger of the pairs' median and the minima's ratio "
              f"(target ≤ 2×: {'met' if worst[0] <= 2 else 'NOT met'})", file=sys.stderr)
    slow = [r for r in rows if r["target_s"] is not None and r["export_cpu_s"] > r["target_s"]]
    if slow and os.environ.get("QUIZGEN_BENCH_STRICT"):
        sys.exit(f"over target: {', '.join(r['format'] for r in slow)}")


if __name__ == "__main__":
    main()

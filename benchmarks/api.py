"""API benchmark: bulk load, then a bounded wrk load on 127.0.0.1 (SQLite and PostgreSQL).

    python benchmarks/api.py [--db sqlite|postgresql|both] [--items 100000] [--duration 10]
    python benchmarks/api.py --db sqlite --load-only     # the bulk load and import path only

For each database: a fresh database (SQLite file in a temp dir; PostgreSQL in a fresh schema
``qzbench_<random>`` of ``--pg-url``, dropped afterwards), bulk load of ``--items`` generated
items (``service.add_new_items``: rows prepared by forked workers on every core while the
batches before them are inserted, a transaction per 20,000 rows; timed: items/s end to end,
with the wait for SQLite's background WAL checkpoint, wall and CPU), then ``quizgen``'s app
under uvicorn with 1 worker on 127.0.0.1 and ``wrk`` (20 connections, ≤ 10 s each) on

* item search: a page of 20 with a tag and a topic-prefix filter, as an instructor;
* the same with an ``Origin`` header, as every browser sends (CORS configured);
* varied item search: the same, cycling through 150 tag × topic combinations;
* text search: ``q=pendulum`` (a word in 1 stem in 15), a page of 20 ranked by relevance;
* varied text search: cycling through ``TEXT_QUERIES`` (common and rare words, two words, a
  prefix, a word found only in explanations, no match, with a topic or tag);
* variant generation: ``POST /v1/generators/{id}/variants`` with one variant;

then, with the server stopped, the import path (``service.sync_items``) into a second bank.

These machines are shared: a virtual CPU can stop for tens of milliseconds at a time, and a
p99 then measures the machine as much as the server. So each run also reports, in the same
minutes, the machine's floor: a busy loop's stalls while nothing else runs (``stalls``), and
``floor_app.py`` (the same bytes for every request, as large as a search page) under the same
uvicorn and ``wrk`` (``machine_floor``, measured right after ``item_search``).

Prints one JSON document (requests/s, p50/p99 latency in ms). Traffic goes to 127.0.0.1 only
and every run is bounded in time.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import secrets
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any

TOPICS = [
    "classical-mechanics/particle/linear-momentum",
    "classical-mechanics/particle/angular-momentum",
    "classical-mechanics/particle/work-energy",
    "classical-mechanics/particle/conservative-forces",
    "classical-mechanics/particle/energy-conservation",
    "classical-mechanics/system/centre-of-mass",
    "classical-mechanics/system/conservation-laws",
    "classical-mechanics/constraints/classification",
    "classical-mechanics/constraints/degrees-of-freedom",
    "classical-mechanics/virtual-work",
    "classical-mechanics/dalembert",
    "classical-mechanics/lagrange/equations",
    "classical-mechanics/lagrange/pendulum",
    "classical-mechanics/lagrange/oscillator",
    "classical-mechanics/lagrange/atwood",
]
SEARCH = "/v1/items?tag=t-07&topic=classical-mechanics/particle&limit=20"
# The varied search: every tag × three topic prefixes, in turn (the pages an instructor
# browsing the bank asks for; some combinations have few matches and scan a whole tag).
VARIED_TOPICS = ["classical-mechanics/particle", "classical-mechanics/lagrange",
                 "classical-mechanics/system"]
VARIED = [f"/v1/items?tag=t-{t:02d}&topic={topic}&limit=20"
          for t in range(50) for topic in VARIED_TOPICS]
TEXT_SEARCH = "/v1/items?q=pendulum&limit=20"
TEXT_QUERIES = ["pendulum", "momentum", "statement", "pulley%20rope", "osc*", "theorem",
                "friction%20energy", "zebra", "spring&topic=classical-mechanics/lagrange",
                "torque&tag=t-07", "rotating%20bead", "benchmark%20question", "work*",
                "lagrangian%20pendulum", "constraint", "inclined%20plane%20friction"]
TEXT_VARIED = [f"/v1/items?q={q}&limit=20" for q in TEXT_QUERIES]
ORIGIN = "https://quiz.example"
GENERATOR = "atwood.acceleration"
# Words of the generated stems (each in about 1 stem in 15) and explanations (1 in 6).
SUBJECTS = ["pendulum", "pulley", "rope", "spring", "oscillator", "bead", "cart", "wedge",
            "rotating", "disc", "rod", "ladder", "satellite", "rocket", "collision",
            "inclined", "plane", "block", "torque", "lagrangian", "hamiltonian", "constraint",
            "momentum", "energy", "friction", "projectile", "orbit", "gyroscope", "flywheel",
            "piston"]
REASONS = ["work–energy", "impulse–momentum", "virial", "parallel-axis", "Noether's", "Kőnig's"]


def make_items(n: int) -> list[Any]:
    from quizgen.domain.items import parse_item

    out = []
    for k in range(n):
        out.append(parse_item({
            "id": f"bench-{k:06d}",
            "type": "single_choice",
            "stem": f"Benchmark question {k}: which statement about the "
                    f"{SUBJECTS[k % 30]} and the {SUBJECTS[(k * 7 + k // 30) % 30]} of system "
                    f"{k % 997} holds?",
            "options": [{"text": f"statement {k} a", "correct": True},
                        {"text": f"statement {k} b"}, {"text": f"statement {k} c"},
                        {"text": f"statement {k} d"}],
            "explanation": f"Because of the {REASONS[k % len(REASONS)]} theorem.",
            "topic": TOPICS[k % len(TOPICS)],
            "tags": [f"t-{k % 50:02d}", f"t-{(k * 7 + 3) % 50:02d}", f"t-{(k * 13 + 5) % 50:02d}"],
            "difficulty": 1 + k % 5,
            "bloom": "apply",
        }))
    return out


def cpu_time() -> float:
    """CPU seconds of this process and of its waited-for children (the row workers)."""
    t = os.times()
    return time.process_time() + t.children_user + t.children_system


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def wrk(url: str, key: str, duration: int, connections: int, lua: str | None = None,
        headers: tuple[str, ...] = ()) -> dict[str, Any]:
    cmd = ["wrk", "-t2", f"-c{connections}", f"-d{duration}s", "--latency", "--timeout", "5s",
           "-H", f"Authorization: Bearer {key}"]
    for header in headers:
        cmd += ["-H", header]
    if lua:
        cmd += ["-s", lua]
    out = subprocess.run([*cmd, url], capture_output=True, text=True, timeout=duration + 30,
                         check=True).stdout

    def ms(label: str) -> float:
        m = re.search(rf"^\s*{label}%\s+([\d.]+)(us|ms|s)\s*$", out, re.M)
        if not m:
            return float("nan")
        value, unit = float(m.group(1)), m.group(2)
        return round(value / 1000 if unit == "us" else value * 1000 if unit == "s" else value, 3)

    rps = re.search(r"Requests/sec:\s+([\d.]+)", out)
    non2xx = re.search(r"Non-2xx or 3xx responses:\s+(\d+)", out)
    errors = re.search(r"Socket errors:.*", out)
    return {
        "requests_per_s": float(rps.group(1)) if rps else 0.0,
        "p50_ms": ms("50"), "p99_ms": ms("99"),
        "non_2xx": int(non2xx.group(1)) if non2xx else 0,
        "socket_errors": errors.group(0) if errors else "",
    }


def stalls(seconds: float = 3.0, threshold: float = 0.001) -> dict[str, Any]:
    """A busy loop's view of the machine: how long it was stopped (gaps over ``threshold``
    between two readings of the clock) while this process had nothing else to do."""
    gaps: list[float] = []
    start = last = time.perf_counter()
    while last - start < seconds:
        now = time.perf_counter()
        if now - last > threshold:
            gaps.append(now - last)
        last = now
    gaps.sort(reverse=True)
    return {"seconds": seconds, "stopped_share": round(sum(gaps) / seconds, 4),
            "over_10ms": sum(g > 0.010 for g in gaps),
            "longest_ms": [round(g * 1000, 1) for g in gaps[:5]]}


def serve(args: list[str], env: dict[str, str], cwd: Path | None = None) -> tuple[Any, str]:
    """uvicorn with 1 worker on a free 127.0.0.1 port, once it answers ``/healthz``."""
    port = free_port()
    server = subprocess.Popen(
        [sys.executable, "-m", "uvicorn", *args, "--host", "127.0.0.1", "--port", str(port),
         "--workers", "1", "--no-access-log", "--log-level", "warning"], env=env, cwd=cwd)
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 180  # a loaded machine takes a while to import the app
    while True:
        try:
            urllib.request.urlopen(base + "/healthz", timeout=1).read()
            break
        except OSError:
            if server.poll() is not None or time.monotonic() > deadline:
                server.kill()
                raise SystemExit(f"uvicorn {args[0]} did not start") from None
            time.sleep(0.2)
    return server, base


def stop(server: Any) -> None:
    if server is not None:
        server.terminate()
        server.wait(timeout=20)


def bench_db(kind: str, args: argparse.Namespace, items: list[Any]) -> dict[str, Any]:
    from sqlalchemy import text

    from quizgen.bank import service as svc
    from quizgen.bank.sql import SqlRepository, make_engine
    from quizgen.db import upgrade

    tmp = Path(tempfile.mkdtemp(prefix=f"quizgen-bench-{kind}-"))
    schema = ""
    if kind == "sqlite":
        url = f"sqlite:///{tmp / 'bench.sqlite3'}"
    else:
        schema = "qzbench_" + secrets.token_hex(4)
        admin = make_engine(args.pg_url)
        with admin.begin() as conn:
            conn.execute(text(f'CREATE SCHEMA "{schema}"'))
        admin.dispose()
        url = f"{args.pg_url}?options=-csearch_path%3D{schema}"
    result: dict[str, Any] = {"database": kind, "items": len(items)}
    server = floor = None
    try:
        upgrade(url)
        repo = SqlRepository.from_url(url)
        _, key = svc.create_user(repo, "bench", "instructor")
        owner = svc.system_user(repo)
        bank = repo.create_bank("bench", "Bench", owner.id, visibility="public")
        # Wall and CPU time: every thread of this process (the background checkpoint and
        # text index too) and the forked workers that prepare rows; the machine may be
        # shared, and CPU time is what it cannot inflate.
        t0, c0 = time.perf_counter(), cpu_time()
        # Rows from domain items (JSON, hashes, words) on every core, each batch inserted
        # while the next ones are prepared.
        added = svc.add_new_items(repo, bank.id, items, owner.id)
        t2, c2 = time.perf_counter(), cpu_time()
        repo.wait_for_checkpoint()  # SQLite: the log copied into the database file
        t3, c3 = time.perf_counter(), cpu_time()
        repo.wait_for_search_index()  # SQLite: the text index, built after the load
        repo.wait_for_checkpoint()
        t4, c4 = time.perf_counter(), cpu_time()
        n = len(items)
        assert added == n
        result["bulk_load"] = {
            "prepare_and_insert_s": round(t2 - t0, 3),
            "checkpoint_wait_s": round(t3 - t2, 3),
            "end_to_end_items_per_s": round(n / (t3 - t0)),
            "text_index_after_load_s": round(t4 - t3, 3),
            "end_to_end_with_text_index_items_per_s": round(n / (t4 - t0)),
            "prepare_and_insert_cpu_s": round(c2 - c0, 3),
            "end_to_end_items_per_cpu_s": round(n / (c3 - c0)),
            "end_to_end_with_text_index_items_per_cpu_s": round(n / (c4 - c0)),
        }
        repo.engine.dispose()
        if args.load_only:
            result["import_sync"] = sync_load(url, items)
            return result
        env = {**os.environ, "QUIZGEN_DATABASE_URL": url, "QUIZGEN_DATA_DIR": str(tmp),
               "QUIZGEN_RATE_LIMIT_PER_MINUTE": "100000000",
               "QUIZGEN_RATE_LIMIT_BURST": "10000000",
               "QUIZGEN_CORS_ORIGINS": json.dumps([ORIGIN])}
        server, base = serve(["quizgen.api.app:create_app", "--factory"], env)
        req = urllib.request.Request(base + SEARCH, headers={"Authorization": f"Bearer {key}"})
        body = urllib.request.urlopen(req, timeout=5).read()
        page = json.loads(body)
        assert len(page["items"]) == 20, page
        for path in (TEXT_SEARCH, *TEXT_VARIED):  # every text query answers
            req = urllib.request.Request(base + path, headers={"Authorization": f"Bearer {key}"})
            json.loads(urllib.request.urlopen(req, timeout=30).read())
        req = urllib.request.Request(base + SEARCH, headers={
            "Authorization": f"Bearer {key}", "Origin": ORIGIN})
        with urllib.request.urlopen(req, timeout=5) as answer:
            assert answer.headers["access-control-allow-origin"] == ORIGIN
        floor, floor_base = serve(["floor_app:app"], {**env, "FLOOR_BYTES": str(len(body))},
                                  cwd=Path(__file__).parent)
        lua = tmp / "variants.lua"
        lua.write_text('wrk.method = "POST"\nwrk.body = \'{"seed": 42, "count": 1}\'\n'
                       'wrk.headers["Content-Type"] = "application/json"\n')
        varied = tmp / "varied.lua"
        varied.write_text(_cycle(VARIED))
        text_varied = tmp / "text_varied.lua"
        text_varied.write_text(_cycle(TEXT_VARIED))
        variants = base + f"/v1/generators/{GENERATOR}/variants"
        # Warm-up: the first variant request derives and compiles the generator's model
        # (its cold time is in benchmarks/generators.py); measured here is steady state.
        wrk(base + SEARCH, key, 2, args.connections)
        wrk(variants, key, 2, args.connections, str(lua))
        wrk(floor_base + "/", key, 1, args.connections)
        result["stalls"] = stalls()
        result["item_search"] = wrk(base + SEARCH, key, args.duration, args.connections)
        result["machine_floor"] = wrk(floor_base + "/", key, args.duration, args.connections)
        result["item_search_varied"] = wrk(base + SEARCH, key, args.duration, args.connections,
                                           str(varied))
        result["item_search_with_origin"] = wrk(base + SEARCH, key, args.duration,
                                                args.connections, headers=(f"Origin: {ORIGIN}",))
        result["text_search"] = wrk(base + TEXT_SEARCH, key, args.duration, args.connections)
        result["text_search_varied"] = wrk(base + TEXT_SEARCH, key, args.duration,
                                           args.connections, str(text_varied))
        stop(floor)
        floor = None
        result["variant_generation"] = wrk(variants, key, args.duration, args.connections,
                                           str(lua))
        stop(server)
        server = None
        result["import_sync"] = sync_load(url, items)
    finally:
        stop(server)
        stop(floor)
        if schema:
            admin = make_engine(args.pg_url)
            with admin.begin() as conn:
                conn.execute(text(f'DROP SCHEMA IF EXISTS "{schema}" CASCADE'))
            admin.dispose()
        shutil.rmtree(tmp, ignore_errors=True)
    return result


def _cycle(paths: list[str]) -> str:
    """A wrk script asking for ``paths`` in turn."""
    return ("local paths = {" + ", ".join(f'"{v}"' for v in paths) + "}\n"
            "local i = 0\n"
            "request = function()\n  i = i % #paths + 1\n"
            "  return wrk.format(nil, paths[i])\nend\n")


def sync_load(url: str, items: list[Any]) -> dict[str, Any]:
    """The import path (``service.sync_items``, as ``quizgen import`` and the shipped banks use
    it) into a second, empty bank: rows prepared, existing ids looked up, new ones bulk-added;
    then the same items again (all unchanged)."""
    from quizgen.bank import service as svc
    from quizgen.bank.sql import SqlRepository

    repo = SqlRepository.from_url(url)
    try:
        owner = svc.system_user(repo)
        bank = repo.create_bank("bench-sync", "Bench sync", owner.id, visibility="public")
        t0, c0 = time.perf_counter(), cpu_time()
        first = svc.sync_items(repo, bank, items, owner.id)
        repo.wait_for_checkpoint()
        t1, c1 = time.perf_counter(), cpu_time()
        again = svc.sync_items(repo, bank, items, owner.id)
        t2, c2 = time.perf_counter(), cpu_time()
    finally:
        repo.engine.dispose()
    assert first.added == len(items) and again.unchanged == len(items), (first, again)
    n = len(items)
    return {"new_s": round(t1 - t0, 3), "new_items_per_s": round(n / (t1 - t0)),
            "new_items_per_cpu_s": round(n / (c1 - c0)),
            "unchanged_s": round(t2 - t1, 3),
            "unchanged_items_per_s": round(n / (t2 - t1)),
            "unchanged_items_per_cpu_s": round(n / (c2 - c1))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--db", choices=["sqlite", "postgresql", "both"], default="both")
    ap.add_argument("--items", type=int, default=100_000)
    ap.add_argument("--duration", type=int, default=10, choices=range(1, 11), metavar="1-10")
    ap.add_argument("--connections", type=int, default=20)
    ap.add_argument("--load-only", action="store_true",
                    help="the bulk load and the import path only (no server, no wrk)")
    ap.add_argument("--pg-url", default="postgresql+psycopg://postgres@127.0.0.1:5432/test")
    args = ap.parse_args()
    if shutil.which("wrk") is None and not args.load_only:
        sys.exit("wrk is not installed (apt-get install wrk)")
    items = make_items(args.items)
    kinds = ["sqlite", "postgresql"] if args.db == "both" else [args.db]
    results = [bench_db(k, args, items) for k in kinds]
    json.dump({"nproc": os.cpu_count(), "results": results}, sys.stdout, indent=2)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()

"""Server time of every web page at p50/p95, with 100,000 items in the database.

    python benchmarks/web.py [--items 100000] [--requests 30]

Pages are requested in process (Starlette's test client: no network, no browser), signed in
as an instructor, on SQLite with the shipped banks and a public bank of N generated items;
each page is requested ``--requests`` times after one warm-up. Target: p95 < 50 ms. Pages
that do work by design (five generator variants, a preview, a build) are listed with what
they do; a page answering 404 (not built yet) is reported and skipped.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent


def _api_bench() -> Any:
    spec = importlib.util.spec_from_file_location("bench_api", HERE / "api.py")
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--items", type=int, default=100_000)
    ap.add_argument("--requests", type=int, default=30)
    args = ap.parse_args()

    from fastapi.testclient import TestClient

    from quizgen.api.app import create_app
    from quizgen.bank import service as svc
    from quizgen.bank.sql import SqlRepository
    from quizgen.db import upgrade
    from quizgen.settings import Settings

    tmp = Path(tempfile.mkdtemp(prefix="quizgen-web-bench-"))
    url = f"sqlite:///{tmp / 'bench.sqlite3'}"
    upgrade(url)
    repo = SqlRepository.from_url(url)
    svc.load_shipped_banks(repo)
    _, key = svc.create_user(repo, "bench", "instructor")
    owner = svc.system_user(repo)
    bank = repo.create_bank("bench", "Bench", owner.id, visibility="public")
    t0 = time.perf_counter()
    prepared = [svc.new_item(i) for i in _api_bench().make_items(args.items)]
    for k in range(0, len(prepared), 20_000):
        repo.add_items(bank.id, prepared[k:k + 20_000], author_id=owner.id)
    repo.wait_for_checkpoint()
    repo.wait_for_search_index()
    load_s = time.perf_counter() - t0
    settings = Settings(data_dir=tmp, rate_limit_per_minute=10**7, rate_limit_burst=10**6)
    app = create_app(settings, repo)
    out: dict[str, Any] = {"items": args.items, "load_s": round(load_s, 1), "pages": {}}
    with TestClient(app) as c:
        page = c.get("/signin").text
        token = re.search(r'name="csrftoken" value="([^"]+)"', page)
        assert token
        r = c.post("/signin", data={"key": key, "next": "/", "csrftoken": token.group(1)},
                   follow_redirects=False)
        assert r.status_code == 303, r.text[:300]
        pages = [
            "/", "/banks/bench", "/items?bank=bench", "/items?bank=bench&q=pendulum",
            "/items?bank=bench&tag=t-07", "/items/bench:bench-050000",
            "/generators", "/generators/atwood.acceleration?seed=7",
            "/papers", "/papers/new",
            "/papers/counts?section_count=1&sections-0-source=bank&sections-0-bank=bench"
            "&sections-0-tags=t-07&sections-0-count=1",
            "/exports", "/imports", "/signin",
        ]
        for path in pages:
            first = c.get(path)
            if first.status_code == 404:
                out["pages"][path] = "404 (no such page yet)"
                continue
            times = []
            for _ in range(args.requests):
                t = time.perf_counter()
                resp = c.get(path)
                times.append((time.perf_counter() - t) * 1000)
                assert resp.status_code < 400, (path, resp.status_code)
            times.sort()
            p95 = times[min(len(times) - 1, int(round(0.95 * (len(times) - 1))))]
            out["pages"][path] = {"p50_ms": round(statistics.median(times), 1),
                                  "p95_ms": round(p95, 1),
                                  "meets_50ms": p95 < 50}
    repo.engine.dispose()
    json.dump(out, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()

"""Server time of every web page at p50/p95, with 100,000 items in the database.

    python benchmarks/web.py [--items 100000] [--requests 30] [--page-seconds 20]

Pages are requested in process (Starlette's test client: no network, no browser), signed in
as an instructor, on SQLite with the shipped banks and a public bank of N generated items
(bulk-loaded as ``benchmarks/api.py`` loads them), 1 in 100 of them with recorded statistics
(facility, flags); each page is requested ``--requests`` times after one warm-up, or for at
most ``--page-seconds`` (then with the requests it got: ``"requests"`` says how many), so a
run is bounded in time. Target: p95 < 50 ms, judged on the slowest page. A page answering
404 is reported and skipped.

The machine may be shared: the report gives the load average before and after, and each
page's p95 as a multiple of the cheapest page's (``/signin``: the session, the template and
the security headers, no data), a ratio that moves less with the load than milliseconds.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import re
import shutil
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
    ap.add_argument("--page-seconds", type=float, default=20.0)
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
    owner, key = svc.create_user(repo, "bench", "instructor")  # owns the bank: may edit
    bank = repo.create_bank("bench", "Bench", owner.id, visibility="public")
    t0 = time.perf_counter()
    prepared = [svc.new_item(i) for i in _api_bench().make_items(args.items)]
    for k in range(0, len(prepared), 20_000):
        repo.add_items(bank.id, prepared[k:k + 20_000], author_id=owner.id)
    repo.wait_for_checkpoint()
    repo.wait_for_search_index()
    load_s = time.perf_counter() - t0
    _record_statistics(repo, prepared, svc.statistics_key(repo, svc.OPERATOR, "bench"))
    del prepared
    settings = Settings(data_dir=tmp, rate_limit_per_minute=10**7, rate_limit_burst=10**6)
    app = create_app(settings, repo)
    out: dict[str, Any] = {"items": args.items, "load_s": round(load_s, 1),
                           "load_average_before": [round(x, 2) for x in os.getloadavg()],
                           "cores": os.cpu_count(), "pages": {}}
    middle = f"bench-{args.items // 2:06d}"
    with TestClient(app) as c:
        page = c.get("/signin").text
        token = re.search(r'name="csrftoken" value="([^"]+)"', page)
        assert token
        r = c.post("/signin", data={"key": key, "next": "/", "csrftoken": token.group(1)},
                   follow_redirects=False)
        assert r.status_code == 303, r.text[:300]
        counts = ("/papers/counts?section_count=1&sections-0-source=bank&sections-0-bank=bench"
                  "&sections-0-count=1")
        pages = [
            "/signin", "/", "/banks/bench", "/banks/bench?topic=classical-mechanics/particle",
            "/banks/bench?facility_min=0.2&facility_max=0.6", "/items?bank=bench",
            "/items", "/items?bank=bench&q=pendulum", "/items?q=pendulum",
            "/items?bank=bench&tag=t-07", "/items?bank=bench&flagged=yes",
            "/items?bank=bench&flagged=no",
            f"/items/bench:{middle}", f"/items/bench:{middle}/student",
            f"/items/bench:{middle}/versions", f"/items/bench:{middle}/edit",
            "/generators", "/generators/atwood.acceleration?seed=7",
            "/papers", "/papers/new", counts, counts + "&sections-0-tags=t-07",
            counts + "&sections-0-topic=classical-mechanics/lagrange&sections-0-difficulty=2"
            "&sections-0-difficulty=3&sections-0-types=single_choice",
            "/exports", "/imports",
        ]
        for path in pages:
            first = c.get(path)
            if first.status_code == 404:
                out["pages"][path] = "404 (no such page)"
                continue
            assert first.status_code < 400, (path, first.status_code)
            times = []
            started = time.perf_counter()
            for _ in range(args.requests):
                t = time.perf_counter()
                resp = c.get(path)
                times.append((time.perf_counter() - t) * 1000)
                assert resp.status_code < 400, (path, resp.status_code)
                if time.perf_counter() - started > args.page_seconds:
                    break
            times.sort()
            p95 = times[min(len(times) - 1, int(round(0.95 * (len(times) - 1))))]
            out["pages"][path] = {"p50_ms": round(statistics.median(times), 1),
                                  "p95_ms": round(p95, 1), "requests": len(times),
                                  "meets_50ms": p95 < 50}
    timed = {k: v for k, v in out["pages"].items() if isinstance(v, dict)}
    floor = timed["/signin"]["p95_ms"]
    for v in timed.values():
        v["p95_vs_signin"] = round(v["p95_ms"] / floor, 1)
    slowest = max(timed, key=lambda k: timed[k]["p95_ms"])
    out["slowest"] = {"page": slowest, **timed[slowest]}
    out["load_average_after"] = [round(x, 2) for x in os.getloadavg()]
    repo.engine.dispose()
    shutil.rmtree(tmp, ignore_errors=True)  # a 100k-item database is 300 MB
    json.dump(out, sys.stdout, indent=2)
    print()


def _record_statistics(repo: Any, prepared: list[Any], key: str) -> None:
    """One sitting measuring 1 item in 100 of the bench bank (facility spread over 0-1,
    1 in 5 of them flagged), as ``quizgen analyse --record`` files them."""
    from quizgen.bank.statistics import Sitting, SqlStatistics
    from quizgen.exam.analysis import Analysis, UnitStat

    units = tuple(UnitStat(
        key=ni.item_id, item_id=ni.item_id, generator=None, version=None, kind="single",
        label=ni.item_id, n=100, max_marks=1.0, facility=(k % 97) / 96, point_biserial=0.3,
        discrimination_27=0.3, blank_rate=0.0, options=(), variant_test=None,
        flags=("low discrimination",) if k % 5 == 0 else (), bank=key)
        for k, ni in enumerate(prepared[::100]))
    SqlStatistics(repo.engine).record(Sitting(paper_id="bench-sitting"), Analysis(
        students=100, units=units, mean=None, sd=None, highest=None, alpha=None,
        alpha_units=0, kr20=None, histogram=((), ())))


if __name__ == "__main__":
    main()

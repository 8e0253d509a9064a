"""Soak: ordinary requests beside hostile generator uploads, against a real ``quizgen serve``.

    python benchmarks/soak.py [--seconds 20] [--clients 4] [--hostile 2]

Starts ``quizgen serve`` (SQLite in a temp data dir, 1 worker) on a free port of 127.0.0.1,
then runs the same ordinary traffic twice for ``--seconds`` each: ``--clients`` threads
cycling through /healthz, an item search, one item, and two builtin variants — first alone,
then beside ``--hostile`` threads that upload hostile generators without pause (a model
whose algebra never ends, and a constant too large for any float), each of which costs a
limited worker its time limit and is refused. Prints one JSON document: per phase the
number of ordinary requests, failures, p50/p99 latency (ms), and the hostile uploads' codes;
and the p99 ratio (hostile ÷ quiet) against the bound stated in the README.

The machine is shared and a p99 is noisy: read the ratio beside ``quiet.p99_ms``.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "tests" / "fixtures" / "generators"
SHO = ROOT / "src" / "quizgen" / "generators" / "yaml" / "sho-period.yaml"
P99_BOUND = 2.0  # hostile uploads may at most double the ordinary requests' p99


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _call(url: str, key: str, body: dict[str, Any] | None = None) -> tuple[int, float]:
    data = json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(url, data=data, method="POST" if data else "GET",
                                 headers={"Authorization": f"Bearer {key}",
                                          "Content-Type": "application/json"})
    start = time.perf_counter()
    try:
        with urllib.request.urlopen(req, timeout=60) as r:
            r.read()
            code = r.status
    except urllib.error.HTTPError as exc:
        code = exc.code
    except OSError:
        code = 0
    return code, (time.perf_counter() - start) * 1000


def _phase(base: str, key: str, seconds: float, clients: int, hostile: int) -> dict[str, Any]:
    stop = time.monotonic() + seconds
    lat: list[float] = []
    fails: list[int] = []
    hostile_codes: list[int] = []
    lock = threading.Lock()
    calls = [
        (f"{base}/healthz", None),
        (f"{base}/v1/items?bank=classical-mechanics&limit=20", None),
        (f"{base}/v1/items/classical-mechanics:cm-seed-01", None),
        (f"{base}/v1/generators/atwood.acceleration/variants", {"seed": 1, "count": 2}),
    ]
    sources = [(FIXTURES / "hostile-slow-solve.yaml").read_text(),
               SHO.read_text().replace("id: oscillator.period-declarative", "id: soak.huge")
               .replace("aliases: [yaml.sho-period]\n", "").replace(
                   "distractors:", "constraints: ['exp(exp(exp(exp(1000)))) > 0']\n"
                                   "distractors:")]

    def ordinary(k: int) -> None:
        n = k
        while time.monotonic() < stop:
            url, body = calls[n % len(calls)]
            code, ms = _call(url, key, body)
            with lock:
                lat.append(ms)
                if code != 200:
                    fails.append(code)
            n += 1

    def attacker(k: int) -> None:
        n = k
        while time.monotonic() < stop:
            code, _ = _call(f"{base}/v1/generators", key,
                            {"source": sources[n % 2], "filename": "h.yaml"})
            with lock:
                hostile_codes.append(code)
            n += 1

    threads = [threading.Thread(target=ordinary, args=(k,)) for k in range(clients)]
    threads += [threading.Thread(target=attacker, args=(k,)) for k in range(hostile)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    lat.sort()
    return {
        "requests": len(lat), "failures": len(fails),
        "p50_ms": round(statistics.median(lat), 1) if lat else None,
        "p99_ms": round(lat[int(0.99 * (len(lat) - 1))], 1) if lat else None,
        "hostile_uploads": len(hostile_codes),
        "hostile_codes": sorted(set(hostile_codes)),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--clients", type=int, default=4)
    ap.add_argument("--hostile", type=int, default=2)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="quizgen-soak-") as tmp:
        env = {**os.environ, "QUIZGEN_DATA_DIR": tmp, "QUIZGEN_RATE_LIMIT_PER_MINUTE": "10000000",
               "QUIZGEN_RATE_LIMIT_BURST": "1000000"}
        env.pop("QUIZGEN_DATABASE_URL", None)
        cli = [sys.executable, "-c", "from quizgen.cli import main; main()"]
        subprocess.run([*cli, "db", "upgrade"], env=env, check=True, capture_output=True)
        made = subprocess.run([*cli, "user", "create", "soak", "--role", "instructor"],
                              env=env, check=True, capture_output=True, text=True)
        key = made.stdout.strip().splitlines()[-1]
        port = _free_port()
        base = f"http://127.0.0.1:{port}"
        proc = subprocess.Popen([*cli, "serve", "--port", str(port), "--log-level", "error"],
                                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            for _ in range(300):
                if _call(f"{base}/healthz", key)[0] == 200:
                    break
                time.sleep(0.2)
            _phase(base, key, 3, args.clients, 0)  # warm-up, not reported
            quiet = _phase(base, key, args.seconds, args.clients, 0)
            loud = _phase(base, key, args.seconds, args.clients, args.hostile)
        finally:
            proc.terminate()
            proc.wait(timeout=30)
    ratio = (loud["p99_ms"] / quiet["p99_ms"]) if quiet["p99_ms"] and loud["p99_ms"] else None
    print(json.dumps({"quiet": quiet, "beside_hostile_uploads": loud,
                      "p99_ratio": round(ratio, 2) if ratio else None,
                      "p99_bound": P99_BOUND,
                      "within_bound": bool(ratio is not None and ratio <= P99_BOUND
                                           and loud["failures"] == 0)}, indent=2))


if __name__ == "__main__":
    main()

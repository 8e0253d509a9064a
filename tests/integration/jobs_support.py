"""Brokers and ``quizgen worker`` processes for the job tests.

Each test run gets a queue name of its own (and, on Redis, its own database number), so
runs sharing the machine's Redis and RabbitMQ never take each other's tasks.
"""

from __future__ import annotations

import os
import secrets
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from tests.support import require

REDIS_URL = os.environ.get("QUIZGEN_TEST_REDIS_URL", "redis://127.0.0.1:6379/9")
AMQP_URL = os.environ.get("QUIZGEN_TEST_AMQP_URL", "amqp://guest:guest@127.0.0.1:5672//")
RUNNERS = ["embedded", "redis", "amqp"]
RUN = secrets.token_hex(4)
CLI = [sys.executable, "-c", "from quizgen.cli import main; main()"]


def broker_problem(name: str) -> str:
    """Why the broker cannot be used ('' when it can)."""
    try:
        if name == "redis":
            import redis

            redis.Redis.from_url(REDIS_URL, socket_connect_timeout=3).ping()
        else:
            from kombu import Connection

            with Connection(AMQP_URL, connect_timeout=3) as conn:
                conn.ensure_connection(max_retries=1)
        return ""
    except Exception as exc:  # any failure means: not available here
        url = REDIS_URL if name == "redis" else AMQP_URL
        return f"{name} broker at {url} unreachable: {type(exc).__name__}: {exc}"


def broker_settings(name: str, store: Path) -> dict[str, Any]:
    problem = broker_problem(name)
    require(not problem, problem)
    return {"broker_url": REDIS_URL if name == "redis" else AMQP_URL,
            "queue": f"quizgen-test-{RUN}-{name}-{secrets.token_hex(3)}",
            "file_store": store, "broker_visibility_timeout": 8.0}


class Workers:
    """``quizgen worker`` processes on the settings' broker and queue."""

    def __init__(self, settings: dict[str, Any]) -> None:
        self.settings = settings
        self.procs: list[subprocess.Popen[bytes]] = []
        self.logs: list[Path] = []
        self.db_url = ""
        self.concurrency = 1

    def env(self, db_url: str, data_dir: Path) -> dict[str, str]:
        env = dict(os.environ)
        env.update({
            "QUIZGEN_DATABASE_URL": db_url, "QUIZGEN_DATA_DIR": str(data_dir),
            "QUIZGEN_BROKER_URL": self.settings["broker_url"],
            "QUIZGEN_QUEUE": self.settings["queue"],
            "QUIZGEN_FILE_STORE": str(self.settings["file_store"]),
            "QUIZGEN_BROKER_VISIBILITY_TIMEOUT": str(self.settings["broker_visibility_timeout"]),
        })
        return env

    def start(self, db_url: str, concurrency: int = 1) -> subprocess.Popen[bytes]:
        data_dir = Path(self.settings["file_store"]).parent / f"worker-{len(self.procs)}"
        data_dir.mkdir(parents=True, exist_ok=True)
        log = data_dir / "worker.log"
        with open(log, "wb") as out:
            proc = subprocess.Popen([*CLI, "worker", "--concurrency", str(concurrency)],
                                    env=self.env(db_url, data_dir), stdout=out,
                                    stderr=subprocess.STDOUT)
        self.procs.append(proc)
        self.logs.append(log)
        deadline = time.monotonic() + 120
        while b"ready" not in log.read_bytes():
            if proc.poll() is not None:
                raise AssertionError(f"worker exited: {log.read_text()[-3000:]}")
            if time.monotonic() > deadline:
                raise AssertionError(f"worker not ready in 120 s: {log.read_text()[-3000:]}")
            time.sleep(0.2)
        return proc

    def ensure(self, db_url: str, count: int = 2) -> None:
        """``count`` live workers on ``db_url`` (restarted when the database changes)."""
        if db_url != self.db_url:
            self.stop()
            self.db_url = db_url
        self.procs = [p for p in self.procs if p.poll() is None]
        while len(self.procs) < count:
            self.start(db_url)

    def kill(self, proc: subprocess.Popen[bytes]) -> None:
        proc.send_signal(signal.SIGKILL)
        proc.wait(30)

    def stop(self) -> None:
        for p in self.procs:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in self.procs:
            try:
                p.wait(30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(10)
        self.procs = []

    def tail(self) -> str:
        return "\n".join(f"--- {log}\n{log.read_text()[-2000:]}" for log in self.logs
                         if log.exists())


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])

"""Browser tests: Playwright driving Debian's Chromium against a real ``quizgen serve``.

``live`` is a server started as users start it (``quizgen serve`` in its own process, its own
data dir), once per database kind — SQLite, and PostgreSQL in a fresh schema — for the whole
session. It has two instructors, alice and bob (their API keys in ``keys``, their passwords
in ``PASSWORDS``), and a private bank of
alice's (``alice-private``, three items). ``page`` is a fresh browser context (no cookies) on
that server; ``sign_in(page, user)`` signs in through the form.

Chromium is the system's (``apt-get install chromium``; another path in
``QUIZGEN_CHROMIUM``), started through ``executable_path``: Playwright downloads no browser.
Missing Chromium, Playwright or PostgreSQL skip these tests with the reason, and fail them
when ``CI=true``.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

from tests.support import require


def chromium_path() -> str | None:
    explicit = os.environ.get("QUIZGEN_CHROMIUM")
    if explicit:
        return explicit if Path(explicit).exists() else None
    for name in ("chromium", "chromium-browser"):
        found = shutil.which(name)
        if found:
            return found
    return None


@dataclass
class Live:
    """A running ``quizgen serve``."""

    db: str
    port: int
    proc: subprocess.Popen[bytes]
    data: Path
    env: dict[str, str]
    keys: dict[str, str] = field(default_factory=dict)

    @property
    def base(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def url(self, path: str) -> str:
        return self.base + path

    def api(self, method: str, path: str, user: str | None = None,
            body: Any = None) -> tuple[int, Any]:
        """One API request (JSON in, JSON out) as ``user``."""
        headers = {"Content-Type": "application/json"}
        if user is not None:
            headers["Authorization"] = f"Bearer {self.keys[user]}"
        data = json.dumps(body).encode() if body is not None else None
        req = urllib.request.Request(self.url(path), data=data, method=method, headers=headers)
        try:
            with urllib.request.urlopen(req, timeout=60) as r:
                raw = r.read()
                return r.status, json.loads(raw) if raw else None
        except urllib.error.HTTPError as e:
            raw = e.read()
            return e.code, json.loads(raw) if raw else None

    def cli(self, *args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([*_CLI, *args], env=self.env, check=True, capture_output=True,
                              text=True, timeout=300)


_CLI = [sys.executable, "-c", "from quizgen.cli import main; main()"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


PASSWORDS = {"alice": "correct horse battery", "bob": "staple tuna orbit"}


def _seed(live: Live) -> None:
    for name in ("alice", "bob"):
        made = subprocess.run(
            [*_CLI, "user", "create", name, "--role", "instructor", "--json",
             "--password-stdin"], input=PASSWORDS[name] + "\n", env=live.env, check=True,
            capture_output=True, text=True, timeout=300)
        live.keys[name] = json.loads(made.stdout)["key"]
    status, _ = live.api("POST", "/v1/banks", "alice",
                         {"name": "alice-private", "title": "Alice's drafts"})
    assert status == 201, status
    for item in PRIVATE_ITEMS:
        status, body = live.api("POST", "/v1/banks/alice-private/items", "alice", item)
        assert status == 201, body


PRIVATE_ITEMS: list[dict[str, Any]] = [
    {"id": "drafts-energy", "type": "single_choice",
     "stem": "A mass $m$ falls a height $h$. Its kinetic energy is",
     "options": [{"text": "$mgh$", "correct": True},
                 {"text": "$\\frac{1}{2}mgh$", "misconception": "half-factor"},
                 {"text": "$mg/h$"}, {"text": "$2mgh$"}],
     "explanation": "Energy is conserved: $\\tfrac12 m v^2 = mgh$.",
     "topic": "drafts/energy", "tags": ["energy", "draft"], "difficulty": 2,
     "bloom": "apply"},
    {"id": "drafts-spring", "type": "numeric",
     "stem": "A spring of constant $k = 200\\,\\mathrm{N/m}$ is stretched by 0.1 m. "
             "Find the stored energy.",
     "answer": {"value": 1.0, "tolerance_abs": 0.01, "unit": "J"},
     "topic": "drafts/energy/springs", "tags": ["energy"], "difficulty": 1},
    {"id": "drafts-momentum", "type": "true_false",
     "stem": "Momentum is conserved in every inelastic collision of an isolated system.",
     "answer": {"value": True}, "topic": "drafts/momentum", "tags": ["momentum"]},
]


def _start(db: str, root: Path, database_url: str) -> Live:
    data = root / "data"
    env = {**os.environ, "QUIZGEN_DATA_DIR": str(data), "HOME": str(root)}
    for name in ("QUIZGEN_DATABASE_URL", "MPLCONFIGDIR", "SQLITE_TMPDIR"):
        env.pop(name, None)
    if database_url:
        env["QUIZGEN_DATABASE_URL"] = database_url
    env["QUIZGEN_SIGNIN_PER_MINUTE"] = "600"  # every test signs in
    port = _free_port()
    live = Live(db, port, None, data, env)  # type: ignore[arg-type]
    subprocess.run([*_CLI, "db", "upgrade"], env=env, check=True, capture_output=True)
    log = (root / "serve.log").open("wb")
    live.proc = subprocess.Popen([*_CLI, "serve", "--port", str(port), "--log-level", "warning"],
                                 env=env, stdout=log, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 180  # a loaded 2-core machine starts slowly
    while True:
        try:
            urllib.request.urlopen(live.url("/healthz"), timeout=2).read()
            break
        except OSError:
            if live.proc.poll() is not None:
                pytest.fail("quizgen serve exited:\n" + (root / "serve.log").read_text())
            if time.monotonic() > deadline:
                live.proc.terminate()
                pytest.fail("quizgen serve did not answer within 180 s")
            time.sleep(0.3)
    _seed(live)
    return live


@pytest.fixture(scope="session", params=["sqlite", "postgresql"])
def live(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
         ) -> Iterator[Live]:
    """A real ``quizgen serve`` on a free port, on each database kind."""
    _require_browser()
    root = tmp_path_factory.mktemp(f"live-{request.param}")
    schema = ""
    url = ""
    if request.param == "postgresql":
        from tests.integration.conftest import drop_pg_schema, new_pg_schema, require_pg

        require_pg()
        schema, url = new_pg_schema()
    srv = _start(request.param, root, url)
    try:
        yield srv
    finally:
        srv.proc.terminate()
        try:
            srv.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            srv.proc.kill()
        if schema:
            drop_pg_schema(schema)


def _require_browser() -> None:
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        require(False, "playwright is not installed (pip install playwright)")
    require(chromium_path() is not None,
            "Chromium not found (apt-get install chromium, or set QUIZGEN_CHROMIUM)")


@pytest.fixture(scope="session")
def browser() -> Iterator[Any]:
    _require_browser()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=chromium_path(),
                              args=["--no-sandbox", "--disable-dev-shm-usage"])
        try:
            yield b
        finally:
            b.close()


@pytest.fixture
def page(browser: Any, live: Live) -> Iterator[Any]:
    """A fresh browser context (no cookies) whose relative URLs go to ``live``; a script
    error or a Content-Security-Policy violation on any page fails the test."""
    context = browser.new_context(base_url=live.base, viewport={"width": 1280, "height": 900})
    context.set_default_timeout(30_000)
    pg = context.new_page()
    problems: list[str] = []
    pg.on("pageerror", lambda exc: problems.append(f"page error: {exc}"))
    pg.on("console", lambda msg: problems.append(f"console {msg.type}: {msg.text}")
          if msg.type == "error" and "Content-Security-Policy" in msg.text else None)
    try:
        yield pg
    finally:
        context.close()
    assert not problems, problems


SignIn = Callable[..., None]


@pytest.fixture
def sign_in(live: Live) -> SignIn:
    """``sign_in(page, "alice")``: through the sign-in form with the user's API key
    (``with_password=True``: with the user name and password)."""

    def do(pg: Any, user: str, with_password: bool = False) -> None:
        pg.goto("/signin")
        if with_password:
            pg.get_by_label("User name").fill(user)
            pg.get_by_label("Password").fill(PASSWORDS[user])
        else:
            pg.get_by_label("API key").fill(live.keys[user])
        pg.get_by_role("button", name="Sign in").click()
        pg.wait_for_url(live.url("/"))

    return do

"""The service's command line: ``db upgrade|current``, ``user create``, ``key list|create|
revoke``, ``bank dump`` and ``serve`` (on a free local port, briefly)."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest
from typer.testing import CliRunner

from quizgen.bank import service as svc
from quizgen.bank.sql import SqlRepository
from quizgen.cli import app
from quizgen.errors import AuthError
from quizgen.settings import get_settings


@pytest.fixture
def cli_env(db_url: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[str]:
    monkeypatch.setenv("QUIZGEN_DATABASE_URL", db_url)
    monkeypatch.setenv("QUIZGEN_DATA_DIR", str(tmp_path / "data"))
    get_settings.cache_clear()
    yield db_url
    get_settings.cache_clear()


def run(*args: str) -> tuple[int, str, str]:
    r = CliRunner().invoke(app, list(args))
    return r.exit_code, r.stdout, r.stderr


def test_users_and_keys(cli_env: str) -> None:
    assert run("db", "upgrade")[0] == 0
    code, out, _ = run("db", "current", "--json")
    assert code == 0 and json.loads(out)["revision"]
    code, out, _ = run("user", "create", "ann", "--role", "admin", "--json")
    assert code == 0
    created = json.loads(out)
    key = created["key"]
    assert created["role"] == "admin" and len(key) >= 43
    code, out, err = run("user", "create", "ann")
    assert code != 0 and "already exists" in err and "Traceback" not in err
    code, _, err = run("user", "create", "bo", "--role", "root")
    assert code != 0 and "role" in err
    repo = SqlRepository.from_url(cli_env)
    try:
        assert svc.authenticate(repo, key).name == "ann"
        code, out, _ = run("key", "create", "ann", "--label", "ci")
        second = out.strip()
        assert code == 0 and second != key and svc.authenticate(repo, second).name == "ann"
        code, out, _ = run("key", "list", "--json")
        rows = json.loads(out)
        assert [r["label"] for r in rows] == ["initial", "ci"]
        assert key not in out and second not in out  # only prefixes are shown
        assert run("key", "revoke", str(rows[0]["id"]))[0] == 0
        assert run("key", "revoke", str(rows[0]["id"]))[0] != 0
        assert repo.user_by_key_hash(svc.hash_key(key)) is None
        stored = {k.prefix for k in repo.list_keys()}
        assert all(len(p) <= 12 for p in stored)
    finally:
        repo.engine.dispose()


def test_passwords_for_the_web_sign_in(cli_env: str) -> None:
    assert run("db", "upgrade")[0] == 0
    r = CliRunner().invoke(app, ["user", "create", "cy", "--password-stdin", "--json"],
                           input="tangerine dream\n")
    assert r.exit_code == 0, r.stderr
    assert set(json.loads(r.stdout)) == {"user", "role", "key"}  # still one document
    repo = SqlRepository.from_url(cli_env)
    try:
        principal, stored = svc.authenticate_password(repo, "cy", "tangerine dream")
        assert principal.name == "cy" and stored.startswith("$argon2id$")
        assert "tangerine" not in stored
        for name, password in (("cy", "tangerine dreams"), ("nobody", "tangerine dream")):
            with pytest.raises(AuthError, match="wrong user name or password"):
                svc.authenticate_password(repo, name, password)
        r = CliRunner().invoke(app, ["user", "password", "cy", "--password-stdin"],
                               input="short\n")
        assert r.exit_code != 0 and "8 to 1000 characters" in r.stderr
        r = CliRunner().invoke(app, ["user", "password", "cy", "--password-stdin"],
                               input="a longer secret\n")
        assert r.exit_code == 0, r.stderr
        assert svc.authenticate_password(repo, "cy", "a longer secret")[1] != stored
        with pytest.raises(AuthError):
            svc.authenticate_password(repo, "cy", "tangerine dream")
        assert run("user", "password", "cy", "--remove")[0] == 0
        assert repo.password_hash(principal.user_id or 0) is None
        assert run("user", "password", "nobody", "--remove")[0] != 0
    finally:
        repo.engine.dispose()


def test_bank_dump(cli_env: str, tmp_path: Path) -> None:
    from quizgen.cli.serve_cmd import prepare

    prepare()
    prepare()  # idempotent
    code, _, err = run("bank", "dump", "classical-mechanics", "-o", str(tmp_path / "out"))
    assert code == 0, err
    code, out, _ = run("bank", "validate", str(tmp_path / "out"))
    assert code == 0
    assert run("bank", "dump", "no-such-bank", "-o", str(tmp_path / "x"))[0] != 0


def test_serve_finishes_a_text_index_an_import_left_pending(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """``quizgen import`` exits once its rows are committed; a large load's text index is
    built on a background thread, which ends with the process. The server's start builds
    what such a process left (the first text search would otherwise, inside a request)."""
    import sqlite3

    from quizgen.bank.repository import ItemQuery, Reader
    from quizgen.bank.searchindex import INDEX_LATER_AFTER
    from quizgen.cli.serve_cmd import prepare

    data = tmp_path / "data"
    items = [{"id": f"w{k:05d}", "type": "single_choice", "stem": f"Where is wombat{k}?",
              "options": [{"text": "here", "correct": True}, {"text": "there"}]}
             for k in range(INDEX_LATER_AFTER)]
    file = tmp_path / "many.json"
    file.write_text(json.dumps({"schema": "quizgen-items/1", "items": items}))
    env = {**os.environ, "QUIZGEN_DATA_DIR": str(data)}
    env.pop("QUIZGEN_DATABASE_URL", None)
    # The import's process, ended before its background pass began (as one killed then).
    script = ("from quizgen.bank.searchindex import SearchIndexer\n"
              "SearchIndexer.request = lambda self: None\n"
              "from quizgen.cli import main\nmain()")
    done = subprocess.run([sys.executable, "-c", script, "import", "json", str(file),
                           "--into", "wombats"], env=env, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    database = data / "quizgen.sqlite3"

    def pending() -> int:
        with sqlite3.connect(database) as conn:
            return int(conn.execute("SELECT count(*) FROM search_pending").fetchone()[0])

    assert pending() == 1
    monkeypatch.setenv("QUIZGEN_DATA_DIR", str(data))
    monkeypatch.delenv("QUIZGEN_DATABASE_URL", raising=False)
    get_settings.cache_clear()
    try:
        prepare()
        assert "built the text index" in capsys.readouterr().err
        assert pending() == 0  # before any search asked
        prepare()
        assert "built the text index" not in capsys.readouterr().err
    finally:
        get_settings.cache_clear()
    repo = SqlRepository.from_url(f"sqlite:///{database}")
    try:
        page = repo.search(ItemQuery(reader=Reader(admin=True), q="wombat1999"))
        assert [i.item_id for i in page.items] == ["w01999"]
    finally:
        repo.engine.dispose()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_serve_starts_with_the_seed_bank(tmp_path: Path) -> None:
    port = _free_port()
    env = {**os.environ, "QUIZGEN_DATA_DIR": str(tmp_path / "data")}
    env.pop("QUIZGEN_DATABASE_URL", None)
    proc = subprocess.Popen(
        [sys.executable, "-c", "from quizgen.cli import main; main()", "serve", "--port",
         str(port), "--log-level", "warning"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 180  # a start on a loaded 2-core machine can take a minute
        while True:
            try:
                health = json.loads(urllib.request.urlopen(base + "/healthz", timeout=1).read())
                break
            except OSError:
                if proc.poll() is not None:
                    pytest.fail(proc.stderr.read().decode() if proc.stderr else "exited")
                if time.monotonic() > deadline:
                    pytest.fail("server did not start")
                time.sleep(0.2)
        assert health["status"] == "ok"
        assert (tmp_path / "data" / "quizgen.sqlite3").is_file()
        banks = json.loads(urllib.request.urlopen(base + "/v1/banks", timeout=5).read())
        assert [b["name"] for b in banks["banks"]] == ["classical-mechanics"]
        docs = urllib.request.urlopen(base + "/docs", timeout=5).read().decode()
        assert "swagger" in docs.lower()
        schema = json.loads(urllib.request.urlopen(base + "/openapi.json", timeout=5).read())
        assert "/v1/items" in schema["paths"]
    finally:
        proc.terminate()
        proc.wait(timeout=20)

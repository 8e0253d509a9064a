"""Database fixtures for the storage and API suites, over SQLite and PostgreSQL.

PostgreSQL is the server at 127.0.0.1:5432 (trust auth, database ``test``, user ``postgres``),
or ``QUIZGEN_TEST_PG_URL``. Each test session works in a fresh schema ``qz_<random>`` (its
``search_path`` set through the connection's ``options``) dropped at the end, so parallel and
earlier runs never collide. Unreachable: the PostgreSQL cases skip with the reason, or fail
when ``CI=true`` (``tests.support.require``).
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Iterator
from functools import lru_cache
from pathlib import Path
from typing import Any
from urllib.parse import quote

import pytest
from sqlalchemy import text

from quizgen.bank.memory import MemoryRepository
from quizgen.bank.models import Base
from quizgen.bank.repository import Repository
from quizgen.bank.sql import SqlRepository, make_engine
from tests.support import require

PG_BASE = os.environ.get(
    "QUIZGEN_TEST_PG_URL", "postgresql+psycopg://postgres@127.0.0.1:5432/test"
)


@lru_cache(maxsize=1)
def pg_problem() -> str:
    """Why PostgreSQL cannot be used ('' when it can)."""
    try:
        import psycopg

        conninfo = PG_BASE.replace("postgresql+psycopg://", "postgresql://")
        with psycopg.connect(conninfo, connect_timeout=3) as conn:
            conn.execute("select 1")
        return ""
    except Exception as exc:  # any failure means: not available here
        return f"PostgreSQL at {PG_BASE} unreachable: {type(exc).__name__}: {exc}"


def require_pg() -> None:
    problem = pg_problem()
    require(not problem, problem)


def pg_url(schema: str) -> str:
    return f"{PG_BASE}?options={quote(f'-csearch_path={schema}')}"


def new_pg_schema() -> tuple[str, str]:
    """Create a fresh schema; return (schema, URL whose connections use it)."""
    schema = "qz_" + secrets.token_hex(6)
    engine = make_engine(PG_BASE)
    with engine.begin() as conn:
        conn.execute(text(f'CREATE SCHEMA "{schema}"'))
    engine.dispose()
    return schema, pg_url(schema)


def drop_pg_schema(schema: str) -> None:
    engine = make_engine(PG_BASE)
    with engine.begin() as conn:
        conn.execute(text(f'DROP SCHEMA IF EXISTS "{schema}" CASCADE'))
    engine.dispose()


_PG_REPO: dict[str, SqlRepository] = {}


@pytest.fixture(scope="session")
def pg_session_url() -> Iterator[str]:
    """One migrated schema for the whole session (tables emptied before each test)."""
    require_pg()
    from quizgen.db import upgrade

    schema, url = new_pg_schema()
    upgrade(url)
    try:
        yield url
    finally:
        repo = _PG_REPO.pop(url, None)
        if repo is not None:
            repo.engine.dispose()
        drop_pg_schema(schema)


def _truncate(repo: SqlRepository) -> None:
    names = ", ".join(f'"{t.name}"' for t in Base.metadata.sorted_tables)
    with repo.engine.begin() as conn:
        conn.execute(text(f"TRUNCATE {names} RESTART IDENTITY CASCADE"))


def _sqlite_repo(tmp_path: Path) -> SqlRepository:
    repo = SqlRepository.from_url(f"sqlite:///{tmp_path / 'quizgen.sqlite3'}")
    repo.create_all()
    return repo


@pytest.fixture(params=["sqlite", "postgresql"])
def db_url(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[str]:
    """A URL of an empty, migrated database of each kind."""
    if request.param == "sqlite":
        from quizgen.db import upgrade

        url = f"sqlite:///{tmp_path / 'quizgen.sqlite3'}"
        upgrade(url)
        yield url
        return
    url = request.getfixturevalue("pg_session_url")
    repo = _PG_REPO.setdefault(url, SqlRepository.from_url(url))
    _truncate(repo)
    yield url


@pytest.fixture(params=["memory", "sqlite", "postgresql"])
def repo(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[Repository]:
    """An empty repository of each implementation (the contract tests run on all three)."""
    if request.param == "memory":
        yield MemoryRepository()
    elif request.param == "sqlite":
        r = _sqlite_repo(tmp_path)
        yield r
        r.engine.dispose()
    else:
        url = request.getfixturevalue("pg_session_url")
        r = _PG_REPO.setdefault(url, SqlRepository.from_url(url))
        _truncate(r)
        yield r


@pytest.fixture(params=["sqlite", "postgresql"])
def sql_repo(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[SqlRepository]:
    """An empty SQL repository of each database kind."""
    if request.param == "sqlite":
        r = _sqlite_repo(tmp_path)
        yield r
        r.engine.dispose()
    else:
        url = request.getfixturevalue("pg_session_url")
        r = _PG_REPO.setdefault(url, SqlRepository.from_url(url))
        _truncate(r)
        yield r


# ---------------------------------------------------------------- API fixtures


class Api:
    """A TestClient over a fresh database with the shipped banks and four users' keys."""

    def __init__(self, url: str, tmp: Path) -> None:
        from fastapi.testclient import TestClient

        from quizgen.api.app import create_app
        from quizgen.bank import service as svc

        self.repo = SqlRepository.from_url(url)
        svc.load_shipped_banks(self.repo)
        self.keys: dict[str, str] = {}
        for name, role in (("admin", "admin"), ("alice", "instructor"), ("vic", "instructor"),
                           ("olga", "instructor")):
            _, self.keys[name] = svc.create_user(self.repo, name, role)
        # job_wait_seconds: a build on a loaded machine still answers 201, as the tests expect
        self.settings = self.make_settings(data_dir=tmp, job_wait_seconds=300,
                                           rate_limit_per_minute=10**7, rate_limit_burst=10**6,
                                           max_body_bytes=1024 * 1024)
        self.app = create_app(self.settings, self.repo)
        self.client = TestClient(self.app, raise_server_exceptions=False)

    def make_settings(self, **kw: Any) -> Any:
        from quizgen.settings import Settings

        return Settings(**kw)

    def h(self, who: str | None) -> dict[str, str]:
        return {"Authorization": f"Bearer {self.keys[who]}"} if who else {}


@pytest.fixture
def api(db_url: str, tmp_path: Path) -> Iterator[Api]:
    a = Api(db_url, tmp_path)
    with a.client:
        yield a
    a.repo.engine.dispose()

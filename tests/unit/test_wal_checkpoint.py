"""The background WAL checkpointer: copies the log into the file, never creates a database."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest
from sqlalchemy import create_engine

from quizgen.bank.sql import SQLITE_BUSY_MS, SQLITE_MMAP_BYTES, make_engine
from quizgen.bank.walcheckpoint import WalCheckpointer
from quizgen.errors import ValidationError


def test_checkpoint_copies_the_log_into_the_file(tmp_path: Path) -> None:
    path = tmp_path / "w.sqlite3"
    writer = sqlite3.connect(path, isolation_level=None)
    writer.execute("PRAGMA journal_mode=WAL")
    writer.execute("PRAGMA wal_autocheckpoint=0")
    writer.execute("CREATE TABLE t (x TEXT)")
    writer.executemany("INSERT INTO t VALUES (?)", [("x" * 500,)] * 2000)
    pages = writer.execute("PRAGMA page_count").fetchone()[0]
    size = writer.execute("PRAGMA page_size").fetchone()[0]
    assert path.stat().st_size < pages * size  # the rows are in the log only
    engine = make_engine(f"sqlite:///{path}")
    try:
        checkpointer = WalCheckpointer(engine)
        checkpointer.request()
        checkpointer.request()  # while one runs: served by the same thread
        assert checkpointer.wait(timeout=30)
        assert path.stat().st_size == pages * size
        assert writer.execute("SELECT count(*) FROM t").fetchone()[0] == 2000
    finally:
        engine.dispose()
        writer.close()


def test_nothing_to_do_without_a_file(tmp_path: Path) -> None:
    memory = create_engine("sqlite://")
    gone = tmp_path / "gone.sqlite3"
    deleted = make_engine(f"sqlite:///{gone}")
    try:
        for engine in (memory, deleted):
            checkpointer = WalCheckpointer(engine)
            assert checkpointer.wait(timeout=1)  # nothing pending
            checkpointer.request()
            assert checkpointer.wait(timeout=30)
        assert not gone.exists()  # a deleted database is not created again
    finally:
        memory.dispose()
        deleted.dispose()


@pytest.mark.parametrize("url", ["sqlite://", "sqlite:///:memory:", "mysql://u@localhost/db"])
def test_unsupported_databases_are_refused_with_a_reason(url: str) -> None:
    with pytest.raises(ValidationError, match="SQLite|in-memory"):
        make_engine(url)


def test_every_sqlite_connection_gets_the_settings(tmp_path: Path) -> None:
    engine = make_engine(f"sqlite:///{tmp_path / 'settings.sqlite3'}")
    try:
        with engine.connect() as conn:
            setting = {name: conn.exec_driver_sql(f"PRAGMA {name}").scalar() for name in
                       ("journal_mode", "busy_timeout", "foreign_keys", "synchronous",
                        "mmap_size")}
    finally:
        engine.dispose()
    assert setting == {"journal_mode": "wal", "busy_timeout": SQLITE_BUSY_MS,
                       "foreign_keys": 1, "synchronous": 1, "mmap_size": SQLITE_MMAP_BYTES}

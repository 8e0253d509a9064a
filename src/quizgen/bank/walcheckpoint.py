"""Background WAL checkpoints for SQLite bulk loads.

A bulk load commits tens of megabytes into the write-ahead log. SQLite's automatic checkpoint
would copy them into the database file inside the loader's ``COMMIT`` (about a seventh of the
load). Large bulk transactions turn it off for themselves (``SqlRepository.add_items``) and ask
this class for a ``PASSIVE`` checkpoint on its own thread instead, as SQLite's WAL
documentation suggests for large writes: the caller returns at once, the next load overlaps
the copy, and no reader or writer waits for it. Nothing depends on it for durability: committed frames are safe in the
log, and the next automatic checkpoint of any connection would copy them anyway.
"""

from __future__ import annotations

import logging
import threading
from pathlib import Path

from sqlalchemy import Engine

from quizgen import forksafe

log = logging.getLogger(__name__)


class WalCheckpointer:
    """At most one checkpoint thread per engine; a request made while it runs is served by
    one more pass, so frames committed after a pass began are not left behind."""

    def __init__(self, engine: Engine) -> None:
        self._engine = engine
        database = engine.url.database or ""
        self._path = (Path(database) if engine.dialect.name == "sqlite" and database
                      and database != ":memory:" else None)
        self._lock = forksafe.lock()
        self._wanted = False
        self._thread: threading.Thread | None = None

    def request(self) -> None:
        """Checkpoint soon, on the background thread (nothing for an in-memory database)."""
        if self._path is None:
            return
        with self._lock:
            self._wanted = True
            if self._thread is not None:
                return
            self._thread = threading.Thread(target=self._run, name="quizgen-wal-checkpoint",
                                            daemon=True)
            self._thread.start()

    def wait(self, timeout: float | None = None) -> bool:
        """Wait until no checkpoint is pending; ``False`` if ``timeout`` ran out first."""
        with self._lock:
            thread = self._thread
        if thread is not None:
            thread.join(timeout)
            return not thread.is_alive()
        return True

    def _run(self) -> None:
        while True:
            with self._lock:
                if not self._wanted or self._path is None or not self._path.exists():
                    self._thread = None  # a deleted database: nothing to copy, nothing to create
                    return
                self._wanted = False
            try:
                raw = self._engine.raw_connection()
                try:
                    raw.driver_connection.execute(  # type: ignore[union-attr]
                        "PRAGMA wal_checkpoint(PASSIVE)")
                finally:
                    raw.close()
            except Exception as exc:  # noqa: BLE001 - a background thread has no caller to tell
                log.warning("WAL checkpoint of %s failed: %s", self._path, exc)

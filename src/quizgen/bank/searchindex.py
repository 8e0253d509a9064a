"""The full-text index beside ``items``, in each database's own engine.

Both index the two word columns of ``items`` (``search_main``: stem and options, weighted
first; ``search_more``: the rest; see :mod:`quizgen.bank.fulltext`).

**SQLite**: two FTS5 tables with ``items`` as their external content (the words are stored
once, in ``items``): ``items_fts`` over both columns and ``items_fts_main`` over the stem and
options alone — tier 0 of a search reads the second, so a word found only in explanations
costs one lookup there instead of a scan of every posting for its column (FTS5 filters
columns posting by posting). They are kept in step by triggers inside the writing transaction: insert, new version,
restore and any other change of the words. Bulk loads are the exception, because FTS5 adds
more than the rest of the insert costs (100k items: about 1.4 s on top of 1.5 s): a bulk load
records its new rows' key range in ``search_pending`` in its own transaction (the triggers
skip those rows) and they are indexed by one ``INSERT … SELECT`` per chunk — in the same
transaction for a small load, after the commit on a background thread for a large one
(:class:`SearchIndexer`). A text search that finds a range still pending indexes it first,
so no search ever misses a committed item; a crash leaves the range recorded, not lost.

**PostgreSQL**: stored generated ``tsvector`` columns with GIN indexes, in the ``simple``
configuration (no stemming, no stop words): ``search_vector`` (weight A for ``search_main``,
B for ``search_more``) and ``search_main_vector`` (the stem and options alone, for tier 0:
the planner's statistics know nothing of weights, and took a word found only in
explanations for a common one); the server computes them on every insert and update,
``COPY`` included.

Neither is an ORM table or column, so :func:`include_name` keeps them out of Alembic's
comparison with the models; migration 0004 creates the same objects (a test compares them).
A future migration that rebuilds ``items`` on SQLite must create the triggers again.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable, Iterable
from typing import Any

from sqlalchemy import DDL, Engine, Table, event
from sqlalchemy.engine import Connection

from quizgen import forksafe

log = logging.getLogger(__name__)

FTS_TABLE = "items_fts"
FTS_MAIN_TABLE = "items_fts_main"
PENDING_TABLE = "search_pending"
PG_COLUMN = "search_vector"
PG_MAIN_COLUMN = "search_main_vector"
PG_INDEXES = ("ix_items_search_vector", "ix_items_search_main_vector")
INDEX_LATER_AFTER = 2_000  # bulk loads at least this large are indexed after their commit
INDEX_CHUNK = 20_000  # rows per indexing transaction (writers wait at most one chunk)

_NOT_PENDING = ("WHEN NOT EXISTS (SELECT 1 FROM search_pending "
                "WHERE search_pending.lo <= {row}.pk AND search_pending.hi >= {row}.pk)")
_ADD = ("INSERT INTO items_fts (rowid, search_main, search_more) "
        "VALUES (new.pk, new.search_main, new.search_more); "
        "INSERT INTO items_fts_main (rowid, search_main) VALUES (new.pk, new.search_main);")
_REMOVE = ("INSERT INTO items_fts (items_fts, rowid, search_main, search_more) "
           "VALUES ('delete', old.pk, old.search_main, old.search_more); "
           "INSERT INTO items_fts_main (items_fts_main, rowid, search_main) "
           "VALUES ('delete', old.pk, old.search_main);")

_INSERT_TRIGGER = (f"CREATE TRIGGER items_fts_insert AFTER INSERT ON items "
                   f"{_NOT_PENDING.format(row='new')} BEGIN {_ADD} END")
SQLITE_DDL = (
    "CREATE TABLE search_pending (lo INTEGER NOT NULL PRIMARY KEY, hi INTEGER NOT NULL)",
    "CREATE VIRTUAL TABLE items_fts USING fts5(search_main, search_more, content='items', "
    "content_rowid='pk', columnsize=0, tokenize='unicode61 remove_diacritics 0')",
    "CREATE VIRTUAL TABLE items_fts_main USING fts5(search_main, content='items', "
    "content_rowid='pk', columnsize=0, tokenize='unicode61 remove_diacritics 0')",
    _INSERT_TRIGGER,
    "CREATE TRIGGER items_fts_update AFTER UPDATE OF search_main, search_more ON items "
    f"{_NOT_PENDING.format(row='old')} BEGIN {_REMOVE} {_ADD} END",
    f"CREATE TRIGGER items_fts_delete AFTER DELETE ON items {_NOT_PENDING.format(row='old')} "
    f"BEGIN {_REMOVE} END",
)
SQLITE_DROP = (
    "DROP TRIGGER IF EXISTS items_fts_delete",
    "DROP TRIGGER IF EXISTS items_fts_update",
    "DROP TRIGGER IF EXISTS items_fts_insert",
    "DROP TABLE IF EXISTS items_fts_main",
    "DROP TABLE IF EXISTS items_fts",
    "DROP TABLE IF EXISTS search_pending",
)
PG_DDL = (
    "ALTER TABLE items ADD COLUMN search_vector tsvector GENERATED ALWAYS AS ("
    "setweight(to_tsvector('simple'::regconfig, search_main), 'A') || "
    "setweight(to_tsvector('simple'::regconfig, search_more), 'B')) STORED",
    "CREATE INDEX ix_items_search_vector ON items USING gin (search_vector)",
    "ALTER TABLE items ADD COLUMN search_main_vector tsvector GENERATED ALWAYS AS ("
    "to_tsvector('simple'::regconfig, search_main)) STORED",
    "CREATE INDEX ix_items_search_main_vector ON items USING gin (search_main_vector)",
)
PG_DROP = (
    "DROP INDEX IF EXISTS ix_items_search_main_vector",
    "ALTER TABLE items DROP COLUMN IF EXISTS search_main_vector",
    "DROP INDEX IF EXISTS ix_items_search_vector",
    "ALTER TABLE items DROP COLUMN IF EXISTS search_vector",
)

_INDEX_RANGE = (
    "INSERT INTO items_fts (rowid, search_main, search_more) "
    "SELECT pk, search_main, search_more FROM items WHERE pk BETWEEN ? AND ?",
    "INSERT INTO items_fts_main (rowid, search_main) "
    "SELECT pk, search_main FROM items WHERE pk BETWEEN ? AND ?",
)


def attach(items: Table) -> None:
    """Create (and drop) the index with ``items`` in ``metadata.create_all`` (tests)."""
    for dialect, create, drop in (("sqlite", SQLITE_DDL, SQLITE_DROP),
                                  ("postgresql", PG_DDL, PG_DROP)):
        for when, statements in (("after_create", create), ("before_drop", drop)):
            for stmt in statements:
                ddl = DDL(stmt)  # type: ignore[no-untyped-call]
                event.listen(items, when, ddl.execute_if(dialect=dialect))


def include_name(name: str | None, type_: str, parent_names: Any) -> bool:
    """Alembic's ``include_name``: the index's tables, column and index are not models."""
    if type_ == "table":
        return not (name == PENDING_TABLE or (name or "").startswith(FTS_TABLE))
    if type_ == "column":
        return not (name in (PG_COLUMN, PG_MAIN_COLUMN)
                    and parent_names.get("table_name") == "items")
    if type_ == "index":
        return name not in PG_INDEXES
    return True


# ---------------------------------------------------------------- SQLite bulk loads


def mark_pending(conn: Connection, pks: list[int]) -> None:
    """Register a bulk load's new keys (consecutive, ascending) before they are inserted; a
    range that starts at the same key is extended (a load's next batch)."""
    conn.exec_driver_sql("INSERT INTO search_pending (lo, hi) VALUES (?, ?) "
                         "ON CONFLICT (lo) DO UPDATE SET hi = excluded.hi", (pks[0], pks[-1]))


def suspend_insert_trigger(conn: Connection) -> None:
    """Drop the insert trigger inside a large bulk transaction whose every new row is in a
    pending range: the trigger would skip each of them after a lookup (a seventh of the
    insert). :func:`restore_insert_trigger` before the commit; a rollback restores it too,
    and no other writer runs meanwhile (the transaction holds the write lock)."""
    conn.exec_driver_sql("DROP TRIGGER items_fts_insert")


def restore_insert_trigger(conn: Connection) -> None:
    conn.exec_driver_sql(_INSERT_TRIGGER)


def index_pending(conn: Connection, limit: int | None = None, *, only: int | None = None) -> int:
    """Index pending rows (about ``limit`` at most; only the range starting at ``only`` if
    given) inside the caller's write transaction; returns how many keys were covered."""
    done = 0
    sql = "SELECT lo, hi FROM search_pending"
    ranges: Iterable[Any] = conn.exec_driver_sql(
        sql + " WHERE lo = ?" if only is not None else sql + " ORDER BY lo",
        (only,) if only is not None else ()).all()
    for lo, hi in ranges:
        top = hi if limit is None else min(hi, lo + limit - done - 1)
        for stmt in _INDEX_RANGE:
            conn.exec_driver_sql(stmt, (lo, top))
        done += top - lo + 1
        if top == hi:
            conn.exec_driver_sql("DELETE FROM search_pending WHERE lo = ?", (lo,))
        else:
            conn.exec_driver_sql("UPDATE search_pending SET lo = ? WHERE lo = ?", (top + 1, lo))
        if limit is not None and done >= limit:
            break
    return done


def has_pending(raw: Any) -> bool:
    """Whether any range waits (a DBAPI connection: one indexed lookup)."""
    cur = raw.cursor()
    try:
        cur.execute("SELECT 1 FROM search_pending LIMIT 1")
        return cur.fetchone() is not None
    finally:
        cur.close()


class SearchIndexer:
    """Indexes pending ranges on one background thread, a chunk per write transaction
    (so other writers wait for one chunk at most); ``catch_up`` does it on the caller's
    thread (a text search that must see every committed item)."""

    def __init__(self, write_engine: Engine, then: Callable[[], None] = lambda: None) -> None:
        self._engine = write_engine
        self._then = then  # after a background pass (the WAL checkpoint)
        self._lock = forksafe.lock()
        self._wanted = False
        self._thread: threading.Thread | None = None

    def request(self) -> None:
        with self._lock:
            self._wanted = True
            if self._thread is not None:
                return
            self._thread = threading.Thread(target=self._run, name="quizgen-search-index",
                                            daemon=True)
            self._thread.start()

    def catch_up(self) -> bool:
        """Index every pending row on the caller's thread; whether any was pending."""
        pending = False
        while self._chunk():
            pending = True
        return pending

    def finish(self) -> bool:
        """:meth:`catch_up`, then merge the segments if anything was indexed (a load whose
        process ended before its background pass did: ``quizgen import`` exits once its
        rows are committed)."""
        if not self.catch_up():
            return False
        self._optimize()
        return True

    def wait(self, timeout: float | None = None) -> bool:
        with self._lock:
            thread = self._thread
        if thread is not None:
            thread.join(timeout)
            return not thread.is_alive()
        return True

    def _chunk(self) -> int:
        with self._engine.begin() as conn:
            return index_pending(conn, INDEX_CHUNK)

    def _optimize(self) -> None:
        """Merge the index's segments into one b-tree per table: a bulk load leaves dozens,
        and a query reads every one (100k items: searches about twice as fast after it,
        1.6 s of work here, on this thread)."""
        with self._engine.begin() as conn:
            for name in (FTS_TABLE, FTS_MAIN_TABLE):
                conn.exec_driver_sql(f"INSERT INTO {name} ({name}) VALUES ('optimize')")

    def _run(self) -> None:
        while True:
            with self._lock:
                if not self._wanted:
                    self._thread = None
                    return
                self._wanted = False
            try:
                self.catch_up()
                self._optimize()
                self._then()
            except Exception as exc:  # noqa: BLE001 - a background thread has no caller to tell
                # The ranges stay recorded: the next text search indexes them.
                log.warning("building the search index failed: %s", exc)

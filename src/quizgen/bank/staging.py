"""Prepared rows handed over as small SQLite files (bulk loads into SQLite).

A bulk load's rows are prepared by forked workers (:func:`quizgen.bank.service.prepared_batches`).
Sent back as Python values, each row cost the loading process more to decode and to bind into
``INSERT`` statements than the workers spent making it. For a SQLite store, a worker writes its
batch into a file of its own instead (:func:`write_rows`: no index, no journal), and the store
copies the file's rows in with ``INSERT … SELECT`` from the attached file: the copy runs inside
SQLite, and the loading process touches none of the values.

A :class:`StagedRows` is still a sequence of :class:`~quizgen.bank.repository.NewItem` (read
from its file on first use) for any store that takes rows as values.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Iterator, Mapping, Sequence
from itertools import chain
from pathlib import Path
from typing import Any, overload

from quizgen.bank.repository import NewItem

# The columns of a staged row: NewItem's fields but the tags (in their own table), after ``k``,
# the row's place in its batch.
ROW_COLUMNS = tuple(f for f in NewItem._fields if f != "tags")
ROWS_PER_INSERT = 1024  # rows per multi-row INSERT
# A staged batch (4,000 rows, about 4 MB) is written once and read once: in SQLite's largest
# pages it takes a sixteenth of the system calls of its default 4 KiB ones to write and to copy
# in (a 100k-item load: 62k → 37k pwrite calls, and about a tenth less CPU in both processes).
STAGED_PAGE_SIZE = 65_536


def insert_columns(cursor: sqlite3.Cursor, table: str, columns: Mapping[str, Sequence[Any]],
                   n: int) -> None:
    """Insert ``n`` rows given column by column (``table`` and the names are ours, never
    input), many rows per ``INSERT … VALUES (…), (…)``: one statement step per thousand rows
    instead of one per row (the driver's per-row overhead was a third of a small row's cost)."""
    width = len(columns)
    limit = cursor.connection.getlimit(sqlite3.SQLITE_LIMIT_VARIABLE_NUMBER)
    per = max(1, min(ROWS_PER_INSERT, limit // width))
    head = f"INSERT INTO {table} ({', '.join(columns)}) VALUES "
    one = "(" + ", ".join("?" * width) + ")"
    full = head + ", ".join([one] * per)
    for k in range(0, n, per):
        rows = min(per, n - k)
        flat: list[Any] = [None] * (rows * width)
        for j, col in enumerate(columns.values()):
            flat[j::width] = col[k:k + rows]
        cursor.execute(full if rows == per else head + ", ".join([one] * rows), flat)


def write_rows(path: Path, rows: Sequence[NewItem]) -> None:
    """Write ``rows`` into a new SQLite file at ``path``: tables ``rows`` (``k`` and
    :data:`ROW_COLUMNS`) and ``tags`` (``k``, ``tag``), ``k`` being the row's place. A file
    left there (by a worker killed while writing it) is replaced."""
    path.unlink(missing_ok=True)
    conn = sqlite3.connect(path, isolation_level=None)
    try:
        cur = conn.cursor()
        cur.execute(f"PRAGMA page_size={STAGED_PAGE_SIZE}")  # before the first table
        cur.execute("PRAGMA journal_mode=OFF")  # a file nobody reads until it is complete
        cur.execute("PRAGMA synchronous=OFF")
        cur.execute(f"CREATE TABLE rows (k INTEGER PRIMARY KEY, {', '.join(ROW_COLUMNS)})")
        cur.execute("CREATE TABLE tags (k INTEGER NOT NULL, tag TEXT NOT NULL)")
        cur.execute("BEGIN")
        n = len(rows)
        columns: dict[str, Sequence[Any]] = {"k": range(n)}
        for name in ROW_COLUMNS:
            columns[name] = [getattr(r, name) for r in rows]
        insert_columns(cur, "rows", columns, n)
        tags = [r.tags for r in rows]
        places = [k for k, t in enumerate(tags) for _ in t]
        insert_columns(cur, "tags", {"k": places, "tag": [g for t in tags for g in t]},
                       len(places))
        cur.execute("COMMIT")
    finally:
        conn.close()


def read_rows(path: Path) -> list[NewItem]:
    """The rows :func:`write_rows` wrote, in order."""
    conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        tags: dict[int, list[str]] = {}
        for k, tag in conn.execute("SELECT k, tag FROM tags ORDER BY rowid"):
            tags.setdefault(k, []).append(tag)
        out = []
        for k, *values in conn.execute(f"SELECT k, {', '.join(ROW_COLUMNS)} FROM rows ORDER BY k"):
            fields = dict(zip(ROW_COLUMNS, values, strict=True))
            out.append(NewItem(tags=tuple(tags.get(k, ())), **fields))
        return out
    finally:
        conn.close()


class StagedRows(Sequence[NewItem]):
    """A batch of rows kept in a file (:func:`write_rows`), with its item ids at hand. A SQL
    store that takes it removes the file once the transaction that read it has ended."""

    def __init__(self, path: Path, item_ids: list[str]) -> None:
        self.path = path
        self.item_ids = item_ids
        self._rows: list[NewItem] | None = None

    def rows(self) -> list[NewItem]:
        """The rows, read from the file once."""
        if self._rows is None:
            self._rows = read_rows(self.path)
            if [r.item_id for r in self._rows] != self.item_ids:
                raise RuntimeError(f"staged rows {self.path} do not match their batch")
        return self._rows

    def __len__(self) -> int:
        return len(self.item_ids)

    @overload
    def __getitem__(self, index: int) -> NewItem: ...
    @overload
    def __getitem__(self, index: slice) -> Sequence[NewItem]: ...
    def __getitem__(self, index: int | slice) -> NewItem | Sequence[NewItem]:
        return self.rows()[index]

    def __iter__(self) -> Iterator[NewItem]:
        return iter(self.rows())


class Batches(Sequence[NewItem]):
    """Several batches (lists or :class:`StagedRows`) given as one sequence of rows, which a
    SQL store inserts part by part (each staged part copied in by SQLite)."""

    def __init__(self, parts: Sequence[Sequence[NewItem]]) -> None:
        self.parts = [p for p in parts if len(p)]
        self._rows: list[NewItem] | None = None

    def __len__(self) -> int:
        return sum(map(len, self.parts))

    @overload
    def __getitem__(self, index: int) -> NewItem: ...
    @overload
    def __getitem__(self, index: slice) -> Sequence[NewItem]: ...
    def __getitem__(self, index: int | slice) -> NewItem | Sequence[NewItem]:
        if self._rows is None:
            self._rows = list(self)
        return self._rows[index]

    def __iter__(self) -> Iterator[NewItem]:
        return chain.from_iterable(self.parts)

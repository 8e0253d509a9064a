"""Full-text search index: items' words in two ranked columns, indexed by each database

``items.search_text`` (one lower-cased string, searched with ``LIKE '%word%'``: every row
read) becomes ``search_main`` (the words of the stem and options) and ``search_more`` (the
explanation, feedback, topic and tags), filled from each item's current version. SQLite gets
two FTS5 tables (both columns; the first alone), external content ``items``, with the triggers
that keep them in step, and the ``search_pending`` table of bulk-loaded key ranges not yet
indexed; PostgreSQL two stored generated ``tsvector`` columns (both, weights A and B; the
first alone) with GIN indexes. The SQL and the word rule
are copied here as they were at this revision (``quizgen.bank.searchindex`` and
``quizgen.bank.fulltext``; the migration tests compare them); downgrade restores
``search_text`` computed as the previous release did.

Revision ID: 0004
Revises: 0003
Create Date: 2026-12-20
"""

from __future__ import annotations

import json
import re
import unicodedata
from collections.abc import Iterator, Sequence
from typing import Any

import sqlalchemy as sa
from alembic import op

revision: str = "0004"
down_revision: str | None = "0003"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

BATCH = 5_000

_NOT_PENDING = ("WHEN NOT EXISTS (SELECT 1 FROM search_pending "
                "WHERE search_pending.lo <= {row}.pk AND search_pending.hi >= {row}.pk)")
_ADD = ("INSERT INTO items_fts (rowid, search_main, search_more) "
        "VALUES (new.pk, new.search_main, new.search_more); "
        "INSERT INTO items_fts_main (rowid, search_main) VALUES (new.pk, new.search_main);")
_REMOVE = ("INSERT INTO items_fts (items_fts, rowid, search_main, search_more) "
           "VALUES ('delete', old.pk, old.search_main, old.search_more); "
           "INSERT INTO items_fts_main (items_fts_main, rowid, search_main) "
           "VALUES ('delete', old.pk, old.search_main);")
SQLITE_DDL = (
    "CREATE TABLE search_pending (lo INTEGER NOT NULL PRIMARY KEY, hi INTEGER NOT NULL)",
    "CREATE VIRTUAL TABLE items_fts USING fts5(search_main, search_more, content='items', "
    "content_rowid='pk', columnsize=0, tokenize='unicode61 remove_diacritics 0')",
    "CREATE VIRTUAL TABLE items_fts_main USING fts5(search_main, content='items', "
    "content_rowid='pk', columnsize=0, tokenize='unicode61 remove_diacritics 0')",
    f"CREATE TRIGGER items_fts_insert AFTER INSERT ON items {_NOT_PENDING.format(row='new')} "
    f"BEGIN {_ADD} END",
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

_WORD = re.compile(r"[^\W_]+")


def _words(text: str) -> list[str]:
    if not text.isascii():
        text = "".join(c for c in unicodedata.normalize("NFKD", text)
                       if not unicodedata.combining(c))
    return _WORD.findall(text.lower())


def _field(parts: list[Any]) -> str:
    return " ".join(w for part in parts if isinstance(part, str) and part for w in _words(part))


def _fields(item: dict[str, Any]) -> tuple[str, str]:
    """(search_main, search_more) of an item document, as ``fulltext.search_fields``."""
    main: list[Any] = [item.get("stem", "")]
    more: list[Any] = [item.get("explanation", ""), item.get("general_feedback", ""),
                       item.get("topic", ""), *item.get("tags", [])]
    for option in item.get("options") or ():
        main.append(option.get("text", ""))
        more.append(option.get("feedback", ""))
    answer = item.get("answer")
    for pair in (answer.get("pairs") if isinstance(answer, dict) else None) or ():
        main.extend((pair.get("prompt", ""), pair.get("match", "")))
    more.extend((item.get("feedback_true", ""), item.get("feedback_false", "")))
    return _field(main), _field(more)


def _old_search_text(item: dict[str, Any]) -> str:
    """``items.search_text`` as revision 0003's code wrote it."""
    parts = [item.get("stem", ""), item.get("explanation", ""), item.get("topic", ""),
             " ".join(item.get("tags", []))]
    parts.extend(o.get("text", "") for o in item.get("options") or ())
    return " ".join(" ".join(parts).replace("\x00", " ").split()).lower()


def _current_documents(conn: sa.Connection) -> Iterator[list[tuple[int, dict[str, Any]]]]:
    """Every item's current version, a batch at a time (keyset: none held in memory)."""
    after = 0
    page = sa.text("SELECT i.pk, v.data FROM items i JOIN item_versions v ON v.id = i.version_id "
                   "WHERE i.pk > :after ORDER BY i.pk LIMIT :n")
    while batch := conn.execute(page, {"after": after, "n": BATCH}).all():
        yield [(int(pk), json.loads(data)) for pk, data in batch]
        after = int(batch[-1][0])


def _add_text_columns(names: Sequence[str]) -> None:
    for name in names:
        op.add_column("items", sa.Column(name, sa.Text(), nullable=False, server_default=""))


def _drop_columns(names: Sequence[str]) -> None:
    for name in names:
        if op.get_bind().dialect.name == "sqlite":  # in place: no copy of a referenced table
            op.execute(f"ALTER TABLE items DROP COLUMN {name}")
        else:
            op.drop_column("items", name)


def upgrade() -> None:
    conn = op.get_bind()
    _add_text_columns(("search_main", "search_more"))
    fill = sa.text("UPDATE items SET search_main = :main, search_more = :more WHERE pk = :pk")
    for batch in _current_documents(conn):
        conn.execute(fill, [dict(zip(("main", "more"), _fields(doc), strict=True), pk=pk)
                            for pk, doc in batch])
    _drop_columns(("search_text",))
    if conn.dialect.name == "sqlite":
        for stmt in SQLITE_DDL:
            op.execute(stmt)
        op.execute("INSERT INTO items_fts (items_fts) VALUES ('rebuild')")
        op.execute("INSERT INTO items_fts_main (items_fts_main) VALUES ('rebuild')")
    else:
        for stmt in PG_DDL:
            op.execute(stmt)


def downgrade() -> None:
    conn = op.get_bind()
    for stmt in SQLITE_DROP if conn.dialect.name == "sqlite" else PG_DROP:
        op.execute(stmt)
    _add_text_columns(("search_text",))
    fill = sa.text("UPDATE items SET search_text = :text WHERE pk = :pk")
    for batch in _current_documents(conn):
        conn.execute(fill, [{"text": _old_search_text(doc), "pk": pk} for pk, doc in batch])
    if conn.dialect.name != "sqlite":  # as revision 0001 declared it
        op.alter_column("items", "search_text", server_default=None)
    _drop_columns(("search_main", "search_more"))

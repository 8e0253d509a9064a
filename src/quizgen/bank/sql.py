"""The SQLAlchemy 2 repository (SQLite or PostgreSQL), and the engine set-up each needs.

SQLite: WAL journal, a busy timeout, and ``BEGIN IMMEDIATE`` for write transactions (pysqlite
is put in autocommit mode with ``isolation_level=None`` and we emit BEGIN ourselves — the
recipe in SQLAlchemy's SQLite dialect docs), so concurrent writers queue on the database
lock instead of failing with "database is locked" when a read transaction upgrades.
"""

from __future__ import annotations

import functools
import json
import tempfile
import threading
import uuid
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from datetime import datetime
from itertools import chain, count, repeat
from operator import attrgetter
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sqlalchemy import (
    Engine,
    and_,
    bindparam,
    create_engine,
    delete,
    event,
    exists,
    func,
    insert,
    literal_column,
    or_,
    select,
    update,
)
from sqlalchemy.dialects.postgresql import insert as pg_insert
from sqlalchemy.dialects.sqlite import insert as sqlite_insert
from sqlalchemy.engine import Connection, make_url
from sqlalchemy.exc import DBAPIError, IntegrityError
from sqlalchemy.orm import Session, aliased
from sqlalchemy.sql import column, text
from sqlalchemy.sql import table as sql_table
from sqlalchemy.sql.elements import ColumnElement

from quizgen.bank.fulltext import fts5_match, parse_query, pg_tsqueries
from quizgen.bank.itemdoc import SQLITE_ITEM_JSON, stored_item_json
from quizgen.bank.models import (
    ApiKey,
    BankRow,
    BankShare,
    Base,
    Document,
    DocumentFile,
    DocumentPin,
    DocumentShare,
    ItemRow,
    ItemStatistic,
    ItemTag,
    ItemVersion,
    StudentLink,
    TopicRow,
    User,
    UserPassword,
)
from quizgen.bank.repository import (
    MAX_PAGE,
    BankRec,
    DocRec,
    FileRec,
    ItemFilter,
    ItemPage,
    ItemQuery,
    JsonPage,
    KeyRec,
    LinkRec,
    NewItem,
    Reader,
    ShareRec,
    StoredItem,
    UserRec,
    VersionRec,
    decode_cursor,
    decode_ranked_cursor,
    encode_cursor,
    like_escape,
    stored_file,
    utcnow,
)
from quizgen.bank.searchindex import (
    FTS_MAIN_TABLE,
    FTS_TABLE,
    INDEX_LATER_AFTER,
    PG_COLUMN,
    PG_MAIN_COLUMN,
    SearchIndexer,
    has_pending,
    index_pending,
    mark_pending,
    restore_insert_trigger,
    suspend_insert_trigger,
)
from quizgen.bank.staging import Batches, StagedRows, insert_columns
from quizgen.bank.walcheckpoint import WalCheckpointer
from quizgen.errors import ConflictError, NotFoundError, ValidationError
from quizgen.gc_pause import gc_paused

if TYPE_CHECKING:
    from quizgen.filestore import FileStore

SQLITE_BUSY_MS = 60_000
SQLITE_PAGE_SIZE = 16_384  # new files: a quarter of the pages (and page splits) of 4 KiB
SQLITE_CACHE_PAGES = -2000  # SQLite's default page cache (2 MB)
# Reads through a memory map of the file: pages come from the OS cache, shared by every
# connection, without a read() each (the SQL of searches whose pages miss a 2 MB page cache:
# 3.6x faster).
SQLITE_MMAP_BYTES = 1 << 30
ANALYZE_AFTER = 5_000  # bulk loads at least this large refresh the planner's statistics
ROWS_PER_TRANSACTION = 20_000  # add_item_batches: rows per write transaction
_STAGED_NAMES = count()  # schema names of attached staged row files, never reused
IDS_PER_QUERY = 500  # item ids per IN (...) lookup
PG_ANALYZED_ITEM_COLUMNS = ("pk, bank_id, item_id, version_id, topic, type, difficulty, bloom, "
                            "deleted, search_vector, search_main_vector")
_WRITE = "quizgen_write"
_NO_FK = "quizgen_no_fk"  # a bulk write that checks its parent rows itself (SQLite)
_NO_AUTOCHECKPOINT = "quizgen_no_autocheckpoint"  # a large bulk write, checkpointed later
_ATTACHED = "quizgen_attached"  # staged row files attached by a bulk write, detached at check-in
SQLITE_AUTOCHECKPOINT = 1000  # pages: SQLite's default


def without_foreign_keys(conn: Connection) -> Connection:
    """``conn`` with SQLite's foreign-key enforcement off for its next transactions (set
    before BEGIN, restored when the connection goes back to the pool); others unchanged."""
    if conn.dialect.name == "sqlite":
        return conn.execution_options(**{_NO_FK: True})
    return conn


def make_engine(url: str, **kwargs: Any) -> Engine:
    """An engine for ``url``; SQLite gets WAL, busy timeout and IMMEDIATE write transactions."""
    parsed = make_url(url)
    backend = parsed.get_backend_name()
    if backend not in ("sqlite", "postgresql"):
        raise ValidationError(f"unsupported database {backend!r}: quizgen stores banks in "
                              "SQLite (a file, the default) or PostgreSQL")
    if backend == "sqlite" and parsed.database in (None, "", ":memory:"):
        raise ValidationError("an in-memory SQLite database cannot be shared by the service's "
                              "connections: give a file path (sqlite:///path/quizgen.sqlite3)")
    if backend != "sqlite":
        # No pre-ping: it costs a round trip per request; a dropped connection surfaces as
        # a 503 problem once and is replaced by the pool.
        kwargs.setdefault("pool_recycle", 1800)
        kwargs.setdefault("pool_size", 10)
        kwargs.setdefault("max_overflow", 20)
        return create_engine(url, **kwargs)
    db = parsed.database or ""
    if db and db != ":memory:":
        Path(db).parent.mkdir(parents=True, exist_ok=True)
    kwargs.setdefault("pool_size", 20)
    kwargs.setdefault("max_overflow", 20)
    connect_args = dict(kwargs.pop("connect_args", {}))
    connect_args.setdefault("timeout", SQLITE_BUSY_MS / 1000)
    connect_args.setdefault("check_same_thread", False)
    engine = create_engine(url, connect_args=connect_args, **kwargs)

    @event.listens_for(engine, "connect")
    def _on_connect(dbapi_conn: Any, _record: Any) -> None:
        dbapi_conn.isolation_level = None  # we emit BEGIN ourselves (see module doc)
        cur = dbapi_conn.cursor()
        cur.execute(f"PRAGMA page_size={SQLITE_PAGE_SIZE}")  # takes effect on a new file only
        cur.execute("PRAGMA journal_mode=WAL")
        cur.execute(f"PRAGMA busy_timeout={SQLITE_BUSY_MS}")
        cur.execute("PRAGMA foreign_keys=ON")
        cur.execute("PRAGMA synchronous=NORMAL")
        cur.execute(f"PRAGMA mmap_size={SQLITE_MMAP_BYTES}")
        cur.close()

    @event.listens_for(engine, "begin")
    def _on_begin(conn: Any) -> None:
        options = conn.get_execution_options()
        if options.get(_NO_FK, False):  # only outside a transaction; restored at check-in
            conn.exec_driver_sql("PRAGMA foreign_keys=OFF")
            conn.connection.info[_NO_FK] = True
        conn.exec_driver_sql("BEGIN IMMEDIATE" if options.get(_WRITE, False) else "BEGIN")

    @event.listens_for(engine.pool, "checkin")
    def _on_checkin(dbapi_conn: Any, record: Any) -> None:
        if dbapi_conn is not None and record.info.pop(_NO_FK, False):
            dbapi_conn.execute("PRAGMA foreign_keys=ON")
        if dbapi_conn is not None and record.info.pop(_NO_AUTOCHECKPOINT, False):
            dbapi_conn.execute(f"PRAGMA wal_autocheckpoint={SQLITE_AUTOCHECKPOINT}")
        for alias in record.info.pop(_ATTACHED, ()) if dbapi_conn is not None else ():
            try:  # the transaction that read it has ended
                dbapi_conn.execute(f"DETACH DATABASE {alias}")
            except Exception:  # noqa: BLE001, S110 - it stays attached (and counted), harmless
                pass

    return engine


def _staged_in(batch: Sequence[NewItem]) -> list[StagedRows]:
    """The staged files a batch is made of."""
    if isinstance(batch, StagedRows):
        return [batch]
    if isinstance(batch, Batches):
        return [p for p in batch.parts if isinstance(p, StagedRows)]
    return []


def _column(name: str, rows: Sequence[NewItem]) -> list[Any]:
    """``row.<name>`` for each row, looped in C."""
    return list(map(attrgetter(name), rows))


Column = Sequence[Any]  # one value per row, in row order


def _topic_ids(conn: Connection, paths: set[str]) -> dict[str, int]:
    """The ``topics`` id of each path, numbering new paths (only ever added; a concurrent
    writer's new path is found, not duplicated)."""
    found: dict[str, int] = {}
    wanted = sorted(paths)
    dialect_insert = pg_insert if conn.dialect.name == "postgresql" else sqlite_insert
    for k in range(0, len(wanted), IDS_PER_QUERY):
        part = wanted[k:k + IDS_PER_QUERY]
        known = dict(conn.execute(select(TopicRow.path, TopicRow.id)
                                  .where(TopicRow.path.in_(part))).all())
        new = [p for p in part if p not in known]
        if new:
            conn.execute(dialect_insert(TopicRow).values([{"path": p} for p in new])
                         .on_conflict_do_nothing(index_elements=["path"]))
            known.update(conn.execute(select(TopicRow.path, TopicRow.id)
                                      .where(TopicRow.path.in_(new))).all())
        found.update(known)
    return found


def _bulk(conn: Connection, table: str, columns: dict[str, Column]) -> None:
    """``INSERT`` many rows given column by column (names are ours, never input): COPY on
    PostgreSQL, multi-row ``VALUES`` on SQLite."""
    n = len(next(iter(columns.values())))
    if any(len(c) != n for c in columns.values()):
        raise ValueError(f"columns of {table} differ in length")
    if not n:
        return
    if conn.dialect.name == "postgresql":  # COPY: an order of magnitude above executemany
        _copy(conn, table, list(columns), zip(*columns.values(), strict=True))
    else:
        _sqlite_insert(conn, table, columns, n)


def _copy(conn: Connection, table: str, names: list[str], rows: Iterable[tuple[Any, ...]]) -> None:
    """``COPY … FROM STDIN`` through psycopg."""
    import psycopg

    raw = conn.connection.driver_connection
    assert raw is not None
    try:
        with raw.cursor() as cur, cur.copy(f"COPY {table} ({', '.join(names)}) FROM STDIN") as copy:
            for row in rows:
                copy.write_row(row)
    except psycopg.errors.IntegrityError as exc:
        raise ConflictError("conflicting write (already exists?)") from exc
    except psycopg.errors.DataError as exc:
        raise ValidationError("a value cannot be stored (NUL character, or too long)") from exc


def _sqlite_insert(conn: Connection, table: str, columns: dict[str, Column], n: int) -> None:
    """Many rows per ``INSERT … VALUES (…), (…)`` (:func:`quizgen.bank.staging.insert_columns`)."""
    import sqlite3

    raw = conn.connection.driver_connection
    assert isinstance(raw, sqlite3.Connection)
    cur = raw.cursor()
    try:
        insert_columns(cur, table, columns, n)
    except sqlite3.IntegrityError as exc:
        raise ConflictError("conflicting write (already exists?)") from exc
    finally:
        cur.close()


@contextmanager
def _large_load(conn: Connection, large: bool) -> Iterator[None]:
    """The settings of a large bulk transaction on SQLite (``large``), around its inserts:
    a large page cache while the indexes grow (64 MiB at most, restored after), no checkpoint
    inside its COMMIT (restored at check-in: the caller asks the background checkpointer),
    and the text index's insert trigger suspended (restored before the commit; a failure
    rolls the drop back with the rest)."""
    if not large:
        yield
        return
    conn.exec_driver_sql("PRAGMA cache_size=-65536")
    conn.exec_driver_sql("PRAGMA wal_autocheckpoint=0")
    conn.connection.info[_NO_AUTOCHECKPOINT] = True
    try:
        suspend_insert_trigger(conn)
        yield
        restore_insert_trigger(conn)
    finally:
        conn.exec_driver_sql(f"PRAGMA cache_size={SQLITE_CACHE_PAGES}")


def _user(r: User) -> UserRec:
    return UserRec(id=r.id, name=r.name, role=r.role, created=r.created)


def _key(r: ApiKey) -> KeyRec:
    return KeyRec(
        id=r.id, user_id=r.user_id, prefix=r.prefix, label=r.label, created=r.created,
        revoked=r.revoked,
    )


def _bank(r: BankRow) -> BankRec:
    return BankRec(
        id=r.id, name=r.name, title=r.title, description=r.description, visibility=r.visibility,
        owner_id=r.owner_id, created=r.created, updated=r.updated,
    )


def _doc(r: Document) -> DocRec:
    return DocRec(
        id=r.id, kind=r.kind, owner_id=r.owner_id, name=r.name, visibility=r.visibility,
        body=json.loads(r.body), created=r.created,
    )


_ITEM_COLS = (
    ItemRow.pk, ItemRow.bank_id, BankRow.name, ItemRow.item_id, ItemRow.version,
    ItemRow.version_id, ItemRow.content_hash, ItemVersion.data, ItemRow.created, ItemRow.updated,
    ItemRow.deleted,
)


# SQL text, positional parameter names (qmark drivers) or None (named), constant parameters
_CompiledSearch = tuple[str, tuple[str, ...] | None, dict[str, Any]]


_parse_time = functools.lru_cache(maxsize=4096)(datetime.fromisoformat)  # bulk loads share one


_CURRENT = ItemVersion
_ON_CURRENT = ItemVersion.id == ItemRow.version_id


def _stored(row: Any) -> StoredItem:
    return StoredItem(row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7], row[8],
                      row[9], bool(row[10]))


def _stored_raw(row: Any) -> StoredItem:
    """A raw SQLite row: datetimes arrive as text; parse them as SQLAlchemy would."""
    created, updated = row[8], row[9]
    return StoredItem(row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7],
                      _parse_time(created) if isinstance(created, str) else created,
                      _parse_time(updated) if isinstance(updated, str) else updated,
                      bool(row[10]))


class SqlRepository:
    """:class:`~quizgen.bank.repository.Repository` on SQLAlchemy; one transaction per call."""

    def __init__(self, engine: Engine) -> None:
        self.engine = engine
        self._write_engine = engine.execution_options(**{_WRITE: True})
        self._bulk_engine = (engine.execution_options(**{_WRITE: True, _NO_FK: True})
                             if engine.dialect.name == "sqlite" else self._write_engine)
        self._checkpointer = WalCheckpointer(engine) if engine.dialect.name == "sqlite" else None
        self._indexer = (SearchIndexer(self._write_engine, self._checkpointer.request)
                         if self._checkpointer is not None else None)
        self._sql_cache: dict[tuple[Any, ...], _CompiledSearch] = {}
        self.files: FileStore | None = None  # see use_file_store
        self._local = threading.local()
        # A PostgreSQL query is a round trip to another process: never on the event loop.
        self.local_reads = engine.dialect.name == "sqlite"
        self._dbapi_error: type[Exception] = engine.dialect.loaded_dbapi.Error
        # A single SELECT needs no BEGIN/ROLLBACK round trips on PostgreSQL.
        self._query_engine = (engine.execution_options(isolation_level="AUTOCOMMIT")
                              if engine.dialect.name == "postgresql" else engine)

    @classmethod
    def from_url(cls, url: str, **kwargs: Any) -> SqlRepository:
        return cls(make_engine(url, **kwargs))

    def create_all(self) -> None:
        """Create the tables directly (tests; production uses ``quizgen db upgrade``)."""
        from quizgen.bank.models import Base

        Base.metadata.create_all(self.engine)

    @contextmanager
    def _read(self) -> Iterator[Session]:
        with Session(self.engine, expire_on_commit=False) as s, s.begin():
            yield s

    @contextmanager
    def _write(self, engine: Engine | None = None) -> Iterator[Session]:
        with Session(engine or self._write_engine, expire_on_commit=False) as s:
            try:
                with s.begin():
                    yield s
            except IntegrityError as exc:
                raise ConflictError("conflicting write (already exists?)") from exc

    # ------------------------------------------------------------------ users and keys
    def create_user(self, name: str, role: str) -> UserRec:
        with self._write() as s:
            if s.scalar(select(User.id).where(User.name == name)) is not None:
                raise ConflictError(f"user {name!r} already exists")
            row = User(name=name, role=role, created=utcnow())
            s.add(row)
            s.flush()
            return _user(row)

    def get_user(self, user_id: int) -> UserRec | None:
        with self._read() as s:
            row = s.get(User, user_id)
            return _user(row) if row else None

    def user_by_name(self, name: str) -> UserRec | None:
        with self._read() as s:
            row = s.scalar(select(User).where(User.name == name))
            return _user(row) if row else None

    def list_users(self) -> list[UserRec]:
        with self._read() as s:
            return [_user(r) for r in s.scalars(select(User).order_by(User.id))]

    def set_password_hash(self, user_id: int, password_hash: str | None) -> None:
        with self._write() as s:
            row = s.get(UserPassword, user_id)
            if password_hash is None:
                if row is not None:
                    s.delete(row)
            elif row is None:
                s.add(UserPassword(user_id=user_id, password_hash=password_hash,
                                   updated=utcnow()))
            else:
                row.password_hash = password_hash
                row.updated = utcnow()

    def password_hash(self, user_id: int) -> str | None:
        with self._read() as s:
            return s.scalar(select(UserPassword.password_hash)
                            .where(UserPassword.user_id == user_id))

    def add_key(self, user_id: int, key_hash: str, prefix: str, label: str) -> KeyRec:
        with self._write() as s:
            row = ApiKey(user_id=user_id, key_hash=key_hash, prefix=prefix, label=label,
                         created=utcnow())
            s.add(row)
            s.flush()
            return _key(row)

    def list_keys(self, user_id: int | None = None) -> list[KeyRec]:
        with self._read() as s:
            stmt = select(ApiKey).order_by(ApiKey.id)
            if user_id is not None:
                stmt = stmt.where(ApiKey.user_id == user_id)
            return [_key(r) for r in s.scalars(stmt)]

    def revoke_key(self, key_id: int) -> bool:
        with self._write() as s:
            res = s.execute(
                update(ApiKey).where(ApiKey.id == key_id, ApiKey.revoked.is_(None))
                .values(revoked=utcnow())
            )
            return bool(getattr(res, "rowcount", 0))

    def user_by_key_hash(self, key_hash: str) -> UserRec | None:
        with self._read() as s:
            row = s.scalar(
                select(User).join(ApiKey, ApiKey.user_id == User.id)
                .where(ApiKey.key_hash == key_hash, ApiKey.revoked.is_(None))
            )
            return _user(row) if row else None

    def active_key_hashes(self, prefix: str) -> list[tuple[int, str]]:
        """(user id, SHA-256) of the unrevoked keys starting with ``prefix`` (not secret)."""
        with self._read() as s:
            rows = s.execute(select(ApiKey.user_id, ApiKey.key_hash).where(
                ApiKey.prefix == prefix, ApiKey.revoked.is_(None)))
            return [(int(r[0]), str(r[1])) for r in rows]

    # ------------------------------------------------------------------ banks and shares
    def create_bank(
        self, name: str, title: str, owner_id: int, *, visibility: str = "private",
        description: str = "",
    ) -> BankRec:
        with self._write() as s:
            if self._bank_taken(s, name, owner_id):
                raise ConflictError(f"you already have a bank {name!r}")
            now = utcnow()
            row = BankRow(name=name, title=title, owner_id=owner_id, visibility=visibility,
                          description=description, created=now, updated=now, deleted=False)
            s.add(row)
            s.flush()
            return _bank(row)

    @gc_paused()  # see add_items
    def create_bank_with_items(
        self, name: str, title: str, owner_id: int, items: Sequence[NewItem], *,
        author_id: int | None, visibility: str = "private", description: str = "",
    ) -> BankRec:
        """A new bank and its items in one transaction: a load that fails or is killed
        midway leaves no bank behind."""
        with self._write(self._bulk_engine) as s:
            if self._bank_taken(s, name, owner_id):
                raise ConflictError(f"you already have a bank {name!r}")
            now = utcnow()
            row = BankRow(name=name, title=title, owner_id=owner_id, visibility=visibility,
                          description=description, created=now, updated=now, deleted=False)
            s.add(row)
            s.flush()
            conn = s.connection()
            stamp: Any = now.strftime("%Y-%m-%d %H:%M:%S.%f") if conn.dialect.name == "sqlite" \
                else now
            large = conn.dialect.name == "sqlite" and len(items) >= ANALYZE_AFTER
            if items:
                with _large_load(conn, large):
                    self._add_items(s, conn, row.id, items, author_id, stamp)
            bank = _bank(row)
        # As after any bulk load (add_items): the log copied and the text index built on
        # the background threads, after the commit.
        if large and self._checkpointer is not None:
            self._checkpointer.request()
        if self._indexer is not None and len(items) >= INDEX_LATER_AFTER:
            self._indexer.request()
        return bank

    @staticmethod
    def _bank_taken(s: Session, name: str, owner_id: int) -> bool:
        """Whether ``owner_id`` has a bank ``name`` (a deleted one was renamed, freeing it)."""
        return s.scalar(select(BankRow.id).where(
            BankRow.name == name, BankRow.owner_id == owner_id)) is not None

    def get_bank(self, name: str, owner_id: int) -> BankRec | None:
        with self._read() as s:
            row = s.scalar(select(BankRow).where(
                BankRow.name == name, BankRow.owner_id == owner_id, BankRow.deleted.is_(False)))
            return _bank(row) if row else None

    def banks_named(self, name: str) -> list[BankRec]:
        with self._read() as s:
            rows = s.scalars(select(BankRow).where(
                BankRow.name == name, BankRow.deleted.is_(False)).order_by(BankRow.id))
            return [_bank(r) for r in rows]

    def get_bank_by_id(self, bank_id: int) -> BankRec | None:
        with self._read() as s:
            row = s.get(BankRow, bank_id)
            return _bank(row) if row and not row.deleted else None

    @staticmethod
    def _visible_banks(reader: Reader, uid: Any = None) -> ColumnElement[bool]:
        alive = BankRow.deleted.is_(False)
        if reader.admin:
            return alive
        if reader.user_id is None:
            return and_(alive, BankRow.visibility == "public")
        user = reader.user_id if uid is None else uid
        shared = exists().where(BankShare.bank_id == BankRow.id, BankShare.user_id == user)
        return and_(
            alive,
            or_(BankRow.visibility.in_(("public", "shared")), BankRow.owner_id == user, shared),
        )

    def list_banks(self, reader: Reader) -> list[BankRec]:
        with self._read() as s:
            stmt = select(BankRow).where(self._visible_banks(reader)).order_by(BankRow.name)
            return [_bank(r) for r in s.scalars(stmt)]

    def update_bank(self, bank_id: int, **changes: Any) -> BankRec:
        with self._write() as s:
            row = s.get(BankRow, bank_id)
            if row is None or row.deleted:
                raise NotFoundError("no such bank")
            for key in ("title", "description", "visibility"):
                if key in changes and changes[key] is not None:
                    setattr(row, key, changes[key])
            row.updated = utcnow()
            s.flush()
            return _bank(row)

    def delete_bank(self, bank_id: int) -> None:
        with self._write() as s:
            row = s.get(BankRow, bank_id)
            if row is None or row.deleted:
                raise NotFoundError("no such bank")
            row.deleted = True
            row.name = f"{row.name}.deleted-{row.id}"  # frees the name; versions stay pinned
            s.execute(update(ItemRow).where(ItemRow.bank_id == bank_id).values(deleted=True))

    def set_share(self, bank_id: int, user_id: int, role: str) -> None:
        with self._write() as s:
            row = s.get(BankShare, (bank_id, user_id))
            if row is None:
                s.add(BankShare(bank_id=bank_id, user_id=user_id, role=role))
            else:
                row.role = role

    def remove_share(self, bank_id: int, user_id: int) -> bool:
        with self._write() as s:
            res = s.execute(
                delete(BankShare).where(BankShare.bank_id == bank_id, BankShare.user_id == user_id)
            )
            return bool(getattr(res, "rowcount", 0))

    def shares(self, bank_id: int) -> list[ShareRec]:
        with self._read() as s:
            rows = s.execute(
                select(BankShare.user_id, User.name, BankShare.role)
                .join(User, User.id == BankShare.user_id)
                .where(BankShare.bank_id == bank_id).order_by(User.name)
            )
            return [ShareRec(user_id=r[0], user=r[1], role=r[2]) for r in rows]

    def share_role(self, bank_id: int, user_id: int) -> str | None:
        with self._read() as s:
            return s.scalar(
                select(BankShare.role).where(
                    BankShare.bank_id == bank_id, BankShare.user_id == user_id
                )
            )

    # ------------------------------------------------------------------ items
    @gc_paused()  # a full collection walks every row and item the caller holds, for nothing
    def add_items(self, bank_id: int, items: Sequence[NewItem], *, author_id: int | None) -> int:
        """Bulk insert of new items: ids reserved up front, rows passed column by column to
        COPY (PostgreSQL) or to multi-row INSERTs (SQLite), no ORM and no per-row SQLAlchemy
        processing, so 100k items load in seconds. Ids must not exist yet in the bank (else
        ``ConflictError``). On SQLite the foreign keys are not checked row by row (a seventh
        of the load time): every row refers to the bank and author checked here or to rows
        inserted with it; and after a large load the log is copied into the database file on
        a background thread (:mod:`quizgen.bank.walcheckpoint`)."""
        if not items:
            return 0
        added = self._bulk_transaction(bank_id, iter((items,)), author_id, len(items))
        if self._indexer is not None and len(items) >= INDEX_LATER_AFTER:
            self._indexer.request()
        return added

    @contextmanager
    def row_staging(self) -> Iterator[Path | None]:
        """A private directory beside a SQLite database's file, removed after the block
        (:class:`~quizgen.bank.staging.StagedRows`); ``None`` on PostgreSQL, whose ``COPY``
        takes the values as they are."""
        database = self.engine.url.database if self.engine.dialect.name == "sqlite" else None
        if not database:
            yield None
            return
        with tempfile.TemporaryDirectory(prefix=".quizgen-rows-",
                                         dir=Path(database).parent) as folder:
            yield Path(folder)

    def wait_for_checkpoint(self, timeout: float | None = None) -> bool:
        """Wait for a pending background WAL checkpoint (SQLite; tests and benchmarks)."""
        return self._checkpointer.wait(timeout) if self._checkpointer is not None else True

    def wait_for_search_index(self, timeout: float | None = None) -> bool:
        """Wait for a bulk load's background indexing (SQLite; tests and benchmarks)."""
        return self._indexer.wait(timeout) if self._indexer is not None else True

    def finish_search_index(self) -> bool:
        """Build the text index of rows an earlier process loaded and left to its background
        pass, then ended (SQLite; the server does it as it starts); whether any were left.
        Searches meanwhile stay correct without it: each indexes what is pending first."""
        return self._indexer.finish() if self._indexer is not None else False

    @gc_paused()  # see add_items
    def add_item_batches(self, bank_id: int, batches: Iterable[Sequence[NewItem]], *,
                         author_id: int | None) -> int:
        """:meth:`add_items` for rows that come in batches as they are prepared: each batch is
        inserted as it arrives, into one transaction per :data:`ROWS_PER_TRANSACTION` rows
        (on SQLite each commit's log is copied on the background thread while the next
        transaction fills). The text index of a large load is built once, after the last
        commit: building it on the way held the write lock that the next batch waited for."""
        batches = iter(batches)
        added = 0
        while (done := self._bulk_transaction(bank_id, batches, author_id,
                                              ROWS_PER_TRANSACTION)) > 0:
            added += done
        if self._indexer is not None and added >= INDEX_LATER_AFTER:
            self._indexer.request()
        return added

    def _bulk_transaction(self, bank_id: int, batches: Iterator[Sequence[NewItem]],
                          author_id: int | None, rows: int) -> int:
        """Insert batches from ``batches`` in one write transaction until it holds ``rows``
        rows or ``batches`` ends; returns how many rows it added (0: nothing was left)."""
        batch = next(batches, None)
        while batch is not None and not batch:
            batch = next(batches, None)
        if batch is None:
            return 0
        copied: list[StagedRows] = []  # their files go once the transaction has ended
        try:
            return self._bulk_rows(bank_id, batch, batches, author_id, rows, copied)
        finally:
            for staged in copied:
                staged.path.unlink(missing_ok=True)

    def _bulk_rows(self, bank_id: int, batch: Sequence[NewItem],
                   batches: Iterator[Sequence[NewItem]], author_id: int | None, rows: int,
                   copied: list[StagedRows]) -> int:
        """The body of :meth:`_bulk_transaction`, from its first batch; the staged batches
        it took are added to ``copied``."""
        with self._write(self._bulk_engine) as s:
            conn = s.connection()
            sqlite = conn.dialect.name == "sqlite"
            now: Any = utcnow()
            if sqlite:  # the text format SQLAlchemy's SQLite DateTime reads back
                now = now.strftime("%Y-%m-%d %H:%M:%S.%f")
            large = sqlite and (rows >= ANALYZE_AFTER or len(batch) >= ANALYZE_AFTER)
            with _large_load(conn, large):
                self._check_parents(s, bank_id, author_id)
                copied += _staged_in(batch)
                first = self._insert_batch(conn, bank_id, batch, author_id, now, None)
                added = len(batch)
                while added < rows and (more := next(batches, None)) is not None:
                    copied += _staged_in(more)
                    if more:
                        self._insert_batch(conn, bank_id, more, author_id, now, first)
                        added += len(more)
                self._finish(conn, first, added)
        if large and self._checkpointer is not None:
            self._checkpointer.request()
        return added

    def _add_items(self, s: Session, conn: Connection, bank_id: int, items: Sequence[NewItem],
                   author_id: int | None, now: Any) -> int:
        """The body of :meth:`add_items` (inside the caller's write transaction)."""
        self._check_parents(s, bank_id, author_id)
        first = self._insert_batch(conn, bank_id, items, author_id, now, None)
        self._finish(conn, first, len(items))
        return len(items)

    @staticmethod
    def _check_parents(s: Session, bank_id: int, author_id: int | None) -> None:
        if s.get(BankRow, bank_id) is None:
            raise NotFoundError(f"no bank with id {bank_id}")
        if author_id is not None and s.get(User, author_id) is None:
            raise NotFoundError(f"no user with id {author_id}")

    def _insert_batch(self, conn: Connection, bank_id: int, items: Sequence[NewItem],
                      author_id: int | None, now: Any, first: int | None) -> int:
        """Insert the rows of ``items`` (not empty); returns the first key of the
        transaction's rows (``first``, or this batch's when it is the first)."""
        sqlite = conn.dialect.name == "sqlite"
        if isinstance(items, Batches):  # part by part, the transaction's keys consecutive
            for part in items.parts:
                first = self._insert_batch(conn, bank_id, part, author_id, now, first)
            assert first is not None  # Batches holds no empty part, and is not empty
            return first
        if sqlite and isinstance(items, StagedRows):
            done = self._insert_staged(conn, bank_id, items, author_id, now, first)
            if done is not None:
                return done
            items = items.rows()  # no more files can be attached: the rows as values
        no = 0 if sqlite else False
        pks = self._reserve(conn, "items", "pk", len(items))
        vids = self._reserve(conn, "item_versions", "id", len(items))
        # Column by column, looped in C (a Python loop building row tuples cost a tenth of
        # the insert).
        n, column = len(items), _column
        hashes = column("content_hash", items)
        if sqlite:  # the text index: built after the insert (see quizgen.bank.searchindex)
            # One pending range per transaction (the triggers look it up for every row);
            # the transaction's keys are consecutive, as the write lock is held throughout.
            mark_pending(conn, [first if first is not None else pks[0], pks[-1]])
        _bulk(conn, "items", {
            "pk": pks, "bank_id": [bank_id] * n, "item_id": column("item_id", items),
            "version": [1] * n, "version_id": vids, "content_hash": hashes,
            "type": column("type", items), "topic": column("topic", items),
            "difficulty": column("difficulty", items), "bloom": column("bloom", items),
            "search_main": column("search_main", items),
            "search_more": column("search_more", items), "created": [now] * n,
            "updated": [now] * n, "deleted": [no] * n,
        })
        _bulk(conn, "item_versions", {
            "id": vids, "item_pk": pks, "version": [1] * n, "content_hash": hashes,
            "data": column("data", items), "author_id": [author_id] * n, "created": [now] * n,
        })
        topics = column("topic", items)
        topic_ids = _topic_ids(conn, set(topics))
        tags = column("tags", items)  # distinct per item (NewItem)
        counts = list(map(len, tags))
        _bulk(conn, "item_tags", {
            "tag": list(chain.from_iterable(tags)),
            "item_pk": list(chain.from_iterable(map(repeat, pks, counts))),
            "bank_id": [bank_id] * sum(counts),
            "topic_id": list(chain.from_iterable(map(
                repeat, map(topic_ids.__getitem__, topics), counts))),
        })
        return first if first is not None else pks[0]

    def _insert_staged(self, conn: Connection, bank_id: int, staged: StagedRows,
                       author_id: int | None, now: Any, first: int | None) -> int | None:
        """:meth:`_insert_batch` of rows a worker left in a file (SQLite): the file is
        attached and its rows copied by ``INSERT … SELECT``, the values never passing through
        Python. ``None`` when the connection cannot attach another file."""
        import sqlite3

        raw = conn.connection.driver_connection
        assert isinstance(raw, sqlite3.Connection)
        attached = sum(1 for row in raw.execute("PRAGMA database_list")
                       if row[1] not in ("main", "temp"))
        if attached >= raw.getlimit(sqlite3.SQLITE_LIMIT_ATTACHED):
            return None
        alias = f"staged_{next(_STAGED_NAMES)}"  # ours: never input
        raw.execute(f"ATTACH DATABASE ? AS {alias}", (str(staged.path),))
        conn.connection.info.setdefault(_ATTACHED, []).append(alias)  # detached at check-in
        n = len(staged)
        found = raw.execute(f"SELECT count(*), min(k), max(k) FROM {alias}.rows").fetchone()
        if tuple(found) != (n, 0 if n else None, n - 1 if n else None):
            raise RuntimeError(f"staged rows {staged.path} do not match their batch")
        pk0 = self._reserve(conn, "items", "pk", n)[0]
        vid0 = self._reserve(conn, "item_versions", "id", n)[0]
        mark_pending(conn, [first if first is not None else pk0, pk0 + n - 1])
        topics = [r[0] for r in raw.execute(f"SELECT DISTINCT topic FROM {alias}.rows")]
        _topic_ids(conn, set(topics))  # numbered, looked up by the copy below
        try:
            raw.execute(
                "INSERT INTO items (pk, bank_id, item_id, version, version_id, content_hash, "
                "type, topic, difficulty, bloom, search_main, search_more, created, updated, "
                "deleted) SELECT ? + k, ?, item_id, 1, ? + k, content_hash, type, topic, "
                "difficulty, bloom, search_main, search_more, ?, ?, 0 "
                f"FROM {alias}.rows ORDER BY k", (pk0, bank_id, vid0, now, now))
            raw.execute(
                "INSERT INTO item_versions (id, item_pk, version, content_hash, data, "
                "author_id, created) SELECT ? + k, ? + k, 1, content_hash, data, ?, ? "
                f"FROM {alias}.rows ORDER BY k", (vid0, pk0, author_id, now))
            raw.execute(
                "INSERT INTO item_tags (tag, item_pk, bank_id, topic_id) "
                "SELECT t.tag, ? + t.k, ?, tp.id "
                f"FROM {alias}.tags AS t JOIN {alias}.rows AS r ON r.k = t.k "
                "JOIN main.topics AS tp ON tp.path = r.topic", (pk0, bank_id))
        except sqlite3.IntegrityError as exc:
            raise ConflictError("conflicting write (already exists?)") from exc
        return first if first is not None else pk0

    @staticmethod
    def _finish(conn: Connection, first: int, added: int) -> None:
        """End of a bulk transaction: a small load's text index, a large one's statistics."""
        sqlite = conn.dialect.name == "sqlite"
        if sqlite and added < INDEX_LATER_AFTER:
            index_pending(conn, only=first)
        if added >= ANALYZE_AFTER:  # fresh statistics, or the planner guesses badly
            if sqlite:  # sampled statistics: enough for the planner, a fraction of the time
                conn.exec_driver_sql("PRAGMA analysis_limit=1000")
                for table in ("items", "item_versions", "item_tags"):
                    conn.exec_driver_sql(f"ANALYZE {table}")
            else:  # the columns plans depend on; item_versions is only reached by its keys
                conn.exec_driver_sql(f"ANALYZE items ({PG_ANALYZED_ITEM_COLUMNS})")
                conn.exec_driver_sql("ANALYZE item_tags")

    @staticmethod
    def _reserve(conn: Connection, table: str, column: str, n: int) -> list[int]:
        """``n`` fresh primary keys: from the sequence (PostgreSQL), or after the current
        maximum (SQLite, where the write transaction holds the database lock)."""
        if conn.dialect.name == "postgresql":
            # The sequence is looked up once (per row, the catalog lookup was 90 % of the
            # cost) and the keys come back as one array, in order.
            seq = conn.execute(text("SELECT pg_get_serial_sequence(:t, :c)"),
                               {"t": table, "c": column}).scalar_one()
            keys = conn.execute(
                text("SELECT array_agg(k ORDER BY k) FROM (SELECT nextval(CAST(:seq AS regclass))"
                     " AS k FROM generate_series(1, :n)) AS r"),
                {"seq": seq, "n": n},
            ).scalar_one()
            return [int(k) for k in keys]
        tbl = Base.metadata.tables[table]
        top = conn.execute(select(func.max(tbl.c[column]))).scalar() or 0
        return list(range(int(top) + 1, int(top) + 1 + n))

    def _item_row(self, s: Session, bank_id: int, item_id: str) -> ItemRow | None:
        return s.scalar(
            select(ItemRow).where(ItemRow.bank_id == bank_id, ItemRow.item_id == item_id)
        )

    def _stored_by_pk(self, s: Session, pk: int) -> StoredItem:
        row = s.execute(
            select(*_ITEM_COLS).join(BankRow, BankRow.id == ItemRow.bank_id).join(_CURRENT, _ON_CURRENT)
            .where(ItemRow.pk == pk)
        ).one()
        return _stored(row)

    def _new_version(self, s: Session, row: ItemRow, item: NewItem, author_id: int | None,
                     version: int) -> None:
        now = utcnow()
        ver = ItemVersion(item_pk=row.pk, version=version, content_hash=item.content_hash,
                          data=item.data, author_id=author_id, created=now)
        s.add(ver)
        s.flush()
        row.version = version
        row.version_id = ver.id
        row.content_hash = item.content_hash
        row.type = item.type
        row.topic = item.topic
        row.difficulty = item.difficulty
        row.bloom = item.bloom
        row.search_main = item.search_main  # the triggers or the generated column re-index
        row.search_more = item.search_more
        row.updated = now
        row.deleted = False
        s.execute(delete(ItemTag).where(ItemTag.item_pk == row.pk))
        tags = list(dict.fromkeys(item.tags))
        if tags:
            topic_id = _topic_ids(s.connection(), {item.topic})[item.topic]
            s.execute(insert(ItemTag), [{"tag": t, "item_pk": row.pk, "bank_id": row.bank_id,
                                         "topic_id": topic_id} for t in tags])
        s.flush()

    def put_item(self, bank_id: int, item: NewItem, *, author_id: int | None) -> StoredItem:
        """Insert, or add a version when the content changed (idempotent on same content)."""
        with self._write() as s:
            row = self._item_row(s, bank_id, item.item_id)
            if row is None:
                now = utcnow()
                row = ItemRow(bank_id=bank_id, item_id=item.item_id, version=0, version_id=0,
                              content_hash="", type=item.type, created=now,
                              updated=now, deleted=False)
                s.add(row)
                s.flush()
                self._new_version(s, row, item, author_id, 1)
            elif row.content_hash != item.content_hash or row.deleted:
                self._new_version(s, row, item, author_id, row.version + 1)
            return self._stored_by_pk(s, row.pk)

    def get_item(self, bank_id: int, item_id: str) -> StoredItem | None:
        with self._read() as s:
            row = s.execute(
                select(*_ITEM_COLS).join(BankRow, BankRow.id == ItemRow.bank_id).join(_CURRENT, _ON_CURRENT).where(
                    ItemRow.bank_id == bank_id, ItemRow.item_id == item_id,
                    ItemRow.deleted.is_(False),
                )
            ).first()
            return _stored(row) if row else None

    def item_hashes(self, bank_id: int, item_ids: Sequence[str]) -> dict[str, str | None]:
        """Which of ``item_ids`` the bank holds (deleted ones too): one indexed query per
        ``IDS_PER_QUERY`` ids instead of two per item."""
        out: dict[str, str | None] = {}
        unique = list(dict.fromkeys(item_ids))
        with self._read() as s:
            for k in range(0, len(unique), IDS_PER_QUERY):
                rows = s.execute(
                    select(ItemRow.item_id, ItemRow.content_hash, ItemRow.deleted).where(
                        ItemRow.bank_id == bank_id,
                        ItemRow.item_id.in_(unique[k:k + IDS_PER_QUERY]))
                )
                for item_id, digest, deleted in rows:
                    out[item_id] = None if deleted else digest
        return out

    def update_item(
        self, bank_id: int, item_id: str, item: NewItem, *, author_id: int | None,
        expected_version: int | None = None,
    ) -> StoredItem:
        with self._write() as s:
            # the row stays locked until COMMIT: concurrent edits of one item queue here (as
            # SQLite's BEGIN IMMEDIATE makes them) instead of racing for the next version
            row = s.scalar(select(ItemRow).where(ItemRow.bank_id == bank_id,
                                                 ItemRow.item_id == item_id).with_for_update())
            if row is None or row.deleted:
                raise NotFoundError(f"no item {item_id!r}")
            if expected_version is not None and expected_version != row.version:
                raise ConflictError(
                    f"item {item_id!r} is at version {row.version}, not {expected_version}"
                )
            if row.content_hash != item.content_hash:
                self._new_version(s, row, item, author_id, row.version + 1)
            return self._stored_by_pk(s, row.pk)

    def delete_item(self, bank_id: int, item_id: str) -> bool:
        with self._write() as s:
            res = s.execute(
                update(ItemRow).where(
                    ItemRow.bank_id == bank_id, ItemRow.item_id == item_id,
                    ItemRow.deleted.is_(False),
                ).values(deleted=True, updated=utcnow())
            )
            return bool(getattr(res, "rowcount", 0))

    def versions(self, bank_id: int, item_id: str) -> list[VersionRec]:
        with self._read() as s:
            rows = s.execute(
                select(ItemVersion.id, ItemVersion.version, ItemVersion.content_hash,
                       ItemVersion.data, ItemVersion.created)
                .join(ItemRow, ItemRow.pk == ItemVersion.item_pk)
                .where(ItemRow.bank_id == bank_id, ItemRow.item_id == item_id)
                .order_by(ItemVersion.version)
            )
            return [VersionRec(id=r[0], version=r[1], content_hash=r[2], data=r[3],
                               created=r[4]) for r in rows]

    def get_version(self, version_id: int) -> VersionRec | None:
        with self._read() as s:
            r = s.get(ItemVersion, version_id)
            if r is None:
                return None
            return VersionRec(id=r.id, version=r.version, content_hash=r.content_hash,
                              data=r.data, created=r.created)

    def bank_items(self, bank_id: int) -> list[StoredItem]:
        with self._read() as s:
            rows = s.execute(
                select(*_ITEM_COLS).join(BankRow, BankRow.id == ItemRow.bank_id).join(_CURRENT, _ON_CURRENT)
                .where(ItemRow.bank_id == bank_id, ItemRow.deleted.is_(False))
                .order_by(ItemRow.pk)
            )
            return [_stored(r) for r in rows]

    def count_items(self, bank_id: int) -> int:
        with self._read() as s:
            return int(s.scalar(
                select(func.count()).select_from(ItemRow)
                .where(ItemRow.bank_id == bank_id, ItemRow.deleted.is_(False))
            ) or 0)

    def topic_counts(self, bank_id: int) -> dict[str, int]:
        """Live items per topic. The bank's distinct topics are found by a skip scan of the
        (bank, topic, deleted) index (one seek per topic), and each topic's items counted
        in its range of that index: at 100,000 items, half the time of a GROUP BY over
        the bank, which compares every entry's topic with the last."""
        seek, live = aliased(ItemRow, name="seek"), aliased(ItemRow, name="live")
        first = select(func.min(ItemRow.topic).label("topic")).where(ItemRow.bank_id == bank_id)
        topics = first.cte("topics", recursive=True)
        topics = topics.union_all(
            select(select(func.min(seek.topic)).where(
                seek.bank_id == bank_id, seek.topic > topics.c.topic).scalar_subquery())
            .where(topics.c.topic.is_not(None)))
        n = (select(func.count()).select_from(live)
             .where(live.bank_id == bank_id, live.topic == topics.c.topic,
                    live.deleted.is_(False)).scalar_subquery())
        stmt = select(topics.c.topic, n).where(topics.c.topic.is_not(None))
        with self._read() as s:
            rows = s.execute(stmt).all()
            return {str(t or ""): int(c) for t, c in rows if c}

    def _filtered(self, stmt: Any, bank_id: int, f: ItemFilter) -> Any:
        """``stmt`` (on ``items``) narrowed to the bank's live items that ``f`` admits: the
        rule of :func:`quizgen.assemble.matches_section`, as SQL expressions (every value a
        bound parameter). With tags, the first one drives the query through item_tags' key."""
        sqlite = self.engine.dialect.name == "sqlite"
        tags = list(dict.fromkeys(f.tags))
        if tags:
            t0 = aliased(ItemTag, name="t0")
            stmt = stmt.select_from(t0).join(ItemRow, ItemRow.pk == t0.item_pk).where(
                t0.tag == tags[0], t0.bank_id == bank_id)
        stmt = stmt.where(ItemRow.bank_id == bank_id, ItemRow.deleted.is_(False))
        for tag in tags[1:]:
            stmt = stmt.where(exists().where(ItemTag.item_pk == ItemRow.pk, ItemTag.tag == tag))
        if f.topic:
            prefix = f.topic.strip("/")
            if sqlite:  # binary collation: exactly the strings that start with "prefix/"
                under: Any = and_(ItemRow.topic >= prefix + "/", ItemRow.topic < prefix + "0")
            else:  # a collation orders text its own way: LIKE stays exact
                under = ItemRow.topic.like(like_escape(prefix) + "/%", escape="\\")
            stmt = stmt.where(or_(ItemRow.topic == prefix, under))
        if f.difficulty:
            stmt = stmt.where(ItemRow.difficulty.in_(sorted(set(f.difficulty))))
        if f.bloom:
            stmt = stmt.where(ItemRow.bloom.in_(sorted(set(f.bloom))))
        if f.types:
            stmt = stmt.where(ItemRow.type.in_(sorted(set(f.types))))
        return stmt

    def count_matching(self, bank_id: int, f: ItemFilter) -> int:
        """Live items of the bank that ``f`` admits, counted by the database."""
        stmt = self._filtered(select(func.count()), bank_id, f)
        if not f.tags:
            stmt = stmt.select_from(ItemRow)
        with self._query_engine.connect() as conn:
            n = conn.execute(stmt).scalar()
            conn.rollback()
        return int(n or 0)

    def measured_matching(self, bank_id: int, f: ItemFilter) -> list[StoredItem]:
        """The items :meth:`count_matching` counts that have a statistics row (by item id;
        whose rows apply to the item's version is the service's rule)."""
        stmt = self._filtered(select(*_ITEM_COLS), bank_id, f)
        stmt = stmt.join(BankRow, BankRow.id == ItemRow.bank_id).join(_CURRENT, _ON_CURRENT).where(
            exists().where(ItemStatistic.item_id == ItemRow.item_id)).order_by(ItemRow.pk)
        with self._read() as s:
            return [_stored(r) for r in s.execute(stmt)]

    def search(self, query: ItemQuery) -> ItemPage:
        """Filtered keyset page. The SQL of each filter *shape* is compiled once and run
        through the driver directly: building and compiling a Select costs more than the
        query itself on a hot path (see ``benchmarks/api.py``)."""
        sqlite = self.engine.dialect.name == "sqlite"
        raw, tiers, cursor = self._page(query, rendered=False)
        rows = [_stored_raw(r) for r in raw] if sqlite else [_stored(r) for r in raw]
        return ItemPage(items=rows, next_cursor=cursor)

    def search_json(self, query: ItemQuery) -> JsonPage:
        """:meth:`search` as public item documents; SQLite renders them in the query."""
        if self.engine.dialect.name != "sqlite":
            page = self.search(query)
            return JsonPage([stored_item_json(s) for s in page.items], page.next_cursor)
        raw, _, cursor = self._page(query, rendered=True)
        return JsonPage([r[1] for r in raw], cursor)

    def _page(self, query: ItemQuery, *,
              rendered: bool) -> tuple[Sequence[Any], list[int], str | None]:
        """(rows, their tiers, next cursor) of one page. A text search runs one query per
        tier (:mod:`quizgen.bank.fulltext`), each an index scan in item order, until the
        page is full; the SQL of every tier is the same, only its MATCH text differs."""
        limit = max(1, min(query.limit, MAX_PAGE))
        text_query = parse_query(query.q)
        shape, values = self._search_args(query, rendered=rendered,
                                          text=text_query is not None)
        if text_query is None:
            after = decode_cursor(query.cursor)
            values.update(lim=limit + 1, after=after)
            raw = self._run_search((*shape, bool(after), False), values)
            more = len(raw) > limit
            return raw[:limit], [], encode_cursor(raw[limit - 1][0]) if more else None
        first_tier, after = decode_ranked_cursor(query.cursor)
        sqlite = self.engine.dialect.name == "sqlite"
        if sqlite and self._indexer is not None and has_pending(self._sqlite_reader()):
            self._indexer.catch_up()  # a bulk load's rows, not yet indexed
        every, anyone = pg_tsqueries(text_query)
        found: list[Any] = []
        tiers: list[int] = []
        for tier in text_query.tiers:
            if tier < first_tier:
                continue
            values.update(lim=limit + 1 - len(found), after=after if tier == first_tier else 0)
            if sqlite:
                values["fts"] = fts5_match(text_query, tier)
            else:
                values.update(fts=every, fts_any=anyone)
            rows = self._run_search((*shape, True, tier), values)
            found.extend(rows)
            tiers.extend([tier] * len(rows))
            if len(found) > limit:
                break
        more = len(found) > limit
        return (found[:limit], tiers[:limit],
                encode_cursor(found[limit - 1][0], tiers[limit - 1]) if more else None)

    @staticmethod
    def _search_args(query: ItemQuery, *, rendered: bool,
                     text: bool) -> tuple[tuple[Any, ...], dict[str, Any]]:
        """(filter shape, bound values) of a search; the caller adds the page bounds."""
        values: dict[str, Any] = {}
        tags = list(dict.fromkeys(query.tags))
        reader = query.reader
        rkind = "admin" if reader.admin else "anon" if reader.user_id is None else "user"
        shape = (rkind, query.bank_id is not None, bool(query.topic), bool(query.type),
                 query.difficulty is not None, bool(query.bloom), len(tags), text, rendered,
                 (query.measured, query.measured_flagged, query.measured_facility is not None))
        if rkind == "user":
            values["uid"] = reader.user_id
        if query.bank_id is not None:
            values["bank"] = query.bank_id
        if query.topic:
            t = query.topic.strip("/")
            values["topic"] = t
            # Everything under "t/" sorts in ["t/", "t0"): '0' follows '/' in code points.
            values["topic_lo"] = t + "/"
            values["topic_hi"] = t + "0"
            values["topic_like"] = like_escape(t) + "/%"
        if query.type:
            values["type"] = query.type
        if query.difficulty is not None:
            values["difficulty"] = query.difficulty
        if query.bloom:
            values["bloom"] = query.bloom
        for i, tag in enumerate(tags):
            values[f"tag{i}"] = tag
        if query.measured_facility is not None:
            values["fac_lo"], values["fac_hi"] = query.measured_facility
        return shape, values

    def _run_search(self, shape: tuple[Any, ...], values: dict[str, Any]) -> Sequence[Any]:
        cached = self._sql_cache.get(shape)
        if cached is not None and self.engine.dialect.name == "sqlite":
            # The DBAPI connection directly: one SELECT is its own read transaction.
            sql, names, consts = cached
            values = {**consts, **values}
            params: Any = tuple(values[n] for n in names) if names is not None else values
            cur = self._sqlite_reader().cursor()
            try:
                cur.execute(sql, params)
                raw: Sequence[Any] = cur.fetchall()
            except self._dbapi_error as exc:  # as SQLAlchemy would raise it
                self._local.reader = None  # a fresh connection next time
                raise DBAPIError.instance(sql, params, exc, self._dbapi_error) from exc
            finally:
                cur.close()
            return raw
        with self._query_engine.connect() as conn:
            sql, names, consts = self._search_sql(conn, shape)
            values = {**consts, **values}
            params = tuple(values[n] for n in names) if names is not None else values
            if shape[7] and conn.dialect.name == "postgresql":
                raw = self._unprepared(conn, sql, params)
            else:
                raw = conn.exec_driver_sql(sql, params).all()
            conn.rollback()
        return raw

    def _unprepared(self, conn: Connection, sql: str, params: Any) -> Sequence[Any]:
        """A text search on PostgreSQL, planned for its own words: psycopg prepares a
        statement after five runs, and its generic plan, blind to the words, read every item
        by key for a rare one (1.5-2 s instead of milliseconds at 100k items)."""
        raw = conn.connection.driver_connection
        assert raw is not None
        try:
            with raw.cursor() as cur:
                cur.execute(sql, params, prepare=False)
                rows: Sequence[Any] = cur.fetchall()
                return rows
        except self._dbapi_error as exc:  # as SQLAlchemy would raise it
            raise DBAPIError.instance(sql, params, exc, self._dbapi_error) from exc

    def _sqlite_reader(self) -> Any:
        """This thread's own SQLite connection for searches, detached from the pool (it is
        closed with the thread): a pool checkout and return cost a third of a page query.
        pysqlite is in autocommit mode (see make_engine), so each SELECT is its own read
        transaction and sees every commit made before it."""
        conn = getattr(self._local, "reader", None)
        if conn is None:
            conn = self.engine.raw_connection()
            conn.detach()
            self._local.reader = conn
        return conn

    def _search_sql(self, conn: Connection, shape: tuple[Any, ...]) -> _CompiledSearch:
        cached = self._sql_cache.get(shape)
        if cached is not None:
            return cached
        (rkind, bank, topic, typ, diff, bloom, ntags, text_search, rendered, measured, after,
         tier) = shape
        sqlite = conn.dialect.name == "sqlite"
        reader = (Reader(admin=True) if rkind == "admin" else Reader() if rkind == "anon"
                  else Reader(user_id=-1))
        # With a tag filter the query is driven by item_tags' (tag, item_pk) key: rows arrive
        # in item order, so a page stops after ~limit matches instead of scanning the table,
        # and the bank and topic filters read the copies there (a tag row that fails them
        # costs no item lookup; the topic as an id among those the topics table matches).
        # A text search is driven by the full-text index instead (quizgen.bank.searchindex):
        # on SQLite the FTS5 table delivers its matches in item order; on PostgreSQL the GIN
        # index or the key, as the planner finds cheaper.
        order: Any = ItemRow.pk
        bank_col: Any = ItemRow.bank_id
        t0: Any = None
        stmt = select(ItemRow.pk, literal_column(SQLITE_ITEM_JSON)) if rendered \
            else select(*_ITEM_COLS)
        if text_search and sqlite:  # tier 0 reads the index of the stem and options alone
            name = FTS_MAIN_TABLE if tier == 0 else FTS_TABLE
            fts = sql_table(name, column("rowid"))
            order = fts.c.rowid
            stmt = stmt.select_from(fts).join(ItemRow, ItemRow.pk == fts.c.rowid).where(
                literal_column(name).op("MATCH")(bindparam("fts", "")))
        elif text_search:  # see fulltext.pg_tsqueries
            def vector_matches(vector: str, words: str) -> Any:
                return literal_column(f"items.{vector}").op("@@")(func.to_tsquery(
                    literal_column("'simple'::regconfig"), bindparam(words, "")))

            stmt = stmt.where(vector_matches(PG_MAIN_COLUMN if tier == 0 else PG_COLUMN, "fts"))
            if tier == 1:
                stmt = stmt.where(vector_matches(PG_MAIN_COLUMN, "fts_any"),
                                  ~vector_matches(PG_MAIN_COLUMN, "fts"))
            elif tier == 2:
                stmt = stmt.where(~vector_matches(PG_MAIN_COLUMN, "fts_any"))
        if ntags and not text_search:
            t0 = aliased(ItemTag, name="t0")
            order, bank_col = t0.item_pk, t0.bank_id
            stmt = stmt.select_from(t0).join(ItemRow, ItemRow.pk == t0.item_pk).where(
                t0.tag == bindparam("tag0", ""))
        stmt = stmt.join(BankRow, BankRow.id == ItemRow.bank_id).join(_CURRENT, _ON_CURRENT).where(
            ItemRow.deleted.is_(False), self._visible_banks(reader, bindparam("uid", 0)))
        if after:
            stmt = stmt.where(order > bindparam("after", 0))
        if bank:
            stmt = stmt.where(bank_col == bindparam("bank", 0))
        if topic:
            topic_col: Any = ItemRow.topic if t0 is None else TopicRow.path
            if sqlite:
                # A range on SQLite's binary collation: about twice as fast as a bound LIKE
                # pattern, and case-sensitive like the other backends (SQLite's LIKE is not).
                under: Any = and_(topic_col >= bindparam("topic_lo", ''),
                                  topic_col < bindparam("topic_hi", ''))
            else:  # PostgreSQL's text order follows the collation: LIKE stays exact
                under = topic_col.like(bindparam("topic_like", ''), escape="\\")
            matches = or_(topic_col == bindparam("topic", ''), under)
            stmt = stmt.where(matches if t0 is None
                              else t0.topic_id.in_(select(TopicRow.id).where(matches)))
        if typ:
            stmt = stmt.where(ItemRow.type == bindparam("type", ''))
        if diff:
            stmt = stmt.where(ItemRow.difficulty == bindparam("difficulty", 0))
        if bloom:
            stmt = stmt.where(ItemRow.bloom == bindparam("bloom", ''))
        for i in range(0 if t0 is None else 1, ntags):
            stmt = stmt.where(exists().where(ItemTag.item_pk == ItemRow.pk,
                                             ItemTag.tag == bindparam(f"tag{i}", "")))
        if measured[0]:  # items with such statistics rows (the service reads which apply)
            # IN, not EXISTS: the planner reads the (few) ids there and looks the items up,
            # instead of probing the statistics for every item of the bank.
            rows = select(ItemStatistic.item_id)
            if measured[1]:
                rows = rows.where(ItemStatistic.flagged.is_(True))
            if measured[2]:
                rows = rows.where(ItemStatistic.facility >= bindparam("fac_lo", 0.0),
                                  ItemStatistic.facility <= bindparam("fac_hi", 1.0))
            stmt = stmt.where(ItemRow.item_id.in_(rows))
        stmt = stmt.order_by(order).limit(bindparam("lim", 0))
        compiled = stmt.compile(dialect=conn.dialect, compile_kwargs={"render_postcompile": True})
        consts = {k: v for k, v in compiled.params.items() if v is not None}
        names = tuple(compiled.positiontup) if compiled.positional and compiled.positiontup \
            else None
        result = (str(compiled), names, consts)
        self._sql_cache[shape] = result
        return result

    # ------------------------------------------------------------------ documents
    def add_doc(
        self, kind: str, owner_id: int, name: str, body: dict[str, Any], *,
        visibility: str = "private", pins: Sequence[int] = (), files: Sequence[FileRec] = (),
    ) -> DocRec:
        doc_id = uuid.uuid4().hex
        with self._write() as s:
            if name and s.scalar(
                select(Document.id).where(Document.kind == kind, Document.name == name,
                                          Document.owner_id == owner_id)
            ):
                raise ConflictError(f"a {kind} named {name!r} already exists")
            row = Document(id=doc_id, kind=kind, owner_id=owner_id, name=name or doc_id,
                           visibility=visibility, body=json.dumps(body), created=utcnow())
            s.add(row)
            s.flush()
            if pins:
                s.execute(insert(DocumentPin), [
                    {"doc_id": doc_id, "version_id": v, "position": i}
                    for i, v in enumerate(dict.fromkeys(pins))
                ])
            if files:
                s.execute(insert(DocumentFile), [
                    {"doc_id": doc_id, "name": f.name, "media_type": f.media_type,
                     "content": b"" if f.digest else f.content, "digest": f.digest}
                    for f in files
                ])
            return _doc(row)

    def get_doc(self, kind: str, doc_id: str) -> DocRec | None:
        with self._read() as s:
            row = s.get(Document, doc_id)
            return _doc(row) if row is not None and row.kind == kind else None

    def doc_by_name(self, kind: str, name: str) -> DocRec | None:
        with self._read() as s:
            row = s.scalar(select(Document).where(Document.kind == kind, Document.name == name)
                           .order_by(Document.created).limit(1))
            return _doc(row) if row else None

    def docs_named(self, kind: str, name: str) -> list[DocRec]:
        with self._read() as s:
            rows = s.scalars(select(Document).where(Document.kind == kind, Document.name == name)
                             .order_by(Document.created))
            return [_doc(r) for r in rows]

    def delete_doc(self, kind: str, doc_id: str) -> bool:
        with self._write() as s:
            row = s.get(Document, doc_id)
            if row is None or row.kind != kind:
                return False
            for table in (DocumentShare, DocumentPin, DocumentFile, StudentLink):
                s.execute(delete(table).where(table.doc_id == doc_id))
            s.delete(row)
            return True

    def list_docs(self, kind: str, reader: Reader) -> list[DocRec]:
        stmt = select(Document).where(Document.kind == kind)
        if not reader.admin:
            if reader.user_id is None:
                stmt = stmt.where(Document.visibility == "public")
            else:
                shared = exists().where(DocumentShare.doc_id == Document.id,
                                        DocumentShare.user_id == reader.user_id)
                stmt = stmt.where(or_(Document.owner_id == reader.user_id,
                                      Document.visibility.in_(("public", "shared")), shared))
        with self._read() as s:
            return [_doc(r) for r in s.scalars(stmt.order_by(Document.created, Document.id))]

    def set_doc_share(self, doc_id: str, user_id: int, role: str) -> None:
        with self._write() as s:
            row = s.get(DocumentShare, (doc_id, user_id))
            if row is None:
                s.add(DocumentShare(doc_id=doc_id, user_id=user_id, role=role))
            else:
                row.role = role

    def doc_share_role(self, doc_id: str, user_id: int) -> str | None:
        with self._read() as s:
            return s.scalar(select(DocumentShare.role).where(
                DocumentShare.doc_id == doc_id, DocumentShare.user_id == user_id))

    def doc_pins(self, doc_id: str) -> list[int]:
        with self._read() as s:
            return list(s.scalars(
                select(DocumentPin.version_id).where(DocumentPin.doc_id == doc_id)
                .order_by(DocumentPin.position)
            ))

    def doc_file(self, doc_id: str, name: str) -> FileRec | None:
        with self._read() as s:
            row = s.get(DocumentFile, (doc_id, name))
            if row is None:
                return None
            rec = FileRec(row.name, row.media_type, row.content, row.digest)
        return stored_file(self.files, rec)

    def use_file_store(self, files: FileStore) -> None:
        self.files = files

    def doc_file_names(self, doc_id: str) -> list[str]:
        with self._read() as s:
            return list(s.scalars(
                select(DocumentFile.name).where(DocumentFile.doc_id == doc_id)
                .order_by(DocumentFile.name)
            ))

    def add_link(self, token_hash: str, doc_id: str, expires: datetime) -> LinkRec:
        with self._write() as s:
            s.add(StudentLink(token_hash=token_hash, doc_id=doc_id, expires=expires))
        return LinkRec(token_hash=token_hash, doc_id=doc_id, expires=expires)

    def get_link(self, token_hash: str) -> LinkRec | None:
        with self._read() as s:
            row = s.get(StudentLink, token_hash)
            return LinkRec(row.token_hash, row.doc_id, row.expires) if row else None

    def doc_links(self, doc_id: str) -> list[LinkRec]:
        with self._read() as s:
            rows = s.scalars(select(StudentLink).where(StudentLink.doc_id == doc_id)
                             .order_by(StudentLink.expires, StudentLink.token_hash))
            return [LinkRec(r.token_hash, r.doc_id, r.expires) for r in rows]

    def delete_link(self, token_hash: str) -> bool:
        with self._write() as s:
            row = s.get(StudentLink, token_hash)
            if row is None:
                return False
            s.delete(row)
            return True

"""The storage contract: what the service layer needs from a database, as a Protocol.

Two implementations pass the same contract tests (``tests/integration/test_storage_*``):
:class:`quizgen.bank.sql.SqlRepository` (SQLAlchemy 2; SQLite or PostgreSQL) and
:class:`quizgen.bank.memory.MemoryRepository` (a fake for unit tests).

The repository knows nothing about callers: access control lives in
:mod:`quizgen.bank.service`, which passes ``reader`` ids into searches so a query only
sees what the caller may see.  Records are plain frozen dataclasses (or named tuples), never ORM objects.
"""

from __future__ import annotations

import base64
from collections.abc import Iterable, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, NamedTuple, Protocol

from quizgen.errors import ValidationError

if TYPE_CHECKING:
    from quizgen.filestore import FileStore

Role = Literal["admin", "instructor"]
Visibility = Literal["private", "shared", "public"]
ShareRole = Literal["viewer", "editor"]
DocKind = Literal["generator", "paper", "export", "import"]

SYSTEM_USER = "system"
MAX_PAGE = 200


def utcnow() -> datetime:
    return datetime.now(UTC).replace(tzinfo=None)


@dataclass(frozen=True)
class UserRec:
    id: int
    name: str
    role: str
    created: datetime


@dataclass(frozen=True)
class KeyRec:
    id: int
    user_id: int
    prefix: str
    label: str
    created: datetime
    revoked: datetime | None = None


@dataclass(frozen=True)
class BankRec:
    id: int
    name: str
    title: str
    description: str
    visibility: str
    owner_id: int
    created: datetime
    updated: datetime


@dataclass(frozen=True)
class ShareRec:
    user_id: int
    user: str
    role: str


class StoredItem(NamedTuple):
    """One item as stored: its bank, current version, and the JSON text of that version.

    A named tuple rather than a frozen dataclass: a search page builds one per row, and a
    tuple is built several times faster (``benchmarks/api.py``)."""

    pk: int
    bank_id: int
    bank: str
    item_id: str
    version: int
    version_id: int
    content_hash: str
    data: str  # canonical JSON of the item (with ``version``)
    created: datetime
    updated: datetime
    deleted: bool = False

    @property
    def ref(self) -> str:
        return f"{self.bank}:{self.item_id}"


@dataclass(frozen=True)
class VersionRec:
    id: int
    version: int
    content_hash: str
    data: str
    created: datetime


@dataclass(frozen=True)
class DocRec:
    """A generator, paper, export or import report: owned, JSON body, optional pins/files."""

    id: str
    kind: str
    owner_id: int
    name: str
    visibility: str
    body: dict[str, Any]
    created: datetime


@dataclass(frozen=True)
class FileRec:
    """A document's file: its bytes, or (``digest``) the name of bytes already in the file
    store (built papers and exports), which the repository reads back on ``doc_file``."""

    name: str
    media_type: str
    content: bytes = b""
    digest: str | None = None


def stored_file(files: FileStore | None, rec: FileRec) -> FileRec:
    """``rec`` with its bytes: read from ``files`` (or the settings' store) when it names
    them by digest."""
    if rec.digest is None:
        return rec
    if files is None:
        from quizgen.filestore import file_store
        from quizgen.settings import get_settings

        files = file_store(get_settings())
    return FileRec(rec.name, rec.media_type, files.get(rec.digest), rec.digest)


@dataclass(frozen=True)
class LinkRec:
    token_hash: str
    doc_id: str
    expires: datetime


@dataclass(frozen=True)
class Reader:
    """Whose view a search takes: ``None`` user = anonymous; ``admin`` sees everything."""

    user_id: int | None = None
    admin: bool = False


@dataclass(frozen=True)
class ItemQuery:
    reader: Reader = Reader()
    bank_id: int | None = None
    q: str = ""
    topic: str = ""
    tags: Sequence[str] = ()
    type: str = ""
    difficulty: int | None = None
    bloom: str = ""
    limit: int = 20
    cursor: str | None = None
    # Only items with recorded statistics: any (``measured``), a flagged row
    # (``measured_flagged``), a row whose facility lies in ``measured_facility``. Narrowings
    # for the service's facility and flag filters, which read the summaries themselves
    # (every item they admit has such a row); a store may ignore them.
    measured: bool = False
    measured_flagged: bool = False
    measured_facility: tuple[float, float] | None = None


@dataclass(frozen=True)
class ItemFilter:
    """A paper section's item filters (:class:`quizgen.papers.spec.Section`), as the store
    counts them: topic prefix, all of ``tags``, and one of each non-empty list. The rule is
    :func:`quizgen.assemble.matches_section`'s; the measured filters stay with the service."""

    topic: str | None = None
    tags: tuple[str, ...] = ()
    difficulty: tuple[int, ...] = ()
    bloom: tuple[str, ...] = ()
    types: tuple[str, ...] = ()


def filter_admits(f: ItemFilter, topic: str, tags: Sequence[str], difficulty: int | None,
                  bloom: str | None, type_: str) -> bool:
    """Whether ``f`` admits an item with these columns (the in-memory store's rule)."""
    if f.topic:
        prefix = f.topic.strip("/")
        if not (topic == prefix or topic.startswith(prefix + "/")):
            return False
    if f.tags and not set(f.tags) <= set(tags):
        return False
    if f.difficulty and difficulty not in f.difficulty:
        return False
    if f.bloom and bloom not in f.bloom:
        return False
    return not (f.types and type_ not in f.types)


@dataclass(frozen=True)
class ItemPage:
    items: list[StoredItem] = field(default_factory=list)
    next_cursor: str | None = None


@dataclass(frozen=True)
class JsonPage:
    """A search page as public item documents (:mod:`quizgen.bank.itemdoc`), ready to send."""

    items: list[bytes] = field(default_factory=list)
    next_cursor: str | None = None


class NewItem(NamedTuple):
    """An item to store with its precomputed JSON text, hash and search columns; ``tags`` are
    distinct, in first-seen order (one tag row each; :func:`quizgen.bank.service.new_item`
    makes them so). A named tuple: every stored item makes one (a frozen dataclass cost a
    tenth of the row's preparation), and bulk loads pass them between processes."""

    item_id: str
    data: str
    content_hash: str
    type: str
    topic: str
    difficulty: int | None
    bloom: str | None
    tags: tuple[str, ...]
    search_main: str  # the words of the stem and options (quizgen.bank.fulltext)
    search_more: str  # the words of the explanation, feedback, topic and tags


# ---------------------------------------------------------------- helpers shared by stores


def encode_cursor(pk: int, tier: int | None = None) -> str:
    """The next page's cursor: after item ``pk`` (and, in a text search, its tier)."""
    raw = f"k{pk}" if tier is None else f"r{tier}.{pk}"
    return base64.urlsafe_b64encode(raw.encode()).decode().rstrip("=")


def _cursor_text(cursor: str) -> str:
    try:
        return base64.urlsafe_b64decode(cursor + "=" * (-len(cursor) % 4)).decode()
    except (ValueError, UnicodeDecodeError):
        raise ValidationError("invalid cursor") from None


def _cursor_int(text: str, top: int) -> int:
    if not (text.isascii() and text.isdigit()) or int(text) > top:
        raise ValidationError("invalid cursor")
    return int(text)


def decode_cursor(cursor: str | None) -> int:
    """The item after which a page of a search without ``q`` starts (0: the first page)."""
    if not cursor:
        return 0
    raw = _cursor_text(cursor)
    if not raw.startswith("k"):
        raise ValidationError("invalid cursor")
    return _cursor_int(raw[1:], 2**62)


def decode_ranked_cursor(cursor: str | None) -> tuple[int, int]:
    """(tier, item) after which a page of a text search starts ((0, 0): the first page)."""
    if not cursor:
        return 0, 0
    raw = _cursor_text(cursor)
    tier, dot, pk = raw[1:].partition(".")
    if not raw.startswith("r") or not dot:
        raise ValidationError("invalid cursor")
    return _cursor_int(tier, 2), _cursor_int(pk, 2**62)


def like_escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace("%", "\\%").replace("_", "\\_")


class Repository(Protocol):
    """Storage operations; every method is one transaction."""

    #: True where an index-driven search takes well under a millisecond in this process
    #: (SQLite, the fake): the API may then run it on the event loop, not in a thread.
    local_reads: bool

    # users and keys
    def create_user(self, name: str, role: str) -> UserRec: ...
    def get_user(self, user_id: int) -> UserRec | None: ...
    def user_by_name(self, name: str) -> UserRec | None: ...
    def list_users(self) -> list[UserRec]: ...
    def set_password_hash(self, user_id: int, password_hash: str | None) -> None: ...
    def password_hash(self, user_id: int) -> str | None: ...
    def add_key(self, user_id: int, key_hash: str, prefix: str, label: str) -> KeyRec: ...
    def list_keys(self, user_id: int | None = None) -> list[KeyRec]: ...
    def revoke_key(self, key_id: int) -> bool: ...
    def user_by_key_hash(self, key_hash: str) -> UserRec | None: ...
    def active_key_hashes(self, prefix: str) -> list[tuple[int, str]]: ...

    # banks and shares
    def create_bank(
        self,
        name: str,
        title: str,
        owner_id: int,
        *,
        visibility: str = "private",
        description: str = "",
    ) -> BankRec: ...
    def create_bank_with_items(
        self, name: str, title: str, owner_id: int, items: Sequence[NewItem], *,
        author_id: int | None, visibility: str = "private", description: str = "",
    ) -> BankRec: ...
    def get_bank(self, name: str, owner_id: int) -> BankRec | None:
        """Owner ``owner_id``'s bank ``name`` (names are unique per owner)."""
        ...
    def banks_named(self, name: str) -> list[BankRec]:
        """Every live bank called ``name``, whoever owns it, oldest first (the caller
        filters by what may be seen: :func:`quizgen.bank.service.resolve_bank`)."""
        ...
    def get_bank_by_id(self, bank_id: int) -> BankRec | None: ...
    def list_banks(self, reader: Reader) -> list[BankRec]: ...
    def update_bank(self, bank_id: int, **changes: Any) -> BankRec: ...
    def delete_bank(self, bank_id: int) -> None: ...
    def set_share(self, bank_id: int, user_id: int, role: str) -> None: ...
    def remove_share(self, bank_id: int, user_id: int) -> bool: ...
    def shares(self, bank_id: int) -> list[ShareRec]: ...
    def share_role(self, bank_id: int, user_id: int) -> str | None: ...

    # items
    def add_items(
        self, bank_id: int, items: Sequence[NewItem], *, author_id: int | None
    ) -> int: ...
    def add_item_batches(
        self, bank_id: int, batches: Iterable[Sequence[NewItem]], *, author_id: int | None
    ) -> int:
        """:meth:`add_items` of rows given batch by batch, each inserted as it comes (the
        store chooses the transactions; a failure keeps the committed ones)."""
        ...
    def row_staging(self) -> AbstractContextManager[Path | None]:
        """For the block: a private directory where a bulk load's forked workers may leave
        their batches as files this store copies in by itself
        (:class:`~quizgen.bank.staging.StagedRows`), removed afterwards; ``None`` when the
        store takes rows as values only."""
        ...
    def put_item(self, bank_id: int, item: NewItem, *, author_id: int | None) -> StoredItem: ...
    def get_item(self, bank_id: int, item_id: str) -> StoredItem | None: ...
    def item_hashes(self, bank_id: int, item_ids: Sequence[str]) -> dict[str, str | None]: ...
    def update_item(
        self,
        bank_id: int,
        item_id: str,
        item: NewItem,
        *,
        author_id: int | None,
        expected_version: int | None = None,
    ) -> StoredItem: ...
    def delete_item(self, bank_id: int, item_id: str) -> bool: ...
    def versions(self, bank_id: int, item_id: str) -> list[VersionRec]: ...
    def get_version(self, version_id: int) -> VersionRec | None: ...
    def bank_items(self, bank_id: int) -> list[StoredItem]: ...
    def search(self, query: ItemQuery) -> ItemPage: ...
    def search_json(self, query: ItemQuery) -> JsonPage: ...
    def count_items(self, bank_id: int) -> int: ...
    def topic_counts(self, bank_id: int) -> dict[str, int]: ...
    def count_matching(self, bank_id: int, f: ItemFilter) -> int:
        """Live items of the bank that ``f`` admits."""
    def measured_matching(self, bank_id: int, f: ItemFilter) -> list[StoredItem]:
        """Live items of the bank that ``f`` admits and that have any statistics row (by
        item id; a store may return more, never fewer)."""

    # documents (generators, papers, exports, imports), their files, pins and links
    def add_doc(
        self,
        kind: str,
        owner_id: int,
        name: str,
        body: dict[str, Any],
        *,
        visibility: str = "private",
        pins: Sequence[int] = (),
        files: Sequence[FileRec] = (),
    ) -> DocRec: ...
    def get_doc(self, kind: str, doc_id: str) -> DocRec | None: ...
    def doc_by_name(self, kind: str, name: str) -> DocRec | None: ...
    def docs_named(self, kind: str, name: str) -> list[DocRec]:
        """Every document of ``kind`` called ``name`` (names are unique per owner), oldest
        first."""
        ...
    def delete_doc(self, kind: str, doc_id: str) -> bool: ...
    def list_docs(self, kind: str, reader: Reader) -> list[DocRec]: ...
    def set_doc_share(self, doc_id: str, user_id: int, role: str) -> None: ...
    def doc_share_role(self, doc_id: str, user_id: int) -> str | None: ...
    def doc_pins(self, doc_id: str) -> list[int]: ...
    def doc_file(self, doc_id: str, name: str) -> FileRec | None:
        """The file with its bytes (read from the file store when the row names them)."""
        ...
    def use_file_store(self, files: FileStore) -> None:
        """Where files stored by digest are read from (default: the settings' store)."""
        ...
    def doc_file_names(self, doc_id: str) -> list[str]: ...
    def add_link(self, token_hash: str, doc_id: str, expires: datetime) -> LinkRec: ...
    def get_link(self, token_hash: str) -> LinkRec | None: ...
    def doc_links(self, doc_id: str) -> list[LinkRec]: ...
    def delete_link(self, token_hash: str) -> bool: ...

"""Bank service: who may do what, item versioning rules, shipped-bank loading, import/dump.

The API routes and the CLI call these functions; the repository below them only stores.
Access rule: an object the caller may not *see* is reported as missing (``NotFoundError``),
so ids of other people's private banks never leak; a visible object the caller may not
change is ``PermissionDenied`` (or ``AuthError`` for an anonymous caller).
"""

from __future__ import annotations

import hashlib
import hmac
import marshal
import re
import secrets
from collections.abc import Iterable, Iterator, Sequence
from contextlib import closing
from dataclasses import dataclass, replace
from functools import partial
from itertools import chain
from pathlib import Path
from typing import Any

from quizgen import forkmap
from quizgen.bank import staging
from quizgen.bank.fulltext import search_fields
from quizgen.bank.repository import (
    SYSTEM_USER,
    BankRec,
    DocRec,
    ItemPage,
    ItemQuery,
    NewItem,
    Reader,
    Repository,
    ShareRec,
    StoredItem,
    UserRec,
)
from quizgen.db import fastjson
from quizgen.domain.identity import item_body_hash
from quizgen.domain.items import Item, item_to_json_dict, parse_item
from quizgen.domain.ops import ensure_id
from quizgen.errors import (
    AmbiguousName,
    AuthError,
    BankError,
    ConflictError,
    Location,
    NotFoundError,
    PermissionDenied,
    Problem,
    ValidationError,
)
from quizgen.gc_pause import gc_paused

ROLES = ("admin", "instructor")
KEY_PREFIX = 10  # "qz_" + 7 random characters: shown in listings, used to find the hash
MAX_ID = 200
MAX_TOPIC = 300
MAX_TAG = 200
MAX_TAGS = 100
_VOLATILE = ("version", "created", "updated")
# Items from which rows are prepared by forked workers (fewer are prepared here). Measured on
# 2 cores: for 10,000 items the workers saved no wall time and cost a quarter to a third more
# CPU (a fork of a large process, and the rows handed over as files); for 20,000, a quarter of
# the wall time.
PARALLEL_AFTER = 15_000
ROWS_PER_BATCH = 2_000  # rows a worker prepares and hands over at a time
# ... when it leaves them as a file (prepared_batches): the files a transaction reads stay
# attached until it ends, and SQLite attaches at most 10 (ROWS_PER_TRANSACTION / this = 5).
STAGED_ROWS_PER_BATCH = 4_000


@dataclass(frozen=True)
class Principal:
    """The caller: a user, or anonymous (``user_id`` None)."""

    user_id: int | None = None
    name: str = "anonymous"
    role: str = "anonymous"

    @property
    def admin(self) -> bool:
        return self.role == "admin"

    @property
    def anonymous(self) -> bool:
        return self.user_id is None

    @property
    def reader(self) -> Reader:
        return Reader(user_id=self.user_id, admin=self.admin)

    @classmethod
    def of(cls, user: UserRec) -> Principal:
        return cls(user_id=user.id, name=user.name, role=user.role)


ANONYMOUS = Principal()
# The CLI is run by whoever holds the database: it sees every bank, like an admin.
OPERATOR = Principal(user_id=0, name="operator", role="admin")


# ---------------------------------------------------------------- keys


def hash_key(key: str) -> str:
    """SHA-256 hex of an API key (keys carry 256 random bits: no slow hash is needed)."""
    return hashlib.sha256(key.encode("utf-8", "surrogatepass")).hexdigest()


def new_key() -> str:
    return "qz_" + secrets.token_urlsafe(32)


def issue_key(repo: Repository, user_id: int, label: str = "") -> tuple[str, int]:
    """Create a key for ``user_id``; the plain key is returned once and never stored."""
    key = new_key()
    rec = repo.add_key(user_id, hash_key(key), key[:KEY_PREFIX], label)
    return key, rec.id


def authenticate(repo: Repository, key: str) -> Principal:
    """The key's owner: candidates are found by the key's public prefix, then the SHA-256 of
    the presented key is compared with each stored hash in constant time."""
    digest = hash_key(key)
    user_id = None
    for uid, stored in repo.active_key_hashes(key[:KEY_PREFIX]):
        if hmac.compare_digest(stored, digest):
            user_id = uid
    user = repo.get_user(user_id) if user_id is not None else None
    if user is None:
        raise AuthError("invalid or revoked API key")
    return Principal.of(user)


def create_user(repo: Repository, name: str, role: str) -> tuple[UserRec, str]:
    if role not in ROLES:
        raise ValidationError(f"role must be one of {', '.join(ROLES)}")
    if name == SYSTEM_USER:
        raise ConflictError(f"{SYSTEM_USER!r} is reserved")
    user = repo.create_user(name, role)
    key, _ = issue_key(repo, user.id, "initial")
    return user, key


def set_password(repo: Repository, name: str, password: str | None) -> UserRec:
    """Give user ``name`` a password for the web sign-in (``None`` removes it)."""
    from quizgen.bank import passwords

    user = repo.user_by_name(name)
    if user is None or user.name == SYSTEM_USER:
        raise NotFoundError(f"no user {name!r}")
    if password is None:
        repo.set_password_hash(user.id, None)
        return user
    if not passwords.MIN_LENGTH <= len(password) <= passwords.MAX_LENGTH:
        raise ValidationError(f"a password has {passwords.MIN_LENGTH} to "
                              f"{passwords.MAX_LENGTH} characters")
    repo.set_password_hash(user.id, passwords.hash_password(password))
    return user


def authenticate_password(repo: Repository, name: str, password: str) -> tuple[Principal, str]:
    """The user whose name and password these are, and the stored hash the session rests on.

    One message for an unknown user and a wrong password, and the same argon2 work for both,
    so the form cannot be used to find out which user names exist."""
    from quizgen.bank import passwords

    user = repo.user_by_name(name) if 0 < len(name) <= 100 else None
    stored = repo.password_hash(user.id) if user is not None else None
    if len(password) > passwords.MAX_LENGTH or not passwords.verify(stored, password):
        raise AuthError("wrong user name or password")
    assert user is not None and stored is not None
    if passwords.needs_rehash(stored):
        stored = passwords.hash_password(password)
        repo.set_password_hash(user.id, stored)
    return Principal.of(user), stored


def system_user(repo: Repository) -> UserRec:
    user = repo.user_by_name(SYSTEM_USER)
    if user is None:
        try:
            user = repo.create_user(SYSTEM_USER, "instructor")
        except ConflictError:
            user = repo.user_by_name(SYSTEM_USER)
            assert user is not None
    return user


# ---------------------------------------------------------------- access


def can_see_bank(repo: Repository, p: Principal, bank: BankRec) -> bool:
    if p.admin or bank.visibility == "public":
        return True
    if p.anonymous:
        return False
    assert p.user_id is not None
    return (bank.visibility == "shared" or bank.owner_id == p.user_id
            or repo.share_role(bank.id, p.user_id) is not None)


def resolve_bank(repo: Repository, p: Principal, name: str) -> BankRec:
    """The one rule that turns a bank name into a bank, for every route, command and spec.

    Names are unique per owner. ``OWNER/NAME`` is that owner's bank. A bare ``NAME`` is,
    among the banks of that name the caller can see: the caller's own; else the shipped
    one (owned by the system user); else the only one — and when several remain, an
    :class:`~quizgen.errors.AmbiguousName` that lists their qualified names. A bank the
    caller cannot see takes no part: it answers exactly as a name nobody uses.
    """
    owner_name, slash, bare = name.rpartition("/")
    if len(name) > 301 or "\x00" in name or not bare or (slash and not owner_name):
        raise NotFoundError(f"no bank {name!r}")
    seen = [b for b in repo.banks_named(bare) if can_see_bank(repo, p, b)]
    if slash:
        owner = repo.user_by_name(owner_name) if seen else None
        hits = [b for b in seen if owner is not None and b.owner_id == owner.id]
    elif len(seen) > 1:
        hits = [b for b in seen if b.owner_id == p.user_id] or _shipped(repo, seen) or seen
    else:
        hits = seen
    if not hits:
        raise NotFoundError(f"no bank {name!r}")
    if len(hits) > 1:
        raise AmbiguousName(name, sorted(qualified_name(repo, b) for b in hits))
    return hits[0]


def _shipped(repo: Repository, banks: list[BankRec]) -> list[BankRec]:
    system = repo.user_by_name(SYSTEM_USER)
    return [b for b in banks if system is not None and b.owner_id == system.id]


def qualified_name(repo: Repository, bank: BankRec) -> str:
    """``OWNER/NAME``: the name of ``bank`` that no other bank shares."""
    owner = repo.get_user(bank.owner_id)
    return f"{owner.name if owner else bank.owner_id}/{bank.name}"


def statistics_key(repo: Repository, p: Principal, name: str) -> str:
    """The key item statistics are filed under for bank ``name`` as ``p`` names it: the
    ``OWNER/NAME`` of the database bank it resolves to (so two owners' banks called ``x``
    never share statistics), else ``name`` itself (a bank folder outside the database)."""
    try:
        return qualified_name(repo, resolve_bank(repo, p, name))
    except BankError:
        return name


def name_for(repo: Repository, p: Principal, bank: BankRec) -> str:
    """The shortest name that :func:`resolve_bank` turns into ``bank`` for ``p``: the bare
    name when it is unambiguous to ``p``, else ``OWNER/NAME`` (for links and refs)."""
    try:
        if resolve_bank(repo, p, bank.name).id == bank.id:
            return bank.name
    except BankError:
        pass
    return qualified_name(repo, bank)


def bank_for_read(repo: Repository, p: Principal, name: str) -> BankRec:
    """The bank ``name`` names for ``p`` (:func:`resolve_bank`), which ``p`` may read."""
    return resolve_bank(repo, p, name)


@dataclass(frozen=True)
class BankSummary:
    """A bank as its listings show it; ``shares`` only for those who may manage them."""

    bank: BankRec
    owner: str
    items: int
    shares: tuple[ShareRec, ...] | None = None


def may_manage(p: Principal, bank: BankRec) -> bool:
    return p.admin or (p.user_id is not None and bank.owner_id == p.user_id)


def bank_summary(repo: Repository, p: Principal, bank: BankRec,
                 items: int | None = None) -> BankSummary:
    """``bank`` as listings show it (``items``: its live items, when the caller has counted
    them already)."""
    owner = repo.get_user(bank.owner_id)
    shares = tuple(repo.shares(bank.id)) if may_manage(p, bank) else None
    return BankSummary(bank, owner.name if owner else "?",
                       repo.count_items(bank.id) if items is None else items, shares)


def bank_summaries(repo: Repository, p: Principal) -> list[BankSummary]:
    """Every bank ``p`` can see (anonymous: the public ones)."""
    return [bank_summary(repo, p, b) for b in repo.list_banks(p.reader)]


def _deny(p: Principal, what: str) -> None:
    if p.anonymous:
        raise AuthError("an API key is required")
    raise PermissionDenied(what)


def may_write(repo: Repository, p: Principal, bank: BankRec) -> bool:
    """Whether ``p`` may change the items of ``bank`` (owner, admin, or an editor share)."""
    if p.admin or (p.user_id is not None and bank.owner_id == p.user_id):
        return True
    return p.user_id is not None and repo.share_role(bank.id, p.user_id) == "editor"


def bank_for_write(repo: Repository, p: Principal, name: str) -> BankRec:
    bank = bank_for_read(repo, p, name)
    if may_write(repo, p, bank):
        return bank
    _deny(p, f"you may read bank {name!r} but not change it")
    raise AssertionError  # unreachable


def bank_for_owner(repo: Repository, p: Principal, name: str) -> BankRec:
    bank = bank_for_read(repo, p, name)
    if not (p.admin or bank.owner_id == p.user_id):
        _deny(p, f"only the owner of bank {name!r} may do this")
    return bank


def require_user(p: Principal) -> int:
    if p.user_id is None:
        raise AuthError("an API key is required")
    return p.user_id


def can_see_doc(repo: Repository, p: Principal, doc: DocRec) -> bool:
    if p.admin or doc.visibility == "public":
        return True
    if p.user_id is None:
        return False
    return (doc.owner_id == p.user_id or doc.visibility == "shared"
            or repo.doc_share_role(doc.id, p.user_id) is not None)


def doc_for_read(repo: Repository, p: Principal, kind: str, doc_id: str) -> DocRec:
    doc = repo.get_doc(kind, doc_id)
    if doc is None or not can_see_doc(repo, p, doc):
        raise NotFoundError(f"no {kind} {doc_id!r}")
    return doc


def doc_for_owner(repo: Repository, p: Principal, kind: str, doc_id: str) -> DocRec:
    doc = doc_for_read(repo, p, kind, doc_id)
    if not (p.admin or doc.owner_id == p.user_id):
        _deny(p, f"only the owner of this {kind} may do this")
    return doc


# ---------------------------------------------------------------- items


def new_item(item: Item) -> NewItem:
    """Precompute what the store keeps for ``item``: JSON text, hash and search columns.

    Every stored item passes here (imports, bulk loads, edits): the item is serialised once
    (:func:`item_to_json_dict`), and that one mapping gives both the stored JSON and the
    content hash (:func:`~quizgen.domain.identity.item_body_hash`, which is
    :func:`~quizgen.domain.identity.content_hash`'s digest)."""
    if not item.id:
        item = ensure_id(item)
    _check_columns(item)
    data = item_to_json_dict(item)
    for key in _VOLATILE:
        if key in data:
            del data[key]
    main, more = search_fields(item)
    tags = tuple(item.tags)
    if len(set(tags)) != len(tags):
        tags = tuple(dict.fromkeys(tags))
    text = fastjson.dumps(data).decode()
    del data["id"]  # the rest is what content_hash digests (data is this call's own)
    return NewItem(item.id, text, item_body_hash(data), item.type,
                   item.topic, item.difficulty, item.bloom, tags, main, more)


def _check_columns(item: Item) -> None:
    """The indexed columns' limits, checked alike on every database."""
    iid, topic, tags = item.id, item.topic, item.tags
    if (len(iid) <= MAX_ID and _ID_OK(iid) and len(topic) <= MAX_TOPIC and "\x00" not in topic
            and len(tags) <= MAX_TAGS and _tags_ok(tags)):
        return
    problems = []
    if len(iid) > MAX_ID or not _ID_OK(iid):
        problems.append(f"id must be 1-{MAX_ID} characters without control characters, "
                        "':' or '/'")
    if len(topic) > MAX_TOPIC or "\x00" in topic:
        problems.append(f"topic must be at most {MAX_TOPIC} characters")
    if len(tags) > MAX_TAGS or not _tags_ok(tags):
        problems.append(f"at most {MAX_TAGS} tags of at most {MAX_TAG} characters each")
    raise ValidationError("item cannot be stored: " + "; ".join(problems))


def _tags_ok(tags: Sequence[str]) -> bool:
    for t in tags:
        if len(t) > MAX_TAG or "\x00" in t:
            return False
    return True


_ID_CHARS = re.compile(r"[^:/\x00-\x1f\x7f]+")  # no control characters, ':' or '/'


def _ID_OK(text: str) -> bool:  # noqa: N802 - reads as a predicate constant
    return _ID_CHARS.fullmatch(text) is not None


def item_of(stored: StoredItem | str, version: int | None = None) -> Item:
    """The domain item of a stored row (or version JSON), with its ``version`` set."""
    text = stored if isinstance(stored, str) else stored.data
    data = fastjson.loads(text)
    v = version if version is not None else (
        stored.version if isinstance(stored, StoredItem) else None)
    if v is not None:
        data["version"] = v
    return parse_item(data)


def split_ref(ref: str) -> tuple[str, str]:
    """``BANK:ITEM`` → (bank, item id); ``BANK`` may be ``OWNER/NAME``. Item ids never
    contain ``:``."""
    bank, sep, item_id = ref.rpartition(":")
    if not sep or not bank or not item_id:
        raise NotFoundError(f"no item {ref!r} (item refs are BANK:ITEM)")
    return bank, item_id


def item_for_read(repo: Repository, p: Principal, ref: str) -> tuple[BankRec, StoredItem]:
    bank_name, item_id = split_ref(ref)
    bank = bank_for_read(repo, p, bank_name)
    stored = repo.get_item(bank.id, item_id)
    if stored is None:
        raise NotFoundError(f"no item {ref!r}")
    return bank, stored


def item_statistics(repo: Repository, bank: BankRec, stored: StoredItem) -> list[Any]:
    """Every recorded administration of an item (newest first): ``StatRecord`` rows of
    :mod:`quizgen.bank.statistics`; they belong to the item's versions, never change it."""
    from quizgen.bank.statistics import store_for

    return list(store_for(repo).for_item(stored.item_id, qualified_name(repo, bank),
                                         bank.owner_id))


def search_items(repo: Repository, p: Principal, *, bank: str | None = None, q: str = "",
                 topic: str = "", tags: Sequence[str] = (), type: str = "",  # noqa: A002
                 difficulty: int | None = None, bloom: str = "", limit: int = 20,
                 cursor: str | None = None, facility: tuple[float, float] | None = None,
                 flagged: bool | None = None) -> ItemPage:
    """A keyset page of the items ``p`` can see (in one bank if named), oldest first.

    ``facility`` (``(low, high)``) keeps the items whose measured facility lies in the
    range, ``flagged`` those flagged (True) or not flagged (False) in their latest
    administration — read as paper selection reads them (:func:`item_summary`): the latest
    statistics of the item's current version, filed under its bank or recorded without a
    bank by ``p`` or the operator. Unmeasured items have no facility and are not flagged."""
    if facility is not None:
        lo, hi = facility
        if not 0 <= lo <= hi <= 1:
            raise ValidationError("facility is a range low..high with 0 <= low <= high <= 1")
    bank_id = bank_for_read(repo, p, bank).id if bank else None
    query = ItemQuery(
        reader=p.reader, bank_id=bank_id, q=q, topic=topic, tags=tuple(tags), type=type,
        difficulty=difficulty, bloom=bloom, limit=limit, cursor=cursor,
        measured=facility is not None or flagged is True, measured_flagged=flagged is True,
        measured_facility=facility)
    if facility is None and flagged is None:
        return repo.search(query)
    return _measured_search(repo, p, query, facility, flagged)


def item_summaries(repo: Repository, p: Principal, rows: Sequence[StoredItem],
                   keys: dict[int, str] | None = None) -> dict[int, Any]:
    """Item pk → the statistics summary paper selection reads for it (unmeasured items left
    out): :func:`quizgen.bank.statistics.summaries` of its current version under its bank's
    key, read in one query per bank."""
    from quizgen.bank.statistics import store_for, summaries
    from quizgen.domain import item_content_hash

    keys = {} if keys is None else keys
    store = store_for(repo)
    out: dict[int, Any] = {}
    by_bank: dict[int, list[StoredItem]] = {}
    for stored in rows:
        by_bank.setdefault(stored.bank_id, []).append(stored)
    for bank_id, group in by_bank.items():
        if bank_id not in keys:
            rec = repo.get_bank_by_id(bank_id)
            keys[bank_id] = qualified_name(repo, rec) if rec else group[0].bank
        recorded = store.for_items([s.item_id for s in group], keys[bank_id], p.user_id)
        current = {s.item_id: item_content_hash(item_of(s)) for s in group
                   if s.item_id in recorded}
        found = summaries(store, current, keys[bank_id], p.user_id, found=recorded)
        out.update({s.pk: found[s.item_id] for s in group if s.item_id in found})
    return out


def _measured_search(repo: Repository, p: Principal, query: ItemQuery,
                     facility: tuple[float, float] | None, flagged: bool | None) -> ItemPage:
    """Pages of the other filters, read on until ``query.limit`` items pass the measured
    ones (each page asks for no more than is missing, so the store's cursor stays exact)."""
    keys: dict[int, str] = {}
    found: list[StoredItem] = []
    cursor = query.cursor
    while True:
        page = repo.search(replace(query, limit=query.limit - len(found), cursor=cursor))
        measured = item_summaries(repo, p, page.items, keys)
        for stored in page.items:
            m = measured.get(stored.pk)
            if facility is not None and (m is None or m.facility is None
                                         or not facility[0] <= m.facility <= facility[1]):
                continue
            if flagged is not None and bool(m is not None and m.flagged) != flagged:
                continue
            found.append(stored)
        cursor = page.next_cursor
        if cursor is None or len(found) >= query.limit:
            return ItemPage(items=found, next_cursor=cursor)


def merge_item(current: Item, changes: dict[str, Any]) -> Item:
    data = item_to_json_dict(current)
    for key in _VOLATILE:
        data.pop(key, None)
    data.update(changes)
    data["id"] = current.id
    if data.get("type") != current.type and "type" in changes:
        pass  # a type change is allowed: the whole body is revalidated below
    return parse_item(data)


def add_item(repo: Repository, p: Principal, bank_name: str, item: Item,
             where: str = "body") -> StoredItem:
    """Store a new item in a bank the caller may change (its id derived if empty); an id
    the bank already has is a conflict, never an overwrite."""
    from quizgen.bank.checks import require_typesettable

    bank = bank_for_write(repo, p, bank_name)
    require_typesettable(item, where)
    ni = new_item(item)
    if repo.get_item(bank.id, ni.item_id) is not None:
        raise ConflictError(f"bank {bank_name!r} already has item {ni.item_id!r}; edit it "
                            "instead")
    return repo.put_item(bank.id, ni, author_id=p.user_id)


def edited_item(repo: Repository, p: Principal, ref: str, changes: dict[str, Any],
                where: str = "body.changes") -> tuple[BankRec, StoredItem, Item]:
    """The item ``ref`` would become with ``changes`` (checked, not stored): for a preview
    and for :func:`edit_item`."""
    from quizgen.bank.checks import require_typesettable

    bank_name, _ = split_ref(ref)
    bank = bank_for_write(repo, p, bank_name)
    _, stored = item_for_read(repo, p, ref)
    merged = merge_item(item_of(stored), changes)
    require_typesettable(merged, where)
    return bank, stored, merged


def edit_item(repo: Repository, p: Principal, ref: str, changes: dict[str, Any], *,
              expected_version: int | None = None, where: str = "body.changes") -> StoredItem:
    """Apply ``changes``: a changed body becomes a new version (the old one is kept)."""
    bank, stored, merged = edited_item(repo, p, ref, changes, where)
    return repo.update_item(bank.id, stored.item_id, new_item(merged), author_id=p.user_id,
                            expected_version=expected_version)


def delete_item(repo: Repository, p: Principal, ref: str) -> None:
    """Soft delete: gone from searches; its versions stay for the papers that pinned them."""
    bank_name, _ = split_ref(ref)
    bank = bank_for_write(repo, p, bank_name)
    _, stored = item_for_read(repo, p, ref)
    repo.delete_item(bank.id, stored.item_id)


def copy_item(repo: Repository, p: Principal, ref: str, target_bank: str, *,
              move: bool = False) -> StoredItem:
    """Copy (or move) an item into another bank the caller may change, under the same id.

    A move also needs the right to change the source bank, and deletes the item there (a
    soft delete: papers that pinned it keep their version)."""
    source_name, _ = split_ref(ref)
    if move:
        bank_for_write(repo, p, source_name)
    source, stored = item_for_read(repo, p, ref)
    if bank_for_write(repo, p, target_bank).id == source.id:
        raise ValidationError("choose another bank: the item is already in this one")
    copied = add_item(repo, p, target_bank, item_of(stored))
    if move:
        delete_item(repo, p, ref)
    return copied


def topic_counts(repo: Repository, p: Principal, bank_name: str) -> dict[str, int]:
    """Items per topic path in a bank the caller can see (topics without items omitted)."""
    bank = bank_for_read(repo, p, bank_name)
    return repo.topic_counts(bank.id)


# ---------------------------------------------------------------- banks from files


@dataclass(frozen=True)
class LoadSummary:
    bank: str
    added: int
    changed: int
    unchanged: int

    def __str__(self) -> str:
        return f"{self.added} added, {self.changed} changed, {self.unchanged} unchanged"


def _rows_of(items: Sequence[Item], lo: int, hi: int) -> tuple[list[NewItem], int | None]:
    """The rows of ``items[lo:hi]``, up to the first item :func:`new_item` refuses, and that
    item's index (``None`` when there is none)."""
    rows: list[NewItem] = []
    for k in range(lo, hi):
        try:
            rows.append(new_item(items[k]))
        except Exception:  # noqa: BLE001 - raised again, by the caller, in item order
            return rows, k
    return rows, None


def _encode_rows(result: tuple[list[NewItem], int | None]) -> bytes:
    """A worker's rows as plain tuples of strings, integers and None (marshal: several
    times faster than pickling the named tuples, at both ends)."""
    rows, bad = result
    return marshal.dumps((list(map(tuple, rows)), bad))


def _decode_rows(data: bytes) -> tuple[list[NewItem], int | None]:
    rows, bad = marshal.loads(data)  # noqa: S302 - written by our own worker
    return list(map(NewItem._make, rows)), bad


def _staged_rows_of(items: Sequence[Item], folder: Path, lo: int,
                    hi: int) -> tuple[Sequence[NewItem], int | None]:
    """:func:`_rows_of`, left in a file of ``folder`` (:func:`quizgen.bank.staging.write_rows`),
    and the refused item's index."""
    rows, bad = _rows_of(items, lo, hi)
    path = folder / f"rows-{lo}.sqlite3"
    staging.write_rows(path, rows)
    return staging.StagedRows(path, [r.item_id for r in rows]), bad


def _encode_staged(result: tuple[Sequence[NewItem], int | None]) -> bytes:
    staged, bad = result
    assert isinstance(staged, staging.StagedRows)
    return marshal.dumps((str(staged.path), staged.item_ids, bad))


def _decode_staged(data: bytes) -> tuple[Sequence[NewItem], int | None]:
    path, ids, bad = marshal.loads(data)  # noqa: S302 - written by our own worker
    return staging.StagedRows(Path(path), ids), bad


def prepared_batches(items: Iterable[Item], *, stage: Path | None = None,
                     staged_size: int | None = None) -> Iterator[Sequence[NewItem]]:
    """The rows of ``items`` (:func:`new_item`) in batches of :data:`ROWS_PER_BATCH`, in item
    order, their ids distinct (else ``ConflictError``). From :data:`PARALLEL_AFTER` items on,
    the batches are computed by forked workers on every processor (:mod:`quizgen.forkmap`),
    running ahead while the caller stores the batches already given. The rows, and the first
    error in item order (raised here, by the same call), are those of the serial loop.

    With ``stage`` (a store's :meth:`~quizgen.bank.repository.Repository.row_staging`), the
    forked workers leave each batch, of ``staged_size`` rows (default
    :data:`STAGED_ROWS_PER_BATCH`), as a file there and the batches are
    :class:`~quizgen.bank.staging.StagedRows`."""
    todo = items if isinstance(items, Sequence) else list(items)
    workers = forkmap.usable_workers() if len(todo) >= PARALLEL_AFTER else 1
    staged = stage is not None and workers > 1 and forkmap.can_fork()
    size = (staged_size or STAGED_ROWS_PER_BATCH) if staged else ROWS_PER_BATCH
    seen: set[str] = set()
    batches: Iterator[tuple[Sequence[NewItem], int | None]]
    if staged:
        assert stage is not None
        batches = forkmap.ordered_ranges(
            partial(_staged_rows_of, todo, stage), len(todo), size=size, workers=workers,
            encode=_encode_staged, decode=_decode_staged)
    else:
        batches = forkmap.ordered_ranges(
            partial(_rows_of, todo), len(todo), size=size, workers=workers,
            encode=_encode_rows, decode=_decode_rows)
    with closing(batches):
        for lo, (rows, bad) in zip(range(0, len(todo), size), batches, strict=True):
            _distinct_ids(_ids_of(rows), seen)
            if bad is not None:  # raises the refused item's error (unless a worker's own)
                rows = list(rows)
                for k in range(bad, min(lo + size, len(todo))):
                    row = new_item(todo[k])
                    _distinct_ids((row.item_id,), seen)
                    rows.append(row)
            yield rows


def _distinct_ids(ids: Iterable[str], seen: set[str]) -> None:
    for iid in ids:
        if iid in seen:
            raise ConflictError(f"duplicate item id {iid!r}")
        seen.add(iid)


@gc_paused()  # rows are long-lived and hold no cycles (see quizgen.gc_pause)
def prepare_rows(items: Iterable[Item]) -> list[NewItem]:
    """The rows of ``items`` (:func:`new_item`), their ids distinct (else ``ConflictError``):
    what every bulk store does before it inserts (:func:`prepared_batches`, joined)."""
    return list(chain.from_iterable(prepared_batches(items)))


@gc_paused()  # see prepare_rows
def add_new_items(repo: Repository, bank_id: int, items: Iterable[Item],
                  author_id: int | None) -> int:
    """Bulk-add ``items``, none of whose ids is in the bank yet: each batch of rows is
    inserted (:meth:`~quizgen.bank.repository.Repository.add_item_batches`) while the next
    ones are prepared (:func:`prepared_batches`). An item that cannot be stored ends the
    load, the transactions before its batch committed; for all or nothing,
    ``repo.add_items(bank_id, prepare_rows(items), ...)``."""
    with repo.row_staging() as stage:
        return repo.add_item_batches(bank_id, prepared_batches(items, stage=stage),
                                     author_id=author_id)


@gc_paused()  # the rows, and the items behind them, outlive every collection meanwhile
def sync_items(repo: Repository, bank: BankRec, items: Iterable[Item],
               author_id: int | None) -> LoadSummary:
    """Store ``items`` into ``bank``: new ids added (bulk), changed content → new version."""
    with repo.row_staging() as stage:
        batches = _all_batches(items, stage)
        ids = [iid for b in batches for iid in _ids_of(b)]
        stored = repo.item_hashes(bank.id, ids)
        fresh: list[Sequence[NewItem]] = []
        changed = unchanged = 0
        for batch in batches:
            if not any(iid in stored for iid in _ids_of(batch)):
                fresh.append(batch)  # as it is: a staged file is copied in by the store
                continue
            new: list[NewItem] = []
            for ni in batch:
                if ni.item_id not in stored:
                    new.append(ni)
                elif stored[ni.item_id] == ni.content_hash:
                    unchanged += 1
                else:  # changed, or soft-deleted: put_item adds a version (and revives)
                    repo.put_item(bank.id, ni, author_id=author_id)
                    changed += 1
            fresh.append(new)
        added = staging.Batches(fresh)
        repo.add_items(bank.id, added, author_id=author_id)
        return LoadSummary(bank.name, len(added), changed, unchanged)


def _all_batches(items: Iterable[Item], stage: Path | None) -> list[Sequence[NewItem]]:
    """Every batch of :func:`prepared_batches` for a store that inserts them all in one
    transaction: at most eight staged files (a transaction can attach ten)."""
    todo = items if isinstance(items, Sequence) else list(items)
    size = max(STAGED_ROWS_PER_BATCH, -(-len(todo) // 8))
    return list(prepared_batches(todo, stage=stage, staged_size=size))


def _ids_of(batch: Sequence[NewItem]) -> list[str]:
    if isinstance(batch, staging.StagedRows):
        return batch.item_ids
    return [ni.item_id for ni in batch]


def load_shipped_banks(repo: Repository, roots: Sequence[Path] | None = None) -> list[LoadSummary]:
    """Load the shipped bank folders, owned by the system user and public (idempotent)."""
    from quizgen.bank.files import load_bank, shipped_banks

    owner = system_user(repo)
    out: list[LoadSummary] = []
    for folder in roots if roots is not None else shipped_banks():
        fb = load_bank(folder)
        bank = repo.get_bank(fb.meta.name, owner.id)  # a user's bank of that name is theirs
        if bank is None:
            try:
                bank = repo.create_bank(fb.meta.name, fb.meta.title, owner.id,
                                        visibility="public", description=fb.meta.description)
            except ConflictError:  # another worker created it meanwhile
                bank = repo.get_bank(fb.meta.name, owner.id)
                assert bank is not None
        out.append(sync_items(repo, bank, fb.items, owner.id))
    return out


def default_repository() -> Repository:
    """The configured database, upgraded to the newest schema."""
    from quizgen.bank.sql import SqlRepository
    from quizgen.db import upgrade
    from quizgen.settings import get_settings

    url = get_settings().effective_database_url()
    upgrade(url)
    return SqlRepository.from_url(url)


@gc_paused()  # see sync_items
def import_into(bank: str, items: list[Item], *, repo: Repository | None = None) -> LoadSummary:
    """Store imported ``items`` into database bank ``bank`` (the CLI's ``import --into``).

    ``bank`` names a bank as everywhere (:func:`resolve_bank`, seen by the operator). A
    missing one is created, private, owned by the system user, or by ``OWNER`` for
    ``OWNER/NAME`` (an admin can re-share it).
    """
    repo = repo or default_repository()
    owner = system_user(repo)
    try:
        rec: BankRec | None = resolve_bank(repo, OPERATOR, bank)
    except NotFoundError:
        rec = None
    if rec is None:  # bank and items in one transaction: an interrupted import leaves none
        owner_name, _, name = bank.rpartition("/")
        if owner_name:
            named = repo.user_by_name(owner_name)
            if named is None:
                raise NotFoundError(f"no user {owner_name!r} to own bank {name!r}")
            owner = named
        with repo.row_staging() as stage:
            prepared = staging.Batches(_all_batches(items, stage))
            repo.create_bank_with_items(name, name, owner.id, prepared, author_id=owner.id)
        return LoadSummary(bank, len(prepared), 0, 0)
    return sync_items(repo, rec, items, owner.id)


def stored_item_problems(repo: Repository, name: str) -> tuple[int, list[Problem]]:
    """(item count, problems) of database bank ``name``: each stored item validated again
    against today's model (items are validated when stored; a newer model may be stricter)."""
    import pydantic

    rec = resolve_bank(repo, OPERATOR, name)
    problems: list[Problem] = []
    stored = repo.bank_items(rec.id)
    for s in stored:
        try:
            item_of(s)
        except pydantic.ValidationError as exc:
            for err in exc.errors():
                where = ".".join(str(p) for p in err.get("loc", ()))
                problems.append(Problem(f"item {s.item_id}: {where}: {err.get('msg')}",
                                        Location(f"database:{name}")))
    return len(stored), problems


def bank_to_files(repo: Repository, name: str, directory: Path, *, overwrite: bool = False) -> Path:
    """Write database bank ``name`` as a YAML bank folder (``quizgen bank dump``)."""
    from quizgen.bank.bankfile import BankMeta
    from quizgen.bank.files import Bank, dump_bank

    rec = resolve_bank(repo, OPERATOR, name)
    meta = BankMeta.model_validate(
        {"schema": "quizgen-bank/1", "name": rec.name, "title": rec.title,
         "description": rec.description}
    )
    items = [item_of(s) for s in repo.bank_items(rec.id)]
    return dump_bank(Bank(meta=meta, items=items), directory, overwrite=overwrite)

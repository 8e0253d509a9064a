"""An in-memory :class:`~quizgen.bank.repository.Repository` for tests and tools.

It follows the SQL store's semantics exactly (versions, soft delete, keyset pages, visibility)
and passes the same contract tests; a lock makes it safe for threaded use.
"""

from __future__ import annotations

import copy
import uuid
from collections.abc import Iterable, Sequence
from contextlib import AbstractContextManager, nullcontext
from dataclasses import replace
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from quizgen import forksafe
from quizgen.bank.fulltext import parse_query, tier_of
from quizgen.bank.itemdoc import stored_item_json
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
    filter_admits,
    stored_file,
    utcnow,
)
from quizgen.errors import ConflictError, NotFoundError

if TYPE_CHECKING:
    from quizgen.filestore import FileStore


def _words(new: NewItem) -> tuple[frozenset[str], frozenset[str]]:
    return frozenset(new.search_main.split()), frozenset(new.search_more.split())


class _Item:
    def __init__(self, pk: int, bank_id: int, new: NewItem) -> None:
        self.pk = pk
        self.bank_id = bank_id
        self.item_id = new.item_id
        self.new = new
        self.main, self.more = _words(new)
        self.version = 0
        self.version_id = 0
        self.created = utcnow()
        self.updated = self.created
        self.deleted = False


class MemoryRepository:
    local_reads = True

    def __init__(self) -> None:
        self._lock = forksafe.rlock()
        self.files: FileStore | None = None
        self._users: dict[int, UserRec] = {}
        self._keys: dict[int, tuple[KeyRec, str]] = {}
        self._banks: dict[int, BankRec] = {}
        self._deleted_banks: set[int] = set()
        self._shares: dict[tuple[int, int], str] = {}
        self._items: dict[int, _Item] = {}
        self._passwords: dict[int, str] = {}
        self._by_id: dict[tuple[int, str], int] = {}
        self._versions: dict[int, tuple[int, VersionRec]] = {}  # id → (item pk, rec)
        self._docs: dict[str, DocRec] = {}
        self._doc_shares: dict[tuple[str, int], str] = {}
        self._pins: dict[str, list[int]] = {}
        self._files: dict[tuple[str, str], FileRec] = {}
        self._links: dict[str, LinkRec] = {}
        self._seq = 0

    def _next(self) -> int:
        self._seq += 1
        return self._seq

    # users and keys
    def create_user(self, name: str, role: str) -> UserRec:
        with self._lock:
            if self.user_by_name(name) is not None:
                raise ConflictError(f"user {name!r} already exists")
            rec = UserRec(id=self._next(), name=name, role=role, created=utcnow())
            self._users[rec.id] = rec
            return rec

    def get_user(self, user_id: int) -> UserRec | None:
        return self._users.get(user_id)

    def user_by_name(self, name: str) -> UserRec | None:
        return next((u for u in self._users.values() if u.name == name), None)

    def list_users(self) -> list[UserRec]:
        return sorted(self._users.values(), key=lambda u: u.id)

    def set_password_hash(self, user_id: int, password_hash: str | None) -> None:
        with self._lock:
            if password_hash is None:
                self._passwords.pop(user_id, None)
            else:
                self._passwords[user_id] = password_hash

    def password_hash(self, user_id: int) -> str | None:
        return self._passwords.get(user_id)

    def add_key(self, user_id: int, key_hash: str, prefix: str, label: str) -> KeyRec:
        with self._lock:
            if any(h == key_hash for _, h in self._keys.values()):
                raise ConflictError("duplicate key")
            rec = KeyRec(id=self._next(), user_id=user_id, prefix=prefix, label=label,
                         created=utcnow())
            self._keys[rec.id] = (rec, key_hash)
            return rec

    def list_keys(self, user_id: int | None = None) -> list[KeyRec]:
        return [k for k, _ in sorted(self._keys.values(), key=lambda kv: kv[0].id)
                if user_id is None or k.user_id == user_id]

    def revoke_key(self, key_id: int) -> bool:
        with self._lock:
            entry = self._keys.get(key_id)
            if entry is None or entry[0].revoked is not None:
                return False
            self._keys[key_id] = (replace(entry[0], revoked=utcnow()), entry[1])
            return True

    def user_by_key_hash(self, key_hash: str) -> UserRec | None:
        for rec, h in self._keys.values():
            if h == key_hash and rec.revoked is None:
                return self._users.get(rec.user_id)
        return None

    def active_key_hashes(self, prefix: str) -> list[tuple[int, str]]:
        return [(rec.user_id, h) for rec, h in self._keys.values()
                if rec.prefix == prefix and rec.revoked is None]

    # banks and shares
    def create_bank(
        self, name: str, title: str, owner_id: int, *, visibility: str = "private",
        description: str = "",
    ) -> BankRec:
        with self._lock:
            if any(b.name == name and b.owner_id == owner_id for b in self._banks.values()):
                raise ConflictError(f"you already have a bank {name!r}")
            now = utcnow()
            rec = BankRec(id=self._next(), name=name, title=title, description=description,
                          visibility=visibility, owner_id=owner_id, created=now, updated=now)
            self._banks[rec.id] = rec
            return rec

    def create_bank_with_items(
        self, name: str, title: str, owner_id: int, items: Sequence[NewItem], *,
        author_id: int | None, visibility: str = "private", description: str = "",
    ) -> BankRec:
        with self._lock:
            ids = [it.item_id for it in items]
            if len(set(ids)) != len(ids):
                raise ConflictError("conflicting write (already exists?)")
            if author_id is not None and author_id not in self._users:
                raise NotFoundError(f"no user with id {author_id}")
            rec = self.create_bank(name, title, owner_id, visibility=visibility,
                                   description=description)
            self.add_items(rec.id, items, author_id=author_id)
            return rec

    def get_bank(self, name: str, owner_id: int) -> BankRec | None:
        return next((b for b in self.banks_named(name) if b.owner_id == owner_id), None)

    def banks_named(self, name: str) -> list[BankRec]:
        return [b for _, b in sorted(self._banks.items())
                if b.name == name and b.id not in self._deleted_banks]

    def get_bank_by_id(self, bank_id: int) -> BankRec | None:
        return None if bank_id in self._deleted_banks else self._banks.get(bank_id)

    def _visible(self, bank: BankRec, reader: Reader) -> bool:
        if bank.id in self._deleted_banks:
            return False
        if reader.admin or bank.visibility == "public":
            return True
        if reader.user_id is None:
            return False
        return (bank.visibility == "shared" or bank.owner_id == reader.user_id
                or (bank.id, reader.user_id) in self._shares)

    def list_banks(self, reader: Reader) -> list[BankRec]:
        return sorted((b for b in self._banks.values() if self._visible(b, reader)),
                      key=lambda b: b.name)

    def update_bank(self, bank_id: int, **changes: Any) -> BankRec:
        with self._lock:
            bank = self.get_bank_by_id(bank_id)
            if bank is None:
                raise NotFoundError("no such bank")
            kept = {k: v for k, v in changes.items()
                    if k in ("title", "description", "visibility") and v is not None}
            bank = replace(bank, updated=utcnow(), **kept)
            self._banks[bank_id] = bank
            return bank

    def delete_bank(self, bank_id: int) -> None:
        with self._lock:
            bank = self.get_bank_by_id(bank_id)
            if bank is None:
                raise NotFoundError("no such bank")
            self._banks[bank_id] = replace(bank, name=f"{bank.name}.deleted-{bank.id}")
            self._deleted_banks.add(bank_id)
            for it in self._items.values():
                if it.bank_id == bank_id:
                    it.deleted = True

    def set_share(self, bank_id: int, user_id: int, role: str) -> None:
        with self._lock:
            self._shares[(bank_id, user_id)] = role

    def remove_share(self, bank_id: int, user_id: int) -> bool:
        with self._lock:
            return self._shares.pop((bank_id, user_id), None) is not None

    def shares(self, bank_id: int) -> list[ShareRec]:
        out = [ShareRec(user_id=u, user=self._users[u].name, role=r)
               for (b, u), r in self._shares.items() if b == bank_id]
        return sorted(out, key=lambda s: s.user)

    def share_role(self, bank_id: int, user_id: int) -> str | None:
        return self._shares.get((bank_id, user_id))

    # items
    def _stored(self, it: _Item) -> StoredItem:
        return StoredItem(
            pk=it.pk, bank_id=it.bank_id, bank=self._banks[it.bank_id].name,
            item_id=it.item_id, version=it.version, version_id=it.version_id,
            content_hash=it.new.content_hash, data=it.new.data, created=it.created,
            updated=it.updated, deleted=it.deleted,
        )

    def _new_version(self, it: _Item, new: NewItem) -> None:
        it.version += 1
        it.new = new
        it.main, it.more = _words(new)
        vid = self._next()
        it.version_id = vid
        it.updated = utcnow()
        it.deleted = False
        self._versions[vid] = (it.pk, VersionRec(id=vid, version=it.version,
                                                 content_hash=new.content_hash, data=new.data,
                                                 created=it.updated))

    def add_items(self, bank_id: int, items: Sequence[NewItem], *, author_id: int | None) -> int:
        with self._lock:
            if bank_id not in self._banks:
                raise NotFoundError(f"no bank with id {bank_id}")
            if author_id is not None and author_id not in self._users:
                raise NotFoundError(f"no user with id {author_id}")
            keys = [(bank_id, it.item_id) for it in items]
            if len(set(keys)) != len(keys) or any(k in self._by_id for k in keys):
                raise ConflictError("conflicting write (already exists?)")
            for new in items:
                self.put_item(bank_id, new, author_id=author_id)
            return len(items)

    def add_item_batches(self, bank_id: int, batches: Iterable[Sequence[NewItem]], *,
                         author_id: int | None) -> int:
        return sum(self.add_items(bank_id, batch, author_id=author_id) for batch in batches)

    def row_staging(self) -> AbstractContextManager[Path | None]:
        return nullcontext(None)  # rows are kept as they are given

    def put_item(self, bank_id: int, item: NewItem, *, author_id: int | None) -> StoredItem:
        with self._lock:
            pk = self._by_id.get((bank_id, item.item_id))
            if pk is None:
                it = _Item(self._next(), bank_id, item)
                self._items[it.pk] = it
                self._by_id[(bank_id, item.item_id)] = it.pk
                self._new_version(it, item)
            else:
                it = self._items[pk]
                if it.new.content_hash != item.content_hash or it.deleted:
                    self._new_version(it, item)
            return self._stored(it)

    def _live(self, bank_id: int, item_id: str) -> _Item | None:
        pk = self._by_id.get((bank_id, item_id))
        it = self._items.get(pk) if pk is not None else None
        return it if it is not None and not it.deleted else None

    def get_item(self, bank_id: int, item_id: str) -> StoredItem | None:
        it = self._live(bank_id, item_id)
        return self._stored(it) if it else None

    def item_hashes(self, bank_id: int, item_ids: Sequence[str]) -> dict[str, str | None]:
        out: dict[str, str | None] = {}
        for item_id in item_ids:
            pk = self._by_id.get((bank_id, item_id))
            it = self._items.get(pk) if pk is not None else None
            if it is not None:
                out[item_id] = None if it.deleted else it.new.content_hash
        return out

    def update_item(
        self, bank_id: int, item_id: str, item: NewItem, *, author_id: int | None,
        expected_version: int | None = None,
    ) -> StoredItem:
        with self._lock:
            it = self._live(bank_id, item_id)
            if it is None:
                raise NotFoundError(f"no item {item_id!r}")
            if expected_version is not None and expected_version != it.version:
                raise ConflictError(
                    f"item {item_id!r} is at version {it.version}, not {expected_version}"
                )
            if it.new.content_hash != item.content_hash:
                self._new_version(it, item)
            return self._stored(it)

    def delete_item(self, bank_id: int, item_id: str) -> bool:
        with self._lock:
            it = self._live(bank_id, item_id)
            if it is None:
                return False
            it.deleted = True
            it.updated = utcnow()
            return True

    def versions(self, bank_id: int, item_id: str) -> list[VersionRec]:
        pk = self._by_id.get((bank_id, item_id))
        return sorted((v for p, v in self._versions.values() if p == pk),
                      key=lambda v: v.version)

    def get_version(self, version_id: int) -> VersionRec | None:
        entry = self._versions.get(version_id)
        return entry[1] if entry else None

    def bank_items(self, bank_id: int) -> list[StoredItem]:
        return [self._stored(it) for pk, it in sorted(self._items.items())
                if it.bank_id == bank_id and not it.deleted]

    def count_items(self, bank_id: int) -> int:
        return len(self.bank_items(bank_id))

    def topic_counts(self, bank_id: int) -> dict[str, int]:
        counts: dict[str, int] = {}
        with self._lock:
            for it in self._items.values():
                if it.bank_id == bank_id and not it.deleted:
                    counts[it.new.topic] = counts.get(it.new.topic, 0) + 1
        return counts

    def _admitted(self, bank_id: int, f: ItemFilter) -> list[StoredItem]:
        with self._lock:
            rows = [it for _, it in sorted(self._items.items())
                    if it.bank_id == bank_id and not it.deleted and filter_admits(
                        f, it.new.topic, it.new.tags, it.new.difficulty, it.new.bloom,
                        it.new.type)]
        return [self._stored(it) for it in rows]

    def count_matching(self, bank_id: int, f: ItemFilter) -> int:
        return len(self._admitted(bank_id, f))

    def measured_matching(self, bank_id: int, f: ItemFilter) -> list[StoredItem]:
        return self._admitted(bank_id, f)  # more than the measured ones: allowed

    def _matches(self, it: _Item, q: ItemQuery) -> bool:
        new = it.new
        if it.deleted or not self._visible(self._banks[it.bank_id], q.reader):
            return False
        if q.bank_id is not None and it.bank_id != q.bank_id:
            return False
        if q.topic:
            t = q.topic.strip("/")
            if not (new.topic == t or new.topic.startswith(t + "/")):
                return False
        if q.type and new.type != q.type:
            return False
        if q.difficulty is not None and new.difficulty != q.difficulty:
            return False
        if q.bloom and new.bloom != q.bloom:
            return False
        return all(tag in new.tags for tag in q.tags)

    def search(self, query: ItemQuery) -> ItemPage:
        limit = max(1, min(query.limit, MAX_PAGE))
        text = parse_query(query.q)
        if text is None:
            after = decode_cursor(query.cursor)
            rows = [self._stored(it) for pk, it in sorted(self._items.items())
                    if pk > after and self._matches(it, query)][: limit + 1]
            more = len(rows) > limit
            rows = rows[:limit]
            return ItemPage(items=rows,
                            next_cursor=encode_cursor(rows[-1].pk) if more else None)
        start = decode_ranked_cursor(query.cursor)
        ranked = sorted((tier, pk) for pk, it in self._items.items()
                        if self._matches(it, query)
                        and (tier := tier_of(text, it.main, it.more)) is not None
                        and (tier, pk) > start)[: limit + 1]
        page = ranked[:limit]
        return ItemPage(items=[self._stored(self._items[pk]) for _, pk in page],
                        next_cursor=encode_cursor(page[-1][1], page[-1][0])
                        if len(ranked) > limit else None)

    def search_json(self, query: ItemQuery) -> JsonPage:
        page = self.search(query)
        return JsonPage([stored_item_json(s) for s in page.items], page.next_cursor)

    # documents
    def add_doc(
        self, kind: str, owner_id: int, name: str, body: dict[str, Any], *,
        visibility: str = "private", pins: Sequence[int] = (), files: Sequence[FileRec] = (),
    ) -> DocRec:
        with self._lock:
            if name and any(d.owner_id == owner_id for d in self.docs_named(kind, name)):
                raise ConflictError(f"a {kind} named {name!r} already exists")
            doc_id = uuid.uuid4().hex
            rec = DocRec(id=doc_id, kind=kind, owner_id=owner_id, name=name or doc_id,
                         visibility=visibility, body=copy.deepcopy(body), created=utcnow())
            self._docs[doc_id] = rec
            self._pins[doc_id] = list(dict.fromkeys(pins))
            for f in files:
                self._files[(doc_id, f.name)] = f
            return rec

    def get_doc(self, kind: str, doc_id: str) -> DocRec | None:
        rec = self._docs.get(doc_id)
        return rec if rec is not None and rec.kind == kind else None

    def doc_by_name(self, kind: str, name: str) -> DocRec | None:
        return next(iter(self.docs_named(kind, name)), None)

    def docs_named(self, kind: str, name: str) -> list[DocRec]:
        return [d for d in list(self._docs.values()) if d.kind == kind and d.name == name]

    def delete_doc(self, kind: str, doc_id: str) -> bool:
        with self._lock:
            rec = self._docs.get(doc_id)
            if rec is None or rec.kind != kind:
                return False
            del self._docs[doc_id]
            for key in [k for k in self._doc_shares if k[0] == doc_id]:
                del self._doc_shares[key]
            for token in [t for t, link in self._links.items() if link.doc_id == doc_id]:
                del self._links[token]
            return True

    def list_docs(self, kind: str, reader: Reader) -> list[DocRec]:
        def ok(d: DocRec) -> bool:
            if reader.admin or d.visibility == "public":
                return True
            if reader.user_id is None:
                return False
            return (d.owner_id == reader.user_id or d.visibility == "shared"
                    or (d.id, reader.user_id) in self._doc_shares)

        return sorted((d for d in self._docs.values() if d.kind == kind and ok(d)),
                      key=lambda d: (d.created, d.id))

    def set_doc_share(self, doc_id: str, user_id: int, role: str) -> None:
        with self._lock:
            self._doc_shares[(doc_id, user_id)] = role

    def doc_share_role(self, doc_id: str, user_id: int) -> str | None:
        return self._doc_shares.get((doc_id, user_id))

    def doc_pins(self, doc_id: str) -> list[int]:
        return list(self._pins.get(doc_id, []))

    def doc_file(self, doc_id: str, name: str) -> FileRec | None:
        rec = self._files.get((doc_id, name))
        return stored_file(self.files, rec) if rec is not None else None

    def use_file_store(self, files: FileStore) -> None:
        self.files = files

    def doc_file_names(self, doc_id: str) -> list[str]:
        return sorted(n for d, n in self._files if d == doc_id)

    def add_link(self, token_hash: str, doc_id: str, expires: datetime) -> LinkRec:
        with self._lock:
            rec = LinkRec(token_hash=token_hash, doc_id=doc_id, expires=expires)
            self._links[token_hash] = rec
            return rec

    def get_link(self, token_hash: str) -> LinkRec | None:
        return self._links.get(token_hash)

    def doc_links(self, doc_id: str) -> list[LinkRec]:
        return sorted((rec for rec in self._links.values() if rec.doc_id == doc_id),
                      key=lambda rec: (rec.expires, rec.token_hash))

    def delete_link(self, token_hash: str) -> bool:
        with self._lock:
            return self._links.pop(token_hash, None) is not None

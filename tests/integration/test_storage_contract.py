"""The repository contract, run on the in-memory fake, SQLite and PostgreSQL alike."""

from __future__ import annotations

import os
from datetime import timedelta
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy import insert
from sqlalchemy.exc import IntegrityError

from quizgen.bank import service as svc
from quizgen.bank import sql as sqlmod
from quizgen.bank.models import ItemTag
from quizgen.bank.repository import FileRec, ItemQuery, Reader, Repository, utcnow
from quizgen.bank.sql import (
    ANALYZE_AFTER,
    SQLITE_AUTOCHECKPOINT,
    SQLITE_CACHE_PAGES,
    SqlRepository,
)
from quizgen.bank.staging import StagedRows, read_rows, write_rows
from quizgen.domain.items import Item, parse_item
from quizgen.errors import ConflictError, NotFoundError, ValidationError


def make_item(n: int, **fields: Any) -> Item:
    data: dict[str, Any] = {
        "id": f"q{n:04d}",
        "type": "numeric",
        "stem": f"Question number {n}: find the speed.",
        "answer": {"value": float(n)},
        "topic": "classical-mechanics/particle/work-energy",
        "tags": ["t-all", f"t-mod{n % 3}"],
        "difficulty": 1 + n % 5,
        "bloom": "apply",
    }
    data.update(fields)
    return parse_item(data)


def setup_bank(repo: Repository, name: str = "b1", visibility: str = "private") -> tuple[int, int]:
    owner = repo.create_user(f"owner-{name}", "instructor")
    bank = repo.create_bank(name, name.upper(), owner.id, visibility=visibility)
    return owner.id, bank.id


def all_pages(repo: Repository, query: ItemQuery) -> list[str]:
    seen: list[str] = []
    cursor = None
    for _ in range(1000):
        page = repo.search(ItemQuery(**{**query.__dict__, "cursor": cursor}))
        seen.extend(s.item_id for s in page.items)
        cursor = page.next_cursor
        if cursor is None:
            return seen
    raise AssertionError("pagination did not end")


def test_users_and_keys(repo: Repository) -> None:
    user, key = svc.create_user(repo, "alice", "instructor")
    assert svc.authenticate(repo, key).user_id == user.id
    with pytest.raises(ConflictError):
        repo.create_user("alice", "admin")
    (rec,) = repo.list_keys(user.id)
    assert rec.prefix == key[:10] and rec.revoked is None
    assert repo.revoke_key(rec.id) and not repo.revoke_key(rec.id)
    assert repo.user_by_key_hash(svc.hash_key(key)) is None
    with pytest.raises(ValidationError):
        svc.create_user(repo, "bob", "superuser")


def test_versions_are_kept_and_edits_make_new_ones(repo: Repository) -> None:
    owner, bank = setup_bank(repo)
    v1 = repo.put_item(bank, svc.new_item(make_item(1)), author_id=owner)
    assert v1.version == 1
    same = repo.put_item(bank, svc.new_item(make_item(1)), author_id=owner)
    assert (same.version, same.version_id) == (1, v1.version_id)
    changed = make_item(1, stem="An edited stem")
    v2 = repo.update_item(bank, "q0001", svc.new_item(changed), author_id=owner)
    assert v2.version == 2 and v2.version_id != v1.version_id
    with pytest.raises(ConflictError):
        repo.update_item(bank, "q0001", svc.new_item(make_item(1, stem="x y")), author_id=owner,
                         expected_version=1)
    history = repo.versions(bank, "q0001")
    assert [v.version for v in history] == [1, 2]
    old = repo.get_version(v1.version_id)
    assert old is not None and svc.item_of(old.data, 1).stem == make_item(1).stem
    assert svc.item_of(v2).stem == "An edited stem" and svc.item_of(v2).version == 2


def test_delete_is_soft(repo: Repository) -> None:
    owner, bank = setup_bank(repo)
    stored = repo.put_item(bank, svc.new_item(make_item(7)), author_id=owner)
    assert repo.delete_item(bank, "q0007") and not repo.delete_item(bank, "q0007")
    assert repo.get_item(bank, "q0007") is None
    assert repo.search(ItemQuery(reader=Reader(admin=True))).items == []
    assert repo.get_version(stored.version_id) is not None  # pinned versions survive
    revived = repo.put_item(bank, svc.new_item(make_item(7)), author_id=owner)
    assert revived.version == 2


def test_item_ids_unique_within_a_bank_only(repo: Repository) -> None:
    owner, b1 = setup_bank(repo, "b1")
    b2 = repo.create_bank("b2", "B2", owner).id
    repo.add_items(b1, [svc.new_item(make_item(1))], author_id=owner)
    repo.add_items(b2, [svc.new_item(make_item(1))], author_id=owner)
    with pytest.raises(ConflictError):
        repo.add_items(b1, [svc.new_item(make_item(1))], author_id=owner)
    assert repo.count_items(b1) == repo.count_items(b2) == 1


def test_bulk_add_checks_bank_and_author(repo: Repository) -> None:
    owner, bank = setup_bank(repo)
    batch = [svc.new_item(make_item(n)) for n in range(3)]
    with pytest.raises(NotFoundError):
        repo.add_items(bank + 999, batch, author_id=owner)
    with pytest.raises(NotFoundError):
        repo.add_items(bank, batch, author_id=owner + 999)
    assert repo.count_items(bank) == 0
    assert repo.add_items(bank, batch, author_id=None) == 3
    if isinstance(repo, SqlRepository) and repo.engine.dialect.name == "sqlite":
        # the bulk path switches SQLite's foreign keys off for its transaction only
        with repo.engine.connect() as conn:
            assert conn.exec_driver_sql("PRAGMA foreign_keys").scalar() == 1
        with pytest.raises(IntegrityError):  # so an orphan row is still refused
            with repo.engine.begin() as conn:
                conn.execute(insert(ItemTag).values(item_pk=10**9, tag="orphan"))


def test_large_bulk_load(repo: Repository) -> None:
    """The large-load path (statistics, page cache, multi-row batches with a remainder, on
    SQLite a background checkpoint): every row arrives, a conflict leaves nothing behind."""
    owner, bank = setup_bank(repo)
    n = ANALYZE_AFTER + 7
    batch = [svc.new_item(make_item(k, tags=["t-all", f"t-mod{k % 3}", "t-all"]))
             for k in range(n)]
    with pytest.raises(ConflictError):  # q0000 twice in one batch
        repo.add_items(bank, batch[:ANALYZE_AFTER] + [batch[0]], author_id=owner)
    assert repo.count_items(bank) == 0
    assert repo.add_items(bank, batch, author_id=owner) == n
    if isinstance(repo, SqlRepository) and repo.engine.dialect.name == "sqlite":
        _check_sqlite_after_bulk_load(repo)
    assert repo.count_items(bank) == n
    with pytest.raises(ConflictError):
        repo.add_items(bank, [svc.new_item(make_item(n + 1)), batch[3]], author_id=owner)
    assert repo.count_items(bank) == n
    admin = Reader(admin=True)
    mod2 = all_pages(repo, ItemQuery(reader=admin, tags=("t-mod2",), limit=500))
    assert mod2 == [f"q{k:04d}" for k in range(n) if k % 3 == 2]
    last = repo.get_item(bank, f"q{n - 1:04d}")
    assert last is not None and last.data == batch[-1].data


def _check_sqlite_after_bulk_load(repo: SqlRepository) -> None:
    """Every pooled connection, the loader's among them, has its settings back, and the
    background checkpoint copied the log into the database file itself (after the background
    indexing, which asks for one more)."""
    assert repo.wait_for_search_index(timeout=30)
    assert repo.wait_for_checkpoint(timeout=30)
    idle = repo.engine.pool.checkedin()  # type: ignore[attr-defined]
    conns = [repo.engine.connect() for _ in range(max(idle, 1))]
    try:
        for conn in conns:
            assert conn.exec_driver_sql("PRAGMA wal_autocheckpoint").scalar() \
                == SQLITE_AUTOCHECKPOINT
            assert conn.exec_driver_sql("PRAGMA cache_size").scalar() == SQLITE_CACHE_PAGES
            assert conn.exec_driver_sql("PRAGMA foreign_keys").scalar() == 1
        pages = conns[0].exec_driver_sql("PRAGMA page_count").scalar()
        size = conns[0].exec_driver_sql("PRAGMA page_size").scalar()
    finally:
        for conn in conns:
            conn.close()
    database = repo.engine.url.database
    assert database is not None and os.path.getsize(database) == pages * size


def test_a_large_new_bank_is_loaded_as_any_bulk_load(repo: Repository) -> None:
    """A new bank created with its items in one transaction (``import --into`` a new name),
    a large load: on SQLite it takes the bulk-load path of ``add_items`` — its text index is
    built after the commit on the background thread, before any search asks for it, its log
    is checkpointed, the settings and the insert trigger are back; on every store each item
    is found by its words."""
    owner = repo.create_user("owner-new", "instructor").id
    schema = sqlite_schema(repo)
    rows = [svc.new_item(text_item(k, f"imported gamma{k}")) for k in range(ANALYZE_AFTER)]
    bank = repo.create_bank_with_items("new", "New", owner, rows, author_id=owner)
    assert repo.count_items(bank.id) == ANALYZE_AFTER
    if isinstance(repo, SqlRepository) and repo.engine.dialect.name == "sqlite":
        _check_sqlite_after_bulk_load(repo)
        with repo.engine.connect() as conn:  # indexed without a search having asked
            assert conn.exec_driver_sql("SELECT count(*) FROM search_pending").scalar() == 0
        assert sqlite_schema(repo) == schema
    assert ranked(repo, f"gamma{ANALYZE_AFTER - 1}") == [f"x{ANALYZE_AFTER - 1:03d}"]
    assert ranked(repo, "gamma7 imported") == ["x007"]


def test_item_hashes_and_sync(repo: Repository) -> None:
    """One lookup for a whole batch of ids (more than one query's worth), then sync_items
    sorts a file's items into added, changed (a soft-deleted one comes back) and unchanged."""
    from quizgen.bank.sql import IDS_PER_QUERY

    owner, bank_id = setup_bank(repo)
    bank = repo.get_bank_by_id(bank_id)
    assert bank is not None
    n = IDS_PER_QUERY + 50
    first = svc.sync_items(repo, bank, [make_item(k) for k in range(n)], owner)
    assert (first.added, first.changed, first.unchanged) == (n, 0, 0)
    assert repo.delete_item(bank_id, "q0001")
    hashes = repo.item_hashes(bank_id, ["q0000", "q0001", "nope", "q0000", f"q{n - 1:04d}"])
    assert set(hashes) == {"q0000", "q0001", f"q{n - 1:04d}"}
    assert hashes["q0001"] is None  # soft-deleted
    current = repo.get_item(bank_id, "q0000")
    assert current is not None and hashes["q0000"] == current.content_hash
    assert len(repo.item_hashes(bank_id, [f"q{k:04d}" for k in range(n)])) == n
    again = [make_item(k) for k in range(n)]
    again[2] = make_item(2, stem="Changed stem.")
    again.append(make_item(n + 5))
    second = svc.sync_items(repo, bank, again, owner)
    assert (second.added, second.changed, second.unchanged) == (1, 2, n - 2)
    revived = repo.get_item(bank_id, "q0001")
    assert revived is not None and revived.version == 2
    edited = repo.get_item(bank_id, "q0002")
    assert edited is not None and edited.version == 2
    with pytest.raises(ConflictError):
        svc.sync_items(repo, bank, [make_item(7), make_item(7)], owner)


def test_search_filters(repo: Repository) -> None:
    owner, bank = setup_bank(repo)
    items = [make_item(n) for n in range(30)]
    items.append(make_item(100, topic="classical-mechanics/lagrange/atwood", bloom="analyze",
                           stem="Atwood machine with 100% rope_length"))
    items.append(make_item(101, topic="classical-mechanics/lagrange-extra", type="essay",
                           answer={"grader_info": "x"}))
    repo.add_items(bank, [svc.new_item(i) for i in items], author_id=owner)
    admin = Reader(admin=True)

    def ids(**kw: Any) -> set[str]:
        return set(all_pages(repo, ItemQuery(reader=admin, limit=7, **kw)))

    assert ids(topic="classical-mechanics/lagrange") == {"q0100"}  # prefix by segment
    assert ids(topic="classical-mechanics") == {i.id for i in items}
    mod1 = {i.id for i in items if "t-mod1" in i.tags}
    assert len(mod1) == 11 and ids(tags=("t-mod1",)) == mod1  # q0001 … q0028 and q0100
    assert ids(tags=("t-mod1", "t-mod2")) == set()
    assert ids(type="essay") == {"q0101"}
    assert ids(difficulty=3) == {i.id for i in items if i.difficulty == 3}
    assert ids(bloom="analyze") == {"q0100"}
    assert ids(q="ATWOOD machine") == {"q0100"}
    assert ids(q="100%") == {"q0100"} and ids(q="rope_length") == {"q0100"}
    assert ids(q="%") == set() and ids(q="_") == set()  # no word: nothing matches
    assert ids(q="'; DROP TABLE items; --") == set()
    assert ids(q="atwood", topic="classical-mechanics/lagrange", bloom="analyze") == {"q0100"}
    assert ids(q="atwood", tags=("t-mod1",)) == {"q0100"} and ids(q="atwood", type="essay") \
        == set()
    assert repo.count_items(bank) == 32


# Text search (quizgen.bank.fulltext): the same words, order and pages on every store.

def text_item(n: int, stem: str, **fields: Any) -> Item:
    data: dict[str, Any] = {"id": f"x{n:03d}", "type": "single_choice", "stem": stem,
                            "options": [{"text": f"first {n}", "correct": True},
                                        {"text": f"second {n}"}]}
    data.update(fields)
    return parse_item(data)


def ranked(repo: Repository, q: str, limit: int = 50, **kw: Any) -> list[str]:
    return all_pages(repo, ItemQuery(reader=Reader(admin=True), q=q, limit=limit, **kw))


def test_text_search_words(repo: Repository) -> None:
    """Words AND-ed, whole words unless a prefix is asked for with ``*``, case and
    diacritics folded, no stemming; every other character of q is text, never syntax."""
    owner, bank = setup_bank(repo)
    items = [
        text_item(1, "A pendulum of length L swings"),
        text_item(2, "Énergie CINÉTIQUE d'un pendule"),
        text_item(3, "The speed of a rope_length pulley: 100% NEAR the top"),
        text_item(4, 'Quotes "inside", a star * and -minus: here'),
    ]
    repo.add_items(bank, [svc.new_item(i) for i in items], author_id=owner)
    assert ranked(repo, "pendulum") == ["x001"] and ranked(repo, "PENDULUM swings") == ["x001"]
    assert ranked(repo, "pendulum pulley") == []  # AND
    assert ranked(repo, "pend") == [] and ranked(repo, "pend*") == ["x001", "x002"]
    assert ranked(repo, "p*") == []  # a one-letter prefix is the word itself
    assert ranked(repo, "energie cinetique") == ["x002"] == ranked(repo, "ÉNERGIE")
    assert ranked(repo, "speeds") == [] and ranked(repo, "speed") == ["x003"]
    assert ranked(repo, "rope_length") == ["x003"] == ranked(repo, "length rope")
    assert ranked(repo, "near top") == ["x003"]
    assert ranked(repo, '"inside"') == ["x004"] == ranked(repo, "-minus")
    for hostile in ['"', '""', "*", "**", "'", "\\", "-", ":", "^", "(", ")", "{", "}", "+",
                    "NEAR", "NEAR(pendulum swings)", "pendulum OR pulley", "pendulum NOT swings",
                    "pendulum AND", "search_main : pendulum", "{search_main}: pendulum",
                    "pendulum*)", '"pendulum" "', "x001", "rowid", "items_fts", "a\x00b",
                    "pendulum -swings", "swings:*A | pendulum", "'pend':*", "%pend%", "pen_ulum"]:
        got = ranked(repo, hostile)  # no error from the index's query language
        assert set(got) <= {"x001", "x002", "x003", "x004"}, (hostile, got)
    assert ranked(repo, "NEAR(pendulum swings)") == []  # the word "near" is required too
    assert ranked(repo, "search_main : pendulum") == []  # no column filters
    assert ranked(repo, "pendulum OR pulley") == []  # "or" is a word
    assert ranked(repo, "swings:*A | pendulum") == ["x001"] and ranked(repo, "%pend%") == []
    assert ranked(repo, "x" * 500) == [] and ranked(repo, " ".join(["a"] * 100)) \
        == ["x001", "x003", "x004"]
    assert repo.search(ItemQuery(reader=Reader(admin=True), q="   ")).items != []  # no filter


def test_text_search_ranks_stem_before_explanation(repo: Repository) -> None:
    """Tier 0 (every word in the stem or options), tier 1 (some), tier 2 (none: found in the
    explanation, feedback, topic or tags); by item within a tier; each page size visits every
    match once, in that order; deleted items never."""
    owner, bank = setup_bank(repo)
    other = repo.create_bank("b2", "B2", owner).id
    plain = [{"text": "yes", "correct": True}, {"text": "no"}]
    items = [
        text_item(1, "Nothing here", explanation="The pulley turns"),  # 2
        text_item(2, "A pulley and a rope"),  # 0, both words
        text_item(3, "Which one?", options=[{"text": "the pulley", "correct": True},
                                            {"text": "the rope"}]),  # 0: options
        text_item(4, "Which one?", options=[{"text": "yes", "correct": True, "feedback": "pulley"},
                                            {"text": "no"}]),  # 2: option feedback
        text_item(5, "Tagged", options=plain, tags=["pulley"], topic="mech/pulley"),  # 2
        parse_item({"id": "x006", "type": "matching", "stem": "Match",
                    "answer": {"pairs": [{"prompt": "pulley", "match": "rope"},
                                         {"prompt": "mass", "match": "kg"}]}}),  # 0
        text_item(7, "Pulley alone", explanation="with a rope"),  # pulley rope: 1
        text_item(8, "Rope alone", general_feedback="pulley"),  # pulley rope: 1
        text_item(9, "Deleted pulley rope"),
        text_item(10, "Both outside", explanation="pulley", tags=["rope"]),  # pulley rope: 2
    ]
    repo.add_items(bank, [svc.new_item(i) for i in items[:5]], author_id=owner)
    repo.add_items(other, [svc.new_item(i) for i in items[5:]], author_id=owner)
    assert repo.delete_item(other, "x009")
    want = ["x002", "x003", "x006", "x007", "x001", "x004", "x005", "x008", "x010"]
    assert ranked(repo, "pulley") == want
    want_two = ["x002", "x003", "x006", "x007", "x008", "x010"]
    for limit in (1, 2, 3, 4, 5, 7, 200):
        assert ranked(repo, "pulley", limit=limit) == want, limit
        assert ranked(repo, "rope pulley", limit=limit) == want_two, limit
    assert ranked(repo, "pulley", bank_id=other) == ["x006", "x007", "x008", "x010"]
    assert ranked(repo, "mass kg") == ["x006"]
    first = repo.search(ItemQuery(reader=Reader(admin=True), q="pulley", limit=3))
    with pytest.raises(ValidationError):  # a text cursor only continues a text search
        repo.search(ItemQuery(reader=Reader(admin=True), cursor=first.next_cursor))
    with pytest.raises(ValidationError):
        repo.search(ItemQuery(reader=Reader(admin=True), q="pulley", cursor="azk"))


def test_text_index_follows_every_write(repo: Repository) -> None:
    """Insert, new version, soft delete, restore, bulk loads large and small: the next
    search sees each, whatever index the store keeps."""
    from quizgen.bank.searchindex import INDEX_LATER_AFTER

    owner, bank = setup_bank(repo)
    repo.put_item(bank, svc.new_item(text_item(1, "alpha words")), author_id=owner)
    assert ranked(repo, "alpha") == ["x001"]
    repo.update_item(bank, "x001", svc.new_item(text_item(1, "beta words", explanation="alpha")),
                     author_id=owner)
    assert ranked(repo, "beta") == ["x001"] and ranked(repo, "alpha words") == ["x001"]
    repo.put_item(bank, svc.new_item(text_item(2, "alpha first")), author_id=owner)
    assert ranked(repo, "alpha") == ["x002", "x001"]  # x001 has it in the explanation now
    with pytest.raises(ConflictError):  # a refused edit changes nothing
        repo.update_item(bank, "x001", svc.new_item(text_item(1, "gamma")), author_id=owner,
                         expected_version=1)
    assert ranked(repo, "gamma") == []
    assert repo.delete_item(bank, "x001") and ranked(repo, "beta") == []
    repo.put_item(bank, svc.new_item(text_item(1, "beta words", explanation="alpha")),
                  author_id=owner)  # restored
    assert ranked(repo, "beta") == ["x001"]
    n = INDEX_LATER_AFTER + 3
    big = [svc.new_item(text_item(100 + k, f"bulk item{k} delta")) for k in range(n)]
    repo.add_items(bank, big, author_id=owner)
    assert ranked(repo, f"item{n - 1} delta") == [f"x{100 + n - 1:03d}"]  # at once
    repo.update_item(bank, "x100", svc.new_item(text_item(100, "edited epsilon")),
                     author_id=owner)
    assert ranked(repo, "item0") == [] and ranked(repo, "epsilon") == ["x100"]
    repo.add_items(bank, [svc.new_item(text_item(9000, "small zeta"))], author_id=owner)
    assert ranked(repo, "zeta") == ["x9000"]
    assert len(ranked(repo, "delta", limit=200)) == n - 1
    if isinstance(repo, SqlRepository):
        assert repo.wait_for_search_index(timeout=30)
        assert len(ranked(repo, "bulk", limit=200)) == n - 1
        if repo.engine.dialect.name == "sqlite":  # FTS5 compares its index with items
            with repo.engine.begin() as conn:
                conn.exec_driver_sql(
                    "INSERT INTO items_fts (items_fts, rank) VALUES ('integrity-check', 1)")


def sqlite_schema(repo: Repository) -> list[Any]:
    if not (isinstance(repo, SqlRepository) and repo.engine.dialect.name == "sqlite"):
        return []
    with repo.engine.connect() as conn:
        return list(conn.exec_driver_sql(  # less the planner's statistics (ANALYZE)
            "SELECT type, name, sql FROM sqlite_master WHERE name NOT LIKE 'sqlite_stat%' "
            "ORDER BY type, name").all())


class _Files:
    """Batches turned into staged row files (what forked row workers hand a store)."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.made = 0

    def __call__(self, batch: list[Any]) -> StagedRows:
        path = self.folder / f"batch-{self.made}.sqlite3"
        self.made += 1
        write_rows(path, batch)
        return StagedRows(path, [r.item_id for r in batch])


def attached_files(repo: Repository) -> list[str]:
    """Databases attached to any pooled SQLite connection (none, between bulk loads)."""
    if not (isinstance(repo, SqlRepository) and repo.engine.dialect.name == "sqlite"):
        return []
    found = []
    for _ in range(3):  # a few connections of the pool
        with repo.engine.connect() as conn:
            found += [r[1] for r in conn.exec_driver_sql("PRAGMA database_list")
                      if r[1] not in ("main", "temp")]
    return found


@pytest.mark.parametrize("given", ["values", "files"])
@pytest.mark.parametrize("size", ["small", "index_later", "large"])
def test_bulk_load_in_batches(repo: Repository, monkeypatch: pytest.MonkeyPatch,
                              tmp_path: Path, size: str, given: str) -> None:
    """Rows given batch by batch, several batches to a transaction (limits lowered): the
    same items, versions, tags and text index as one add_items; the text index built in
    the transaction, or after the load on SQLite's background thread; for a large load on
    SQLite, the insert trigger dropped and put back in each transaction. A failing batch
    leaves the transactions before it committed and its own rolled back. Batches given as
    staged row files (SQLite copies them in; the others read them) load the same, and no
    file stays attached afterwards."""
    monkeypatch.setattr(sqlmod, "ROWS_PER_TRANSACTION", 5)
    if size != "small":
        monkeypatch.setattr(sqlmod, "INDEX_LATER_AFTER", 4)
    if size == "large":
        monkeypatch.setattr(sqlmod, "ANALYZE_AFTER", 5)
    schema = sqlite_schema(repo)
    owner, bank = setup_bank(repo)
    _, other = setup_bank(repo, "b2")
    rows = [svc.new_item(text_item(k, f"batch word{k} omega", tags=[f"g{k % 4}", "all"]))
            for k in range(23)]
    batches: list[Any] = [rows[0:3], [], rows[3:11], rows[11:12], rows[12:23], []]
    as_given: Any = _Files(tmp_path) if given == "files" else list
    batches = list(map(as_given, batches))
    assert repo.add_item_batches(bank, iter(batches), author_id=owner) == 23
    assert repo.add_items(other, rows, author_id=owner) == 23
    if isinstance(repo, SqlRepository):
        assert repo.wait_for_search_index(timeout=30)

    def stored(b: int) -> list[tuple[str, str, str, int]]:
        return [(s.item_id, s.data, s.content_hash, s.version) for s in repo.bank_items(b)]

    assert stored(bank) == stored(other) == [(r.item_id, r.data, r.content_hash, 1)
                                             for r in rows]
    assert ranked(repo, "omega", bank_id=bank) == [f"x{k:03d}" for k in range(23)]
    assert ranked(repo, "word17", bank_id=bank) == ["x017"]
    admin = Reader(admin=True)
    assert all_pages(repo, ItemQuery(reader=admin, bank_id=bank, tags=("g2",))) == \
        [f"x{k:03d}" for k in range(23) if k % 4 == 2]
    more = [svc.new_item(text_item(100 + k, f"later psi{k}")) for k in range(11)]
    with pytest.raises(ConflictError):  # the third transaction holds x100 twice
        repo.add_item_batches(bank, map(as_given, [more[0:5], more[5:10], [more[10], more[0]]]),
                              author_id=owner)
    assert attached_files(repo) == []
    assert repo.count_items(bank) == 33
    assert ranked(repo, "psi9", bank_id=bank) == ["x109"] and ranked(repo, "psi10") == []
    assert sqlite_schema(repo) == schema  # the trigger is back, also after the failure
    repo.put_item(bank, svc.new_item(text_item(500, "solo sigma")), author_id=owner)
    assert ranked(repo, "sigma") == ["x500"]  # indexed by the trigger
    if isinstance(repo, SqlRepository) and repo.engine.dialect.name == "sqlite":
        assert repo.wait_for_search_index(timeout=30)
        with repo.engine.begin() as conn:  # FTS5 compares its index with items
            conn.exec_driver_sql(
                "INSERT INTO items_fts (items_fts, rank) VALUES ('integrity-check', 1)")
            assert conn.exec_driver_sql("SELECT count(*) FROM search_pending").scalar() == 0


def test_staged_rows_beyond_what_sqlite_attaches(repo: Repository,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    """One transaction given more staged files than SQLite attaches at once (10): the
    rest are read and inserted as values, with the same result; every file is detached
    after the commit, and the store's staging folder is removed after its block."""
    monkeypatch.setattr(sqlmod, "ROWS_PER_TRANSACTION", 1000)
    copied: list[bool] = []  # per staged batch: copied by SQLite itself
    copy = SqlRepository._insert_staged

    def spy(self: SqlRepository, *args: Any) -> int | None:
        done = copy(self, *args)
        copied.append(done is not None)
        return done

    monkeypatch.setattr(SqlRepository, "_insert_staged", spy)
    owner, bank = setup_bank(repo)
    _, other = setup_bank(repo, "b2")
    rows = [svc.new_item(text_item(k, f"file word{k}", tags=[f"g{k % 3}"])) for k in range(26)]
    with repo.row_staging() as folder:
        if folder is not None:
            assert folder.is_dir() and os.stat(folder).st_mode & 0o077 == 0
            if isinstance(repo, SqlRepository):  # beside the database file
                assert folder.parent == Path(repo.engine.url.database or "").parent
        files = _Files(folder) if folder is not None else None
        batches = [rows[k:k + 2] for k in range(0, 26, 2)]  # 13 files
        if files is not None:
            batches = [files(b) for b in batches]
            assert read_rows(batches[0].path) == rows[0:2]  # type: ignore[attr-defined]
        assert repo.add_item_batches(bank, iter(batches), author_id=owner) == 26
        if folder is not None:  # SQLite removes each file once its transaction has ended
            assert sorted(folder.iterdir()) == []
    if folder is not None:
        assert not folder.exists()
    if sqlite_schema(repo):
        assert copied == [True] * 10 + [False] * 3
    else:
        assert copied == []
    assert repo.add_items(other, rows, author_id=owner) == 26
    if isinstance(repo, SqlRepository):
        assert repo.wait_for_search_index(timeout=30)

    def stored(b: int) -> list[tuple[str, str, str, int]]:
        return [(s.item_id, s.data, s.content_hash, s.version) for s in repo.bank_items(b)]

    assert stored(bank) == stored(other)
    assert [x[0] for x in stored(bank)] == [r.item_id for r in rows]
    assert ranked(repo, "word25", bank_id=bank) == ["x025"]
    for b in (bank, other):
        assert all_pages(repo, ItemQuery(reader=Reader(admin=True), bank_id=b, tags=("g1",))) \
            == [f"x{k:03d}" for k in range(26) if k % 3 == 1]
    assert attached_files(repo) == []


def test_tag_with_topic_and_bank_filters(repo: Repository) -> None:
    """A tag with a topic prefix or a bank, over pages of 7, after edits that move items to
    new topics: exactly the items the filters describe (SQL reads copies of topic and bank
    kept beside each tag)."""
    owner, first = setup_bank(repo)
    second = repo.create_bank("b2", "B2", owner, visibility="private").id
    topics = ["mech/a", "mech/a/deep", "mech/ab", "mech/b", "other"]
    items = {(first, n): make_item(n, topic=topics[n % 5]) for n in range(40)}
    items |= {(second, n): make_item(n, topic=topics[(n + 1) % 5]) for n in range(12)}
    for b in (first, second):
        repo.add_items(b, [svc.new_item(it) for (bk, _), it in items.items() if bk == b],
                       author_id=owner)
    for n in (3, 8, 13):  # edits: a new version under a topic no item had before
        items[(first, n)] = make_item(n, topic="mech/a/new", stem=f"Edited {n}?")
        repo.put_item(first, svc.new_item(items[(first, n)]), author_id=owner)
    admin = Reader(admin=True)

    def ids(**kw: Any) -> list[str]:
        return sorted(all_pages(repo, ItemQuery(reader=admin, limit=7, **kw)))

    for tag in ("t-all", "t-mod0", "t-mod1", "t-nothing"):
        for topic in ("mech/a", "mech/ab", "mech", "other", "mech/a/new", "absent"):
            for bank in (None, first, second):
                want = sorted(it.id for (b, _), it in items.items()
                              if tag in it.tags and (bank is None or b == bank)
                              and (it.topic == topic or it.topic.startswith(topic + "/")))
                assert ids(tags=(tag,), topic=topic, bank_id=bank) == want, (tag, topic, bank)
        assert ids(tags=(tag,), bank_id=second) == sorted(
            it.id for (b, _), it in items.items() if b == second and tag in it.tags)


def test_keyset_pagination_visits_each_item_once(repo: Repository) -> None:
    owner, bank = setup_bank(repo)
    repo.add_items(bank, [svc.new_item(make_item(n)) for n in range(45)], author_id=owner)
    for limit in (1, 4, 20, 45, 200):
        got = all_pages(repo, ItemQuery(reader=Reader(admin=True), limit=limit))
        assert got == [f"q{n:04d}" for n in range(45)]
    with pytest.raises(ValidationError):
        repo.search(ItemQuery(reader=Reader(admin=True), cursor="not-a-cursor!"))


def test_visibility_in_listing_and_search(repo: Repository) -> None:
    owner, private = setup_bank(repo, "priv")
    public = repo.create_bank("pub", "P", owner, visibility="public").id
    shared = repo.create_bank("team", "T", owner, visibility="shared").id
    other = repo.create_user("other", "instructor").id
    viewer = repo.create_user("viewer", "instructor").id
    repo.set_share(private, viewer, "viewer")
    for b in (private, public, shared):
        repo.put_item(b, svc.new_item(make_item(b)), author_id=owner)

    def banks(reader: Reader) -> set[str]:
        return {b.name for b in repo.list_banks(reader)}

    def found(reader: Reader) -> int:
        return len(repo.search(ItemQuery(reader=reader)).items)

    assert banks(Reader()) == {"pub"} and found(Reader()) == 1
    assert banks(Reader(user_id=other)) == {"pub", "team"} and found(Reader(user_id=other)) == 2
    assert banks(Reader(user_id=viewer)) == {"priv", "pub", "team"}
    assert banks(Reader(user_id=owner)) == {"priv", "pub", "team"}
    assert found(Reader(admin=True)) == 3
    assert repo.share_role(private, viewer) == "viewer"
    assert [s.user for s in repo.shares(private)] == ["viewer"]
    assert repo.remove_share(private, viewer) and repo.share_role(private, viewer) is None
    assert banks(Reader(user_id=viewer)) == {"pub", "team"}


def test_bank_update_and_soft_delete(repo: Repository) -> None:
    owner, bank = setup_bank(repo)
    repo.put_item(bank, svc.new_item(make_item(1)), author_id=owner)
    assert repo.update_bank(bank, title="New", visibility="public").visibility == "public"
    repo.delete_bank(bank)
    assert repo.get_bank("b1", owner) is None and repo.get_bank_by_id(bank) is None
    assert repo.banks_named("b1") == []
    assert repo.search(ItemQuery(reader=Reader(admin=True))).items == []
    assert repo.create_bank("b1", "again", owner).name == "b1"  # the name is free again


def test_documents_pins_files_links(repo: Repository) -> None:
    owner, bank = setup_bank(repo)
    s = repo.put_item(bank, svc.new_item(make_item(1)), author_id=owner)
    doc = repo.add_doc("paper", owner, "", {"title": "T", "n": [1, 2]}, pins=[s.version_id],
                       files=[FileRec("paper-A.pdf", "application/pdf", b"%PDF-1.4 x")])
    assert repo.get_doc("paper", doc.id) == doc and repo.get_doc("export", doc.id) is None
    assert doc.body == {"title": "T", "n": [1, 2]}
    assert repo.doc_pins(doc.id) == [s.version_id]
    f = repo.doc_file(doc.id, "paper-A.pdf")
    assert f is not None and f.content == b"%PDF-1.4 x"
    assert repo.doc_file_names(doc.id) == ["paper-A.pdf"]
    assert repo.doc_file(doc.id, "../paper-A.pdf") is None
    other = repo.create_user("other", "instructor").id
    assert repo.list_docs("paper", Reader(user_id=other)) == []
    repo.set_doc_share(doc.id, other, "viewer")
    assert [d.id for d in repo.list_docs("paper", Reader(user_id=other))] == [doc.id]
    gen = repo.add_doc("generator", owner, "my-gen", {"source": "x"})
    assert repo.doc_by_name("generator", "my-gen") == gen
    with pytest.raises(ConflictError):
        repo.add_doc("generator", owner, "my-gen", {})
    expires = utcnow() + timedelta(hours=1)
    repo.add_link("h" * 64, doc.id, expires)
    link = repo.get_link("h" * 64)
    assert link is not None and link.doc_id == doc.id
    assert repo.get_link("g" * 64) is None
    repo.add_link("f" * 64, doc.id, expires + timedelta(hours=1))
    repo.add_link("e" * 64, gen.id, expires)
    assert [x.token_hash for x in repo.doc_links(doc.id)] == ["h" * 64, "f" * 64]
    assert repo.delete_link("h" * 64) and not repo.delete_link("h" * 64)
    assert repo.get_link("h" * 64) is None
    assert [x.token_hash for x in repo.doc_links(doc.id)] == ["f" * 64]
    assert [x.token_hash for x in repo.doc_links(gen.id)] == ["e" * 64]


def test_bank_names_are_unique_per_owner(repo: Repository) -> None:
    """Two owners may each hold a bank ``x``; one owner may not hold two (a deleted one
    frees its name)."""
    alice = repo.create_user("alice", "instructor").id
    bob = repo.create_user("bob", "instructor").id
    first = repo.create_bank("x", "Alice's", alice)
    second = repo.create_bank("x", "Bob's", bob, visibility="public")
    with pytest.raises(ConflictError):
        repo.create_bank("x", "Again", alice)
    with pytest.raises(ConflictError):
        repo.create_bank_with_items("x", "Again", bob, [], author_id=bob)
    assert repo.get_bank("x", alice) == first and repo.get_bank("x", bob) == second
    assert repo.banks_named("x") == [first, second] and repo.banks_named("y") == []
    repo.add_items(second.id, [svc.new_item(make_item(1))], author_id=bob)
    assert repo.count_items(first.id) == 0 and repo.count_items(second.id) == 1
    repo.delete_bank(first.id)
    assert repo.banks_named("x") == [second]
    assert repo.create_bank("x", "Anew", alice).id not in (first.id, second.id)

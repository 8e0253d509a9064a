"""Alembic: empty → head → base → head, and the models match the migrated schema exactly."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from sqlalchemy import inspect

from quizgen.bank.models import Base
from quizgen.bank.searchindex import include_name
from quizgen.bank.sql import make_engine
from quizgen.db import current, downgrade, upgrade
from tests.integration.conftest import drop_pg_schema, new_pg_schema, require_pg


@pytest.fixture(params=["sqlite", "postgresql"])
def empty_url(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[str]:
    if request.param == "sqlite":
        yield f"sqlite:///{tmp_path / 'm.sqlite3'}"
        return
    require_pg()
    schema, url = new_pg_schema()
    try:
        yield url
    finally:
        drop_pg_schema(schema)


def _tables(url: str) -> set[str]:
    engine = make_engine(url)
    try:
        return set(inspect(engine).get_table_names())
    finally:
        engine.dispose()


def _diff(url: str) -> list[object]:
    engine = make_engine(url)
    try:
        with engine.connect() as conn:
            ctx = MigrationContext.configure(conn, opts={"compare_type": True,
                                                         "include_name": include_name})
            return list(compare_metadata(ctx, Base.metadata))
    finally:
        engine.dispose()


def test_upgrade_downgrade_upgrade_without_drift(empty_url: str) -> None:
    model_tables = set(Base.metadata.tables)
    assert current(empty_url) is None
    upgrade(empty_url)
    assert current(empty_url) is not None
    assert model_tables <= _tables(empty_url)
    assert _diff(empty_url) == []
    downgrade(empty_url, "base")
    assert current(empty_url) is None
    assert _tables(empty_url) & model_tables == set()
    upgrade(empty_url)
    assert _diff(empty_url) == []
    upgrade(empty_url)  # idempotent at head
    assert model_tables <= _tables(empty_url)


WITH_COPIES = ("item_pk, tag, bank_id, "
               "(SELECT path FROM topics WHERE topics.id = item_tags.topic_id)")


def _tag_rows(url: str, columns: str = "item_pk, tag") -> list[tuple[object, ...]]:
    engine = make_engine(url)
    try:
        with engine.connect() as conn:
            return sorted(tuple(r) for r in
                          conn.exec_driver_sql(f"SELECT {columns} FROM item_tags"))
    finally:
        engine.dispose()


def _sqlite_ddl(url: str, table: str) -> str:
    engine = make_engine(url)
    try:
        with engine.connect() as conn:
            return str(conn.exec_driver_sql(
                "SELECT sql FROM sqlite_master WHERE type = 'table' AND name = ?", (table,)
            ).scalar())
    finally:
        engine.dispose()


def test_item_tags_migrations_keep_every_tag(empty_url: str) -> None:
    """0002 (WITHOUT ROWID on SQLite) and 0003 (keyed by tag, with bank and topic id copied in):
    down to 0001 and up again, every tag row survives, the copies are the items' current
    bank and topic, and the tag searches answer as before."""
    from quizgen.bank import service as svc
    from quizgen.bank.repository import ItemQuery, Reader
    from quizgen.bank.sql import SqlRepository
    from quizgen.domain.items import parse_item

    def item(k: int, topic: str) -> object:
        return svc.new_item(parse_item({
            "id": f"q{k}", "type": "single_choice", "stem": f"Stem {k}?", "topic": topic,
            "options": [{"text": "a", "correct": True}, {"text": "b"}],
            "tags": [f"t{k % 3}", "all", f"t{k % 3}"] + (["odd"] if k % 2 else []),
        }))

    def searches() -> dict[str, list[str]]:
        repo = SqlRepository.from_url(empty_url)
        try:
            found = {}
            for name, query in {
                "odd+t1": ItemQuery(reader=Reader(admin=True), tags=("odd", "t1")),
                "all+topic": ItemQuery(reader=Reader(admin=True), tags=("all",), topic="mech/b"),
                "t0+bank": ItemQuery(reader=Reader(admin=True), tags=("t0",), bank_id=second),
            }.items():
                found[name] = sorted(it.item_id for it in repo.search(query).items)
            return found
        finally:
            repo.engine.dispose()

    upgrade(empty_url)
    repo = SqlRepository.from_url(empty_url)
    try:
        owner = svc.system_user(repo)
        first = repo.create_bank("m", "M", owner.id, visibility="public").id
        second = repo.create_bank("n", "N", owner.id, visibility="public").id
        repo.add_items(first, [item(k, f"mech/{'ab'[k % 2]}") for k in range(12)],
                       author_id=owner.id)
        repo.add_items(second, [item(k, "mech/a") for k in range(12, 15)], author_id=owner.id)
        repo.put_item(first, item(4, "mech/b/moved"), author_id=owner.id)  # a new version
    finally:
        repo.engine.dispose()
    full = _tag_rows(empty_url, WITH_COPIES)
    assert len(full) == 15 * 2 + 7  # duplicate tags stored once
    assert [r[3] for r in full if r[0] == 5] == ["mech/b/moved"] * 2  # q4's new topic
    assert {r[2] for r in full if int(str(r[0])) > 12} == {second}
    expected = {"odd+t1": ["q1", "q13", "q7"], "all+topic": ["q1", "q11", "q3", "q4", "q5", "q7",
                                                      "q9"], "t0+bank": ["q12"]}
    assert searches() == expected
    pairs = [r[:2] for r in full]
    sqlite = empty_url.startswith("sqlite")

    downgrade(empty_url, "0002")
    assert _tag_rows(empty_url) == pairs
    if sqlite:
        assert "WITHOUT ROWID" in _sqlite_ddl(empty_url, "item_tags").upper()
    downgrade(empty_url, "0001")
    assert _tag_rows(empty_url) == pairs
    if sqlite:
        assert "WITHOUT ROWID" not in _sqlite_ddl(empty_url, "item_tags").upper()

    upgrade(empty_url)
    assert _tag_rows(empty_url, WITH_COPIES) == full
    assert _diff(empty_url) == []
    if sqlite:
        assert "WITHOUT ROWID" in _sqlite_ddl(empty_url, "item_tags").upper()
    assert searches() == expected


def _index_objects(url: str) -> dict[str, object]:
    """The full-text index's objects as the database describes them (outside the models)."""
    engine = make_engine(url)
    try:
        with engine.connect() as conn:
            if engine.dialect.name == "sqlite":
                rows = conn.exec_driver_sql(
                    "SELECT name, sql FROM sqlite_master WHERE name LIKE 'items_fts%' "
                    "OR name = 'search_pending' OR tbl_name = 'search_pending'")
                return {name: " ".join(str(sql).split()) for name, sql in rows}
            column = conn.exec_driver_sql(
                "SELECT data_type, generation_expression FROM information_schema.columns "
                "WHERE table_schema = current_schema() AND table_name = 'items' "
                "AND column_name IN ('search_vector', 'search_main_vector') "
                "ORDER BY column_name").all()
            index = conn.exec_driver_sql(
                "SELECT replace(indexdef, current_schema() || '.', '') FROM pg_indexes WHERE schemaname = current_schema() "
                "AND indexname LIKE 'ix_items_search%%' ORDER BY indexname").all()
            return {"column": column, "index": index}
    finally:
        engine.dispose()


def test_search_index_migration_with_data(empty_url: str, tmp_path: Path) -> None:
    """0004 down to 0003 and up again with items in place: search_text comes back as 0003
    wrote it, the word columns as the service writes them, the index (FTS5 checked against
    its content, or the generated tsvector) answers the same searches, and the objects equal
    those ``create_all`` makes."""
    from sqlalchemy import text

    from quizgen.bank import service as svc
    from quizgen.bank.repository import ItemQuery, Reader
    from quizgen.bank.searchindex import INDEX_LATER_AFTER
    from quizgen.bank.sql import SqlRepository
    from quizgen.domain.items import parse_item

    docs = [
        {"id": "m1", "type": "single_choice", "stem": "A Pulley, of mass M",
         "explanation": "Newton's second law", "topic": "mech/atwood", "tags": ["Pulley-x"],
         "options": [{"text": "Rope tension", "correct": True, "feedback": "Énergie"},
                     {"text": "g/2"}]},
        {"id": "m2", "type": "matching", "stem": "Match the units",
         "answer": {"pairs": [{"prompt": "force", "match": "newton"},
                              {"prompt": "mass", "match": "kg"}]}},
        {"id": "m3", "type": "true_false", "stem": "Newton was right", "answer": {"value": True},
         "feedback_true": "Indeed pulley", "general_feedback": "mass"},
    ]
    docs += [{"id": f"bulk{k}", "type": "essay", "stem": f"Essay {k} on the pulley"}
             for k in range(INDEX_LATER_AFTER)]
    items = [parse_item(d) for d in docs]
    queries = ["pulley", "newton mass", "energie", "kg", "rope tension", "pull*", "essay"]

    def searches() -> dict[str, list[str]]:
        repo = SqlRepository.from_url(empty_url)
        try:
            return {q: [s.item_id for s in repo.search(
                ItemQuery(reader=Reader(admin=True), q=q, limit=200)).items] for q in queries}
        finally:
            repo.engine.dispose()

    def columns(names: str) -> list[tuple[object, ...]]:
        engine = make_engine(empty_url)
        try:
            with engine.connect() as conn:
                return [tuple(r) for r in conn.execute(
                    text(f"SELECT item_id, {names} FROM items ORDER BY pk"))]
        finally:
            engine.dispose()

    upgrade(empty_url)
    repo = SqlRepository.from_url(empty_url)
    try:
        owner = svc.system_user(repo)
        bank = repo.create_bank("m", "M", owner.id, visibility="public").id
        repo.add_items(bank, [svc.new_item(i) for i in items], author_id=owner.id)
        repo.put_item(bank, svc.new_item(parse_item({**docs[2], "stem": "Newton was wrong"})),
                      author_id=owner.id)  # a second version: the current one is indexed
        assert repo.wait_for_search_index(timeout=60)
    finally:
        repo.engine.dispose()
    written = columns("search_main, search_more")
    assert written[0][1:] == ("a pulley of mass m rope tension g 2",
                              "newton s second law mech atwood pulley x energie")
    found = searches()
    assert found["pulley"][:4] == ["m1", "bulk0", "bulk1", "bulk2"] and found["kg"] == ["m2"]
    assert found["newton mass"] == ["m2", "m1", "m3"] and found["energie"] == ["m1"]

    downgrade(empty_url, "0003")
    old = columns("search_text")
    assert old[0][1] == "a pulley, of mass m newton's second law mech/atwood pulley-x " \
        "rope tension g/2"
    assert old[2][1].startswith("newton was wrong")
    assert _index_objects(empty_url) in ({}, {"column": [], "index": []})

    upgrade(empty_url)
    assert columns("search_main, search_more") == written
    assert searches() == found
    assert _diff(empty_url) == []
    engine = make_engine(empty_url)
    try:
        if engine.dialect.name == "sqlite":
            with engine.begin() as conn:
                conn.exec_driver_sql(
                    "INSERT INTO items_fts (items_fts, rank) VALUES ('integrity-check', 1)")
    finally:
        engine.dispose()
    migrated = _index_objects(empty_url)
    assert migrated and all(migrated.values())
    if empty_url.startswith("sqlite"):
        fresh = f"sqlite:///{tmp_path / 'create_all.sqlite3'}"
        repo = SqlRepository.from_url(fresh)
        repo.create_all()
        repo.engine.dispose()
        assert _index_objects(fresh) == migrated
    else:
        schema, fresh = new_pg_schema()
        try:
            engine = make_engine(fresh)
            Base.metadata.create_all(engine)
            engine.dispose()
            assert _index_objects(fresh) == migrated
        finally:
            drop_pg_schema(schema)


def _bank_rows(url: str) -> list[tuple[object, ...]]:
    engine = make_engine(url)
    try:
        with engine.connect() as conn:
            return sorted(tuple(r) for r in conn.exec_driver_sql(
                "SELECT b.id, b.name, b.owner_id, b.visibility, "
                "(SELECT count(*) FROM items i WHERE i.bank_id = b.id), "
                "(SELECT count(*) FROM bank_shares s WHERE s.bank_id = b.id) FROM banks b"))
    finally:
        engine.dispose()


def test_bank_names_per_owner_migration_keeps_banks(empty_url: str) -> None:
    """0005 with banks, items and shares in place: every row is kept (SQLite rebuilds the
    table, which must not cascade into items or shares), two owners may then hold the same
    name, and a downgrade renames the later of a clashing pair instead of losing it."""
    from quizgen.bank import service as svc
    from quizgen.bank.sql import SqlRepository
    from quizgen.domain.items import parse_item
    from quizgen.errors import ConflictError

    upgrade(empty_url, "0004")
    repo = SqlRepository.from_url(empty_url)
    try:
        system = svc.system_user(repo)
        alice = repo.create_user("alice", "instructor")
        shared = repo.create_bank("m", "M", system.id, visibility="public")
        repo.add_items(shared.id, [svc.new_item(parse_item(
            {"id": f"q{k}", "type": "essay", "stem": f"Essay {k} on the pulley"}))
            for k in range(5)], author_id=system.id)
        repo.set_share(shared.id, alice.id, "editor")
        repo.create_bank("n", "N", alice.id)
        with pytest.raises(ConflictError):  # 0004: one namespace for everyone
            repo.create_bank("m", "Mine", alice.id)
    finally:
        repo.engine.dispose()
    before = _bank_rows(empty_url)
    assert [r[4:] for r in before] == [(5, 1), (0, 0)]

    upgrade(empty_url)
    assert _bank_rows(empty_url) == before
    assert _diff(empty_url) == []
    repo = SqlRepository.from_url(empty_url)
    try:
        mine = repo.create_bank("m", "Mine", alice.id)
        assert [b.owner_id for b in repo.banks_named("m")] == [system.id, alice.id]
        assert repo.get_bank("m", alice.id) == mine
        with pytest.raises(ConflictError):
            repo.create_bank("m", "Again", alice.id)
    finally:
        repo.engine.dispose()
    engine = make_engine(empty_url)
    try:
        with engine.connect() as conn:
            if engine.dialect.name == "sqlite":
                assert conn.exec_driver_sql("PRAGMA foreign_key_check").fetchall() == []
                assert conn.exec_driver_sql("PRAGMA foreign_keys").scalar() == 1
    finally:
        engine.dispose()

    downgrade(empty_url, "0004")
    names = {r[0]: r[1] for r in _bank_rows(empty_url)}
    assert names[mine.id] == f"m.{alice.id}-{mine.id}" and names[shared.id] == "m"
    assert [r[4:] for r in _bank_rows(empty_url)] == [(5, 1), (0, 0), (0, 0)]
    upgrade(empty_url)
    assert _diff(empty_url) == []


def test_a_downgrade_keeps_files_whose_bytes_only_the_file_store_holds(empty_url: str) -> None:
    """Below 0011 a document file must hold its bytes: a downgrade that would drop the
    digest of a file stored by reference refuses, and goes through once none is left."""
    from quizgen.bank import service as svc
    from quizgen.bank.repository import FileRec
    from quizgen.bank.sql import SqlRepository

    upgrade(empty_url)
    repo = SqlRepository.from_url(empty_url)
    try:
        owner = svc.system_user(repo)
        kept = repo.add_doc("paper", owner.id, "", {"title": "t"},
                            files=[FileRec("a.pdf", "application/pdf", b"%PDF-1.4")])
        named = repo.add_doc("paper", owner.id, "", {"title": "t"},
                             files=[FileRec("b.pdf", "application/pdf", digest="0" * 64)])
    finally:
        repo.engine.dispose()
    with pytest.raises(RuntimeError, match="1 document files name their bytes"):
        downgrade(empty_url, "0010")
    assert current(empty_url) == "0011"
    repo = SqlRepository.from_url(empty_url)
    try:
        repo.delete_doc("paper", named.id)
    finally:
        repo.engine.dispose()
    downgrade(empty_url, "0010")
    assert current(empty_url) == "0010"
    upgrade(empty_url)
    repo = SqlRepository.from_url(empty_url)
    try:
        f = repo.doc_file(kept.id, "a.pdf")
        assert f is not None and f.content == b"%PDF-1.4" and f.digest is None
    finally:
        repo.engine.dispose()

"""Alembic: empty → head → base → head, and the models match the migrated schema exactly."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from sqlalchemy import inspect

from quizgen.bank.models import Base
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
            ctx = MigrationContext.configure(conn, opts={"compare_type": True})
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

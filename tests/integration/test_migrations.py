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


def _tag_rows(url: str) -> list[tuple[int, str]]:
    engine = make_engine(url)
    try:
        with engine.connect() as conn:
            return sorted((int(r[0]), str(r[1])) for r in
                          conn.exec_driver_sql("SELECT item_pk, tag FROM item_tags"))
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


def test_item_tags_rebuild_keeps_every_tag(empty_url: str) -> None:
    """0002 rebuilds item_tags as WITHOUT ROWID on SQLite (a no-op on PostgreSQL): the tag
    rows and the tag search survive the upgrade and the downgrade."""
    from quizgen.bank import service as svc
    from quizgen.bank.repository import ItemQuery, Reader
    from quizgen.bank.sql import SqlRepository
    from quizgen.domain.items import parse_item

    upgrade(empty_url, "0001")
    repo = SqlRepository.from_url(empty_url)
    try:
        owner = svc.system_user(repo)
        bank = repo.create_bank("m", "M", owner.id, visibility="public")
        items = [svc.new_item(parse_item({
            "id": f"q{k}", "type": "single_choice", "stem": f"Stem {k}?",
            "options": [{"text": "a", "correct": True}, {"text": "b"}],
            "tags": [f"t{k % 3}", "all", f"t{k % 3}"] + (["odd"] if k % 2 else []),
        })) for k in range(12)]
        repo.add_items(bank.id, items, author_id=owner.id)
    finally:
        repo.engine.dispose()
    before = _tag_rows(empty_url)
    assert len(before) == 12 * 2 + 6  # duplicate tags stored once
    sqlite = empty_url.startswith("sqlite")

    upgrade(empty_url)
    assert _tag_rows(empty_url) == before
    assert _diff(empty_url) == []
    if sqlite:
        assert "WITHOUT ROWID" in _sqlite_ddl(empty_url, "item_tags").upper()
    repo = SqlRepository.from_url(empty_url)
    try:
        page = repo.search(ItemQuery(reader=Reader(admin=True), tags=("odd", "t1")))
        assert sorted(it.item_id for it in page.items) == ["q1", "q7"]
    finally:
        repo.engine.dispose()

    downgrade(empty_url, "0001")
    assert _tag_rows(empty_url) == before
    if sqlite:
        assert "WITHOUT ROWID" not in _sqlite_ddl(empty_url, "item_tags").upper()

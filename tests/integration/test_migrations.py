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

"""Alembic environment for quizgen: online migrations only, against quizgen's own engine setup.

A caller may hand over an open connection (``config.attributes["connection"]``), as the tests do
to migrate inside a private PostgreSQL schema; otherwise the URL in the config is used.
"""

from __future__ import annotations

from alembic import context
from sqlalchemy.engine import Connection

from quizgen.bank.models import Base
from quizgen.bank.searchindex import include_name
from quizgen.bank.sql import make_engine, without_foreign_keys

config = context.config
target_metadata = Base.metadata


def _run(connection: Connection) -> None:
    context.configure(
        connection=connection,
        target_metadata=target_metadata,
        compare_type=True,
        include_name=include_name,  # the full-text index is not in the models
        render_as_batch=connection.dialect.name == "sqlite",
    )
    with context.begin_transaction():
        context.run_migrations()


def run_migrations_online() -> None:
    given = config.attributes.get("connection")
    if given is not None:
        _run(given)
        return
    url = config.get_main_option("sqlalchemy.url") or ""
    engine = make_engine(url)
    try:
        with engine.connect() as connection:
            # SQLite rebuilds a table to change its constraints (batch mode); with foreign
            # keys on, dropping the old table would cascade into its children's rows.
            _run(without_foreign_keys(connection))
            connection.commit()
    finally:
        engine.dispose()


if context.is_offline_mode():
    raise SystemExit("quizgen migrations run online only (quizgen db upgrade)")
run_migrations_online()

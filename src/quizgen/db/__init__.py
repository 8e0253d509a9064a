"""Database schema management: Alembic, driven from code so it works from an installed wheel.

``upgrade(url)`` is what ``quizgen db upgrade`` and ``quizgen serve`` run (``serve`` does it
once, in the parent process, before any worker starts). The migration scripts are located via
:mod:`quizgen.paths`, so this works from an installed wheel as well as from a checkout.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from quizgen.paths import alembic_ini, migrations_dir

if TYPE_CHECKING:
    from alembic.config import Config

# Alembic (and SQLAlchemy under it) is imported when a schema is touched, not with the package:
# ``quizgen.db.fastjson`` is read by commands that never open a database (an export of a file).


def alembic_config(url: str, **attributes: Any) -> Config:
    from alembic.config import Config

    ini = alembic_ini()
    cfg = Config(str(ini) if ini.is_file() else None)
    cfg.set_main_option("script_location", str(migrations_dir()))
    cfg.set_main_option("sqlalchemy.url", url.replace("%", "%%"))
    for key, value in attributes.items():
        cfg.attributes[key] = value
    return cfg


def upgrade(url: str, revision: str = "head", **attributes: Any) -> None:
    from alembic import command

    command.upgrade(alembic_config(url, **attributes), revision)


def downgrade(url: str, revision: str = "base", **attributes: Any) -> None:
    from alembic import command

    command.downgrade(alembic_config(url, **attributes), revision)


def current(url: str) -> str | None:
    from alembic.runtime.migration import MigrationContext

    from quizgen.bank.sql import make_engine

    engine = make_engine(url)
    try:
        with engine.connect() as conn:
            return MigrationContext.configure(conn).get_current_revision()
    finally:
        engine.dispose()

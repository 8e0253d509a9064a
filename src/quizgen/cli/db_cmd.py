"""``quizgen db upgrade|current`` and ``quizgen bank dump BANK -o DIR`` (database → YAML)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from quizgen.cli._common import cli_errors, emit_json, info

db_app = typer.Typer(help="The database (SQLite in the data dir, or QUIZGEN_DATABASE_URL).",
                     no_args_is_help=True)


def _url() -> str:
    from quizgen.settings import get_settings

    return get_settings().effective_database_url()


def _shown(url: str) -> str:
    from sqlalchemy.engine import make_url

    return make_url(url).render_as_string(hide_password=True)


@db_app.command("upgrade")
@cli_errors
def upgrade(
    revision: Annotated[str, typer.Argument(help="Target revision.")] = "head",
) -> None:
    """Create or migrate the database schema to the newest version."""
    from quizgen.db import current
    from quizgen.db import upgrade as run

    url = _url()
    run(url, revision)
    info(f"database {_shown(url)} at revision {current(url)}")


@db_app.command("current")
@cli_errors
def show_current(
    json_out: Annotated[bool, typer.Option("--json", help="One JSON document.")] = False,
) -> None:
    """Show the schema revision of the configured database."""
    from quizgen.db import current

    url = _url()
    rev = current(url)
    if json_out:
        emit_json({"database": _shown(url), "revision": rev})
    else:
        typer.echo(rev or "(empty database)")


@cli_errors
def dump(
    bank: Annotated[str, typer.Argument(help="Name of the database bank.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Folder to write.")],
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="Replace item files already in the folder.")
    ] = False,
) -> None:
    """Write a database bank back to a YAML bank folder (bank.yaml + items/)."""
    from quizgen.bank.service import bank_to_files, default_repository

    path = bank_to_files(default_repository(), bank, output, overwrite=overwrite)
    info(f"wrote bank {bank} to {path}")


def register(app: typer.Typer) -> None:
    app.add_typer(db_app, name="db")
    from quizgen.cli.bank_cmd import bank_app

    bank_app.command("dump")(dump)

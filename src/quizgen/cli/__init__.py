"""The ``quizgen`` command line. Each command group lives in its own module and registers here.

Heavy libraries (sympy, reportlab, SQLAlchemy) are imported inside commands, so ``--help``
and simple commands stay fast.
"""

from __future__ import annotations

import importlib

import typer

from quizgen.cli import _help

_help.install()

app = typer.Typer(
    name="quizgen",
    help="Question banks, parametric physics generators, exam papers and LMS exports.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

# Each module exposes ``register(app: typer.Typer) -> None``.
_COMMAND_MODULES = (
    "bank_cmd",
    "schema_cmd",
    "import_cmd",
    "generators_cmd",
    "paper_cmd",
    "export_cmd",
    "mark_cmd",
    "analyse_cmd",
    "db_cmd",
    "serve_cmd",
    "user_cmd",
    "scan_cmd",
    "worker_cmd",
)

for _name in _COMMAND_MODULES:
    importlib.import_module(f"quizgen.cli.{_name}").register(app)


@app.command("version")
def version() -> None:
    """Print the quizgen version."""
    from quizgen import __version__

    typer.echo(__version__)


def main() -> None:
    app()

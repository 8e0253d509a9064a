"""``quizgen schema NAME``: print a JSON Schema (bank files, one item, and what others register).

Other modules add schemas by registering into :data:`SCHEMAS`, e.g.
``quizgen.cli.schema_cmd.SCHEMAS["paper"] = paper_json_schema``; the paper spec schema is
also picked up lazily from ``quizgen.papers.spec.paper_json_schema`` when that module exists.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Annotated, Any

import typer

from quizgen.cli._common import cli_errors, emit_json
from quizgen.errors import NotFoundError

SchemaFactory = Callable[[], dict[str, Any]]


def _bank_schema() -> dict[str, Any]:
    from quizgen.bank.bankfile import bank_json_schema

    return bank_json_schema()


def _item_schema() -> dict[str, Any]:
    from quizgen.bank.bankfile import item_json_schema

    return item_json_schema()


SCHEMAS: dict[str, SchemaFactory] = {"bank": _bank_schema, "item": _item_schema}

# name -> (module, function) tried on demand; a missing module just means "not available yet"
_LAZY: dict[str, tuple[str, str]] = {"paper": ("quizgen.papers.spec", "paper_json_schema")}


def _load_lazy() -> None:
    for name, (module, attr) in _LAZY.items():
        if name in SCHEMAS:
            continue
        try:
            mod = importlib.import_module(module)
        except ModuleNotFoundError as exc:
            if exc.name is not None and (module + ".").startswith(exc.name + "."):
                continue
            raise
        factory = getattr(mod, attr, None)
        if callable(factory):
            SCHEMAS[name] = factory


def get_schema(name: str) -> dict[str, Any]:
    _load_lazy()
    if name not in SCHEMAS:
        known = ", ".join(sorted(SCHEMAS))
        raise NotFoundError(f"no schema named {name!r}; known schemas: {known}")
    return SCHEMAS[name]()


@cli_errors
def schema(
    name: Annotated[
        str, typer.Argument(help="Which schema: bank (bank folder files), item, paper, …")
    ] = "bank",
) -> None:
    """Print a JSON Schema on stdout (default: the bank file schema)."""
    emit_json(get_schema(name))


def register(app: typer.Typer) -> None:
    """Add ``quizgen schema`` to the root app."""
    app.command("schema")(schema)

"""``quizgen import FORMAT FILE``: read questions from another format through the importer registry.

Good items are always printed/written; the problems go to stderr, and any error (or, with
``--strict``, any warning) makes the exit status 1, so a script notices a partial import.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from quizgen.cli._common import cli_errors, emit_json, fail, info, warn
from quizgen.gc_pause import gc_paused

if TYPE_CHECKING:
    from quizgen.domain.items import Item
    from quizgen.errors import Problem

MAX_INPUT_BYTES = 50 * 1024 * 1024


def _read_input(file: Path) -> tuple[bytes, str]:
    if str(file) == "-":
        data = sys.stdin.buffer.read(MAX_INPUT_BYTES + 1)
        name = "<stdin>"
    else:
        if not file.exists():
            fail(f"no such file: {file}")
        if not file.is_file():
            fail(f"not a file: {file}")
        if file.stat().st_size > MAX_INPUT_BYTES:
            fail(f"{file}: larger than {MAX_INPUT_BYTES // (1024 * 1024)} MB; refused")
        data = file.read_bytes()
        name = file.name
    if len(data) > MAX_INPUT_BYTES:
        fail(f"{name}: larger than {MAX_INPUT_BYTES // (1024 * 1024)} MB; refused")
    return data, name


def _print_problems(problems: list[Problem]) -> None:
    for p in problems:
        prefix = "" if p.severity == "error" else f"{p.severity}: "
        typer.echo(f"{p.location}: {prefix}{p.message}", err=True)


def _summary(items: list[Item]) -> None:
    for n, item in enumerate(items, start=1):
        label = item.source.label if item.source and item.source.label else str(n)
        stem = " ".join(item.stem.split())
        if len(stem) > 70:
            stem = stem[:69] + "…"
        options = getattr(item, "options", None)
        if options:
            key = ",".join(chr(ord("a") + i) for i, o in enumerate(options) if o.correct)
            detail = f"{len(options)} options, key ({key})"
        else:
            detail = item.type
        typer.echo(f"{n:>4}. [{label}] {stem}  — {detail}")


def _write_media(root: Path, media: dict[str, bytes]) -> None:
    """Write imported media under ``root`` at their asset paths (never outside it)."""
    base = root.resolve()
    for rel, blob in sorted(media.items()):
        target = (base / rel).resolve()
        if not target.is_relative_to(base):
            fail(f"refusing to write media outside {base}: {rel}")
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(blob)
    if media:
        info(f"wrote {len(media)} media files under {base}")


def _store_into(bank: str, items: list[Item]) -> None:
    try:
        service = importlib.import_module("quizgen.bank.service")
    except ModuleNotFoundError as exc:
        if exc.name in ("quizgen.bank.service", "quizgen.bank"):
            fail("storing into a database bank needs the storage module (quizgen.bank.service)")
        raise
    hook = getattr(service, "import_into", None)
    if not callable(hook):
        fail("storing into a database bank needs the storage module (quizgen.bank.service)")
    outcome = hook(bank, items)
    info(f"stored {len(items)} items into bank {bank}" + (f": {outcome}" if outcome else ""))


# The whole command under one pause of the collector: the items live from the read to the
# store and are freed by reference counting when it returns, so the pause ends with nothing
# left to scan. Paused in the importer alone, its end scanned every object of the items read
# (a quarter of a 10,000-item JSON file's reading time).
@gc_paused()
@cli_errors
def import_file(
    fmt: Annotated[str, typer.Argument(metavar="FORMAT", help="Input format, e.g. text.")],
    file: Annotated[Path, typer.Argument(help="File to import ('-' reads stdin).")],
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Write the items as a bank items file (YAML)."),
    ] = None,
    json_out: Annotated[
        bool, typer.Option("--json", help="Print the items as one JSON array on stdout.")
    ] = False,
    strict: Annotated[
        bool, typer.Option("--strict", help="Treat warnings as errors (exit status 1).")
    ] = False,
    topic: Annotated[
        str | None, typer.Option("--topic", help="Set this topic path on every imported item.")
    ] = None,
    into: Annotated[
        str | None,
        typer.Option("--into", help="Store the items into this database bank (storage module)."),
    ] = None,
) -> None:
    """Import questions from FILE in FORMAT; report problems as FILE:LINE: message on stderr.

    Formats: see the error message for an unknown one (``text`` reads Markdown/OCR MCQs).
    """
    from quizgen.domain.items import item_to_json_dict
    from quizgen.domain.ops import with_updates
    from quizgen.importers.registry import get_importer

    importer = get_importer(fmt)
    if str(file) != "-" and file.is_dir():
        read_path = getattr(importer, "read_path", None)
        if not callable(read_path):
            fail(f"{file} is a folder; the {fmt} importer reads a single file")
        result = read_path(file)
        name = str(file)
    else:
        data, name = _read_input(file)
        result = importer.read(data, filename=name)
    media = result.media_files()
    items = list(result.items)
    if topic is not None:
        items = [with_updates(i, {"topic": topic}) for i in items]
    _print_problems(result.problems)
    if output is not None:
        from quizgen.bank.files import write_items_file

        output.parent.mkdir(parents=True, exist_ok=True)
        write_items_file(output, items, comment=f"imported from {name} by quizgen import {fmt}")
        info(f"wrote {len(items)} items to {output}")
        _write_media(output.parent, media)
    if into is not None:
        _store_into(into, items)
        if media and output is None:
            warn(
                f"{len(media)} media files are referenced by the items but not stored in the "
                "database bank; add -o FILE.yaml to write them beside an items file"
            )
    if json_out:
        emit_json([item_to_json_dict(i) for i in items])
    elif output is None and into is None:
        _summary(items)
    n_err, n_warn = len(result.errors), len(result.warnings)
    info(
        f"{name}: {len(items)} items imported, {result.skipped} skipped, "
        f"{n_err} errors, {n_warn} warnings"
    )
    if n_err or (strict and n_warn):
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    """Add ``quizgen import`` to the root app."""
    app.command("import")(import_file)

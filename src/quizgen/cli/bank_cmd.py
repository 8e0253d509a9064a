"""``quizgen bank list|show|validate``: browse and check banks stored as YAML folders."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from quizgen.cli._common import cli_errors, emit_json, info, report_problems

if TYPE_CHECKING:
    from quizgen.domain.items import Item

bank_app = typer.Typer(
    name="bank",
    help="Browse and check question banks (folders of YAML files).",
    no_args_is_help=True,
)

PathsOpt = Annotated[
    list[Path] | None,
    typer.Option(
        "--path",
        help="Also look for banks in this folder (a bank folder or a folder of banks). Repeatable.",
    ),
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON document on stdout.")]


def _candidates(paths: list[Path] | None) -> list[Path]:
    from quizgen.bank.files import discover_banks, shipped_banks

    found: list[Path] = []
    for root in paths or []:
        banks = discover_banks(root)
        if not banks:
            info(f"warning: no bank in {root}")
        found.extend(banks)
    found.extend(shipped_banks())
    seen: set[Path] = set()
    unique: list[Path] = []
    for p in found:
        key = p.resolve()
        if key not in seen:
            seen.add(key)
            unique.append(p)
    return unique


@bank_app.command("list")
@cli_errors
def list_banks(paths: PathsOpt = None, json_out: JsonOpt = False) -> None:
    """List the shipped banks (and those under --path) with their item counts."""
    from quizgen.bank.files import validate_bank

    rows: list[dict[str, Any]] = []
    failed = 0
    for folder in _candidates(paths):
        bank, problems = validate_bank(folder)
        if bank is None:
            failed += 1
            info(
                f"error: bank at {folder} does not load ({len(problems)} problems); "
                f"run: quizgen bank validate {folder}"
            )
            continue
        rows.append({"name": bank.name, "title": bank.meta.title, "items": len(bank.items)})
    if json_out:
        emit_json(rows)
    elif not rows:
        info("no banks found")
    else:
        width = max(len(r["name"]) for r in rows)
        for r in rows:
            typer.echo(f"{r['name']:<{width}}  {r['items']:>5} items  {r['title']}")
    if failed:
        raise typer.Exit(1)


def _stem_line(item: Item, limit: int = 90) -> str:
    first = " ".join(item.stem.split())
    return first if len(first) <= limit else first[: limit - 1] + "…"


@bank_app.command("show")
@cli_errors
def show_bank(
    bank: Annotated[str, typer.Argument(help="Bank name (see `quizgen bank list`) or folder.")],
    paths: PathsOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Show a bank's items (with --json: the items in the native model, as a JSON array)."""
    from quizgen.bank.files import find_bank, load_bank
    from quizgen.domain.items import item_to_json_dict

    loaded = load_bank(find_bank(bank, roots=paths or []))
    if json_out:
        emit_json([item_to_json_dict(i) for i in loaded.items])
        return
    typer.echo(f"{loaded.name}: {loaded.meta.title} ({len(loaded.items)} items)")
    for n, item in enumerate(loaded.items, start=1):
        topic = f"  [{item.topic}]" if item.topic else ""
        typer.echo(f"{n:>4}. {item.id}  {item.type}{topic}")
        typer.echo(f"      {_stem_line(item)}")
        options = getattr(item, "options", None) or []
        for k, opt in enumerate(options):
            mark = "*" if opt.correct else " "
            typer.echo(f"       {mark} ({chr(ord('a') + k)}) {' '.join(opt.text.split())}")


@bank_app.command("validate")
@cli_errors
def validate(
    paths: Annotated[
        list[Path] | None,
        typer.Argument(help="Bank folders, folders of banks, or bank names. Default: all shipped."),
    ] = None,
    json_out: JsonOpt = False,
) -> None:
    """Check banks; print every problem as FILE:LINE: message; exit 1 if there is any."""
    from quizgen.bank.files import discover_banks, find_bank, shipped_banks, validate_bank

    targets: list[Path] = []
    for p in paths or []:
        found = discover_banks(p) if p.exists() else [find_bank(str(p))]
        if not found:
            found = [p]  # reported below as "not a bank"
        targets.extend(found)
    if not paths:
        targets = shipped_banks()
        if not targets:
            info("no shipped banks found")
    report: list[dict[str, Any]] = []
    total = 0
    for folder in targets:
        bank, problems = validate_bank(folder)
        total += len(problems)
        report_problems(problems)
        name = bank.name if bank is not None else folder.name
        count = len(bank.items) if bank is not None else None
        report.append(
            {
                "path": str(folder),
                "name": name,
                "ok": not problems,
                "items": count,
                "problems": [
                    {
                        "file": p.location.file,
                        "line": p.location.line,
                        "message": p.message,
                        "severity": p.severity,
                    }
                    for p in problems
                ],
            }
        )
        if not json_out:
            if problems:
                typer.echo(f"FAIL  {name}: {len(problems)} problems")
            else:
                typer.echo(f"ok    {name}: {count} items")
    if json_out:
        emit_json(report)
    if total:
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    """Add ``quizgen bank …`` to the root app."""
    app.add_typer(bank_app, name="bank")

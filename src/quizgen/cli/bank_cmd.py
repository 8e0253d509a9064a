"""``quizgen bank list|show|validate``: browse and check banks (see :mod:`quizgen.bank.catalog`
for where banks are found and which wins a name)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from quizgen.cli._common import cli_errors, emit_json, info, report_problems

if TYPE_CHECKING:
    from quizgen.bank.catalog import BankCatalog, BankEntry
    from quizgen.domain.items import Item
    from quizgen.errors import Problem

bank_app = typer.Typer(
    name="bank",
    help="Browse and check question banks (database banks and folders of YAML files).",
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


def _catalog(paths: list[Path] | None) -> BankCatalog:
    from quizgen.bank.catalog import cli_catalog

    catalog = cli_catalog(paths)
    for root in catalog.empty_roots:
        info(f"warning: no bank in {root}")
    return catalog


def _where(entry: BankEntry) -> str:
    return str(entry.folder) if entry.folder is not None else "database"


@bank_app.command("list")
@cli_errors
def list_banks(paths: PathsOpt = None, json_out: JsonOpt = False) -> None:
    """List the banks: --path folders, the database, the shipped banks (first wins a name)."""
    from quizgen.bank.files import validate_bank

    catalog = _catalog(paths)
    entries, broken = catalog.entries()
    rows: list[dict[str, Any]] = []
    failed = len(broken)
    for folder, exc in broken:
        info(
            f"error: bank at {folder} does not load ({len(exc.problems) or 1} problems); "
            f"run: quizgen bank validate {folder}"
        )
    for entry in entries:
        if entry.record is not None:
            assert catalog.repo is not None
            count = catalog.repo.count_items(entry.record.id)
        else:
            assert entry.folder is not None
            bank, problems = validate_bank(entry.folder)
            if bank is None:
                failed += 1
                info(
                    f"error: bank at {entry.folder} does not load ({len(problems)} problems); "
                    f"run: quizgen bank validate {entry.folder}"
                )
                continue
            count = len(bank.items)
        if entry.shadows:
            info(f"note: bank {entry.name} from {entry.origin} hides the one in "
                 f"{' and '.join(entry.shadows)}")
        rows.append({"name": entry.name, "title": entry.title, "items": count,
                     "source": entry.origin, "location": _where(entry),
                     "hides": list(entry.shadows)})
    if json_out:
        emit_json(rows)
    elif not rows:
        info("no banks found")
    else:
        width = max(len(r["name"]) for r in rows)
        for r in rows:
            typer.echo(f"{r['name']:<{width}}  {r['items']:>5} items  {r['source']:<8}  "
                       f"{r['title']}")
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
    with_stats: Annotated[bool, typer.Option(
        "--stats", help="With --json: add each item's recorded statistics (`statistics`).")]
    = False,
) -> None:
    """Show a bank's items (with --json: the items in the native model, as a JSON array).

    Items with statistics recorded by `quizgen analyse --record` show their latest
    administration's facility, discrimination and flags."""
    from quizgen.domain.items import item_to_json_dict

    catalog = _catalog(paths)
    loaded = catalog.open(bank)
    stats = _item_stats(catalog, bank, [i.id for i in loaded.items])
    if json_out:
        docs = [item_to_json_dict(i) for i in loaded.items]
        if with_stats:
            for d in docs:
                d["statistics"] = [r.public() for r in stats.get(d["id"], [])]
        emit_json(docs)
        return
    typer.echo(f"{loaded.name}: {loaded.title} ({len(loaded.items)} items) from {loaded.origin}")
    for n, item in enumerate(loaded.items, start=1):
        topic = f"  [{item.topic}]" if item.topic else ""
        typer.echo(f"{n:>4}. {item.id}  {item.type}{topic}")
        typer.echo(f"      {_stem_line(item)}")
        options = getattr(item, "options", None) or []
        for k, opt in enumerate(options):
            mark = "*" if opt.correct else " "
            typer.echo(f"       {mark} ({chr(ord('a') + k)}) {' '.join(opt.text.split())}")
        records = stats.get(item.id)
        if records:
            typer.echo(f"      statistics: {_stat_line(records[0])}"
                       + (f" (+{len(records) - 1} earlier)" if len(records) > 1 else ""))


def _item_stats(catalog: Any, bank: str, item_ids: list[str]) -> dict[str, list[Any]]:
    """Item id → its statistics, newest first (none without a database)."""
    repo = catalog.repo
    if repo is None:
        return {}
    from quizgen.bank.service import statistics_key
    from quizgen.bank.statistics import store_for

    store = store_for(repo)
    key = statistics_key(repo, catalog.principal, bank)
    out = {}
    for item_id in item_ids:
        rows = store.for_item(item_id, key)
        if rows:
            out[item_id] = rows
    return out


def _stat_line(r: Any) -> str:
    def f(x: float | None) -> str:
        return "—" if x is None else f"{x:.2f}"

    line = (f"p={f(r.facility)} r_pb={f(r.point_biserial)} D27={f(r.discrimination_27)} "
            f"n={r.n} ({r.paper_id}, {r.created:%Y-%m-%d})")
    return line + (f" flagged: {'; '.join(r.flags)}" if r.flags else "")


@bank_app.command("validate")
@cli_errors
def validate(
    paths: Annotated[
        list[Path] | None,
        typer.Argument(help="Bank folders, folders of banks, items files (YAML) or bank names. "
                       "Default: all shipped."),
    ] = None,
    json_out: JsonOpt = False,
) -> None:
    """Check banks or items files; print every problem as FILE:LINE: message; exit 1 if any."""
    from quizgen.bank.files import discover_banks, shipped_banks

    targets: list[tuple[str, Path]] = []  # (kind, path): "bank" folder or "items" file
    for p in paths or []:
        if p.is_file() and p.name != "bank.yaml":
            targets.append(("items", p))
            continue
        found = discover_banks(p) if p.exists() else []
        if not found and not p.exists():
            entry = _catalog(None).find(str(p))
            if entry.folder is None:
                targets.append(("database", Path(entry.name)))
                continue
            found = [entry.folder]
        targets.extend(("bank", f) for f in (found or [p]))  # no bank: reported as such
    if not paths:
        targets = [("bank", f) for f in shipped_banks()]
        if not targets:
            info("no shipped banks found")
    report: list[dict[str, Any]] = []
    total = 0
    for kind, folder in targets:
        name, count, problems = _check(kind, folder)
        total += len(problems)
        report_problems(problems)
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


def _check(kind: str, path: Path) -> tuple[str, int | None, list[Problem]]:
    """(name, item count or None, problems) of a bank folder, items file or database bank."""
    from quizgen.bank.files import validate_bank, validate_items_file

    if kind == "items":
        items, problems = validate_items_file(path)
        return str(path), len(items), problems
    if kind == "database":
        from quizgen.bank.catalog import cli_repository
        from quizgen.bank.service import stored_item_problems

        repo = cli_repository()
        assert repo is not None
        return str(path), *stored_item_problems(repo, str(path))
    bank, problems = validate_bank(path)
    if bank is None:
        return path.name, None, problems
    return bank.name, len(bank.items), problems


def register(app: typer.Typer) -> None:
    """Add ``quizgen bank …`` to the root app."""
    app.add_typer(bank_app, name="bank")

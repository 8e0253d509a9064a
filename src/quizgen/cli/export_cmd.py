"""``quizgen export FORMAT …`` and ``quizgen formats``: items to LMS files through the registry.

Items come from a bank (optionally filtered by topic), from generators (``--generator ID
--count N --seed S``, N concrete seeded variants) and/or from a built paper's manifest. Loss
warnings go to stderr; ``--strict`` turns them into an error and leaves no output file.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from quizgen.cli._common import cli_errors, emit_json, fail, info, warn

if TYPE_CHECKING:
    from quizgen.domain.items import Item

_PROGRESS_MIN = 500


def _topic_match(topic: str, wanted: list[str]) -> bool:
    if not wanted:
        return True
    return any(topic == t.strip("/") or topic.startswith(t.strip("/") + "/") for t in wanted)


def _bank_items(bank: str, topics: list[str],
                paths: list[Path]) -> tuple[list[Item], Path | None]:
    from quizgen.bank.catalog import cli_catalog

    loaded = cli_catalog(paths).open(bank)
    return [i for i in loaded.items if _topic_match(i.topic, topics)], loaded.folder


def _paper_items(manifest_path: Path, set_letter: str | None) -> list[Item]:
    import pydantic

    from quizgen.domain import parse_item
    from quizgen.errors import ValidationError

    if not manifest_path.is_file():
        fail(f"no paper manifest at {manifest_path}")
    try:
        manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        fail(f"{manifest_path}: not a JSON manifest ({exc})")
    sets = manifest.get("sets") if isinstance(manifest, dict) else None
    if not isinstance(sets, list):
        fail(f"{manifest_path}: manifest has no 'sets' list")
    items: list[Item] = []
    seen: set[str] = set()
    for s in sets:
        if set_letter and str(s.get("letter", "")) != set_letter:
            continue
        for k, q in enumerate(s.get("questions", [])):
            try:
                item = parse_item(q["item"])
            except (KeyError, TypeError, pydantic.ValidationError) as exc:
                raise ValidationError(
                    f"{manifest_path}: set {s.get('letter')} question {k + 1}: no valid item ({exc})"
                ) from None
            if item.id not in seen:
                seen.add(item.id)
                items.append(item)
    if set_letter and not items:
        fail(f"{manifest_path}: no set {set_letter!r}")
    return items


def _progress(items: list[Item], enabled: bool) -> Iterator[Item]:
    if not enabled or len(items) < _PROGRESS_MIN or not sys.stderr.isatty():
        yield from items
        return
    with typer.progressbar(items, label="exporting", file=sys.stderr) as bar:
        yield from bar


def collect_items(
    *,
    bank: str | None,
    topics: list[str],
    generators: list[str],
    count: int,
    seed: int,
    form: str,
    paper: Path | None,
    set_letter: str | None,
    paths: list[Path] | None = None,
) -> tuple[list[Item], Path | None]:
    """Bank items (topic-filtered), then generator variants, then paper items, ids unique."""
    items: list[Item] = []
    root: Path | None = None
    if bank:
        bank_items, root = _bank_items(bank, topics, paths or [])
        items.extend(bank_items)
    for gen_id in generators:
        from quizgen.generators.registry import generate_variants

        items.extend(generate_variants(gen_id, seed, count, form))  # type: ignore[arg-type]
    if paper is not None:
        items.extend(_paper_items(paper, set_letter))
    unique: list[Item] = []
    seen: set[str] = set()
    for item in items:
        if item.id in seen:
            continue
        seen.add(item.id)
        unique.append(item)
    return unique, root


def run_export(
    fmt: str, items: Iterable[Item], output: Path, *, strict: bool, category: str, title: str,
    asset_root: Path | None,
) -> tuple[Any, int]:
    """Export into a temporary file next to ``output`` and move it in place only on success."""
    from quizgen.exporters.base import ExportOptions
    from quizgen.exporters.registry import get_exporter

    exporter = get_exporter(fmt)
    extra: dict[str, Any] = {"asset_root": str(asset_root)} if asset_root else {}
    options = ExportOptions(strict=strict, category=category, title=title, extra=extra)
    if str(output) == "-":
        buf = sys.stdout.buffer
        report = exporter.export(items, buf, options)
        buf.flush()
        return report, -1
    output.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".quizgen-export-", dir=output.parent)
    try:
        os.fchmod(fd, _new_file_mode())  # mkstemp's 0600 would make the export private
        with os.fdopen(fd, "wb") as fh:
            report = exporter.export(items, fh, options)
        os.replace(tmp, output)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return report, output.stat().st_size


def _new_file_mode() -> int:
    """The mode ``open()`` gives a new file: 0666 less the process's umask (0644 usually)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def _selection(bank: str | None, topics: list[str], generators: list[str],
               paper: Path | None) -> str:
    parts = []
    if bank:
        parts.append(f"bank {bank}" + (f" under topic {', '.join(topics)}" if topics else ""))
    parts += [f"generator {g}" for g in generators]
    if paper is not None:
        parts.append(f"paper {paper}")
    return " + ".join(parts)


@cli_errors
def export(
    fmt: Annotated[str, typer.Argument(metavar="FORMAT", help="Format name (see `quizgen formats`).")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Output file ('-' = stdout).")],
    bank: Annotated[str | None, typer.Option("--bank", help="Bank name or folder.")] = None,
    bank_paths: Annotated[
        list[Path] | None,
        typer.Option("--path", help="Also look for --bank in this folder (repeatable)."),
    ] = None,
    topic: Annotated[
        list[str] | None, typer.Option("--topic", help="Only items under this topic path (repeatable).")
    ] = None,
    generator: Annotated[
        list[str] | None, typer.Option("--generator", help="Generator id (repeatable).")
    ] = None,
    count: Annotated[int, typer.Option("--count", min=1, help="Variants per generator.")] = 10,
    seed: Annotated[int, typer.Option("--seed", help="Seed for generator variants.")] = 0,
    form: Annotated[str, typer.Option("--form", help="Generator form: mcq or numeric.")] = "mcq",
    paper: Annotated[
        Path | None, typer.Option("--paper", help="A built paper's manifest.json.")
    ] = None,
    set_letter: Annotated[
        str | None, typer.Option("--set", help="With --paper: only this set (default: all).")
    ] = None,
    category: Annotated[
        str, typer.Option("--category", help="Root category / folder, e.g. 'Physics 1'.")
    ] = "",
    title: Annotated[str, typer.Option("--title", help="Quiz / pool title.")] = "quizgen export",
    strict: Annotated[bool, typer.Option("--strict", help="Fail on any loss warning.")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print the export report as JSON.")] = False,
) -> None:
    """Export questions to an LMS format (Moodle XML, GIFT, Aiken, QTI, Blackboard, JSON)."""
    if form not in ("mcq", "numeric"):
        fail("--form must be mcq or numeric")
    if not bank and not generator and paper is None:
        fail("nothing to export: give --bank, --generator and/or --paper")
    if as_json and str(output) == "-":
        fail("--json prints the report on stdout; write the export to a file with -o FILE")
    items, root = collect_items(
        bank=bank, topics=list(topic or []), generators=list(generator or []), count=count,
        seed=seed, form=form, paper=paper, set_letter=set_letter, paths=list(bank_paths or []),
    )
    if not items:
        fail(f"nothing to export: {_selection(bank, list(topic or []), list(generator or []), paper)}"
             " matches no items; no file written")
    report, size = run_export(
        fmt, _progress(items, not as_json), output, strict=strict, category=category,
        title=title, asset_root=root,
    )
    for w in report.warnings:
        warn(str(w))
    if as_json:
        emit_json({
            "format": report.format,
            "output": str(output),
            "bytes": size,
            "items_written": report.items_written,
            "items_skipped": report.items_skipped,
            "warnings": [
                {"item": w.item_id, "feature": w.feature, "message": w.message}
                for w in report.warnings
            ],
        })
    elif str(output) != "-":
        info(
            f"wrote {report.items_written} items to {output} ({report.format}); "
            f"{report.items_skipped} skipped, {len(report.warnings)} warnings"
        )


@cli_errors
def formats(
    as_json: Annotated[bool, typer.Option("--json", help="Print the table as JSON.")] = False,
) -> None:
    """List export/import formats and what each can hold."""
    from quizgen.exporters.registry import exporter_names, get_exporter
    from quizgen.importers.registry import importer_names

    importers = set(importer_names())
    rows: list[dict[str, Any]] = []
    for name in exporter_names():
        e = get_exporter(name)
        rows.append({
            "name": name,
            "description": e.description,
            "extension": e.extension,
            "media_type": e.media_type,
            "import": name in importers or name.replace("-", "_") in importers,
            "capabilities": e.capabilities.as_dict(),
        })
    if as_json:
        emit_json(rows)
        return
    for r in rows:
        caps = r["capabilities"]
        flags = [k for k in ("partial_credit", "negative_marks", "feedback", "option_feedback",
                             "units", "tolerance", "figures", "metadata", "categories",
                             "shuffle_control") if caps[k]]
        typer.echo(f"{r['name']:<12} {'import+export' if r['import'] else 'export':<13} "
                   f"math={caps['math']:<6} types={len(caps['types'])}/7  {', '.join(flags)}")
        typer.echo(f"{'':<12} {r['description']}")


def register(app: typer.Typer) -> None:
    """Add ``export`` and ``formats`` to the root app."""
    app.command("export")(export)
    app.command("formats")(formats)

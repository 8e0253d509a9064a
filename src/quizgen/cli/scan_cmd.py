"""``quizgen scan SCANS… --paper manifest.json --out RESULTS``: answer sheets → responses."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from quizgen.cli._common import cli_errors, emit_json, info


@cli_errors
def scan(
    scans: Annotated[list[Path] | None, typer.Argument(
        metavar="SCANS…", help="Scanned PDFs and photos or scans (PNG, JPEG, TIFF). None: "
                               "re-read the earlier scan cached in RESULTS.")] = None,
    paper: Annotated[Path, typer.Option("--paper", help="The paper's manifest.json.")] = Path(
        "manifest.json"),
    out: Annotated[Path, typer.Option("--out", "-o", help="Results folder (created).")] = Path(
        "results"),
    review: Annotated[Path | None, typer.Option(
        "--review", help="review.csv or review.json with the answer column filled in: settles "
                         "those rows (no rescanning).")] = None,
    dpi: Annotated[float, typer.Option("--dpi", min=72, max=600,
                                       help="Rasterisation of PDF scans.")] = 150.0,
    json_out: Annotated[bool, typer.Option("--json", help="Print the report as JSON.")] = False,
) -> None:
    """Read filled answer sheets: responses.json, review.csv/json with crops, report.json."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from quizgen.scan.batch import scan_batch

    console = Console(stderr=True)
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), console=console, transient=json_out) as bar:
        task = bar.add_task("scanning", total=None)

        def total(n: int) -> None:
            bar.update(task, total=n)

        def step(source: str) -> None:
            bar.update(task, advance=1, description=Path(source).name[-40:])

        report = scan_batch(list(scans or []), paper, out, review_file=review, dpi=dpi,
                            progress=step, on_total=total)
    for u in report.unreadable:
        typer.echo(f"{u['source']}: error: {u['reason']}", err=True)
    if report.not_sheets:
        typer.echo(f"note: {len(report.not_sheets)} page(s) with no answer sheet skipped "
                   f"(e.g. {report.not_sheets[0]})", err=True)
    for o in report.other_paper:
        typer.echo(f"{o['source']}: error: {o['reason']}", err=True)
    for d in report.duplicates:
        typer.echo(f"{d['source']}: warning: the same page as {d['duplicate_of']}"
                   + (" (and the marks differ)" if d["differs"] else ""), err=True)
    for m in report.missing_pages:
        typer.echo(f"warning: copy {m['copy']}: sheet page {m['page']} was not scanned", err=True)
    if json_out:
        emit_json(report.summary())
    else:
        info(f"{report.pages_read} sheet pages read of {report.pages} scanned pages; "
             f"{report.copies} copies, {len(report.review)} to review, {report.settled} "
             f"settled; wrote {out}/responses.json and {out}/review.csv")


def register(app: typer.Typer) -> None:
    """Add ``quizgen scan``."""
    app.command("scan")(scan)

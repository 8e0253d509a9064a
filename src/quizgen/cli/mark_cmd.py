"""``quizgen mark RESPONSES --paper manifest.json --out DIR``: marks, gradebooks, feedback."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from quizgen.cli._common import cli_errors, emit_json, info, warn


@cli_errors
def mark_command(
    responses: Annotated[Path, typer.Argument(metavar="RESPONSES",
                                              help="responses.json (from `quizgen scan`).")],
    paper: Annotated[Path, typer.Option("--paper", help="The paper's manifest.json.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder (created if missing).")],
    key_fix: Annotated[
        list[Path] | None,
        typer.Option("--key-fix", help="Key corrections (YAML or JSON, `fixes:` list), applied "
                                       "in order; later files win. Repeatable."),
    ] = None,
    no_feedback: Annotated[bool, typer.Option("--no-feedback",
                                              help="Skip the per-student feedback PDFs.")] = False,
    json_out: Annotated[bool, typer.Option("--json", help="Print the marking as JSON.")] = False,
) -> None:
    """Mark every copy: results.csv, responses.csv, Canvas and Moodle gradebooks, feedback PDFs.

    Answers awaiting review are never guessed: they are listed, the copy's total is marked
    provisional and its gradebook cell left empty. Re-mark after a key correction by running
    the same command with --key-fix FIXES.yaml.
    """
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

    from quizgen.exam.marking import mark
    from quizgen.results.files import load_key_fixes, load_manifest, load_responses, write_marking

    manifest = load_manifest(paper)
    rs = load_responses(responses)
    fixes = [f for p in key_fix or [] for f in load_key_fixes(p)]
    report = mark(manifest, rs, fixes)
    total = 5 + (0 if no_feedback else sum(r.status != "absent" for r in report.results))
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                  console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task("writing", total=total)
        files = write_marking(out, manifest, report, feedback=not no_feedback,
                              progress=lambda name: bar.update(task, advance=1, description=name))
    for problem in report.problems:
        warn(problem)
    for p in report.pending:
        warn(f"copy {p.copy_id} ({p.student_id or 'no id'}) question {p.number}: not marked: "
             f"{p.reason}")
    data = report.to_dict()
    if json_out:
        data["files"] = [str(f.relative_to(out)) for f in files]
        emit_json(data)
    else:
        n = len(report.pending)
        info(f"marked {data['complete']} copies, {data['provisional']} provisional "
             f"({n} answer{'' if n == 1 else 's'} to review), {data['absent']} absent; "
             f"wrote {len(files)} files to {out}")


def register(app: typer.Typer) -> None:
    """Add ``quizgen mark``."""
    app.command("mark")(mark_command)

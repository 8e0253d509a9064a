"""``quizgen paper build SPEC --out DIR`` and ``quizgen paper example``."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from quizgen.cli._common import cli_errors, emit_json, fail, info, warn
from quizgen.errors import ValidationError

if TYPE_CHECKING:
    from quizgen.domain.items import Item
    from quizgen.papers.spec import PaperSpec

paper_app = typer.Typer(help="Build examination papers (sets, keys, solutions) from a spec.",
                        no_args_is_help=True)


@paper_app.command("build")
@cli_errors
def build(
    spec_path: Annotated[Path, typer.Argument(metavar="SPEC", help="Paper spec (YAML or JSON).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder (created if missing).")],
    answer_sheet: Annotated[
        bool, typer.Option("--answer-sheet", help="Also write answer-sheet.pdf.")
    ] = False,
    no_html: Annotated[bool, typer.Option("--no-html", help="Skip the HTML previews.")] = False,
    bank_paths: Annotated[
        list[Path] | None,
        typer.Option("--path", "--bank-root",
                     help="Also look for banks in this folder (a bank folder or a folder of "
                          "banks; wins over the database and the shipped banks). Repeatable."),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option("--workers", min=1, help="Individual papers: processes building copies "
                     "(default: up to 2 cores)."),
    ] = None,
    students: Annotated[
        list[str] | None,
        typer.Option("--student", help="Individual papers: build only this student's paper "
                     "(a student id or copy id; repeatable), page for page as in the class's "
                     "print.pdf — to reprint a lost paper."),
    ] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print a JSON summary on stdout.")] = False,
    queue: Annotated[bool, typer.Option(
        "--queue", help="Build as a job (on the QUIZGEN_BROKER_URL workers, or this machine's "
                        "pool without one) and wait, showing the job's progress.")] = False,
) -> None:
    """Assemble the paper's sets and write PDFs, HTML previews, keys and the manifest.

    A spec with a `roster` (or `copies`) builds one individual paper per student instead:
    print.pdf (every paper in roster order, each padded to an even page count and followed
    by its answer sheet; or the sheets in sheets.pdf), students.csv and manifest.json."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from quizgen.bank.catalog import cli_catalog
    from quizgen.papers.build import build_paper, planned_files
    from quizgen.papers.spec import load_spec

    spec = load_spec(spec_path)
    # Banks come from named places only (--path, the database, the shipped banks), never
    # from folders near the spec.
    catalog = cli_catalog(bank_paths)
    banks = catalog.open_many(s.bank for s in spec.sections if s.bank)
    candidates = {name: b.items for name, b in banks.items()}
    asset_roots = {it.id: b.folder for b in banks.values() if b.folder for it in b.items}
    statistics = None
    if any(s.facility or s.avoid_flagged for s in spec.sections):
        from quizgen.bank.service import statistics_key
        from quizgen.bank.statistics import statistics_for_spec, store_for

        repo = catalog.repo
        statistics = statistics_for_spec(
            store_for(repo) if repo is not None else None, spec, candidates,
            None if repo is None else lambda name: statistics_key(repo, catalog.principal, name))
        if not statistics:
            warn("the spec selects by measured statistics, but none are recorded "
                 "(quizgen analyse … --record)")
    if queue:
        if students:
            raise ValidationError("--student reprints are built here, without --queue")
        _build_queued(spec, candidates, asset_roots, out, answer_sheet=answer_sheet,
                      html=not no_html, json_out=json_out, statistics=statistics)
        return
    console = Console(stderr=True)
    if spec.individual:
        _build_individual(spec, out, candidates, asset_roots, workers, students, json_out,
                          console, statistics)
        return
    if students:
        raise ValidationError("--student is for individual papers (a spec with a roster)")
    total = len(planned_files(spec, answer_sheet=answer_sheet, html=not no_html))
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), console=console, transient=json_out) as bar:
        task = bar.add_task("building", total=total)

        def step(name: str) -> None:
            bar.update(task, advance=1, description=name)

        result = build_paper(spec, out, answer_sheet=answer_sheet, progress=step,
                             candidates=candidates, asset_roots=asset_roots, html=not no_html,
                             statistics=statistics)
    summary = {
        "out": str(out),
        "sets": [s.letter for s in result.paper.sets],
        "questions": len(result.paper.sets[0].questions),
        "total_marks": result.paper.total_marks,
        "files": [p.name for p in result.files],
        "formula_cache": result.cache,
    }
    if json_out:
        emit_json(summary)
    else:
        info(f"wrote {len(result.files)} files to {out}")


def _build_individual(spec: Any, out: Path, candidates: Any, asset_roots: Any,
                      workers: int | None, students: list[str] | None, json_out: bool,
                      console: Any, statistics: Any = None) -> None:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from quizgen.papers.individual import build_individual, copy_ids, select_copies

    n = len(select_copies(spec, students) if students else copy_ids(spec))
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), console=console, transient=json_out) as bar:
        task = bar.add_task("building copies", total=2 * n)
        done = [0]

        def step(copy: str) -> None:
            done[0] += 1
            what = "building" if done[0] <= n else "joining"
            bar.update(task, advance=1, description=f"{what} {copy}")

        result = build_individual(spec, out, candidates=candidates, asset_roots=asset_roots,
                                  workers=workers, progress=step, only=students or None,
                                  statistics=statistics)
    summary = {
        "out": str(out),
        "copies": result.copies,
        "questions": spec.question_count,
        "pages": result.pages,
        "sheet_pages": result.sheet_pages,
        "files": [p.name for p in result.files],
    }
    if json_out:
        emit_json(summary)
    else:
        copies = f"{result.copies} cop{'y' if result.copies == 1 else 'ies'}"
        info(f"wrote {len(result.files)} files to {out}: {copies}, {result.pages} pages in "
             "print.pdf")


CLI_CHUNK_SECONDS = 3600.0  # the command line's own specs: a generous time box per chunk


def _build_queued(spec: PaperSpec, candidates: Mapping[str, Sequence[Item]],
                  asset_roots: Mapping[str, Path], out: Path, *, answer_sheet: bool,
                  html: bool, json_out: bool, statistics: Mapping[str, Any] | None = None
                  ) -> None:
    """Submit the build as a job, follow its progress, then write its files into ``out``."""
    import time

    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from quizgen.bank.service import system_user
    from quizgen.bank.sql import SqlRepository
    from quizgen.db import upgrade
    from quizgen.jobs.kinds import paper as paper_job
    from quizgen.jobs.service import JobService
    from quizgen.settings import get_settings

    settings = get_settings()
    url = settings.effective_database_url()
    upgrade(url)
    repo = SqlRepository.from_url(url)
    service = JobService.for_repo(settings, repo)
    try:
        job = service.submit(paper_job.KIND, system_user(repo).id, paper_job.input_document(
            spec, candidates, answer_sheet=answer_sheet, html=html, asset_roots=asset_roots,
            record=False, time_limit=CLI_CHUNK_SECONDS, statistics=statistics))
        info(f"job {job.id}: {job.total} chunks on the {service.runner.name} runner")
        with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                      TimeElapsedColumn(), console=Console(stderr=True),
                      transient=json_out) as bar:
            task = bar.add_task("queued", total=job.total)
            while job.active:
                time.sleep(0.1)
                job = service.ctx.jobs.get(job.id) or job
                bar.update(task, completed=job.done, description=job.message or job.state)
        if job.state != "succeeded" or job.result is None:
            detail = (job.error or {}).get("detail", job.state)
            fail(f"job {job.id} {job.state}: {detail}")
        out.mkdir(parents=True, exist_ok=True)
        files: dict[str, str] = dict(job.result["files"])
        for name, digest in files.items():
            (out / name).write_bytes(service.ctx.files.get(digest))
        manifest = service.ctx.get_json(files["manifest.json"])
    finally:
        service.close()
        repo.engine.dispose()
    if json_out:
        summary: dict[str, Any] = {"out": str(out), "job": job.id,
                                   "questions": spec.question_count, "files": list(files)}
        if "copies" in manifest:
            summary["copies"] = len(manifest["copies"])
        else:
            summary["sets"] = [s["letter"] for s in manifest["sets"]]
            summary["total_marks"] = manifest["sets"][0]["total_marks"]
        emit_json(summary)
    else:
        info(f"wrote {len(files)} files to {out}")


@paper_app.command("example")
@cli_errors
def example(
    json_out: Annotated[
        bool, typer.Option("--json", help="Print the spec as JSON instead of YAML.")
    ] = False,
) -> None:
    """Print an example paper spec on the shipped classical-mechanics bank."""
    import yaml

    from quizgen.papers.spec import example_spec

    data = example_spec().model_dump(mode="json", exclude_defaults=True)
    if json_out:
        emit_json(data)
    else:
        typer.echo(yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=100), nl=False)


def register(app: typer.Typer) -> None:
    """Add ``quizgen paper …``."""
    app.add_typer(paper_app, name="paper")

"""``quizgen analyse RESPONSES --paper manifest.json``: item analysis of a sitting."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from quizgen.cli._common import cli_errors, emit_json, fail, info, warn


@cli_errors
def analyse_command(
    responses: Annotated[Path, typer.Argument(
        metavar="RESPONSES",
        help="responses.json (scan or review), or an LMS report CSV: Moodle quiz Responses "
             "or Canvas Student Analysis.")],
    paper: Annotated[Path | None, typer.Option(
        "--paper", help="The paper's manifest.json (needed for responses.json; with an LMS "
                        "report it adds option ids, keys and misconception tags).")] = None,
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", help="Write analysis.json and analysis.html here.")] = None,
    key_fix: Annotated[list[Path] | None, typer.Option(
        "--key-fix", help="Key corrections applied before the analysis. Repeatable.")] = None,
    record: Annotated[bool, typer.Option(
        "--record", help="Store the statistics in the database, per item version and per "
                         "generator (shown by `bank show`, used by specs' facility and "
                         "avoid_flagged). Recording a paper again replaces its statistics.")]
    = False,
    sitting: Annotated[str, typer.Option(
        "--sitting", help="With --record: a name for this sitting, to keep several sittings "
                          "of one paper apart.")] = "",
    json_out: Annotated[bool, typer.Option("--json", help="Print analysis.json on stdout.")]
    = False,
) -> None:
    """Facility, discrimination, option choices and flags per question; α for the paper."""
    from quizgen.exam.analysis import analyse, facility_table
    from quizgen.exam.analysis_input import from_lms, from_marking
    from quizgen.exam.marking import mark
    from quizgen.results.files import load_key_fixes, load_manifest, load_responses

    manifest = load_manifest(paper) if paper is not None else None
    title = manifest.title if manifest else responses.stem
    if responses.suffix.lower() == ".csv":
        from quizgen.results.lms_reports import parse_lms_report

        try:
            text = responses.read_text(encoding="utf-8-sig")
        except (OSError, UnicodeDecodeError) as exc:
            fail(f"cannot read {responses}: {exc}")
        data = from_lms(parse_lms_report(text, str(responses)), manifest)
    else:
        if manifest is None:
            fail("a responses file needs the paper's manifest: --paper DIR/manifest.json")
        rs = load_responses(responses)
        fixes = [f for p in key_fix or [] for f in load_key_fixes(p)]
        report = mark(manifest, rs, fixes)
        if report.pending:
            n = len(report.pending)
            warn(f"{n} answer{' awaits' if n == 1 else 's await'} review and "
                 f"{'is' if n == 1 else 'are'} left out of the analysis")
        data = from_marking(manifest, report, rs)
    analysis = analyse(data)
    if record:
        from quizgen.bank.service import OPERATOR, default_repository, statistics_key
        from quizgen.bank.statistics import Sitting, store_for

        paper_id = manifest.paper_id if manifest else responses.stem
        repo = default_repository()
        adm = store_for(repo).record(Sitting(
            paper_id=paper_id, title=title, label=sitting,
            source="responses" if responses.suffix.lower() != ".csv" else "lms-report"),
            analysis, lambda name: statistics_key(repo, OPERATOR, name))
        info(f"recorded the statistics of {len(analysis.units)} questions as {adm}")
    files: list[Path] = []
    if out is not None:
        from quizgen.results.analysis_report import write_analysis

        files = write_analysis(out, analysis, title)
    if json_out:
        emit_json(analysis.to_dict())
        return
    rows = facility_table(analysis)
    widths = [max(len(r[k]) for r in rows) for k in range(5)]
    for r in rows:
        typer.echo("  ".join(c.ljust(w) for c, w in zip(r[:5], widths, strict=True))
                   + ("  " + r[5] if r[5] else ""))
    def f(x: float | None) -> str:
        return "—" if x is None else f"{x:.3f}"

    typer.echo(f"{analysis.students} students  mean {f(analysis.mean)}  sd {f(analysis.sd)}  "
               f"alpha {f(analysis.alpha)} ({analysis.alpha_units} questions)")
    if files:
        info(f"wrote {', '.join(p.name for p in files)} to {out}")


def register(app: typer.Typer) -> None:
    """Add ``quizgen analyse``."""
    app.command("analyse")(analyse_command)

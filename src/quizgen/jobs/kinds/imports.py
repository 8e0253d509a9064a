"""Imports as jobs: the upload (in the file store) is read in a limited child, its formulas
checked, and the join stores the good items into the bank and records the report.

The input document: ``format``, ``bank``, ``upload`` (the file's digest), ``name`` (its file
name) and ``cap`` (most items to read).
"""

from __future__ import annotations

import time
from typing import Any

from quizgen.domain.items import Item, item_to_json_dict, parse_item
from quizgen.importers.registry import ImportResult
from quizgen.jobs.context import JobContext
from quizgen.jobs.registry import Doc, JobKind, register
from quizgen.jobs.store import JobRec
from quizgen.settings import Settings

KIND = "import"


def plan(doc: Doc) -> list[str]:
    return [f"read {doc['name']}"]


def read_import(format_name: str, data: bytes, name: str, cap: int) -> ImportResult:
    """In the import worker: read the file, refusing it past ``cap`` items."""
    from quizgen.importers.registry import cap_items, get_importer

    cap_items(cap)
    return get_importer(format_name).read(data, filename=name)


def read_checked(settings: Settings, format_name: str, data: bytes, name: str, cap: int
                 ) -> tuple[list[Item], list[dict[str, Any]], int]:
    """The good items of an upload (read in a limited child, formulas checked), its
    problems and how many questions were skipped; what an import stores and what the web
    app's import report shows before anything is stored."""
    from quizgen.api.checks import typesettable
    from quizgen.api.limits import run_stoppable

    limit = settings.request_timeout_seconds
    start = time.monotonic()
    result = run_stoppable(limit, read_import, format_name, data, name, cap,
                           memory_mb=settings.worker_memory_mb)
    items, unset = typesettable(result.items, seconds=max(
        1.0, limit - (time.monotonic() - start)))
    problems = [{"message": p.message, "file": p.location.file, "line": p.location.line,
                 "severity": p.severity} for p in [*result.problems, *unset][:1000]]
    return items, problems, result.skipped + len(unset)


def run_chunk(ctx: JobContext, doc: Doc, seq: int) -> Doc:
    items, problems, skipped = read_checked(ctx.settings, doc["format"],
                                            ctx.files.get(doc["upload"]), doc["name"],
                                            int(doc["cap"]))
    return {"items": ctx.put_json([item_to_json_dict(it) for it in items]),
            "problems": problems, "skipped": skipped}


def join(ctx: JobContext, job: JobRec, doc: Doc, outputs: list[Doc]) -> Doc:
    from quizgen.bank import service as svc
    from quizgen.errors import NotFoundError

    out = outputs[0]
    user = ctx.repo.get_user(job.owner_id)
    if user is None:
        raise NotFoundError("the job's owner no longer exists")
    target = svc.bank_for_write(ctx.repo, svc.Principal.of(user), doc["bank"])
    items = [parse_item(d) for d in ctx.get_json(out["items"])]
    summary = svc.sync_items(ctx.repo, target, items, user.id)
    rec = ctx.repo.add_doc(KIND, job.owner_id, "", {
        "format": doc["format"], "bank": target.name, "added": summary.added,
        "changed": summary.changed, "unchanged": summary.unchanged,
        "skipped": int(out["skipped"]), "problems": list(out["problems"]), "job": job.id,
    })
    return {"import": rec.id, "files": {}}


def undo(ctx: JobContext, result: Doc) -> None:
    ctx.repo.delete_doc(KIND, str(result["import"]))


def links(result: Doc) -> dict[str, str]:
    return {"import": f"/v1/imports/{result['import']}"}


register(JobKind(KIND, plan, run_chunk, join, undo, links, preload=(
    "quizgen.importers.registry", "quizgen.api.checks", "quizgen.render.typeset_check")))

"""Exports as jobs: one chunk writes the file in a limited child; the join records it.

The input document: ``format``, ``items`` (as JSON, the exact versions pinned), ``pins``
(their version ids) and ``options`` (``strict``, ``category``, ``title``).
"""

from __future__ import annotations

import io

from quizgen.domain.items import Item, parse_item
from quizgen.exporters.base import ExportOptions, ExportReport
from quizgen.jobs.context import JobContext
from quizgen.jobs.registry import Doc, JobKind, register
from quizgen.jobs.store import JobRec

KIND = "export"


def plan(doc: Doc) -> list[str]:
    return [f"{doc['format']} file of {len(doc['items'])} items"]


def write_export(format_name: str, items: list[Item], opts: ExportOptions
                 ) -> tuple[ExportReport, bytes]:
    """In the export worker (killed at the time box, its memory capped)."""
    from quizgen.exporters.registry import get_exporter

    buf = io.BytesIO()
    report = get_exporter(format_name).export(items, buf, opts)
    return report, buf.getvalue()


def run_chunk(ctx: JobContext, doc: Doc, seq: int) -> Doc:
    from quizgen.api.limits import run_stoppable
    from quizgen.exporters.registry import get_exporter

    exporter = get_exporter(doc["format"])
    items = [parse_item(d) for d in doc["items"]]
    opts = ExportOptions(**doc.get("options", {}))
    report, content = run_stoppable(ctx.settings.request_timeout_seconds, write_export,
                                    exporter.name, items, opts,
                                    memory_mb=ctx.settings.worker_memory_mb)
    return {"file": ctx.files.put(content), "name": f"export{exporter.extension}",
            "media_type": exporter.media_type, "warnings": [str(w) for w in report.warnings]}


def join(ctx: JobContext, job: JobRec, doc: Doc, outputs: list[Doc]) -> Doc:
    from quizgen.bank.repository import FileRec

    out = outputs[0]
    name = str(out["name"])
    rec = ctx.repo.add_doc(
        KIND, job.owner_id, "",
        {"format": doc["format"], "items": len(doc["items"]), "filename": name,
         "warnings": list(out["warnings"]), "job": job.id},
        pins=list(doc.get("pins", [])),
        files=[FileRec(name, str(out["media_type"]), digest=str(out["file"]))])
    return {"export": rec.id, "files": {name: out["file"]}}


def undo(ctx: JobContext, result: Doc) -> None:
    ctx.repo.delete_doc(KIND, str(result["export"]))


def links(result: Doc) -> dict[str, str]:
    return {"export": f"/v1/exports/{result['export']}",
            "download": f"/v1/exports/{result['export']}/file"}


register(JobKind(KIND, plan, run_chunk, join, undo, links,
                 preload=("quizgen.exporters.registry",)))

"""``/v1/exports`` (a bank, listed items or a paper → a file in some format) and ``/v1/formats``.

An export pins the exact item versions it was made from and keeps its file, so downloading
it later gives the same bytes even after the items are edited.
"""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Response

from quizgen.api.deps import Config, Repo, User
from quizgen.api.jobs_http import Jobs, PreferHeader, answer
from quizgen.api.schemas import ExportCreate, ExportPublic, FormatInfo, Formats, JobPublic
from quizgen.bank import service as svc
from quizgen.bank.repository import DocRec
from quizgen.errors import NotFoundError
from quizgen.exporters.base import ExportOptions
from quizgen.services import exports as ex
from quizgen.services.exports import MAX_EXPORT_ITEMS  # noqa: F401 - re-exported

router = APIRouter(tags=["exports"])
KIND = "export"


def _public(doc: DocRec) -> ExportPublic:
    b = doc.body
    return ExportPublic(id=doc.id, format=str(b["format"]), items=int(b["items"]),
                        warnings=list(b["warnings"]), download=f"/v1/exports/{doc.id}/file",
                        created=doc.created)


@router.post("/v1/exports", response_model=ExportPublic, status_code=201,
             responses={202: {"model": JobPublic, "description": "Writing: follow Location"}})
def create_export(body: ExportCreate, repo: Repo, user: User, cfg: Config, jobs: Jobs,
                  prefer: PreferHeader = None) -> Any:
    """Write the items in ``format`` (a job); 201 with the export, or 202 with the job."""
    opts = ExportOptions(strict=body.options.strict, category=body.options.category,
                         title=body.options.title)
    job = ex.submit_export(repo, user, jobs, body.format, opts, bank=body.bank,
                           items=body.items, paper=body.paper)
    return answer(jobs, job, prefer, cfg.job_wait_seconds, lambda done: _public(
        svc.doc_for_read(repo, user, KIND, str((done.result or {})["export"]))))


@router.get("/v1/exports/{export_id}", response_model=ExportPublic)
def get_export(export_id: str, repo: Repo, user: User) -> ExportPublic:
    return _public(svc.doc_for_read(repo, user, KIND, export_id))


@router.get("/v1/exports/{export_id}/file", response_class=Response,
            responses={200: {"content": {"application/octet-stream": {}}}})
def export_file(export_id: str, repo: Repo, user: User) -> Response:
    doc = svc.doc_for_read(repo, user, KIND, export_id)
    f = repo.doc_file(doc.id, str(doc.body["filename"]))
    if f is None:
        raise NotFoundError("the export has no file")
    return Response(f.content, media_type=f.media_type,
                    headers={"Content-Disposition": f'attachment; filename="{f.name}"'})


@router.get("/v1/formats", response_model=Formats)
def formats(_: User) -> Formats:
    """Export formats (with what each can hold) and import formats."""
    from quizgen.exporters.registry import exporter_names, get_exporter
    from quizgen.importers.registry import get_importer, importer_names

    exports = []
    for n in exporter_names():
        e = get_exporter(n)
        exports.append(FormatInfo(name=n, description=e.description, extension=e.extension,
                                  capabilities=e.capabilities.as_dict()))
    imports = [FormatInfo(name=n, description=get_importer(n).description)
               for n in importer_names()]
    return Formats(exports=exports, imports=imports)

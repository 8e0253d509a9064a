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
from quizgen.bank.catalog import BankCatalog
from quizgen.bank.repository import DocRec, Repository
from quizgen.domain.items import Item, item_to_json_dict
from quizgen.errors import LimitExceeded, NotFoundError, ValidationError
from quizgen.jobs.kinds import export as export_job

router = APIRouter(tags=["exports"])
KIND = "export"
MAX_EXPORT_ITEMS = 20_000


def _public(doc: DocRec) -> ExportPublic:
    b = doc.body
    return ExportPublic(id=doc.id, format=str(b["format"]), items=int(b["items"]),
                        warnings=list(b["warnings"]), download=f"/v1/exports/{doc.id}/file",
                        created=doc.created)


def _pinned(repo: Repository, caller: svc.Principal, body: ExportCreate) -> tuple[list[Item], list[int]]:
    chosen = [x for x in (body.bank, body.items, body.paper) if x is not None]
    if len(chosen) != 1:
        raise ValidationError("give exactly one of 'bank', 'items' or 'paper'")
    items: list[Item] = []
    pins: list[int] = []
    if body.bank is not None:
        bank = BankCatalog(repo, shipped=False, principal=caller).open(body.bank)
        items.extend(bank.items)
        pins.extend(s.version_id for s in bank.stored)
    elif body.items is not None:
        for ref in body.items:
            _, s = svc.item_for_read(repo, caller, ref)
            items.append(svc.item_of(s))
            pins.append(s.version_id)
    else:
        assert body.paper is not None
        paper = svc.doc_for_read(repo, caller, "paper", body.paper)
        for vid in repo.doc_pins(paper.id):
            v = repo.get_version(vid)
            if v is not None:
                items.append(svc.item_of(v.data, v.version))
                pins.append(vid)
    if not items:
        raise ValidationError("nothing to export: the selection matches no items")
    if len(items) > MAX_EXPORT_ITEMS:
        raise LimitExceeded(f"at most {MAX_EXPORT_ITEMS} items per export")
    return items, pins


@router.post("/v1/exports", response_model=ExportPublic, status_code=201,
             responses={202: {"model": JobPublic, "description": "Writing: follow Location"}})
def create_export(body: ExportCreate, repo: Repo, user: User, cfg: Config, jobs: Jobs,
                  prefer: PreferHeader = None) -> Any:
    """Write the items in ``format`` (a job); 201 with the export, or 202 with the job."""
    from quizgen.exporters.registry import get_exporter

    try:
        exporter = get_exporter(body.format)
    except NotFoundError:
        exporter = get_exporter(body.format.replace("_", "-"))  # moodle_xml = moodle-xml
    items, pins = _pinned(repo, user, body)
    job = jobs.submit(export_job.KIND, svc.require_user(user), {
        "format": exporter.name, "items": [item_to_json_dict(it) for it in items],
        "pins": pins, "options": {"strict": body.options.strict,
                                  "category": body.options.category,
                                  "title": body.options.title},
    })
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

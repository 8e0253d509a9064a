"""``/v1/imports``: upload a file in some format into a bank; the report is kept."""

from __future__ import annotations

import io
import time
import zipfile
from typing import Annotated

from fastapi import APIRouter, File, Form, UploadFile

from quizgen.api.checks import typesettable
from quizgen.api.deps import Config, Repo, User
from quizgen.api.limits import run_stoppable
from quizgen.api.schemas import ImportPublic, ProblemOut
from quizgen.bank import service as svc
from quizgen.bank.repository import DocRec
from quizgen.errors import LimitExceeded
from quizgen.importers.registry import ImportResult

router = APIRouter(prefix="/v1/imports", tags=["imports"])
KIND = "import"


def _public(doc: DocRec) -> ImportPublic:
    b = doc.body
    return ImportPublic(
        id=doc.id, format=str(b["format"]), bank=str(b["bank"]), added=int(b["added"]),
        changed=int(b["changed"]), unchanged=int(b["unchanged"]), skipped=int(b["skipped"]),
        problems=[ProblemOut(**p) for p in b["problems"]], created=doc.created,
    )


@router.post("", response_model=ImportPublic, status_code=201)
def create_import(
    file: Annotated[UploadFile, File(description="The file to import")],
    format: Annotated[str, Form(min_length=1, max_length=50)],  # noqa: A002 - API field name
    bank: Annotated[str, Form(min_length=1, max_length=200)],
    repo: Repo,
    user: User,
    cfg: Config,
) -> ImportPublic:
    """Read the file with the importer for ``format`` and store the good items into ``bank``."""
    from quizgen.importers.registry import get_importer

    target = svc.bank_for_write(repo, user, bank)
    importer = get_importer(format)
    data = file.file.read(cfg.max_upload_bytes + 1)
    if len(data) > cfg.max_upload_bytes:
        raise LimitExceeded(f"uploads are limited to {cfg.max_upload_bytes} bytes")
    if data[:4] == b"PK\x03\x04":
        try:
            members = len(zipfile.ZipFile(io.BytesIO(data)).infolist())
        except (zipfile.BadZipFile, ValueError):
            members = 0  # the importer reports the broken archive
        if members > cfg.max_upload_members:
            raise LimitExceeded(f"archives are limited to {cfg.max_upload_members} members")
    name = (file.filename or "upload").replace("\\", "/").rsplit("/", 1)[-1][:200] or "upload"
    start = time.monotonic()
    result = run_stoppable(cfg.request_timeout_seconds, _read, importer.name, data, name,
                           cfg.max_import_items, memory_mb=cfg.worker_memory_mb)
    items, unset = typesettable(result.items, seconds=max(
        1.0, cfg.request_timeout_seconds - (time.monotonic() - start)))
    summary = svc.sync_items(repo, target, items, user.user_id)
    problems = [
        {"message": p.message, "file": p.location.file, "line": p.location.line,
         "severity": p.severity}
        for p in [*result.problems, *unset][:1000]
    ]
    doc = repo.add_doc(KIND, svc.require_user(user), "", {
        "format": importer.name, "bank": target.name, "added": summary.added,
        "changed": summary.changed, "unchanged": summary.unchanged,
        "skipped": result.skipped + len(unset),
        "problems": problems,
    })
    return _public(doc)


def _read(format_name: str, data: bytes, name: str, cap: int) -> ImportResult:
    """In the import worker: read the file, refusing it past ``cap`` items."""
    from quizgen.importers.registry import cap_items, get_importer

    cap_items(cap)
    return get_importer(format_name).read(data, filename=name)


@router.get("/{import_id}", response_model=ImportPublic)
def get_import(import_id: str, repo: Repo, user: User) -> ImportPublic:
    return _public(svc.doc_for_read(repo, user, KIND, import_id))

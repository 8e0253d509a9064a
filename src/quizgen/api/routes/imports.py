"""``/v1/imports``: upload a file in some format into a bank; the report is kept."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, File, Form, UploadFile

from quizgen.api.deps import Config, Repo, User
from quizgen.api.jobs_http import Jobs, PreferHeader, answer
from quizgen.api.schemas import ImportPublic, JobPublic, ProblemOut
from quizgen.bank import service as svc
from quizgen.bank.repository import DocRec
from quizgen.services import imports as imp

router = APIRouter(prefix="/v1/imports", tags=["imports"])
KIND = "import"


def _public(doc: DocRec) -> ImportPublic:
    b = doc.body
    return ImportPublic(
        id=doc.id, format=str(b["format"]), bank=str(b["bank"]), added=int(b["added"]),
        changed=int(b["changed"]), unchanged=int(b["unchanged"]), skipped=int(b["skipped"]),
        problems=[ProblemOut(**p) for p in b["problems"]], created=doc.created,
    )


@router.post("", response_model=ImportPublic, status_code=201,
             responses={202: {"model": JobPublic, "description": "Importing: follow Location"}})
def create_import(
    file: Annotated[UploadFile, File(description="The file to import")],
    format: Annotated[str, Form(min_length=1, max_length=50)],  # noqa: A002 - API field name
    bank: Annotated[str, Form(min_length=1, max_length=200)],
    repo: Repo,
    user: User,
    cfg: Config,
    jobs: Jobs,
    prefer: PreferHeader = None,
) -> Any:
    """Read the file with the importer for ``format`` and store the good items into ``bank``
    (a job: 201 with the report, or 202 with the job)."""
    svc.bank_for_write(repo, user, bank)  # refused before the upload is read
    data = file.file.read(cfg.max_upload_bytes + 1)
    job = imp.submit_import(repo, user, cfg, jobs, format, bank, data, file.filename or "")
    return answer(jobs, job, prefer, cfg.job_wait_seconds, lambda done: _public(
        svc.doc_for_read(repo, user, KIND, str((done.result or {})["import"]))))


@router.get("/{import_id}", response_model=ImportPublic)
def get_import(import_id: str, repo: Repo, user: User) -> ImportPublic:
    return _public(svc.doc_for_read(repo, user, KIND, import_id))

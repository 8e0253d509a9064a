"""Imports as the service sees them: read an uploaded file with a format's importer (in the
limited worker), report what it gives — imported, skipped with reasons, warnings — and store
the good items into a bank (an import job: :mod:`quizgen.jobs.kinds.imports`).

A web import is read twice: once for the report the instructor checks (nothing stored; the
upload is kept as a private draft), then again when it is committed, by the same job the
API's one-step import starts.
"""

from __future__ import annotations

import io
import zipfile
from dataclasses import dataclass, field
from typing import Any

from quizgen.bank import service as svc
from quizgen.bank.repository import DocRec, FileRec, Repository
from quizgen.domain.items import Item
from quizgen.errors import LimitExceeded, NotFoundError
from quizgen.jobs.service import JobService
from quizgen.jobs.store import JobRec
from quizgen.settings import Settings

KIND = "import"
DRAFT = "import-draft"


@dataclass
class ReadReport:
    """What a file gives, before anything is stored."""

    format: str
    filename: str
    items: list[Item] = field(default_factory=list)
    skipped: int = 0
    problems: list[dict[str, Any]] = field(default_factory=list)

    @property
    def errors(self) -> list[dict[str, Any]]:
        return [p for p in self.problems if p["severity"] == "error"]

    @property
    def warnings(self) -> list[dict[str, Any]]:
        return [p for p in self.problems if p["severity"] != "error"]


def check_upload(cfg: Settings, data: bytes) -> None:
    """Size and archive-member limits of an upload (413 past them)."""
    if len(data) > cfg.max_upload_bytes:
        raise LimitExceeded(f"uploads are limited to {cfg.max_upload_bytes} bytes")
    if data[:4] == b"PK\x03\x04":
        try:
            members = len(zipfile.ZipFile(io.BytesIO(data)).infolist())
        except (zipfile.BadZipFile, ValueError):
            members = 0  # the importer reports the broken archive
        if members > cfg.max_upload_members:
            raise LimitExceeded(f"archives are limited to {cfg.max_upload_members} members")


def upload_name(filename: str | None) -> str:
    return (filename or "upload").replace("\\", "/").rsplit("/", 1)[-1][:200] or "upload"


def read_upload(cfg: Settings, format_name: str, data: bytes, filename: str) -> ReadReport:
    """Read ``data`` as an import job reads it; nothing is stored."""
    from quizgen.importers.registry import get_importer
    from quizgen.jobs.kinds.imports import read_checked

    importer = get_importer(format_name)
    check_upload(cfg, data)
    items, problems, skipped = read_checked(cfg, importer.name, data, filename,
                                            cfg.max_import_items)
    return ReadReport(importer.name, filename, items, skipped, problems)


def submit_import(repo: Repository, caller: svc.Principal, cfg: Settings, jobs: JobService,
                  format_name: str, bank: str, data: bytes, filename: str) -> JobRec:
    """Start the import job that reads the file and stores its good items into ``bank``
    (``result["import"]`` names the kept report)."""
    from quizgen.importers.registry import get_importer
    from quizgen.jobs.kinds import imports as import_job

    target = svc.bank_for_write(repo, caller, bank)
    importer = get_importer(format_name)
    check_upload(cfg, data)
    return jobs.submit(import_job.KIND, svc.require_user(caller), {
        # the bank as resolved now, by the name only it has (the job resolves it again)
        "format": importer.name, "bank": svc.qualified_name(repo, target),
        "upload": jobs.ctx.files.put(data),
        "name": upload_name(filename), "cap": cfg.max_import_items,
    })


def import_doc(repo: Repository, caller: svc.Principal, import_id: str) -> DocRec:
    return svc.doc_for_read(repo, caller, KIND, import_id)


def draft(repo: Repository, caller: svc.Principal, cfg: Settings, format_name: str, bank: str,
          data: bytes, filename: str) -> tuple[DocRec, ReadReport]:
    """Read an upload for checking: the report, and a private draft keeping the file."""
    svc.bank_for_write(repo, caller, bank)  # refused now rather than at commit
    report = read_upload(cfg, format_name, data, filename)
    doc = repo.add_doc(DRAFT, svc.require_user(caller), "", {
        "format": report.format, "bank": bank, "filename": filename,
    }, files=[FileRec("upload", "application/octet-stream", data)])
    return doc, report


def commit_draft(repo: Repository, caller: svc.Principal, cfg: Settings, jobs: JobService,
                 draft_id: str) -> JobRec:
    """Start importing a checked draft into its bank (the API's import job) and drop it."""
    doc = svc.doc_for_owner(repo, caller, DRAFT, draft_id)
    f = repo.doc_file(doc.id, "upload")
    if f is None:
        raise NotFoundError("the draft import has no file")
    b = doc.body
    job = submit_import(repo, caller, cfg, jobs, str(b["format"]), str(b["bank"]), f.content,
                        str(b["filename"]))
    repo.delete_doc(DRAFT, doc.id)
    return job


def discard_draft(repo: Repository, caller: svc.Principal, draft_id: str) -> None:
    doc = svc.doc_for_owner(repo, caller, DRAFT, draft_id)
    repo.delete_doc(DRAFT, doc.id)

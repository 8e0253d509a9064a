"""``/v1/papers/{id}/…``: scans in, review settled, marks and analysis out, students' links.

Every route is the paper owner's (404 for a paper the caller cannot see, 403 for one shared
with them to read): responses and marks are student data. The student-facing view is
``/v1/public/results/{token}`` (:mod:`quizgen.api.routes.public`): one student's marks, and
their feedback when the instructor allowed it.
"""

from __future__ import annotations

import json
import secrets
import tempfile
from datetime import timedelta
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal

from fastapi import APIRouter, File, Query, Response, UploadFile
from pydantic import BaseModel, ConfigDict, Field

from quizgen.api.deps import Config, Repo, User
from quizgen.api.jobs_http import Jobs, PreferHeader, answer
from quizgen.api.limits import run_stoppable, work_dir
from quizgen.api.schemas import JobPublic
from quizgen.bank import service as svc
from quizgen.bank.repository import DocRec, utcnow
from quizgen.errors import LimitExceeded, ValidationError
from quizgen.exam.marking import KeyFix
from quizgen.exam.responses import ResponseSet
from quizgen.results import sitting as st

if TYPE_CHECKING:
    from quizgen.scan.marks import MarkState

router = APIRouter(prefix="/v1/papers", tags=["results"])
PAPER = "paper"
SCAN_SUFFIXES = (".pdf", ".png", ".jpg", ".jpeg")


class _In(BaseModel):
    model_config = ConfigDict(extra="forbid")


class ReviewAnswer(_In):
    copy_id: str = Field(alias="copy", max_length=200, description="The copy the answer is "
                         "for (for an unreadable page's row: whose page it is).")
    question: Annotated[int, Field(ge=1)] | Literal["roll", "*", "all", ""] = Field(
        default="", description="A question number; \"roll\" (an anonymous copy's roll "
        "number); \"*\" (several answers: \"1=B; 2=A,C; 5=blank\"); or empty for an "
        "unreadable page's row (with its source).")
    source: str = Field(default="", max_length=500, description="An unreadable page's row: its "
                        "source (FILE:PAGE), as the review list shows it.")
    answer: str = Field(max_length=20_000, description="Letters (\"B\", \"A,C\"), a number, a "
                        "score, row letters, or \"blank\"; for \"*\" or a page's row "
                        "\"1=B; 2=A,C\"; for a page's row also \"page N\" (the scan is "
                        "sheet page N of the copy: its questions are listed for review).")

    model_config = ConfigDict(extra="forbid", populate_by_name=True)


class ReviewIn(_In):
    items: list[ReviewAnswer] = Field(max_length=100_000)


class KeyFixesIn(_In):
    fixes: list[KeyFix] = Field(max_length=10_000)


class ResultLinksIn(_In):
    copies: list[str] | None = Field(default=None, description="Only these copies (default: "
                                     "every copy with responses).", max_length=100_000)
    feedback: bool = Field(default=False, description="Let students download their feedback "
                           "PDF (their answers, and the key and solutions as allowed below).")
    show_key: bool = Field(default=True, description="The feedback shows the key.")
    solutions: bool = Field(default=True, description="The feedback shows worked solutions.")
    hours: int = Field(default=24 * 14, ge=1, le=24 * 366)


def _paper(repo: Repo, user: User, paper_id: str) -> DocRec:
    return svc.doc_for_owner(repo, user, PAPER, paper_id)


def _clean_name(name: str | None) -> str:
    base = (name or "upload").replace("\\", "/").rsplit("/", 1)[-1]
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in base)[:100] or "upload"


def _scans_answer(repo: Repo, user: User, paper_id: str, result: dict[str, Any]
                  ) -> dict[str, Any]:
    """What the route answers once the scan job is done: the uploads' reports, the copies
    with responses and every review row still open."""
    paper = _paper(repo, user, paper_id)
    manifest = st.exam_manifest(repo, paper)
    sitting = st.load(repo, paper, manifest)
    return {"paper_id": paper.id, "uploads": list(result.get("uploads", [])),
            "copies": len(sitting.responses.copies),
            "review": st.review_rows(st.marking(manifest, sitting), sitting)}


@router.post("/{paper_id}/scans", status_code=201,
             responses={202: {"model": JobPublic, "description": "Scanning: follow Location"}})
def upload_scans(
    paper_id: str, repo: Repo, user: User, cfg: Config, jobs: Jobs,
    files: Annotated[list[UploadFile], File(description="Scanned sheets (PDF, PNG, JPEG) or a "
                                            "responses.json (quizgen-responses/1).")],
    prefer: PreferHeader = None,
) -> Any:
    """Read uploaded scans (or responses) into the paper's sitting (a ``scan`` job, one chunk
    per scan file): 201 with the scan report and every answer that needs review (ambiguous
    marks, unreadable rows and pages) — none is guessed — or 202 with the job."""
    from quizgen.jobs.kinds import scan as scan_job

    paper = _paper(repo, user, paper_id)
    manifest = st.exam_manifest(repo, paper)
    total = 0
    scans: list[tuple[str, str]] = []
    answers: list[tuple[str, str]] = []
    store = jobs.ctx.files
    for k, f in enumerate(files):
        data = f.file.read(cfg.max_upload_bytes + 1)
        total += len(data)
        if len(data) > cfg.max_upload_bytes or total > cfg.max_upload_bytes:
            raise LimitExceeded(f"uploads are limited to {cfg.max_upload_bytes} bytes")
        name = _clean_name(f.filename)
        if name.lower().endswith(".json") or data.lstrip()[:1] == b"{":
            try:
                rs = ResponseSet.model_validate_json(data)
            except ValueError as exc:
                raise ValidationError(f"{name}: not a responses file (quizgen-responses/1): "
                                      f"{str(exc).splitlines()[0]}") from None
            if rs.paper_id != manifest.paper_id:
                raise ValidationError(f"the responses are for paper {rs.paper_id!r}, not "
                                      f"{manifest.paper_id!r}")
            answers.append((name, store.put(data)))
        elif name.lower().endswith(SCAN_SUFFIXES):
            scans.append((f"{k:04d}-{name}", store.put(data)))
        else:
            raise ValidationError(f"{name}: upload PDF, PNG or JPEG scans or a responses.json")
    doc = scan_job.input_document(paper.id, store.put(manifest.model_dump_json().encode()),
                                  scans, answers)
    job = jobs.submit(scan_job.KIND, svc.require_user(user), doc)
    return answer(jobs, job, prefer, cfg.job_wait_seconds,
                  lambda done: _scans_answer(repo, user, paper_id, done.result or {}))


@router.get("/{paper_id}/review")
def open_review(paper_id: str, repo: Repo, user: User) -> dict[str, Any]:
    """Answers still to settle before the marks are final; a row's ``crop`` is served at
    ``/v1/papers/{id}/review/{crop}``."""
    paper = _paper(repo, user, paper_id)
    manifest = st.exam_manifest(repo, paper)
    sitting = st.load(repo, paper, manifest)
    return {"review": st.review_rows(st.marking(manifest, sitting), sitting)}


@router.get("/{paper_id}/review/{name:path}", response_class=Response,
            responses={200: {"content": {"image/png": {}}}})
def review_crop(paper_id: str, name: str, repo: Repo, user: User) -> Response:
    """The cropped image of a review row (its ``crop``, e.g. ``crops/COPY/p1-q7.png``)."""
    paper = _paper(repo, user, paper_id)
    return Response(st.crop(repo, paper, name), media_type="image/png",
                    headers={"Cache-Control": "private, no-store"})


def _reread_page(manifest_json: str, source: str, data: bytes, copy_id: str, page: int,
                 tmp: str) -> dict[str, list[MarkState]] | None:
    """In a limited child: an unreadable scanned page read again as ``copy_id``'s sheet page
    ``page`` (its bubble states), or None when its corner markers still cannot be found."""
    from quizgen.exam.manifest import ExamManifest
    from quizgen.scan.page import copy_layouts, read_page
    from quizgen.scan.sources import pages

    manifest = ExamManifest.model_validate_json(manifest_json)
    name, _, number = source.rpartition(":")
    suffix = Path(name).suffix.lower()
    path = Path(tmp) / f"scan{suffix if suffix in SCAN_SUFFIXES else '.png'}"
    path.write_bytes(data)
    index = int(number) - 1 if number.isdigit() else 0
    layout_of = copy_layouts(manifest.paper_id, manifest.title,
                             {c.copy_id: c for c in manifest.copies})
    for img in pages(path, only={index}, name=name):
        if img.image is not None and img.index == index:
            read = read_page(source, img.image, manifest.paper_id, layout_of,
                             assume=(copy_id, page))
            if read.status == "ok" and (read.copy_id, read.page) == (copy_id, page):
                return {k: list(v) for k, v in read.states.items()}
    return None


@router.post("/{paper_id}/review")
def settle_review(paper_id: str, body: ReviewIn, repo: Repo, user: User, cfg: Config,
                  jobs: Jobs) -> dict[str, Any]:
    """Settle review rows with the instructor's reading; returns what is still open. An
    unreadable page placed on a copy (``"answer": "page N"``) is read again from its upload."""
    paper = _paper(repo, user, paper_id)
    manifest = st.exam_manifest(repo, paper)
    sitting = st.load(repo, paper, manifest)

    def reread(row: dict[str, Any], copy_id: str, page: int) -> dict[str, list[MarkState]] | None:
        digest = str(row.get("upload") or "")
        if not digest or not jobs.ctx.files.exists(digest):
            return None
        with tempfile.TemporaryDirectory(prefix="reread-", dir=work_dir(cfg)) as tmp:
            states: dict[str, list[MarkState]] | None = run_stoppable(
                cfg.request_timeout_seconds, _reread_page, manifest.model_dump_json(),
                str(row.get("source") or ""), jobs.ctx.files.get(digest), copy_id, page, tmp,
                memory_mb=cfg.worker_memory_mb)
        return states

    n = st.settle_rows(manifest, sitting, [
        {"copy": a.copy_id, "question": str(a.question), "answer": a.answer,
         "source": a.source} for a in body.items], reread)
    st.save(repo, paper, sitting)
    return {"settled": n, "review": st.review_rows(st.marking(manifest, sitting), sitting)}


@router.put("/{paper_id}/key-fixes")
def put_key_fixes(paper_id: str, body: KeyFixesIn, repo: Repo, user: User) -> dict[str, Any]:
    """Replace the paper's key corrections; every copy is re-marked with them."""
    paper = _paper(repo, user, paper_id)
    manifest = st.exam_manifest(repo, paper)
    sitting = st.load(repo, paper, manifest)
    sitting.fixes = list(body.fixes)
    report = st.marking(manifest, sitting)  # refuses a fix naming no option before saving
    st.save(repo, paper, sitting)
    return {"fixes_applied": list(report.fixes_applied), "problems": list(report.problems)}


@router.get("/{paper_id}/results", response_class=Response,
            responses={200: {"content": {"application/json": {}, "text/csv": {}}}})
def results(
    paper_id: str, repo: Repo, user: User,
    format: Annotated[Literal["json", "csv"], Query()] = "json",  # noqa: A002
    table: Annotated[Literal["results", "responses", "canvas", "moodle"], Query()] = "results",
) -> Response:
    """Marks of every copy (JSON), or a CSV: results, long-form responses, or the Canvas or
    Moodle gradebook import."""
    from quizgen.results import tables

    paper = _paper(repo, user, paper_id)
    manifest = st.exam_manifest(repo, paper)
    report = st.marking(manifest, st.load(repo, paper, manifest))
    if format == "json":
        return Response(json.dumps(report.to_dict(), ensure_ascii=False),
                        media_type="application/json")
    text = {"results": lambda: tables.results_csv(report),
            "responses": lambda: tables.responses_csv(report),
            "canvas": lambda: tables.canvas_gradebook_csv(report, manifest.title),
            "moodle": lambda: tables.moodle_gradebook_csv(report, manifest.title)}[table]()
    return Response(text, media_type="text/csv; charset=utf-8",
                    headers={"Content-Disposition": f'attachment; filename="{table}.csv"'})


def _analysis(repo: Repo, paper: DocRec) -> tuple[Any, Any]:
    from quizgen.exam.analysis import analyse
    from quizgen.exam.analysis_input import from_marking

    manifest = st.exam_manifest(repo, paper)
    sitting = st.load(repo, paper, manifest)
    report = st.marking(manifest, sitting)
    if not any(r.status != "absent" for r in report.results):
        raise ValidationError(f"paper {paper.id} has no responses yet: upload scans first")
    return manifest, analyse(from_marking(manifest, report, sitting.responses))


@router.get("/{paper_id}/analysis")
def analysis(paper_id: str, repo: Repo, user: User) -> dict[str, Any]:
    """Item analysis of the sitting (``quizgen-analysis/1``)."""
    _, result = _analysis(repo, _paper(repo, user, paper_id))
    out: dict[str, Any] = result.to_dict()
    return out


@router.post("/{paper_id}/analysis", status_code=201)
def record_analysis(paper_id: str, repo: Repo, user: User) -> dict[str, Any]:
    """Item analysis, stored as the statistics of this paper's items and generators."""
    from quizgen.bank.statistics import Sitting, store_for

    paper = _paper(repo, user, paper_id)
    manifest, result = _analysis(repo, paper)
    owner_rec = repo.get_user(paper.owner_id) if paper.owner_id is not None else None
    owner = svc.Principal.of(owner_rec) if owner_rec is not None else user  # names as built
    adm = store_for(repo).record(
        Sitting(paper_id=manifest.paper_id, title=manifest.title, owner_id=paper.owner_id),
        result, lambda name: svc.statistics_key(repo, owner, name))
    out: dict[str, Any] = result.to_dict()
    out["administration"] = adm
    return out


@router.post("/{paper_id}/result-links", status_code=201)
def create_result_links(paper_id: str, repo: Repo, user: User, cfg: Config,
                        body: ResultLinksIn | None = None) -> dict[str, Any]:
    """One unguessable, expiring link per student: their own marks only, and their feedback
    PDF when ``feedback`` is set. Hand each student their own link."""
    body = body or ResultLinksIn()
    paper = _paper(repo, user, paper_id)
    manifest = st.exam_manifest(repo, paper)
    sitting = st.load(repo, paper, manifest)
    answered = {c.copy_id for c in sitting.responses.copies}
    wanted = body.copies if body.copies is not None else [c.copy_id for c in manifest.copies
                                                           if c.copy_id in answered]
    known = {c.copy_id: c for c in manifest.copies}
    unknown = [c for c in wanted if c not in known]
    if unknown:
        raise ValidationError(f"the paper has no copy {unknown[0]!r}")
    hours = min(body.hours, cfg.student_link_max_hours)
    links = []
    for cid in wanted:
        token = secrets.token_urlsafe(32)
        doc = repo.add_doc(st.RESULT_KIND, paper.owner_id, "", {
            "paper": paper.id, "copy_id": cid, "feedback": body.feedback,
            "show_key": body.show_key, "solutions": body.solutions})
        link = repo.add_link(svc.hash_key(token), doc.id, utcnow() + timedelta(hours=hours))
        links.append({"copy_id": cid, "student_id": known[cid].student_id,
                      "url": f"/v1/public/results/{token}", "token": token,
                      "expires": link.expires.isoformat()})
    return {"links": links}

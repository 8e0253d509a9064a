"""``/v1/papers``: build a paper from a spec (banks read from the database), its files, and
student links.

A paper pins the exact versions of the bank items it used, and keeps every rendered file, so
a paper re-downloaded months later is byte-identical even after its items were edited.
"""

from __future__ import annotations

import secrets
from datetime import timedelta
from typing import Annotated, Any

from fastapi import APIRouter, Body, Response

from quizgen.api.deps import Config, Repo, User
from quizgen.api.jobs_http import Jobs, PreferHeader, answer
from quizgen.api.schemas import JobPublic, PaperPublic, StudentLinkCreate, StudentLinkPublic
from quizgen.bank import service as svc
from quizgen.bank.repository import DocRec, Repository, utcnow
from quizgen.papers.spec import PaperSpec, example_spec
from quizgen.services import papers as pp

router = APIRouter(prefix="/v1/papers", tags=["papers"])
KIND = "paper"


def _public(repo: Repository, doc: DocRec) -> PaperPublic:
    b = doc.body
    names = repo.doc_file_names(doc.id)
    return PaperPublic(id=doc.id, title=str(b["title"]), sets=list(b["sets"]),
                       questions=int(b["questions"]), copies=int(b.get("copies", 0)),
                       files=names, manifest=pp.manifest_of(repo, doc), created=doc.created)


@router.get("/example", response_model=PaperSpec)
def example(_: User) -> PaperSpec:
    """An example spec on the shipped classical-mechanics bank (POST it to /v1/papers)."""
    return example_spec()


@router.post("", response_model=PaperPublic, status_code=201,
             responses={202: {"model": JobPublic, "description": "Building: follow Location"}})
def create_paper(spec: PaperSpec, repo: Repo, user: User, cfg: Config, jobs: Jobs,
                 prefer: PreferHeader = None) -> Any:
    """Assemble and render a paper (a job); 201 with its sets, manifest and file names, or
    202 with the job (``Prefer: respond-async``, or a build longer than the wait).

    With a ``roster`` (inline: a list of ``{id, name, extra}``) or ``copies``, one individual
    paper per student: ``print.pdf`` (``sheets.pdf`` with ``answer_sheets: separate``),
    ``students.csv`` and the exam manifest (``quizgen-exam/1``); the students' papers are
    built in chunks, on every worker, and joined."""
    job = pp.submit_build(repo, user, cfg, jobs, spec)
    return answer(jobs, job, prefer, cfg.job_wait_seconds,
                  lambda done: _public(repo, svc.doc_for_read(
                      repo, user, KIND, str((done.result or {})["paper"]))))


@router.get("/{paper_id}", response_model=PaperPublic)
def get_paper(paper_id: str, repo: Repo, user: User) -> PaperPublic:
    return _public(repo, svc.doc_for_read(repo, user, KIND, paper_id))


@router.get("/{paper_id}/files/{name}", response_class=Response,
            responses={200: {"content": {"application/pdf": {}, "text/html": {}}}})
def paper_file(paper_id: str, name: str, repo: Repo, user: User) -> Response:
    """One rendered file, e.g. ``paper-A.pdf``, ``key-A.pdf``, ``keys.csv``, ``manifest.json``."""
    f = pp.file_of(repo, user, paper_id, name)
    return Response(f.content, media_type=f.media_type,
                    headers={"Content-Disposition": f'inline; filename="{f.name}"'})


@router.post("/{paper_id}/share", response_model=StudentLinkPublic, status_code=201)
def share_paper(paper_id: str, repo: Repo, user: User, cfg: Config,
                body: Annotated[StudentLinkCreate | None, Body()] = None) -> StudentLinkPublic:
    """An unguessable, expiring link serving the question paper only (no key, no answers).

    The body is optional: without one the link gets the default validity."""
    body = body or StudentLinkCreate()
    doc = svc.doc_for_owner(repo, user, KIND, paper_id)
    token = secrets.token_urlsafe(32)
    hours = min(body.hours, cfg.student_link_max_hours)
    link = repo.add_link(svc.hash_key(token), doc.id, utcnow() + timedelta(hours=hours))
    return StudentLinkPublic(url=f"/v1/public/papers/{token}", token=token, expires=link.expires)


@router.delete("/{paper_id}/share/{token}", status_code=204)
def revoke_share(paper_id: str, token: str, repo: Repo, user: User) -> Response:
    """Revoke a student link (its owner or an admin): the link answers 404 from then on."""
    pp.revoke(repo, user, paper_id, svc.hash_key(token))
    return Response(status_code=204)

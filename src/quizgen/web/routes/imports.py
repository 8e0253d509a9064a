"""Import pages: upload a file, see the report — imported, skipped with reasons, warnings —
and only then commit it to a bank (or discard it)."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, File, Form, Request, UploadFile
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from starlette.concurrency import run_in_threadpool

from quizgen import markup
from quizgen.bank import service as svc
from quizgen.errors import QuizgenError
from quizgen.services import exports as ex
from quizgen.services import imports as imp
from quizgen.web.pages import PageUser, render, repo_of
from quizgen.web.routes.jobs import follow, jobs_of

router = APIRouter(include_in_schema=False)
PREVIEW_ITEMS = 100


def _writable(repo: Any, user: svc.Principal) -> list[Any]:
    out = []
    for b in repo.list_banks(user.reader):
        try:
            svc.bank_for_write(repo, user, b.name)
        except QuizgenError:
            continue
        out.append(b)
    return out


def _page(request: Request, user: svc.Principal, *, chosen: str = "gift", bank: str = "",
          error: str = "", status_code: int = 200) -> Response:
    return render(request, "imports.html.j2", status_code=status_code,
                  formats=ex.import_formats(), chosen=chosen, bank=bank, error=error,
                  banks=_writable(repo_of(request), user))


@router.get("/imports", response_class=HTMLResponse)
def import_form(request: Request, user: PageUser) -> Response:
    return _page(request, user)


@router.post("/imports", response_class=HTMLResponse)
async def upload(request: Request, user: PageUser,
                 file: Annotated[UploadFile, File()],
                 format: Annotated[str, Form(max_length=50)],  # noqa: A002
                 bank: Annotated[str, Form(max_length=200)] = "") -> Response:
    """Read the file (nothing stored yet) and show its report."""
    cfg = request.app.state.settings
    data = await file.read(cfg.max_upload_bytes + 1)
    if not bank:
        return await run_in_threadpool(_page, request, user, chosen=format,
                                       error="choose the bank to import into",
                                       status_code=422)
    try:
        doc, report = await run_in_threadpool(imp.draft, repo_of(request), user, cfg, format,
                                              bank, data, imp.upload_name(file.filename))
    except QuizgenError as exc:
        return await run_in_threadpool(_page, request, user, chosen=format, bank=bank,
                                       error=str(exc), status_code=422)
    preview = [{"id": it.id, "type": it.type, "stem": markup.to_plain(it.stem)[:200]}
               for it in report.items[:PREVIEW_ITEMS]]
    return render(request, "import_report.html.j2", draft=doc, report=report,
                  preview=preview, bank=bank)


@router.post("/imports/drafts/{draft_id}/commit")
def commit(request: Request, draft_id: str, user: PageUser) -> Response:
    cfg = request.app.state.settings
    job = imp.commit_draft(repo_of(request), user, cfg, jobs_of(request), draft_id)
    return follow(request, job, cfg.job_wait_seconds)


@router.post("/imports/drafts/{draft_id}/discard")
def discard(request: Request, draft_id: str, user: PageUser) -> Response:
    imp.discard_draft(repo_of(request), user, draft_id)
    return RedirectResponse("/imports", status_code=303)


@router.get("/imports/{import_id}", response_class=HTMLResponse)
def import_page(request: Request, import_id: str, user: PageUser) -> Response:
    doc = imp.import_doc(repo_of(request), user, import_id)
    return render(request, "import_done.html.j2", done=doc)

"""Export pages: choose what and a format with the capability table beside it, see the loss
warnings of the written file, then download it."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Form, Request
from fastapi.responses import HTMLResponse, Response

from quizgen.bank import service as svc
from quizgen.errors import QuizgenError
from quizgen.exporters.base import ExportOptions
from quizgen.services import exports as ex
from quizgen.services import papers as pp
from quizgen.web.pages import PageUser, render, repo_of
from quizgen.web.routes.jobs import follow, jobs_of

router = APIRouter(include_in_schema=False)

#: capability columns, in the order the README's table has them
CAPABILITIES = (("types", "types"), ("partial_credit", "partial credit"),
                ("negative_marks", "negative marks"), ("feedback", "feedback"),
                ("option_feedback", "option feedback"), ("units", "units"),
                ("tolerance", "tolerance"), ("math", "math"), ("figures", "figures"),
                ("metadata", "metadata"), ("categories", "categories"),
                ("shuffle_control", "shuffle control"), ("container", "container"))


def _page(request: Request, user: svc.Principal, *, chosen: str = "moodle-xml",
          source: str = "bank", bank: str = "", paper: str = "", error: str = "",
          status_code: int = 200) -> Response:
    repo = repo_of(request)
    return render(request, "exports.html.j2", status_code=status_code,
                  formats=ex.export_formats(), capabilities=CAPABILITIES, chosen=chosen,
                  source=source, bank=bank, paper=paper, error=error,
                  banks=repo.list_banks(user.reader),
                  papers=[pp.public_summary(d) for d in pp.saved(repo, user)])


@router.get("/exports", response_class=HTMLResponse)
def export_form(request: Request, user: PageUser, format: str = "moodle-xml",  # noqa: A002
                bank: str = "", paper: str = "") -> Response:
    return _page(request, user, chosen=format, bank=bank, paper=paper,
                 source="paper" if paper else "bank")


@router.post("/exports", response_class=HTMLResponse)
def create(request: Request, user: PageUser,
           format: Annotated[str, Form(max_length=50)],  # noqa: A002
           source: Annotated[str, Form()] = "bank", bank: Annotated[str, Form()] = "",
           paper: Annotated[str, Form()] = "",
           strict: Annotated[bool, Form()] = False) -> Response:
    """Write the file (kept with its warnings) and show the warnings before the download."""
    cfg = request.app.state.settings
    try:
        job = ex.submit_export(
            repo_of(request), user, jobs_of(request), format, ExportOptions(strict=strict),
            bank=(bank or None) if source == "bank" else None,
            paper=(paper or None) if source == "paper" else None)
    except QuizgenError as exc:
        if source == "bank" and not bank or source == "paper" and not paper:
            message = f"choose a {source} to export"
        else:
            message = str(exc)
        return _page(request, user, chosen=format, source=source, bank=bank, paper=paper,
                     error=message, status_code=422)
    return follow(request, job, cfg.job_wait_seconds)


@router.get("/exports/{export_id}", response_class=HTMLResponse)
def export_page(request: Request, export_id: str, user: PageUser) -> Response:
    doc = ex.export_doc(repo_of(request), user, export_id)
    fmt = next((r for r in ex.export_formats() if r.name == doc.body["format"]), None)
    return render(request, "export.html.j2", export=doc, fmt=fmt, capabilities=CAPABILITIES)


@router.get("/exports/{export_id}/file")
def export_file(request: Request, export_id: str, user: PageUser) -> Response:
    f = ex.export_file(repo_of(request), user, export_id)
    return Response(f.content, media_type=f.media_type,
                    headers={"Content-Disposition": f'attachment; filename="{f.name}"'})



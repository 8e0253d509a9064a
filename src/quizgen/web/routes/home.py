"""The start page: the banks the signed-in user can see."""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse, Response

from quizgen.bank import service as svc
from quizgen.web.pages import PageUser, render

router = APIRouter(include_in_schema=False)


@router.get("/", response_class=HTMLResponse)
def home(request: Request, user: PageUser) -> Response:
    repo = request.app.state.repo
    return render(request, "home.html.j2", banks=svc.bank_summaries(repo, user))

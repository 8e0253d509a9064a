"""The start page: the banks the signed-in user can see."""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse, Response

from quizgen.web.pages import PageUser, render
from quizgen.web.routes.banks import linked_banks

router = APIRouter(include_in_schema=False)


@router.get("/", response_class=HTMLResponse)
def home(request: Request, user: PageUser) -> Response:
    repo = request.app.state.repo
    return render(request, "home.html.j2", banks=linked_banks(repo, user))

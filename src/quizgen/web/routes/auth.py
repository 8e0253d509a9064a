"""Sign-in and sign-out: with an API key, or a user name and password (``quizgen user
password``). Attempts are rate limited per client address."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Form, Request
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from starlette.concurrency import run_in_threadpool

from quizgen.api.limits import TokenBucket
from quizgen.bank import service as svc
from quizgen.bank.repository import Repository
from quizgen.errors import AuthError
from quizgen.web.pages import PageCaller, codec, render, safe_next
from quizgen.web.session import COOKIE, SessionData, password_fingerprint

router = APIRouter(include_in_schema=False)


@router.get("/signin", response_class=HTMLResponse)
def signin_page(request: Request, caller: PageCaller, next: str = "/") -> Response:  # noqa: A002
    return render(request, "signin.html.j2", next=safe_next(next), error="", username="")


@router.post("/signin", response_class=HTMLResponse)
async def signin(
    request: Request,
    key: Annotated[str, Form(max_length=200)] = "",
    username: Annotated[str, Form(max_length=100)] = "",
    password: Annotated[str, Form(max_length=1000)] = "",
    next: Annotated[str, Form(max_length=2000)] = "/",  # noqa: A002
) -> Response:
    bucket: TokenBucket = request.app.state.signin_bucket
    bucket.take("signin:" + (request.client.host if request.client else "?"))
    repo: Repository = request.app.state.repo
    key, username = key.strip(), username.strip()
    try:
        data = await run_in_threadpool(_check, repo, key, username, password)
    except AuthError as exc:
        return await run_in_threadpool(
            render, request, "signin.html.j2", status_code=401, next=safe_next(next),
            error=str(exc.message), username=username)
    return _signed_in(request, data, safe_next(next))


def _check(repo: Repository, key: str, username: str, password: str) -> SessionData:
    if key:
        principal = svc.authenticate(repo, key)
        assert principal.user_id is not None
        return SessionData(principal.user_id, key_hash=svc.hash_key(key))
    if username and password:
        principal, stored = svc.authenticate_password(repo, username, password)
        assert principal.user_id is not None
        return SessionData(principal.user_id, password=password_fingerprint(stored))
    raise AuthError("enter an API key, or your user name and password")


def _signed_in(request: Request, data: SessionData, target: str) -> Response:
    response = RedirectResponse(target, status_code=303)
    c = codec(request)
    response.set_cookie(COOKIE, c.dumps(data), max_age=c.max_age, path="/", httponly=True,
                        samesite="lax", secure=request.app.state.settings.session_cookie_secure)
    return response


@router.post("/signout")
def signout(request: Request) -> Response:
    response = RedirectResponse("/signin", status_code=303)
    response.delete_cookie(COOKIE, path="/", httponly=True, samesite="lax")
    return response

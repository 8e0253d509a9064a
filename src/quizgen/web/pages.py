"""What every page route uses: the signed-in caller, and rendering a template.

``PageCaller`` is the caller (anonymous without a session); ``PageUser`` a signed-in user
(otherwise the browser is sent to the sign-in page and back). Both are the API's
:class:`~quizgen.bank.service.Principal`, so pages and routes apply the same access rules
through the same service functions.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Annotated, Any
from urllib.parse import quote

import jinja2
from fastapi import Depends, Request
from fastapi.responses import HTMLResponse
from markupsafe import Markup

from quizgen.bank.repository import Repository
from quizgen.bank.service import Principal
from quizgen.errors import AuthError
from quizgen.paths import templates_dir
from quizgen.settings import Settings
from quizgen.web.security import csp_nonce, csrf_token
from quizgen.web.session import COOKIE, SessionCodec, principal_of

CALLER_KEY = "quizgen.web_caller"


class SignInRequired(AuthError):
    """A page that needs a signed-in user was asked for without one."""


def repo_of(request: Request) -> Repository:
    """The app's store (the same one the API uses)."""
    repo: Repository = request.app.state.repo
    return repo


def settings_of(request: Request) -> Settings:
    cfg: Settings = request.app.state.settings
    return cfg


def codec(request: Request) -> SessionCodec:
    c: SessionCodec = request.app.state.web_sessions
    return c


def page_caller(request: Request) -> Principal:
    """The session's user, or anonymous; computed once per request."""
    cached = request.scope.get(CALLER_KEY)
    if isinstance(cached, Principal):
        return cached
    p = principal_of(repo_of(request), codec(request).loads(request.cookies.get(COOKIE)))
    request.scope[CALLER_KEY] = p
    return p


def page_user(caller: Annotated[Principal, Depends(page_caller)]) -> Principal:
    if caller.anonymous:
        raise SignInRequired("sign in to see this page")
    return caller


PageCaller = Annotated[Principal, Depends(page_caller)]
PageUser = Annotated[Principal, Depends(page_user)]


def sign_in_url(next_path: str) -> str:
    return "/signin?next=" + quote(next_path, safe="/")


def safe_next(value: str | None) -> str:
    """A local path to go back to after signing in (never another site)."""
    if not value or not value.startswith("/") or value.startswith("//") or "\\" in value:
        return "/"
    return value


@lru_cache(maxsize=1)
def environment() -> jinja2.Environment:
    """Autoescaped, strict templates under ``templates/web/``."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_dir() / "web")),
        autoescape=True,
        trim_blocks=True,
        lstrip_blocks=True,
        undefined=jinja2.StrictUndefined,
    )
    env.filters["urlpath"] = lambda s: quote(str(s), safe=":/")  # bank names, item refs
    return env


def render(request: Request, template: str, status_code: int = 200,
           headers: dict[str, str] | None = None, **context: Any) -> HTMLResponse:
    """A page: the template with the caller, the CSRF token and the CSP nonce in context."""
    caller = request.scope.get(CALLER_KEY)
    if not isinstance(caller, Principal):
        caller = page_caller(request)
    token = csrf_token(request.scope)
    base = {
        "request": request,
        "user": caller,
        "csrf_token": token,
        "csrf_field": Markup('<input type="hidden" name="csrftoken" value="{}">').format(token),
        "nonce": csp_nonce(request.scope),
        "path": request.url.path,
        "partial": request.headers.get("hx-request") == "true",
    }
    html = environment().get_template(template).render(**base, **context)
    return HTMLResponse(html, status_code=status_code, headers=headers)

"""The instructor's web app: server-rendered pages (jinja2 + htmx) on the API's service layer.

:func:`install` mounts the pages at ``/`` beside the API (``/v1``, ``/docs``): the static
files (htmx with its licence, the style sheet), the page routes, HTML error pages, the
CSRF check on every form and the Content-Security-Policy on every page.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from fastapi import FastAPI
from fastapi.staticfiles import StaticFiles

from quizgen.api.limits import TokenBucket
from quizgen.settings import Settings
from quizgen.web.security import (
    API_PATHS,
    CSRF_COOKIE,
    CSRF_HEADER,
    FormCSRFMiddleware,
    PageSecurityMiddleware,
)
from quizgen.web.session import SessionCodec, load_secret

STATIC_DIR = Path(__file__).resolve().parent / "static"
#: page route modules, in the order their routes are matched
PAGE_MODULES = ["auth", "home", "items", "banks", "generators", "papers", "exports", "imports",
                "jobs"]


def install(app: FastAPI, settings: Settings) -> None:
    """Add the pages to ``app``; call before the API's outer middleware is added."""
    secret = load_secret(settings)
    app.state.web_sessions = SessionCodec(secret, settings.session_hours * 3600)
    app.state.signin_bucket = TokenBucket(settings.signin_per_minute,
                                          max(1, settings.signin_per_minute))
    app.mount("/static", StaticFiles(directory=str(STATIC_DIR)), name="web-static")
    for name in PAGE_MODULES:
        module = importlib.import_module(f"quizgen.web.routes.{name}")
        app.include_router(module.router)
    from quizgen.web.errors import install_error_pages

    install_error_pages(app)
    app.add_middleware(FormCSRFMiddleware, secret=secret, exempt_urls=[API_PATHS],
                       cookie_name=CSRF_COOKIE, header_name=CSRF_HEADER,
                       cookie_secure=settings.session_cookie_secure, cookie_samesite="strict")
    app.add_middleware(PageSecurityMiddleware)

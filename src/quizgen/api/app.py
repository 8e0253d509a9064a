"""The FastAPI application factory.

``create_app(settings, repo)``: with no arguments it reads the settings from the environment,
upgrades nothing (``quizgen serve`` does that first) and opens the configured database.
"""

from __future__ import annotations

import gc
import importlib
from typing import Any

from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware
from starlette.types import Receive, Scope, Send

from quizgen import __version__
from quizgen.api import errors
from quizgen.api.deps import KeyCache
from quizgen.api.docs import install_docs
from quizgen.api.fastpath import PATH, FastSearchMiddleware
from quizgen.api.guard import RequestGuardMiddleware
from quizgen.api.limits import BodyLimitMiddleware, TokenBucket
from quizgen.bank.repository import Repository
from quizgen.settings import Settings, get_settings

ROUTE_MODULES = ("health", "banks", "items", "generators", "papers", "results", "exports",
                 "imports", "jobs", "public")

DESCRIPTION = """\
Question banks, parametric generators, exam papers and LMS exports.

Authenticate with an API key: `Authorization: Bearer <key>` (`quizgen user create NAME`).
Without a key only `/healthz`, the docs, public banks and their items and student links answer.
Errors are RFC 9457 problem details (`application/problem+json`).
"""


class QuizgenAPI(FastAPI):
    """FastAPI with the item-search fast path in front of the whole middleware stack."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.fast_search = FastSearchMiddleware(self._full_stack)

    async def _full_stack(self, scope: Scope, receive: Receive, send: Send) -> None:
        await super().__call__(scope, receive, send)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http" and scope["path"] == PATH:
            scope["app"] = self
            await self.fast_search(scope, receive, send)
        else:
            await super().__call__(scope, receive, send)


def create_app(settings: Settings | None = None, repo: Repository | None = None) -> FastAPI:
    settings = settings or get_settings()
    served = repo is None  # uvicorn's factory call; tests pass their own repository
    if repo is None:
        from quizgen.api.limits import contain_temp_files
        from quizgen.bank.sql import SqlRepository

        contain_temp_files(settings)

        repo = SqlRepository.from_url(settings.effective_database_url())
    app = QuizgenAPI(title="quizgen", version=__version__, description=DESCRIPTION,
                  docs_url=None, redoc_url=None, openapi_url="/openapi.json")
    app.state.settings = settings
    app.state.repo = repo
    app.state.bucket = TokenBucket(settings.rate_limit_per_minute, settings.rate_limit_burst)
    app.state.key_cache = KeyCache()
    from quizgen.jobs.service import JobService

    app.state.jobs = JobService.for_repo(settings, repo)
    errors.install(app)
    install_docs(app)
    for name in ROUTE_MODULES:
        module = importlib.import_module(f"quizgen.api.routes.{name}")
        app.include_router(module.router)
    from quizgen.web import install as install_pages

    install_pages(app, settings)  # inside the outer middleware: same limits as the API
    if settings.cors_origins:
        cors: dict[str, Any] = {"allow_origins": settings.cors_origins, "allow_methods": ["*"],
                                "allow_headers": ["Authorization", "Content-Type"]}
        app.add_middleware(CORSMiddleware, **cors)
        app.fast_search.use_cors(**cors)  # browsers' searches stay on the fast path
    app.add_middleware(RequestGuardMiddleware, idle=settings.body_idle_timeout_seconds,
                       total=settings.body_timeout_seconds)
    app.add_middleware(BodyLimitMiddleware, max_bytes=settings.max_body_bytes)
    _warm_registries()
    if served:
        # Everything loaded so far (sympy, the registries, the app) lives as long as the
        # server: keeping it out of the collector's generations takes the full collections
        # off the request path (tens of milliseconds each with sympy loaded).
        gc.collect()
        gc.freeze()
    return app


def _warm_registries() -> None:
    """Load the generator and format registries before serving: their lazy first load is not
    thread-safe (concurrent first requests could see a half-filled registry)."""
    from quizgen.exporters.registry import exporter_names
    from quizgen.generators.registry import list_generators
    from quizgen.importers.registry import importer_names

    list_generators()
    exporter_names()
    importer_names()

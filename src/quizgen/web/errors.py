"""Errors on pages: the API's own translation (status, title, detail), shown as a page.

Each exception handler the API installed is wrapped: outside the API's paths the problem
document it produced becomes an HTML page with the same status, so a page and a route can
never disagree about what an error means (another instructor's private bank is the same
404 in both). A page that needs a signed-in user sends the browser to the sign-in page.
Only a client that asks for HTML (``Accept: text/html``, as browsers and htmx do) gets a page:
any other client keeps the problem document, also at paths outside ``/v1``.
"""

from __future__ import annotations

import json
from collections.abc import Awaitable, Callable
from typing import Any

from fastapi import FastAPI, Request
from fastapi.responses import RedirectResponse
from starlette.concurrency import run_in_threadpool
from starlette.responses import Response

from quizgen.web.pages import render, sign_in_url
from quizgen.web.security import is_page

Handler = Callable[[Request, Exception], Awaitable[Response]]


def install_error_pages(app: FastAPI) -> None:
    for exc_class, handler in list(app.exception_handlers.items()):
        app.exception_handlers[exc_class] = _as_page(handler)


def _as_page(handler: Any) -> Handler:
    async def page_or_problem(request: Request, exc: Exception) -> Response:
        response: Response = await handler(request, exc)
        if not is_page(request.url.path) or "text/html" not in request.headers.get("accept", ""):
            return response
        try:
            problem = json.loads(bytes(response.body))
        except ValueError:
            problem = {}
        status = response.status_code
        if status == 401:
            if request.method == "GET":
                return RedirectResponse(sign_in_url(str(request.url.path) + (
                    "?" + request.url.query if request.url.query else "")), status_code=303)
            return RedirectResponse(sign_in_url("/"), status_code=303)
        return await run_in_threadpool(
            render, request, "error.html.j2", status_code=status,
            title=str(problem.get("title", "Error")), detail=str(problem.get("detail", "")),
            status=status, headers={k: v for k, v in response.headers.items()
                                    if k.lower() == "retry-after"})

    return page_or_problem

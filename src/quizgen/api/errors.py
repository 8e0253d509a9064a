"""RFC 9457 problem details for every error; no stack trace ever reaches a client.

``type`` is stable per error class: ``https://quizgen.invalid/problems/<code>`` where ``code``
is the :class:`~quizgen.errors.QuizgenError` subclass's ``code`` (``not-found``,
``validation-error``, ``limit-exceeded``, …). Invalid bodies are 422 with each field's path.
"""

from __future__ import annotations

import logging
from typing import Any

import pydantic
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from sqlalchemy.exc import DataError, OperationalError, SQLAlchemyError
from starlette.exceptions import HTTPException as StarletteHTTPException

from quizgen.errors import AmbiguousName, QuizgenError

PROBLEM_BASE = "https://quizgen.invalid/problems/"
MEDIA_TYPE = "application/problem+json"
log = logging.getLogger("quizgen.api")

_HTTP_CODES = {
    400: "bad-request", 401: "unauthorized", 403: "forbidden", 404: "not-found",
    405: "method-not-allowed", 406: "not-acceptable", 409: "conflict", 413: "limit-exceeded",
    415: "unsupported-media-type", 422: "validation-error", 429: "rate-limited",
    503: "unavailable", 504: "timeout",
}
_TITLES = {
    "not-found": "Not found", "unauthorized": "Authentication required",
    "forbidden": "Forbidden", "validation-error": "Invalid request",
    "conflict": "Conflict", "limit-exceeded": "Limit exceeded", "rate-limited": "Too many requests",
    "internal-error": "Internal server error", "timeout": "Timed out",
}


def problem_body(status: int, code: str, detail: str, **extra: Any) -> dict[str, Any]:
    """The RFC 9457 document (also stored as a failed job's ``error``)."""
    return {
        "type": PROBLEM_BASE + code,
        "title": _TITLES.get(code, code.replace("-", " ").capitalize()),
        "status": status,
        "detail": detail,
        **extra,
    }


def problem(status: int, code: str, detail: str, **extra: Any) -> JSONResponse:
    body = problem_body(status, code, detail, **extra)
    headers = {"WWW-Authenticate": "Bearer"} if status == 401 else None
    if code == "rate-limited":
        headers = {"Retry-After": str(int(extra.get("retry_after", 1)))}
    return JSONResponse(body, status_code=status, media_type=MEDIA_TYPE, headers=headers)


def _field_errors(errors: Any) -> list[dict[str, Any]]:
    out = []
    for err in errors:
        loc = [str(p) for p in err.get("loc", ())]
        out.append({"field": ".".join(loc), "loc": loc, "message": str(err.get("msg", ""))})
    return out[:50]


def quizgen_problem_body(exc: QuizgenError) -> dict[str, Any]:
    extra: dict[str, Any] = {}
    if exc.problems:
        extra["problems"] = [
            {"message": p.message, "file": p.location.file, "line": p.location.line,
             "severity": p.severity}
            for p in exc.problems[:200]
        ]
    if isinstance(exc, AmbiguousName):
        extra["candidates"] = exc.candidates
    status = exc.http_status if 400 <= exc.http_status < 600 else 400
    return problem_body(status, exc.code, exc.message, **extra)


def quizgen_problem(exc: QuizgenError) -> JSONResponse:
    body = quizgen_problem_body(exc)
    if body["status"] >= 500 and exc.code != "timeout":
        log.warning("server-side error %s: %s", exc.code, exc.message)
    extra = {k: v for k, v in body.items() if k not in ("type", "title", "status", "detail")}
    return problem(body["status"], exc.code, exc.message, **extra)


def install(app: FastAPI) -> None:
    @app.exception_handler(QuizgenError)
    async def _quizgen(_: Request, exc: QuizgenError) -> JSONResponse:
        return quizgen_problem(exc)

    @app.exception_handler(RequestValidationError)
    async def _invalid(_: Request, exc: RequestValidationError) -> JSONResponse:
        return problem(422, "validation-error", "the request is not valid",
                       errors=_field_errors(exc.errors()))

    @app.exception_handler(pydantic.ValidationError)
    async def _invalid_model(_: Request, exc: pydantic.ValidationError) -> JSONResponse:
        errs = [{**e, "loc": ("body", *e.get("loc", ()))} for e in exc.errors()]
        return problem(422, "validation-error", "the request is not valid",
                       errors=_field_errors(errs))

    @app.exception_handler(StarletteHTTPException)
    async def _http(_: Request, exc: StarletteHTTPException) -> JSONResponse:
        code = _HTTP_CODES.get(exc.status_code, "http-error")
        return problem(exc.status_code, code, str(exc.detail))

    @app.exception_handler(DataError)
    async def _bad_data(_: Request, exc: DataError) -> JSONResponse:
        return problem(422, "validation-error",
                       "a value cannot be stored (NUL character, or too long)")

    @app.exception_handler(RecursionError)
    async def _too_deep(_: Request, exc: RecursionError) -> JSONResponse:
        return problem(422, "validation-error", "the request is nested too deeply")

    @app.exception_handler(OperationalError)
    async def _db_down(_: Request, exc: OperationalError) -> JSONResponse:
        log.error("database error: %s", exc.__class__.__name__)
        return problem(503, "storage-error", "the database is unavailable; try again")

    @app.exception_handler(SQLAlchemyError)
    async def _db(_: Request, exc: SQLAlchemyError) -> JSONResponse:
        log.error("database error: %s", exc.__class__.__name__)
        return problem(503, "storage-error", "the database could not complete the request")

    @app.exception_handler(Exception)
    async def _any(_: Request, exc: Exception) -> JSONResponse:
        log.exception("unhandled error")
        return problem(500, "internal-error", "an internal error occurred; it has been logged")

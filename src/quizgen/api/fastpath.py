"""A fast path for the hottest route, ``GET /v1/items`` (item search).

FastAPI's per-request work for that route (routing through every router, solving nine query
parameters and two dependencies) cost about twice the query itself (``benchmarks/api.py``).
This pure ASGI middleware answers the *plain* requests — well-formed query strings within the
declared limits, a ``Bearer`` key or none — with the route's functions
(:func:`~quizgen.api.deps.resolve_principal`; ``repo.search_json``, which renders the
documents the route's ``repo.search`` + ``page_response`` do) and the same problem responses. Anything else (unknown or repeated parameters, blank values, ``type``/
``bloom`` filters, odd headers) goes to the FastAPI route unchanged, before any side effect,
so validation errors (422) and the OpenAPI schema stay FastAPI's.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import logging
import re
from typing import Any
from urllib.parse import parse_qsl

from sqlalchemy.exc import DataError, OperationalError, SQLAlchemyError
from starlette.middleware.cors import CORSMiddleware
from starlette.responses import Response
from starlette.types import ASGIApp, Receive, Scope, Send

from quizgen.api.deps import resolve_principal
from quizgen.api.errors import problem, quizgen_problem
from quizgen.api.routes._render import json_page_response
from quizgen.bank import service as svc
from quizgen.bank.repository import MAX_PAGE, ItemQuery
from quizgen.errors import QuizgenError

PATH = "/v1/items"
_ARGS = "quizgen.fast_search"  # the parsed request, in the ASGI scope
log = logging.getLogger("quizgen.api")
# The route's Query() limits: value length per parameter (tag: up to 20 values, each short).
_MAX_LEN = {"q": 500, "bank": 200, "topic": 300, "tag": 20, "cursor": 100}
_INT = re.compile(r"[1-9][0-9]{0,3}")
_TOKEN = re.compile(r"[!-~]{1,200}")  # printable ASCII, no spaces
_READERS = concurrent.futures.ThreadPoolExecutor(max_workers=4, thread_name_prefix="quizgen-search")


def _parse(query: bytes) -> dict[str, Any] | None:
    """The search arguments, or None when FastAPI should handle (and validate) the request."""
    args: dict[str, Any] = {"q": "", "bank": None, "topic": "", "tags": [], "limit": 20,
                            "cursor": None, "difficulty": None}
    seen: set[str] = set()
    for name, value in parse_qsl(query.decode("latin-1"), keep_blank_values=True):
        if not value or name not in _MAX_LEN and name not in ("limit", "difficulty"):
            return None
        if name == "tag":
            if len(args["tags"]) >= 20 or len(value) > _MAX_LEN["tag"]:
                return None
            args["tags"].append(value)
            continue
        if name in seen:
            return None
        seen.add(name)
        if name in ("limit", "difficulty"):
            if not _INT.fullmatch(value):
                return None
            n = int(value)
            if n > (MAX_PAGE if name == "limit" else 5):
                return None
            args[name] = n
        elif len(value) > _MAX_LEN[name]:
            return None
        else:
            args[name] = value
    return args


# Headers that need the full middleware stack: body limits (a GET body). An Origin header
# (every browser request) stays here: the same CORS middleware wraps the fast answer.
_STACK_HEADERS = frozenset((b"content-length", b"transfer-encoding"))


def _bearer(scope: Scope) -> tuple[bool, str | None] | None:
    """(has an Origin header, key) from the headers: no Authorization header → key None; a
    plain ``Bearer <key>`` → the key; anything else, or a header in ``_STACK_HEADERS``
    → None (FastAPI decides)."""
    key: str | None = None
    origin = False
    for name, value in scope.get("headers", ()):
        if name in _STACK_HEADERS:
            return None
        if name == b"origin":
            origin = True
        if name == b"authorization":
            if key is not None:
                return None
            scheme, _, token = value.decode("latin-1").partition(" ")
            if scheme.lower() != "bearer" or not _TOKEN.fullmatch(token):
                return None
            key = token
    return origin, key


class FastSearchMiddleware:
    """Serve plain ``GET /v1/items`` searches without FastAPI's routing and validation.

    It wraps the whole application (see :class:`quizgen.api.app.QuizgenAPI`), so the requests
    it answers skip every middleware too: those that need the body limits carry a header that
    sends them down the full stack, and a request with an ``Origin`` goes through the same
    CORS middleware the stack has (:meth:`use_cors`), around the fast answer.
    """

    def __init__(self, app: ASGIApp) -> None:
        self.app = app
        self._cors: ASGIApp | None = None

    def use_cors(self, **options: Any) -> None:
        """The options the application's ``CORSMiddleware`` was given."""
        self._cors = CORSMiddleware(self._answer, **options)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if (scope["type"] != "http" or scope["path"] != PATH or scope["method"] != "GET"
                or scope.get("root_path")):
            await self.app(scope, receive, send)
            return
        args = _parse(scope.get("query_string", b""))
        auth = _bearer(scope) if args is not None else None
        if args is None or auth is None:
            await self.app(scope, receive, send)
            return
        scope[_ARGS] = (args, auth[1])
        if auth[0] and self._cors is not None:
            await self._cors(scope, receive, send)
        else:
            await self._answer(scope, receive, send)

    async def _answer(self, scope: Scope, receive: Receive, send: Send) -> None:
        args, key = scope[_ARGS]
        response = await self._search(scope, args, key)
        await response(scope, receive, send)

    @staticmethod
    async def _search(scope: Scope, args: dict[str, Any], key: str | None) -> Response:
        state = scope["app"].state
        client = scope.get("client")
        try:
            caller = await resolve_principal(state, key, False, client[0] if client else "?")
            repo = state.repo

            def run() -> Response:
                bank_id = svc.bank_for_read(repo, caller, args["bank"]).id \
                    if args["bank"] else None
                page = repo.search_json(ItemQuery(
                    reader=caller.reader, bank_id=bank_id, q=args["q"], topic=args["topic"],
                    tags=tuple(args["tags"]), type="", difficulty=args["difficulty"], bloom="",
                    limit=args["limit"], cursor=args["cursor"],
                ))
                return json_page_response(page)

            if args["q"] or not repo.local_reads:  # a text search may scan many rows
                # A few dedicated threads, first come first served: twenty concurrent
                # queries on a 2-core machine only queue inside the database instead.
                return await asyncio.get_running_loop().run_in_executor(_READERS, run)
            # Index-driven pages take ~0.1 ms in SQLite: a worker-thread hop costs more than
            # that and, measured with wrk, halves the throughput.
            return run()
        except QuizgenError as exc:  # the same mapping as quizgen.api.errors.install
            return quizgen_problem(exc)
        except DataError:
            return problem(422, "validation-error",
                           "a value cannot be stored (NUL character, or too long)")
        except RecursionError:
            return problem(422, "validation-error", "the request is nested too deeply")
        except OperationalError as exc:
            log.error("database error: %s", exc.__class__.__name__)
            return problem(503, "storage-error", "the database is unavailable; try again")
        except SQLAlchemyError as exc:
            log.error("database error: %s", exc.__class__.__name__)
            return problem(503, "storage-error", "the database could not complete the request")
        except Exception:
            log.exception("unhandled error")
            return problem(500, "internal-error",
                           "an internal error occurred; it has been logged")

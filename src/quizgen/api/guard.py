"""Request bodies: read within a deadline, and JSON text that can be stored.

A client that sends its body slowly would otherwise hold a connection and a request for as
long as it likes: the body must arrive with no pause longer than ``idle`` seconds and in
full within ``total`` seconds, or the request is answered 408 and the connection closed.

JSON may spell a lone UTF-16 surrogate (``"\\ud800"``): Python decodes it into a string that
no database, file or response can encode. JSON bodies are refused with 422 naming the
field before any route sees them (the raw bytes are scanned first; only a body with such an
escape is decoded here).
"""

from __future__ import annotations

import asyncio
import json
import re
import time
from typing import Any

from starlette.types import ASGIApp, Message, Receive, Scope, Send

from quizgen.db import fastjson

_SURROGATE_ESCAPE = re.compile(rb"\\u[dD][89a-fA-F][0-9a-fA-F]{2}")
_LONE = re.compile("[\ud800-\udfff]")


def lone_surrogate_path(value: Any) -> str | None:
    """The path (``options.0.text``) of the first string or key holding a lone surrogate."""
    stack: list[tuple[Any, str]] = [(value, "")]
    while stack:
        v, path = stack.pop()
        if isinstance(v, str):
            if _LONE.search(v):
                return path or "(body)"
        elif isinstance(v, dict):
            for k, x in v.items():
                sub = f"{path}.{k}" if path else str(k)
                if _LONE.search(k):
                    return (path + "." if path else "") + "(a key)"
                stack.append((x, sub))
        elif isinstance(v, list):
            stack.extend((x, f"{path}.{i}" if path else str(i)) for i, x in enumerate(v))
    return None


def _problem(status: int, code: str, title: str, detail: str, **extra: Any) -> bytes:
    return fastjson.dumps({"type": f"https://quizgen.invalid/problems/{code}", "title": title,
                           "status": status, "detail": detail, **extra})


async def _answer(send: Send, status: int, body: bytes, close: bool) -> None:
    headers = [(b"content-type", b"application/problem+json"),
               (b"content-length", str(len(body)).encode())]
    if close:
        headers.append((b"connection", b"close"))
    await send({"type": "http.response.start", "status": status, "headers": headers})
    await send({"type": "http.response.body", "body": body})


class BodyTimeout(Exception):
    """The client did not send its body in time."""


class RequestGuardMiddleware:
    """Body-read deadline for every request; lone-surrogate check of JSON bodies."""

    def __init__(self, app: ASGIApp, idle: float = 10.0, total: float = 60.0) -> None:
        self.app = app
        self.idle = idle
        self.total = total

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["method"] in ("GET", "HEAD", "OPTIONS"):
            await self.app(scope, receive, send)
            return
        deadline = time.monotonic() + self.total
        timed_out = False
        started = False

        async def timed() -> Message:
            nonlocal timed_out
            if timed_out:
                return {"type": "http.disconnect"}
            wait = min(self.idle, deadline - time.monotonic())
            try:
                if wait <= 0:
                    raise TimeoutError
                return await asyncio.wait_for(receive(), wait)
            except TimeoutError:
                timed_out = True
                return {"type": "http.disconnect"}  # the app stops reading; we answer 408

        if _is_json(scope):
            body, messages = await _read_all(timed)
            if timed_out:
                await _answer(send, 408, _slow_body(self.idle, self.total), close=True)
                return
            if body is not None and _SURROGATE_ESCAPE.search(body):
                where = _surrogate_field(body)
                if where is not None:
                    await _answer(send, 422, _problem(
                        422, "validation-error", "Invalid request",
                        f"body.{where} holds a lone UTF-16 surrogate (not a character)",
                        errors=[{"field": f"body.{where}", "loc": ["body", *where.split(".")],
                                 "message": "lone UTF-16 surrogate"}]), close=False)
                    return
            replay = iter(messages)

            async def replayed() -> Message:
                for m in replay:
                    return m
                return await receive()  # only a disconnect can follow a complete body

            await self.app(scope, replayed, send)
            return

        async def guarded(message: Message) -> None:
            nonlocal started
            if timed_out:
                return
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, timed, guarded)
        except Exception:
            if not timed_out:
                raise
        if timed_out and not started:
            await _answer(send, 408, _slow_body(self.idle, self.total), close=True)


def _slow_body(idle: float, total: float) -> bytes:
    return _problem(408, "request-timeout", "Request timeout",
                    f"the request body must arrive within {total:g} s, with no pause over "
                    f"{idle:g} s")


def _is_json(scope: Scope) -> bool:
    for name, value in scope.get("headers", ()):
        if name == b"content-type":
            v = value.split(b";", 1)[0].strip().lower()
            return bool(v == b"application/json" or v.endswith(b"+json"))
    return False


async def _read_all(receive: Receive) -> tuple[bytes | None, list[Message]]:
    """Every message of the body (already size-limited outside); the body, or None on a
    disconnect."""
    messages: list[Message] = []
    chunks: list[bytes] = []
    while True:
        message = await receive()
        messages.append(message)
        if message["type"] != "http.request":
            return None, messages
        chunks.append(message.get("body", b""))
        if not message.get("more_body", False):
            return b"".join(chunks), messages


def _surrogate_field(body: bytes) -> str | None:
    try:
        data = json.loads(body)
    except (ValueError, RecursionError):
        return None  # the route reports the malformed body
    return lone_surrogate_path(data)

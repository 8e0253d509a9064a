"""Request limits: body size (pure ASGI middleware), JSON depth, time boxes, rate limits."""

from __future__ import annotations

import asyncio
import concurrent.futures
import functools
import threading
import time
from collections.abc import Callable
from typing import Any, TypeVar

from starlette.types import ASGIApp, Message, Receive, Scope, Send

from quizgen.db import fastjson
from quizgen.errors import LimitExceeded, QuizgenError

T = TypeVar("T")


class Timeout(QuizgenError):
    code = "timeout"
    http_status = 503


class RateLimited(QuizgenError):
    code = "rate-limited"
    http_status = 429


class BodyLimitMiddleware:
    """Refuse bodies over ``max_bytes`` (by Content-Length, and by counting streamed chunks)."""

    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        for name, value in scope.get("headers", ()):
            if name == b"content-length":
                try:
                    too_big = int(value) > self.max_bytes
                except ValueError:
                    too_big = True
                if too_big:
                    await _refuse(send, self.max_bytes)
                    return
        seen = 0
        exceeded = started = False
        max_bytes = self.max_bytes

        async def limited() -> Message:
            nonlocal seen, exceeded
            if exceeded:
                return {"type": "http.disconnect"}
            message = await receive()
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > max_bytes:
                    exceeded = True  # the app sees a disconnect; we answer 413 below
                    return {"type": "http.disconnect"}
            return message

        async def guarded(message: Message) -> None:
            nonlocal started
            if exceeded:
                return
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, limited, guarded)
        except Exception:
            if not exceeded:
                raise
        if exceeded and not started:
            await _refuse(send, max_bytes)


async def _refuse(send: Send, max_bytes: int) -> None:
    body = fastjson.dumps({
        "type": "https://quizgen.invalid/problems/limit-exceeded", "title": "Limit exceeded",
        "status": 413, "detail": f"request body over {max_bytes} bytes",
    })
    await send({"type": "http.response.start", "status": 413, "headers": [
        (b"content-type", b"application/problem+json"),
        (b"content-length", str(len(body)).encode()),
    ]})
    await send({"type": "http.response.body", "body": body})


def json_depth(value: Any, limit: int) -> int:
    """Nesting depth of decoded JSON, stopping (with ``LimitExceeded``) past ``limit``."""
    stack: list[tuple[Any, int]] = [(value, 1)]
    deepest = 0
    while stack:
        v, d = stack.pop()
        if d > limit:
            raise LimitExceeded(f"JSON nested deeper than {limit} levels")
        deepest = max(deepest, d)
        if isinstance(v, dict):
            stack.extend((x, d + 1) for x in v.values())
        elif isinstance(v, list):
            stack.extend((x, d + 1) for x in v)
    return deepest


_POOL = concurrent.futures.ThreadPoolExecutor(max_workers=4, thread_name_prefix="quizgen-slow")


async def time_boxed_async(seconds: float, fn: Callable[..., T], *args: Any) -> T:
    """:func:`time_boxed` for ``async`` routes: the event loop awaits the worker thread, so
    no request thread sits blocked on it (a sync route holds one for the whole call)."""
    future = asyncio.get_running_loop().run_in_executor(_POOL, functools.partial(fn, *args))
    try:
        return await asyncio.wait_for(future, seconds)
    except TimeoutError:
        raise Timeout(f"the operation took longer than {seconds:g} s") from None


def time_boxed(seconds: float, fn: Callable[..., T], *args: Any, **kwargs: Any) -> T:
    """Run an expensive call in a worker thread; past ``seconds`` answer 503 (it is abandoned)."""
    future = _POOL.submit(fn, *args, **kwargs)
    try:
        return future.result(timeout=seconds)
    except concurrent.futures.TimeoutError:
        future.cancel()
        raise Timeout(f"the operation took longer than {seconds:g} s") from None


class TokenBucket:
    """Per-key token buckets: ``rate`` tokens/second, up to ``burst``; in memory, per process."""

    def __init__(self, per_minute: int, burst: int) -> None:
        self.rate = per_minute / 60.0
        self.burst = float(max(1, burst))
        self._state: dict[str, tuple[float, float]] = {}
        self._lock = threading.Lock()

    def take(self, key: str) -> None:
        if self.rate <= 0:
            return
        now = time.monotonic()
        with self._lock:
            tokens, last = self._state.get(key, (self.burst, now))
            tokens = min(self.burst, tokens + (now - last) * self.rate)
            if tokens < 1.0:
                self._state[key] = (tokens, now)
                raise RateLimited(f"rate limit: wait {(1.0 - tokens) / self.rate:.1f} s")
            self._state[key] = (tokens - 1.0, now)
            if len(self._state) > 100_000:  # forget idle clients
                self._state.clear()

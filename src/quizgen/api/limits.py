"""Request limits: body size (pure ASGI middleware), JSON depth, time boxes, rate limits."""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import contextvars
import functools
import os
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, TypeVar

from starlette.types import ASGIApp, Message, Receive, Scope, Send

from quizgen import forksafe
from quizgen.db import fastjson
from quizgen.errors import LimitExceeded, QuizgenError
from quizgen.settings import Settings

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


class Stopped(QuizgenError):
    code = "stopped"
    http_status = 409


_STOP: contextvars.ContextVar[Callable[[], bool] | None] = contextvars.ContextVar(
    "quizgen_stop", default=None)


@contextlib.contextmanager
def stop_when(check: Callable[[], bool]) -> Iterator[None]:
    """Within the block, :func:`run_stoppable` asks ``check`` every second and kills its
    worker when it answers yes (raising :class:`Stopped`): a job's chunk once the job is
    cancelled."""
    token = _STOP.set(check)
    try:
        yield
    finally:
        _STOP.reset(token)


def run_stoppable(seconds: float, fn: Callable[..., T], *args: Any, memory_mb: int = 2048,
                  max_result_bytes: int = 512 * 1024 * 1024) -> T:
    """``fn(*args)`` in a forked worker with CPU and memory limits, killed at ``seconds``
    (503, like :func:`time_boxed`, but the work stops instead of running on in a thread).

    For work on user input that needs no database: reading an import, writing an export,
    laying out a paper. A failure that is not a :class:`QuizgenError` is the input's fault
    and reported as 422. The worker's temporary files go to a directory of its own (under
    the process's temporary dir, the data dir's ``tmp`` in a server), removed when it ends,
    killed or not.
    """
    from quizgen.symbolic.sandbox import WorkerStopped, WorkerTimeout, run_limited

    threaded = threading.active_count() > 1
    try:
        with tempfile.TemporaryDirectory(prefix="worker-") as own_tmp:
            returned = run_limited(_reported, fn, own_tmp, threaded, *args, timeout_s=seconds,
                                   memory_mb=memory_mb, max_result_bytes=max_result_bytes,
                                   should_stop=_STOP.get())
    except WorkerTimeout:
        raise Timeout(f"the operation took longer than {seconds:g} s and was stopped") from None
    except WorkerStopped:
        raise Stopped("the operation was stopped") from None
    result: T = returned[0]
    if returned[1] is not None:
        _keep_layouts(returned[1])
    return result


def _keep_layouts(fresh: Any) -> None:
    """The formulas a memory-only worker laid out, kept in this process (its next workers
    inherit them) and written to the disk cache."""
    from quizgen.render import formula_cache
    from quizgen.render.digit_slots import EmissionOrder
    from quizgen.render.mathtext import MathBox

    if not isinstance(fresh, formula_cache.FreshEntries) or not len(fresh):
        return
    boxes = {k: v for k, v in fresh.boxes.items()
             if isinstance(k, str) and len(k) == 64 and isinstance(v, MathBox)}
    orders = {k: v for k, v in fresh.orders.items()
              if isinstance(k, str) and len(k) == 64 and (v is None or isinstance(v, EmissionOrder))}
    formula_cache.default_cache().absorb(formula_cache.FreshEntries(boxes, orders))


def work_dir(settings: Settings) -> Path:
    """Where requests keep temporary files: inside the data dir, never the system's /tmp."""
    path = settings.data_dir / "tmp"
    path.mkdir(parents=True, exist_ok=True)
    return path


def contain_temp_files(settings: Settings) -> Path:
    """Point every temporary file of this process (and of its children) into the data dir:
    uploads spooled to disk, SQLite's temporary files, matplotlib's font cache, paper builds.
    A server must not fill the machine's /tmp or write outside the dir it was given."""
    tmp = work_dir(settings)
    os.environ["TMPDIR"] = str(tmp)
    os.environ["SQLITE_TMPDIR"] = str(tmp)
    mpl = settings.cache_dir() / "matplotlib"
    mpl.mkdir(parents=True, exist_ok=True)
    os.environ["MPLCONFIGDIR"] = str(mpl)
    tempfile.tempdir = str(tmp)
    return tmp


class WorkFailed(QuizgenError):
    code = "unprocessable"
    http_status = 422


def _reported(fn: Callable[..., T], own_tmp: str, threaded: bool,
              *args: Any) -> tuple[T, Any]:
    """In the worker: temporary files into ``own_tmp``; failures reported, never raised raw.
    Forked from a process with other threads (a server, a job runner), the worker keeps off
    SQLite: its caches work from the memory it inherited, and the formulas it lays out go
    back with its result, for the parent to keep (its next workers start with them)."""
    handed_back: Callable[[], Any] | None = None
    if threaded:
        from quizgen.papers import variant_cache
        from quizgen.render import formula_cache

        formula_cache.memory_only()
        variant_cache.memory_only()
        handed_back = formula_cache.take_fresh
    os.environ["TMPDIR"] = own_tmp
    os.environ["SQLITE_TMPDIR"] = own_tmp
    tempfile.tempdir = own_tmp
    try:
        result = fn(*args)
        return result, handed_back() if handed_back is not None else None
    except (QuizgenError, MemoryError, RecursionError):
        raise
    except Exception as exc:  # in the worker: any other failure comes from the input
        raise WorkFailed(f"the input could not be processed: {type(exc).__name__}: "
                         f"{str(exc)[:200]}") from None


class TokenBucket:
    """Per-key token buckets: ``rate`` tokens/second, up to ``burst``; in memory, per process."""

    def __init__(self, per_minute: int, burst: int) -> None:
        self.rate = per_minute / 60.0
        self.burst = float(max(1, burst))
        self._state: dict[str, tuple[float, float]] = {}
        self._lock = forksafe.lock()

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

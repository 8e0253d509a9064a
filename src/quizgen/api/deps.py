"""FastAPI dependencies (``Annotated`` aliases): the repository, settings and the caller."""

from __future__ import annotations

import asyncio
import time
from collections.abc import Awaitable, Callable
from typing import Annotated, Any

from fastapi import Depends, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from starlette.concurrency import run_in_threadpool

from quizgen.api.limits import TokenBucket
from quizgen.bank.repository import Repository
from quizgen.bank.service import ANONYMOUS, Principal, authenticate, hash_key
from quizgen.errors import AuthError
from quizgen.settings import Settings

KEY_CACHE_SECONDS = 2.0  # a revoked key stops working within this time
_bearer = HTTPBearer(auto_error=False, description="An API key: `Authorization: Bearer <key>`.")


class KeyCache:
    """Recently verified keys (by hash) → principal, so hot paths skip a database round trip.

    One caller at a time verifies a key (the others await its result), and a hit in the last
    ``refresh`` seconds of its life is verified again by the one caller that sees it while
    the rest keep using it: under load the entry never expires all at once, which would
    send every in-flight request to the database together.
    """

    def __init__(self, ttl: float = KEY_CACHE_SECONDS, refresh: float = 0.5,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.ttl = ttl
        self.clock = clock
        self.refresh = min(refresh, ttl / 2)
        self._data: dict[str, tuple[float, Principal]] = {}
        self._loading: dict[str, asyncio.Future[Principal]] = {}

    def get(self, digest: str) -> Principal | None:
        hit = self._data.get(digest)
        if hit is None or hit[0] <= self.clock():
            return None
        return hit[1]

    def put(self, digest: str, p: Principal) -> None:
        if len(self._data) > 10_000:
            self._data.clear()
        self._data[digest] = (self.clock() + self.ttl, p)

    async def principal(self, digest: str,
                        load: Callable[[], Awaitable[Principal]]) -> Principal:
        """The cached principal for ``digest``, or ``await load()`` (once for all callers)."""
        now = self.clock()
        hit = self._data.get(digest)
        loading = self._loading.get(digest)
        if hit is not None and now < hit[0]:
            if now < hit[0] - self.refresh or loading is not None:
                return hit[1]
        elif loading is not None and loading.get_loop() is asyncio.get_running_loop():
            return await asyncio.shield(loading)
        fut: asyncio.Future[Principal] = asyncio.get_running_loop().create_future()
        self._loading[digest] = fut
        try:
            p = await load()
        except Exception as exc:
            if isinstance(exc, AuthError):
                self._data.pop(digest, None)
            fut.set_exception(exc)
            fut.exception()  # retrieved: no "never retrieved" warning without waiters
            raise
        except BaseException:
            fut.cancel()
            raise
        finally:
            if self._loading.get(digest) is fut:
                del self._loading[digest]
        self.put(digest, p)
        fut.set_result(p)
        return p


async def get_repo(request: Request) -> Repository:
    repo: Repository = request.app.state.repo
    return repo


async def get_settings(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


async def get_principal(
    request: Request,
    creds: Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)],
) -> Principal:
    """The caller (anonymous without a key); a bad key is 401; every caller is rate limited."""
    return await resolve_principal(
        request.app.state, creds.credentials if creds is not None else None,
        bool(request.headers.get("authorization")),
        request.client.host if request.client else "?",
    )


async def resolve_principal(state: Any, key: str | None, has_header: bool,
                            client_host: str) -> Principal:
    """:func:`get_principal` without FastAPI (also used by :mod:`quizgen.api.fastpath`)."""
    bucket: TokenBucket = state.bucket
    if key is None:
        if has_header:
            raise AuthError("use 'Authorization: Bearer <key>'")
        bucket.take("ip:" + client_host)
        return ANONYMOUS
    if len(key) > 200:
        raise AuthError("invalid or revoked API key")
    digest = hash_key(key)
    bucket.take("key:" + digest)
    cache: KeyCache = state.key_cache
    return await cache.principal(digest, lambda: run_in_threadpool(authenticate, state.repo, key))


async def get_user(principal: Annotated[Principal, Depends(get_principal)]) -> Principal:
    """A caller with a key (anonymous → 401)."""
    if principal.anonymous:
        raise AuthError("an API key is required")
    return principal


Repo = Annotated[Repository, Depends(get_repo)]
Config = Annotated[Settings, Depends(get_settings)]
Caller = Annotated[Principal, Depends(get_principal)]
User = Annotated[Principal, Depends(get_user)]

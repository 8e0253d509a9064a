"""FastAPI dependencies (``Annotated`` aliases): the repository, settings and the caller."""

from __future__ import annotations

import threading
import time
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
    """Recently verified keys (by hash) → principal, so hot paths skip a database round trip."""

    def __init__(self, ttl: float = KEY_CACHE_SECONDS) -> None:
        self.ttl = ttl
        self._data: dict[str, tuple[float, Principal]] = {}
        self._lock = threading.Lock()

    def get(self, digest: str) -> Principal | None:
        hit = self._data.get(digest)
        if hit is None or hit[0] < time.monotonic():
            return None
        return hit[1]

    def put(self, digest: str, p: Principal) -> None:
        with self._lock:
            if len(self._data) > 10_000:
                self._data.clear()
            self._data[digest] = (time.monotonic() + self.ttl, p)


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
    p = cache.get(digest)
    if p is None:
        p = await run_in_threadpool(authenticate, state.repo, key)
        cache.put(digest, p)
    return p


async def get_user(principal: Annotated[Principal, Depends(get_principal)]) -> Principal:
    """A caller with a key (anonymous → 401)."""
    if principal.anonymous:
        raise AuthError("an API key is required")
    return principal


Repo = Annotated[Repository, Depends(get_repo)]
Config = Annotated[Settings, Depends(get_settings)]
Caller = Annotated[Principal, Depends(get_principal)]
User = Annotated[Principal, Depends(get_user)]

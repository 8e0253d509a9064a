"""The API key cache: one verification per key at a time, refreshed ahead of expiry."""

from __future__ import annotations

import asyncio

import pytest
from tests.support import run_async

from quizgen.api.deps import KeyCache
from quizgen.bank.service import Principal
from quizgen.errors import AuthError


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


class Loader:
    """Counts verifications; each one waits for ``release`` so callers pile up."""

    def __init__(self, result: Principal | Exception) -> None:
        self.calls = 0
        self.result = result
        self.release = asyncio.Event()

    async def __call__(self) -> Principal:
        self.calls += 1
        await self.release.wait()
        if isinstance(self.result, Exception):
            raise self.result
        return self.result


ALICE = Principal(user_id=1, name="alice", role="instructor")


async def _many(cache: KeyCache, load: Loader, n: int) -> list[asyncio.Task[Principal]]:
    tasks = [asyncio.create_task(cache.principal("d", load)) for _ in range(n)]
    await asyncio.sleep(0)  # every task reaches the cache before the load finishes
    return tasks


def test_concurrent_misses_verify_once() -> None:
    async def run() -> None:
        cache, load = KeyCache(ttl=2.0, clock=Clock()), Loader(ALICE)
        tasks = await _many(cache, load, 20)
        load.release.set()
        assert [await t for t in tasks] == [ALICE] * 20
        assert load.calls == 1
        assert await cache.principal("d", load) == ALICE and load.calls == 1

    run_async(run())


def test_refresh_ahead_keeps_serving_the_valid_entry() -> None:
    async def run() -> None:
        clock = Clock()
        cache, load = KeyCache(ttl=2.0, refresh=0.5, clock=clock), Loader(ALICE)
        load.release.set()
        await cache.principal("d", load)
        clock.now += 1.7  # inside the refresh window, not expired
        load.release.clear()
        tasks = await _many(cache, load, 10)
        # one caller refreshes; the nine others are answered from the entry at once
        done = [t for t in tasks if t.done()]
        assert len(done) == 9 and all(t.result() == ALICE for t in done)
        assert load.calls == 2
        load.release.set()
        assert await asyncio.gather(*tasks) == [ALICE] * 10
        clock.now += 1.4  # the refreshed entry lives 2 s from its refresh
        assert await cache.principal("d", load) == ALICE and load.calls == 2
        clock.now += 0.7
        assert cache.get("d") is None  # expired: the next caller verifies again

    run_async(run())


def test_revoked_key_fails_every_waiter_and_leaves_the_cache() -> None:
    async def run() -> None:
        clock = Clock()
        cache = KeyCache(ttl=2.0, clock=clock)
        ok = Loader(ALICE)
        ok.release.set()
        await cache.principal("d", ok)
        clock.now += 2.5
        bad = Loader(AuthError("invalid or revoked API key"))
        tasks = await _many(cache, bad, 5)
        bad.release.set()
        results = await asyncio.gather(*tasks, return_exceptions=True)
        assert all(isinstance(r, AuthError) for r in results) and bad.calls == 1
        assert cache.get("d") is None
        with pytest.raises(AuthError):
            bad.release.set()
            await cache.principal("d", bad)
        assert bad.calls == 2  # a failure is not cached

    run_async(run())

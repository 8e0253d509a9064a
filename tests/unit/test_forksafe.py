"""A limited worker forked while another thread holds a lock finds quizgen's locks released."""

from __future__ import annotations

import gc
import threading

import pytest

from quizgen import forksafe
from quizgen.errors import LimitExceeded
from quizgen.symbolic.sandbox import run_limited

SHARED = {"lock": forksafe.lock(), "rlock": forksafe.rlock(), "plain": threading.Lock()}


def _take(name: str) -> str:
    with SHARED[name]:
        return name


def _held_elsewhere(name: str) -> tuple[threading.Thread, threading.Event]:
    taken, done = threading.Event(), threading.Event()

    def hold() -> None:
        with SHARED[name]:
            taken.set()
            done.wait(10)

    t = threading.Thread(target=hold)
    t.start()
    assert taken.wait(5)
    return t, done


@pytest.mark.parametrize("name", ["lock", "rlock"])
def test_worker_forked_while_a_thread_holds_a_lock_can_take_it(name: str) -> None:
    t, done = _held_elsewhere(name)
    try:
        assert run_limited(_take, name, timeout_s=5) == name
    finally:
        done.set()
        t.join()


def test_a_plain_lock_held_at_the_fork_would_hang_the_worker() -> None:
    t, done = _held_elsewhere("plain")
    try:
        with pytest.raises(LimitExceeded):
            run_limited(_take, "plain", timeout_s=0.5)
    finally:
        done.set()
        t.join()


class _NeedsPlainLock:
    """Part of a garbage cycle whose finalizer takes the plain lock: as a dropped SQLite
    connection, whose finalizer takes SQLite's memory mutex."""

    other: _NeedsPlainLock

    def __del__(self) -> None:
        with SHARED["plain"]:
            pass


def _collect() -> int:
    return gc.collect()


def test_a_worker_never_collects_garbage_it_inherited() -> None:
    """Garbage the parent had not collected yet at the fork stays uncollected in the worker:
    collecting it would run its finalizer, which waits for ever on a lock another thread of
    the parent held at the fork (a paper job's worker collecting a dropped database
    connection hung until its time box ran out)."""
    paused = gc.isenabled()
    gc.disable()  # the cycle is still there at the fork
    try:
        first, second = _NeedsPlainLock(), _NeedsPlainLock()
        first.other, second.other = second, first
        del first, second
        t, done = _held_elsewhere("plain")
        try:
            run_limited(_collect, timeout_s=10)  # a collection in the worker, then back
        finally:
            done.set()
            t.join()
    finally:
        if paused:
            gc.enable()
    assert gc.collect() >= 2  # collected here, once the lock is free


def _collects_its_own() -> int:
    cycle: list[object] = []
    cycle.append(cycle)
    del cycle
    return gc.collect()


def test_a_worker_collects_its_own_garbage_as_ever() -> None:
    assert run_limited(_collects_its_own, timeout_s=10) >= 1


def test_every_lock_in_the_package_is_fork_safe() -> None:
    """quizgen's own code makes its locks through :mod:`quizgen.forksafe` (mathtext's parser
    lock is taken around every fork instead)."""
    from pathlib import Path

    import quizgen

    root = Path(quizgen.__file__).parent
    offenders = [
        str(p.relative_to(root)) for p in root.rglob("*.py")
        if p.name not in ("forksafe.py", "mathtext.py")
        and ("threading.Lock()" in p.read_text() or "threading.RLock()" in p.read_text())
    ]
    assert offenders == []


def _inner() -> int:
    return 1


def _outer() -> int:
    return run_limited(_inner, timeout_s=5, memory_mb=4096)  # asks for more than it has


def test_a_workers_own_worker_runs_within_its_limits(monkeypatch: pytest.MonkeyPatch) -> None:
    """Nested limited workers (a paper build's worker running a user generator's): the inner
    one stays inside the outer one's limits and arms no second stack dump."""
    monkeypatch.setenv("QUIZGEN_WORKER_TRACEBACK", "1")
    assert run_limited(_outer, timeout_s=10, memory_mb=1024) == 1

"""quizgen.forkmap: ordered results from forked workers, the same as computed in place."""

from __future__ import annotations

import os
import threading
from typing import Any

import pytest

from quizgen import forkmap

DATA = [k * k for k in range(1000)]  # read by the children as the parent holds it


def squares(lo: int, hi: int) -> tuple[int, list[int], int]:
    return lo, DATA[lo:hi], os.getpid()


@pytest.fixture
def forking(monkeypatch: pytest.MonkeyPatch) -> None:
    """Forking allowed although the test process may run other threads (a browser driver's,
    left by earlier tests in the same worker): the children here only compute."""
    monkeypatch.setattr(forkmap, "can_fork", lambda: True)


def counting_fork(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    forks: list[int] = []
    real = os.fork

    def fork() -> int:
        pid = real()
        if pid:
            forks.append(pid)
        return pid

    monkeypatch.setattr(os, "fork", fork)
    return forks


def test_ranges_in_order_computed_by_children(monkeypatch: pytest.MonkeyPatch,
                                              forking: None) -> None:
    forks = counting_fork(monkeypatch)
    out = list(forkmap.ordered_ranges(squares, len(DATA), size=37, workers=3))
    assert [lo for lo, _, _ in out] == list(range(0, 1000, 37))
    assert [v for _, part, _ in out for v in part] == [k * k for k in range(1000)]
    assert len(forks) == 3
    assert {pid for _, _, pid in out} == set(forks)  # none computed here
    for pid in forks:  # every child was reaped
        with pytest.raises(ChildProcessError):
            os.waitpid(pid, os.WNOHANG)


def test_serial_when_forking_is_not_safe_or_pays(monkeypatch: pytest.MonkeyPatch) -> None:
    forks = counting_fork(monkeypatch)
    here = os.getpid()
    assert [p for *_, p in forkmap.ordered_ranges(squares, 1000, size=2000, workers=2)] == [here]
    assert {p for *_, p in forkmap.ordered_ranges(squares, 1000, size=100, workers=1)} == {here}
    stop = threading.Event()
    other = threading.Thread(target=stop.wait)
    other.start()
    try:
        out = list(forkmap.ordered_ranges(squares, 1000, size=100, workers=2))
    finally:
        stop.set()
        other.join()
    assert {p for *_, p in out} == {here} and len(out) == 10
    assert forks == []
    assert list(forkmap.ordered_ranges(squares, 0, size=10, workers=2)) == []
    with pytest.raises(ValueError):
        list(forkmap.ordered_ranges(squares, 10, size=0, workers=2))


def test_a_dead_child_ranges_are_computed_here(forking: None) -> None:
    parent = os.getpid()

    def dies_at_300(lo: int, hi: int) -> tuple[int, list[int], int]:
        if lo == 300 and os.getpid() != parent:
            os._exit(3)
        return squares(lo, hi)

    out = list(forkmap.ordered_ranges(dies_at_300, 1000, size=100, workers=2))
    assert [v for _, part, _ in out for v in part] == [k * k for k in range(1000)]
    # the child with ranges 100, 300, 500, ... died at 300: those from 300 on were done here
    assert [lo for lo, _, p in out if p == parent] == [300, 500, 700, 900]


def test_an_unserialisable_result_is_computed_here(monkeypatch: pytest.MonkeyPatch,
                                                   forking: None) -> None:
    forks = counting_fork(monkeypatch)
    parent = os.getpid()

    def odd(lo: int, hi: int) -> Any:
        return (lo, object() if os.getpid() != parent and lo == 200 else "plain")

    import marshal

    out = list(forkmap.ordered_ranges(odd, 500, size=100, workers=2, encode=marshal.dumps,
                                      decode=marshal.loads))
    assert out == [(0, "plain"), (100, "plain"), (200, "plain"), (300, "plain"), (400, "plain")]
    assert len(forks) == 2


def test_stopping_early_ends_the_children(monkeypatch: pytest.MonkeyPatch,
                                          forking: None) -> None:
    forks = counting_fork(monkeypatch)
    results = forkmap.ordered_ranges(squares, 1000, size=10, workers=2)
    assert next(results)[0] == 0
    results.close()
    assert len(forks) == 2
    for pid in forks:
        with pytest.raises(ChildProcessError):
            os.waitpid(pid, os.WNOHANG)

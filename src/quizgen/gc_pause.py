"""A process-wide, reference-counted pause of the cyclic garbage collector."""

from __future__ import annotations

import gc
import os
from collections.abc import Iterator
from contextlib import contextmanager

from quizgen import forksafe


class _GcPause:
    """Hold off the cyclic garbage collector while importers build or exporters write items.

    An import creates a few hundred thousand long-lived objects (item models with their lists
    and field sets). CPython answers every quarter's growth of the heap with a full collection
    over all objects in the process: measured on 10,000 items, half of the JSON import's CPU
    time and a tenth of Moodle XML's. The importers leave no cyclic garbage (a collection
    after an import finds none; reference counting frees the rest): the pause delays only the
    cycles other threads create meanwhile. An export's first pass fills the render caches
    (placed figure labels, parsed text templates, formulas) and is answered the same way
    (a fifth of a Moodle XML export); exporters too leave no cyclic garbage, which
    ``tests/unit/test_gc_pause.py`` checks for every registered format. Reference-counted
    across threads: the collector is back on, if it was on, when the last of overlapping
    pauses ends.
    """

    def __init__(self) -> None:
        self._lock = forksafe.lock()
        self._holds = 0
        self._restore = False

    @contextmanager
    def __call__(self) -> Iterator[None]:
        with self._lock:
            if self._holds == 0:
                self._restore = gc.isenabled()
                gc.disable()
            self._holds += 1
        try:
            yield
        finally:
            with self._lock:
                self._holds -= 1
                if self._holds == 0 and self._restore:
                    gc.enable()


gc_paused = _GcPause()  # ``with gc_paused():`` or ``@gc_paused()``


def fork_frozen() -> int:
    """``os.fork()`` for a process with other threads, the child's collector blind to every
    object it inherited.

    Another thread of the parent may be inside a C library at the fork, holding one of its
    process-wide locks, which the child then finds held for ever. A child that keeps off
    such a library can still enter it by collecting an inherited garbage cycle: a paper
    job's worker, collecting a dropped sqlite3 connection, waited on SQLite's memory mutex
    until its time box ran out (7 of 300 jobs under load). So the collector is paused across
    the fork, and the child moves what it inherited into the permanent generation
    (``gc.freeze``: never collected there) before it collects again; its own objects are
    collected as ever. The parent's collector is untouched."""
    with gc_paused():
        pid = os.fork()
        if pid == 0:  # pragma: no cover - runs in the child
            gc.freeze()
    return pid


__all__ = ["fork_frozen", "gc_paused"]

"""A process-wide, reference-counted pause of the cyclic garbage collector."""

from __future__ import annotations

import gc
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

__all__ = ["gc_paused"]

"""Locks that a forked worker finds released.

The limited workers (:mod:`quizgen.symbolic.sandbox`) are forked from processes that run
other threads (a server, a job runner). ``fork`` copies only the calling thread: a lock
another thread held at that moment stays held in the child for ever, and the child waits on
it until its time box kills it. Every lock of quizgen's own caches and registries is made
here, and each one is reset to released in the child right after a fork. The data such a
lock guards is made of single dict and list operations, which the interpreter keeps whole.
"""

from __future__ import annotations

import os
import threading
import weakref
from typing import Any

_LOCKS: weakref.WeakSet[Any] = weakref.WeakSet()


def lock() -> threading.Lock:
    """A :class:`threading.Lock` that is released in a forked child."""
    made = threading.Lock()
    _LOCKS.add(made)
    return made


def rlock() -> threading.RLock:
    """A :class:`threading.RLock` that is released in a forked child."""
    made = threading.RLock()
    _LOCKS.add(made)
    return made


def _release_all_in_child() -> None:
    for held in list(_LOCKS):
        held._at_fork_reinit()


os.register_at_fork(after_in_child=_release_all_in_child)

"""CPU-bound work on data the process already holds, spread over forked children, in order.

:func:`ordered_ranges` cuts ``range(n)`` into consecutive ranges and yields ``fn(lo, hi)`` for
each, in order. The children are forked, so ``fn`` reads the parent's data as it is
(copy-on-write, nothing sent); each child computes every ``workers``-th range and writes each
result, serialised, to its own anonymous in-memory file, announcing it on a pipe. A write to the
file never waits for the reader: the children run ahead while the caller works on the ranges
already yielded (a bulk load inserts range *k* while range *k + 1* is prepared).

Forking is only done where it is safe and pays: POSIX, a single thread in the process (a lock
another thread held at the fork would stay held in the child), and at least two ranges.
Otherwise, and for the ranges of a child that died, ``fn`` runs in the caller: the results
are the same either way. A child only computes and serialises; it never touches a database
connection or any file it inherited, and leaves by ``os._exit`` (no clean-up handler runs).
"""

from __future__ import annotations

import os
import pickle
import signal
import struct
import sys
import tempfile
import threading
from collections.abc import Callable, Generator
from typing import Any, TypeVar

T = TypeVar("T")

_NOTE = struct.Struct("=QQ")  # offset and length of one result in the child's file


def usable_workers(limit: int = 4) -> int:
    """The processors this process may run on, at most ``limit``."""
    try:
        count = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        count = os.cpu_count() or 1
    return max(1, min(count, limit))


def can_fork() -> bool:
    """Whether forking workers is safe here (POSIX, no other thread)."""
    return hasattr(os, "fork") and threading.active_count() == 1


def _pickled(value: Any) -> bytes:
    return pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)


def ordered_ranges(fn: Callable[[int, int], T], n: int, *, size: int, workers: int,
                   encode: Callable[[T], bytes] = _pickled,
                   decode: Callable[[bytes], T] = pickle.loads) -> Generator[T, None, None]:
    """``fn(lo, hi)`` for ``lo`` = 0, ``size``, 2 ``size``, … below ``n`` (``hi`` = ``lo`` +
    ``size``, at most ``n``), in order; over ``workers`` forked children when that is safe
    (:func:`can_fork`) and there are at least two ranges, else here. A child's result is
    passed as ``encode(result)`` and read back with ``decode`` (default: pickle)."""
    if size < 1:
        raise ValueError("size must be positive")
    bounds = [(lo, min(lo + size, n)) for lo in range(0, n, size)]
    workers = min(workers, len(bounds))
    if workers < 2 or not can_fork():
        for lo, hi in bounds:
            yield fn(lo, hi)
        return
    yield from _forked(fn, bounds, workers, encode, decode)


def _memory_file() -> int:
    if hasattr(os, "memfd_create"):
        return os.memfd_create("quizgen-forkmap", os.MFD_CLOEXEC)
    handle = tempfile.TemporaryFile()  # pragma: no cover - not Linux
    fd = os.dup(handle.fileno())  # pragma: no cover
    handle.close()  # pragma: no cover
    return fd  # pragma: no cover


def _forked(fn: Callable[[int, int], T], bounds: list[tuple[int, int]], workers: int,
            encode: Callable[[T], bytes],
            decode: Callable[[bytes], T]) -> Generator[T, None, None]:
    sys.stdout.flush()
    sys.stderr.flush()
    children: list[tuple[int, int, int]] = []  # (pid, pipe read end, file)
    try:
        for w in range(workers):
            read_fd, write_fd = os.pipe()
            file_fd = _memory_file()
            pid = os.fork()
            if pid == 0:  # pragma: no cover - runs in the child
                for _, r, f in children:
                    os.close(r)
                    os.close(f)
                os.close(read_fd)
                _child(lambda lo, hi: encode(fn(lo, hi)), bounds[w::workers], write_fd,
                       file_fd)
            os.close(write_fd)
            children.append((pid, read_fd, file_fd))
        alive = [True] * workers
        for j, (lo, hi) in enumerate(bounds):
            _, read_fd, file_fd = children[j % workers]
            result: Any = None
            if alive[j % workers]:
                result = _receive(read_fd, file_fd, decode)
                if result is None:
                    alive[j % workers] = False
            yield fn(lo, hi) if result is None else result[0]
    finally:
        for pid, read_fd, file_fd in children:
            os.close(read_fd)
            os.close(file_fd)
            try:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
            except (ProcessLookupError, ChildProcessError):  # pragma: no cover - reaped
                pass


def _receive(read_fd: int, file_fd: int, decode: Callable[[bytes], Any]) -> tuple[Any] | None:
    """The child's next result, as a 1-tuple; ``None`` when the child ended without it."""
    note = b""
    while len(note) < _NOTE.size:
        part = os.read(read_fd, _NOTE.size - len(note))
        if not part:
            return None
        note += part
    offset, length = _NOTE.unpack(note)
    data = os.pread(file_fd, length, offset)
    if len(data) != length:  # pragma: no cover - a file cut short
        return None
    return (decode(data),)


def _child(fn: Callable[[int, int], bytes], bounds: list[tuple[int, int]], write_fd: int,
           file_fd: int) -> None:  # pragma: no cover - runs in the child
    code = 1
    try:
        offset = 0
        for lo, hi in bounds:
            data = fn(lo, hi)
            view = memoryview(data)
            while view:
                view = view[os.pwrite(file_fd, view, offset + len(data) - len(view)):]
            os.write(write_fd, _NOTE.pack(offset, len(data)))
            offset += len(data)
        code = 0
    except BaseException:  # noqa: BLE001, S110 - the parent computes what is missing
        pass
    finally:
        os._exit(code)

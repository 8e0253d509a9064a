"""Run untrusted symbolic work (parsing, deriving, rendering user templates) in a limited child.

sympy can be asked for work that never ends (``factorial(10**9)``, a nested template loop):
a thread cannot be killed and signals only work on the main thread, so the work runs in a
forked child with ``RLIMIT_AS`` (address space) and ``RLIMIT_CPU`` set, and the parent waits
on a pipe with a wall-clock deadline, killing the child when it passes. The child sends its
result back pickled; a :class:`~quizgen.errors.QuizgenError` raised in the child is re-raised
in the parent with its attributes (message, column, line, file, problems).

POSIX only (``os.fork``). Trusted, shipped generators do not go through here.
"""

from __future__ import annotations

import faulthandler
import math
import os
import pickle
import resource
import select
import signal
import sys
import time
from collections.abc import Callable
from typing import Any, TypeVar

from quizgen.errors import LimitExceeded, QuizgenError
from quizgen.gc_pause import fork_frozen

T = TypeVar("T")

MAX_RESULT_BYTES = 32 * 1024 * 1024
WORKER_NICENESS = 5
_TRACEBACK_ARMED = False  # this process is a limited worker whose stack dump is armed


class WorkerTimeout(LimitExceeded):
    """The limited worker passed its deadline and was killed."""


class WorkerStopped(LimitExceeded):
    """The limited worker was killed because its caller asked it to stop."""


STOP_POLL_SECONDS = 1.0  # how often a running worker's ``should_stop`` is asked


def _address_space_bytes() -> int:
    """Current virtual size of this process (the child's memory limit is added on top)."""
    try:
        with open("/proc/self/statm") as fh:
            pages = int(fh.read().split()[0])
        return pages * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return 0


def _within(which: int, wanted: int) -> int:
    """``wanted``, or the process's hard limit ``which`` when that is lower."""
    hard = resource.getrlimit(which)[1]
    return wanted if hard == resource.RLIM_INFINITY else min(wanted, hard)


def _child(
    write_fd: int,
    fn: Callable[..., Any],
    args: tuple[Any, ...],
    kwargs: dict[str, Any],
    timeout_s: float,
    memory_mb: int,
) -> None:
    status = 1
    try:
        # long or hostile work yields the CPU to the server's short requests
        os.nice(WORKER_NICENESS)
        global _TRACEBACK_ARMED
        if os.environ.get("QUIZGEN_WORKER_TRACEBACK") and not _TRACEBACK_ARMED:
            # where a worker was when its time box ran out, for whoever reads stderr. Only
            # in the outermost worker: faulthandler's watchdog thread is not forked, and
            # arming it again in a worker's own worker waits for that thread for ever
            _TRACEBACK_ARMED = True
            try:  # to the process's own stderr (a Celery worker replaces sys.stderr)
                faulthandler.dump_traceback_later(max(0.2, timeout_s - 0.2),
                                                  file=sys.__stderr__ or sys.stderr)
            except (AttributeError, OSError, ValueError):
                pass
        # within the limits this process already has (a worker's own worker): only root
        # may raise a hard limit
        limit = _within(resource.RLIMIT_AS, _address_space_bytes() + memory_mb * 1024 * 1024)
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        cpu = _within(resource.RLIMIT_CPU, max(1, math.ceil(timeout_s)) + 1)
        resource.setrlimit(resource.RLIMIT_CPU, (max(1, cpu - 1), cpu))
        payload: tuple[str, Any]
        try:
            payload = ("ok", fn(*args, **kwargs))
        except QuizgenError as exc:
            payload = ("quizgen", (type(exc), exc.message, dict(exc.__dict__)))
        except MemoryError:
            payload = ("memory", None)
        except RecursionError:
            payload = ("error", "recursion too deep")
        except BaseException as exc:  # noqa: B036 - anything in the child is reported, not raised
            payload = ("error", f"{type(exc).__name__}: {exc}"[:500])
        try:
            data = pickle.dumps(payload, protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as exc:
            data = pickle.dumps(("error", f"result cannot be sent back: {exc}"[:500]))
        view = memoryview(data)
        while view:
            n = os.write(write_fd, view)
            view = view[n:]
        status = 0
    except BaseException:  # noqa: B036 - never let the child run the parent's code paths
        status = 1
    finally:
        os._exit(status)


def _asked_to_stop(should_stop: Callable[[], bool]) -> bool:
    try:
        return bool(should_stop())
    except Exception:  # e.g. the database that says so is busy: ask again later
        return False


def run_limited(
    fn: Callable[..., T],
    *args: Any,
    timeout_s: float = 2.0,
    memory_mb: int = 512,
    max_result_bytes: int = MAX_RESULT_BYTES,
    should_stop: Callable[[], bool] | None = None,
    **kwargs: Any,
) -> T:
    """``fn(*args, **kwargs)`` in a forked child under time and memory limits.

    Returns the child's (pickled) result. Raises :class:`LimitExceeded` when the child runs
    out of time or memory, the child's own QuizgenError when it raised one, and
    :class:`LimitExceeded` with a description for any other failure in the child.
    ``should_stop`` (asked every ``STOP_POLL_SECONDS`` while the child works; a failure
    counts as no) kills the child when it answers yes: :class:`WorkerStopped`.
    """
    if timeout_s <= 0:
        raise ValueError("timeout_s must be positive")
    sys.stdout.flush()
    sys.stderr.flush()
    read_fd, write_fd = os.pipe()
    pid = fork_frozen()  # the child never collects what it inherited (see there)
    if pid == 0:  # pragma: no cover - runs in the child
        os.close(read_fd)
        _child(write_fd, fn, args, kwargs, timeout_s, memory_mb)
    os.close(write_fd)
    deadline = time.monotonic() + timeout_s
    chunks: list[bytes] = []
    size = 0
    timed_out = stopped = False
    try:
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                timed_out = True
                break
            wait = remaining if should_stop is None else min(remaining, STOP_POLL_SECONDS)
            ready, _, _ = select.select([read_fd], [], [], wait)
            if not ready:
                if should_stop is not None and _asked_to_stop(should_stop):
                    stopped = True
                    break
                continue  # the deadline is checked at the top
            chunk = os.read(read_fd, 1 << 16)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
            if size > max_result_bytes:
                raise LimitExceeded(f"result larger than {max_result_bytes} bytes")
    finally:
        os.close(read_fd)
        if timed_out or stopped or size > max_result_bytes:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        _, status = os.waitpid(pid, 0)
    if stopped:
        raise WorkerStopped("the computation was stopped")
    if timed_out:
        raise WorkerTimeout(f"the computation took longer than {timeout_s:g} s and was stopped")
    if not chunks:
        if os.WIFSIGNALED(status) and os.WTERMSIG(status) in (signal.SIGXCPU, signal.SIGKILL):
            raise LimitExceeded(f"the computation used more than {timeout_s:g} s of CPU")
        raise LimitExceeded("the computation ran out of memory or crashed")
    kind, value = pickle.loads(b"".join(chunks))  # noqa: S301 - our own child's output
    if kind == "ok":
        result: T = value
        return result
    if kind == "quizgen":
        cls, message, state = value
        exc = cls.__new__(cls)
        Exception.__init__(exc, message)
        exc.__dict__.update(state)
        raise exc
    if kind == "memory":
        raise LimitExceeded(f"the computation needed more than {memory_mb} MB of memory")
    raise LimitExceeded(f"the computation failed: {value}")

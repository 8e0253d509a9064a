"""Runners: where a job's chunks run.

:class:`EmbeddedRunner` (no broker configured) runs them on this machine's cores with nothing
else to start: a few threads of the serving process, each running one chunk at a time in a
limited child process (killed at its time box; nothing stays behind between jobs). A job's
last chunk joins it in the same thread. Its work dies with the process, so a restart marks
what it had queued or running as failed and retryable (:meth:`JobService.recover`).

:class:`CeleryRunner` sends one task per chunk to the broker; ``quizgen worker`` processes
run them (:mod:`quizgen.jobs.celery_app`).
"""

from __future__ import annotations

import concurrent.futures
import functools
import logging
import os
from typing import Protocol

from quizgen import forksafe
from quizgen.jobs import execute
from quizgen.jobs.context import JobContext

log = logging.getLogger("quizgen.jobs")


class Runner(Protocol):
    name: str

    def submit(self, job_id: str, chunks: int) -> None: ...
    def close(self) -> None: ...


class EmbeddedRunner:
    name = "embedded"

    def __init__(self, ctx: JobContext, workers: int = 0) -> None:
        from quizgen.jobs.registry import preload

        preload()  # here, before any job thread forks
        self.ctx = ctx
        self.workers = workers or os.cpu_count() or 1
        self._pool: concurrent.futures.ThreadPoolExecutor | None = None
        self._running: dict[str, list[concurrent.futures.Future[None]]] = {}
        self._lock = forksafe.lock()

    def _executor(self) -> concurrent.futures.ThreadPoolExecutor:
        if self._pool is None:
            self._pool = concurrent.futures.ThreadPoolExecutor(
                max_workers=self.workers, thread_name_prefix="quizgen-job")
        return self._pool

    def submit(self, job_id: str, chunks: int) -> None:
        pool = self._executor()
        futures = [pool.submit(self._chunk, job_id, seq) for seq in range(chunks)]
        if chunks == 0:
            futures.append(pool.submit(execute.join, self.ctx, job_id))
        with self._lock:
            self._running[job_id] = futures
        for f in futures:
            f.add_done_callback(functools.partial(self._forget, job_id))

    def _forget(self, job_id: str, _: object = None) -> None:
        with self._lock:
            futures = self._running.get(job_id, [])
            if all(f.done() for f in futures):
                self._running.pop(job_id, None)

    def settle(self, job_id: str, seconds: float) -> None:
        """Wait (up to ``seconds``) until no chunk of a finished job is still running: a
        failed job's other chunks stop at their own time box; a cancelled job's chunks that
        had not started are dropped."""
        with self._lock:
            futures = list(self._running.get(job_id, []))
        for f in futures:
            f.cancel()
        concurrent.futures.wait(futures, timeout=seconds)

    def _chunk(self, job_id: str, seq: int) -> None:
        try:
            if execute.run_chunk(self.ctx, job_id, seq, f"{execute.WORKER}:embedded"):
                execute.join(self.ctx, job_id)
        except Exception:  # the job's rows could not be updated (database busy or gone)
            log.exception("job %s chunk %d", job_id, seq)
            execute.fail_lost(self.ctx, job_id)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class CeleryRunner:
    name = "celery"

    def __init__(self, ctx: JobContext) -> None:
        from quizgen.jobs.celery_app import celery_app

        self.ctx = ctx
        self.app = celery_app(ctx.settings)

    def submit(self, job_id: str, chunks: int) -> None:
        from quizgen.jobs.celery_app import send_chunks

        send_chunks(self.app, self.ctx.settings, job_id, chunks)

    def close(self) -> None:
        return None


def runner_for(ctx: JobContext) -> Runner:
    if ctx.settings.broker_url:
        return CeleryRunner(ctx)
    return EmbeddedRunner(ctx, ctx.settings.job_workers)

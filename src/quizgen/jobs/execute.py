"""The two task bodies every runner calls: run one chunk, join a finished job.

Both are idempotent. A chunk that is done already, or a job that is no longer active, is
skipped; a chunk's output and a job's result are written by conditional updates
(:mod:`quizgen.jobs.store`), so a task delivered twice — a worker killed before it
acknowledged, a redelivery racing the first run — writes nothing twice.
"""

from __future__ import annotations

import functools
import logging
import os
import socket
from typing import Any

from quizgen.api.limits import stop_when
from quizgen.errors import QuizgenError
from quizgen.jobs.context import JobContext
from quizgen.jobs.registry import JobKind, get_kind

log = logging.getLogger("quizgen.jobs")
WORKER = f"{socket.gethostname()}:{os.getpid()}"


def problem_of(exc: BaseException) -> tuple[dict[str, Any], bool]:
    """The problem document of a failure, and whether running it again may help."""
    from quizgen.api.errors import problem_body, quizgen_problem_body

    if isinstance(exc, QuizgenError):
        body = quizgen_problem_body(exc)
        return body, body["status"] >= 500 and exc.code not in ("timeout",)
    log.exception("job task failed")
    return problem_body(500, "internal-error",
                        f"the job failed: {type(exc).__name__}; it has been logged"), True


_INPUTS: list[tuple[tuple[str, str], Any]] = []


def _input(ctx: JobContext, digest: str) -> Any:
    """A job's input document, read once per process for all its chunks (the file store is
    content-addressed: the same digest is the same document). Kinds must not modify it."""
    key = (str(ctx.files.root), digest)
    for known, doc in list(_INPUTS):
        if known == key:
            return doc
    doc = ctx.get_json(digest)
    _INPUTS[:] = [(key, doc), *_INPUTS[:1]]
    return doc


_LABELS: list[tuple[Any, list[str]]] = []


def _labels(kind: JobKind, doc: Any) -> list[str]:
    """The chunks' labels of an input document (``kind.plan``), made once per document."""
    for known, labels in list(_LABELS):
        if known is doc:
            return labels
    labels = kind.plan(doc)
    _LABELS[:] = [(doc, labels), *_LABELS[:1]]
    return labels


def run_chunk(ctx: JobContext, job_id: str, seq: int, worker: str = "") -> bool:
    """Run chunk ``seq`` of the job; True when the job is now ready to be joined."""
    worker = worker or f"{WORKER}"
    job = ctx.jobs.get(job_id)
    if job is None or not job.active:
        return False
    if not ctx.jobs.start_chunk(job_id, seq, worker):
        # done before (a redelivered task) or the job was cancelled meanwhile
        return ctx.jobs.all_done(job_id) and _active(ctx, job_id)
    try:
        kind = get_kind(job.kind)
        doc = _input(ctx, job.input_digest)
        with stop_when(functools.partial(_ended, ctx, job_id)):
            output = kind.run_chunk(ctx, doc, seq)
        labels = _labels(kind, doc)
    except Exception as exc:
        problem, retryable = problem_of(exc)
        ctx.jobs.fail(job_id, problem, retryable=retryable)
        return False
    label = labels[seq] if seq < len(labels) else f"chunk {seq + 1}"
    return ctx.jobs.finish_chunk(job_id, seq, output, message=f"{label} done")


def _ended(ctx: JobContext, job_id: str) -> bool:
    """Cancelled (or failed by another chunk) while this chunk runs: its worker is stopped."""
    return not _active(ctx, job_id)


def _active(ctx: JobContext, job_id: str) -> bool:
    job = ctx.jobs.get(job_id)
    return job is not None and job.active


def join(ctx: JobContext, job_id: str) -> None:
    """Join the outputs of every chunk into the job's result (written once)."""
    job = ctx.jobs.get(job_id)
    if job is None or not job.active or not ctx.jobs.all_done(job_id):
        return
    try:
        kind = get_kind(job.kind)
        doc = ctx.get_json(job.input_digest)
        ctx.jobs.set_message(job_id, "joining")
        with stop_when(functools.partial(_ended, ctx, job_id)):
            result = kind.join(ctx, job, doc, ctx.jobs.outputs(job_id))
    except Exception as exc:
        problem, retryable = problem_of(exc)
        ctx.jobs.fail(job_id, problem, retryable=retryable)
        return
    if not ctx.jobs.succeed(job_id, result):
        kind.undo(ctx, result)  # another run of this join won, or the job was cancelled


LOST = {
    "type": "https://quizgen.invalid/problems/lost", "title": "Lost",
    "status": 503,
    "detail": "the job's progress could not be stored; retry it (POST /v1/jobs/{id}/retry)",
}


def fail_lost(ctx: JobContext, job_id: str, attempts: int = 8) -> bool:
    """Mark a job failed and retryable after its task could not record its own outcome
    (a busy or vanished database), so that it never shows as running forever; the storage
    is tried again with a growing pause. False if it stayed unreachable."""
    import time

    pause = 0.05
    for _ in range(attempts):
        try:
            ctx.jobs.fail(job_id, LOST, retryable=True)
            return True
        except Exception:
            time.sleep(pause)
            pause = min(pause * 2, 2.0)
    log.error("job %s: could not be marked failed", job_id)
    return False


def run_all(ctx: JobContext, job_id: str) -> None:
    """Every chunk in turn, then the join, in this thread (tests, one-off commands)."""
    job = ctx.jobs.get(job_id)
    if job is None:
        return
    for seq in range(job.total):
        run_chunk(ctx, job_id, seq)
    join(ctx, job_id)

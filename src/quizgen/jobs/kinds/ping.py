"""A job that does nothing: what a round trip through the queue costs (``benchmarks/jobs.py``),
and a check that workers are taking jobs at all."""

from __future__ import annotations

from quizgen.jobs.context import JobContext
from quizgen.jobs.registry import Doc, JobKind, register
from quizgen.jobs.store import JobRec

KIND = "ping"


def plan(doc: Doc) -> list[str]:
    return ["ping"]


def run_chunk(ctx: JobContext, doc: Doc, seq: int) -> Doc:
    return {}


def join(ctx: JobContext, job: JobRec, doc: Doc, outputs: list[Doc]) -> Doc:
    return {"files": {}}


register(JobKind(KIND, plan, run_chunk, join))

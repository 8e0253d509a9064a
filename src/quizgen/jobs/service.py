"""The one job service the API and the CLI call: submit, get, list, cancel, retry, wait.

Jobs are owned. A caller sees its own jobs (an admin sees every job); another instructor's
job is "not found", exactly as for papers and exports.
"""

from __future__ import annotations

import time
from typing import Any

from quizgen.bank.repository import Repository
from quizgen.bank.service import Principal, require_user
from quizgen.errors import ConflictError, NotFoundError
from quizgen.jobs.context import JobContext, context_for
from quizgen.jobs.registry import get_kind
from quizgen.jobs.runners import Runner, runner_for
from quizgen.jobs.store import JobRec
from quizgen.settings import Settings

INTERRUPTED = {
    "type": "https://quizgen.invalid/problems/interrupted", "title": "Interrupted",
    "status": 503,
    "detail": "the server stopped while this job was queued or running; retry it "
              "(POST /v1/jobs/{id}/retry)",
}


class JobService:
    def __init__(self, ctx: JobContext, runner: Runner | None = None) -> None:
        self.ctx = ctx
        self.runner = runner if runner is not None else runner_for(ctx)

    @classmethod
    def for_repo(cls, settings: Settings, repo: Repository) -> JobService:
        return cls(context_for(settings, repo))

    # ------------------------------------------------------------------ submit and run

    def submit(self, kind_name: str, owner_id: int, doc: dict[str, Any]) -> JobRec:
        """Store the input document, record the job with one row per chunk, hand it over."""
        kind = get_kind(kind_name)
        chunks = kind.plan(doc)
        digest = self.ctx.put_json(doc)
        job = self.ctx.jobs.create(kind.name, owner_id, self.runner.name, digest, len(chunks))
        self.runner.submit(job.id, len(chunks))
        return job

    def wait(self, job_id: str, seconds: float) -> JobRec:
        """The job once it finished, or as it is after ``seconds``."""
        deadline = time.monotonic() + seconds
        pause = 0.005
        while True:
            job = self.ctx.jobs.get(job_id)
            if job is None:
                raise NotFoundError(f"no job {job_id!r}")
            left = deadline - time.monotonic()
            if not job.active:
                settle = getattr(self.runner, "settle", None)
                if settle is not None and job.state != "succeeded":
                    settle(job_id, max(0.0, left))
                return job
            if left <= 0:
                return job
            time.sleep(min(pause, left))
            pause = min(pause * 1.5, 0.2)

    def recover(self) -> int:
        """After a restart: the embedded pool's queued and running jobs died with the old
        process; mark them failed and retryable. ``quizgen serve`` calls this once, before
        any server process starts. Celery jobs are left alone (the broker still holds them)."""
        return self.ctx.jobs.interrupted("embedded", INTERRUPTED)

    def close(self) -> None:
        self.runner.close()

    # ------------------------------------------------------------------ the caller's view

    def get(self, p: Principal, job_id: str) -> JobRec:
        job = self.ctx.jobs.get(job_id) if len(job_id) <= 40 else None
        if job is None or not (p.admin or job.owner_id == require_user(p)):
            raise NotFoundError(f"no job {job_id[:40]!r}")
        return job

    def list(self, p: Principal, *, limit: int = 100, state: str | None = None,
             everyone: bool = False) -> list[JobRec]:
        owner = None if (p.admin and everyone) else require_user(p)
        return self.ctx.jobs.list_jobs(owner, limit=limit, state=state)

    def cancel(self, p: Principal, job_id: str) -> JobRec:
        """Cancel a queued or running job (chunks not yet started never run; a running
        chunk finishes but nothing more is written); a finished job is a conflict."""
        job = self.get(p, job_id)
        if not self.ctx.jobs.cancel(job.id):
            job = self.get(p, job_id)
            if job.state != "cancelled":
                raise ConflictError(f"job {job.id} has already {job.state}")
        return self.get(p, job_id)

    def retry(self, p: Principal, job_id: str) -> JobRec:
        """Queue a failed, retryable job again; the chunks it finished are kept."""
        job = self.get(p, job_id)
        if not self.ctx.jobs.requeue(job.id):
            raise ConflictError(f"job {job.id} is {job.state}"
                                + (" and not retryable" if job.state == "failed" else ""))
        pending = [seq for seq, _, _ in self.ctx.jobs.chunk_runs(job.id)]
        self.runner.submit(job.id, len(pending))
        return self.get(p, job_id)

    def result_file(self, p: Principal, job_id: str, name: str) -> tuple[str, str]:
        """(digest, name) of a file a finished job made."""
        job = self.get(p, job_id)
        files = (job.result or {}).get("files", {})
        if name not in files:
            raise NotFoundError(f"job {job.id} has no file {name[:200]!r}")
        return str(files[name]), name

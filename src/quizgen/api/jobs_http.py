"""Long requests as jobs over HTTP: ``Prefer: respond-async`` (RFC 7240) and the 202 answer.

A route that starts a job answers ``202 Accepted`` at once with the job (and a ``Location``)
when the client prefers it; otherwise it waits up to ``job_wait_seconds`` (or a smaller
``wait=N`` preference) and answers as it always did — the record, or the job's problem —
when the job finished in time, and the same 202 when it did not.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated, Any

from fastapi import Depends, Header, Request
from fastapi.responses import JSONResponse
from pydantic import BaseModel

from quizgen.api.errors import MEDIA_TYPE
from quizgen.api.schemas import JobProgress, JobPublic
from quizgen.jobs.registry import get_kind
from quizgen.jobs.service import JobService
from quizgen.jobs.store import JobRec


async def get_jobs(request: Request) -> JobService:
    service: JobService = request.app.state.jobs
    return service


Jobs = Annotated[JobService, Depends(get_jobs)]
PreferHeader = Annotated[str | None, Header(alias="Prefer", include_in_schema=True,
                                            description="`respond-async` (202 at once), "
                                                        "optionally `wait=N` seconds")]


def job_public(job: JobRec) -> JobPublic:
    links = {"self": f"/v1/jobs/{job.id}"}
    if job.state == "succeeded" and job.result is not None:
        links.update(get_kind(job.kind).links(job.result))
        for name in job.result.get("files", {}):
            links[f"file:{name}"] = f"/v1/jobs/{job.id}/files/{name}"
    return JobPublic(id=job.id, kind=job.kind, state=job.state,
                     progress=JobProgress(done=job.done, total=job.total, message=job.message),
                     created=job.created, started=job.started, finished=job.finished,
                     attempts=job.attempts, retryable=job.retryable, links=links,
                     error=job.error)


def accepted(job: JobRec, async_applied: bool) -> JSONResponse:
    headers = {"Location": f"/v1/jobs/{job.id}", "Retry-After": "1"}
    if async_applied:
        headers["Preference-Applied"] = "respond-async"
    return JSONResponse(job_public(job).model_dump(mode="json"), status_code=202,
                        headers=headers)


def preferences(prefer: str | None) -> tuple[bool, float | None]:
    """(respond-async asked for, wait=N seconds or None) from Prefer header values."""
    respond_async = False
    wait: float | None = None
    for part in (prefer or "").split(","):
        for token in part.split(";"):
            name, _, value = token.strip().partition("=")
            name = name.strip().lower()
            if name == "respond-async":
                respond_async = True
            elif name == "wait":
                try:
                    wait = max(0.0, float(value.strip().strip('"')))
                except ValueError:
                    pass
    return respond_async, wait


def answer(jobs: JobService, job: JobRec, prefer: str | None, max_wait: float,
           done: Callable[[JobRec], BaseModel | Any]) -> Any:
    """The response of a route that started ``job``: see the module docstring."""
    respond_async, wait = preferences(prefer)
    if respond_async:
        return accepted(job, True)
    job = jobs.wait(job.id, max_wait if wait is None else min(wait, max_wait))
    if job.state == "succeeded":
        return done(job)
    if job.state == "failed" and job.error is not None:
        return JSONResponse(job.error, status_code=int(job.error.get("status", 500)),
                            media_type=MEDIA_TYPE)
    return accepted(job, False)

"""``/v1/jobs``: the caller's jobs — state, progress, results, cancellation, retry."""

from __future__ import annotations

import mimetypes
from typing import Annotated

from fastapi import APIRouter, Query
from fastapi.responses import FileResponse

from quizgen.api.deps import User
from quizgen.api.jobs_http import Jobs, job_public
from quizgen.api.schemas import JobList, JobPublic, JobState

router = APIRouter(prefix="/v1/jobs", tags=["jobs"])


@router.get("", response_model=JobList)
def list_jobs(jobs: Jobs, user: User,
              state: Annotated[JobState | None, Query()] = None,
              limit: Annotated[int, Query(ge=1, le=200)] = 50,
              everyone: Annotated[bool, Query(description="admins: every user's jobs")] = False,
              ) -> JobList:
    """The caller's jobs, newest first."""
    return JobList(jobs=[job_public(j) for j in jobs.list(user, limit=limit, state=state,
                                                          everyone=everyone)])


@router.get("/{job_id}", response_model=JobPublic)
def get_job(job_id: str, jobs: Jobs, user: User) -> JobPublic:
    """State, progress (done/total and a message), timing, the result's links or the problem."""
    return job_public(jobs.get(user, job_id))


@router.delete("/{job_id}", response_model=JobPublic)
def cancel_job(job_id: str, jobs: Jobs, user: User) -> JobPublic:
    """Cancel a queued or running job (409 when it has finished)."""
    return job_public(jobs.cancel(user, job_id))


@router.post("/{job_id}/retry", response_model=JobPublic, status_code=202)
def retry_job(job_id: str, jobs: Jobs, user: User) -> JobPublic:
    """Queue a failed, retryable job again (one a restart interrupted); finished chunks are
    kept."""
    return job_public(jobs.retry(user, job_id))


@router.get("/{job_id}/files/{name}", response_class=FileResponse,
            responses={200: {"content": {"application/octet-stream": {}}}})
def job_file(job_id: str, name: str, jobs: Jobs, user: User) -> FileResponse:
    """A file the job made, from the file store (the job's owner only)."""
    digest, name = jobs.result_file(user, job_id, name)
    path = jobs.ctx.files.path(digest)
    return FileResponse(path, media_type=mimetypes.guess_type(name)[0]
                        or "application/octet-stream",
                        headers={"Content-Disposition": f'inline; filename="{name}"'})

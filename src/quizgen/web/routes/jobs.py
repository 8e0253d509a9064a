"""A long piece of work (a paper build, an export, an import) as a page: its progress while
it runs (htmx polls it; without JavaScript the page reloads itself), then the page of what
it made."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse, RedirectResponse, Response

from quizgen.jobs.service import JobService
from quizgen.jobs.store import JobRec
from quizgen.web.pages import PageUser, render

router = APIRouter(include_in_schema=False)

#: where a finished job's record is shown: result key → page
RESULT_PAGES = (("paper", "/papers/{}"), ("export", "/exports/{}"), ("import", "/imports/{}"))


def jobs_of(request: Request) -> JobService:
    jobs: JobService = request.app.state.jobs
    return jobs


def result_page(job: JobRec) -> str | None:
    for key, page in RESULT_PAGES:
        if job.state == "succeeded" and job.result and job.result.get(key):
            return page.format(job.result[key])
    return None


def follow(request: Request, job: JobRec, wait: float = 0.0) -> Response:
    """After starting ``job``: its record's page if it finishes within ``wait`` seconds,
    else its progress page."""
    if wait > 0:
        job = jobs_of(request).wait(job.id, wait)
    url = result_page(job) or f"/jobs/{job.id}"
    if request.headers.get("hx-request") == "true":
        return Response(status_code=200, headers={"HX-Redirect": url})
    return RedirectResponse(url, status_code=303)


@router.get("/jobs/{job_id}", response_class=HTMLResponse)
def job_page(request: Request, job_id: str, user: PageUser) -> Response:
    job = jobs_of(request).get(user, job_id)
    done = result_page(job)
    if done is not None:
        return follow(request, job)
    error: dict[str, Any] = job.error or {}
    return render(request, "job.html.j2", job=job, error=str(error.get("detail", "")),
                  percent=int(100 * job.done / job.total) if job.total else 0)

"""``/v1/public/papers/{token}``: the student view of a shared paper, no key needed.

Only the question paper is served (``paper-X.html`` / ``paper-X.pdf``, the papers package's
student-only rendering): no key, no correct flags, no feedback, no seeds, no manifest.
"""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Query, Response

from quizgen.api.deps import Caller, Repo
from quizgen.bank import service as svc
from quizgen.bank.repository import utcnow
from quizgen.errors import NotFoundError

router = APIRouter(prefix="/v1/public", tags=["public"])


@router.get("/papers/{token}", response_class=Response,
            responses={200: {"content": {"text/html": {}, "application/pdf": {}}}})
def student_paper(
    token: str,
    repo: Repo,
    _: Caller,
    format: Annotated[Literal["html", "pdf"], Query()] = "html",  # noqa: A002
    set: Annotated[str, Query(pattern="^[A-Z]$")] = "A",  # noqa: A002
) -> Response:
    link = repo.get_link(svc.hash_key(token)) if len(token) <= 100 else None
    if link is None or link.expires < utcnow():
        raise NotFoundError("no such paper link (or it has expired)")
    f = repo.doc_file(link.doc_id, f"paper-{set}.{format}")
    if f is None:
        raise NotFoundError(f"the paper has no set {set}")
    return Response(f.content, media_type=f.media_type,
                    headers={"Cache-Control": "private, no-store",
                             "X-Robots-Tag": "noindex"})

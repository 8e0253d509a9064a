"""``/v1/public/…``: what students open from a link, no API key needed.

``papers/{token}``: only the question paper (``paper-X.html`` / ``paper-X.pdf``, the papers
package's student-only rendering): no key, no correct flags, no feedback, no seeds, no
manifest. ``results/{token}``: one student's own marks, and their feedback PDF when the
instructor allowed it (with the key and solutions only as allowed); a results token names a
``result`` document, so it opens no paper, and a paper token opens no results.
"""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Query, Response

from quizgen.api.deps import Caller, Repo
from quizgen.bank import service as svc
from quizgen.bank.repository import utcnow
from quizgen.errors import NotFoundError
from quizgen.services import papers as pp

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
    f = pp.student_file(repo, token, set, format)
    return Response(f.content, media_type=f.media_type,
                    headers={"Cache-Control": "private, no-store",
                             "X-Robots-Tag": "noindex"})


@router.get("/results/{token}", response_class=Response,
            responses={200: {"content": {"application/json": {}, "application/pdf": {}}}})
def student_results(
    token: str,
    repo: Repo,
    _: Caller,
    format: Annotated[Literal["json", "pdf"], Query()] = "json",  # noqa: A002
) -> Response:
    """One student's marks (JSON), or their feedback PDF when the instructor allowed it.

    The link names one copy: nothing of any other student, and no key, weights, seeds or
    manifest beyond what the instructor allowed in the feedback."""
    import json

    from quizgen.results import sitting as st

    link = repo.get_link(svc.hash_key(token)) if len(token) <= 100 else None
    doc = repo.get_doc(st.RESULT_KIND, link.doc_id) if link is not None else None
    if link is None or doc is None or link.expires < utcnow():
        raise NotFoundError("no such results link (or it has expired)")
    paper = repo.get_doc("paper", str(doc.body["paper"]))
    if paper is None:
        raise NotFoundError("no such results link (or it has expired)")
    manifest = st.exam_manifest(repo, paper)
    report = st.marking(manifest, st.load(repo, paper, manifest))
    copy_id = str(doc.body["copy_id"])
    headers = {"Cache-Control": "private, no-store", "X-Robots-Tag": "noindex"}
    if format == "pdf":
        if not doc.body.get("feedback"):
            raise NotFoundError("this link has no feedback")
        from quizgen.results.feedback import feedback_pdf

        result = next(r for r in report.results if r.copy_id == copy_id)
        pdf = feedback_pdf(manifest, manifest.copy_by_id(copy_id), result,
                           show_key=bool(doc.body.get("show_key")),
                           show_solutions=bool(doc.body.get("solutions")))
        return Response(pdf, media_type="application/pdf", headers=headers)
    view = st.student_view(manifest, report, copy_id)
    view["feedback"] = "?format=pdf" if doc.body.get("feedback") else None
    return Response(json.dumps(view, ensure_ascii=False), media_type="application/json",
                    headers=headers)

"""A paper's sitting on the server: its responses, review settlements and key fixes, kept as
one document beside the paper, and the service functions the API's results routes call.

The sitting is rewritten as a whole on every change (documents are immutable; the newest one
of the paper's name wins). Marks are never stored: they are computed from the responses and
the key fixes whenever asked, so a key fix re-marks everything at once.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from quizgen.bank.repository import DocRec, Repository
from quizgen.errors import NotFoundError, ValidationError
from quizgen.exam.manifest import ExamManifest
from quizgen.exam.marking import KeyFix, MarkingReport, mark
from quizgen.exam.responses import CopyResponses, QuestionResponse, ResponseSet

KIND = "sitting"
RESULT_KIND = "result"


@dataclass
class Sitting:
    paper_doc: str
    responses: ResponseSet
    review: list[dict[str, Any]] = field(default_factory=list)  # open review rows
    fixes: list[KeyFix] = field(default_factory=list)
    scans: list[dict[str, Any]] = field(default_factory=list)  # reports of earlier uploads

    def body(self) -> dict[str, Any]:
        return {"paper": self.paper_doc, "responses": self.responses.model_dump(mode="json"),
                "review": self.review, "fixes": [f.model_dump(mode="json") for f in self.fixes],
                "scans": self.scans}


def exam_manifest(paper: DocRec) -> ExamManifest:
    """The exam manifest of an individual paper (a roster or copies); else 422."""
    data = paper.body.get("manifest")
    if not isinstance(data, dict) or data.get("format") != "quizgen-exam/1":
        raise ValidationError(f"paper {paper.id} has no individual copies: build it with a "
                              "roster or copies to scan and mark it")
    return ExamManifest.model_validate(data)


def load(repo: Repository, paper: DocRec, manifest: ExamManifest) -> Sitting:
    doc = repo.doc_by_name(KIND, paper.id)
    if doc is None:
        return Sitting(paper.id, ResponseSet(paper_id=manifest.paper_id, copies=()))
    b = doc.body
    return Sitting(paper.id, ResponseSet.model_validate(b["responses"]), list(b.get("review", [])),
                   [KeyFix.model_validate(f) for f in b.get("fixes", [])],
                   list(b.get("scans", [])))


MAX_CROPS = 2_000


def save(repo: Repository, paper: DocRec, sitting: Sitting,
         crops: dict[str, bytes] | None = None) -> None:
    """Write the sitting; the review crops of open rows are kept, new ones added."""
    from quizgen.bank.repository import FileRec

    old = repo.doc_by_name(KIND, paper.id)
    wanted = {str(r.get("crop")) for r in sitting.review if r.get("crop")}
    files: dict[str, bytes] = {}
    if old is not None:
        for name in repo.doc_file_names(old.id):
            f = repo.doc_file(old.id, name) if name in wanted else None
            if f is not None:
                files[name] = f.content
    for name, data in (crops or {}).items():
        if name in wanted:
            files[name] = data
    if old is not None:
        repo.delete_doc(KIND, old.id)
    recs = [FileRec(n, "image/png", c) for n, c in sorted(files.items())[:MAX_CROPS]]
    repo.add_doc(KIND, paper.owner_id, paper.id, sitting.body(), files=recs)


def crop(repo: Repository, paper: DocRec, name: str) -> bytes:
    doc = repo.doc_by_name(KIND, paper.id)
    f = repo.doc_file(doc.id, name) if doc is not None else None
    if f is None:
        raise NotFoundError(f"paper {paper.id} has no review image {name!r}")
    return f.content


def merge(base: ResponseSet, new: ResponseSet) -> ResponseSet:
    """``base`` with every copy in ``new`` replaced by its newer responses."""
    if new.paper_id != base.paper_id:
        raise ValidationError(f"the responses are for paper {new.paper_id!r}, not "
                              f"{base.paper_id!r}")
    fresh = {c.copy_id: c for c in new.copies}
    kept = [c for c in base.copies if c.copy_id not in fresh]
    return ResponseSet(paper_id=base.paper_id, copies=(*kept, *new.copies))


def settle_rows(manifest: ExamManifest, sitting: Sitting,
                rows: Sequence[dict[str, str]]) -> int:
    """Apply the instructor's answers to review rows (``copy``, ``question``, ``answer``)."""
    from quizgen.errors import Location, Problem
    from quizgen.scan.settle import SettleError, settle

    by_id = {c.copy_id: c for c in manifest.copies}
    problems: list[Problem] = []
    answers: dict[tuple[str, int], QuestionResponse] = {}
    for k, row in enumerate(rows):
        where = Location(f"items[{k}]")
        copy = by_id.get(str(row.get("copy", "")))
        q = None
        if copy is not None and str(row.get("question", "")).isdigit():
            q = next((q for q in copy.questions if q.number == int(row["question"])), None)
        if copy is None or q is None:
            problems.append(Problem(f"no question {row.get('question')!r} on copy "
                                    f"{row.get('copy')!r}", where))
            continue
        try:
            answers[(copy.copy_id, q.number)] = settle(q, str(row.get("answer", "")))
        except SettleError as exc:
            problems.append(Problem(str(exc), where))
    if problems:
        raise ValidationError(f"{len(problems)} review answer(s) cannot be used",
                              problems=problems)
    copies = {c.copy_id: c for c in sitting.responses.copies}
    for (cid, number), resp in answers.items():
        cr = copies.get(cid) or CopyResponses(copy_id=cid, student_id=by_id[cid].student_id,
                                              questions=())
        qs = [r for r in cr.questions if r.number != number] + [resp]
        copies[cid] = cr.model_copy(update={"questions": tuple(sorted(qs,
                                                                      key=lambda r: r.number))})
    sitting.responses = ResponseSet(paper_id=sitting.responses.paper_id,
                                    copies=tuple(copies.values()))
    settled = set(answers)
    sitting.review = [r for r in sitting.review
                      if (str(r.get("copy")), _number(r.get("question"))) not in settled]
    return len(answers)


def _number(x: object) -> int:
    try:
        return int(str(x))
    except ValueError:
        return -1


def marking(manifest: ExamManifest, sitting: Sitting) -> MarkingReport:
    return mark(manifest, sitting.responses, sitting.fixes)


def review_rows(report: MarkingReport, sitting: Sitting) -> list[dict[str, Any]]:
    """Open review rows: the scanner's, and every answer marking could not mark."""
    rows = {(str(r.get("copy")), _number(r.get("question"))): r for r in sitting.review}
    for p in report.pending:
        rows.setdefault((p.copy_id, p.number), {
            "copy": p.copy_id, "student": p.student_id or "", "question": str(p.number),
            "reason": p.reason})
    return list(rows.values())


def student_view(manifest: ExamManifest, report: MarkingReport, copy_id: str,
                 show_responses: bool = True) -> dict[str, Any]:
    """What a student's results link shows: their own marks, nothing of other copies, no
    keys, weights or seeds."""
    result = next((r for r in report.results if r.copy_id == copy_id), None)
    if result is None:
        raise NotFoundError("no such results link")
    return {
        "paper": manifest.title,
        "student_id": result.student_id, "name": result.student_name,
        "status": result.status, "total": result.total if result.status != "absent" else None,
        "max_total": result.max_total,
        "questions": [
            {"number": q.number, "marks": None if q.status == "pending" else q.marks,
             "max_marks": q.max_marks, "status": q.status,
             **({"response": q.response} if show_responses else {})}
            for q in result.questions],
    }


__all__ = ["KIND", "RESULT_KIND", "Sitting", "crop", "exam_manifest", "load", "marking", "merge",
           "review_rows", "save", "settle_rows", "student_view"]

"""A paper's sitting on the server: its responses, review settlements and key fixes, kept as
one document beside the paper, and the service functions the API's results routes call.

The sitting is rewritten as a whole on every change (documents are immutable; the newest one
of the paper's name wins). Marks are never stored: they are computed from the responses and
the key fixes whenever asked, so a key fix re-marks everything at once.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from quizgen.bank.repository import DocRec, Repository
from quizgen.errors import NotFoundError, ValidationError
from quizgen.exam.manifest import ExamManifest
from quizgen.exam.marking import KeyFix, MarkingReport, mark
from quizgen.exam.responses import CopyResponses, QuestionResponse, ResponseSet

if TYPE_CHECKING:
    from quizgen.scan.marks import MarkState

KIND = "sitting"
#: reads an unreadable page again as (copy id, sheet page): its bubble states by row key, or
#: None when it still cannot be read (the page's review row names its scan)
Reread = Callable[[dict[str, Any], str, int], "dict[str, list[MarkState]] | None"]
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


def exam_manifest(repo: Repository, paper: DocRec) -> ExamManifest:
    """The exam manifest of an individual paper (a roster or copies): its ``manifest.json``
    (or, for a paper built before manifests stayed in their file, its record); else 422."""
    data = paper.body.get("manifest")
    if data is None and paper.body.get("copies"):
        f = repo.doc_file(paper.id, "manifest.json")
        if f is not None:
            return ExamManifest.model_validate_json(f.content)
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


def review_key(row: dict[str, Any]) -> tuple[str, str]:
    """What a review row is about: (copy, question or ``roll``), or an unreadable page's
    source."""
    q = str(row.get("question") or "")
    if q:
        return str(row.get("copy") or ""), q
    return "", "page " + str(row.get("source") or "")


def settle_rows(manifest: ExamManifest, sitting: Sitting,
                rows: Sequence[dict[str, str]], reread: Reread | None = None) -> int:
    """Apply the instructor's answers to review rows (``copy``, ``question``, ``answer``,
    and ``source`` for an unreadable page's row; see :mod:`quizgen.scan.settle`); how many
    rows they settle. An unreadable page placed on a copy's sheet page is read again with
    ``reread(row, copy id, page)`` (its scan kept in the file store); the questions it could
    not read are listed for review."""
    from quizgen.errors import Location, Problem
    from quizgen.scan.settle import review_settlements

    problems: list[Problem] = []
    located = []
    for k, row in enumerate(rows):
        where = Location(f"items[{k}]")
        if not str(row.get("answer") or "").strip():
            problems.append(Problem("an empty answer: write blank for no answer", where))
        located.append((where, {a: "" if b is None else str(b) for a, b in row.items()}))
    settled, more = review_settlements(manifest, located)
    problems += more
    if problems:
        raise ValidationError(f"{len(problems)} review answer(s) cannot be used",
                              problems=problems)
    by_id = {c.copy_id: c for c in manifest.copies}
    copies = {c.copy_id: c for c in sitting.responses.copies}

    def copy_responses(cid: str) -> CopyResponses:
        return copies.get(cid) or CopyResponses(copy_id=cid, student_id=by_id[cid].student_id,
                                                questions=())

    opened = _placed_rows(manifest, sitting, settled.pages, reread, copies)
    for (cid, number), resp in settled.answers.items():
        cr = copy_responses(cid)
        qs = [r for r in cr.questions if r.number != number] + [resp]
        copies[cid] = cr.model_copy(update={"questions": tuple(sorted(qs,
                                                                      key=lambda r: r.number))})
    for cid, student in settled.rolls.items():
        copies[cid] = copy_responses(cid).model_copy(update={"student_id": student})
    sitting.responses = ResponseSet(paper_id=sitting.responses.paper_id,
                                    copies=tuple(copies.values()))
    done = {(cid, str(n)) for cid, n in settled.answers} | {
        (cid, "roll") for cid in settled.rolls} | {("", "page " + s) for s in settled.closed}
    sitting.review = [r for r in sitting.review if review_key(r) not in done] + [
        r for r in opened if review_key(r) not in done]
    return len(settled.answers) + len(settled.rolls) + len(settled.closed)


def _placed_rows(manifest: ExamManifest, sitting: Sitting, pages: dict[str, tuple[str, int]],
                 reread: Reread | None, copies: dict[str, CopyResponses]
                 ) -> list[dict[str, Any]]:
    """Unreadable pages placed on a copy's sheet page: read again (``reread``) where it can,
    the answers it reads put into ``copies``; a review row for every other question of the
    page not answered yet."""
    from quizgen.scan.answers import read_question
    from quizgen.sheets.layout import layout_copy

    by_id = {c.copy_id: c for c in manifest.copies}
    rows: list[dict[str, Any]] = []
    for source, (cid, page) in pages.items():
        copy = by_id[cid]
        answered = {q.number for q in (copies[cid].questions if cid in copies else ())
                    if q.status in ("read", "blank", "settled")}
        row = next((r for r in sitting.review if review_key(r) == ("", "page " + source)), {})
        read = reread(row, cid, page) if reread is not None and row else None
        layout = layout_copy(manifest.paper_id, manifest.title, copy)
        got: dict[int, QuestionResponse] = {}
        for q in copy.questions:
            placed = layout.blocks_of(q.number)
            on = {p for p, _ in placed}
            if page not in on or q.number in answered:
                continue
            reason = f"sheet page {page} ({source}) could not be read: settle this answer " \
                     "from the paper"
            if read is not None and on == {page}:
                resp = read_question(q, [b for _, b in placed], read)
                if resp.status != "review":
                    got[q.number] = resp
                    continue
                reason = resp.reason or reason
            rows.append({"copy": cid, "student": copy.student_name or copy.student_id or "",
                         "question": str(q.number), "kind": q.kind, "source": source,
                         "reason": reason})
        if got:
            cr = copies.get(cid) or CopyResponses(copy_id=cid, student_id=copy.student_id,
                                                  questions=())
            qs = [r for r in cr.questions if r.number not in got] + list(got.values())
            copies[cid] = cr.model_copy(update={
                "sources": (*cr.sources, source) if source not in cr.sources else cr.sources,
                "questions": tuple(sorted(qs, key=lambda r: r.number))})
    return rows


def marking(manifest: ExamManifest, sitting: Sitting) -> MarkingReport:
    return mark(manifest, sitting.responses, sitting.fixes)


def review_rows(report: MarkingReport, sitting: Sitting) -> list[dict[str, Any]]:
    """Open review rows: the scanner's, and every answer marking could not mark."""
    rows = {review_key(r): r for r in sitting.review}
    for p in report.pending:
        rows.setdefault((p.copy_id, str(p.number)), {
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
           "review_key", "review_rows", "save", "settle_rows", "student_view"]

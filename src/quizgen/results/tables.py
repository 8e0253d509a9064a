"""CSV tables of a marking: results, long-form responses, Moodle and Canvas gradebooks.

Gradebook columns follow each LMS's documented grade import:

* **Canvas** (Grades → Import): ``Student, ID, SIS User ID, SIS Login ID, Section`` then one
  column per assignment named as the assignment, and a ``Points Possible`` row under the
  header. Canvas matches a row by ``ID`` (its own user id), ``SIS User ID`` or ``SIS Login
  ID``; quizgen fills ``SIS User ID`` with the roster id and takes ``ID``, ``SIS Login ID`` and
  ``Section`` from roster columns of those names (``canvas_id``/``id_canvas``, ``login``,
  ``section``) when the class list has them.
* **Moodle** (Grades → Import → CSV file): one identifier column mapped under "Identify user
  by" (``ID number`` → the user's ID number, or ``Email address``) and one grade column mapped
  to a grade item; the names of the columns are free. quizgen writes ``ID number``, ``Email
  address`` (from a roster ``email`` column), ``First name``/``Surname`` for reading, and the
  grade column named as the paper.

A copy whose marking is provisional (answers awaiting review) or that nobody returned gets an
empty grade: an import leaves those students' grades alone instead of writing a wrong one.
"""

from __future__ import annotations

from collections.abc import Sequence

from quizgen.csv_cells import csv_text, safe_cell
from quizgen.exam.marking import CopyResult, MarkingReport


def _num(x: float) -> str:
    return safe_cell(float(x))


def _csv(rows: Sequence[Sequence[object]]) -> str:
    return csv_text(rows, lineterminator="\r\n")


def results_csv(report: MarkingReport) -> str:
    """One row per copy: id, name, copy, total, max, status, then Q1…Qn marks as printed."""
    n = max((len(r.questions) for r in report.results), default=0)
    head: list[object] = ["id", "name", "copy", "total", "max", "status", "unmarked"]
    head += [f"Q{k}" for k in range(1, n + 1)]
    rows: list[list[object]] = [head]
    for r in report.results:
        by_number = {q.number: q for q in r.questions}
        row: list[object] = [r.student_id or "", r.student_name or "", r.copy_id,
                             r.total if r.status != "absent" else "", r.max_total, r.status,
                             " ".join(str(q.number) for q in r.pending)]
        for k in range(1, n + 1):
            q = by_number.get(k)
            row.append("" if q is None or q.status in ("pending", "dropped")
                       or r.status == "absent" else q.marks)
        rows.append(row)
    return _csv(rows)


def responses_csv(report: MarkingReport) -> str:
    """Long form: one row per (student, question) with the response, correctness and marks."""
    rows: list[list[object]] = [["student", "copy", "question", "item_id", "variant_id",
                                 "response", "correct", "marks", "max_marks", "status",
                                 "reason"]]
    for r in report.results:
        if r.status == "absent":
            continue
        for q in r.questions:
            rows.append([r.student_id or "", r.copy_id, q.number, q.item_id, q.variant_id or "",
                         q.response, q.correct, "" if q.status == "pending" else q.marks,
                         q.max_marks, q.status, q.reason])
    return _csv(rows)


def _grade(r: CopyResult) -> object:
    return r.total if r.status == "complete" else ""


def _extra(r: CopyResult, *names: str) -> str:
    low = {k.lower().replace(" ", "_"): v for k, v in r.extra.items()}
    return next((low[n] for n in names if low.get(n)), "")


def canvas_gradebook_csv(report: MarkingReport, assignment: str) -> str:
    max_total = max((r.max_total for r in report.results), default=0.0)
    rows: list[list[object]] = [["Student", "ID", "SIS User ID", "SIS Login ID", "Section",
                                 assignment],
                                ["Points Possible", "", "", "", "", max_total]]
    for r in report.results:
        rows.append([_canvas_name(r), _extra(r, "canvas_id", "id_canvas", "canvas_user_id"),
                     r.student_id or "", _extra(r, "login", "sis_login_id", "login_id"),
                     _extra(r, "section"), _grade(r)])
    return _csv(rows)


def _canvas_name(r: CopyResult) -> str:
    """Canvas shows "Last, First"; a roster name is printed as written."""
    return r.student_name or r.student_id or r.copy_id


def moodle_gradebook_csv(report: MarkingReport, grade_item: str) -> str:
    rows: list[list[object]] = [["ID number", "Email address", "First name", "Surname",
                                 grade_item]]
    for r in report.results:
        first, _, last = (r.student_name or "").rpartition(" ")
        if not first:
            first, last = last, ""
        rows.append([r.student_id or "", _extra(r, "email", "email_address"),
                     _extra(r, "first_name", "firstname") or first,
                     _extra(r, "surname", "last_name", "lastname") or last, _grade(r)])
    return _csv(rows)


__all__ = ["canvas_gradebook_csv", "moodle_gradebook_csv", "responses_csv", "results_csv"]

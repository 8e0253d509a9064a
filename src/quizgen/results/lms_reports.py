"""Quiz reports downloaded from an LMS, read into :class:`~quizgen.exam.analysis_input.LmsReport`.

* **Moodle** — Quiz → Results → Responses, downloaded as CSV: the attempt columns (``Last
  name`` or, before Moodle 4.2, ``Surname``; ``First name``; the site's identity fields such as
  ``ID number`` and ``Email address``; ``State``, ``Started on``, ``Completed``, ``Time
  taken``, ``Grade/10.00``), then per question slot N any of ``Question N``, ``Response N``,
  ``Right answer N``. A response is the choice's text (several joined by ``"; "``); ``-``
  means no answer. Only ``Finished`` attempts are read; the per-question marks are not in
  this report, so a response scores full marks when it equals the right answer.
* **Canvas** (classic quizzes) — Quiz Statistics → Student Analysis: ``name, id, sis_id``
  (``root_account`` on trust accounts), ``section, section_id, section_sis_id, submitted``
  (``attempt`` when every attempt is included), then per question a column headed ``ID:
  question text`` holding the answer and one headed with the points possible holding the
  points earned, and finally ``n correct, n incorrect, score``.
"""

from __future__ import annotations

import csv
import io
import re

from quizgen.errors import ParseError
from quizgen.exam.analysis_input import LmsAttempt, LmsQuestion, LmsReport

_CANVAS_Q = re.compile(r"^\s*(\d+):\s?(.*)$", re.S)
_MOODLE_SLOT = re.compile(r"^(Question|Response|Right answer)\s+(\d+)$")


def _rows(text: str, shown: str) -> list[list[str]]:
    text = text.lstrip("\ufeff")
    try:
        return [r for r in csv.reader(io.StringIO(text)) if any(c.strip() for c in r)]
    except csv.Error as exc:
        raise ParseError(f"{shown}: not a CSV file: {exc}", file=shown) from None


def _number(cell: str) -> float | None:
    try:
        return float(cell.strip().replace(",", "."))
    except ValueError:
        return None


def detect(text: str) -> str | None:
    """The report's kind, by its header record (question texts in it may span lines)."""
    try:
        head = [h.strip() for h in next(csv.reader(io.StringIO(text.lstrip("\ufeff"))), [])]
    except csv.Error:
        return None
    if "n correct" in head and "section_id" in head:
        return "canvas-student-analysis"
    if "Response 1" in head and "State" in head:
        return "moodle-responses"
    return None


def parse_canvas_student_analysis(text: str, shown: str = "<input>") -> LmsReport:
    rows = _rows(text, shown)
    if not rows:
        raise ParseError(f"{shown}: empty file", file=shown, line=1)
    head = [h.strip() for h in rows[0]]
    qcols = [k for k, h in enumerate(head) if _CANVAS_Q.match(h) and k + 1 < len(head)
             and _number(head[k + 1]) is not None]
    if not qcols:
        raise ParseError(f"{shown}:1: no question columns ('ID: text' followed by the points "
                         "possible) — is this a Canvas Student Analysis report?", file=shown,
                         line=1)
    col = {h: k for k, h in enumerate(head)}
    questions = []
    for k in qcols:
        m = _CANVAS_Q.match(head[k])
        assert m is not None
        questions.append(LmsQuestion(label=m.group(1), text=m.group(2).strip(),
                                     points=_number(head[k + 1])))
    attempts = []
    for line, r in enumerate(rows[1:], start=2):
        r = r + [""] * (len(head) - len(r))

        def cell(name: str, row: list[str] = r) -> str:
            return row[col[name]].strip() if name in col else ""

        student = cell("sis_id") or cell("id") or cell("name")
        if not student:
            raise ParseError(f"{shown}:{line}: a row without name, id or sis_id", file=shown,
                             line=line)
        attempts.append(LmsAttempt(
            student=student, name=cell("name"),
            responses=[r[k] for k in qcols],
            points=[_number(r[k + 1]) if r[k + 1].strip() else None for k in qcols],
            right=[None] * len(qcols), total=_number(cell("score"))))
    return LmsReport(source="canvas-student-analysis", questions=questions, attempts=attempts)


def parse_moodle_responses(text: str, shown: str = "<input>") -> LmsReport:
    rows = _rows(text, shown)
    if not rows:
        raise ParseError(f"{shown}: empty file", file=shown, line=1)
    head = [h.strip() for h in rows[0]]
    slots: dict[int, dict[str, int]] = {}
    for k, h in enumerate(head):
        m = _MOODLE_SLOT.match(h)
        if m:
            slots.setdefault(int(m.group(2)), {})[m.group(1)] = k
    numbers = sorted(n for n, cols in slots.items() if "Response" in cols)
    if not numbers:
        raise ParseError(f"{shown}:1: no 'Response N' columns — is this a Moodle quiz "
                         "Responses report?", file=shown, line=1)
    col = {h: k for k, h in enumerate(head)}
    grade_col = next((k for k, h in enumerate(head) if h.startswith("Grade/")), None)
    questions = [LmsQuestion(label=f"Q{n}") for n in numbers]
    attempts = []
    for r in rows[1:]:
        r = r + [""] * (len(head) - len(r))

        def cell(name: str, row: list[str] = r) -> str:
            return row[col[name]].strip() if name in col else ""

        if "State" in col and cell("State") not in ("Finished", "Finalizado", "Beendet"):
            continue  # in progress, overdue, never submitted, or the averages row
        last = cell("Last name") or cell("Surname")
        name = f"{cell('First name')} {last}".strip()
        student = cell("ID number") or cell("Email address") or cell("Username") or name
        attempts.append(LmsAttempt(
            student=student, name=name,
            responses=[r[slots[n]["Response"]] for n in numbers],
            points=[None] * len(numbers),
            right=[r[slots[n]["Right answer"]] if "Right answer" in slots[n] else None
                   for n in numbers],
            total=_number(r[grade_col]) if grade_col is not None else None))
    return LmsReport(source="moodle-responses", questions=questions, attempts=attempts)


def parse_lms_report(text: str, shown: str = "<input>") -> LmsReport:
    kind = detect(text)
    if kind == "canvas-student-analysis":
        return parse_canvas_student_analysis(text, shown)
    if kind == "moodle-responses":
        return parse_moodle_responses(text, shown)
    raise ParseError(f"{shown}:1: neither a Moodle Responses report nor a Canvas Student "
                     "Analysis report (by its header)", file=shown, line=1)


__all__ = ["detect", "parse_canvas_student_analysis", "parse_lms_report",
           "parse_moodle_responses"]

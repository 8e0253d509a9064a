"""The analysis matrix from our own marking, or from an LMS quiz report already parsed.

Units: a bank item is its own column; the variants of one generator share a column (their
options are pooled by role: the key, and each distractor by its misconception tag), so the
facility of a generator is measured over every variant students got.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from quizgen.exam.analysis import OptionInfo, Responses, UnitInfo
from quizgen.exam.manifest import CopyOption, CopyQuestion, ExamManifest
from quizgen.exam.marking import MarkingReport
from quizgen.exam.responses import ResponseSet


def unit_key(q: CopyQuestion) -> str:
    return f"generator:{q.generator}" if q.generator else q.item_id


def _option_key(q: CopyQuestion, o: CopyOption) -> str:
    if not q.generator:
        return o.option_id
    if o.fraction > 0:
        return "key"
    return f"misconception:{o.misconception}" if o.misconception else f"option:{o.option_id}"


def _unit(q: CopyQuestion) -> UnitInfo:
    options: list[OptionInfo] = []
    seen: set[str] = set()
    for o in q.options:
        k = _option_key(q, o)
        if k in seen:
            continue
        seen.add(k)
        label = o.label if not q.generator else ("key" if k == "key" else
                                                 o.misconception or o.label)
        options.append(OptionInfo(option_id=k, label=label, correct=o.fraction > 0,
                                  misconception=o.misconception, text=o.text or ""))
    label = q.generator or q.item_id
    return UnitInfo(key=unit_key(q), item_id=None if q.generator else q.item_id,
                    generator=q.generator, kind=q.kind, max_marks=q.marks,
                    options=tuple(options), version=None if q.generator else q.version,
                    label=label, bank=q.bank)


def from_marking(manifest: ExamManifest, report: MarkingReport,
                 responses: ResponseSet) -> Responses:
    """Students who returned a paper × units; pending answers are left out (NaN)."""
    units: dict[str, UnitInfo] = {}
    for copy in manifest.copies:
        for q in copy.questions:
            k = unit_key(q)
            u = units.get(k)
            if u is None:
                units[k] = _unit(q)
            elif q.generator:  # pool the distractors of every variant
                extra = [o for o in _unit(q).options
                         if o.option_id not in {x.option_id for x in u.options}]
                if extra:
                    units[k] = UnitInfo(**{**u.__dict__, "options": u.options + tuple(extra)})
    order = list(units)
    col = {k: j for j, k in enumerate(order)}
    by_copy = {c.copy_id: c for c in responses.copies}
    students: list[str] = []
    rows: list[list[float]] = []
    choices: list[list[tuple[str, ...] | None]] = []
    variants: list[list[str | None]] = []
    totals: list[float] = []
    for result in report.results:
        if result.status == "absent":
            continue
        copy = manifest.copy_by_id(result.copy_id)
        got = {r.number: r for r in by_copy[result.copy_id].questions}
        row = [float("nan")] * len(order)
        pick: list[tuple[str, ...] | None] = [None] * len(order)
        var: list[str | None] = [None] * len(order)
        for q, m in zip(copy.questions, result.questions, strict=True):
            j = col[unit_key(q)]
            if m.status in ("pending", "dropped"):
                continue
            row[j] = m.marks
            var[j] = q.variant_id
            if q.kind in ("single", "multiple"):
                r = got.get(q.number)
                labels = {x.upper() for x in (r.labels if r is not None else ())}
                pick[j] = tuple(_option_key(q, o) for o in q.options if o.label.upper() in labels)
        students.append(result.student_id or result.copy_id)
        rows.append(row)
        choices.append(pick)
        variants.append(var)
        totals.append(result.total)
    return Responses(students=students, units=[units[k] for k in order],
                     scores=np.array(rows, dtype=float).reshape(len(rows), len(order)),
                     totals=np.array(totals, dtype=float), choices=choices, variants=variants)


# --- LMS reports ------------------------------------------------------------------------------


@dataclass
class LmsQuestion:
    label: str  # "Q1" or the LMS's question id
    text: str = ""
    points: float | None = None  # points possible, when the report says
    multiple: bool = False  # responses list several choices


@dataclass
class LmsAttempt:
    student: str
    name: str = ""
    responses: list[str] = field(default_factory=list)  # the report's cell, per question
    points: list[float | None] = field(default_factory=list)  # points earned, when given
    right: list[str | None] = field(default_factory=list)  # right answer's cell, if given
    total: float | None = None


@dataclass
class LmsReport:
    source: str  # "moodle-responses" or "canvas-student-analysis"
    questions: list[LmsQuestion]
    attempts: list[LmsAttempt]

    def split(self, cell: str | None, multiple: bool) -> tuple[str, ...]:
        """The choices of one cell: Moodle joins several with "; ", Canvas with "," (a comma
        inside a choice escaped as "\\,"). A single-answer cell is one choice as written."""
        if cell is None or not cell.strip() or cell.strip() == "-":
            return ()
        if not multiple:
            return (cell.strip(),)
        if self.source == "canvas-student-analysis":
            parts = re.split(r"(?<!\\),", cell)
            return tuple(p.replace("\\,", ",").strip() for p in parts if p.strip())
        return tuple(p.strip() for p in cell.split("; ") if p.strip())


def norm_text(text: str) -> str:
    """Text compared across an LMS round trip: no markup, math delimiters, case or spacing."""
    t = re.sub(r"<[^>]+>", " ", text)
    t = re.sub(r"[$\\{}*_`]", "", t)
    return " ".join(t.lower().split())


def from_lms(report: LmsReport, manifest: ExamManifest | None = None) -> Responses:
    """The analysis matrix of an LMS report; with the paper's manifest (the copy that was
    exported), options get their ids, keys and misconception tags by their text."""
    ref: Sequence[CopyQuestion] = manifest.copies[0].questions if manifest else ()
    units: list[UnitInfo] = []
    maps: list[dict[str, str]] = []
    for k, lq in enumerate(report.questions):
        mq = ref[k] if k < len(ref) else None
        text_map: dict[str, str] = {}
        if mq is not None and mq.options:
            for o in mq.options:
                if o.text:
                    text_map[norm_text(o.text)] = o.option_id
            opts = tuple(OptionInfo(o.option_id, o.label, o.fraction > 0, o.misconception,
                                    o.text or "") for o in mq.options)
            units.append(UnitInfo(key=mq.item_id, item_id=mq.item_id, generator=mq.generator,
                                  kind=mq.kind, max_marks=mq.marks, options=opts,
                                  version=mq.version, label=mq.item_id, bank=mq.bank))
        else:
            seen: dict[str, bool] = {}
            for a in report.attempts:
                right_set = set(report.split(a.right[k] if k < len(a.right) else None,
                                             lq.multiple))
                full = (k < len(a.points) and a.points[k] is not None and lq.points
                        and a.points[k] == lq.points)
                cell = a.responses[k] if k < len(a.responses) else None
                for choice in report.split(cell, lq.multiple):
                    correct = choice in right_set or bool(full and not lq.multiple)
                    seen[choice] = seen.get(choice, False) or correct
            opts = tuple(OptionInfo(t, t[:40], c) for t, c in seen.items())
            text_map = {norm_text(t): t for t in seen}
            units.append(UnitInfo(key=lq.label, item_id=mq.item_id if mq else None,
                                  generator=None, kind=mq.kind if mq else "single",
                                  max_marks=(mq.marks if mq else lq.points or 1.0),
                                  options=opts, label=lq.label))
        maps.append(text_map)
    rows, choices, totals = [], [], []
    for a in report.attempts:
        row: list[float] = []
        pick: list[tuple[str, ...] | None] = []
        for k, u in enumerate(units):
            multiple = u.kind == "multiple" or report.questions[k].multiple
            resp = report.split(a.responses[k] if k < len(a.responses) else None, multiple)
            ids = tuple(maps[k].get(norm_text(t), t) for t in resp)
            pick.append(ids if u.options else None)
            pts = a.points[k] if k < len(a.points) else None
            if pts is not None:
                lq = report.questions[k]
                scale = u.max_marks / lq.points if lq.points else 1.0
                row.append(pts * scale)
            else:
                right_cell = a.right[k] if k < len(a.right) else None
                right = None if right_cell is None else report.split(right_cell, multiple)
                if right is None:  # score from the manifest's key
                    key = {o.option_id for o in u.options if o.correct}
                    row.append(u.max_marks if ids and set(ids) == key else 0.0)
                else:
                    same = {norm_text(t) for t in resp} == {norm_text(t) for t in right}
                    row.append(u.max_marks if resp and same else 0.0)
        rows.append(row)
        choices.append(pick)
        totals.append(float(np.nansum(row)))
    return Responses(students=[a.student for a in report.attempts], units=units,
                     scores=np.array(rows, dtype=float).reshape(len(rows), len(units)),
                     totals=np.array(totals, dtype=float), choices=choices,
                     variants=[[None] * len(units) for _ in rows])


__all__ = ["LmsAttempt", "LmsQuestion", "LmsReport", "from_lms", "from_marking", "norm_text",
           "unit_key"]

"""A student's feedback PDF: their answers, the marks, and (when allowed) the key and solutions.

Text comes from the manifest as the copy printed it (stem, options, key in words, worked
solution of the variant this student got) and is typeset by the same Markdown + LaTeX code
as the papers. Nothing of another copy is read.
"""

from __future__ import annotations

import io

from reportlab.lib import colors
from reportlab.lib.pagesizes import A4
from reportlab.lib.styles import ParagraphStyle
from reportlab.lib.units import mm
from reportlab.platypus import (
    Flowable,
    KeepTogether,
    Paragraph,
    SimpleDocTemplate,
    Spacer,
    Table,
    TableStyle,
)

from quizgen.errors import RenderError
from quizgen.exam.manifest import CopyQuestion, ExamCopy, ExamManifest
from quizgen.exam.marking import CopyResult, QuestionMark
from quizgen.render.pdf_text import (
    BODY,
    SANS_BOLD,
    SERIF,
    SERIF_BOLD,
    SMALL,
    esc,
    markup_flowables,
    register_fonts,
)

_W = A4[0] - 36 * mm


def _ps(name: str, **kw: object) -> ParagraphStyle:
    base: dict[str, object] = {"fontName": SERIF, "fontSize": 10, "leading": 13}
    base.update(kw)
    return ParagraphStyle(name, **base)


def key_label(q: CopyQuestion) -> str:
    """The key as this copy prints it: letters, an interval, row letters, or "marked by hand"."""
    if q.kind in ("single", "multiple"):
        best = max((o.fraction for o in q.options), default=0.0)
        if q.kind == "single":
            return ", ".join(o.label for o in q.options if o.fraction == best and best > 0)
        return ", ".join(o.label for o in q.options if o.fraction > 0)
    if q.kind == "numeric" and q.numeric is not None:
        n = q.numeric
        return n.value if n.lower == n.upper else f"{n.value} (accepted {n.lower} to {n.upper})"
    if q.kind == "matching":
        return ", ".join(f"{k}-{row.key}" for k, row in enumerate(q.matching, 1))
    return "marked by hand"


def _marks(x: float) -> str:
    return f"{x:g}"


def feedback_pdf(manifest: ExamManifest, copy: ExamCopy, result: CopyResult, *,
                 show_key: bool = True, show_solutions: bool = True) -> bytes:
    """One copy's feedback. ``show_key``/``show_solutions`` are the instructor's choice."""
    register_fonts()
    title = _ps("t", fontName=SERIF_BOLD, fontSize=13, leading=17)
    small = _ps("s", fontSize=9, leading=11.5)
    th = _ps("th", fontName=SANS_BOLD, fontSize=8.5, leading=11)
    who = result.student_name or result.student_id or f"copy {copy.copy_id}"
    story: list[Flowable] = [
        Paragraph(esc(f"{manifest.title} — feedback"), title),
        Paragraph(esc(f"{who}" + (f" ({result.student_id})" if result.student_id
                                   and result.student_name else "")
                      + f" · copy {copy.copy_id}"), small),
        Spacer(1, 4),
        Paragraph(esc(_total_line(result)), _ps("tot", fontName=SERIF_BOLD, fontSize=11,
                                               leading=14)),
        Spacer(1, 6),
    ]
    head = ["Q.", "Your answer", *(["Key"] if show_key else []), "Marks", "Note"]
    rows: list[list[object]] = [[Paragraph(h, th) for h in head]]
    marks = {m.number: m for m in result.questions}
    for q in copy.questions:
        m = marks.get(q.number)
        row: list[object] = [Paragraph(str(q.number), small),
                             Paragraph(esc(m.response if m and m.response else "—"), small)]
        if show_key:
            row.append(Paragraph(esc(key_label(q)), small))
        row += [Paragraph(esc(_mark_cell(m, q)), small),
                Paragraph(esc(_note(m)), small)]
        rows.append(row)
    widths = [24, 90, *([110] if show_key else []), 50]
    widths.append(_W - sum(widths))
    t = Table(rows, colWidths=widths, repeatRows=1)
    t.setStyle(TableStyle([
        ("GRID", (0, 0), (-1, -1), 0.4, colors.HexColor("#888888")),
        ("BACKGROUND", (0, 0), (-1, 0), colors.HexColor("#eeeeee")),
        ("VALIGN", (0, 0), (-1, -1), "TOP"),
    ]))
    story += [t, Spacer(1, 10)]
    if show_key or show_solutions:
        for q in copy.questions:
            story.append(KeepTogether(_question_block(q, marks.get(q.number), show_key,
                                                      show_solutions)))
    buf = io.BytesIO()
    doc = SimpleDocTemplate(buf, pagesize=A4, leftMargin=18 * mm, rightMargin=18 * mm,
                            topMargin=16 * mm, bottomMargin=16 * mm,
                            title=f"{manifest.title} — feedback — {who}", author="quizgen",
                            creator="quizgen", producer="quizgen (reportlab)", invariant=1)
    try:
        doc.build(story)
    except RenderError:
        raise
    except Exception as exc:  # reportlab layout errors: report, never crash the caller
        raise RenderError(f"could not lay out the feedback of copy {copy.copy_id}: "
                          f"{type(exc).__name__}: {exc}") from None
    return buf.getvalue()


def _total_line(r: CopyResult) -> str:
    line = f"Total: {_marks(r.total)} of {_marks(r.max_total)}"
    if r.status == "provisional":
        line += f" (provisional: {len(r.pending)} answer(s) still being checked)"
    return line


def _mark_cell(m: QuestionMark | None, q: CopyQuestion) -> str:
    if m is None or m.status == "pending":
        return f"? / {_marks(q.marks)}"
    if m.status == "dropped":
        return "—"
    return f"{_marks(m.marks)} / {_marks(m.max_marks)}"


def _note(m: QuestionMark | None) -> str:
    if m is None:
        return ""
    return {"pending": "being checked", "blank": "not answered", "void": "question voided",
            "dropped": "question not counted"}.get(m.status, "")


def _question_block(q: CopyQuestion, m: QuestionMark | None, show_key: bool,
                    show_solutions: bool) -> list[Flowable]:
    ctx = f"feedback of question {q.number} (item {q.item_id})"
    out: list[Flowable] = [Spacer(1, 6)]
    if q.stem:
        out += markup_flowables(q.stem, BODY, context=ctx, first_label=f"{q.number}.",
                                label_width=22)
    else:
        out.append(Paragraph(f"<b>{q.number}.</b>", _ps("n")))
    for o in q.options:
        if o.text:
            out += markup_flowables(o.text, SMALL, context=ctx, first_label=f"({o.label})",
                                    label_width=22)
    answer = m.response if m is not None and m.response else "not answered"
    out += markup_flowables(f"**Your answer:** {_plain(answer)}", SMALL, context=ctx)
    if show_key:
        out += markup_flowables(f"**Key:** {_plain(key_label(q))}", SMALL, context=ctx)
        if q.answer_text:
            out += markup_flowables(q.answer_text, SMALL, context=ctx)
    if show_solutions and q.solution:
        out += markup_flowables("**Solution.** " + q.solution, SMALL, context=ctx)
    return out


def _plain(text: str) -> str:
    """Student or key text shown literally inside Markdown (no emphasis, math or HTML)."""
    out = []
    for ch in text:
        if ch in "\\`*_{}[]<>()#+-.!$|~":
            out.append("\\" + ch)
        else:
            out.append(ch)
    return "".join(out)


__all__ = ["feedback_pdf", "key_label"]

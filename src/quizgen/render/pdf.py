"""Question papers, answer keys, solution booklets and OMR answer sheets as PDF (reportlab).

Every document is built in reportlab's invariant mode, so the same input gives byte-identical
files. The question paper is the *student view*: it prints stems, options, figures and marks
only — never keys, correct flags, feedback, explanations or seeds.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from reportlab.lib import colors
from reportlab.lib.enums import TA_CENTER, TA_LEFT
from reportlab.lib.pagesizes import A4
from reportlab.lib.styles import ParagraphStyle
from reportlab.lib.units import mm
from reportlab.lib.utils import simpleSplit
from reportlab.pdfgen.canvas import Canvas
from reportlab.platypus import (
    BaseDocTemplate,
    CondPageBreak,
    Flowable,
    Frame,
    KeepTogether,
    PageBreak,
    PageTemplate,
    Paragraph,
    Spacer,
    Table,
    TableStyle,
)

from quizgen.assemble import LETTERS, Paper, PaperSet, Question
from quizgen.domain import (
    EssayItem,
    Item,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.domain.option_refs import with_quoted_texts
from quizgen.errors import RenderError
from quizgen.render.figure_pdf import FigureFlowable
from quizgen.render.fonts import SANS, SANS_BOLD, SERIF, SERIF_BOLD, SERIF_ITALIC
from quizgen.render.pdf_text import (
    BODY,
    OPTION,
    SMALL,
    TextStyle,
    esc,
    inline_width,
    markup_flowables,
    register_fonts,
)
from quizgen.render.wording import answer_sheet_notes, answer_sheet_tag, choice_hint

PAGE_W, PAGE_H = A4
MARGIN_X = 20 * mm
MARGIN_TOP = 18 * mm
MARGIN_BOTTOM = 18 * mm
FRAME_W = PAGE_W - 2 * MARGIN_X
NUM_W = 24.0  # hanging question number
MARKS_W = 34.0  # right-hand marks column
OPT_LABEL_W = 20.0
IMAGE_TYPES = {".png", ".jpg", ".jpeg", ".gif"}

AssetRoots = Mapping[str, Path]  # item id → its bank folder


def _ps(name: str, **kw: Any) -> ParagraphStyle:
    base: dict[str, Any] = {"fontName": SERIF, "fontSize": 10.5, "leading": 14}
    base.update(kw)
    return ParagraphStyle(name, **base)


def _styles() -> dict[str, ParagraphStyle]:
    register_fonts()
    return {
        "inst": _ps("inst", fontName=SERIF_BOLD, fontSize=14, leading=18, alignment=TA_CENTER),
        "course": _ps("course", fontSize=11, leading=14, alignment=TA_CENTER),
        "title": _ps("title", fontName=SERIF_BOLD, fontSize=13, leading=17, alignment=TA_CENTER,
                     spaceBefore=2),
        "meta": _ps("meta", fontSize=10.5, leading=14),
        "meta_r": _ps("meta_r", fontSize=10.5, leading=14, alignment=2),
        "h2": _ps("h2", fontName=SERIF_BOLD, fontSize=11, leading=15, alignment=TA_CENTER),
        "small": _ps("small", fontSize=9, leading=11.5),
        "th": _ps("th", fontName=SERIF_BOLD, fontSize=9.5, leading=12, alignment=TA_LEFT),
        "setbox": _ps("setbox", fontName=SANS_BOLD, fontSize=14, leading=17, alignment=TA_CENTER),
        "label": _ps("label", fontName=SERIF_BOLD, fontSize=10.5, leading=14),
    }


def _fmt_marks(x: float) -> str:
    return f"{x:g}"


# --- page furniture -------------------------------------------------------------------------


def _numbered_canvas(footer_left: str, running_head: str) -> type[Canvas]:
    """A canvas that knows the page count at save time, for "Page x of y"."""

    class NumberedCanvas(Canvas):  # type: ignore[misc]
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            self._saved: list[dict[str, Any]] = []

        def showPage(self) -> None:  # noqa: N802 - reportlab API
            self._saved.append(dict(self.__dict__))
            self._startPage()

        def save(self) -> None:
            total = len(self._saved)
            for state in self._saved:
                self.__dict__.update(state)
                self._furniture(total)
                Canvas.showPage(self)
            Canvas.save(self)

        def _furniture(self, total: int) -> None:
            page = self._pageNumber
            self.saveState()
            self.setStrokeColor(colors.HexColor("#555555"))
            self.setLineWidth(0.5)
            self.line(MARGIN_X, MARGIN_BOTTOM - 6, PAGE_W - MARGIN_X, MARGIN_BOTTOM - 6)
            self.setFont(SANS, 8.5)
            self.drawString(MARGIN_X, MARGIN_BOTTOM - 16, footer_left)
            self.drawRightString(PAGE_W - MARGIN_X, MARGIN_BOTTOM - 16, f"Page {page} of {total}")
            if page > 1 and running_head:
                self.setFont(SERIF_ITALIC, 8.5)
                self.drawString(MARGIN_X, PAGE_H - MARGIN_TOP + 8, running_head)
                self.line(MARGIN_X, PAGE_H - MARGIN_TOP + 4, PAGE_W - MARGIN_X,
                          PAGE_H - MARGIN_TOP + 4)
            self.restoreState()

    return NumberedCanvas


def _build(story: list[Flowable], *, title: str, footer: str, head: str, subject: str = "") -> bytes:
    register_fonts()
    buf = io.BytesIO()
    doc = BaseDocTemplate(
        buf,
        pagesize=A4,
        leftMargin=MARGIN_X,
        rightMargin=MARGIN_X,
        topMargin=MARGIN_TOP,
        bottomMargin=MARGIN_BOTTOM,
        title=title,
        author="quizgen",
        subject=subject,
        creator="quizgen",
        producer="quizgen (reportlab)",
        invariant=1,
    )
    frame = Frame(MARGIN_X, MARGIN_BOTTOM, FRAME_W, PAGE_H - MARGIN_TOP - MARGIN_BOTTOM,
                  leftPadding=0, rightPadding=0, topPadding=0, bottomPadding=0, id="body")
    doc.addPageTemplates([PageTemplate(id="page", frames=[frame])])
    try:
        doc.build(story, canvasmaker=_numbered_canvas(footer, head))
    except RenderError:
        raise
    except Exception as exc:  # reportlab layout errors: report, do not crash the caller
        raise RenderError(f"could not lay out {title!r}: {type(exc).__name__}: {exc}") from None
    return buf.getvalue()


def _set_code(paper: Paper, letter: str) -> str:
    spec = paper.spec
    code = spec.paper_code or spec.title
    return f"{code} · Set {letter}"


def _header(paper: Paper, pset: PaperSet, st: dict[str, ParagraphStyle], *,
            heading: str | None = None, set_label: str | None = None) -> list[Flowable]:
    spec = paper.spec
    out: list[Flowable] = []
    if spec.institution:
        out.append(Paragraph(esc(spec.institution), st["inst"]))
    course = " · ".join(x for x in (spec.course, spec.paper_code) if x)
    if course:
        out.append(Paragraph(esc(course), st["course"]))
    out.append(Paragraph(esc(heading or spec.title), st["title"]))
    out.append(Spacer(1, 6))
    label = set_label or f"SET {pset.letter}"
    setbox = Table([[Paragraph(esc(label), st["setbox"])]], colWidths=[max(26 * mm, 9 * len(label))])
    setbox.setStyle(TableStyle([
        ("BOX", (0, 0), (-1, -1), 1.2, colors.black),
        ("TOPPADDING", (0, 0), (-1, -1), 3),
        ("BOTTOMPADDING", (0, 0), (-1, -1), 5),
    ]))
    left = [Paragraph(f"<b>Time:</b> {_duration(spec.duration_minutes)}", st["meta"])]
    if spec.date:
        left.insert(0, Paragraph(f"<b>Date:</b> {esc(spec.date.strftime('%d %B %Y'))}", st["meta"]))
    right = [Paragraph(f"<b>Maximum marks:</b> {_fmt_marks(pset.total_marks)}", st["meta_r"]),
             Paragraph(f"<b>Questions:</b> {len(pset.questions)}", st["meta_r"])]
    row = Table([[left, setbox, right]], colWidths=[FRAME_W * 0.4, FRAME_W * 0.2, FRAME_W * 0.4])
    row.setStyle(TableStyle([
        ("VALIGN", (0, 0), (-1, -1), "MIDDLE"),
        ("ALIGN", (1, 0), (1, 0), "CENTER"),
        ("LEFTPADDING", (0, 0), (-1, -1), 0),
        ("RIGHTPADDING", (0, 0), (-1, -1), 0),
    ]))
    out.append(row)
    out.append(Spacer(1, 4))
    out.append(_Rule(1.0))
    return out


def _duration(minutes: int) -> str:
    h, m = divmod(minutes, 60)
    if h and m:
        return f"{h} h {m} min"
    if h:
        return f"{h} hour{'s' if h > 1 else ''}"
    return f"{m} minutes"


class _Rule(Flowable):  # type: ignore[misc]
    def __init__(self, weight: float = 0.6, space: float = 4.0) -> None:
        super().__init__()
        self.weight = weight
        self.space = space
        self.width = 0.0

    def wrap(self, avail_width: float, avail_height: float) -> tuple[float, float]:
        self.width = avail_width
        return avail_width, self.space * 2

    def draw(self) -> None:
        self.canv.setLineWidth(self.weight)
        self.canv.line(0, self.space, self.width, self.space)


def _instructions(paper: Paper) -> list[Flowable]:
    spec = paper.spec
    lines = list(spec.instructions)
    rule = spec.negative_marking
    if rule is not None:
        how = (f"{rule.fraction:g} of the marks of the question" if rule.fraction is not None
               else f"{rule.marks:g} mark(s)")
        lines.append(f"Each wrong answer to an objective question carries a penalty of {how}; "
                     "an unanswered question carries none.")
    if not lines:
        return []
    st = _styles()
    out: list[Flowable] = [Paragraph("Instructions to candidates", st["label"]), Spacer(1, 2)]
    for k, text in enumerate(lines):
        out.extend(markup_flowables(text, TextStyle(size=10, leading=13, align="left",
                                                    space_after=1),
                                    first_label=f"{k + 1}.", label_width=16,
                                    context="instructions"))
    out.append(Spacer(1, 2))
    out.append(_Rule(0.6))
    return out


# --- questions ------------------------------------------------------------------------------


def _assets(item: Item, roots: AssetRoots | None) -> list[Flowable]:
    from reportlab.platypus import Image

    if not item.assets or roots is None or item.id not in roots:
        return []
    out: list[Flowable] = []
    for asset in item.assets:
        path = safe_asset_path(roots[item.id], asset.path)
        if path is None or path.suffix.lower() not in IMAGE_TYPES:
            continue
        img = Image(str(path))
        scale = min(1.0, 240 / max(img.imageWidth, 1), 160 / max(img.imageHeight, 1))
        img.drawWidth, img.drawHeight = img.imageWidth * scale, img.imageHeight * scale
        img.hAlign = "CENTER"
        out.append(img)
    return out


def safe_asset_path(bank_root: Path, rel: str) -> Path | None:
    """The asset's file if it lies inside the bank folder (no URLs, no '..', no symlink escape)."""
    if "://" in rel or rel.startswith(("/", "\\")) or ".." in rel.replace("\\", "/").split("/"):
        return None
    root = bank_root.resolve()
    path = (root / rel).resolve()
    if not path.is_relative_to(root) or not path.is_file():
        return None
    return path


def _option_columns(texts: Sequence[str], width: float, context: str) -> int:
    widths = [inline_width(t, OPTION, context) for t in texts]
    if any(w is None for w in widths):
        return 1
    widest = max(w for w in widths if w is not None) + OPT_LABEL_W + 12
    n = len(texts)
    if widest <= width / 4 and n >= 3:
        return min(4, n)
    if widest <= width / 2:
        return 2
    return 1


def _options_table(texts: Sequence[str], context: str, width: float) -> Flowable:
    ncols = _option_columns(texts, width, context)
    cells: list[list[Flowable]] = []
    for k, text in enumerate(texts):
        cells.append(markup_flowables(text, OPTION, first_label=f"({LETTERS[k]})",
                                      label_width=OPT_LABEL_W, context=context))
    rows: list[list[Any]] = []
    for start in range(0, len(cells), ncols):
        row: list[Any] = cells[start : start + ncols]
        row += [""] * (ncols - len(row))
        rows.append(row)
    table = Table(rows, colWidths=[width / ncols] * ncols, hAlign="LEFT")
    table.setStyle(TableStyle([
        ("VALIGN", (0, 0), (-1, -1), "TOP"),
        ("LEFTPADDING", (0, 0), (-1, -1), 0),
        ("RIGHTPADDING", (0, 0), (-1, -1), 6),
        ("TOPPADDING", (0, 0), (-1, -1), 1.5),
        ("BOTTOMPADDING", (0, 0), (-1, -1), 1.5),
    ]))
    return table


class _Indent(Flowable):  # type: ignore[misc]
    def __init__(self, inner: Flowable, indent: float) -> None:
        super().__init__()
        self.inner, self.indent = inner, indent
        self.width = self.height = 0.0

    def wrap(self, avail_width: float, avail_height: float) -> tuple[float, float]:
        w, h = self.inner.wrap(avail_width - self.indent, avail_height)
        self.width, self.height = w + self.indent, h
        return self.width, self.height

    def split(self, avail_width: float, avail_height: float) -> list[Flowable]:
        parts = self.inner.split(avail_width - self.indent, avail_height)
        return [_Indent(p, self.indent) for p in parts]

    def draw(self) -> None:
        self.inner.drawOn(self.canv, self.indent, 0)


def _answer_line(label: str, unit: str = "") -> Flowable:
    st = _ps("ans", fontSize=10, leading=13)
    text = f"{esc(label)} ____________________" + (f" {esc(unit)}" if unit else "")
    return _Indent(Paragraph(text, st), NUM_W)


def question_flowables(q: Question, *, roots: AssetRoots | None = None,
                       show_marks: bool = True) -> list[Flowable]:
    """The printed question: number, stem, figure, options (student view: no answers)."""
    item = q.item
    ctx = f"question {q.number} (item {q.source.id})"
    tag = f"[{_fmt_marks(q.marks)}]" if show_marks else ""
    out: list[Flowable] = markup_flowables(
        item.stem, BODY, first_label=f"{q.number}.", label_width=NUM_W, first_tag=tag,
        tag_width=MARKS_W, context=ctx,
    )
    if item.figure is not None:
        out.append(FigureFlowable(item.figure, 250, 165, indent=NUM_W, context=ctx))
    out.extend(_Indent(f, NUM_W) for f in _assets(item, roots))
    body_w = FRAME_W - NUM_W - MARKS_W
    out.append(Spacer(1, 3))
    if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
        hint = choice_hint(item)
        if hint:
            out.append(_Indent(Paragraph(f"<i>({esc(hint)})</i>",
                                         _ps("hint", fontSize=9.5, leading=12)), NUM_W))
        out.append(_Indent(_options_table([o.text for o in item.options], ctx, body_w), NUM_W))
    elif isinstance(item, TrueFalseItem):
        out.append(_Indent(_options_table(["True", "False"], ctx, body_w), NUM_W))
    elif isinstance(item, NumericItem):
        out.append(_answer_line("Answer:", item.answer.unit))
    elif isinstance(item, ShortAnswerItem):
        out.append(_answer_line("Answer:"))
    elif isinstance(item, MatchingItem):
        out.append(_Indent(_matching_table(item, q.match_order, ctx, body_w), NUM_W))
    elif isinstance(item, EssayItem):
        out.append(_Indent(Paragraph("<i>(Answer in the answer booklet.)</i>",
                                     _ps("hint", fontSize=9.5, leading=12)), NUM_W))
    return out


def _matching_table(item: MatchingItem, order: Sequence[int], ctx: str, width: float) -> Flowable:
    matches = [p.match for p in item.answer.pairs] + list(item.answer.distractors)
    shown = [matches[i] for i in order] if order else matches
    left = [markup_flowables(p.prompt, OPTION, first_label=f"{k + 1}.", label_width=18, context=ctx)
            for k, p in enumerate(item.answer.pairs)]
    right = [markup_flowables(m, OPTION, first_label=f"({LETTERS[k]})", label_width=OPT_LABEL_W,
                              context=ctx) for k, m in enumerate(shown)]
    n = max(len(left), len(right))
    rows = [[left[k] if k < len(left) else "", right[k] if k < len(right) else ""]
            for k in range(n)]
    t = Table(rows, colWidths=[width / 2] * 2, hAlign="LEFT")
    t.setStyle(TableStyle([("VALIGN", (0, 0), (-1, -1), "TOP"),
                           ("LEFTPADDING", (0, 0), (-1, -1), 0)]))
    return t


def _section_heading(paper: Paper, pset: PaperSet, group: int) -> list[Flowable]:
    spec = paper.spec
    members = spec.section_groups()[group]
    first = spec.sections[members[0]]
    st = _styles()
    qs = [q for q in pset.questions if q.section in members]
    if not qs:
        return []
    total = sum(q.marks for q in qs)
    same = len({q.marks for q in qs}) == 1
    marks = (f"{len(qs)} × {_fmt_marks(qs[0].marks)} = {_fmt_marks(total)} marks" if same
             else f"{_fmt_marks(total)} marks")
    title = f"Section {LETTERS[group].upper()}" + (f": {first.title}" if first.title else "")
    row = Table([[Paragraph(f"<b>{esc(title)}</b>", st["meta"]),
                  Paragraph(f"<i>{esc(marks)}</i>", st["meta_r"])]],
                colWidths=[FRAME_W * 0.7, FRAME_W * 0.3])
    row.setStyle(TableStyle([("LEFTPADDING", (0, 0), (-1, -1), 0),
                             ("RIGHTPADDING", (0, 0), (-1, -1), 0),
                             ("BOTTOMPADDING", (0, 0), (-1, -1), 2),
                             ("LINEBELOW", (0, 0), (-1, -1), 0.4, colors.HexColor("#777777"))]))
    out: list[Flowable] = [CondPageBreak(90), Spacer(1, 4), row, Spacer(1, 4)]
    for k in members:
        text = spec.sections[k].instructions
        if text:
            out.extend(markup_flowables(text, SMALL, context=f"section {k + 1}"))
            out.append(Spacer(1, 3))
    return out


FIGURE_SHRINK = (0.9, 0.8, 0.7, 0.6, 0.5)  # sizes a figure may take to keep a page filled
FILL_WORTH_SHRINKING = 0.15  # of the frame height: less room left is not worth a smaller figure


class _QuestionBlock(KeepTogether):  # type: ignore[misc]
    """A question kept on one page; when it does not fit in the room left on a page, its
    figures are drawn smaller (down to half size, labels at their full size) if that lets it
    stay, rather than leaving a third of the page empty and moving the whole question on.
    The space after a question is not needed at the foot of a page."""

    def split(self, avail_width: float, avail_height: float) -> list[Flowable]:
        figures = [f for f in self._content if isinstance(f, FigureFlowable)]
        frame_h = PAGE_H - MARGIN_TOP - MARGIN_BOTTOM
        if figures and avail_height >= FILL_WORTH_SHRINKING * frame_h:
            if getattr(self, "_wrapInfo", None) != (avail_width, avail_height):
                self.wrap(avail_width, avail_height)
            tail = self._content[-1]
            spare = tail.height if isinstance(tail, Spacer) else 0.0
            if self._H > avail_height:
                for factor in FIGURE_SHRINK:
                    for f in figures:
                        f.shrink(factor)
                    self.wrap(avail_width, avail_height)
                    if self._H - spare <= avail_height:
                        return list(self._content[:-1] if spare else self._content)
                for f in figures:
                    f.shrink(1.0)
                self.wrap(avail_width, avail_height)
        result: list[Flowable] = super().split(avail_width, avail_height)
        return result


@dataclass(frozen=True)
class CopyHeading:
    """What an individual paper prints about its copy and student (in the header box and
    the footer of every page)."""

    copy_id: str
    paper_id: str
    student_id: str | None = None
    student_name: str | None = None


def _student_line(copy: CopyHeading, st: dict[str, ParagraphStyle]) -> list[Flowable]:
    if copy.student_id is not None:
        name = f"<b>Name:</b> {esc(copy.student_name or '')}"
        ident = f"<b>Student id:</b> {esc(copy.student_id)}"
    else:
        name = "<b>Name:</b> " + "_" * 40
        ident = "<b>Roll number:</b> " + "_" * 16
    row = Table([[Paragraph(name, st["meta"]), Paragraph(ident, st["meta_r"])]],
                colWidths=[FRAME_W * 0.6, FRAME_W * 0.4])
    row.setStyle(TableStyle([("LEFTPADDING", (0, 0), (-1, -1), 0),
                             ("RIGHTPADDING", (0, 0), (-1, -1), 0)]))
    return [row, _Rule(0.6)]


def question_paper_pdf(paper: Paper, letter: str, *, roots: AssetRoots | None = None,
                       copy: CopyHeading | None = None) -> bytes:
    """The question paper of one set (student view); with ``copy``, an individual paper:
    the copy id in the header box, the student's name and id under it, the paper and copy
    ids in every page's footer."""
    pset = paper.get_set(letter)
    st = _styles()
    label = f"COPY {copy.copy_id}" if copy is not None else None
    story: list[Flowable] = [*_header(paper, pset, st, set_label=label)]
    if copy is not None:
        story += _student_line(copy, st)
    story += [*_instructions(paper), Spacer(1, 4)]
    spec = paper.spec
    multi = len(spec.section_groups()) > 1 or bool(spec.sections[0].title)
    current = -1
    for q in pset.questions:
        group = spec.group_of(q.section)
        block = [*question_flowables(q, roots=roots), Spacer(1, 9)]
        if multi and group != current:
            current = group
            # a section heading never stands alone at the foot of a page
            block = [*_section_heading(paper, pset, group), *block]
        story.append(_QuestionBlock(block))
    story.append(Spacer(1, 10))
    story.append(Paragraph("— End of question paper —", st["h2"]))
    if copy is not None:
        code = spec.paper_code or spec.title
        who = f" · {copy.student_id}" if copy.student_id is not None else ""
        return _build(story, title=f"{spec.title} — copy {copy.copy_id}",
                      footer=f"{code} · paper {copy.paper_id} · copy {copy.copy_id}{who}",
                      head=f"{spec.title} — copy {copy.copy_id}{who}", subject=spec.course)
    return _build(story, title=f"{spec.title} — Set {pset.letter}", footer=_set_code(paper, letter),
                  head=f"{spec.title} — Set {pset.letter}", subject=spec.course)


student_pdf = question_paper_pdf


# --- keys and solutions ---------------------------------------------------------------------


def key_pdf(paper: Paper, letter: str) -> bytes:
    """Answer key of one set: question → letter / value, marks and penalty."""
    pset = paper.get_set(letter)
    st = _styles()
    story: list[Flowable] = [*_header(paper, pset, st, heading=f"Answer key — {paper.spec.title}")]
    head = [Paragraph(h, st["th"]) for h in ("Q.", "Key", "Answer", "Marks", "Penalty")]
    widths = [28, 70, FRAME_W - 28 - 70 - 46 - 52, 46, 52]
    rows: list[list[Any]] = [head]
    for q in pset.questions:
        ctx = f"key of question {q.number} (item {q.source.id})"
        key = f"({q.key})" if q.is_choice and q.key else q.key
        if not key and isinstance(q.item, EssayItem):
            key = "essay"
        answer = markup_flowables(q.key_value, SMALL, context=ctx) if q.key_value else ""
        rows.append([Paragraph(str(q.number), st["small"]), Paragraph(f"<b>{esc(key)}</b>",
                     st["small"]), answer, Paragraph(_fmt_marks(q.marks), st["small"]),
                     Paragraph(_fmt_marks(q.negative_marks) if q.negative_marks else "—",
                               st["small"])])
    t = Table(rows, colWidths=widths, repeatRows=1)
    t.setStyle(TableStyle([
        ("GRID", (0, 0), (-1, -1), 0.4, colors.HexColor("#888888")),
        ("BACKGROUND", (0, 0), (-1, 0), colors.HexColor("#eeeeee")),
        ("VALIGN", (0, 0), (-1, -1), "TOP"),
        ("ROWBACKGROUNDS", (0, 1), (-1, -1), [colors.white, colors.HexColor("#f7f7f7")]),
    ]))
    story += [Spacer(1, 6), t]
    spec = paper.spec
    return _build(story, title=f"Answer key — {spec.title} — Set {pset.letter}",
                  footer=_set_code(paper, letter) + " · ANSWER KEY (confidential)",
                  head=f"Answer key — {spec.title} — Set {pset.letter}")


def _solution_flowables(q: Question, also: str = "", shared: bool = False) -> list[Flowable]:
    # A solution shared by every set names options by their text: each set prints them
    # under other letters.
    item = with_quoted_texts(q.portable) if shared else q.item
    ctx = f"solution of question {q.number} (item {q.source.id})"
    out = markup_flowables(item.stem, TextStyle(size=9.5, leading=12.5, align="left"),
                           first_label=f"{q.number}.", label_width=NUM_W, context=ctx)
    key = f"({q.key}) " if q.is_choice and q.key else ""
    answer = f"**Answer:** {key}{q.key_value}".rstrip()
    out.append(Spacer(1, 2))
    out.extend(_Indent(f, NUM_W) for f in markup_flowables(answer, BODY, context=ctx))
    for text in (item.explanation, item.general_feedback):
        if text.strip():
            out.extend(_Indent(f, NUM_W) for f in markup_flowables(text, BODY, context=ctx))
    if isinstance(item, EssayItem) and item.answer.grader_info:
        out.extend(_Indent(f, NUM_W) for f in markup_flowables(
            "*Marking notes:* " + item.answer.grader_info, BODY, context=ctx))
    if also:
        out.append(_Indent(Paragraph(f"<i>{esc(also)}</i>", _ps("also", fontSize=8.5,
                                                                 leading=11)), NUM_W))
    return out


def solutions_pdf(paper: Paper) -> bytes:
    """Worked solutions; one part per set when sets carry different variants."""
    st = _styles()
    story: list[Flowable] = []
    sets = paper.sets if paper.variants_differ else paper.sets[:1]
    for n, pset in enumerate(sets):
        if n:
            story.append(PageBreak())
        heading = f"Solutions — {paper.spec.title}"
        shared = not paper.variants_differ and len(paper.sets) > 1
        story.extend(_header(paper, pset, st, heading=heading,
                             set_label="ALL SETS" if shared else None))
        if not paper.variants_differ and len(paper.sets) > 1:
            story.append(Paragraph(
                "Numbered as in Set A; the other sets hold the same questions in another order "
                "(their numbers are given under each solution).", st["small"]))
            story.append(Spacer(1, 6))
        for q in pset.questions:
            also = ""
            if not paper.variants_differ and len(paper.sets) > 1:
                refs = []
                for other in paper.sets[1:]:
                    for oq in other.questions:
                        if oq.source.id == q.source.id:
                            refs.append(f"Set {other.letter}: Q{oq.number} ({oq.key})"
                                        if oq.key else f"Set {other.letter}: Q{oq.number}")
                also = "; ".join(refs)
            story.append(KeepTogether([*_solution_flowables(q, also, shared), Spacer(1, 10)]))
    spec = paper.spec
    return _build(story, title=f"Solutions — {spec.title}",
                  footer=(spec.paper_code or spec.title) + " · SOLUTIONS (confidential)",
                  head=f"Solutions — {spec.title}")


# --- OMR answer sheet -----------------------------------------------------------------------


class _AnswerSheet(Flowable):  # type: ignore[misc]
    """One OMR-style page: set code, roll-number grid, a bubble per option per question."""

    def __init__(self, paper: Paper, pset: PaperSet, roll_digits: int = 8) -> None:
        super().__init__()
        self.paper, self.pset, self.digits = paper, pset, roll_digits
        self.width = FRAME_W
        self.height = PAGE_H - MARGIN_TOP - MARGIN_BOTTOM - 2

    def wrap(self, avail_width: float, avail_height: float) -> tuple[float, float]:
        return self.width, min(self.height, avail_height)

    def draw(self) -> None:
        c: Canvas = self.canv
        spec = self.paper.spec
        top = self.height
        mid = (self.width - 80) / 2  # centred in the space left of the set box
        c.setFont(SERIF_BOLD, 13)
        c.drawCentredString(mid, top - 14, spec.institution or spec.title)
        c.setFont(SERIF, 10.5)
        c.drawCentredString(mid, top - 30, spec.title)
        c.setFont(SANS_BOLD, 9)
        c.drawCentredString(mid, top - 44, "OMR ANSWER SHEET")
        c.setLineWidth(1.2)
        c.rect(self.width - 70, top - 36, 70, 30)
        c.setFont(SANS_BOLD, 15)
        c.drawCentredString(self.width - 35, top - 27, f"SET {self.pset.letter}")
        c.setFont(SANS, 7)
        c.drawCentredString(self.width - 35, top - 44, "set code")
        # set-code bubbles
        y = top - 64
        c.setFont(SANS, 8)
        c.drawString(0, y, "Set:")
        for k, s in enumerate(self.paper.sets):
            cx = 40 + k * 16
            c.circle(cx, y + 3, 5.2, stroke=1, fill=1 if s.letter == self.pset.letter else 0)
            if s.letter != self.pset.letter:
                c.drawCentredString(cx, y + 0.6, s.letter)
        c.drawString(0, y - 22, "Name: " + "_" * 48 + "   Signature: " + "_" * 24)
        # roll-number grid
        gx, gy = 0.0, y - 44
        c.setFont(SERIF_BOLD, 9)
        c.drawString(gx, gy, "Roll number")
        box = 15.0
        for d in range(self.digits):
            c.setLineWidth(0.6)
            c.rect(gx + d * box, gy - 18, box, 14)
            for v in range(10):
                cy = gy - 28 - v * 12
                c.circle(gx + d * box + box / 2, cy, 4.6, stroke=1, fill=0)
                c.setFont(SANS, 6)
                c.drawCentredString(gx + d * box + box / 2, cy - 2, str(v))
        # instructions beside the grid
        c.setFont(SERIF, 8.5)
        tx = gx + self.digits * box + 24
        lines = [line for note in answer_sheet_notes([q.item for q in self.pset.questions])
                 for line in simpleSplit(note, SERIF, 8.5, self.width - tx)]
        for k, line in enumerate(lines[:11]):
            c.drawString(tx, gy - 14 - k * 11, line)
        # questions
        qtop = gy - 28 - 10 * 12 - 10
        c.setLineWidth(0.5)
        c.line(0, qtop + 6, self.width, qtop + 6)
        qs = self.pset.questions
        per_col = max(1, int((qtop - 10) // 15))
        ncols = max(1, -(-len(qs) // per_col))
        colw = self.width / max(ncols, 3)
        for k, q in enumerate(qs):
            col, row = divmod(k, per_col)
            x = col * colw
            yq = qtop - 8 - row * 15
            c.setFont(SANS_BOLD, 8.5)
            c.drawRightString(x + 18, yq - 3, f"{q.number}")
            item = q.item
            labels: list[str]
            if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
                labels = [LETTERS[i] for i in range(len(item.options))]
            elif isinstance(item, TrueFalseItem):
                labels = ["T", "F"]
            else:
                labels = []
            if labels:
                for i, lab in enumerate(labels):
                    cx = x + 30 + i * 15
                    c.circle(cx, yq, 5.2, stroke=1, fill=0)
                    c.setFont(SANS, 6.5)
                    c.drawCentredString(cx, yq - 2.3, lab)
                tag = answer_sheet_tag(item)
                if tag:
                    c.setFont(SERIF_ITALIC, 7)
                    c.drawString(x + 30 + len(labels) * 15 - 2, yq - 2.3, f"({tag})")
            else:
                c.rect(x + 25, yq - 6, min(colw - 35, 90), 12)


def answer_sheet_pdf(paper: Paper) -> bytes:
    """One OMR answer sheet page per set."""
    story: list[Flowable] = []
    for k, pset in enumerate(paper.sets):
        if k:
            story.append(PageBreak())
        story.append(_AnswerSheet(paper, pset))
    spec = paper.spec
    return _build(story, title=f"Answer sheet — {spec.title}",
                  footer=(spec.paper_code or spec.title) + " · ANSWER SHEET", head="")


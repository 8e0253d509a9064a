"""Draws a :class:`~quizgen.sheets.layout.SheetLayout` with reportlab — nothing is placed here.

Every position comes from the layout; this module only decides ink: black fiducials and QR
modules, thin bubble outlines with their labels in grey (a scanner reads the inside of a bubble
against the sheet's empty bubbles, so the print there stays light), and the page's texts in the
project's embedded fonts (text is drawn with ``drawString``, never parsed as markup).
"""

from __future__ import annotations

import io
import itertools
from collections.abc import Iterable

from reportlab.graphics.barcode.qr import QrCodeWidget
from reportlab.lib.pagesizes import A4
from reportlab.pdfbase.pdfmetrics import stringWidth
from reportlab.pdfgen.canvas import Canvas

from quizgen.exam.manifest import ExamCopy
from quizgen.render.pdf_text import SANS, SANS_BOLD, SERIF_ITALIC, register_fonts
from quizgen.sheets.layout import (
    MARKER_CELLS,
    Fiducial,
    QrBox,
    SheetLayout,
    SheetPage,
    Text,
    layout_copy,
)

_FONTS = {
    "title": (SANS_BOLD, 12.0),
    "heading": (SANS_BOLD, 9.5),
    "body": (SANS, 9.0),
    "small": (SANS, 7.0),
    "label": (SANS_BOLD, 9.0),
    "note": (SERIF_ITALIC, 7.0),
    "bubble": (SANS, 6.0),
}
BUBBLE_INK = 0.55  # grey level of bubble outlines and labels (0 black, 1 white)


def _fit(text: str, font: str, size: float, width: float | None) -> str:
    if width is None or stringWidth(text, font, size) <= width:
        return text
    while text and stringWidth(text + "\u2026", font, size) > width:
        text = text[:-1]
    return text + "\u2026"


def _draw_text(c: Canvas, t: Text) -> None:
    font, size = _FONTS[t.style]
    s = _fit(t.text, font, size, t.max_width)
    c.setFont(font, size)
    if t.align == "centre":
        c.drawCentredString(t.x, t.y, s)
    elif t.align == "right":
        c.drawRightString(t.x, t.y, s)
    else:
        c.drawString(t.x, t.y, s)


def _draw_fiducial(c: Canvas, f: Fiducial) -> None:
    cell = f.size / MARKER_CELLS
    c.setFillGray(0)
    c.rect(f.x, f.y, f.size, f.size, stroke=0, fill=1)
    c.setFillGray(1)
    for r, bits in enumerate(f.bits):
        for k, bit in enumerate(bits):
            if bit == "1":
                c.rect(f.x + (k + 1) * cell, f.y + f.size - (r + 2) * cell, cell, cell,
                       stroke=0, fill=1)
    c.setFillGray(0)


QR_QUIET = 2  # modules of white border inside the QR box


def _draw_qr(c: Canvas, q: QrBox) -> None:
    """The QR code filling its box (a quiet zone of :data:`QR_QUIET` modules inside), each
    run of dark modules in a row one rectangle of a single path: encoded once and drawn in
    one operation (a drawing of one shape per module took a third of a sheet's time)."""
    widget = QrCodeWidget(q.payload, barLevel="Q", barBorder=QR_QUIET)
    widget.qr.make()
    n = widget.qr.getModuleCount()
    cell = q.size / (n + 2 * QR_QUIET)
    path = c.beginPath()
    for r, row in enumerate(widget.qr.modules):
        col = 0
        for dark, run in itertools.groupby(bool(m) for m in row):
            count = len(list(run))
            if dark:
                path.rect(q.x + (col + QR_QUIET) * cell, q.y + q.size - (r + QR_QUIET + 1) * cell,
                          count * cell, cell)
            col += count
    c.setFillGray(0)
    c.drawPath(path, stroke=0, fill=1)


def draw_page(c: Canvas, page: SheetPage) -> None:
    """One sheet page onto the canvas's current page (the caller calls ``showPage``)."""
    register_fonts()
    c.saveState()
    for f in page.fiducials:
        _draw_fiducial(c, f)
    _draw_qr(c, page.qr)
    c.setFillGray(0)
    c.setStrokeGray(0)
    for t in page.texts:
        _draw_text(c, t)
    for box in page.boxes:
        c.setLineWidth(box.line)
        c.rect(box.x, box.y, box.w, box.h, stroke=1, fill=0)
    for x, y in page.dots:
        c.circle(x, y, 1.3, stroke=0, fill=1)
    font, size = _FONTS["bubble"]
    c.setFont(font, size)
    c.setLineWidth(0.7)
    c.setStrokeGray(BUBBLE_INK)
    c.setFillGray(BUBBLE_INK)
    for block in page.blocks:
        for row in block.rows:
            for b in row.bubbles:
                c.circle(b.x, b.y, b.r, stroke=1, fill=0)
                c.drawCentredString(b.x, b.y - size * 0.35, b.label)
    c.restoreState()


def draw_sheet(c: Canvas, layout: SheetLayout) -> None:
    """Every page of a copy's sheet, each ended with ``showPage``."""
    for page in layout.pages:
        draw_page(c, page)
        c.showPage()


def sheets_pdf(layouts: Iterable[SheetLayout], *, title: str = "Answer sheets") -> bytes:
    """A PDF of the given sheets, one after the other (byte-identical for the same input)."""
    register_fonts()
    buf = io.BytesIO()
    c = Canvas(buf, pagesize=A4, invariant=1, pageCompression=1)
    c.setTitle(title)
    c.setAuthor("quizgen")
    c.setCreator("quizgen")
    for layout in layouts:
        draw_sheet(c, layout)
    c.save()
    return buf.getvalue()


def sheet_pdf(paper_id: str, title: str, copy: ExamCopy) -> bytes:
    """One copy's answer sheet as a PDF."""
    return sheets_pdf([layout_copy(paper_id, title, copy)], title=f"Answer sheet \u2014 {title}")


__all__ = ["draw_page", "draw_sheet", "sheet_pdf", "sheets_pdf"]

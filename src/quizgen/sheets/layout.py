"""The answer sheet, described once as data: every mark, box, text and bubble of every page.

The PDF renderer (:mod:`quizgen.sheets.pdf`) draws exactly these objects and the scanner
(:mod:`quizgen.scan`) reads exactly these positions, so nothing is measured twice.

Coordinates are PDF points (1/72 inch) on an A4 page, **origin at the page's bottom-left
corner, x to the right, y up** (PDF's own convention). A bubble is given by its centre and
radius; boxes and fiducials by their lower-left corner and size.

Every page carries the same frame: four ArUco markers (OpenCV's ``DICT_4X4_50``, ids 0–3: top
left, top right, bottom right, bottom left) whose ids say which corner is which, so a scan can
be turned the right way up from any angle, and a QR code at the top right naming the paper, the
copy and the page. The frame is the same on every page of every copy; what lies inside it is
computed from the copy (:func:`layout_copy`). Pure: no reportlab, no image code.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal
from urllib.parse import quote, unquote

from quizgen.errors import RenderError
from quizgen.exam.manifest import CopyQuestion, ExamCopy, MatchRow

PAGE_W = 595.2755905511812  # A4 in points
PAGE_H = 841.8897637795277

# --- the frame shared by every page ---------------------------------------------------------

MARKER_SIZE = 34.0
MARKER_INSET = 18.0
MARKER_CELLS = 6  # a 4×4 code inside a one-cell black border
ARUCO_DICTIONARY = "DICT_4X4_50"
# inner 4×4 bits (1 = white) of DICT_4X4_50 markers 0–3, row by row from the top;
# tests/unit/test_sheet_layout.py checks them against OpenCV's dictionary
_MARKER_BITS: dict[int, tuple[str, str, str, str]] = {
    0: ("1011", "0101", "0011", "0010"),
    1: ("0000", "1111", "1001", "1010"),
    2: ("0011", "0011", "0010", "1101"),
    3: ("1001", "1001", "0100", "0110"),
}

QR_SIZE = 76.0
QR_X = PAGE_W - MARKER_INSET - MARKER_SIZE - 8.0 - QR_SIZE
QR_Y = PAGE_H - MARKER_INSET - QR_SIZE
QR_PREFIX = "QZS1"

CONTENT_X0 = 40.0
CONTENT_X1 = PAGE_W - 40.0
CONTENT_TOP = PAGE_H - MARKER_INSET - QR_SIZE - 10.0
CONTENT_BOTTOM = MARKER_INSET + MARKER_SIZE + 8.0
COLUMNS = 3
COLUMN_GAP = 12.0
COLUMN_W = (CONTENT_X1 - CONTENT_X0 - COLUMN_GAP * (COLUMNS - 1)) / COLUMNS

BUBBLE_R = 5.0
PITCH_X = 16.0  # between bubbles in a row
ROW_H = 18.0  # between rows of a choice block
GRID_X = 15.0  # between digit columns
GRID_Y = 13.0  # between digits in a column
LABEL_W = 24.0  # question number left of the bubbles
ROLL_DIGITS = 8
MATCH_PROMPT_MIN = 22.0  # room left of a matching row's bubbles for its number
NOTE_W = 44.0
HAND_ROW_MAX = 20  # higher scores get a digit grid

Select = Literal["one", "any"]
TextStyle = Literal["title", "heading", "body", "small", "label", "note", "bubble"]


@dataclass(frozen=True)
class Fiducial:
    """An ArUco marker: ``bits`` are its inner cells, row by row from the top (1 = white)."""

    marker_id: int
    x: float
    y: float
    size: float
    bits: tuple[str, ...]

    def corners(self) -> tuple[tuple[float, float], ...]:
        """Outer corners in OpenCV's order (top-left, top-right, bottom-right, bottom-left)."""
        s = self.size
        return ((self.x, self.y + s), (self.x + s, self.y + s), (self.x + s, self.y),
                (self.x, self.y))


@dataclass(frozen=True)
class QrBox:
    x: float
    y: float
    size: float
    payload: str


@dataclass(frozen=True)
class Text:
    x: float
    y: float  # baseline
    text: str
    style: TextStyle = "body"
    align: Literal["left", "centre", "right"] = "left"
    max_width: float | None = None  # the renderer shortens longer text with an ellipsis


@dataclass(frozen=True)
class Box:
    x: float
    y: float
    w: float
    h: float
    line: float = 0.6


@dataclass(frozen=True)
class Bubble:
    x: float  # centre
    y: float
    r: float
    label: str  # printed inside
    value: str  # what filling it means: an option letter, a digit, "-", a score


@dataclass(frozen=True)
class Row:
    """Bubbles read together; ``select`` says whether one or any may be filled."""

    key: str  # "7", "7.sign", "7.d2", "7.m3", "roll.d1"
    bubbles: tuple[Bubble, ...]
    select: Select

    def bounds(self) -> tuple[float, float, float, float]:
        return _bounds_of(self.bubbles)


BlockKind = Literal["single", "multiple", "numeric", "matching", "hand", "roll"]


@dataclass(frozen=True)
class Block:
    """One question's part of a page (or the roll-number grid): its rows and its crop box.

    A numeric block's rows are the sign (when the grid has one), then one row per digit column
    (integer digits first); ``int_digits`` says where the decimal point falls. A matching
    question too long for one column continues in further blocks; ``first_row`` is the index
    of this block's first pair.
    """

    kind: BlockKind
    number: int | None  # question number; None for the roll-number grid
    rows: tuple[Row, ...]
    box: tuple[float, float, float, float]  # x0, y0, x1, y1 around everything it prints
    int_digits: int = 0
    frac_digits: int = 0
    sign: bool = False
    first_row: int = 0


@dataclass(frozen=True)
class SheetPage:
    page: int  # 1-based
    pages: int
    fiducials: tuple[Fiducial, ...]
    qr: QrBox
    texts: tuple[Text, ...]
    boxes: tuple[Box, ...]
    blocks: tuple[Block, ...]
    dots: tuple[tuple[float, float], ...] = ()  # decimal points of digit grids


@dataclass(frozen=True)
class SheetLayout:
    paper_id: str
    copy_id: str
    title: str
    pages: tuple[SheetPage, ...]
    anonymous: bool = False

    def blocks_of(self, number: int) -> list[tuple[int, Block]]:
        """(page, block) of question ``number``, in order."""
        return [(p.page, b) for p in self.pages for b in p.blocks if b.number == number]


@dataclass(frozen=True)
class SheetId:
    paper_id: str
    copy_id: str
    page: int
    pages: int


# --- the frame ------------------------------------------------------------------------------


def fiducials() -> tuple[Fiducial, ...]:
    """The four corner markers, the same on every page."""
    lo, hi_x, hi_y = MARKER_INSET, PAGE_W - MARKER_INSET - MARKER_SIZE, \
        PAGE_H - MARKER_INSET - MARKER_SIZE
    spots = {0: (lo, hi_y), 1: (hi_x, hi_y), 2: (hi_x, lo), 3: (lo, lo)}
    return tuple(Fiducial(i, x, y, MARKER_SIZE, _MARKER_BITS[i]) for i, (x, y) in spots.items())


def qr_payload(paper_id: str, copy_id: str, page: int, pages: int) -> str:
    """What a page's QR code says: ``QZS1 <paper> <copy> <page>/<pages>`` (ids %-quoted)."""
    return f"{QR_PREFIX} {quote(paper_id, safe='')} {quote(copy_id, safe='')} {page}/{pages}"


def parse_qr_payload(text: str) -> SheetId | None:
    """The page a QR code names, or None when it is not a quizgen answer sheet's."""
    parts = text.strip().split(" ")
    if len(parts) != 4 or parts[0] != QR_PREFIX:
        return None
    page_s, _, pages_s = parts[3].partition("/")
    if not (page_s.isdigit() and pages_s.isdigit()):
        return None
    page, pages = int(page_s), int(pages_s)
    if not 1 <= page <= pages:
        return None
    return SheetId(unquote(parts[1]), unquote(parts[2]), page, pages)


# --- flowing the questions into columns -----------------------------------------------------


_Built = tuple[Block, list[Text], list[Box], list[tuple[float, float]]]


@dataclass
class _Piece:
    """A block not yet placed: drawn relative to its top-left corner (y grows downward)."""

    height: float
    width: float
    build: Callable[[float, float], _Built]
    full_width: bool = False


@dataclass
class _Page:
    texts: list[Text] = field(default_factory=list)
    boxes: list[Box] = field(default_factory=list)
    blocks: list[Block] = field(default_factory=list)
    dots: list[tuple[float, float]] = field(default_factory=list)


def _bounds_of(bubbles: tuple[Bubble, ...]) -> tuple[float, float, float, float]:
    return (min(b.x - b.r for b in bubbles), min(b.y - b.r for b in bubbles),
            max(b.x + b.r for b in bubbles), max(b.y + b.r for b in bubbles))


def _row_bubbles(x: float, y: float, labels: list[str], values: list[str],
                 per_line: int) -> tuple[list[Bubble], int]:
    out = []
    for i, (lab, val) in enumerate(zip(labels, values, strict=True)):
        line, pos = divmod(i, per_line)
        out.append(Bubble(x + pos * PITCH_X, y - line * ROW_H, BUBBLE_R, lab, val))
    return out, max(1, -(-len(labels) // per_line))


def _choice_piece(q: CopyQuestion) -> _Piece:
    labels = [o.label for o in q.options]
    per_line = max(1, int((COLUMN_W - LABEL_W - 4) // PITCH_X))
    lines = max(1, -(-len(labels) // per_line))
    note = q.kind == "multiple"
    beside = LABEL_W + min(len(labels), per_line) * PITCH_X + 4 + NOTE_W <= COLUMN_W
    height = lines * ROW_H + (9.0 if note and not beside else 0.0) + 2.0

    def build(x: float, top: float) -> _Built:
        y = top - ROW_H / 2
        bx = x + LABEL_W + BUBBLE_R
        bubbles, _ = _row_bubbles(bx, y, labels, labels, per_line)
        texts = [Text(x + LABEL_W - 8, y - 3.2, str(q.number), "label", "right")]
        if note and beside:
            texts.append(Text(bx + (len(labels) - 1) * PITCH_X + BUBBLE_R + 4, y - 2.5,
                              "all that apply", "note"))
        elif note:
            texts.append(Text(bx - BUBBLE_R, y - (lines - 1) * ROW_H - BUBBLE_R - 8.5,
                              "mark all that apply", "note"))
        row = Row(str(q.number), tuple(bubbles), "any" if q.kind == "multiple" else "one")
        box = (x, top - height, x + COLUMN_W, top)
        return Block(q.kind, q.number, (row,), box), texts, [], []

    return _Piece(height, COLUMN_W, build)


def _numeric_piece(q: CopyQuestion) -> _Piece:
    key = q.numeric
    sign, int_digits, frac_digits = (key.sign, key.int_digits, key.frac_digits) if key \
        else (True, 4, 2)
    int_digits = max(int_digits, 1)
    ncols = int(sign) + int_digits + frac_digits
    width = LABEL_W + 2 + ncols * GRID_X + (6.0 if frac_digits else 0.0)
    if width > COLUMN_W:
        raise RenderError(f"question {q.number}: a digit grid of {ncols} columns does not fit "
                          f"the answer sheet (at most {int((COLUMN_W - LABEL_W - 8) // GRID_X)})")
    write_h = 16.0
    height = 4 + write_h + 10 * GRID_Y + 6

    def build(x: float, top: float) -> _Built:
        texts = [Text(x + LABEL_W - 8, top - 14, str(q.number), "label", "right")]
        boxes: list[Box] = []
        dots: list[tuple[float, float]] = []
        rows: list[Row] = []
        cx = x + LABEL_W + 2 + GRID_X / 2
        y0 = top - 4 - write_h - GRID_Y / 2
        if sign:
            rows.append(Row(f"{q.number}.sign", (Bubble(cx, y0, BUBBLE_R, "\u2212", "-"),),
                            "one"))
            texts.append(Text(cx, top - 4 - write_h + 4, "\u00b1", "small", "centre"))
            cx += GRID_X
        for d in range(int_digits + frac_digits):
            if d == int_digits:
                dots.append((cx - GRID_X / 2 + 3, top - 4 - write_h + 2))
                cx += 6.0
            boxes.append(Box(cx - GRID_X / 2 + 1, top - 4 - write_h + 1, GRID_X - 2,
                             write_h - 2, 0.5))
            bubbles = tuple(Bubble(cx, y0 - v * GRID_Y, BUBBLE_R, str(v), str(v))
                            for v in range(10))
            rows.append(Row(f"{q.number}.d{d + 1}", bubbles, "one"))
            cx += GRID_X
        box = (x, top - height, x + COLUMN_W, top)
        block = Block("numeric", q.number, tuple(rows), box, int_digits, frac_digits, sign)
        return block, texts, boxes, dots

    return _Piece(height, COLUMN_W, build)


def _plain(text: str) -> str:
    """A prompt as one plain line: formulas become an ellipsis (the paper prints them)."""
    out = re.sub(r"\$\$.*?\$\$|\$.*?\$", "\u2026", text, flags=re.S)
    return " ".join(re.sub(r"[*_`#>]", "", out).split())


def _match_per_line(q: CopyQuestion) -> int:
    return max(1, int((COLUMN_W - LABEL_W - MATCH_PROMPT_MIN) // PITCH_X))


def _match_row_h(mrow: MatchRow, per_line: int) -> float:
    return ROW_H * max(1, -(-len(mrow.labels) // per_line))


def _matching_pieces(q: CopyQuestion) -> list[_Piece]:
    per_line = _match_per_line(q)
    room = CONTENT_TOP - CONTENT_BOTTOM - 20
    pieces: list[_Piece] = []
    start = 0
    rows = list(q.matching)
    while start < len(rows):
        end, height = start, 14.0
        while end < len(rows) and (end == start or
                                   height + _match_row_h(rows[end], per_line) <= room):
            height += _match_row_h(rows[end], per_line)
            end += 1
        pieces.append(_Piece(height, COLUMN_W,
                             _matching_builder(q, rows[start:end], start, height, per_line)))
        start = end
    return pieces


def _matching_builder(q: CopyQuestion, chunk: list[MatchRow], start: int, height: float,
                      per_line: int) -> Callable[[float, float], _Built]:
    def build(x: float, top: float) -> _Built:
        head = f"{q.number}" if start == 0 else f"{q.number}\u2026"
        texts = [Text(x + LABEL_W - 8, top - 10, head, "label", "right"),
                 Text(x + LABEL_W, top - 10, "one letter per line", "note")]
        out: list[Row] = []
        y = top - 14 - ROW_H / 2
        for k, mrow in enumerate(chunk):
            labels = list(mrow.labels)
            n_first = min(len(labels), per_line)
            bx = x + COLUMN_W - (n_first - 1) * PITCH_X - BUBBLE_R - 2
            texts.append(Text(x + LABEL_W, y - 3, f"{start + k + 1}. {_plain(mrow.prompt)}",
                              "small", max_width=bx - BUBBLE_R - 3 - x - LABEL_W))
            bubbles, _ = _row_bubbles(bx, y, labels, labels, per_line)
            out.append(Row(f"{q.number}.m{start + k + 1}", tuple(bubbles), "one"))
            y -= _match_row_h(mrow, per_line)
        box = (x, top - height, x + COLUMN_W, top)
        return Block("matching", q.number, tuple(out), box, first_row=start), texts, [], []

    return build


def _hand_piece(q: CopyQuestion) -> _Piece:
    top_score = q.hand_max if q.hand_max is not None else max(1, math.ceil(q.marks))
    if top_score > HAND_ROW_MAX:
        return _hand_grid_piece(q, top_score)
    values = [str(v) for v in range(top_score + 1)]
    per_line = max(1, int((COLUMN_W - LABEL_W - 4) // PITCH_X))
    lines = max(1, -(-len(values) // per_line))
    height = 12.0 + lines * ROW_H + 2

    def build(x: float, top: float) -> _Built:
        texts = [Text(x + LABEL_W - 8, top - 9, str(q.number), "label", "right"),
                 Text(x + LABEL_W, top - 9, "marked by hand: score", "note")]
        bx = x + LABEL_W + BUBBLE_R
        bubbles, _ = _row_bubbles(bx, top - 12 - ROW_H / 2, values, values, per_line)
        row = Row(str(q.number), tuple(bubbles), "one")
        box = (x, top - height, x + COLUMN_W, top)
        return Block("hand", q.number, (row,), box), texts, [], []

    return _Piece(height, COLUMN_W, build)


def _hand_grid_piece(q: CopyQuestion, top_score: int) -> _Piece:
    """A score too high for one row of bubbles: a digit column per decimal place."""
    ndigits = len(str(top_score))
    height = 12.0 + 10 * GRID_Y + 4

    def build(x: float, top: float) -> _Built:
        texts = [Text(x + LABEL_W - 8, top - 9, str(q.number), "label", "right"),
                 Text(x + LABEL_W, top - 9, f"marked by hand: score "
                      f"(0\u2013{top_score}), by digit", "note",
                      max_width=COLUMN_W - LABEL_W)]
        rows = []
        for d in range(ndigits):
            cx = x + LABEL_W + BUBBLE_R + d * GRID_X
            bubbles = tuple(Bubble(cx, top - 12 - GRID_Y / 2 - v * GRID_Y, BUBBLE_R, str(v),
                                   str(v)) for v in range(10))
            rows.append(Row(f"{q.number}.d{d + 1}", bubbles, "one"))
        box = (x, top - height, x + COLUMN_W, top)
        return Block("hand", q.number, tuple(rows), box, int_digits=ndigits), texts, [], []

    return _Piece(height, COLUMN_W, build)


def _pieces(copy: ExamCopy) -> list[_Piece]:
    out: list[_Piece] = []
    for q in copy.questions:
        if q.kind in ("single", "multiple"):
            out.append(_choice_piece(q))
        elif q.kind == "numeric":
            out.append(_numeric_piece(q))
        elif q.kind == "matching":
            out.extend(_matching_pieces(q))
        else:
            out.append(_hand_piece(q))
    return out


def _header(page: _Page, title: str, copy: ExamCopy, paper_id: str, roll_digits: int) -> float:
    """Page 1's heading, the student's identity or the roll-number grid; returns the top left."""
    x0 = CONTENT_X0 + MARKER_SIZE
    top = PAGE_H - MARKER_INSET - 12
    page.texts.append(Text(x0, top, title, "title", max_width=QR_X - x0 - 10))
    page.texts.append(Text(x0, top - 16, "ANSWER SHEET", "heading"))
    y = CONTENT_TOP - 6
    if copy.student_id is not None or copy.student_name is not None:
        page.texts.append(Text(CONTENT_X0, y - 10, "Name:", "body"))
        page.texts.append(Text(CONTENT_X0 + 40, y - 10, copy.student_name or "", "heading",
                               max_width=260))
        page.texts.append(Text(CONTENT_X0 + 310, y - 10, "ID:", "body"))
        page.texts.append(Text(CONTENT_X0 + 330, y - 10, copy.student_id or "", "heading",
                               max_width=CONTENT_X1 - CONTENT_X0 - 330))
        page.texts.append(Text(CONTENT_X0, y - 28, "Signature: " + "_" * 40, "body"))
        y -= 40
    else:
        page.texts.append(Text(CONTENT_X0, y - 10, "Name: " + "_" * 44, "body"))
        page.texts.append(Text(CONTENT_X0, y - 28, "Roll number: write it in the boxes, "
                               "then fill one bubble per column", "small"))
        gx = CONTENT_X0 + GRID_X / 2
        gtop = y - 34
        rows = []
        page_boxes = page.boxes
        for d in range(roll_digits):
            cx = gx + d * GRID_X
            page_boxes.append(Box(cx - GRID_X / 2 + 1, gtop - 15, GRID_X - 2, 14, 0.5))
            bubbles = tuple(Bubble(cx, gtop - 16 - GRID_Y / 2 - v * GRID_Y, BUBBLE_R, str(v),
                                   str(v)) for v in range(10))
            rows.append(Row(f"roll.d{d + 1}", bubbles, "one"))
        bottom = gtop - 16 - 10 * GRID_Y - 4
        page.blocks.append(Block("roll", None, tuple(rows),
                                 (CONTENT_X0, bottom, gx + roll_digits * GRID_X, gtop)))
        y = bottom - 6
    page.texts.append(Text(CONTENT_X0, y - 8, "Fill bubbles completely with a dark pen. Do not "
                           "tick or cross. To change an answer, erase completely.", "small"))
    page.texts.append(Text(CONTENT_X0, y - 18, f"paper {paper_id} \u00b7 copy {copy.copy_id}"
                           + (f" \u00b7 set {copy.set_letter}" if copy.set_letter else ""),
                           "small", max_width=CONTENT_X1 - CONTENT_X0))
    return y - 26


def layout_copy(paper_id: str, title: str, copy: ExamCopy, *,
                roll_digits: int = ROLL_DIGITS) -> SheetLayout:
    """Every page of ``copy``'s answer sheet; as many pages as its questions need."""
    pages: list[_Page] = [_Page()]
    top = _header(pages[0], title, copy, paper_id, roll_digits)
    col = 0
    y = top
    for piece in _pieces(copy):
        moves = 0
        while y - piece.height < CONTENT_BOTTOM:
            moves += 1
            if moves > COLUMNS + 1:
                raise RenderError("a question's answer area is taller than a sheet page")
            col += 1
            if col >= COLUMNS:
                pages.append(_Page())
                col = 0
                top = CONTENT_TOP
            y = top
        x = CONTENT_X0 + col * (COLUMN_W + COLUMN_GAP)
        block, texts, boxes, dots = piece.build(x, y)
        page = pages[-1]
        page.blocks.append(block)
        page.texts.extend(texts)
        page.boxes.extend(boxes)
        page.dots.extend(dots)
        y -= piece.height + 6
    n = len(pages)
    frame = fiducials()
    out = []
    for k, p in enumerate(pages, start=1):
        foot = Text(PAGE_W / 2, MARKER_INSET + 10, f"{title} \u00b7 copy {copy.copy_id} "
                    f"\u00b7 answer sheet page {k} of {n}", "small", "centre",
                    max_width=PAGE_W - 2 * (MARKER_INSET + MARKER_SIZE + 10))
        texts = list(p.texts) + [foot]
        if k > 1:
            texts.insert(0, Text(CONTENT_X0 + MARKER_SIZE, PAGE_H - MARKER_INSET - 12,
                                 f"{title} \u2014 answer sheet, page {k}", "heading",
                                 max_width=QR_X - CONTENT_X0 - MARKER_SIZE - 10))
            who = copy.student_name or copy.student_id
            texts.insert(1, Text(CONTENT_X0 + MARKER_SIZE, PAGE_H - MARKER_INSET - 28,
                                 f"copy {copy.copy_id}" + (f" \u00b7 {who}" if who else ""),
                                 "small", max_width=QR_X - CONTENT_X0 - MARKER_SIZE - 10))
        qr = QrBox(QR_X, QR_Y, QR_SIZE, qr_payload(paper_id, copy.copy_id, k, n))
        out.append(SheetPage(k, n, frame, qr, tuple(texts), tuple(p.boxes), tuple(p.blocks),
                             tuple(p.dots)))
    anonymous = copy.student_id is None and copy.student_name is None
    return SheetLayout(paper_id, copy.copy_id, title, tuple(out), anonymous)


__all__ = [
    "ARUCO_DICTIONARY",
    "PAGE_H",
    "PAGE_W",
    "Block",
    "Box",
    "Bubble",
    "Fiducial",
    "QrBox",
    "Row",
    "SheetId",
    "SheetLayout",
    "SheetPage",
    "Text",
    "fiducials",
    "layout_copy",
    "parse_qr_payload",
    "qr_payload",
]

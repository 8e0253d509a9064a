"""One scanned page → which sheet page it is and the state of each of its bubbles.

The result (:class:`PageRead`) is plain data, cached in the results folder, so settling review
rows or re-marking never needs the images again.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

from quizgen.exam.manifest import ExamCopy
from quizgen.scan.locate import Gray, SheetNotFound, locate, read_qr, read_qr_anywhere
from quizgen.scan.marks import MarkState, classify
from quizgen.scan.measure import inner_radius, page_bubbles, sample
from quizgen.sheets.layout import SheetId, SheetLayout, SheetPage, parse_qr_payload

PageStatus = Literal["ok", "unreadable", "not-a-sheet", "other-paper", "unknown-copy",
                     "unknown-page"]


@dataclass
class PageRead:
    source: str  # FILE:PAGE
    status: PageStatus
    reason: str | None = None
    paper_id: str | None = None
    copy_id: str | None = None
    page: int | None = None
    pages: int | None = None
    states: dict[str, list[MarkState]] = field(default_factory=dict)
    darkness: dict[str, list[float]] = field(default_factory=dict)
    calibration: tuple[float, float, int] | None = None
    placed: str | None = None  # identified by the review file, not by the page's QR code

    def to_json(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items()}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> PageRead:
        cal = data.get("calibration")
        return cls(**{**data, "calibration": tuple(cal) if cal else None})


def read_marks(canon: Gray, page: SheetPage) -> tuple[dict[str, list[MarkState]],
                                                       dict[str, list[float]],
                                                       tuple[float, float, int]]:
    """Bubble states of a located page, by row key."""
    bubbles = page_bubbles(page)
    marks = classify(sample(canon, bubbles), inner_radius(bubbles),
                     [b.label for b in bubbles])
    states: dict[str, list[MarkState]] = {}
    dark: dict[str, list[float]] = {}
    k = 0
    for blk in page.blocks:
        for row in blk.rows:
            n = len(row.bubbles)
            states[row.key] = list(marks.states[k:k + n])
            dark[row.key] = [round(float(v), 3) for v in marks.darkness[k:k + n]]
            k += n
    cal = marks.calibration
    return states, dark, (round(cal.empty, 4), round(cal.filled, 4), cal.marks)


def read_page(source: str, gray: Gray, paper_id: str,
              layout_of: Callable[[str], SheetLayout | None],
              on_canon: Callable[[PageRead, Gray, SheetPage], None] | None = None,
              assume: tuple[str, int] | None = None) -> PageRead:
    """Locate, identify and read one page image. ``layout_of(copy_id)`` is None for a copy the
    paper does not have; ``on_canon`` sees the upright page (crops for review). ``assume``
    (copy id, sheet page): the page an instructor said this is, used when its QR code cannot
    be read."""
    try:
        located = locate(gray)
    except SheetNotFound as exc:
        if exc.markers == 0 and read_qr_anywhere(gray) is None:
            return PageRead(source, "not-a-sheet", "no corner marker and no QR code: not an "
                            "answer sheet page")
        return PageRead(source, "unreadable", f"no answer sheet found: {exc}")
    text = read_qr(located, gray)
    sid = parse_qr_payload(text) if text is not None else None
    placed = None
    if sid is None and assume is not None and layout_of(assume[0]) is not None:
        layout = layout_of(assume[0])
        assert layout is not None
        sid = SheetId(paper_id, assume[0], assume[1], len(layout.pages))
        placed = "by hand"
    if text is None and sid is None:
        return PageRead(source, "unreadable", "the page's QR code cannot be read")
    if sid is None:
        return PageRead(source, "unreadable", "the QR code is not a quizgen answer sheet's")

    def found(status: PageStatus, reason: str | None) -> PageRead:
        return PageRead(source, status, reason, sid.paper_id, sid.copy_id, sid.page, sid.pages)

    if sid.paper_id != paper_id:
        return found("other-paper", f"a page of paper {sid.paper_id!r}, not {paper_id!r}")
    layout = layout_of(sid.copy_id)
    if layout is None:
        return found("unknown-copy", f"copy {sid.copy_id!r} is not in the manifest")
    if sid.page > len(layout.pages) or sid.pages != len(layout.pages):
        return found("unknown-page", f"page {sid.page}/{sid.pages} does not match copy "
                     f"{sid.copy_id}'s {len(layout.pages)}-page sheet")
    sheet_page = layout.pages[sid.page - 1]
    states, dark, cal = read_marks(located.canon, sheet_page)
    read = found("ok", None)
    read.states, read.darkness, read.calibration = states, dark, cal
    read.placed = placed
    if on_canon is not None:
        on_canon(read, located.canon, sheet_page)
    return read


def copy_layouts(paper_id: str, title: str,
                 copies: dict[str, ExamCopy]) -> Callable[[str], SheetLayout | None]:
    """``layout_of`` for :func:`read_page`: each copy's layout computed once, when first seen."""
    from quizgen.sheets.layout import layout_copy

    cache: dict[str, SheetLayout] = {}

    def layout_of(copy_id: str) -> SheetLayout | None:
        if copy_id not in copies:
            return None
        if copy_id not in cache:
            cache[copy_id] = layout_copy(paper_id, title, copies[copy_id])
        return cache[copy_id]

    return layout_of


__all__ = ["PageRead", "PageStatus", "copy_layouts", "read_marks", "read_page"]

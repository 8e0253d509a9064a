"""The answer sheet's layout: what the data promises the renderer and the scanner."""

from __future__ import annotations

import itertools

import cv2
import numpy as np
import pytest
from tests.sheet_fixtures import PAPER_ID, TITLE, sample_copy

from quizgen.errors import RenderError
from quizgen.exam.manifest import CopyOption, CopyQuestion, ExamCopy, NumericKey
from quizgen.sheets.layout import (
    CONTENT_BOTTOM,
    MARKER_CELLS,
    PAGE_H,
    PAGE_W,
    SheetLayout,
    fiducials,
    layout_copy,
    parse_qr_payload,
    qr_payload,
)
from quizgen.sheets.pdf import sheet_pdf, sheets_pdf


def _all_bubbles(layout: SheetLayout) -> list[tuple[int, float, float, float]]:
    return [(p.page, b.x, b.y, b.r) for p in layout.pages for blk in p.blocks
            for row in blk.rows for b in row.bubbles]


def test_marker_bits_are_opencvs_dictionary() -> None:
    d = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50)
    for f in fiducials():
        img = cv2.aruco.generateImageMarker(d, f.marker_id, MARKER_CELLS)
        bits = tuple("".join("1" if v > 127 else "0" for v in row) for row in img[1:5, 1:5])
        assert bits == f.bits


@pytest.mark.parametrize("seed,anonymous", [(0, False), (1, True), (2, False)])
def test_one_row_per_question_with_its_options(seed: int, anonymous: bool) -> None:
    copy = sample_copy(seed, anonymous=anonymous)
    layout = layout_copy(PAPER_ID, TITLE, copy)
    for q in copy.questions:
        blocks = [b for _, b in layout.blocks_of(q.number)]
        assert blocks, q.number
        rows = [r for b in blocks for r in b.rows]
        if q.kind in ("single", "multiple"):
            assert len(rows) == 1
            assert [b.value for b in rows[0].bubbles] == [o.label for o in q.options]
            assert rows[0].select == ("any" if q.kind == "multiple" else "one")
        elif q.kind == "numeric":
            assert q.numeric is not None
            digits = [r for r in rows if not r.key.endswith(".sign")]
            assert len(digits) == max(1, q.numeric.int_digits) + q.numeric.frac_digits
            assert all([b.value for b in r.bubbles] == list("0123456789") for r in digits)
            assert any(r.key.endswith(".sign") for r in rows) == q.numeric.sign
        elif q.kind == "matching":
            assert len(rows) == len(q.matching)
            for r, m in zip(rows, q.matching, strict=True):
                assert tuple(b.value for b in r.bubbles) == m.labels
        else:
            assert [b.value for b in rows[0].bubbles] == [str(v) for v in
                                                          range((q.hand_max or 1) + 1)]
    roll = [b for p in layout.pages for b in p.blocks if b.kind == "roll"]
    assert len(roll) == (1 if anonymous else 0)


@pytest.mark.parametrize("n", [1, 24, 150])
def test_bubbles_never_overlap_and_stay_inside_the_frame(n: int) -> None:
    layout = layout_copy(PAPER_ID, TITLE, sample_copy(5, n_questions=n, anonymous=True))
    bubbles = _all_bubbles(layout)
    frame = fiducials()
    for page, group in itertools.groupby(sorted(bubbles), key=lambda b: b[0]):
        pts = np.array([(x, y) for _, x, y, _ in group])
        d = np.hypot(pts[:, None, 0] - pts[None, :, 0], pts[:, None, 1] - pts[None, :, 1])
        d[np.arange(len(pts)), np.arange(len(pts))] = np.inf
        assert d.min() >= 12.0, page
        assert pts[:, 1].min() - 5 >= CONTENT_BOTTOM
        for f in frame:  # nothing inside a marker's quiet zone
            inside = ((pts[:, 0] > f.x - 12) & (pts[:, 0] < f.x + f.size + 12)
                      & (pts[:, 1] > f.y - 12) & (pts[:, 1] < f.y + f.size + 12))
            assert not inside.any()
    assert all(0 < x < PAGE_W and 0 < y < PAGE_H for _, x, y, _ in bubbles)
    assert len(layout.pages) == (1 if n <= 24 else len(layout.pages))
    pages = {p.qr.payload for p in layout.pages}
    assert len(pages) == len(layout.pages)


def test_qr_payload_round_trips_odd_ids() -> None:
    for paper, copy in [("p", "c"), ("my paper/2026", "Ünï 7 %"), ("a b", "x/y:z")]:
        sid = parse_qr_payload(qr_payload(paper, copy, 2, 3))
        assert sid is not None
        assert (sid.paper_id, sid.copy_id, sid.page, sid.pages) == (paper, copy, 2, 3)
    assert parse_qr_payload("https://example.org") is None
    assert parse_qr_payload("QZS1 p c 4/3") is None


def test_a_digit_grid_too_wide_is_an_error() -> None:
    q = CopyQuestion(number=1, item_id="x", kind="numeric", marks=1,
                     numeric=NumericKey(value="1", lower="1", upper="1", sign=True,
                                        int_digits=12, frac_digits=6))
    with pytest.raises(RenderError, match="digit grid"):
        layout_copy("p", "t", ExamCopy(copy_id="c", seed=1, questions=(q,)))


def test_pdf_is_deterministic_and_has_the_layouts_pages() -> None:
    import pypdfium2 as pdfium

    copy = sample_copy(3, n_questions=60)
    a, b = sheet_pdf(PAPER_ID, TITLE, copy), sheet_pdf(PAPER_ID, TITLE, copy)
    assert a == b
    layout = layout_copy(PAPER_ID, TITLE, copy)
    assert len(pdfium.PdfDocument(a)) == len(layout.pages)
    many = sheets_pdf([layout, layout_copy(PAPER_ID, TITLE, sample_copy(4))])
    assert len(pdfium.PdfDocument(many)) == len(layout.pages) + 1


def test_pdf_prints_ink_where_the_layout_puts_bubbles_and_none_inside_them() -> None:
    """Rendered at 150 dpi, every bubble's outline is inked and its centre nearly blank."""
    import pypdfium2 as pdfium

    copy = ExamCopy(copy_id="c1", seed=1, student_id="42", student_name="Ada",
                    questions=tuple(CopyQuestion(number=k + 1, item_id=f"i{k}", kind="single",
                                                 marks=1, options=tuple(
                                                     CopyOption(label=lab) for lab in "ABCD"))
                                    for k in range(10)))
    layout = layout_copy("p", "t", copy)
    img = np.asarray(pdfium.PdfDocument(sheet_pdf("p", "t", copy))[0]
                     .render(scale=150 / 72, grayscale=True).to_numpy())
    img = img if img.ndim == 2 else img[..., 0]
    s = 150 / 72
    for _, x, y, r in _all_bubbles(layout):
        cx, cy = x * s, (PAGE_H - y) * s
        ring = [img[int(round(cy + r * s * np.sin(t))), int(round(cx + r * s * np.cos(t)))]
                for t in np.linspace(0, 2 * np.pi, 24, endpoint=False)]
        assert np.mean(np.array(ring) < 230) > 0.5
        yy, xx = np.mgrid[-4:5, -4:5]
        disc = img[int(cy) - 4:int(cy) + 5, int(cx) - 4:int(cx) + 5][(xx**2 + yy**2) <= 9]
        assert disc.mean() > 180

"""Sampling every bubble's inner disc in the canonical raster, against the paper around it.

The paper's brightness is estimated per neighbourhood (a coarse maximum filter), so uneven
light, shadows and a grey or tinted scan read the same as a flat white page; a pixel's
*darkness* is ``1 − value / paper``. Each bubble contributes a square patch of darkness around
its centre, in layout order; :mod:`quizgen.scan.marks` reads the disc of :data:`INNER` of its
radius (inside the printed outline).
"""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt

from quizgen.scan.locate import SCALE, Gray, to_canon
from quizgen.sheets.layout import Bubble, SheetPage

INNER = 0.72
BG_STEP = 8  # the paper estimate is computed on an image this many times smaller


def paper_level(canon: Gray) -> npt.NDArray[np.float32]:
    """The paper's brightness around every point, on a grid BG_STEP times coarser."""
    h, w = (n // BG_STEP for n in canon.shape)
    small = cv2.resize(canon[:h * BG_STEP, :w * BG_STEP], (w, h), interpolation=cv2.INTER_AREA)
    bg = cv2.dilate(small, np.ones((5, 5), np.uint8))
    bg = cv2.blur(bg, (3, 3))
    out: npt.NDArray[np.float32] = np.maximum(bg.astype(np.float32), np.float32(24.0))
    return out


def page_bubbles(page: SheetPage) -> list[Bubble]:
    """A page's bubbles in layout order (block by block, row by row)."""
    return [b for blk in page.blocks for row in blk.rows for b in row.bubbles]


def sample(canon: Gray, bubbles: list[Bubble]) -> npt.NDArray[np.float32]:
    """Darkness around each bubble: a square patch per bubble, centred on it, side 2·R + 1
    pixels with R the bubble's radius in canonical pixels (all bubbles one size)."""
    if not bubbles:
        return np.zeros((0, 1, 1), np.float32)
    half = int(np.ceil(bubbles[0].r * SCALE))
    yy, xx = np.mgrid[-half:half + 1, -half:half + 1]
    centres = np.array([to_canon(b.x, b.y) for b in bubbles])
    cx = np.rint(centres[:, 0]).astype(np.intp)
    cy = np.rint(centres[:, 1]).astype(np.intp)
    h, w = canon.shape
    ys = np.clip(cy[:, None, None] + yy[None], 0, h - 1)
    xs = np.clip(cx[:, None, None] + xx[None], 0, w - 1)
    values = canon[ys, xs].astype(np.float32)
    bg = paper_level(canon)
    bh, bw = bg.shape
    level = bg[np.clip(cy // BG_STEP, 0, bh - 1), np.clip(cx // BG_STEP, 0, bw - 1)]
    dark = 1.0 - values / level[:, None, None]
    out: npt.NDArray[np.float32] = np.clip(dark, 0.0, 1.0).astype(np.float32)
    return out


def inner_radius(bubbles: list[Bubble]) -> float:
    """Radius in canonical pixels of the disc a bubble is read on (inside its outline)."""
    return bubbles[0].r * INNER * SCALE if bubbles else 1.0


def crop(canon: Gray, box: tuple[float, float, float, float], margin: float = 4.0) -> Gray:
    """The canonical raster inside a layout box (points), for a reviewer."""
    x0, y0, x1, y1 = box
    px0, py1 = to_canon(x0 - margin, y0 - margin)
    px1, py0 = to_canon(x1 + margin, y1 + margin)
    h, w = canon.shape
    return canon[max(0, int(py0)):min(h, int(py1)), max(0, int(px0)):min(w, int(px1))]


__all__ = ["INNER", "crop", "inner_radius", "page_bubbles", "paper_level", "sample"]

"""From the ink inside each bubble to filled / empty / unclear, calibrated on the sheet itself.

Pure maths on arrays (numpy only): the adapter (:mod:`quizgen.scan.measure`) samples every
bubble's inner disc as per-pixel *darkness* (0 = the paper around it, 1 = black). A page's
empty bubbles (most of them: printed outline and grey letter only) set the empty level ``e``;
its clear marks set the filled level ``f``. A bubble is

- **filled** when its mean darkness is at least 60 % of the way from ``e`` to ``f``, at least
  60 % of its disc is inked, at most 30 % of it is left nearly blank, *and* the ink is solid:
  at least 55 % of the disc stays inked after an erosion by a disc of 2.5 pixels (1.25 pt).
  A pen's stroke is narrower than that, so a tick or a cross, however dark, erodes away and is
  unclear, while a filled bubble keeps its core;
- **empty** when it is within 12 % of ``e`` and at most a quarter of its disc is inked;
- **unclear** otherwise: a light mark, the remains of an erasure, a tick or a cross. Unclear
  marks are never guessed; the question goes to review.

Thresholds are relative to the sheet, so a light-handed student, a dark scan or uneven light
moves ``e`` and ``f`` together. With no clear mark on the page, ``f`` defaults to ``e + 0.6``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

MarkState = Literal["filled", "empty", "unclear"]

FILLED_T = 0.60
FILLED_COVER = 0.60
FILLED_HOLES = 0.30
FILLED_SOLID = 0.55
ERODE_RADIUS = 2.5  # canonical pixels
EMPTY_T = 0.12
EMPTY_COVER = 0.25
CLEAR_MARK = 0.22  # darkness above e that counts a bubble towards the filled level
MIN_SPAN = 0.30
DEFAULT_SPAN = 0.60


@dataclass(frozen=True)
class Calibration:
    empty: float  # e: mean darkness of an empty bubble on this sheet
    filled: float  # f: mean darkness of a clear mark on this sheet
    marks: int  # clear marks the filled level was taken from

    @property
    def span(self) -> float:
        return max(self.filled - self.empty, MIN_SPAN)


@dataclass(frozen=True)
class BubbleMarks:
    """Every bubble of a page in layout order: state, mean darkness, inked share of its disc."""

    states: tuple[MarkState, ...]
    darkness: npt.NDArray[np.float32]
    cover: npt.NDArray[np.float32]
    holes: npt.NDArray[np.float32]
    solid: npt.NDArray[np.float32]
    calibration: Calibration


def calibrate(mean: npt.NDArray[np.float32]) -> Calibration:
    """The sheet's empty and filled levels from every bubble's mean darkness."""
    if mean.size == 0:
        return Calibration(0.0, DEFAULT_SPAN, 0)
    e = float(np.percentile(mean, 30))
    clear = mean[mean > e + CLEAR_MARK]
    if clear.size == 0:
        return Calibration(e, e + DEFAULT_SPAN, 0)
    return Calibration(e, float(np.median(clear)), int(clear.size))


def _disc_mask(size: int, radius: float) -> npt.NDArray[np.bool_]:
    half = size // 2
    yy, xx = np.mgrid[-half:half + 1, -half:half + 1]
    return np.asarray(xx**2 + yy**2 <= radius**2)


def _erode(ink: npt.NDArray[np.bool_], radius: float) -> npt.NDArray[np.bool_]:
    """Binary erosion of every patch (axis 0) by a disc: a pixel stays inked only if every
    pixel within ``radius`` is inked (outside the patch counts as blank)."""
    r = int(np.floor(radius))
    n, h, w = ink.shape
    padded = np.zeros((n, h + 2 * r, w + 2 * r), np.bool_)
    padded[:, r:r + h, r:r + w] = ink
    out = ink.copy()
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            if dx * dx + dy * dy <= radius * radius and (dx or dy):
                out &= padded[:, r + dy:r + dy + h, r + dx:r + dx + w]
    return out


def classify(patches: npt.NDArray[np.float32], inner_radius: float) -> BubbleMarks:
    """States of every bubble from its darkness patch (see :func:`quizgen.scan.measure.sample`),
    read on the centred disc of ``inner_radius`` pixels."""
    n = patches.shape[0]
    if n == 0:
        z = np.zeros(0, np.float32)
        return BubbleMarks((), z, z, z, z, calibrate(z))
    disc = _disc_mask(patches.shape[1], inner_radius)
    pix = patches[:, disc]
    mean = pix.mean(axis=1).astype(np.float32)
    cal = calibrate(mean)
    span = cal.span
    ink = patches > cal.empty + 0.45 * span
    cover = ink[:, disc].mean(axis=1).astype(np.float32)
    holes = (pix < cal.empty + 0.30 * span).mean(axis=1).astype(np.float32)
    # erode only the patches that could be filled (the others are empty or plainly unclear)
    solid = np.zeros(n, np.float32)
    t = (mean - cal.empty) / span
    maybe = (t >= FILLED_T) & (cover >= FILLED_COVER) & (holes <= FILLED_HOLES)
    if maybe.any():
        solid[maybe] = _erode(ink[maybe], ERODE_RADIUS)[:, disc].mean(axis=1)
    states: list[MarkState] = []
    for ti, ci, mi, si in zip(t.tolist(), cover.tolist(), maybe.tolist(), solid.tolist(),
                              strict=True):
        if mi and si >= FILLED_SOLID:
            states.append("filled")
        elif ti < EMPTY_T and ci <= EMPTY_COVER:
            states.append("empty")
        else:
            states.append("unclear")
    return BubbleMarks(tuple(states), mean, cover, holes, solid, cal)


__all__ = ["BubbleMarks", "Calibration", "MarkState", "calibrate", "classify"]

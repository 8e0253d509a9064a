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
- **empty** when it is within 12 % of its empty level (``e``, or the level of the sheet's
  empty bubbles printed with the same letter: letters differ in ink), at most a quarter of its disc is inked, and
  its faint ink is scattered, not a patch: ``t + 0.2 b < 0.2``, where ``t`` is its darkness
  from the empty level (as a share of the way to ``f``) and ``b`` the share of its disc still
  10 % of that way after a Gaussian blur of 1.5 pixels. Blur averages a scanner's noise away
  but keeps the blotches an erasure leaves, so a faint erasure (blue ink, pencil) is told from
  an empty bubble on a noisy scan where its mean darkness alone is not enough;
- **unclear** otherwise: a light mark, the remains of an erasure, a tick or a cross. Unclear
  marks are never guessed; the question goes to review.

Thresholds are relative to the sheet, so a light-handed student, a dark scan or uneven light
moves ``e`` and ``f`` together. With no clear mark on the page, ``f`` defaults to ``e + 0.6``.
"""

from __future__ import annotations

from collections.abc import Sequence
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
FAINT_SIGMA = 1.5  # canonical pixels: the blur before the faint-ink share is measured
FAINT_T = 0.10  # share of the way from e to f that counts a blurred pixel as faintly inked
FAINT_WEIGHT = 0.2
FAINT_LIMIT = 0.2  # t + FAINT_WEIGHT * faint share must stay below this for "empty"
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


def _blur(patches: npt.NDArray[np.float32], sigma: float) -> npt.NDArray[np.float32]:
    """A separable Gaussian blur of every patch (axis 0), borders reflected."""
    r = int(round(sigma * 4))
    taps = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma) ** 2).astype(np.float32)
    taps /= taps.sum()
    out = patches.astype(np.float32)
    for axis in (1, 2):
        n = out.shape[axis]
        if n <= r:
            continue
        pad = [(0, 0), (0, 0), (0, 0)]
        pad[axis] = (r, r)
        padded = np.pad(out, pad, mode="reflect")
        acc = np.zeros_like(out)
        for k, w in enumerate(taps.tolist()):
            acc += w * (padded[:, k:k + n, :] if axis == 1 else padded[:, :, k:k + n])
        out = acc
    return out


def empty_levels(mean: npt.NDArray[np.float32], labels: Sequence[str] | None, e: float,
                 span: float, group: int = 4) -> npt.NDArray[np.float32]:
    """Each bubble's empty level: the median of the bubbles printed with the same label
    (letter or digit) that look empty by the sheet's own level (within ``EMPTY_T`` of ``e``:
    no mark counts) when there are at least ``group`` of them, else the sheet's ``e``. The
    printed letters differ in ink ("W" darker than "I"); on a light sheet (pencil, a span
    near its floor) that difference alone could pass the empty threshold."""
    out = np.full(mean.shape, e, np.float32)
    if labels is None:
        return out
    lab = np.asarray(list(labels))
    quiet = mean < e + EMPTY_T * span
    for name in set(lab.tolist()):
        idx = np.flatnonzero((lab == name) & quiet)
        if idx.size >= group:
            out[lab == name] = max(e, float(np.median(mean[idx])))
    return out


def classify(patches: npt.NDArray[np.float32], inner_radius: float,
             labels: Sequence[str] | None = None) -> BubbleMarks:
    """States of every bubble from its darkness patch (see :func:`quizgen.scan.measure.sample`),
    read on the centred disc of ``inner_radius`` pixels; ``labels`` (what is printed in each
    bubble) give each letter its own empty level."""
    n = patches.shape[0]
    if n == 0:
        z = np.zeros(0, np.float32)
        return BubbleMarks((), z, z, z, z, calibrate(z))
    disc = _disc_mask(patches.shape[1], inner_radius)
    pix = patches[:, disc]
    mean = pix.mean(axis=1).astype(np.float32)
    cal = calibrate(mean)
    span = cal.span
    e_of = empty_levels(mean, labels, cal.empty, span)
    ink = patches > (e_of + 0.45 * span)[:, None, None]
    cover = ink[:, disc].mean(axis=1).astype(np.float32)
    holes = (pix < cal.empty + 0.30 * span).mean(axis=1).astype(np.float32)
    # erode only the patches that could be filled (the others are empty or plainly unclear)
    solid = np.zeros(n, np.float32)
    t = (mean - cal.empty) / span
    maybe = (t >= FILLED_T) & (cover >= FILLED_COVER) & (holes <= FILLED_HOLES)
    if maybe.any():
        solid[maybe] = _erode(ink[maybe], ERODE_RADIUS)[:, disc].mean(axis=1)
    te = (mean - e_of) / span  # from the empty level of the bubble's own letter
    fspan = span
    tf = (mean - e_of) / fspan
    faint = np.zeros(n, np.float32)
    near = (te < EMPTY_T) & (cover <= EMPTY_COVER)  # the empty candidates
    if near.any():
        blurred = _blur(patches[near], FAINT_SIGMA)
        faint[near] = (blurred > (e_of[near] + FAINT_T * fspan)[:, None, None]
                       )[:, disc].mean(axis=1)
    states: list[MarkState] = []
    for ti, ci, mi, si, fi, tfi in zip(te.tolist(), cover.tolist(), maybe.tolist(),
                                       solid.tolist(), faint.tolist(), tf.tolist(), strict=True):
        if mi and si >= FILLED_SOLID:
            states.append("filled")
        elif ti < EMPTY_T and ci <= EMPTY_COVER and tfi + FAINT_WEIGHT * fi < FAINT_LIMIT:
            states.append("empty")
        else:
            states.append("unclear")
    return BubbleMarks(tuple(states), mean, cover, holes, solid, cal)


__all__ = ["BubbleMarks", "Calibration", "MarkState", "calibrate", "classify"]

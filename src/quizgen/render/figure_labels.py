"""Where a figure's labels go, decided once for every renderer (PDF, SVG, HTML, LMS exports).

A label names a point (``at``) and a preferred side (``anchor``). Generators cannot know how
wide "m₂ = 4.1 kg" prints or that two masses of a particle system lie close together, so the
final spot is chosen here: the first candidate box around the point — the preferred side
first, then the other sides and corners, stepping outwards — that is clear of every stroke,
arrow head and point marker of the figure and of the labels already placed. Sizes are in the
figure's own units: a label is ``LABEL_PT`` points tall when the figure is printed at
:func:`print_scale`, and every renderer scales the figure and its labels together, so all of
them show the same picture. Text is measured with the DejaVu Serif metrics both renderers use.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from functools import lru_cache

from quizgen.domain.figure import Arc, Arrow, Circle, Figure, Label, Line, Polyline, Rect, Spring
from quizgen.render.fonts import SERIF, SERIF_ITALIC
from quizgen.render.texplain import Run, markup_runs

LABEL_PT = 9.5  # a label's font size (× Label.size) in points in a figure printed at print_scale
FIT_BOX = (250.0, 165.0)  # points: the box a question's figure is printed into
SCRIPT_SCALE = 0.7  # raised or lowered runs (scripts with no Unicode form)
ASCENT, DESCENT = 0.76, 0.24  # DejaVu Serif, per em
CLEARANCE = 0.12  # em kept free around a label's box
ARC_STEPS = 24

Segment = tuple[float, float, float, float]
Box = tuple[float, float, float, float]  # x0, y0, x1, y1 (y up)


@dataclass(frozen=True)
class PlacedLabel:
    """A label's text runs, its box and baseline in figure units, and its em size."""

    runs: tuple[Run, ...]
    box: Box
    baseline: float
    em: float

    @property
    def text(self) -> str:
        return "".join(r.text for r in self.runs)

    @property
    def centre_x(self) -> float:
        return (self.box[0] + self.box[2]) / 2


@dataclass(frozen=True)
class Obstacles:
    """A figure's drawn geometry: stroked segments and filled discs (point markers)."""

    segments: tuple[Segment, ...]
    discs: tuple[tuple[float, float, float], ...]

    @property
    def extents(self) -> tuple[Box, ...]:
        """Each segment's bounding box (a cheap test before the exact one)."""
        cached: tuple[Box, ...] | None = self.__dict__.get("_extents")
        if cached is None:
            cached = tuple((min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1))
                           for x0, y0, x1, y1 in self.segments)
            object.__setattr__(self, "_extents", cached)
        return cached


def print_scale(fig: Figure) -> float:
    """Points per figure unit when the figure is printed into :data:`FIT_BOX`."""
    return min(FIT_BOX[0] / fig.width, FIT_BOX[1] / fig.height)


def run_font(run: Run) -> str:
    return SERIF_ITALIC if run.italic else SERIF


def run_width(run: Run, em: float) -> float:
    """Width of one run at font size ``em`` (any unit), from the embedded font's metrics."""
    size = em * (SCRIPT_SCALE if run.shift else 1.0)
    return _width_per_em(run.text, run_font(run)) * size


@lru_cache(maxsize=65536)
def _width_per_em(text: str, font: str) -> float:
    from reportlab.pdfbase import pdfmetrics

    from quizgen.render.fonts import register_text_font

    register_text_font(font)  # only the two faces labels use: exports need no other font
    return float(pdfmetrics.stringWidth(text, font, 1000.0)) / 1000.0


def runs_extent(runs: Sequence[Run], em: float) -> tuple[float, float, float]:
    """(width, height above the baseline, depth below it) of a line of runs."""
    width = sum(run_width(r, em) for r in runs)
    up = ASCENT + max((0.35 for r in runs if r.shift > 0), default=0.0)
    down = DESCENT + max((0.2 for r in runs if r.shift < 0), default=0.0)
    return width, up * em, down * em


# --- geometry -------------------------------------------------------------------------------


def _rect_corners(el: Rect) -> list[tuple[float, float]]:
    (x, y), (w, h) = el.corner, el.size
    a = math.radians(el.angle_deg)
    ca, sa = math.cos(a), math.sin(a)
    return [(x + u * ca - v * sa, y + u * sa + v * ca) for u, v in ((0, 0), (w, 0), (w, h), (0, h))]


def _path(points: Sequence[tuple[float, float]], closed: bool) -> Iterator[Segment]:
    pts = list(points) + ([points[0]] if closed else [])
    for (x0, y0), (x1, y1) in zip(pts, pts[1:], strict=False):
        yield (x0, y0, x1, y1)


def obstacles(fig: Figure) -> Obstacles:
    """Every stroke of the figure as segments; filled circles (masses, bobs) as discs."""
    hit = _OBSTACLES.get(id(fig))
    if hit is not None and hit[0] is fig:
        return hit[1]
    out = _obstacles(fig)
    if len(_OBSTACLES) > 8192:
        _OBSTACLES.clear()
    _OBSTACLES[id(fig)] = (fig, out)
    return out


_OBSTACLES: dict[int, tuple[Figure, Obstacles]] = {}


def _obstacles(fig: Figure) -> Obstacles:
    from quizgen.render.svg import arrow_head, spring_points

    segs: list[Segment] = []
    discs: list[tuple[float, float, float]] = []
    for el in fig.elements:
        if isinstance(el, Line):
            segs.append((*el.start, *el.end))
        elif isinstance(el, Arrow):
            segs.append((*el.start, *el.end))
            segs.extend(_path(arrow_head(el.start, el.end, el.head), closed=True))
        elif isinstance(el, Polyline):
            segs.extend(_path(el.points, el.closed))
        elif isinstance(el, Spring):
            segs.extend(_path(spring_points(el.start, el.end, el.coils, el.amplitude), False))
        elif isinstance(el, Circle):
            if el.fill is not None and el.fill != "none":
                discs.append((*el.center, el.radius))
            ring = [(el.center[0] + el.radius * math.cos(2 * math.pi * k / ARC_STEPS),
                     el.center[1] + el.radius * math.sin(2 * math.pi * k / ARC_STEPS))
                    for k in range(ARC_STEPS)]
            segs.extend(_path(ring, closed=True))
        elif isinstance(el, Arc):
            sweep = (el.end_deg - el.start_deg) % 360 or 360
            pts = [(el.center[0] + el.radius * math.cos(math.radians(el.start_deg + sweep * t)),
                    el.center[1] + el.radius * math.sin(math.radians(el.start_deg + sweep * t)))
                   for t in (k / ARC_STEPS for k in range(ARC_STEPS + 1))]
            segs.extend(_path(pts, closed=False))
        elif isinstance(el, Rect):
            segs.extend(_path(_rect_corners(el), closed=True))
    return Obstacles(tuple(segs), tuple(discs))


def segment_hits_box(seg: Segment, box: Box) -> bool:
    """Does the segment meet the box (Liang–Barsky clipping)?"""
    x0, y0, x1, y1 = seg
    bx0, by0, bx1, by1 = box
    dx, dy = x1 - x0, y1 - y0
    t0, t1 = 0.0, 1.0
    for p, q in ((-dx, x0 - bx0), (dx, bx1 - x0), (-dy, y0 - by0), (dy, by1 - y0)):
        if p == 0:
            if q < 0:
                return False
            continue
        t = q / p
        if p < 0:
            t0 = max(t0, t)
        else:
            t1 = min(t1, t)
        if t0 > t1:
            return False
    return True


def disc_hits_box(disc: tuple[float, float, float], box: Box) -> bool:
    cx, cy, r = disc
    nx = min(max(cx, box[0]), box[2])
    ny = min(max(cy, box[1]), box[3])
    return (cx - nx) ** 2 + (cy - ny) ** 2 < r * r


def boxes_overlap(a: Box, b: Box) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _grow(box: Box, by: float) -> Box:
    return (box[0] - by, box[1] - by, box[2] + by, box[3] + by)


def collisions(box: Box, obs: Obstacles, placed: Sequence[Box], cap: int = 1 << 30) -> int:
    """How many strokes, markers and labels a label box would touch (counting stops at
    ``cap``: the caller only needs to know whether it beats its best candidate)."""
    n = 0
    bx0, by0, bx1, by1 = box
    for seg, (sx0, sy0, sx1, sy1) in zip(obs.segments, obs.extents, strict=True):
        if sx1 < bx0 or sx0 > bx1 or sy1 < by0 or sy0 > by1:
            continue
        if segment_hits_box(seg, box):
            n += 1
            if n >= cap:
                return n
    n += sum(disc_hits_box(d, box) for d in obs.discs)
    return n + sum(boxes_overlap(box, p) for p in placed)


# --- placement ------------------------------------------------------------------------------

_SIDES = {  # direction of the box from the point: (dx, dy) in units of the box's half size
    "left": (1, 0), "right": (-1, 0), "above": (0, 1), "below": (0, -1),
}
_ORDER = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, 1), (1, -1), (-1, -1)]
_STEPS = (0.0, 0.3, 0.7, 1.2, 2.0, 3.0, 4.5)  # em, outwards from the point


def _candidate(at: tuple[float, float], side: tuple[int, int], dist: float, w: float,
               h: float, gap: float) -> Box:
    """The box on ``side`` of the point, its near edge (or corner) ``gap + dist`` away."""
    ax, ay = at
    sx, sy = side
    reach = gap + dist
    if sx and sy:  # a corner of the box sits diagonally off the point
        reach *= 0.7
    cx = ax + sx * (w / 2 + reach) if sx else ax
    cy = ay + sy * (h / 2 + reach) if sy else ay
    return (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)


def _preferred(label: Label) -> tuple[int, int]:
    return _SIDES.get(label.anchor, (0, 0))


def _candidates(label: Label, w: float, h: float, em: float) -> Iterator[Box]:
    gap = 0.25 * em if label.anchor in ("above", "below") else 0.0
    first = _preferred(label)
    sides = [first] + [s for s in _ORDER if s != first]
    for step in _STEPS:
        for side in sides:
            if side == (0, 0) and step:
                continue
            yield _candidate(label.at, side, step * em, w, h, gap if side == first else 0.2 * em)


def label_em(fig: Figure, label: Label, label_scale: float = 1.0) -> float:
    """The label's font size in figure units (× ``label_scale`` for a figure drawn smaller
    than :func:`print_scale` whose labels keep their printed size)."""
    return LABEL_PT * label.size * label_scale / print_scale(fig)


def _place_uncached(fig: Figure, label_scale: float) -> tuple[PlacedLabel, ...]:
    obs = obstacles(fig)
    limit = (-2.0, -2.0, fig.width + 2.0, fig.height + 2.0)
    placed: list[PlacedLabel] = []
    for el in fig.elements:
        if not isinstance(el, Label):
            continue
        em = label_em(fig, el, label_scale)
        runs = tuple(markup_runs(el.text))
        w, up, down = runs_extent(runs, em)
        h = up + down
        best: tuple[int, Box] | None = None
        taken = [_grow(p.box, CLEARANCE * em) for p in placed]
        for box in _candidates(el, w, h, em):
            if box[0] < limit[0] or box[1] < limit[1] or box[2] > limit[2] or box[3] > limit[3]:
                continue
            hits = collisions(_grow(box, CLEARANCE * em), obs, taken,
                              best[0] if best is not None else 1 << 30)
            if best is None or hits < best[0]:
                best = (hits, box)
            if hits == 0:
                break
        box = best[1] if best is not None else _candidate(el.at, (0, 0), 0.0, w, h, 0.0)
        placed.append(PlacedLabel(runs, box, box[1] + down, em))
    return tuple(placed)


_CACHE: dict[tuple[int, float], tuple[Figure, tuple[PlacedLabel, ...]]] = {}


def place_labels(fig: Figure, label_scale: float = 1.0) -> tuple[PlacedLabel, ...]:
    """The labels of ``fig`` in element order, each at its first collision-free spot.

    ``label_scale`` > 1 places labels that are larger relative to the figure (a figure drawn
    smaller whose labels keep their size). Figures are frozen and generators share them, so
    placements are memoised by identity.
    """
    key = (id(fig), round(label_scale, 4))
    hit = _CACHE.get(key)
    if hit is not None and hit[0] is fig:
        return hit[1]
    out = _place_uncached(fig, label_scale)
    if len(_CACHE) > 8192:
        _CACHE.clear()
    _CACHE[key] = (fig, out)
    return out


def content_box(fig: Figure, labels: Sequence[PlacedLabel]) -> Box:
    """The box holding every stroke, marker and label (renderers crop the figure to it)."""
    obs = obstacles(fig)
    xs: list[float] = []
    ys: list[float] = []
    for x0, y0, x1, y1 in obs.segments:
        xs += [x0, x1]
        ys += [y0, y1]
    for cx, cy, r in obs.discs:
        xs += [cx - r, cx + r]
        ys += [cy - r, cy + r]
    for p in labels:
        xs += [p.box[0], p.box[2]]
        ys += [p.box[1], p.box[3]]
    if not xs:
        return (0.0, 0.0, fig.width, fig.height)
    return (min(xs), min(ys), max(xs), max(ys))


__all__ = [
    "FIT_BOX", "LABEL_PT", "SCRIPT_SCALE", "Obstacles", "PlacedLabel", "boxes_overlap",
    "collisions", "content_box", "disc_hits_box", "label_em", "obstacles", "place_labels",
    "print_scale", "run_font", "run_width", "runs_extent", "segment_hits_box",
]

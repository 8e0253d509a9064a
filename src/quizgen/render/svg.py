"""Figure → standalone SVG string (for HTML previews and LMS packages).

The figure's y-up abstract box is scaled to ``width_px`` and flipped. Labels go where
:mod:`quizgen.render.figure_labels` places them (clear of every stroke and of each other, as in
the PDF) and become ``<text>`` with their LaTeX rendered as readable Unicode (``m_1`` → m₁,
``40^\\circ`` → 40°), so the SVG needs no math engine and no external resources. Every string
from a figure is XML-escaped.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from functools import lru_cache
from xml.sax.saxutils import escape

from quizgen.domain.figure import (
    Arc,
    Arrow,
    Circle,
    Figure,
    Line,
    Polyline,
    Rect,
    Spring,
)
from quizgen.render.figure_labels import SCRIPT_SCALE, PlacedLabel, content_box, place_labels
from quizgen.render.texplain import markup_to_unicode

_PAD = 8.0  # px of margin so strokes and labels at the box edge are not clipped
_COLOUR = re.compile(r"^(#[0-9a-fA-F]{3,8}|[a-zA-Z]{1,20}|none)$")


def _colour(value: str | None, default: str = "none") -> str:
    """Only plain colour names / hex codes pass; anything else falls back (no injection)."""
    if value is None:
        return default
    return value if _COLOUR.match(value) else default


def _fmt(x: float) -> str:
    return f"{x:.2f}".rstrip("0").rstrip(".") or "0"


_fmt_cached = lru_cache(maxsize=65536)(_fmt)


def _f(x: float) -> str:
    # cached by value (figures repeat coordinates); zero bypasses it: -0.0 == 0.0 as a key
    return _fmt_cached(x) if x else _fmt(x)


def spring_points(start: tuple[float, float], end: tuple[float, float], coils: int,
                  amplitude: float) -> list[tuple[float, float]]:
    """Zig-zag polyline of a spring between two points (shared with the PDF renderer)."""
    (x0, y0), (x1, y1) = start, end
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy) or 1.0
    ux, uy = dx / length, dy / length
    nx, ny = -uy, ux
    lead = 0.1 * length
    pts = [(x0, y0), (x0 + ux * lead, y0 + uy * lead)]
    body = length - 2 * lead
    n = 2 * coils
    for k in range(1, n + 1):
        t = lead + body * (k - 0.5) / n
        side = amplitude if k % 2 else -amplitude
        pts.append((x0 + ux * t + nx * side, y0 + uy * t + ny * side))
    pts.append((x1 - ux * lead, y1 - uy * lead))
    pts.append((x1, y1))
    return pts


def arrow_head(start: tuple[float, float], end: tuple[float, float],
               head: float) -> list[tuple[float, float]]:
    """Triangle of an arrow head at ``end`` (shared with the PDF renderer)."""
    (x0, y0), (x1, y1) = start, end
    ang = math.atan2(y1 - y0, x1 - x0)
    spread = math.radians(22)
    return [
        (x1, y1),
        (x1 - head * math.cos(ang - spread), y1 - head * math.sin(ang - spread)),
        (x1 - head * math.cos(ang + spread), y1 - head * math.sin(ang + spread)),
    ]


def figure_to_svg(fig: Figure, *, width_px: int = 320, label_scale: float = 1.0) -> str:
    """The figure as a self-contained ``<svg>`` element (UTF-8 text, no XML declaration).

    ``width_px`` is the width of the figure's whole box; the picture is cropped to what is
    drawn (strokes and the placed labels), so it carries no empty margins. ``label_scale``
    draws the labels larger relative to the picture, as a PDF does for a figure it shrinks.
    Figures are frozen and generated variants share them, so the text is memoised by the
    figure's identity (as its label placement is).
    """
    key = (id(fig), width_px, label_scale)
    hit = _SVG_CACHE.get(key)
    if hit is not None and hit[0] is fig:
        return hit[1]
    svg = _figure_to_svg(fig, width_px, label_scale)
    if len(_SVG_CACHE) >= _SVG_CACHE_MAX:
        _SVG_CACHE.clear()
    _SVG_CACHE[key] = (fig, svg)
    return svg


_SVG_CACHE: dict[tuple[int, int, float], tuple[Figure, str]] = {}
_SVG_CACHE_MAX = 4096  # about 1.2 kB of text each


def _figure_to_svg(fig: Figure, width_px: int, label_scale: float) -> str:
    scale = width_px / fig.width
    labels = place_labels(fig, label_scale)
    cx0, cy0, cx1, cy1 = content_box(fig, labels)
    width_px_drawn = (cx1 - cx0) * scale
    height_px = (cy1 - cy0) * scale

    def pt(p: tuple[float, float]) -> tuple[str, str]:
        return _f((p[0] - cx0) * scale), _f((cy1 - p[1]) * scale)

    def stroke_attrs(stroke: str, width: float, dashed: bool) -> str:
        attrs = f'stroke="{_colour(stroke, "#000000")}" stroke-width="{_f(max(width, 0.2) * 1.2)}"'
        if dashed:
            attrs += ' stroke-dasharray="5 3"'
        return attrs

    parts: list[str] = []
    for el in fig.elements:
        if isinstance(el, Line):
            (x1, y1), (x2, y2) = pt(el.start), pt(el.end)
            parts.append(f'<line x1="{x1}" y1="{y1}" x2="{x2}" y2="{y2}" '
                         f'{stroke_attrs(el.stroke, el.width, el.dashed)}/>')
        elif isinstance(el, Polyline | Spring):
            if isinstance(el, Spring):
                pts, closed, fill = spring_points(el.start, el.end, el.coils, el.amplitude), False, None
            else:
                pts, closed, fill = list(el.points), el.closed, el.fill
            coords = " ".join(",".join(pt(p)) for p in pts)
            tag = "polygon" if closed else "polyline"
            parts.append(f'<{tag} points="{coords}" fill="{_colour(fill)}" '
                         f'stroke-linejoin="round" {stroke_attrs(el.stroke, el.width, el.dashed)}/>')
        elif isinstance(el, Arrow):
            (x1, y1), (x2, y2) = pt(el.start), pt(el.end)
            colour = _colour(el.stroke, "#000000")
            parts.append(f'<line x1="{x1}" y1="{y1}" x2="{x2}" y2="{y2}" '
                         f'{stroke_attrs(el.stroke, el.width, el.dashed)}/>')
            head = " ".join(",".join(pt(p)) for p in arrow_head(el.start, el.end, el.head))
            parts.append(f'<polygon points="{head}" fill="{colour}" stroke="none"/>')
        elif isinstance(el, Circle):
            cx, cy = pt(el.center)
            parts.append(f'<circle cx="{cx}" cy="{cy}" r="{_f(el.radius * scale)}" '
                         f'fill="{_colour(el.fill)}" {stroke_attrs(el.stroke, el.width, el.dashed)}/>')
        elif isinstance(el, Arc):
            ox, oy = el.center
            a0, a1 = math.radians(el.start_deg), math.radians(el.end_deg)
            p0 = pt((ox + el.radius * math.cos(a0), oy + el.radius * math.sin(a0)))
            p1 = pt((ox + el.radius * math.cos(a1), oy + el.radius * math.sin(a1)))
            sweep = (el.end_deg - el.start_deg) % 360
            large = 1 if sweep > 180 else 0
            r = _f(el.radius * scale)
            parts.append(f'<path d="M {p0[0]} {p0[1]} A {r} {r} 0 {large} 0 {p1[0]} {p1[1]}" '
                         f'fill="none" {stroke_attrs(el.stroke, el.width, el.dashed)}/>')
        elif isinstance(el, Rect):
            x, y = el.corner
            w, h = el.size
            px, py = pt((x, y + h))
            rot = ""
            if el.angle_deg:
                ax, ay = pt((x, y))
                rot = f' transform="rotate({_f(-el.angle_deg)} {ax} {ay})"'
            parts.append(f'<rect x="{px}" y="{py}" width="{_f(w * scale)}" height="{_f(h * scale)}" '
                         f'fill="{_colour(el.fill)}" {stroke_attrs(el.stroke, el.width, el.dashed)}'
                         f'{rot}/>')
    parts.extend(_label(p, pt, scale) for p in labels)
    title = escape(fig.alt or markup_to_unicode(fig.caption) or "figure")
    body = "".join(parts)
    pad = _PAD
    w, h = width_px_drawn + 2 * pad, height_px + 2 * pad
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" role="img" width="{_f(w)}" height="{_f(h)}" '
        f'viewBox="{_f(-pad)} {_f(-pad)} {_f(w)} {_f(h)}">'
        f"<title>{title}</title>{body}</svg>"
    )


def _label(p: PlacedLabel, pt: Callable[[tuple[float, float]], tuple[str, str]],
           scale: float) -> str:
    """A placed label as ``<text>``: centred on its box (another font stays inside it), with
    variables italic, numbers and units upright and scripts raised or lowered."""
    x, y = pt((p.centre_x, p.baseline))
    spans = []
    for run in p.runs:
        attrs = ' font-style="italic"' if run.italic else ""
        if run.shift:
            shift = "super" if run.shift > 0 else "sub"
            attrs += f' baseline-shift="{shift}" font-size="{_f(SCRIPT_SCALE * 100)}%"'
        spans.append(f"<tspan{attrs}>{escape(run.text)}</tspan>" if attrs else escape(run.text))
    return (
        f'<text x="{x}" y="{y}" text-anchor="middle" '
        f'font-family="DejaVu Serif, Times New Roman, serif" '
        f'font-size="{_f(p.em * scale)}">{"".join(spans)}</text>'
    )


__all__ = ["arrow_head", "figure_to_svg", "spring_points"]

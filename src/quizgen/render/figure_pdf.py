"""Figure → a reportlab flowable drawn in vector strokes, cropped to what is drawn.

Labels go where :mod:`quizgen.render.figure_labels` places them (the same spots as in the SVG
of the HTML preview and the LMS exports), drawn as text runs in the embedded DejaVu fonts.
"""

from __future__ import annotations

from reportlab.lib.colors import Color, HexColor, toColor
from reportlab.pdfgen.canvas import Canvas
from reportlab.platypus import Flowable

from quizgen.domain.figure import Arc, Arrow, Circle, Figure, Label, Line, Polyline, Rect, Spring
from quizgen.render.figure_labels import (
    SCRIPT_SCALE,
    PlacedLabel,
    content_box,
    place_labels,
    run_font,
    run_width,
)
from quizgen.render.fonts import SERIF_ITALIC
from quizgen.render.pdf_text import TextStyle, markup_flowables
from quizgen.render.svg import arrow_head, spring_points

_CAPTION = TextStyle(size=8.5, leading=10.5, font=SERIF_ITALIC, align="center", space_after=0)


def _colour(value: str | None) -> Color | None:
    if value is None or value == "none":
        return None
    try:
        colour: Color = HexColor(value) if value.startswith("#") else toColor(value)
    except (ValueError, TypeError, AttributeError):
        colour = HexColor("#000000")
    return colour


class FigureFlowable(Flowable):  # type: ignore[misc]
    """Draws a :class:`Figure` scaled to fit ``max_width`` × ``max_height`` points, centred."""

    def __init__(self, fig: Figure, max_width: float = 220, max_height: float = 160, *,
                 indent: float = 0.0, context: str = "figure") -> None:
        super().__init__()
        self.fig = fig
        self.indent = indent
        self.labels = place_labels(fig)
        self.crop = content_box(fig, self.labels)
        self.full_scale = min(max_width / fig.width, max_height / fig.height)
        self.scale = self.fig_w = self.fig_h = self.pad = 0.0
        self.shrink(1.0)
        self.caption = (
            markup_flowables(fig.caption, _CAPTION, context=context) if fig.caption.strip() else []
        )
        self.caption_h = 0.0
        self.width = 0.0
        self.height = 0.0

    def shrink(self, factor: float) -> None:
        """Draw the picture at ``factor`` × its fitted size; labels keep their printed size
        and are placed again for it, so they stay legible and clear of the strokes."""
        self.labels = place_labels(self.fig, 1.0 / factor)
        self.crop = content_box(self.fig, self.labels)
        self.scale = self.full_scale * factor
        self.pad = 5.0 * factor * factor  # less white around a figure drawn smaller
        self.fig_w = (self.crop[2] - self.crop[0]) * self.scale
        self.fig_h = (self.crop[3] - self.crop[1]) * self.scale

    def wrap(self, avail_width: float, avail_height: float) -> tuple[float, float]:
        self.width = avail_width
        self.caption_h = sum(f.wrap(avail_width - self.indent, avail_height)[1] for f in self.caption)
        self.height = self.fig_h + 2 * self.pad + self.caption_h
        return self.width, self.height

    def draw(self) -> None:
        c: Canvas = self.canv
        x0 = self.indent + max((self.width - self.indent - self.fig_w) / 2, 0.0)
        y0 = self.caption_h + self.pad
        s = self.scale

        cx0, cy0 = self.crop[0], self.crop[1]

        def p(pt: tuple[float, float]) -> tuple[float, float]:
            return x0 + (pt[0] - cx0) * s, y0 + (pt[1] - cy0) * s

        c.saveState()
        for el in self.fig.elements:
            if isinstance(el, Label):
                continue
            c.setStrokeColor(_colour(el.stroke) or HexColor("#000000"))
            c.setLineWidth(max(el.width, 0.3) * 0.9)
            c.setDash(4, 2) if el.dashed else c.setDash()
            c.setLineJoin(1)
            if isinstance(el, Line):
                c.line(*p(el.start), *p(el.end))
            elif isinstance(el, Arrow):
                c.line(*p(el.start), *p(el.end))
                head = [p(q) for q in arrow_head(el.start, el.end, el.head)]
                self._poly(head, closed=True, fill=_colour(el.stroke) or HexColor("#000000"),
                           stroke=False)
            elif isinstance(el, Polyline):
                self._poly([p(q) for q in el.points], closed=el.closed, fill=_colour(el.fill))
            elif isinstance(el, Spring):
                pts = spring_points(el.start, el.end, el.coils, el.amplitude)
                self._poly([p(q) for q in pts], closed=False, fill=None)
            elif isinstance(el, Circle):
                fill = _colour(el.fill)
                if fill is not None:
                    c.setFillColor(fill)
                cx, cy = p(el.center)
                c.circle(cx, cy, el.radius * s, stroke=1, fill=1 if fill is not None else 0)
            elif isinstance(el, Arc):
                cx, cy = p(el.center)
                r = el.radius * s
                extent = (el.end_deg - el.start_deg) % 360 or 360
                c.arc(cx - r, cy - r, cx + r, cy + r, el.start_deg, extent)
            elif isinstance(el, Rect):
                fill = _colour(el.fill)
                if fill is not None:
                    c.setFillColor(fill)
                c.saveState()
                cx, cy = p(el.corner)
                c.translate(cx, cy)
                if el.angle_deg:
                    c.rotate(el.angle_deg)
                c.rect(0, 0, el.size[0] * s, el.size[1] * s, stroke=1,
                       fill=1 if fill is not None else 0)
                c.restoreState()
        c.setFillColor(HexColor("#000000"))
        for label in self.labels:
            self._label(label, p)
        c.restoreState()
        y = self.caption_h
        for f in self.caption:
            y -= f.height
            f.drawOn(c, self.indent, y)

    def _poly(self, pts: list[tuple[float, float]], *, closed: bool, fill: Color | None,
              stroke: bool = True) -> None:
        c: Canvas = self.canv
        path = c.beginPath()
        path.moveTo(*pts[0])
        for q in pts[1:]:
            path.lineTo(*q)
        if closed:
            path.close()
        if fill is not None:
            c.setFillColor(fill)
        c.drawPath(path, stroke=1 if stroke else 0, fill=1 if fill is not None else 0)

    def _label(self, label: PlacedLabel, p: object) -> None:
        assert callable(p)
        c: Canvas = self.canv
        em = label.em * self.scale
        x, base = p((label.box[0], label.baseline))
        for run in label.runs:
            size = em * (SCRIPT_SCALE if run.shift else 1.0)
            rise = {1: 0.38 * em, -1: -0.18 * em}.get(run.shift, 0.0)
            c.setFont(run_font(run), size)
            c.drawString(x, base + rise, run.text)
            x += run_width(run, em)


__all__ = ["FigureFlowable"]

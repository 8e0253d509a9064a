"""Figure → a reportlab flowable drawn in vector strokes, labels typeset like item text."""

from __future__ import annotations

from reportlab.lib.colors import Color, HexColor, toColor
from reportlab.pdfgen.canvas import Canvas
from reportlab.platypus import Flowable

from quizgen.domain.figure import Arc, Arrow, Circle, Figure, Label, Line, Polyline, Rect, Spring
from quizgen.render.pdf_text import (
    SERIF_ITALIC,
    TextStyle,
    draw_atoms,
    label_atoms_width,
    markup_flowables,
)
from quizgen.render.svg import arrow_head, spring_points

_LABEL = TextStyle(size=9.5, leading=11, align="left", space_after=0)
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
        self.scale = min(max_width / fig.width, max_height / fig.height)
        self.fig_w = fig.width * self.scale
        self.fig_h = fig.height * self.scale
        self.pad = 5.0
        self.caption = (
            markup_flowables(fig.caption, _CAPTION, context=context) if fig.caption.strip() else []
        )
        self.caption_h = 0.0
        self.width = 0.0
        self.height = 0.0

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

        def p(pt: tuple[float, float]) -> tuple[float, float]:
            return x0 + pt[0] * s, y0 + pt[1] * s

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
        for el in self.fig.elements:
            if isinstance(el, Label):
                self._label(el, p)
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

    def _label(self, el: Label, p: object) -> None:
        assert callable(p)
        style = TextStyle(size=_LABEL.size * el.size, leading=_LABEL.leading, align="left")
        atoms, w, asc, desc = label_atoms_width(el.text, style)
        x, y = p(el.at)
        gap = 2.5
        if el.anchor == "center":
            x, base = x - w / 2, y - (asc - desc) / 2
        elif el.anchor == "left":  # the point is the label's left edge
            x, base = x, y - (asc - desc) / 2
        elif el.anchor == "right":  # the point is the label's right edge
            x, base = x - w, y - (asc - desc) / 2
        elif el.anchor == "above":
            x, base = x - w / 2, y + gap + desc
        else:
            x, base = x - w / 2, y - gap - asc
        draw_atoms(self.canv, atoms, x, base)


__all__ = ["FigureFlowable"]

"""Figure labels are legible: no label touches another label, a stroke, an axis or a point.

The check reads the SVG each figure becomes (HTML preview, LMS exports) the way a browser
draws it — every ``<line>``, ``<polyline>``, ``<polygon>``, ``<circle>``, ``<rect>`` (rotated)
and arc ``<path>``, and every ``<text>`` measured with the DejaVu Serif metrics of its font
size and styles — over every generator that draws a figure and many seeds. The PDF must put
the labels in the same places as the SVG.
"""

from __future__ import annotations

import io
import math
import re
from functools import lru_cache

import pytest
from lxml import etree
from pypdf import PdfReader
from reportlab.pdfbase import pdfmetrics
from reportlab.pdfbase.ttfonts import TTFont

from quizgen.domain.figure import Figure
from quizgen.generators.registry import list_generators
from quizgen.render.mathtext import font_dir
from quizgen.render.svg import figure_to_svg

SEEDS = 40
SVG = "{http://www.w3.org/2000/svg}"
Box = tuple[float, float, float, float]
Seg = tuple[float, float, float, float]


@lru_cache(maxsize=1)
def figures() -> list[tuple[str, Figure]]:
    out: list[tuple[str, Figure]] = []
    for gen in list_generators():
        for form in gen.forms:
            if gen.generate(0, 0, form).figure is None:
                continue
            for seed in range(SEEDS):
                fig = gen.generate(seed, 0, form).figure
                if fig is not None:  # some templates of a generator draw no figure
                    out.append((f"{gen.id}/{form}/seed {seed}", fig))
    return out


@lru_cache(maxsize=2)
def _font(italic: bool) -> str:
    name = "TestSerif-Italic" if italic else "TestSerif"
    file = "DejaVuSerif-Italic.ttf" if italic else "DejaVuSerif.ttf"
    if name not in pdfmetrics.getRegisteredFontNames():
        pdfmetrics.registerFont(TTFont(name, str(font_dir() / file)))
    return name


def _text_box(el: etree._Element) -> tuple[str, Box]:
    """The text's box in SVG coordinates (y down) from its position, anchor and runs."""
    size = float(el.get("font-size"))
    runs: list[tuple[str, bool, float, str]] = []
    if el.text:
        runs.append((el.text, el.get("font-style") == "italic", size, ""))
    for span in el:
        scale = float(span.get("font-size", "100%").rstrip("%")) / 100
        runs.append((span.text or "", span.get("font-style") == "italic", size * scale,
                     span.get("baseline-shift", "")))
        if span.tail:
            runs.append((span.tail, el.get("font-style") == "italic", size, ""))
    width = sum(pdfmetrics.stringWidth(t, _font(it), s) for t, it, s, _ in runs)
    x, y = float(el.get("x")), float(el.get("y"))
    left = {"middle": x - width / 2, "end": x - width}.get(el.get("text-anchor", "start"), x)
    top = y - 0.76 * size - (0.35 * size if any(sh == "super" for *_, sh in runs) else 0)
    bottom = y + 0.24 * size + (0.2 * size if any(sh == "sub" for *_, sh in runs) else 0)
    return "".join(r[0] for r in runs), (left, top, left + width, bottom)


def _points(value: str) -> list[tuple[float, float]]:
    nums = [float(v) for v in re.split(r"[ ,]+", value.strip())]
    return list(zip(nums[::2], nums[1::2], strict=True))


def _edges(pts: list[tuple[float, float]], closed: bool) -> list[Seg]:
    ring = pts + (pts[:1] if closed else [])
    return [(a[0], a[1], b[0], b[1]) for a, b in zip(ring, ring[1:], strict=False)]


def _arc(d: str) -> list[Seg]:
    """Segments along an SVG circular arc ``M x0 y0 A r r 0 large sweep x1 y1``."""
    nums = [float(v) for v in re.findall(r"-?[\d.]+", d)]
    x0, y0, r, _, _, large, sweep, x1, y1 = nums
    mx, my = (x0 + x1) / 2, (y0 + y1) / 2
    dx, dy = (x1 - x0) / 2, (y1 - y0) / 2
    half = math.hypot(dx, dy)
    if half == 0:
        return []
    h = math.sqrt(max(r * r - half * half, 0.0))
    sign = 1 if large != sweep else -1
    cx, cy = mx - sign * h * dy / half, my + sign * h * dx / half
    a0, a1 = math.atan2(y0 - cy, x0 - cx), math.atan2(y1 - cy, x1 - cx)
    if sweep:  # positive angle direction in SVG coordinates
        while a1 < a0:
            a1 += 2 * math.pi
    else:
        while a1 > a0:
            a1 -= 2 * math.pi
    pts = [(cx + r * math.cos(a0 + (a1 - a0) * k / 32), cy + r * math.sin(a0 + (a1 - a0) * k / 32))
           for k in range(33)]
    return _edges(pts, closed=False)


def _rect(el: etree._Element) -> list[Seg]:
    x, y = float(el.get("x")), float(el.get("y"))
    w, h = float(el.get("width")), float(el.get("height"))
    pts = [(x, y), (x + w, y), (x + w, y + h), (x, y + h)]
    m = re.match(r"rotate\(([-\d.]+) ([-\d.]+) ([-\d.]+)\)", el.get("transform", ""))
    if m:
        a, ox, oy = (float(v) for v in m.groups())
        ca, sa = math.cos(math.radians(a)), math.sin(math.radians(a))
        pts = [(ox + (px - ox) * ca - (py - oy) * sa, oy + (px - ox) * sa + (py - oy) * ca)
               for px, py in pts]
    return _edges(pts, closed=True)


def _seg_meets_box(s: Seg, b: Box) -> bool:
    """Sampled along the segment (a test-side method, independent of the renderer's)."""
    n = max(2, int(math.hypot(s[2] - s[0], s[3] - s[1]) / 0.5))
    return any(b[0] <= s[0] + (s[2] - s[0]) * k / n <= b[2]
               and b[1] <= s[1] + (s[3] - s[1]) * k / n <= b[3] for k in range(n + 1))


def _overlap(a: Box, b: Box) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def svg_clashes(svg: str) -> list[str]:
    root = etree.fromstring(svg.encode())
    segs: list[tuple[str, Seg]] = []
    discs: list[tuple[float, float, float]] = []
    texts: list[tuple[str, Box]] = []
    for el in root.iter():
        tag = etree.QName(el).localname
        if tag == "line":
            segs.append((tag, tuple(float(el.get(k)) for k in ("x1", "y1", "x2", "y2"))))
        elif tag in ("polyline", "polygon"):
            segs += [(tag, s) for s in _edges(_points(el.get("points")), tag == "polygon")]
        elif tag == "circle":
            cx, cy, r = (float(el.get(k)) for k in ("cx", "cy", "r"))
            if el.get("fill") not in (None, "none"):
                discs.append((cx, cy, r))
            ring = [(cx + r * math.cos(t * math.pi / 24), cy + r * math.sin(t * math.pi / 24))
                    for t in range(48)]
            segs += [("circle", s) for s in _edges(ring, closed=True)]
        elif tag == "rect":
            segs += [("rect", s) for s in _rect(el)]
        elif tag == "path":
            segs += [("arc", s) for s in _arc(el.get("d"))]
        elif tag == "text":
            texts.append(_text_box(el))
    problems = []
    for i, (text, box) in enumerate(texts):
        for other, obox in texts[i + 1 :]:
            if _overlap(box, obox):
                problems.append(f"label {text!r} overlaps label {other!r}")
        for kind, seg in segs:
            if _seg_meets_box(seg, box):
                problems.append(f"label {text!r} crosses a {kind} {seg}")
                break
        for cx, cy, r in discs:
            nx, ny = min(max(cx, box[0]), box[2]), min(max(cy, box[1]), box[3])
            if math.hypot(cx - nx, cy - ny) < r:
                problems.append(f"label {text!r} covers a point at ({cx}, {cy})")
    return problems


def test_figures_of_every_generator_are_covered() -> None:
    kinds = {name.split("/")[0] for name, _ in figures()}
    assert len(kinds) >= 8, kinds
    assert any("com." in k for k in kinds) and any("pendulum" in k for k in kinds)


@pytest.mark.parametrize("label_scale", [1.0, 2.0], ids=["printed", "figure-at-half-size"])
def test_no_label_touches_another_label_a_stroke_or_a_point(label_scale: float) -> None:
    problems = []
    for name, fig in figures():
        svg = figure_to_svg(fig, label_scale=label_scale)
        assert "^" not in "".join(etree.fromstring(svg.encode()).itertext()), name
        problems += [f"{name}: {p}" for p in svg_clashes(svg)]
    assert not problems, f"{len(problems)} clashes, e.g.\n" + "\n".join(problems[:12])


def test_svg_labels_carry_no_tex() -> None:
    from quizgen.generators import figures as F

    svg = figure_to_svg(F.incline(40.0, 2.0, 1.5)) + figure_to_svg(F.pendulum(1.2, 8.0, 0.5))
    labels = ["".join(t.itertext()) for t in etree.fromstring(f"<r>{svg}</r>").iter(f"{SVG}text")]
    assert "α = 40°" in labels and "θ₀ = 8°" in labels and "m = 0.5 kg" in labels
    assert not any(re.search(r"[\\^_$]|\{|∘", t) for t in labels), labels


def _pdf_label_origins(fig: Figure) -> list[tuple[str, float, float]]:
    from quizgen.render import pdf
    from quizgen.render.figure_pdf import FigureFlowable

    data = pdf._build([FigureFlowable(fig, 250, 165)], title="t", footer="", head="")
    out: list[tuple[str, float, float]] = []

    def visit(text: str, cm: list[float], tm: list[float], font: object, size: float) -> None:
        if text.strip():
            out.append((text.strip(), tm[4] * cm[0] + cm[4], tm[5] * cm[3] + cm[5]))

    PdfReader(io.BytesIO(data)).pages[0].extract_text(visitor_text=visit)
    return out


@pytest.mark.parametrize("index", [0, 7, 19])
def test_pdf_puts_labels_where_the_svg_does(index: int) -> None:
    """Same spots in both renderers, up to the scale: one placement serves both."""
    from quizgen.render.figure_labels import print_scale

    pool = [fig for _, fig in figures()]
    fig = pool[index % len(pool)]
    svg_px = 320 / fig.width
    svg = etree.fromstring(figure_to_svg(fig).encode())
    svg_labels = []
    for el in svg.iter(f"{SVG}text"):
        text, box = _text_box(el)
        first = el.text or (el[0].text if len(el) else "")
        svg_labels.append((first.strip(), box[0] / svg_px, -float(el.get("y")) / svg_px))
    pdf_chunks = _pdf_label_origins(fig)
    s = print_scale(fig)
    matched = []
    for first, x, y in svg_labels:
        hits = [(px / s, py / s) for t, px, py in pdf_chunks if t.startswith(first)]
        assert hits, (first, pdf_chunks)
        matched.append(((x, y), hits))
    (x0, y0), hits0 = matched[0]
    for (x, y), hits in matched[1:]:
        # offsets from the first label agree between SVG and PDF within 0.05 figure units
        assert any(abs((hx - h0x) - (x - x0)) < 0.05 and abs((hy - h0y) - (y - y0)) < 0.05
                   for hx, hy in hits for h0x, h0y in hits0), (x, y, hits)

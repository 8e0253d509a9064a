"""A scan simulator: answer sheets filled as a pen would and degraded as scanners and phones do.

The clean page is rendered once per layout (pypdfium2, at the simulated dpi); each simulated
sheet draws its marks on a copy, then goes through one perspective warp (rotation, scale, a
phone's tilt), blur, uneven light, noise and JPEG compression. The truth of every bubble is
kept: ``filled``, ``empty`` or ``unclear`` (a light mark, an erasure's remains, a tick, a
cross — marks a reader must flag, never read). Marks are grey, or in colour: black or blue
ballpoint, or pencil; scans grey or colour.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Literal

import cv2
import numpy as np

from quizgen.exam.manifest import ExamCopy
from quizgen.sheets.layout import PAGE_H, Bubble, SheetLayout, layout_copy
from quizgen.sheets.pdf import sheets_pdf

Truth = Literal["filled", "empty", "unclear"]
MarkKind = Literal["fill", "light", "erased", "tick", "cross"]
Ink = Literal["grey", "black", "blue", "pencil"]
INKS: tuple[Ink, ...] = ("grey", "black", "blue", "pencil")
# the share of the light each ink takes from the blue, green and red channels (BGR) at full
# darkness: black ballpoint a little bluish; blue ballpoint lets the blue through and takes
# the red; pencil graphite grey. "grey" draws on a grey page (the ink of a grey scan).
ABSORB: dict[str, tuple[float, float, float]] = {
    "black": (0.86, 0.9, 0.92), "blue": (0.42, 0.78, 0.9), "pencil": (0.8, 0.8, 0.8)}


@lru_cache(maxsize=16)
def _clean_pages(layout_key: tuple[str, str], dpi: int, _ref: int) -> tuple[np.ndarray, ...]:
    import pypdfium2 as pdfium

    layout = _LAYOUTS[_ref]
    doc = pdfium.PdfDocument(sheets_pdf([layout]))
    out = []
    for k in range(len(doc)):
        arr = doc[k].render(scale=dpi / 72.0, grayscale=True).to_numpy()
        out.append(np.ascontiguousarray(arr if arr.ndim == 2 else arr[..., 0]))
    return tuple(out)


_LAYOUTS: dict[int, SheetLayout] = {}


def clean_page(layout: SheetLayout, page: int, dpi: int) -> np.ndarray:
    """The printed page (1-based) at ``dpi``, 8-bit grey; rendered once per layout and dpi."""
    ref = id(layout)
    _LAYOUTS[ref] = layout
    return _clean_pages((layout.paper_id, layout.copy_id), dpi, ref)[page - 1].copy()


@dataclass
class Sheet:
    image: np.ndarray
    truth: dict[str, list[Truth]]  # row key → per bubble
    kinds: dict[tuple[str, int], MarkKind] = field(default_factory=dict)
    dpi: int = 150
    params: dict[str, Any] = field(default_factory=dict)


def _blob(rng: np.random.Generator, cx: float, cy: float, r: float, scale: float) -> np.ndarray:
    n = 18
    step = 2 * np.pi / n
    ang = np.arange(n) * step + rng.uniform(0, 2 * np.pi) + rng.uniform(-0.3, 0.3, n) * step
    rad = r * scale * (1 + 0.06 * rng.standard_normal(n))
    ox, oy = rng.normal(0, 0.05 * r, 2)
    pts = np.stack([cx + ox + rad * np.cos(ang), cy + oy + rad * np.sin(ang)], axis=1)
    return np.rint(pts).astype(np.int32)


def _ink(img: np.ndarray, mask: np.ndarray, x0: int, y0: int, darkness: np.ndarray,
         ink: Ink = "grey") -> None:
    """Ink over the mask: on a grey page it takes ``darkness`` of the light; on a colour
    page (BGR, see :func:`fill_page`'s ``ink``) each channel its ink's share of it."""
    h, w = mask.shape
    roi = img[y0:y0 + h, x0:x0 + w].astype(np.float32)
    a = (mask.astype(np.float32) / 255.0) * darkness
    if roi.ndim == 3:
        a = a[..., None] * np.asarray(ABSORB.get(ink, ABSORB["black"]), np.float32)
    roi *= 1.0 - a
    img[y0:y0 + h, x0:x0 + w] = np.clip(roi, 0, 255).astype(np.uint8)


def draw_mark(img: np.ndarray, rng: np.random.Generator, b: Bubble, dpi: int, kind: MarkKind,
              pen: float, ink: Ink = "grey") -> None:
    """Draws a pen mark of ``kind`` on bubble ``b`` (pen darkness 0–1) in ``ink`` (a colour
    ink on a BGR page)."""
    s = dpi / 72.0
    cx, cy = b.x * s, (PAGE_H - b.y) * s
    r = b.r * s
    pad = int(2 * r) + 4
    x0, y0 = int(cx) - pad, int(cy) - pad
    size = 2 * pad + 1
    mask = np.zeros((size, size), np.uint8)
    lx, ly = cx - x0, cy - y0
    if kind in ("fill", "light", "erased"):
        pts = _blob(rng, lx, ly, r, rng.uniform(1.0, 1.25))
        cv2.fillPoly(mask, [pts], 255, lineType=cv2.LINE_AA)
        # pen strokes leave uneven ink: a soft random texture
        grain = 0.65 if ink == "pencil" else 0.8  # graphite leaves paper showing through
        tex = rng.uniform(grain, 1.0, (size // 3 + 1, size // 3 + 1)).astype(np.float32)
        tex = cv2.resize(tex, (size, size), interpolation=cv2.INTER_LINEAR)
        if kind == "fill":
            d = pen * rng.uniform(0.88, 1.0) * tex
        elif kind == "light":
            d = pen * rng.uniform(0.22, 0.38) * tex
        else:  # an erasure's remains: grey, blotchy, with holes
            holes = (rng.uniform(0, 1, (size // 4 + 1, size // 4 + 1)) > 0.3).astype(np.float32)
            holes = cv2.resize(holes, (size, size), interpolation=cv2.INTER_LINEAR)
            d = pen * rng.uniform(0.3, 0.45) * tex * holes
        _ink(img, mask, x0, y0, d, ink)
        return
    width = max(1, int(round(rng.uniform(1.0, 1.6) * s)))
    if kind == "tick":
        pts = np.array([[lx - 0.6 * r, ly], [lx - 0.15 * r, ly + 0.55 * r],
                        [lx + 0.75 * r, ly - 0.8 * r]]) + rng.normal(0, 0.06 * r, (3, 2))
        cv2.polylines(mask, [np.rint(pts).astype(np.int32)], False, 255, width, cv2.LINE_AA)
    else:
        k = rng.uniform(0.6, 0.85) * r
        for sx in (-1, 1):
            p = np.array([[lx - k, ly - sx * k], [lx + k, ly + sx * k]]) + \
                rng.normal(0, 0.05 * r, (2, 2))
            cv2.line(mask, tuple(np.rint(p[0]).astype(int)), tuple(np.rint(p[1]).astype(int)),
                     255, width, cv2.LINE_AA)
    _ink(img, mask, x0, y0, np.full(mask.shape, pen * rng.uniform(0.85, 1.0), np.float32), ink)


def fill_page(layout: SheetLayout, page: int, dpi: int, rng: np.random.Generator, *,
              unclear_rate: float = 0.03, double_rate: float = 0.02,
              blank_rate: float = 0.08, ink: Ink = "grey") -> Sheet:
    """A clean page with marks: mostly one clear fill per one-answer row, some blanks, some
    doubles, several fills on any-answer rows, and a few unclear marks.

    ``ink``: ``grey`` marks a grey page; ``black`` or ``blue`` ballpoint and ``pencil`` mark a
    colour page (BGR) with that ink's colour — pencil lighter and grainier than a pen. A
    colour page goes to :func:`degrade` as it is: a colour scan keeps it, a grey scan turns
    it grey as a scanner does (luma), not by the reader's rule."""
    img = clean_page(layout, page, dpi)
    if ink == "grey":
        pen = rng.uniform(0.6, 0.95)
    else:
        img = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
        pen = rng.uniform(0.6, 0.85) if ink == "pencil" else rng.uniform(0.75, 1.0)
    truth: dict[str, list[Truth]] = {}
    kinds: dict[tuple[str, int], MarkKind] = {}
    sp = layout.pages[page - 1]
    for blk in sp.blocks:
        for row in blk.rows:
            n = len(row.bubbles)
            t: list[Truth] = ["empty"] * n
            if row.select == "one":
                u = rng.uniform()
                if u < blank_rate:
                    pass
                elif u < blank_rate + double_rate and n > 1:
                    for i in rng.choice(n, 2, replace=False):
                        t[int(i)] = "filled"
                else:
                    t[int(rng.integers(n))] = "filled"
            else:
                for i in range(n):
                    if rng.uniform() < 0.4:
                        t[i] = "filled"
            for i in range(n):
                if rng.uniform() < unclear_rate:
                    t[i] = "unclear"
            for i, (b, ti) in enumerate(zip(row.bubbles, t, strict=True)):
                if ti == "filled":
                    draw_mark(img, rng, b, dpi, "fill", pen, ink)
                elif ti == "unclear":
                    kind: MarkKind = ("light", "erased", "tick", "cross")[int(rng.integers(4))]
                    kinds[(row.key, i)] = kind
                    draw_mark(img, rng, b, dpi, kind, pen, ink)
            truth[row.key] = t
    return Sheet(img, truth, kinds, dpi, {"pen": pen, "ink": ink})


def degrade(img: np.ndarray, rng: np.random.Generator, *, upside_down: bool = False,
            colour: bool = False, phone: bool = False) -> tuple[np.ndarray, dict[str, float]]:
    """Rotation ±10° (plus 180°), scale 0.9–1.1, a perspective tilt, blur, uneven light, noise;
    returns the image (grey, or BGR when ``colour``) before JPEG compression. A colour page
    (BGR) scanned in grey becomes grey by luma first, as a scanner's grey mode does."""
    if img.ndim == 3 and not colour:
        img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    h, w = img.shape[:2]
    angle = rng.uniform(-10, 10) + (180 if upside_down else 0)
    scale = rng.uniform(0.9, 1.1)
    rot = np.vstack([cv2.getRotationMatrix2D((w / 2, h / 2), angle, scale), [0, 0, 1]])
    tilt = 0.00004 if phone else 0.00001
    persp = np.array([[1, 0, 0], [0, 1, 0],
                      [rng.uniform(-tilt, tilt), rng.uniform(-tilt, tilt), 1]])
    centre = np.array([[1, 0, w / 2], [0, 1, h / 2], [0, 0, 1]])
    m = centre @ persp @ np.linalg.inv(centre) @ rot
    corners = cv2.perspectiveTransform(
        np.array([[[0, 0]], [[w, 0]], [[w, h]], [[0, h]]], np.float64), m).reshape(-1, 2)
    margin = rng.uniform(0.01, 0.05) * w
    lo = corners.min(axis=0) - margin
    out_w, out_h = (np.ceil(corners.max(axis=0) + margin - lo)).astype(int).tolist()
    m = np.array([[1, 0, -lo[0]], [0, 1, -lo[1]], [0, 0, 1]]) @ m
    bg = int(rng.uniform(170, 240))
    warped = cv2.warpPerspective(img, m, (out_w, out_h), flags=cv2.INTER_LINEAR,
                                 borderMode=cv2.BORDER_CONSTANT,
                                 borderValue=(bg, bg, bg) if img.ndim == 3 else bg)
    sigma = rng.uniform(0.3, 1.3)
    warped = cv2.GaussianBlur(warped, (0, 0), sigma)
    # uneven light: a smooth field between 0.6 (phone) or 0.8 and 1.0 of full brightness
    field_small = rng.uniform(0.6 if phone else 0.8, 1.0, (3, 3)).astype(np.float32)
    field_small *= rng.uniform(0.85, 1.0)
    light = cv2.resize((field_small * 255).astype(np.uint8), (out_w, out_h),
                       interpolation=cv2.INTER_LINEAR)
    if warped.ndim == 3:
        light = cv2.merge([light] * 3)
    noise_sd = float(rng.uniform(2, 9))
    base = cv2.multiply(warped, light, scale=1 / 255)
    noise = _noise(rng, base.shape)
    out = cv2.addWeighted(base, 1.0, noise, noise_sd / _NOISE_SD, -128 * noise_sd / _NOISE_SD)
    if colour:  # a tinted colour scan: each channel its own gain (paper and light not white)
        tint = rng.uniform(0.85, 1.0, 3)
        planes = cv2.split(out) if out.ndim == 3 else [out] * 3
        out = cv2.merge([cv2.convertScaleAbs(p, alpha=float(t))
                         for p, t in zip(planes, tint, strict=True)])
    return out, {"angle": angle, "scale": scale, "blur": sigma, "noise": noise_sd}


_NOISE_SD = 32.0


@lru_cache(maxsize=1)
def _noise_bank() -> np.ndarray:
    """Gaussian noise (sd 32 around 128) for slicing: drawn once, reused at random offsets."""
    bank = np.empty((4800, 4000), np.uint8)
    cv2.setRNGSeed(12345)
    cv2.randn(bank, 128, _NOISE_SD)
    return bank


def _noise(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    bank = _noise_bank()
    h, w = shape[:2]
    planes = []
    for _ in range(1 if len(shape) == 2 else shape[2]):
        y = int(rng.integers(0, bank.shape[0] - h + 1))
        x = int(rng.integers(0, bank.shape[1] - w + 1))
        planes.append(bank[y:y + h, x:x + w])
    return planes[0] if len(planes) == 1 else cv2.merge(planes)


def jpeg(img: np.ndarray, quality: int) -> bytes:
    ok, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    assert ok
    return bytes(buf)


def truth_layout(copy: ExamCopy, paper_id: str, title: str) -> SheetLayout:
    return layout_copy(paper_id, title, copy)

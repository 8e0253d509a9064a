"""Finding a sheet in an image (OpenCV, zxing-cpp): corner markers, page transform, QR code.

The four ArUco markers' ids say which corner is which, so one homography from their sixteen
corners to the layout's corners undoes rotation at any angle (upside down included), skew,
scale and a phone's perspective. The image is then warped onto a *canonical* raster of the A4
page at :data:`SCALE` pixels per point with y downward; every later step reads positions from
the layout in that raster. The QR code is decoded from its box in the canonical raster (small
and upright, so fast), falling back to the whole image.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, cast

import cv2
import numpy as np
import numpy.typing as npt
import zxingcpp

from quizgen.sheets.layout import ARUCO_DICTIONARY, PAGE_H, PAGE_W, QR_SIZE, QR_X, QR_Y, fiducials

SCALE = 2.0  # canonical pixels per point (144 dpi)
CANON_W = int(math.ceil(PAGE_W * SCALE))
CANON_H = int(math.ceil(PAGE_H * SCALE))
DETECT_SIDES = (640, 1280, 2400)  # long sides tried for marker detection, smallest first

Gray = npt.NDArray[np.uint8]


class SheetNotFound(Exception):
    """The image holds no readable sheet (reason in the message)."""

    def __init__(self, message: str, markers: int = 0) -> None:
        super().__init__(message)
        self.markers = markers


@dataclass(frozen=True)
class Located:
    canon: Gray  # the page, upright, CANON_W × CANON_H
    homography: npt.NDArray[np.float64]  # image pixels → canonical pixels
    markers: int
    residual: float  # RMS error of the marker corners after the fit, canonical pixels


def to_canon(x: float, y: float) -> tuple[float, float]:
    """Layout point (origin bottom-left, y up) → canonical pixel (origin top-left, y down)."""
    return x * SCALE, (PAGE_H - y) * SCALE


_DICT = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, ARUCO_DICTIONARY))


def _detector() -> cv2.aruco.ArucoDetector:
    p = cv2.aruco.DetectorParameters()
    p.adaptiveThreshWinSizeMin = 3
    p.adaptiveThreshWinSizeMax = 23
    p.adaptiveThreshWinSizeStep = 10
    return cv2.aruco.ArucoDetector(_DICT, p)


_DETECTOR = _detector()
_TARGETS = {f.marker_id: np.array([to_canon(x, y) for x, y in f.corners()], np.float32)
            for f in fiducials()}


def _shrink(gray: Gray, f: float) -> Gray:
    """``gray`` scaled by ``f`` ≤ 1: halved by Gaussian pyramid steps, then bilinear (as good as
    area averaging for marker detection, at a fraction of its cost)."""
    if f == 1.0:
        return gray
    img = gray
    while f <= 0.5:
        img = cast(Gray, cv2.pyrDown(img))
        f *= 2
    if f == 1.0:
        return img
    return cast(Gray, cv2.resize(img, None, fx=f, fy=f, interpolation=cv2.INTER_LINEAR))


def _markers(gray: Gray) -> dict[int, npt.NDArray[np.float32]]:
    """Marker id → its four corners in ``gray``'s pixels (only ids 0–3, each seen once)."""
    h, w = gray.shape[:2]
    long_side = max(h, w)
    best: dict[int, npt.NDArray[np.float32]] = {}
    for side in DETECT_SIDES:
        f = min(1.0, side / long_side)
        small = _shrink(gray, f)
        corners, ids, _ = _DETECTOR.detectMarkers(small)
        scale_back = np.float32(gray.shape[1] / small.shape[1])
        found: dict[int, list[npt.NDArray[np.float32]]] = {}
        if ids is not None:
            for c, i in zip(corners, ids.ravel().tolist(), strict=True):
                if i in _TARGETS:
                    found.setdefault(int(i), []).append(
                        np.asarray(c, np.float32).reshape(4, 2) * scale_back)
        got = {i: cs[0] for i, cs in found.items() if len(cs) == 1}
        if len(got) > len(best):
            best = got
        if len(best) == 4 or f == 1.0:
            break
    if best:
        pts = np.concatenate(list(best.values())).astype(np.float32).reshape(-1, 1, 2)
        win = max(2, int(round(long_side / 1000)))
        cv2.cornerSubPix(gray, pts, (win, win), (-1, -1),
                         (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 20, 0.05))
        refined = pts.reshape(-1, 4, 2)
        best = {i: refined[k] for k, i in enumerate(best)}
    return best


def locate(gray: Gray) -> Located:
    """The sheet in ``gray``, warped upright onto the canonical raster."""
    found = _markers(gray)
    if len(found) < 3:
        raise SheetNotFound(f"found {len(found)} of the 4 corner markers (need 3)", len(found))
    src = np.concatenate([found[i] for i in sorted(found)]).astype(np.float32)
    dst = np.concatenate([_TARGETS[i] for i in sorted(found)]).astype(np.float32)
    hom, _ = cv2.findHomography(src, dst, 0)
    if hom is None:
        raise SheetNotFound("the corner markers give no page transform", len(found))
    proj = cv2.perspectiveTransform(src.reshape(-1, 1, 2), hom).reshape(-1, 2)
    residual = float(np.sqrt(np.mean(np.sum((proj - dst) ** 2, axis=1))))
    if residual > 6.0:
        raise SheetNotFound(f"the corner markers do not fit one page (error {residual:.1f} px)",
                            len(found))
    canon = cv2.warpPerspective(gray, hom, (CANON_W, CANON_H), flags=cv2.INTER_LINEAR,
                                borderMode=cv2.BORDER_CONSTANT, borderValue=255)
    return Located(cast(Gray, canon), np.asarray(hom, np.float64), len(found), residual)


def _decode(img: Gray) -> str | None:
    formats = cast(Any, zxingcpp.BarcodeFormat.QRCode)
    for r in zxingcpp.read_barcodes(img, formats=formats):
        if r.valid and r.text:
            return str(r.text)
    return None


def read_qr(located: Located, gray: Gray) -> str | None:
    """The page's QR text: from its box in the canonical raster, else from the whole image."""
    m = 10.0
    x0, y1 = to_canon(QR_X - m, QR_Y - m)
    x1, y0 = to_canon(QR_X + QR_SIZE + m, QR_Y + QR_SIZE + m)
    box = located.canon[max(0, int(y0)):int(y1), max(0, int(x0)):int(x1)]
    text = _decode(box)
    if text is None:
        big = cast(Gray, cv2.resize(box, None, fx=2, fy=2, interpolation=cv2.INTER_CUBIC))
        text = _decode(big)
    if text is None:
        text = _decode(gray)
    return text


def read_qr_anywhere(gray: Gray) -> str | None:
    """A QR code anywhere in the image (for telling a sheet from another page)."""
    return _decode(gray)


__all__ = ["CANON_H", "CANON_W", "SCALE", "Located", "SheetNotFound", "locate", "read_qr",
           "read_qr_anywhere",
           "to_canon"]

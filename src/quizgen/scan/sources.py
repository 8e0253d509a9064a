"""Scan files to page images: multi-page PDFs (pypdfium2) and PNG/JPEG/TIFF images (OpenCV).

A colour image becomes grey by its luma (ITU-R BT.601, what a scanner's grey mode and a JPEG's
own grey plane give), not by its darkest channel: the darkest of three noisy channels makes
white paper look darker and noisier everywhere, while under blue ink one channel (red) is the
darkest throughout, so faint blue marks lost contrast against the paper and were missed. Blue
and black ballpoint and pencil read alike under luma; red ink reads lighter (about two thirds
of black), which the per-sheet calibration absorbs. Every page is named ``FILE:PAGE``
(1-based) in reports.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import cv2
import numpy as np

from quizgen.errors import ImportError_
from quizgen.scan.locate import Gray

IMAGE_SUFFIXES = {".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp", ".webp"}
DEFAULT_DPI = 150.0


@dataclass(frozen=True)
class PageImage:
    file: str
    index: int  # 0-based page of the file
    image: Gray | None
    error: str | None = None

    @property
    def source(self) -> str:
        return f"{self.file}:{self.index + 1}"


def file_digest(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def to_gray(img: np.ndarray[Any, Any]) -> Gray:
    """A decoded image as 8-bit grey: colour by its luma, alpha dropped."""
    if img.dtype != np.uint8:
        img = (img / (256 if img.dtype == np.uint16 else 1)).astype(np.uint8)
    if img.ndim == 2:
        return img
    if img.shape[2] == 4:
        img = img[..., :3]
    if img.shape[2] == 1:
        return np.ascontiguousarray(img[..., 0])
    return cast(Gray, cv2.cvtColor(np.ascontiguousarray(img), cv2.COLOR_BGR2GRAY))


def decode_image(data: bytes) -> Gray | None:
    img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    return None if img is None else to_gray(img)


_REDUCED = ((8, cv2.IMREAD_REDUCED_GRAYSCALE_8), (4, cv2.IMREAD_REDUCED_GRAYSCALE_4),
            (2, cv2.IMREAD_REDUCED_GRAYSCALE_2))


def _pdf_page(pdfium: Any, page: Any, dpi: float) -> Gray:
    """A PDF page as grey pixels at about ``dpi``. A scanner's page is one JPEG: it is decoded
    directly (at 1/2, 1/4 or 1/8 size when the scan is that much finer than ``dpi``, which
    JPEG decodes cheaply); any other page is rendered by PDFium."""
    objs = list(page.get_objects(max_depth=1))
    if len(objs) == 1 and objs[0].type == pdfium.raw.FPDF_PAGEOBJ_IMAGE:
        img = objs[0]
        try:
            jpeg = img.get_filters() == ["DCTDecode"]
        except pdfium.PdfiumError:
            jpeg = False
        if jpeg:
            px_w, px_h = img.get_px_size()
            inches = max(page.get_width(), page.get_height()) / 72.0
            native = max(px_w, px_h) / inches if inches else dpi
            flag = next((f for k, f in _REDUCED if native >= k * dpi * 0.95),
                        cv2.IMREAD_GRAYSCALE)
            data = np.frombuffer(bytes(img.get_data(decode_simple=False)), np.uint8)
            arr = cv2.imdecode(data, flag)
            if arr is not None:
                return cast(Gray, arr)
    # PDFium renders colour faster than grey; its luma is taken as for images
    bitmap = page.render(scale=dpi / 72.0)
    return to_gray(np.ascontiguousarray(bitmap.to_numpy()))


def page_count(path: Path) -> int:
    if path.suffix.lower() == ".pdf":
        import pypdfium2 as pdfium

        try:
            return len(pdfium.PdfDocument(str(path)))
        except pdfium.PdfiumError:
            return 1
    return 1


def pages(path: Path, *, dpi: float = DEFAULT_DPI, name: str | None = None,
          only: set[int] | None = None) -> Iterator[PageImage]:
    """Every page image of a scan file (or the 0-based pages in ``only``), named ``name``
    (default: the path); a page that cannot be read carries its error."""
    name = name or str(path)
    suffix = path.suffix.lower()
    if suffix == ".pdf":
        import pypdfium2 as pdfium

        try:
            doc = pdfium.PdfDocument(str(path))
        except (pdfium.PdfiumError, OSError) as exc:
            yield PageImage(name, 0, None, f"not a readable PDF ({exc})")
            return
        try:
            for k in range(len(doc)):
                if only is not None and k not in only:
                    continue
                try:
                    yield PageImage(name, k, _pdf_page(pdfium, doc[k], dpi))
                except pdfium.PdfiumError as exc:
                    yield PageImage(name, k, None, f"page cannot be rasterised ({exc})")
        finally:
            doc.close()
        return
    if suffix not in IMAGE_SUFFIXES:
        raise ImportError_(f"{name}: not a PDF or an image (.pdf, .png, .jpg, .tif)")
    try:
        data = path.read_bytes()
    except OSError as exc:
        yield PageImage(name, 0, None, f"cannot read the file ({exc.strerror})")
        return
    img = decode_image(data)
    yield PageImage(name, 0, img, None if img is not None else "not a decodable image")


__all__ = ["DEFAULT_DPI", "PageImage", "decode_image", "file_digest", "page_count", "pages",
           "to_gray"]

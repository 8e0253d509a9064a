"""Scan files to page images: multi-page PDFs (pypdfium2) and PNG/JPEG/TIFF images (OpenCV).

A colour image becomes grey by its darkest channel, so blue or red ink reads as dark as black
on white paper. Every page is named ``FILE:PAGE`` (1-based) in reports.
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
    """A decoded image as 8-bit grey: colour by its darkest channel, alpha dropped."""
    if img.dtype != np.uint8:
        img = (img / (256 if img.dtype == np.uint16 else 1)).astype(np.uint8)
    if img.ndim == 2:
        return img
    if img.shape[2] == 4:
        img = img[..., :3]
    if img.shape[2] == 1:
        return np.ascontiguousarray(img[..., 0])
    low = cv2.min(img[..., 0], img[..., 1])
    return cast(Gray, cv2.min(low, img[..., 2]))


def decode_image(data: bytes) -> Gray | None:
    img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    return None if img is None else to_gray(img)


def page_count(path: Path) -> int:
    if path.suffix.lower() == ".pdf":
        import pypdfium2 as pdfium

        try:
            return len(pdfium.PdfDocument(str(path)))
        except pdfium.PdfiumError:
            return 1
    return 1


def pages(path: Path, *, dpi: float = DEFAULT_DPI) -> Iterator[PageImage]:
    """Every page image of a scan file; a page that cannot be read carries its error."""
    name = str(path)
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
                try:
                    bitmap = doc[k].render(scale=dpi / 72.0, grayscale=True)
                    arr = bitmap.to_numpy()
                    yield PageImage(name, k, to_gray(np.ascontiguousarray(arr)))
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

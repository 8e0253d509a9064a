"""Any rotation, a mirror-free perspective and a small or large image: the same bubbles."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from tests.scan_sim import Sheet, fill_page
from tests.sheet_fixtures import PAPER_ID, TITLE, sample_copy

from quizgen.scan.page import read_page
from quizgen.sheets.layout import SheetLayout, layout_copy


@pytest.fixture(scope="module")
def sheet() -> tuple[SheetLayout, Sheet]:
    lay = layout_copy(PAPER_ID, TITLE, sample_copy(42))
    return lay, fill_page(lay, 1, 150, np.random.default_rng(42), unclear_rate=0.0)


def _rotate(img: np.ndarray, angle: float, scale: float = 1.0) -> np.ndarray:
    h, w = img.shape
    m = cv2.getRotationMatrix2D((w / 2, h / 2), angle, scale)
    c, s = abs(m[0, 0]), abs(m[0, 1])
    nw, nh = int(h * s + w * c) + 20, int(h * c + w * s) + 20
    m[:, 2] += (nw - w) / 2, (nh - h) / 2
    return cv2.warpAffine(img, m, (nw, nh), borderValue=200)


@pytest.mark.parametrize("angle,scale", [(90, 1.0), (-90, 1.0), (45, 1.0), (135, 0.8),
                                         (200, 1.6), (0, 0.55)])
def test_any_angle_and_size(sheet: tuple[SheetLayout, Sheet], angle: float,
                            scale: float) -> None:
    lay, sh = sheet
    img = _rotate(sh.image, angle, scale)
    read = read_page("x.png:1", img, PAPER_ID, {lay.copy_id: lay}.get)
    assert read.status == "ok", read.reason
    assert read.states == sh.truth

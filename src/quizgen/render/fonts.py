"""The DejaVu text fonts the PDF embeds and figure labels are measured with.

Kept apart from :mod:`quizgen.render.pdf_text` so that measuring a label (every LMS export
with figures does) loads only reportlab's font metrics: not its page layout engine, and not
matplotlib, whose package only ships the font files here.
"""

from __future__ import annotations

import importlib.util
from functools import lru_cache
from pathlib import Path

from reportlab.pdfbase import pdfmetrics
from reportlab.pdfbase.ttfonts import TTFont

from quizgen.errors import RenderError

SERIF = "QZSerif"
SERIF_BOLD = "QZSerif-Bold"
SERIF_ITALIC = "QZSerif-Italic"
SERIF_BOLD_ITALIC = "QZSerif-BoldItalic"
MONO = "QZMono"
SANS = "QZSans"
SANS_BOLD = "QZSans-Bold"

TEXT_FONTS = {
    SERIF: "DejaVuSerif.ttf",
    SERIF_BOLD: "DejaVuSerif-Bold.ttf",
    SERIF_ITALIC: "DejaVuSerif-Italic.ttf",
    SERIF_BOLD_ITALIC: "DejaVuSerif-BoldItalic.ttf",
    MONO: "DejaVuSansMono.ttf",
    SANS: "DejaVuSans.ttf",
    SANS_BOLD: "DejaVuSans-Bold.ttf",
}


@lru_cache(maxsize=1)
def font_dir() -> Path:
    """matplotlib's TrueType folder (``mpl-data/fonts/ttf``), found without importing it
    (the import costs more than an export of a thousand items)."""
    spec = importlib.util.find_spec("matplotlib")
    if spec is None or not spec.submodule_search_locations:
        raise RenderError("matplotlib is not installed: its fonts are needed")
    return Path(next(iter(spec.submodule_search_locations))) / "mpl-data" / "fonts" / "ttf"


def register_text_font(name: str) -> None:
    """Register one of the DejaVu text fonts, once (parsing a TrueType file takes ~0.1 s)."""
    if name not in pdfmetrics.getRegisteredFontNames():
        pdfmetrics.registerFont(TTFont(name, str(font_dir() / TEXT_FONTS[name])))


__all__ = [
    "MONO", "SANS", "SANS_BOLD", "SERIF", "SERIF_BOLD", "SERIF_BOLD_ITALIC", "SERIF_ITALIC",
    "TEXT_FONTS", "font_dir", "register_text_font",
]

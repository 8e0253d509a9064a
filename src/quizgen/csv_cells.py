"""One rule for the cells of every CSV quizgen writes: nothing a spreadsheet would run.

A cell that starts with ``=``, ``+``, ``@``, a tab or a carriage return (or ``-`` when it is not a
number) is a formula to Excel, LibreOffice and Google Sheets; a student named ``=HYPERLINK(…)`` in
a class list must stay a name. Such cells are written with a leading apostrophe, the spreadsheets'
own marker for "text". Numbers are written as the shortest plain decimal.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Sequence

_FORMULA_STARTS = ("=", "+", "@", "\t", "\r")


def _plain_number(x: float) -> str:
    return str(int(x)) if x == int(x) else f"{x:.6f}".rstrip("0").rstrip(".")


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def safe_cell(value: object) -> str:
    """The text of one cell, with formulas defused and ``None`` as empty."""
    if value is None:
        return ""
    if isinstance(value, float):
        return _plain_number(value)
    text = str(value)
    if text[:1] in _FORMULA_STARTS or (text[:1] == "-" and not _is_number(text)):
        return "'" + text
    return text


def csv_text(rows: Iterable[Sequence[object]], *, lineterminator: str = "\n") -> str:
    """Rows as CSV text, every cell through :func:`safe_cell`."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator=lineterminator)
    for row in rows:
        w.writerow([safe_cell(c) for c in row])
    return buf.getvalue()


__all__ = ["csv_text", "safe_cell"]

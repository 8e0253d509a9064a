"""What an item may hold: characters every export format can carry, and sizes every renderer,
exporter and LMS can handle. Checked when a model is built, so nothing past them is stored.

XML 1.0 (Moodle XML, QTI, Blackboard) cannot hold C0 control characters other than tab,
newline and carriage return, nor U+FFFE/U+FFFF; a lone UTF-16 surrogate (``"\\ud800"`` in
JSON) is not a character at all and cannot be encoded as UTF-8.
"""

from __future__ import annotations

import re
from typing import Any

MAX_TEXT_CHARS = 100_000  # one text field (stem, option, explanation, feedback, …)
MAX_OPTIONS = 100
MAX_MATCH_PAIRS = 200
MAX_LIST_ENTRIES = 200  # accepted answers, distractors, outcomes, assets, figure elements
MAX_MARKS = 1_000.0
MAX_NUMBER = 1e100  # numeric answers and tolerances: |x| ≤ this (1e308 ± 1 % is infinity)
MAX_INT = 2**63 - 1  # integers are stored as 64-bit (seeds, positions, versions)
MAX_COORDINATE = 1e6  # figure coordinates and sizes

_BAD_CHAR = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def text_problem(text: str) -> str | None:
    """Why ``text`` cannot be stored and exported, or None when it can."""
    if len(text) > MAX_TEXT_CHARS:
        return f"is {len(text)} characters long; at most {MAX_TEXT_CHARS} are allowed"
    m = _BAD_CHAR.search(text)
    if m is None:
        return None
    ch = ord(m.group(0))
    if 0xD800 <= ch <= 0xDFFF:
        return f"holds a lone UTF-16 surrogate U+{ch:04X} at character {m.start()}"
    return (f"holds the control character U+{ch:04X} at character {m.start()}, which XML "
            "1.0 (and so Moodle XML and QTI) cannot carry")


def check_texts(data: Any) -> Any:
    """Before-validator of the domain models: every string field and list entry is
    storable (the nested models check their own fields)."""
    if not isinstance(data, dict):
        return data
    for key, value in data.items():
        if isinstance(value, str):
            why = text_problem(value)
            if why:
                raise ValueError(f"{key} {why}")
        elif isinstance(value, list | tuple):
            for i, entry in enumerate(value):
                if isinstance(entry, str):
                    why = text_problem(entry)
                    if why:
                        raise ValueError(f"{key}[{i}] {why}")
        elif isinstance(value, dict) and key == "params":
            for name, entry in value.items():
                for text in (name, entry):
                    why = text_problem(text) if isinstance(text, str) else None
                    if isinstance(text, int) and abs(text) > MAX_INT:
                        why = "is an integer too large to store"
                    if why:
                        raise ValueError(f"params[{repr(name)[:40]}] {why}")
    return data

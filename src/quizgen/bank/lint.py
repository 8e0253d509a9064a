"""Checks on a bank's text that loading does not make: today, options named by letter.

"Option (c) has the wrong dimensions" is true of the bank's order only; papers and LMS
exports shuffle the options, so an explanation or a feedback text names an option by a
symbolic reference (``{{opt:3}}``, see :mod:`quizgen.domain.option_refs`). A literal letter
there is reported at its FILE:LINE, with the reference to write instead.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from quizgen.bank.yaml_safe import YamlDoc
from quizgen.domain.option_refs import literal_letter_refs
from quizgen.errors import Location, Problem

CHOICE_TYPES = ("single_choice", "multiple_choice")
_BLOCK_INDICATOR = re.compile(r"[|>][+-]?\d*\s*(#.*)?$")


def _texts(raw: dict[str, Any]) -> Iterator[tuple[tuple[Any, ...], str, str]]:
    """(path inside the item, label, text) of the student-facing texts that explain options."""
    for key in ("explanation", "general_feedback"):
        value = raw.get(key)
        if isinstance(value, str):
            yield (key,), key, value
    for k, opt in enumerate(raw.get("options") or []):
        if isinstance(opt, dict) and isinstance(opt.get("feedback"), str):
            yield ("options", k, "feedback"), f"feedback of option {k + 1}", opt["feedback"]


def _line_of(doc: YamlDoc, lines: list[str], path: tuple[Any, ...], text: str, offset: int) -> int:
    """The file line of ``text[offset]``: exact in a literal block (``|``), else its key's line."""
    line = doc.line_of(path)
    head = lines[line - 1] if 0 < line <= len(lines) else ""
    if _BLOCK_INDICATOR.search(head.split(":", 1)[-1].strip()):
        return line + 1 + text.count("\n", 0, offset)
    return line


def letter_problems(doc: YamlDoc, source: str) -> list[Problem]:
    """Literal option letters in the explanations and feedback of an items-file document."""
    items = doc.data.get("items") if isinstance(doc.data, dict) else None
    if not isinstance(items, list):
        return []
    lines = source.splitlines()
    out: list[Problem] = []
    for i, raw in enumerate(items):
        if not isinstance(raw, dict) or raw.get("type") not in CHOICE_TYPES:
            continue
        n = len(raw.get("options") or [])
        label = f"item {raw.get('id') or i + 1}: "
        for sub, what, text in _texts(raw):
            for offset, found, k in literal_letter_refs(text, n):
                ref = "{{opt:" + str(k + 1) + "}}"
                out.append(Problem(
                    f"{label}{what} names an option by its letter {found!r}, which shuffling "
                    f"changes; write {ref} (the option's place in the bank) instead",
                    Location(doc.file, _line_of(doc, lines, ("items", i, *sub), text, offset)),
                ))
    return out


def lint_items_file(path: Path, shown: str) -> list[Problem]:
    """:func:`letter_problems` of one items file (which has already loaded without errors)."""
    from quizgen.bank.yaml_safe import load_yaml

    raw = path.read_bytes()
    return letter_problems(load_yaml(raw, file=shown), raw.decode("utf-8", errors="replace"))

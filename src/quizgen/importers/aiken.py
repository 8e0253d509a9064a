"""Aiken importer: ``question / A. option … / ANSWER: X`` blocks (Moodle's rules).

A question with fewer than two options, options without a question, or a missing or
dangling ``ANSWER:`` line is reported with its line and skipped; the rest imports.
"""

from __future__ import annotations

import re

import pydantic

from quizgen.domain.items import parse_built_item
from quizgen.domain.ops import ensure_id
from quizgen.errors import Location, Problem
from quizgen.exporters.common import (
    MediaImportResult,
    UsedIds,
    first_error,
    plain_to_markdown,
    unique_id,
)
from quizgen.gc_pause import gc_paused
from quizgen.importers.registry import register
from quizgen.importers.safexml import read_text

_OPTION = re.compile(r"^([A-Z])\s*[.)]\s*(.*)$")
_ANSWER = re.compile(r"^ANSWER\s*:\s*([A-Z])\s*$", re.IGNORECASE)


class AikenImporter:
    name = "aiken"
    description = "Aiken plain-text single-choice questions"

    @gc_paused()
    def read(self, data: bytes, *, filename: str) -> MediaImportResult:
        text = read_text(data, filename=filename).lstrip("\ufeff")
        result = MediaImportResult()
        seen: set[str] = UsedIds()
        stem: list[str] = []
        options: list[tuple[str, str]] = []
        start = 0

        def problem(msg: str, line: int) -> None:
            result.skipped += 1
            result.problems.append(Problem(msg, Location(filename, line)))

        converted: dict[str, str] = {}

        def md(text: str) -> str:  # option texts repeat: each distinct one converted once
            out = converted.get(text)
            if out is None:
                out = converted[text] = plain_to_markdown(text)
            return out

        def reset() -> None:
            stem.clear()
            options.clear()

        for n, raw in enumerate(text.split("\n"), 1):
            line = raw.strip()
            if not line:
                continue
            ans = _ANSWER.match(line)
            opt = _OPTION.match(line)
            if not ans and line.upper().startswith("ANSWER:"):
                problem(f"ANSWER line {line!r} does not name an option letter", n)
                reset()
            elif ans:
                letter = ans.group(1).upper()
                if not stem:
                    problem("ANSWER line without a question", n)
                elif len(options) < 2:
                    problem("a question needs at least two options", start)
                elif letter not in [k for k, _ in options]:
                    problem(f"ANSWER: {letter} names no option of this question", n)
                else:
                    data_ = {
                        "type": "single_choice",
                        "stem": md(" ".join(stem)),
                        "options": [{"text": md(t), "correct": k == letter} for k, t in options],
                    }
                    try:
                        result.items.append(unique_id(ensure_id(parse_built_item(data_)), seen))
                    except pydantic.ValidationError as exc:
                        problem(f"question cannot be imported: {first_error(exc)}", start)
                reset()
            elif opt and stem:
                options.append((opt.group(1).upper(), opt.group(2).strip()))
            elif opt and not stem:
                problem("option line without a question", n)
            else:
                if options:  # a new question began before the previous got its ANSWER line
                    problem("question has no ANSWER line", start)
                    reset()
                if not stem:
                    start = n
                stem.append(line)
        if stem:
            problem("question has no ANSWER line", start)
        return result


register(AikenImporter())

"""Aiken (Moodle's simplest format): single-choice questions only, plain text.

Every other item type, and every feature Aiken has no place for (feedback, solutions,
partial credit, figures), is reported; math stays as ``\\( … \\)`` TeX for Moodle's filter.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from functools import lru_cache
from typing import BinaryIO

from quizgen import markup
from quizgen.domain import Item, SingleChoiceItem
from quizgen.exporters.base import Capabilities, ExportOptions, ExportReport
from quizgen.exporters.common import (
    LossLog,
    check_metadata,
    option_texts_for_shuffled,
    with_option_texts,
)
from quizgen.exporters.registry import register
from quizgen.gc_pause import gc_paused

_OPTION_LIKE = re.compile(r"^[A-Z][.)]\s")
_MAX_OPTIONS = 26


def _tex(tex: str, display: bool) -> str:
    return f"\\[{tex}\\]" if display else f"\\({tex}\\)"


@lru_cache(maxsize=16384)
def aiken_line(text: str) -> str:
    """Text on one line: Markdown dropped, math as ``\\( \\)``, whitespace runs collapsed.

    Pure, so cached by text (options such as "None of these" repeat across a bank)."""
    return " ".join(markup.to_plain(text, math=_tex).split())


def question_aiken(item: SingleChoiceItem, log: LossLog) -> str | None:
    if len(item.options) > _MAX_OPTIONS:
        log.skipped(item, "options", f"Aiken allows at most {_MAX_OPTIONS} options")
        return None
    stem = aiken_line(item.stem)
    if _OPTION_LIKE.match(stem) or stem.upper().startswith("ANSWER:"):
        stem = "Q: " + stem
        log.warn(item, "text", "stem starts like an Aiken option line; prefixed with 'Q: '")
    texts = option_texts_for_shuffled(item, log, "Aiken")
    lines = [stem]
    for k, text in enumerate(texts):
        lines.append(f"{chr(65 + k)}. {aiken_line(text)}")
    lines.append(f"ANSWER: {chr(65 + item.correct_index())}")
    if any(o.feedback for o in item.options) or item.explanation or item.general_feedback:
        log.warn(item, "feedback", "Aiken has no feedback or worked solution")
    if any(o.fraction for o in item.options if not o.correct) or item.negative_marks:
        log.warn(item, "negative_marks", "Aiken cannot deduct marks for wrong options")
    if item.figure is not None or item.assets:
        log.warn(item, "figures", "Aiken carries no figures or files")
    if item.marks != 1:
        log.warn(item, "marks", f"Aiken has no question grade; {item.marks:g} marks become 1")
    if any(b for b in markup.parse(item.stem) if not isinstance(b, markup.Paragraph)):
        log.warn(item, "text", "lists, tables and code blocks are flattened to one line")
    check_metadata(item, log, CAPABILITIES)
    return "\n".join(lines) + "\n\n"


CAPABILITIES = Capabilities(types=frozenset({"single_choice"}), math="tex")


class AikenExporter:
    name = "aiken"
    description = "Aiken plain-text format (single choice only; Moodle: Import → Aiken format)"
    extension = ".txt"
    media_type = "text/plain"
    capabilities = CAPABILITIES

    @gc_paused()
    def export(self, items: Iterable[Item], out: BinaryIO, options: ExportOptions) -> ExportReport:
        log = LossLog(self.name, options)
        buf: list[str] = []
        for item in with_option_texts(items):  # the LMS shuffles: no letters
            if not isinstance(item, SingleChoiceItem):
                log.skipped(item, "type", f"Aiken holds single-choice questions only, not {item.type}")
                continue
            text = question_aiken(item, log)
            if text is None:
                continue
            buf.append(text)
            log.written()
            if len(buf) >= 512:
                out.write("".join(buf).encode("utf-8"))
                buf.clear()
        out.write("".join(buf).encode("utf-8"))
        return log.finish()


register(AikenExporter())

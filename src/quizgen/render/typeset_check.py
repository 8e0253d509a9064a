"""Can every formula of an item be typeset? Checked when an item is saved or imported.

A formula that the PDF cannot lay out (``$\\frac{$``, ``\\input{…}``, an unknown command, 40
nested braces) would otherwise be stored and then fail every paper built from its bank. This
check lays each formula out with the code the PDF uses (:func:`quizgen.render.mathtext.layout`,
through the formula cache, so the build later finds it there), inline formulas as written and
display formulas in display style, line by line.

Time-boxed by construction: a formula over :data:`MAX_FORMULA_CHARS` characters or nested
deeper than :data:`MAX_FORMULA_DEPTH` groups is refused before it is parsed (mathtext's parser
recurses per group), an item may hold at most :data:`MAX_FORMULAS` formulas, and a caller's
``deadline`` (``time.monotonic()``) is checked between formulas.
"""

from __future__ import annotations

import re
import time
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from quizgen import markup
from quizgen.domain.items import Item
from quizgen.errors import LimitExceeded, RenderError

MAX_FORMULA_CHARS = 2_000
MAX_FORMULA_DEPTH = 12
MAX_FORMULAS = 500
_NOT_TEXT = frozenset({"id", "type", "topic", "tags", "language", "licence", "source", "assets",
                       "variant", "bloom", "outcomes", "unit", "kind", "stroke", "fill",
                       "anchor", "misconception", "created", "updated"})
_GROUP = re.compile(r"\\left(?![A-Za-z])|\\right(?![A-Za-z])|(?<!\\)[{}]")


@dataclass(frozen=True)
class FormulaProblem:
    field: str  # e.g. "options.2.text"
    formula: str
    reason: str

    def __str__(self) -> str:
        shown = self.formula if len(self.formula) <= 60 else self.formula[:57] + "..."
        return f"{self.field}: the formula ${shown}$ cannot be typeset: {self.reason}"


def text_fields(item: Item) -> Iterator[tuple[str, str]]:
    """(field path, text) of every Markdown text of ``item`` that holds a ``$``."""
    stack: list[tuple[Any, str]] = [(item.model_dump(exclude_defaults=True), "")]
    while stack:
        node, path = stack.pop()
        if isinstance(node, str):
            if "$" in node:
                yield path, node
        elif isinstance(node, dict):
            stack.extend((v, f"{path}.{k}" if path else str(k))
                         for k, v in reversed(node.items()) if k not in _NOT_TEXT)
        elif isinstance(node, list | tuple):
            stack.extend((v, f"{path}.{i}") for i, v in reversed(list(enumerate(node))))


def depth(tex: str) -> int:
    """Deepest nesting of braces and ``\\left…\\right`` pairs in ``tex``."""
    deepest = level = 0
    for m in _GROUP.finditer(tex):
        level += 1 if m.group(0) in ("{", "\\left") else -1
        deepest = max(deepest, level)
    return deepest


def _layouts(text: str) -> Iterator[tuple[str, str]]:
    """(source formula, line to lay out) exactly as the PDF renderer lays them out."""
    from quizgen.render.mathtext import display_style, split_lines

    display = set()
    for block in markup.parse(text):
        if isinstance(block, markup.MathBlock):
            display.add(block.tex)
            for line in split_lines(block.tex):
                yield block.tex, display_style(line)
    for tex in markup.math_sources(text):
        if tex in display:
            continue  # a display block, laid out above
        for line in split_lines(tex) or [""]:
            yield tex, line


def formula_problems(item: Item, *, deadline: float | None = None) -> list[FormulaProblem]:
    """Every formula of ``item`` that cannot be typeset, with the field and the reason.

    Raises :class:`LimitExceeded` when ``deadline`` passes (the caller's time box).
    """
    from quizgen.render.mathtext import layout

    problems: list[FormulaProblem] = []
    count = 0
    for field, text in text_fields(item):
        try:
            laid = list(_layouts(text))
        except RecursionError:
            problems.append(FormulaProblem(field, text[:60], "nested too deeply"))
            continue
        for tex, line in laid:
            count += 1
            if count > MAX_FORMULAS:
                problems.append(FormulaProblem(field, tex, f"an item may hold at most "
                                               f"{MAX_FORMULAS} formulas"))
                return problems
            if deadline is not None and time.monotonic() > deadline:
                raise LimitExceeded("checking the formulas took too long")
            if len(line) > MAX_FORMULA_CHARS:
                problems.append(FormulaProblem(field, tex, f"longer than {MAX_FORMULA_CHARS} "
                                               "characters"))
                continue
            d = depth(line)
            if d > MAX_FORMULA_DEPTH:
                problems.append(FormulaProblem(field, tex, f"groups nested {d} deep (at most "
                                               f"{MAX_FORMULA_DEPTH})"))
                continue
            try:
                layout(line, 10.0)
            except RenderError as exc:
                problems.append(FormulaProblem(field, tex, _reason(exc.message)))
            except RecursionError:
                problems.append(FormulaProblem(field, tex, "nested too deeply"))
    return problems


def _reason(message: str) -> str:
    """mathtext's own words, without the formula repeated."""
    _, sep, rest = message.partition("$: ")
    return rest if sep else message

"""Native JSON importer: ``{"schema": "quizgen-items/1", "items": [...]}`` or a bare array.

Malformed JSON or another schema is refused whole; an item that fails the model's rules is
reported (``items[N]``, with its line in the file) and skipped, the rest imports.
"""

from __future__ import annotations

import json
import re
from typing import Any

import pydantic

from quizgen.domain import ITEM_LIST_ADAPTER, Item, parse_item
from quizgen.domain.limits import TEXTS_CERTIFIED, json_texts_storable
from quizgen.domain.ops import ensure_id
from quizgen.errors import ImportError_, Location, Problem
from quizgen.exporters.common import MediaImportResult, UsedIds, unique_id
from quizgen.gc_pause import gc_paused
from quizgen.importers.registry import register
from quizgen.importers.safexml import decode_text, read_text, utf8_body

SCHEMA = "quizgen-items/1"


def _item_lines(text: str, count: int, item_depth: int) -> list[int]:
    """Best-effort line of each item: lines where a top-level item object starts."""
    lines: list[int] = []
    depth = 0
    in_str = esc = False
    line = 1
    for ch in text:
        if ch == "\n":
            line += 1
        if in_str:
            if esc:
                esc = False
            elif ch == "\\":
                esc = True
            elif ch == '"':
                in_str = False
            continue
        if ch == '"':
            in_str = True
        elif ch in "{[":
            depth += 1
            if ch == "{" and depth == item_depth and len(lines) < count:
                lines.append(line)
        elif ch in "}]":
            depth -= 1
    return lines


class _Document(pydantic.BaseModel):
    """The whole file for :func:`_validate_whole` (other top-level keys are ignored)."""

    schema_: str = pydantic.Field(alias="schema")
    items: list[Item]


_DOCUMENT = pydantic.TypeAdapter(_Document)
_ARRAY_START = re.compile(rb"[ \t\n\r]*\[")


def _validate_whole(raw: bytes) -> tuple[list[Item], int] | None:
    """Every item, validated straight from the file's UTF-8 bytes, and the nesting depth of
    the items.

    pydantic's own JSON parser builds the models without intermediate dicts, about twice as
    fast as ``json.loads`` and a validation per item; given bytes, it checks the UTF-8 as it
    parses (decoded text, it would encode again first: a sixth of this call's time). Where
    the whole file is proved to hold only storable texts, the models skip looking at each of
    theirs. None if anything at all is wrong, invalid UTF-8 too: the item-by-item path then
    decodes the text as every text format is (Windows-1252 where it is not UTF-8), and
    refuses the file or reports each bad item, as it always did.
    """
    context = {TEXTS_CERTIFIED: True} if json_texts_storable(raw) else None
    try:
        if _ARRAY_START.match(raw):
            return ITEM_LIST_ADAPTER.validate_json(raw, context=context), 2
        doc = _DOCUMENT.validate_json(raw, context=context)
    except (ValueError, RecursionError):  # pydantic's ValidationError is a ValueError
        return None
    return (doc.items, 3) if doc.schema_ == SCHEMA else None


def _raw_items(text: str, filename: str) -> tuple[list[Any], int]:
    """The item mappings as ``json.loads`` reads them, and their nesting depth."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ImportError_(f"{filename}:{exc.lineno}: not valid JSON: {exc.msg}") from None
    except RecursionError:
        raise ImportError_(f"{filename}: JSON nested too deeply") from None
    if isinstance(doc, dict):
        if doc.get("schema") != SCHEMA:
            raise ImportError_(
                f"{filename}: schema {doc.get('schema')!r} is not {SCHEMA!r}"
            )
        raw_items = doc.get("items")
    else:
        raw_items = doc
    if not isinstance(raw_items, list):
        raise ImportError_(f"{filename}: expected a list of items")
    return raw_items, 3 if isinstance(doc, dict) else 2


class _ItemLines:
    """Line of each item in the file, computed only when a problem needs one (from the text,
    or from UTF-8 bytes the parser accepted, decoded then)."""

    def __init__(self, text: str | bytes, count: int, depth: int) -> None:
        self.text, self.count, self.depth = text, count, depth
        self.lines: list[int] | None = None

    def __call__(self, k: int) -> int:
        if self.lines is None:
            text = self.text if isinstance(self.text, str) else decode_text(self.text)
            self.lines = _item_lines(text, self.count, self.depth)
        return self.lines[k] if k < len(self.lines) else 0


class JsonImporter:
    name = "json"
    description = "quizgen native JSON items"

    @gc_paused()
    def read(self, data: bytes, *, filename: str) -> MediaImportResult:
        result = MediaImportResult()
        raw = utf8_body(data, filename=filename)
        whole = None if raw is None else _validate_whole(raw)
        if raw is not None and whole is not None:
            items, depth = whole
            line_of = _ItemLines(raw, len(items), depth)
            numbered = list(enumerate(items))
        else:
            text = read_text(data, filename=filename).lstrip("\ufeff")
            raw_items, depth = _raw_items(text, filename)
            line_of = _ItemLines(text, len(raw_items), depth)
            numbered = []
            for k, entry in enumerate(raw_items):
                try:
                    numbered.append((k, parse_item(entry)))
                except pydantic.ValidationError as exc:
                    line = line_of(k)
                    result.skipped += 1
                    for err in exc.errors()[:5]:
                        loc = ".".join(str(p) for p in err.get("loc", ()))
                        result.problems.append(
                            Problem(f"items[{k}].{loc}: {err.get('msg', '')}",
                                    Location(filename, line))
                        )
        seen: set[str] = UsedIds()
        for k, item in numbered:
            given = item.id
            item = unique_id(ensure_id(item), seen)
            if given and item.id != given:
                result.problems.append(
                    Problem(f"items[{k}]: duplicate id {given!r} renamed {item.id!r}",
                            Location(filename, line_of(k)), "warning")
                )
            result.items.append(item)
        return result


register(JsonImporter())

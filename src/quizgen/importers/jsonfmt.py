"""Native JSON importer: ``{"schema": "quizgen-items/1", "items": [...]}`` or a bare array.

Malformed JSON or another schema is refused whole; an item that fails the model's rules is
reported (``items[N]``, with its line in the file) and skipped, the rest imports.
"""

from __future__ import annotations

import json

import pydantic

from quizgen.domain import parse_item
from quizgen.domain.ops import ensure_id
from quizgen.errors import ImportError_, Location, Problem
from quizgen.exporters.common import MediaImportResult, unique_id
from quizgen.importers.registry import register
from quizgen.importers.safexml import read_text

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


class JsonImporter:
    name = "json"
    description = "quizgen native JSON items"

    def read(self, data: bytes, *, filename: str) -> MediaImportResult:
        text = read_text(data, filename=filename).lstrip("\ufeff")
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
        result = MediaImportResult()
        seen: set[str] = set()
        lines: list[int] | None = None  # computed only when a problem needs a line number

        def line_of(k: int) -> int:
            nonlocal lines
            if lines is None:
                lines = _item_lines(text, len(raw_items), 3 if isinstance(doc, dict) else 2)
            return lines[k] if k < len(lines) else 0

        for k, raw in enumerate(raw_items):
            try:
                item = parse_item(raw)
            except pydantic.ValidationError as exc:
                line = line_of(k)
                result.skipped += 1
                for err in exc.errors()[:5]:
                    loc = ".".join(str(p) for p in err.get("loc", ()))
                    result.problems.append(
                        Problem(f"items[{k}].{loc}: {err.get('msg', '')}", Location(filename, line))
                    )
                continue
            item = unique_id(ensure_id(item), seen)
            if raw.get("id") and item.id != raw.get("id"):
                result.problems.append(
                    Problem(f"items[{k}]: duplicate id {raw['id']!r} renamed {item.id!r}",
                            Location(filename, line_of(k)), "warning")
                )
            result.items.append(item)
        return result


register(JsonImporter())

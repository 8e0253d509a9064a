"""Native JSON: ``{"schema": "quizgen-items/1", "items": [...]}``, lossless and streamed.

Each item is written as :func:`quizgen.domain.item_to_json_dict` gives it (defaults left out,
``id`` and ``type`` first), so the file reads back to equal items.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from typing import Any, BinaryIO

from quizgen.domain import Item, item_to_json_dict
from quizgen.exporters.base import ALL_TYPES, Capabilities, ExportOptions, ExportReport
from quizgen.exporters.common import LossLog
from quizgen.exporters.registry import register
from quizgen.gc_pause import gc_paused

SCHEMA = "quizgen-items/1"

CAPABILITIES = Capabilities(
    types=ALL_TYPES,
    partial_credit=True,
    negative_marks=True,
    feedback=True,
    option_feedback=True,
    units=True,
    tolerance=True,
    math="tex",
    figures=True,
    metadata=True,
    categories=True,
    shuffle_control=True,
)


def item_json(item: Item) -> dict[str, Any]:
    """``item_to_json_dict`` with figures dumped whole: figure primitives need their ``kind``
    discriminator, which ``exclude_defaults`` would drop."""
    data = item_to_json_dict(item)
    if item.figure is not None:
        data["figure"] = item.figure.model_dump(mode="json")
    return data


class JsonExporter:
    name = "json"
    description = "quizgen's native JSON (lossless; read back with `quizgen import json`)"
    extension = ".json"
    media_type = "application/json"
    capabilities = CAPABILITIES

    @gc_paused()
    def export(self, items: Iterable[Item], out: BinaryIO, options: ExportOptions) -> ExportReport:
        log = LossLog(self.name, options)
        out.write(b'{"schema": "' + SCHEMA.encode() + b'", "items": [')
        buf: list[str] = []
        first = True
        for item in items:
            text = json.dumps(item_json(item), ensure_ascii=False, sort_keys=False)
            buf.append(("\n" if first else ",\n") + text)
            first = False
            log.written()
            if len(buf) >= 512:
                out.write("".join(buf).encode("utf-8"))
                buf.clear()
        buf.append("\n]}\n")
        out.write("".join(buf).encode("utf-8"))
        return log.finish()


register(JsonExporter())

"""JSON bytes for the storage and API hot paths: orjson when installed, else the stdlib.

orjson is several times faster at both ends; the fallback keeps quizgen working without it
(same output shape: compact, UTF-8, datetimes as ISO 8601).
"""

from __future__ import annotations

import importlib
import json
from datetime import date, datetime
from types import ModuleType
from typing import Any

_orjson: ModuleType | None
try:
    _orjson = importlib.import_module("orjson")
except ModuleNotFoundError:  # pragma: no cover - depends on the environment
    _orjson = None


def _default(obj: Any) -> Any:
    if isinstance(obj, datetime | date):
        return obj.isoformat()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def dumps(obj: Any) -> bytes:
    if _orjson is not None:
        out: bytes = _orjson.dumps(obj)
        return out
    return json.dumps(obj, ensure_ascii=False, separators=(",", ":"), default=_default).encode()


def loads(data: str | bytes) -> Any:
    if _orjson is not None:
        return _orjson.loads(data)
    return json.loads(data)

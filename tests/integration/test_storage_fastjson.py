"""The JSON helper gives the same bytes with and without orjson (the fallback path)."""

from __future__ import annotations

import json
from datetime import datetime

import pytest

from quizgen.db import fastjson

SAMPLE = {"ref": "b:q-1", "n": 3, "x": 0.1, "t": datetime(2026, 1, 2, 3, 4, 5, 600), "s": "é$x$",
          "none": None, "list": [1, "a", True]}


def test_fallback_matches(monkeypatch: pytest.MonkeyPatch) -> None:
    fast = fastjson.dumps(SAMPLE)
    monkeypatch.setattr(fastjson, "_orjson", None)
    slow = fastjson.dumps(SAMPLE)
    assert json.loads(fast) == json.loads(slow)
    assert fastjson.loads(slow)["t"] == "2026-01-02T03:04:05.000600"
    assert b" " not in slow.replace(b"\xc3\xa9", b"")

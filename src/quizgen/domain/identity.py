"""Stable ids and version hashes.

Rule (documented in README "Identity and versions"):

* ``id`` — given explicitly, or derived **once** when an item is first created as
  ``q-`` + the first 16 hex digits of SHA-256 over the canonical JSON of the *defining*
  fields: ``type``, ``stem``, the options' ``text`` and ``correct`` flags, ``answer``,
  ``source.document``/``source.position`` and, for generated items, the variant's
  generator/version/seed/index/form. Whitespace runs in text are collapsed first, so
  re-importing the same question gives the same id. Once stored, an id never changes:
  edits keep it.
* ``content_hash`` — SHA-256 over the canonical JSON of *everything* except ``id``,
  ``version``, ``created`` and ``updated``. Each distinct hash is one version.

Canonical JSON: UTF-8, keys sorted, no insignificant whitespace, floats via ``repr``.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

_VOLATILE = {"id", "version", "created", "updated"}


def canonical_json(data: Any) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def _norm(text: Any) -> Any:
    return " ".join(text.split()) if isinstance(text, str) else text


def defining_fields(data: dict[str, Any]) -> dict[str, Any]:
    """The subset of an item mapping that fixes its identity."""
    out: dict[str, Any] = {"type": data.get("type"), "stem": _norm(data.get("stem", ""))}
    opts = data.get("options")
    if opts:
        out["options"] = [
            {"text": _norm(o.get("text", "")), "correct": bool(o.get("correct", False))}
            for o in opts
        ]
    if data.get("answer") is not None:
        out["answer"] = data["answer"]
    src = data.get("source") or {}
    if src.get("document") or src.get("position"):
        out["source"] = {"document": src.get("document", ""), "position": src.get("position")}
    var = data.get("variant")
    if var:
        out["variant"] = {
            "generator": var.get("generator"),
            "version": var.get("version"),
            "seed": var.get("seed"),
            "index": var.get("index", 0),
            "form": var.get("form", "mcq"),
        }
    return out


def derive_id(data: dict[str, Any]) -> str:
    """Id for a new item mapping (JSON-mode data) that has none."""
    digest = hashlib.sha256(canonical_json(defining_fields(data)).encode()).hexdigest()
    return "q-" + digest[:16]


def content_hash(data: dict[str, Any]) -> str:
    """Version hash of an item mapping (JSON-mode data)."""
    body = {k: v for k, v in data.items() if k not in _VOLATILE}
    return hashlib.sha256(canonical_json(body).encode()).hexdigest()

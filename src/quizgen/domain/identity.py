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

import orjson

_VOLATILE = ("id", "version", "created", "updated")

# Where orjson's text can differ from ``json.dumps`` (the definition above): a float that
# ``repr`` writes with an exponent (orjson writes 1e-05 as 0.00001), and NaN and the
# infinities, which orjson writes as null. Strings, integers and key order are written alike
# (checked over every code point and a million random floats in
# tests/unit/test_canonical_json.py). Subclasses (str enums), datetimes and dataclasses go
# to json.dumps as well, which writes (or refuses) them as it always has.
_OPTIONS = (orjson.OPT_SORT_KEYS | orjson.OPT_PASSTHROUGH_SUBCLASS
            | orjson.OPT_PASSTHROUGH_DATETIME | orjson.OPT_PASSTHROUGH_DATACLASS)
_DIGITS_AS_ZERO = bytes(48 if 48 <= c <= 57 else c for c in range(256))
_IN_NUMBER = frozenset(b"0.-")  # after _DIGITS_AS_ZERO
_BEFORE_VALUE = frozenset(b":[,")


def _as_value(text: bytes, needle: bytes) -> bool:
    """Whether ``needle`` occurs in ``text`` at the start of a JSON value or inside a number:
    the characters before it, past digits, points and signs, end in ``:``, ``[`` or ``,``.
    Inside a string the same bytes follow a quote or a letter (``"q-5e0…"``, ``"1e5 m"``),
    except in text such as ``"a,1e5"``, which is only sent to the slow path."""
    i = text.find(needle)
    while i >= 0:
        j = i
        while j and text[j - 1] in _IN_NUMBER:
            j -= 1
        if j and text[j - 1] in _BEFORE_VALUE:
            return True
        i = text.find(needle, i + 1)
    return False


def _same_as_json_dumps(out: bytes, data: Any) -> bool:
    """Whether orjson's ``out`` for ``data`` is :func:`_stdlib_canonical`'s text: no number
    written with an exponent or as ``0.0000…``, and any ``null`` a None, not NaN or an
    infinity. Substring searches: a regular expression took longer than the serialisation."""
    zeros = out.translate(_DIGITS_AS_ZERO)
    if (b"0e" in zeros and _as_value(zeros, b"0e")) or (b"0E" in zeros and _as_value(zeros, b"0E")):
        return False
    if b"0.0000" in out and _as_value(out, b"0.0000"):
        return False
    if b"null" in out and _as_value(out, b"null"):
        # NaN reads back as None: the mapping would differ from ``data``.
        return bool(orjson.loads(out) == data)
    return True


def canonical_json_bytes(data: Any) -> bytes:
    """:func:`canonical_json` as UTF-8 bytes: orjson's output where it is provably the same
    text (several times faster: every stored item is hashed), else ``json.dumps``."""
    try:
        out: bytes = orjson.dumps(data, option=_OPTIONS)
    except (TypeError, ValueError):  # integers past 64 bits, keys that are not strings, ...
        pass
    else:
        if _same_as_json_dumps(out, data):
            return out
    return _stdlib_canonical(data).encode()


def _stdlib_canonical(data: Any) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def canonical_json(data: Any) -> str:
    try:
        return canonical_json_bytes(data).decode()
    except UnicodeEncodeError:  # a lone surrogate: json.dumps writes it, encode() cannot
        return _stdlib_canonical(data)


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
    digest = hashlib.sha256(canonical_json_bytes(defining_fields(data))).hexdigest()
    return "q-" + digest[:16]


def content_hash(data: dict[str, Any]) -> str:
    """Version hash of an item mapping (JSON-mode data)."""
    body = dict(data)  # a copy and four removals: a third of a comprehension's time
    for key in _VOLATILE:
        body.pop(key, None)
    return hashlib.sha256(canonical_json_bytes(body)).hexdigest()

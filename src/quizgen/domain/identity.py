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
import re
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
# Digits as "0" and "E" as "e": one search then finds a digit before either exponent letter.
_DIGITS_AS_ZERO = bytes(48 if 48 <= c <= 57 else 101 if c == 69 else c for c in range(256))
_IN_NUMBER = frozenset(b"0.-")  # after _DIGITS_AS_ZERO
_BEFORE_VALUE = frozenset(b":[,")
# Compiled literal searches: about half the time of ``needle in text`` for these short needles
# over a few hundred bytes (CPython 3.11), and the check runs for every stored item.
_ZERO_E = re.compile(rb"0e")
_MANY_ZEROS = re.compile(rb"0\.0000")
_NULL = re.compile(rb"null")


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


def _same_as_json_dumps(out: bytes, data: Any, *, finite: bool = False) -> bool:
    """Whether orjson's ``out`` for ``data`` is :func:`_stdlib_canonical`'s text: no number
    written with an exponent or as ``0.0000…``, and any ``null`` a None, not NaN or an
    infinity (``finite``: the caller knows ``data`` holds neither). Literal searches first,
    the exact look only where one hits."""
    if _ZERO_E.search(zeros := out.translate(_DIGITS_AS_ZERO)) and _as_value(zeros, b"0e"):
        return False
    if _MANY_ZEROS.search(out) and _as_value(out, b"0.0000"):
        return False
    if not finite and _NULL.search(out) and _as_value(out, b"null"):
        # NaN reads back as None: the mapping would differ from ``data``.
        return bool(orjson.loads(out) == data)
    return True


def canonical_json_bytes(data: Any, *, finite: bool = False) -> bytes:
    """:func:`canonical_json` as UTF-8 bytes: orjson's output where it is provably the same
    text (several times faster: every stored item is hashed), else ``json.dumps``. With
    ``finite``, the caller vouches that no float in ``data`` is NaN or infinite (a validated
    item: every domain model refuses them), and a ``null`` is taken for None unread."""
    try:
        out: bytes = orjson.dumps(data, option=_OPTIONS)
    except (TypeError, ValueError):  # integers past 64 bits, keys that are not strings, ...
        pass
    else:
        if _same_as_json_dumps(out, data, finite=finite):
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


def item_body_hash(body: dict[str, Any]) -> str:
    """:func:`content_hash` of a validated item's mapping that already lacks the volatile
    keys: the same digest, without the copy, and with no float that could be NaN."""
    return hashlib.sha256(canonical_json_bytes(body, finite=True)).hexdigest()

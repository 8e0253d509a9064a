"""What an item may hold: characters every export format can carry, and sizes every renderer,
exporter and LMS can handle. Checked when a model is built, so nothing past them is stored.

XML 1.0 (Moodle XML, QTI, Blackboard) cannot hold C0 control characters other than tab,
newline and carriage return, nor U+FFFE/U+FFFF; a lone UTF-16 surrogate (``"\\ud800"`` in
JSON) is not a character at all and cannot be encoded as UTF-8.
"""

from __future__ import annotations

import re
from typing import Any

import orjson
from pydantic import ValidationInfo

MAX_TEXT_CHARS = 100_000  # one text field (stem, option, explanation, feedback, …)
MAX_OPTIONS = 100
MAX_MATCH_PAIRS = 200
MAX_LIST_ENTRIES = 200  # accepted answers, distractors, outcomes, assets, figure elements
MAX_MARKS = 1_000.0
MAX_NUMBER = 1e100  # numeric answers and tolerances: |x| ≤ this (1e308 ± 1 % is infinity)
MAX_INT = 2**63 - 1  # integers are stored as 64-bit (seeds, positions, versions)
MAX_COORDINATE = 1e6  # figure coordinates and sizes

_BAD_CHAR = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def text_problem(text: str) -> str | None:
    """Why ``text`` cannot be stored and exported, or None when it can."""
    if len(text) > MAX_TEXT_CHARS:
        return f"is {len(text)} characters long; at most {MAX_TEXT_CHARS} are allowed"
    m = _BAD_CHAR.search(text)
    if m is None:
        return None
    ch = ord(m.group(0))
    if 0xD800 <= ch <= 0xDFFF:
        return f"holds a lone UTF-16 surrogate U+{ch:04X} at character {m.start()}"
    return (f"holds the control character U+{ch:04X} at character {m.start()}, which XML "
            "1.0 (and so Moodle XML and QTI) cannot carry")


# Bytes of UTF-8 text that are fine: tab, newline, carriage return, and everything from space
# up (bytes from 0x80 belong to other characters, checked apart).
_GOOD_BYTES = bytes([9, 10, 13, *range(32, 256)])


def _all_storable(texts: list[str]) -> bool:
    """Whether every one of ``texts`` is storable (:func:`text_problem` finds nothing), found
    at once: one UTF-8 encoding (a lone surrogate cannot be encoded) and one bytes scan
    for control characters instead of a regular expression per text."""
    if not texts:
        return True
    joined = "\n".join(texts)
    if len(joined) > MAX_TEXT_CHARS and any(len(t) > MAX_TEXT_CHARS for t in texts):
        return False
    return _chars_storable(joined)


def _chars_storable(joined: str) -> bool:
    """Whether ``joined`` holds only storable characters (its length aside)."""
    try:
        raw = joined.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return _bytes_storable(raw)


def _bytes_storable(raw: bytes) -> bool:
    """Whether UTF-8 ``raw`` holds only storable characters (its length aside)."""
    if raw.translate(None, _GOOD_BYTES):
        return False
    return raw.isascii() or _NONCHARACTER.search(raw) is None


def _json_storable(data: dict[str, Any]) -> bool:
    """A quick certificate that every text in ``data``, nested ones too, is storable: its
    JSON by orjson (which refuses lone surrogates) holds no escape of a control character
    other than tab, newline and carriage return (``\\b``, ``\\f``, ``\\u00XX``; escaped
    backslashes taken out first), no U+FFFE or U+FFFF, and is shorter than one text may be.
    False says nothing: the caller looks text by text."""
    try:
        out = orjson.dumps(data)
    except TypeError:  # a lone surrogate, a value orjson does not write, ...
        return False
    return _storable_json(out)


def _storable_json(out: bytes) -> bool:
    """:func:`_json_storable`'s look at orjson's ``out``."""
    if len(out) > MAX_TEXT_CHARS:
        return False
    if b"\\" in out and _UNSTORABLE_ESCAPE.search(out.replace(b"\\\\", b"")):
        return False
    return b"\xef" not in out or _NONCHARACTER.search(out) is None


# Searches that start with a literal byte string: several times faster than ``in`` with
# these needles over a few kilobytes (CPython 3.11), and they run for every stored item.
_UNSTORABLE_ESCAPE = re.compile(rb"\\[bfu]")  # after escaped backslashes are taken out
_NONCHARACTER = re.compile(rb"\xef\xbf[\xbe\xbf]")  # U+FFFE, U+FFFF in UTF-8


def check_texts(data: Any) -> Any:
    """Before-validator of the domain models: every string field and list entry is
    storable (the nested models check their own fields). Every model of every item passes
    here: all of a model's texts are checked at once, and only a model with a problem is
    gone through text by text for the message."""
    if not isinstance(data, dict):
        return data
    if "params" not in data and _json_storable(data):
        return data
    texts: list[str] = []
    fine = True
    for key, value in data.items():
        if isinstance(value, str):
            texts.append(value)
        elif isinstance(value, list | tuple):
            texts.extend([entry for entry in value if isinstance(entry, str)])
        elif isinstance(value, dict) and key == "params":
            for pair in value.items():
                for text in pair:
                    if isinstance(text, str):
                        texts.append(text)
                    elif isinstance(text, int) and abs(text) > MAX_INT:
                        fine = False
    if fine and _all_storable(texts):
        return data
    for key, value in data.items():
        if isinstance(value, str):
            why = text_problem(value)
            if why:
                raise ValueError(f"{key} {why}")
        elif isinstance(value, list | tuple):
            for i, entry in enumerate(value):
                if isinstance(entry, str):
                    why = text_problem(entry)
                    if why:
                        raise ValueError(f"{key}[{i}] {why}")
        elif isinstance(value, dict) and key == "params":
            for name, entry in value.items():
                for text in (name, entry):
                    why = text_problem(text) if isinstance(text, str) else None
                    if isinstance(text, int) and abs(text) > MAX_INT:
                        why = "is an integer too large to store"
                    if why:
                        raise ValueError(f"params[{repr(name)[:40]}] {why}")
    return data


# Validation context key: the caller has proved every text and integer of the input storable
# (see :func:`json_texts_storable`), so the models need not look again.
TEXTS_CERTIFIED = "quizgen.texts_certified"


def texts_storable(data: Any) -> bool:
    """Whether every text of ``data`` (an item mapping an importer built, nested mappings and
    lists too) is storable and every integer at most :data:`MAX_INT`: what each model's
    :func:`check_texts` would find, proved for the whole item at once. False says nothing
    (the models then check, as ever)."""
    try:
        out = orjson.dumps(data)
    except TypeError:  # a lone surrogate, an integer past 64 bits, ...
        return False
    return _storable_json(out) and not _NINETEEN_ZEROS.search(out.translate(_DIGITS_AS_ZERO))


def check_model_texts(data: Any, info: ValidationInfo) -> Any:
    """:func:`check_texts`, unless the validation context certifies the input's texts."""
    context = info.context
    if context is not None and context.get(TEXTS_CERTIFIED) is True:
        return data
    return check_texts(data)


_DIGITS_AS_ZERO = bytes.maketrans(b"123456789", b"000000000")
_INT_TOO_LONG = b"0" * 19  # MAX_INT has 19 digits: every shorter integer is smaller
_NINETEEN_ZEROS = re.compile(_INT_TOO_LONG)  # a literal search (see _UNSTORABLE_ESCAPE)


def json_texts_storable(text: str | bytes) -> bool:
    """Whether every string a JSON document ``text`` (or its UTF-8 bytes) decodes to is
    storable, and every integer in it at most :data:`MAX_INT`: what :func:`check_texts`
    checks of each model, proved for the whole document at once. False says nothing (the
    models then check, as ever).

    A JSON string holds no raw line break (parsers refuse control characters in strings) and
    decodes to at most as many characters as it is written with, so no line longer than
    :data:`MAX_TEXT_CHARS` bounds every string (in bytes, a line is at least as long as in
    characters); without the escapes ``\\b``, ``\\f`` and ``\\uXXXX`` (escaped backslashes
    taken out first) a string decodes only to characters written as they are, and those are
    all storable when the text's own characters are. Bytes are taken as UTF-8 that the
    caller's parser checks: invalid UTF-8 (an encoded surrogate too) fails that parse."""
    if not _lines_at_most(text, MAX_TEXT_CHARS):
        return False
    if isinstance(text, bytes):
        raw = text
    else:
        try:
            raw = text.encode("utf-8")
        except UnicodeEncodeError:  # a lone surrogate
            return False
    if not _bytes_storable(raw):
        return False
    if b"\\" in raw and _UNSTORABLE_ESCAPE.search(raw.replace(b"\\\\", b"")):
        return False
    return not _NINETEEN_ZEROS.search(raw.translate(_DIGITS_AS_ZERO))


def _lines_at_most(text: str | bytes, limit: int) -> bool:
    """Whether no line of ``text`` is longer than ``limit`` characters (bytes): each window
    of ``limit + 1`` from a line's start holds a line break, or ends the text."""
    find = text.rfind
    newline: Any = b"\n" if isinstance(text, bytes) else "\n"
    pos = 0
    while len(text) - pos > limit:
        cut = find(newline, pos, pos + limit + 1)
        if cut < 0:
            return False
        pos = cut + 1
    return True

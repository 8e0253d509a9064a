"""Text search: one tokenizer and one query contract for every store.

Every store answers ``q`` the same way (the contract tests check it on the in-memory fake,
SQLite and PostgreSQL):

* text is cut into **words**: runs of letters and digits (``rope_length`` is two words,
  ``100%`` is ``100``), compared without case and without diacritics (``É`` = ``e``); no
  stemming, no stop words;
* the words of ``q`` are **AND-ed** (at most :data:`MAX_TERMS`); a word ending in ``*`` (at
  least :data:`MIN_PREFIX` letters before it) matches every word it begins: ``pend*``;
  any other character of ``q`` (quotes, ``-``, ``:``, ``NEAR``, parentheses) is plain text,
  never query syntax: a ``q`` without a word matches nothing;
* **rank** by where the words are: tier 0, every word is in the stem or the options (or a
  matching pair); tier 1, some are; tier 2, none is (they are in the explanation, feedback,
  topic or tags). Within a tier, by item (the order items were stored), so keyset pages on
  (tier, item) are stable.

Why tiers, not BM25: a relevance score must be computed for *every* match before the first
page can be sorted (a common word matches tens of thousands of items), while each tier is one
index scan in item order that stops after a page.

The stores index two columns the service precomputes with :func:`search_fields`
(``items.search_main``, ``items.search_more``: the words, space-separated, already folded), so
SQLite's FTS5 and PostgreSQL's parser see only plain words and agree with the fake.
"""

from __future__ import annotations

import unicodedata
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, NamedTuple

MAX_TERMS = 8
MIN_PREFIX = 2
TIERS = (0, 1, 2)
MAIN, MORE = "search_main", "search_more"

# An ASCII letter or digit stays (lower-cased); any other ASCII character separates words.
# Applied to UTF-8 bytes (one table lookup per byte), bytes of other characters pass unchanged.
_ASCII_FOLD = bytes(c + 32 if 65 <= c <= 90 else c if c >= 128 or chr(c).isalnum() else 32
                    for c in range(256))


def words(text: str) -> list[str]:
    """The searchable words of ``text``: letter/digit runs, diacritics and case folded.

    The definition: decompose (NFKD) and drop the combining marks if the text has anything
    to decompose, lower-case, and take the runs of letters and digits. Computed without a
    pass in Python over the characters (this runs for every stored item): each distinct
    non-ASCII character is replaced by its folding (:func:`_folding`, one ``replace``), and
    the ASCII ones are sorted out bytewise."""
    raw = text.encode("utf-8", "surrogatepass")
    if not text.isascii():
        raw = _fold_non_ascii(text, raw)
    return raw.translate(_ASCII_FOLD).decode("utf-8", "surrogatepass").split()


_ASCII_BYTES = bytes(range(128))
_SIGMA = "\u03a3"  # lower-cases by its neighbours (final sigma), not one character at a time


def _non_ascii(raw: bytes) -> set[str]:
    """The distinct non-ASCII characters of a text's UTF-8 bytes ``raw`` (less the ASCII
    ones: half a regular expression's time)."""
    return set(raw.translate(None, _ASCII_BYTES).decode("utf-8", "surrogatepass"))


class _Folding(NamedTuple):
    """What :func:`words`' definition makes of one non-ASCII character."""

    stable: bool  # NFKD leaves it as it is
    mark: bool  # a combining mark
    sigma: bool  # its decomposition holds a capital sigma
    dropped: str  # decomposed, marks dropped
    drop: str  # ... lower-cased, non-alphanumerics as spaces (the text is decomposed)
    keep: str  # itself lower-cased, a non-alphanumeric as a space (nothing to decompose)


def _fold_non_ascii(text: str, raw: bytes) -> bytes:
    """The UTF-8 bytes of ``text`` (``raw``) with its non-ASCII characters folded as
    :func:`words` defines.

    The definition's steps go one character at a time (the marks NFKD would reorder are all
    dropped), but two, which depend on the whole text: whether marks are dropped (the text
    has something to decompose, or marks out of order) and a capital sigma's lower case (by
    its place: the text is lower-cased whole). What a set of characters needs is worked out
    once (:class:`_Plan`): texts of one bank share a few such sets. The replacements are made
    in the bytes (a character's UTF-8 bytes appear nowhere but where it stands)."""
    found = _non_ascii(raw)
    key = frozenset(found)
    plan = _PLANS.get(key)
    if plan is None:
        plan = _plan(found)
        if len(_PLANS) < _MAX_PLANS and len(key) <= _MAX_PLAN_CHARS:
            _PLANS[key] = plan
    dropping = not unicodedata.is_normalized("NFKD", text) if plan.check else plan.dropping
    if plan.sigma:
        return _utf8(_fold_with_sigma(text, found, dropping))
    for ch, target in plan.drop if dropping else plan.keep:
        raw = raw.replace(ch, target)
    return raw


class _Plan(NamedTuple):
    """The replacements one set of non-ASCII characters needs (:func:`_fold_non_ascii`)."""

    sigma: bool  # a capital sigma: the text is lower-cased whole
    check: bool  # only marks to drop, if any: whether they are dropped depends on the text
    dropping: bool  # marks dropped (where ``check`` is false)
    drop: tuple[tuple[bytes, bytes], ...]  # (character, replacement) where marks are dropped
    keep: tuple[tuple[bytes, bytes], ...]  # ... where nothing is decomposed (UTF-8, both)


def _plan(found: set[str]) -> _Plan:
    foldings = [(ch, _folding(ch)) for ch in found]
    stable = all(f.stable for _, f in foldings)
    return _Plan(any(f.sigma for _, f in foldings),
                 stable and any(f.mark for _, f in foldings), not stable,
                 tuple((_utf8(ch), _utf8(f.drop)) for ch, f in foldings if f.drop != ch),
                 tuple((_utf8(ch), _utf8(f.keep)) for ch, f in foldings if f.keep != ch))


def _utf8(text: str) -> bytes:
    return text.encode("utf-8", "surrogatepass")


def _fold_with_sigma(text: str, found: set[str], dropping: bool) -> str:
    """:func:`_fold_non_ascii` of a text holding a capital sigma (in itself or decomposed),
    its marks dropped or not (``dropping``, as its plan decided)."""
    if dropping:
        for ch in found:
            dropped = _folding(ch).dropped
            if dropped != ch:
                text = text.replace(ch, dropped)
    text = text.lower()
    for ch in _non_ascii(_utf8(text)):
        if not ch.isalnum():
            text = text.replace(ch, " ")
    return text


_PLANS: dict[frozenset[str], _Plan] = {}
_MAX_PLANS = 4_096  # sets of characters remembered
_MAX_PLAN_CHARS = 64  # ... of at most this many characters (a hostile text cannot grow it)


_FOLDINGS: dict[str, _Folding] = {}
_MAX_FOLDINGS = 65_536  # characters remembered (a hostile text cannot grow it further)


def _folding(ch: str) -> _Folding:
    try:
        return _FOLDINGS[ch]
    except KeyError:
        pass
    decomposed = unicodedata.normalize("NFKD", ch)
    dropped = "".join(c for c in decomposed if not unicodedata.combining(c))
    folding = _Folding(decomposed == ch, unicodedata.combining(ch) != 0, _SIGMA in decomposed,
                       dropped, _spaced(dropped.lower()), _spaced(ch.lower()))
    if len(_FOLDINGS) < _MAX_FOLDINGS:
        _FOLDINGS[ch] = folding
    return folding


def _spaced(text: str) -> str:
    """``text`` with each non-ASCII character that is not a letter or digit as a space (the
    ASCII ones are sorted out bytewise)."""
    return "".join(c if c.isascii() or c.isalnum() else " " for c in text)


def field_text(parts: Iterable[str]) -> str:
    """The indexed column: the words of ``parts``, space-separated (one pass over them all:
    this runs for every stored item; an empty part adds only a separator)."""
    return " ".join(words(" ".join(parts)))


_SHAPES: dict[type, tuple[bool, bool]] = {}


def _shape(cls: type) -> tuple[bool, bool]:
    """(has options, has true/false feedback) of an item class, looked up once per class."""
    shape = _SHAPES.get(cls)
    if shape is None:
        declared = cls.model_fields  # type: ignore[attr-defined]
        shape = _SHAPES[cls] = ("options" in declared, "feedback_true" in declared)
    return shape


def search_fields(item: Any) -> tuple[str, str]:
    """(stem and options, the rest) of an item: the two ranked columns. Fields are looked up
    by the item's declared fields, not ``getattr`` with a default: a missing attribute of a
    pydantic model raises inside, and cost more than the words themselves."""
    has_options, has_tf = _shape(type(item))
    main = [item.stem]
    more = [item.explanation, item.general_feedback, item.topic, *item.tags]
    if has_options:
        for option in item.options:
            main.append(option.text)
            more.append(option.feedback)
    if item.type == "matching":
        for pair in item.answer.pairs:
            main.append(pair.prompt)
            main.append(pair.match)
    if has_tf:
        more.append(item.feedback_true)
        more.append(item.feedback_false)
    return field_text(main), field_text(more)


@dataclass(frozen=True)
class Term:
    word: str
    prefix: bool = False

    def matches(self, tokens: frozenset[str]) -> bool:
        if not self.prefix:
            return self.word in tokens
        return any(t.startswith(self.word) for t in tokens)


@dataclass(frozen=True)
class TextQuery:
    """The parsed ``q``: its terms (none: matches nothing)."""

    terms: tuple[Term, ...]

    @property
    def tiers(self) -> tuple[int, ...]:
        """The tiers that can hold matches (one term: all in the stem, or none)."""
        if not self.terms:
            return ()
        return TIERS if len(self.terms) > 1 else (0, 2)


def parse_query(q: str) -> TextQuery | None:
    """``None`` when ``q`` is blank (no text filter)."""
    if not q.strip():
        return None
    terms: dict[Term, None] = {}
    for raw in q.split():
        found = words(raw)
        if not found:
            continue
        prefix = raw.endswith("*") and len(found[-1]) >= MIN_PREFIX
        for i, word in enumerate(found):
            terms.setdefault(Term(word, prefix and i == len(found) - 1), None)
    return TextQuery(tuple(terms)[:MAX_TERMS])


def tier_of(query: TextQuery, main: frozenset[str], more: frozenset[str]) -> int | None:
    """The tier of an item with these words, or None when it does not match (the fake's
    implementation of the contract)."""
    in_main = [t.matches(main) for t in query.terms]
    if not query.terms or not all(m or t.matches(more) for m, t in zip(in_main, query.terms,
                                                                       strict=True)):
        return None
    return 0 if all(in_main) else 1 if any(in_main) else 2


# ---------------------------------------------------------------- SQLite FTS5


def _fts_term(term: Term) -> str:
    # A string: FTS5 reads it as one phrase, whatever it holds ('"' doubled).
    quoted = '"' + term.word.replace('"', '""') + '"'
    return quoted + "*" if term.prefix else quoted


def fts5_match(query: TextQuery, tier: int) -> str:
    """The FTS5 ``MATCH`` expression of one tier, every word a quoted string: tier 0 for the
    index of the stem and options alone, tiers 1 and 2 for the index of both columns."""
    terms = [_fts_term(t) for t in query.terms]
    every = "(" + " AND ".join(terms) + ")"
    all_main = f"{MAIN} : {every}"
    any_main = f"{MAIN} : (" + " OR ".join(terms) + ")"
    if tier == 0:
        return every
    if tier == 1:
        return f"({every} AND {any_main}) NOT {all_main}"
    return f"{every} NOT {any_main}"


# ---------------------------------------------------------------- PostgreSQL tsquery


def _ts_term(term: Term) -> str:
    quoted = "'" + term.word.replace("\\", "\\\\").replace("'", "''") + "'"
    return quoted + ":*" if term.prefix else quoted


def pg_tsqueries(query: TextQuery) -> tuple[str, str]:
    """The ``to_tsquery('simple', …)`` texts (every word, any word) a tier combines: tier 0,
    the stem-and-options vector matches every word; tier 1, the full vector matches every
    word and the first some but not all; tier 2, the full vector every word, the first none.
    Plain predicates, no weights: the planner's statistics estimate them (a weighted or
    negated query was estimated at one row and read 100k for a common word)."""
    terms = [_ts_term(t) for t in query.terms]
    return " & ".join(terms), " | ".join(terms)

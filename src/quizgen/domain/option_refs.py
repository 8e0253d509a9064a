"""Symbolic option references in item text: ``{{opt:3}}`` or ``{{opt:ID}}``.

An explanation that says "Option (c) has the wrong dimensions" is wrong as soon as the
options are shuffled. Item text therefore names an option symbolically and every consumer
resolves the reference against the option order it shows:

* ``{{opt:N}}`` — the N-th option (1-based) of the item *as stored*; assembly renumbers it
  when it permutes the options, so a permuted item stays self-consistent;
* ``{{opt:ID}}`` — the option whose ``id`` is ID (ids start with a letter, never all digits).

Papers print the letter of the set's order ("(c)"); an export whose LMS shuffles the options
writes the option's text in quotes instead (see :func:`with_quoted_texts`); quizgen's own JSON
keeps the markup. Pure: no markup parsing, no I/O.

>>> resolve_text("Option {{opt:2}} is $T+V$.", ["", ""], lambda k: f"({'ab'[k]})")
'Option (b) is $T+V$.'
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from typing import Any, TypeVar

from pydantic import BaseModel

M = TypeVar("M", bound=BaseModel)

OPTION_REF = re.compile(r"\{\{\s*opt:\s*([A-Za-z0-9_-]+)\s*\}\}")
OPTION_ID = re.compile(r"^[A-Za-z][A-Za-z0-9_-]{0,63}$")
LETTERS = "abcdefghijklmnopqrstuvwxyz"

# Text fields of an item that may name options (top level, per option, per answer).
ITEM_TEXT_FIELDS = ("stem", "explanation", "general_feedback", "feedback_true", "feedback_false")
OPTION_TEXT_FIELDS = ("text", "feedback")


def has_refs(text: str) -> bool:
    return "{{" in text and OPTION_REF.search(text) is not None


def option_index(ids: Sequence[str], token: str) -> int | None:
    """Index of the option ``token`` names: an explicit id first, else a 1-based position."""
    for k, oid in enumerate(ids):
        if oid and oid == token:
            return k
    if token.isdigit():
        n = int(token)
        if 1 <= n <= len(ids):
            return n - 1
    return None


def resolve_text(text: str, ids: Sequence[str], render: Callable[[int], str]) -> str:
    """``text`` with every resolvable reference replaced by ``render(option index)``."""
    if "{{" not in text:
        return text

    def sub(m: re.Match[str]) -> str:
        k = option_index(ids, m.group(1))
        return m.group(0) if k is None else render(k)

    return OPTION_REF.sub(sub, text)


def unresolved(text: str, ids: Sequence[str]) -> list[str]:
    """The references in ``text`` that name no option (empty: all resolve)."""
    if "{{" not in text:
        return []
    return [m.group(0) for m in OPTION_REF.finditer(text) if option_index(ids, m.group(1)) is None]


def _ids(item: Any) -> list[str]:
    return [o.id for o in getattr(item, "options", None) or []]


def any_refs(item: Any) -> bool:
    """Whether any text of ``item`` holds ``{{`` (cheap: no list, no regex)."""
    fields = item.__dict__  # pydantic keeps fields here; getattr of an absent one is slow
    for f in ITEM_TEXT_FIELDS:
        value = fields.get(f)
        if value and "{{" in value:
            return True
    for o in fields.get("options") or ():
        if "{{" in o.text or "{{" in o.feedback:
            return True
    answer = fields.get("answer")
    return answer is not None and "{{" in answer.__dict__.get("grader_info", "")


def item_texts(item: Any) -> list[tuple[str, str]]:
    """(field label, text) of every text of ``item`` that may hold references."""
    out = [(f, getattr(item, f)) for f in ITEM_TEXT_FIELDS if getattr(item, f, "")]
    for k, o in enumerate(getattr(item, "options", None) or []):
        out += [(f"options[{k}].{f}", getattr(o, f)) for f in OPTION_TEXT_FIELDS if getattr(o, f)]
    answer = getattr(item, "answer", None)
    grader = getattr(answer, "grader_info", "")
    if grader:
        out.append(("answer.grader_info", grader))
    return out


def item_has_refs(item: Any) -> bool:
    return any_refs(item) and any(has_refs(t) for _, t in item_texts(item))


def map_item(item: M, render: Callable[[int], str]) -> M:
    """A copy of ``item`` whose references are replaced by ``render(k)`` (k: index into the
    item's options); the item itself when it has none."""
    if not item_has_refs(item):
        return item
    ids = _ids(item)

    def fix(text: str) -> str:
        return resolve_text(text, ids, render) if text else text

    updates: dict[str, Any] = {}
    for f in ITEM_TEXT_FIELDS:
        value = getattr(item, f, None)
        if isinstance(value, str) and has_refs(value):
            updates[f] = fix(value)
    options = getattr(item, "options", None)
    if options:
        new_options = []
        for o in options:
            changes = {f: fix(getattr(o, f)) for f in OPTION_TEXT_FIELDS if has_refs(getattr(o, f))}
            new_options.append(o.model_copy(update=changes) if changes else o)
        updates["options"] = new_options
    answer = getattr(item, "answer", None)
    grader = getattr(answer, "grader_info", "")
    if answer is not None and grader and has_refs(grader):
        updates["answer"] = answer.model_copy(update={"grader_info": fix(grader)})
    return item.model_copy(update=updates)


def renumbered(item: M, new_position: Mapping[int, int]) -> M:
    """``item`` (in its stored order) with positional references rewritten for the option
    order ``new_position`` (old index → new index) that it is about to be given; id
    references need no change."""
    ids = _ids(item)

    def render_token(k: int) -> str:
        return "{{opt:" + (ids[k] if ids[k] else str(new_position[k] + 1)) + "}}"

    return map_item(item, render_token)


def letter(k: int) -> str:
    return f"({LETTERS[k]})"


def with_letters(item: M) -> M:
    """References as the letters of the item's own option order: "(a)", "(b)", …"""
    return map_item(item, letter)


def quoted(text: str) -> str:
    """An option's text as a neutral reference: the text itself in quotes."""
    return "“" + " ".join(text.split()) + "”"


def with_quoted_texts(item: M) -> M:
    """References as the referred option's text in quotes — for an LMS that shuffles the
    options itself (a letter would name another option there)."""
    if not item_has_refs(item):
        return item
    options = getattr(item, "options", None) or []
    ids = _ids(item)
    # an option text may itself name options ("Both {{opt:1}} and {{opt:2}}"): one level deep
    texts = [resolve_text(o.text, ids, lambda k: quoted(options[k].text)) for o in options]
    return map_item(item, lambda k: quoted(texts[k]))


# --- literal letters: what validation flags ---------------------------------------------------

# Formulas and code are masked first: "$F_i^{(a)}$" is a superscript, not an option.
_MATH_OR_CODE = re.compile(r"\$\$.*?\$\$|\$[^$\n]+?\$|`[^`]*`", re.DOTALL)
_LITERAL = re.compile(
    r"\(\s*([a-hA-H])\s*\)"
    r"|\b(?:[Oo]ptions?|[Cc]hoices?|[Aa]lternatives?)\s+([a-hA-H])\b",
)


_PAREN_LETTER = re.compile(r"\(\s*[a-hA-H]\s*\)")


def _maybe_literal(text: str) -> bool:
    """A cheap pre-check: substring tests and a regex anchored on "(" only."""
    return ("ption" in text or "hoice" in text or "lternative" in text
            or _PAREN_LETTER.search(text) is not None)


def literal_letter_refs(text: str, n_options: int) -> list[tuple[int, str, int]]:
    """(offset, the match, option index) of every option named by a literal letter — "(c)",
    "option b" — outside formulas and code, for letters within the item's ``n_options``."""
    if not text or n_options <= 0 or not _maybe_literal(text):  # the usual case: fast
        return []
    masked = _MATH_OR_CODE.sub(lambda m: " " * len(m.group(0)), text)
    out: list[tuple[int, str, int]] = []
    for m in _LITERAL.finditer(masked):
        k = LETTERS.index((m.group(1) or m.group(2)).lower())
        if k < n_options:
            out.append((m.start(), m.group(0), k))
    return out


def explained_by_letter(item: Any) -> list[tuple[str, str, int]]:
    """(field, the match, option index) of the literal letters in a choice item's explanation,
    general feedback and option feedback (the texts that explain the options)."""
    options = item.__dict__.get("options") or []
    if not options:
        return []
    texts = (item.explanation, item.general_feedback, *[o.feedback for o in options])
    # Every item an import reads passes here: one pre-check of all its texts at once (a match
    # within one text is a match of the joined ones); only the few that pass are labelled.
    if not _maybe_literal("\n".join(texts)):
        return []
    n = len(options)
    labels = ("explanation", "general feedback", *[f"feedback of option {k + 1}" for k in range(n)])
    return [(label, found, j) for label, text in zip(labels, texts, strict=True)
            for _, found, j in literal_letter_refs(text, n)]


def _letters_to_refs(text: str, n_options: int) -> str:
    out: list[str] = []
    last = 0
    for start, found, k in literal_letter_refs(text, n_options):
        end = start + len(found)
        # "(c)" becomes the reference itself; "option c" keeps its word before it
        cut = start if found.startswith("(") else end - 1
        out += (text[last:cut], f"{{{{opt:{k + 1}}}}}")
        last = end
    out.append(text[last:])
    return "".join(out)


def letters_as_refs(item: M) -> M:
    """A choice item whose options keep their written order, with the letters in its
    explanation and feedback turned into ``{{opt:N}}`` references (which print as letters)."""
    options = item.__dict__.get("options") or []
    n = len(options)
    update: dict[str, Any] = {
        "explanation": _letters_to_refs(getattr(item, "explanation", ""), n),
        "general_feedback": _letters_to_refs(getattr(item, "general_feedback", ""), n),
        "options": [o.model_copy(update={"feedback": _letters_to_refs(o.feedback, n)})
                    for o in options],
    }
    return item.model_copy(update=update)


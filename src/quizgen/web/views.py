"""What the item templates show, built from domain items (templates only format).

Two views of one item, kept apart on purpose: :func:`student_view` is built from the fields a
student may see and nothing else — no key, credit, feedback, misconception, solution, seed or
parameters — so a template given it cannot leak them; :func:`instructor_view` adds the rest.
Item text goes through :func:`quizgen.render.html.text_html` (Markdown escaped, formulas as
sanitised MathML); figures are inline SVG drawn from the item's figure description.
"""

from __future__ import annotations

import difflib
import json
from dataclasses import dataclass, field
from typing import Any

from markupsafe import Markup

from quizgen import markup
from quizgen.assemble import LETTERS
from quizgen.bank.repository import StoredItem, VersionRec
from quizgen.domain import (
    EssayItem,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.domain.items import Item, item_to_json_dict
from quizgen.domain.option_refs import map_item
from quizgen.render.html import text_html
from quizgen.render.svg import figure_to_svg

TYPE_NAMES = {
    "single_choice": "Single choice", "multiple_choice": "Multiple choice",
    "true_false": "True / false", "numeric": "Numeric", "short_answer": "Short answer",
    "matching": "Matching", "essay": "Essay",
}


def _lettered(item: Item) -> Item:
    """Option references (``{{opt:3}}``) as the letters of the stored order."""
    return map_item(item, lambda k: f"({LETTERS[k]})" if k < len(LETTERS) else f"({k + 1})")


def _figure(item: Item) -> Markup | None:
    return Markup(figure_to_svg(item.figure, width_px=360)) if item.figure else None


def student_view(item: Item) -> dict[str, Any]:
    """The item as a student sees it: stem, figure, the choices; nothing that gives it away."""
    view: dict[str, Any] = {"stem": text_html(item.stem), "figure": _figure(item),
                            "options": [], "matching": None, "answer_line": None,
                            "multiple": False}
    if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
        view["options"] = [{"label": LETTERS[k], "html": text_html(o.text, inline=True)}
                           for k, o in enumerate(item.options)]
        view["multiple"] = isinstance(item, MultipleChoiceItem)
    elif isinstance(item, TrueFalseItem):
        view["options"] = [{"label": "a", "html": Markup("True")},
                           {"label": "b", "html": Markup("False")}]
    elif isinstance(item, NumericItem):
        view["answer_line"] = item.answer.unit
    elif isinstance(item, ShortAnswerItem):
        view["answer_line"] = ""
    elif isinstance(item, MatchingItem):
        # the stored order pairs prompt k with match k: list the matches alphabetically
        matches = [p.match for p in item.answer.pairs] + list(item.answer.distractors)
        matches.sort(key=lambda m: markup.to_plain(m).casefold())
        view["matching"] = {
            "prompts": [text_html(p.prompt, inline=True) for p in item.answer.pairs],
            "matches": [{"label": LETTERS[k] if k < len(LETTERS) else str(k + 1),
                         "html": text_html(m, inline=True)} for k, m in enumerate(matches)],
        }
    elif isinstance(item, EssayItem):
        view["answer_line"] = None
    return view


def instructor_view(item: Item) -> dict[str, Any]:
    """Everything: key and credit, feedback, misconceptions, solution, variant, provenance."""
    item = _lettered(item)
    view: dict[str, Any] = {
        "options": [], "key": [], "feedback": [], "pairs": [], "distractors": [],
        "explanation": text_html(item.explanation) if item.explanation else None,
        "general_feedback": text_html(item.general_feedback) if item.general_feedback else None,
        "source": item.source.model_dump(exclude_none=True) if item.source else None,
        "variant": item.variant.model_dump() if item.variant else None,
        "licence": item.licence, "outcomes": item.outcomes,
    }
    if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
        view["options"] = [{
            "label": LETTERS[k], "html": text_html(o.text, inline=True), "correct": o.correct,
            "fraction": o.fraction, "misconception": o.misconception or "",
            "feedback": text_html(o.feedback, inline=True) if o.feedback else None,
        } for k, o in enumerate(item.options)]
    elif isinstance(item, TrueFalseItem):
        view["key"] = ["True" if item.answer.value else "False"]
        view["feedback"] = [(label, text_html(text, inline=True)) for label, text in
                            (("If True", item.feedback_true), ("If False", item.feedback_false))
                            if text]
    elif isinstance(item, NumericItem):
        a = item.answer
        parts = [f"{a.value:g}"]
        if a.tolerance_abs:
            parts.append(f"± {a.tolerance_abs:g}")
        if a.tolerance_rel:
            parts.append(f"(± {a.tolerance_rel * 100:g} %)")
        if a.unit:
            parts.append(a.unit)
        if a.sig_figs:
            parts.append(f"[{a.sig_figs} significant figures]")
        view["key"] = [" ".join(parts)]
    elif isinstance(item, ShortAnswerItem):
        view["key"] = list(item.answer.accepted) + (
            ["(case-sensitive)"] if item.answer.case_sensitive else [])
    elif isinstance(item, MatchingItem):
        view["pairs"] = [(text_html(p.prompt, inline=True), text_html(p.match, inline=True))
                         for p in item.answer.pairs]
        view["distractors"] = [text_html(d, inline=True) for d in item.answer.distractors]
    elif isinstance(item, EssayItem):
        if item.answer.grader_info:
            view["feedback"] = [("For the marker", text_html(item.answer.grader_info))]
    return view


@dataclass(frozen=True)
class Row:
    """One search result row."""

    ref: str
    bank: str
    item_id: str
    type: str
    topic: str
    tags: list[str]
    stem: Markup
    version: int


def search_row(stored: StoredItem, item: Item, bank_ref: str) -> Row:
    """``bank_ref``: the name that names the item's bank for the reader (bare or qualified)."""
    return Row(f"{bank_ref}:{stored.item_id}", bank_ref, stored.item_id,
               TYPE_NAMES.get(item.type, item.type), item.topic, list(item.tags),
               text_html(item.stem), stored.version)


def version_text(v: VersionRec) -> list[str]:
    """A version as indented JSON lines, the text two versions are compared by."""
    data = json.loads(v.data)
    for key in ("version", "created", "updated"):
        data.pop(key, None)
    return json.dumps(data, indent=2, ensure_ascii=False, sort_keys=False).splitlines()


def version_diff(old: VersionRec, new: VersionRec) -> list[tuple[str, str]]:
    """(kind, line) of a unified diff between two versions; kind is add, del, hunk or same."""
    out: list[tuple[str, str]] = []
    lines = difflib.unified_diff(version_text(old), version_text(new),
                                 f"version {old.version}", f"version {new.version}",
                                 lineterm="", n=2)
    for line in lines:
        if line.startswith(("+++", "---")):
            continue
        kind = ("add" if line.startswith("+") else "del" if line.startswith("-")
                else "hunk" if line.startswith("@@") else "same")
        out.append((kind, line))
    return out


def item_json(item: Item) -> str:
    return json.dumps(item_to_json_dict(item), indent=2, ensure_ascii=False)


@dataclass
class TopicNode:
    """One level of the topic tree: its path, items here and below, and its children."""

    name: str
    path: str
    count: int = 0
    children: list[TopicNode] = field(default_factory=list)


def topic_tree(counts: dict[str, int]) -> list[TopicNode]:
    """Topic paths (``a/b/c``) with item counts → a tree whose counts include the subtree."""
    root = TopicNode("", "")
    index: dict[str, TopicNode] = {"": root}
    for path in sorted(counts):
        parts = [p for p in path.split("/") if p]
        node = root
        root.count += counts[path]
        for depth in range(len(parts)):
            sub = "/".join(parts[: depth + 1])
            child = index.get(sub)
            if child is None:
                child = TopicNode(parts[depth], sub)
                index[sub] = child
                node.children.append(child)
            child.count += counts[path]
            node = child
    return root.children

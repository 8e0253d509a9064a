"""The item editor's form: item ↔ form fields, and validation errors placed at their field.

One form serves every item type: common fields (stem, solution, topic, tags, difficulty,
Bloom level, marks) and the type's own (choice rows, the numeric answer and tolerances,
accepted answers, matching pairs, true/false key, essay notes). Field names follow the item's
paths with ``-`` (``options-2-text``, ``answer-value``, ``pairs-0-prompt``), so a pydantic
error's location names its field. The model is the only judge of validity: this module only
carries values across, and fields the form does not edit (figure, variant, source, assets)
are kept as they are by :func:`quizgen.bank.service.merge_item`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import pydantic

from quizgen.domain.items import Item, item_to_json_dict

ITEM_TYPES = ("single_choice", "multiple_choice", "true_false", "numeric", "short_answer",
              "matching", "essay")
BLOOM = ("remember", "understand", "apply", "analyze", "evaluate", "create")
CHOICE = ("single_choice", "multiple_choice")
MAX_ROWS = 100
COMMON = ("stem", "explanation", "general_feedback", "topic", "tags", "difficulty", "bloom",
          "marks", "negative_marks")


@dataclass
class ItemForm:
    """The editor's values (strings as typed) and errors by field name."""

    type: str
    values: dict[str, Any] = field(default_factory=dict)
    options: list[dict[str, Any]] = field(default_factory=list)
    pairs: list[dict[str, Any]] = field(default_factory=list)
    errors: dict[str, list[str]] = field(default_factory=dict)

    def names(self) -> list[str]:
        """Every field name the form shows (where an error can be placed)."""
        out = ["id", *COMMON]
        if self.type in CHOICE:
            out.append("options")
            for k in range(len(self.options)):
                out += [f"options-{k}-{f}" for f in ("text", "fraction", "feedback",
                                                     "misconception")]
        elif self.type == "true_false":
            out += ["answer-value", "feedback_true", "feedback_false"]
        elif self.type == "numeric":
            out += [f"answer-{f}" for f in ("value", "tolerance_abs", "tolerance_rel", "unit",
                                           "sig_figs")]
        elif self.type == "short_answer":
            out += ["answer-accepted"]
        elif self.type == "matching":
            out.append("pairs")
            for k in range(len(self.pairs)):
                out += [f"pairs-{k}-prompt", f"pairs-{k}-match"]
            out += ["answer-distractors"]
        elif self.type == "essay":
            out += [f"answer-{f}" for f in ("grader_info", "response_template", "min_words",
                                           "max_words")]
        return out

    @property
    def general_errors(self) -> list[str]:
        return self.errors.get("", [])


def _text(value: Any) -> str:
    return "" if value is None else str(value)


def _num(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return str(value)


def form_of(item: Item | None, type_: str = "single_choice") -> ItemForm:
    """The editor's initial values for ``item`` (a blank form of ``type_`` for a new one)."""
    data: dict[str, Any] = item_to_json_dict(item) if item is not None else {"type": type_}
    t = str(data.get("type", type_))
    form = ItemForm(t)
    v = form.values
    v["id"] = _text(data.get("id"))
    for name in ("stem", "explanation", "general_feedback", "topic", "bloom"):
        v[name] = _text(data.get(name))
    v["tags"] = ", ".join(data.get("tags", []))
    v["difficulty"] = _num(data.get("difficulty"))
    v["marks"] = _num(data.get("marks", 1.0))
    v["negative_marks"] = _num(data.get("negative_marks", 0.0))
    v["shuffle"] = bool(data.get("shuffle", True))
    answer: dict[str, Any] = data.get("answer") or {}
    if t in CHOICE:
        form.options = [{
            "id": _text(o.get("id")), "text": _text(o.get("text")),
            "correct": bool(o.get("correct")), "fraction": _num(o.get("fraction")),
            "feedback": _text(o.get("feedback")), "misconception": _text(o.get("misconception")),
            "fixed_position": bool(o.get("fixed_position")),
        } for o in data.get("options", [])]
        while len(form.options) < 4:
            form.options.append(_blank_option())
    elif t == "true_false":
        v["answer-value"] = "true" if answer.get("value", True) else "false"
        v["feedback_true"] = _text(data.get("feedback_true"))
        v["feedback_false"] = _text(data.get("feedback_false"))
    elif t == "numeric":
        for f in ("value", "tolerance_abs", "tolerance_rel", "sig_figs"):
            v[f"answer-{f}"] = _num(answer.get(f))
        v["answer-unit"] = _text(answer.get("unit"))
    elif t == "short_answer":
        v["answer-accepted"] = "\n".join(answer.get("accepted", []))
        v["answer-case_sensitive"] = bool(answer.get("case_sensitive"))
    elif t == "matching":
        form.pairs = [{"prompt": _text(p.get("prompt")), "match": _text(p.get("match"))}
                      for p in answer.get("pairs", [])]
        while len(form.pairs) < 3:
            form.pairs.append({"prompt": "", "match": ""})
        v["answer-distractors"] = "\n".join(answer.get("distractors", []))
    elif t == "essay":
        for f in ("grader_info", "response_template"):
            v[f"answer-{f}"] = _text(answer.get(f))
        for f in ("min_words", "max_words"):
            v[f"answer-{f}"] = _num(answer.get(f))
    return form


def _blank_option() -> dict[str, Any]:
    return {"id": "", "text": "", "correct": False, "fraction": "", "feedback": "",
            "misconception": "", "fixed_position": False}


def _count(raw: Mapping[str, Any], name: str) -> int:
    try:
        return max(0, min(MAX_ROWS, int(str(raw.get(name, "0")))))
    except ValueError:
        return 0


def read_form(raw: Mapping[str, Any], type_: str) -> ItemForm:
    """The editor's values as submitted (``raw``: the posted form)."""
    t = type_ if type_ in ITEM_TYPES else "single_choice"
    form = ItemForm(t)
    v = form.values

    def get(name: str) -> str:
        value = raw.get(name, "")
        return value if isinstance(value, str) else ""

    for name in ("id", *COMMON):
        v[name] = get(name)
    v["shuffle"] = bool(get("shuffle"))
    if t in CHOICE:
        form.options = [{
            "id": get(f"options-{k}-id"), "text": get(f"options-{k}-text"),
            "correct": bool(get(f"options-{k}-correct")),
            "fraction": get(f"options-{k}-fraction"), "feedback": get(f"options-{k}-feedback"),
            "misconception": get(f"options-{k}-misconception"),
            "fixed_position": bool(get(f"options-{k}-fixed_position")),
        } for k in range(_count(raw, "option_count"))]
        if t == "single_choice" and get("correct_option"):
            chosen = get("correct_option")
            for k, o in enumerate(form.options):
                o["correct"] = str(k) == chosen
    elif t == "true_false":
        for name in ("answer-value", "feedback_true", "feedback_false"):
            v[name] = get(name)
    elif t == "numeric":
        for f in ("value", "tolerance_abs", "tolerance_rel", "unit", "sig_figs"):
            v[f"answer-{f}"] = get(f"answer-{f}")
    elif t == "short_answer":
        v["answer-accepted"] = get("answer-accepted")
        v["answer-case_sensitive"] = bool(get("answer-case_sensitive"))
    elif t == "matching":
        form.pairs = [{"prompt": get(f"pairs-{k}-prompt"), "match": get(f"pairs-{k}-match")}
                      for k in range(_count(raw, "pair_count"))]
        v["answer-distractors"] = get("answer-distractors")
    elif t == "essay":
        for f in ("grader_info", "response_template", "min_words", "max_words"):
            v[f"answer-{f}"] = get(f"answer-{f}")
    return form


class FormErrors(Exception):
    """Values that cannot even be given to the model (a number field holding words)."""

    def __init__(self, errors: dict[str, list[str]]) -> None:
        super().__init__("; ".join(f"{k}: {m}" for k, ms in errors.items() for m in ms))
        self.errors = errors


def _number(form: ItemForm, name: str, value: str, errors: dict[str, list[str]],
            integer: bool = False) -> float | int | None:
    value = value.strip()
    if not value:
        return None
    try:
        return int(value) if integer else float(value)
    except ValueError:
        errors.setdefault(name, []).append(
            "enter a whole number" if integer else "enter a number")
        return None


def _lines(text: str) -> list[str]:
    return [line.strip() for line in text.splitlines() if line.strip()]


def changes_of(form: ItemForm) -> dict[str, Any]:
    """The item fields the form sets (for :func:`quizgen.bank.service.merge_item`)."""
    v = form.values
    errors: dict[str, list[str]] = {}
    out: dict[str, Any] = {"type": form.type}
    for name in ("stem", "explanation", "general_feedback", "topic"):
        out[name] = v.get(name, "").strip() if name == "topic" else v.get(name, "")
    out["tags"] = [t.strip() for t in v.get("tags", "").split(",") if t.strip()]
    out["difficulty"] = _number(form, "difficulty", v.get("difficulty", ""), errors, True)
    out["bloom"] = v.get("bloom") or None
    marks = _number(form, "marks", v.get("marks", ""), errors)
    out["marks"] = 1.0 if marks is None else marks
    neg = _number(form, "negative_marks", v.get("negative_marks", ""), errors)
    out["negative_marks"] = 0.0 if neg is None else neg
    if form.type in CHOICE:
        options = []
        for k, o in enumerate(form.options):
            if not (o["text"].strip() or o["feedback"].strip() or o["correct"]):
                continue  # an empty row is no option
            opt: dict[str, Any] = {"text": o["text"], "correct": o["correct"]}
            if o["id"]:
                opt["id"] = o["id"]
            frac = _number(form, f"options-{k}-fraction", o["fraction"], errors)
            if frac is not None:
                opt["fraction"] = frac
            if o["feedback"]:
                opt["feedback"] = o["feedback"]
            if o["misconception"].strip():
                opt["misconception"] = o["misconception"].strip()
            if o["fixed_position"]:
                opt["fixed_position"] = True
            options.append(opt)
        out["options"] = options
        out["shuffle"] = bool(v.get("shuffle"))
    elif form.type == "true_false":
        out["answer"] = {"value": v.get("answer-value") != "false"}
        out["feedback_true"] = v.get("feedback_true", "")
        out["feedback_false"] = v.get("feedback_false", "")
    elif form.type == "numeric":
        answer: dict[str, Any] = {"unit": v.get("answer-unit", "").strip()}
        for f, integer in (("value", False), ("tolerance_abs", False),
                           ("tolerance_rel", False), ("sig_figs", True)):
            number = _number(form, f"answer-{f}", v.get(f"answer-{f}", ""), errors, integer)
            if number is not None:
                answer[f] = number
        if "value" not in answer and "answer-value" not in errors:
            errors["answer-value"] = ["enter the answer's value"]
        out["answer"] = answer
    elif form.type == "short_answer":
        out["answer"] = {"accepted": _lines(v.get("answer-accepted", "")),
                         "case_sensitive": bool(v.get("answer-case_sensitive"))}
    elif form.type == "matching":
        out["answer"] = {
            "pairs": [{"prompt": p["prompt"], "match": p["match"]} for p in form.pairs
                      if p["prompt"].strip() or p["match"].strip()],
            "distractors": _lines(v.get("answer-distractors", "")),
        }
        out["shuffle"] = bool(v.get("shuffle"))
    elif form.type == "essay":
        essay: dict[str, Any] = {"grader_info": v.get("answer-grader_info", ""),
                                 "response_template": v.get("answer-response_template", "")}
        for f in ("min_words", "max_words"):
            number = _number(form, f"answer-{f}", v.get(f"answer-{f}", ""), errors, True)
            if number is not None:
                essay[f] = number
        out["answer"] = essay
    if errors:
        raise FormErrors(errors)
    return out


def place_errors(form: ItemForm, exc: pydantic.ValidationError) -> None:
    """Put each of the model's errors at the field it is about (else at the top)."""
    names = set(form.names())
    for err in exc.errors():
        loc = [str(p) for p in err.get("loc", ())]
        if loc and loc[0] == form.type:  # the union's tag
            loc = loc[1:]
        if loc[:2] == ["answer", "pairs"]:
            loc = loc[1:]
        message = str(err.get("msg", "invalid")).removeprefix("Value error, ")
        form.errors.setdefault(_field_for(loc, names), []).append(message)


def place_problem_fields(form: ItemForm, messages: list[str], prefix: str) -> None:
    """Errors like ``item.options.2.text: the formula … cannot be typeset`` at their field."""
    names = set(form.names())
    for message in messages:
        path, _, reason = message.removeprefix(prefix + ".").partition(": ")
        loc = path.split(".")
        if loc[:2] == ["answer", "pairs"]:
            loc = loc[1:]
        where = _field_for(loc, names)
        form.errors.setdefault(where, []).append(reason if where else message)


def _field_for(loc: list[str], names: set[str]) -> str:
    while loc:
        name = "-".join(loc)
        if name in names:
            return name
        loc = loc[:-1]
    return ""

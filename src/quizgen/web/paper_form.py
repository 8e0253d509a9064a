"""The paper builder's form: flat HTML fields ⇄ a :class:`~quizgen.papers.spec.PaperSpec`.

Field names follow the spec's paths (``title``, ``sections-0-count`` …) so that each of the
model's validation errors is shown at the field it names. The spec model is the only judge of
what is valid; this module only translates.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from quizgen.domain.items import Item
from quizgen.papers.spec import PaperSpec

ITEM_TYPES = ("single_choice", "multiple_choice", "true_false", "numeric", "short_answer",
              "matching", "essay")
BLOOMS = ("remember", "understand", "apply", "analyse", "evaluate", "create")
MAX_SECTIONS = 20


class FormData:
    """Multi-valued form fields (a starlette ``FormData`` or ``QueryParams``, or a dict)."""

    def __init__(self, data: Any) -> None:
        self._data = data

    def get(self, name: str, default: str = "") -> str:
        v = self._data.get(name)
        return str(v).strip() if v is not None else default

    def getlist(self, name: str) -> list[str]:
        if hasattr(self._data, "getlist"):
            return [str(v) for v in self._data.getlist(name)]
        v = self._data.get(name)
        return [str(x) for x in v] if isinstance(v, list) else ([str(v)] if v is not None else [])


@dataclass
class SectionFields:
    title: str = ""
    source: str = "bank"  # bank | generator
    bank: str = ""
    topic: str = ""
    tags: str = ""
    difficulty: list[str] = field(default_factory=list)
    bloom: list[str] = field(default_factory=list)
    types: list[str] = field(default_factory=list)
    generator: str = ""
    form: str = "mcq"
    count: str = "1"
    marks: str = ""
    instructions: str = ""


@dataclass
class PaperFields:
    """What the form shows: the raw text of every field."""

    title: str = ""
    institution: str = ""
    course: str = ""
    paper_code: str = ""
    date: str = ""
    duration_minutes: str = "60"
    instructions: str = ""
    sets: str = "1"
    seed: str = "0"
    vary: str = "order"
    shuffle_questions: bool = True
    shuffle_options: bool = True
    negative: str = "none"  # none | fraction | marks
    negative_value: str = ""
    sections: list[SectionFields] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)  # spec fields the form does not edit


def _num(text: str) -> Any:
    """A number if ``text`` reads as one, else the text (the model reports it at its field)."""
    if text == "":
        return None
    try:
        return int(text)
    except ValueError:
        try:
            return float(text)
        except ValueError:
            return text


def fields_from_form(form: Any) -> PaperFields:
    f = FormData(form)
    out = PaperFields(
        title=f.get("title"), institution=f.get("institution"), course=f.get("course"),
        paper_code=f.get("paper_code"), date=f.get("date"),
        duration_minutes=f.get("duration_minutes", "60"), instructions=f.get("instructions"),
        sets=f.get("sets", "1"), seed=f.get("seed", "0"), vary=f.get("vary", "order"),
        shuffle_questions=f.get("shuffle_questions") == "on",
        shuffle_options=f.get("shuffle_options") == "on",
        negative=f.get("negative", "none"), negative_value=f.get("negative_value"),
    )
    try:
        n = max(0, min(MAX_SECTIONS, int(f.get("section_count", "1"))))
    except ValueError:
        n = 1
    for k in range(n):
        p = f"sections-{k}-"
        if f.get(p + "remove") == "on":
            continue
        out.sections.append(SectionFields(
            title=f.get(p + "title"), source=f.get(p + "source", "bank"), bank=f.get(p + "bank"),
            topic=f.get(p + "topic"), tags=f.get(p + "tags"),
            difficulty=f.getlist(p + "difficulty"), bloom=f.getlist(p + "bloom"),
            types=f.getlist(p + "types"), generator=f.get(p + "generator"),
            form=f.get(p + "form", "mcq"), count=f.get(p + "count", "1"),
            marks=f.get(p + "marks"), instructions=f.get(p + "instructions"),
        ))
    return out


def fields_from_spec(spec: PaperSpec) -> PaperFields:
    rule = spec.negative_marking
    out = PaperFields(
        title=spec.title, institution=spec.institution, course=spec.course,
        paper_code=spec.paper_code, date=spec.date.isoformat() if spec.date else "",
        duration_minutes=str(spec.duration_minutes), instructions="\n".join(spec.instructions),
        sets=str(spec.sets), seed=str(spec.seed), vary=spec.vary,
        shuffle_questions=spec.shuffle_questions, shuffle_options=spec.shuffle_options,
        negative="none" if rule is None else ("fraction" if rule.fraction is not None
                                              else "marks"),
        negative_value="" if rule is None else f"{rule.fraction if rule.fraction is not None else rule.marks:g}",
    )
    known = set(PaperFields.__dataclass_fields__) | {"negative_marking"}
    data = spec.model_dump(mode="json")
    out.extra = {k: v for k, v in data.items() if k not in known}
    if rule is not None and rule.applies_to != PaperSpec.model_fields["negative_marking"].default:
        out.extra["negative_applies_to"] = list(rule.applies_to)
    for sec in spec.sections:
        out.sections.append(SectionFields(
            title=sec.title, source="generator" if sec.generator else "bank",
            bank=sec.bank or "", topic=sec.topic or "", tags=", ".join(sec.tags),
            difficulty=[str(d) for d in sec.difficulty], bloom=list(sec.bloom),
            types=list(sec.types), generator=sec.generator or "", form=sec.form,
            count=str(sec.count), marks="" if sec.marks is None else f"{sec.marks:g}",
            instructions=sec.instructions,
        ))
        if sec.ids:
            out.extra.setdefault("section_ids", {})[len(out.sections) - 1] = list(sec.ids)
    return out


def spec_data(fields: PaperFields) -> dict[str, Any]:
    """The mapping the spec model validates (empty optional fields left out)."""
    data: dict[str, Any] = {k: v for k, v in fields.extra.items()
                            if k not in ("section_ids", "negative_applies_to")}
    data.update(title=fields.title, institution=fields.institution, course=fields.course,
                paper_code=fields.paper_code, vary=fields.vary,
                duration_minutes=_num(fields.duration_minutes), sets=_num(fields.sets),
                seed=_num(fields.seed), shuffle_questions=fields.shuffle_questions,
                shuffle_options=fields.shuffle_options,
                instructions=[line.strip() for line in fields.instructions.splitlines()
                              if line.strip()])
    if fields.date:
        data["date"] = fields.date
    for key in ("duration_minutes", "sets", "seed"):
        if data[key] is None:
            del data[key]
    if fields.negative in ("fraction", "marks"):
        rule: dict[str, Any] = {fields.negative: _num(fields.negative_value)}
        if "negative_applies_to" in fields.extra:
            rule["applies_to"] = fields.extra["negative_applies_to"]
        data["negative_marking"] = rule
    sections = []
    ids = fields.extra.get("section_ids", {})
    for k, s in enumerate(fields.sections):
        sec: dict[str, Any] = {"title": s.title, "count": _num(s.count),
                               "instructions": s.instructions}
        if s.marks:
            sec["marks"] = _num(s.marks)
        if s.source == "generator":
            sec.update(generator=s.generator or None, form=s.form)
        else:
            sec.update(bank=s.bank or None, topic=s.topic or None,
                       tags=[t.strip() for t in s.tags.split(",") if t.strip()],
                       difficulty=[_num(d) for d in s.difficulty], bloom=list(s.bloom),
                       types=list(s.types))
            picked = ids.get(k, ids.get(str(k)))
            if picked:
                sec["ids"] = picked
        if sec["count"] is None:
            del sec["count"]
        sections.append(sec)
    data["sections"] = sections
    return data


def field_name(loc: Sequence[Any]) -> str:
    """The form field a validation error's location names."""
    parts = [str(p) for p in loc]
    if not parts:
        return "form"
    if parts[0] == "sections" and len(parts) >= 2 and parts[1].isdigit():
        rest = parts[2] if len(parts) > 2 else "source"
        if rest in ("bank", "generator"):
            rest = "source"
        return f"sections-{parts[1]}-{rest}"
    if parts[0] == "negative_marking":
        return "negative"
    return parts[0]


def validate(fields: PaperFields) -> tuple[PaperSpec | None, dict[str, list[str]]]:
    """The spec, or the model's messages by form field."""
    import pydantic

    try:
        return PaperSpec.model_validate(spec_data(fields)), {}
    except pydantic.ValidationError as exc:
        errors: dict[str, list[str]] = {}
        for err in exc.errors():
            msg = str(err.get("msg", "invalid")).removeprefix("Value error, ")
            errors.setdefault(field_name(err.get("loc", ())), []).append(msg)
        return None, errors


def distinct_values(items: Sequence[Item]) -> dict[str, list[str]]:
    """Topics and tags in a bank (for the section fields' suggestions)."""
    topics: set[str] = set()
    tags: set[str] = set()
    for it in items:
        topics.add(it.topic)
        parts = it.topic.split("/")
        topics.update("/".join(parts[:k]) for k in range(1, len(parts)))
        tags.update(it.tags)
    return {"topics": sorted(t for t in topics if t), "tags": sorted(tags)}


def section_errors(errors: Mapping[str, list[str]], k: int) -> dict[str, list[str]]:
    p = f"sections-{k}-"
    return {name[len(p):]: msgs for name, msgs in errors.items() if name.startswith(p)}

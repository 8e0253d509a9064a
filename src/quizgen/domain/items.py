"""The question model: one frozen pydantic class per item type, a discriminated union on ``type``.

All text fields are Markdown (CommonMark subset) with LaTeX math in ``$…$`` / ``$$…$$``;
:mod:`quizgen.markup` is the one parser every renderer and exporter uses.

Option ``fraction`` is a percentage of the item's marks (Moodle's convention): for
``single_choice`` the correct option is worth 100 and the others 0 (or a negative
penalty); for ``multiple_choice`` the fractions of the correct options sum to 100.
"""

from __future__ import annotations

import math
import re
from datetime import datetime
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, field_validator, model_validator

from quizgen.domain.figure import Figure
from quizgen.domain.limits import (
    MAX_INT,
    MAX_LIST_ENTRIES,
    MAX_MARKS,
    MAX_MATCH_PAIRS,
    MAX_NUMBER,
    MAX_OPTIONS,
    TEXTS_CERTIFIED,
    check_model_texts,
    texts_storable,
)
from quizgen.domain.option_refs import OPTION_ID, any_refs, item_texts, unresolved

Bloom = Literal["remember", "understand", "apply", "analyze", "evaluate", "create"]
ItemType = Literal[
    "single_choice",
    "multiple_choice",
    "true_false",
    "numeric",
    "short_answer",
    "matching",
    "essay",
]
ParamValue = float | int | str | bool

_FRACTION_EPS = 1e-6
# A segment of a slash path that is empty or only whitespace (``\s`` is what ``str.strip``
# removes): one scan in C, not a split and a strip per segment.
_EMPTY_SEGMENT = re.compile(r"(?:^|/)\s*(?:/|$)")


class Model(BaseModel):
    """Frozen, strict about unknown fields; every text storable (:mod:`quizgen.domain.limits`)."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    _texts_storable = model_validator(mode="before")(check_model_texts)


class Option(Model):
    id: str = Field(
        default="",
        description="Optional name for references in item text ({{opt:ID}}); a letter first, "
        "never all digits (a number refers to the option's position: {{opt:3}}).",
    )
    text: str
    correct: bool = False
    fraction: float | None = Field(
        default=None,
        ge=-100,
        le=100,
        description="Credit in percent of the item's marks; None = derived from `correct`.",
    )
    feedback: str = ""
    misconception: str | None = Field(
        default=None, description="Catalogue name of the error this distractor models."
    )
    fixed_position: bool = Field(
        default=False,
        description="Keep this option where it is when options are shuffled "
        "(e.g. 'All of these', 'Both (a) and (b)').",
    )

    @field_validator("id")
    @classmethod
    def _id_name(cls, v: str) -> str:
        if v and not OPTION_ID.match(v):
            raise ValueError(
                "an option id starts with a letter and holds letters, digits, '-' or '_' "
                "(at most 64 characters)"
            )
        return v


class NumericAnswer(Model):
    value: float = Field(ge=-MAX_NUMBER, le=MAX_NUMBER)
    tolerance_abs: float | None = Field(default=None, ge=0, le=MAX_NUMBER, allow_inf_nan=False)
    tolerance_rel: float | None = Field(
        default=None, ge=0, le=1e6, allow_inf_nan=False, description="Fraction, e.g. 0.01 = 1 %."
    )
    unit: str = Field(default="", description="Unit as text, e.g. 'm/s^2', 'kg', 'N m'.")
    sig_figs: int | None = Field(default=None, ge=1, le=15)

    @field_validator("value")
    @classmethod
    def _finite(cls, v: float) -> float:
        if not math.isfinite(v):
            raise ValueError("numeric answer must be finite")
        return v

    def tolerance(self) -> float:
        """The absolute half-width of the accepted interval (largest of the two rules)."""
        abs_tol = self.tolerance_abs or 0.0
        rel_tol = (self.tolerance_rel or 0.0) * abs(self.value)
        return max(abs_tol, rel_tol)

    def accepts(self, x: float) -> bool:
        return abs(x - self.value) <= self.tolerance() + 1e-12 * max(1.0, abs(self.value))


class ShortAnswer(Model):
    accepted: list[str] = Field(min_length=1, max_length=MAX_LIST_ENTRIES)
    case_sensitive: bool = False

    @field_validator("accepted")
    @classmethod
    def _nonempty(cls, v: list[str]) -> list[str]:
        if any(not a.strip() for a in v):
            raise ValueError("accepted answers must not be empty")
        return v


class MatchPair(Model):
    prompt: str
    match: str


class MatchingAnswer(Model):
    pairs: list[MatchPair] = Field(min_length=2, max_length=MAX_MATCH_PAIRS)
    distractors: list[str] = Field(default_factory=list, max_length=MAX_LIST_ENTRIES,
                                   description="Extra wrong matches.")

    @model_validator(mode="after")
    def _distinct(self) -> MatchingAnswer:
        prompts = [p.prompt.strip() for p in self.pairs]
        problems = []
        if any(not p for p in prompts) or any(not p.match.strip() for p in self.pairs):
            problems.append("matching prompts and matches must not be empty")
        if len(set(p for p in prompts if p)) != len([p for p in prompts if p]):
            problems.append("matching prompts must be distinct")
        _raise_all(problems)
        return self


class EssayAnswer(Model):
    grader_info: str = Field(default="", description="Notes for the marker (never shown to students).")
    response_template: str = ""
    min_words: int | None = Field(default=None, ge=0, le=1_000_000)
    max_words: int | None = Field(default=None, ge=0, le=1_000_000)


class TrueFalseAnswer(Model):
    value: bool


class Source(Model):
    document: str = ""
    label: str = Field(default="", description="The label as printed, e.g. '13' or '(9)'.")
    position: int | None = Field(default=None, ge=1, le=MAX_INT,
                                 description="1-based order in the document.")
    line: int | None = Field(default=None, ge=1, le=MAX_INT)


class Asset(Model):
    path: str = Field(description="Path relative to the bank folder (no '..', not absolute).")
    media_type: str = ""
    alt: str = ""

    @field_validator("path")
    @classmethod
    def _relative(cls, v: str) -> str:
        p = v.replace("\\", "/")
        if p.startswith("/") or ":" in p.split("/")[0] or any(seg == ".." for seg in p.split("/")):
            raise ValueError("asset paths must be relative to the bank folder, without '..'")
        return p


class Variant(Model):
    generator: str
    version: str
    seed: int = Field(ge=-MAX_INT, le=MAX_INT)
    index: int = Field(default=0, ge=0, le=MAX_INT)
    params: dict[str, ParamValue] = Field(default_factory=dict)
    variant_id: str = ""
    form: Literal["mcq", "numeric"] = "mcq"


class ItemBase(Model):
    id: str = Field(default="", description="Stable identity; derived from content if omitted.")
    stem: str
    explanation: str = Field(default="", description="Worked solution (Markdown + LaTeX).")
    general_feedback: str = ""
    marks: float = Field(default=1.0, ge=0, le=MAX_MARKS, allow_inf_nan=False)
    negative_marks: float = Field(default=0.0, ge=0, le=MAX_MARKS, allow_inf_nan=False)
    topic: str = Field(default="", description="Slash path, e.g. classical-mechanics/lagrange/atwood.")
    tags: list[str] = Field(default_factory=list)
    difficulty: int | None = Field(default=None, ge=1, le=5)
    bloom: Bloom | None = None
    outcomes: list[str] = Field(default_factory=list, max_length=MAX_LIST_ENTRIES)
    language: str = "en"
    licence: str = ""
    source: Source | None = None
    assets: list[Asset] = Field(default_factory=list, max_length=MAX_LIST_ENTRIES)
    figure: Figure | None = None
    variant: Variant | None = None
    version: int = Field(default=1, ge=1, le=MAX_INT)
    created: datetime | None = None
    updated: datetime | None = None

    @field_validator("stem")
    @classmethod
    def _stem_nonempty(cls, v: str) -> str:
        if not v.strip():
            raise ValueError("stem must not be empty")
        return v

    @field_validator("topic")
    @classmethod
    def _topic_path(cls, v: str) -> str:
        v = v.strip().strip("/")
        if v and _EMPTY_SEGMENT.search(v) is not None:
            raise ValueError("topic path has an empty segment")
        return v

    @field_validator("tags")
    @classmethod
    def _tags_clean(cls, v: list[str]) -> list[str]:
        if any(not t.strip() for t in v):
            raise ValueError("tags must not be empty")
        return v

    @model_validator(mode="after")
    def _option_refs_resolve(self) -> ItemBase:
        # Fields are in __dict__: getattr of one this type lacks raises inside pydantic.
        options = self.__dict__.get("options") or ()
        ids = [o.id for o in options]
        named = [i for i in ids if i]
        if len(set(named)) != len(named):
            raise ValueError("option ids must be distinct")
        if not any_refs(self):  # the usual case, checked without building the text list
            return self
        for label, text in item_texts(self):
            bad = unresolved(text, ids)
            if bad:
                what = f"{len(ids)} options" if ids else "no options"
                raise ValueError(f"{label}: {bad[0]} names no option (the item has {what})")
        return self


def _option_text_problems(options: list[Option]) -> list[str]:
    """Every problem of the option texts: empty ones, and each duplicated text once."""
    texts = [" ".join(o.text.split()) for o in options]
    problems = ["option text must not be empty"] if any(not t for t in texts) else []
    seen: set[str] = set()
    reported: set[str] = set()
    for t in texts:
        if t and t in seen and t not in reported:
            problems.append(f"duplicate option text: {t!r}")
            reported.add(t)
        seen.add(t)
    return problems


def _raise_all(problems: list[str]) -> None:
    """One error naming every problem found (pydantic keeps one message per validator)."""
    if problems:
        raise ValueError("; ".join(problems))


class SingleChoiceItem(ItemBase):
    type: Literal["single_choice"] = "single_choice"
    options: list[Option] = Field(min_length=2, max_length=MAX_OPTIONS)
    shuffle: bool = True

    # A field validator, not a model validator: it runs even when another field (the stem)
    # is invalid, so one validation reports every problem of the item.
    @field_validator("options")
    @classmethod
    def _one_correct(cls, options: list[Option]) -> list[Option]:
        problems = _option_text_problems(options)
        n = sum(o.correct for o in options)
        if n == 0:
            problems.append("single_choice needs exactly one correct option; none is marked")
        if n > 1:
            problems.append(f"single_choice needs exactly one correct option; {n} are marked")
        if any(o.correct and o.fraction is not None and abs(o.fraction - 100) > _FRACTION_EPS
               for o in options):
            problems.append("the correct option of a single_choice item is worth 100 %")
        if any(not o.correct and o.fraction is not None and o.fraction > 0 for o in options):
            problems.append("a wrong option cannot carry positive credit in single_choice")
        _raise_all(problems)
        return options

    def correct_index(self) -> int:
        return next(i for i, o in enumerate(self.options) if o.correct)


class MultipleChoiceItem(ItemBase):
    type: Literal["multiple_choice"] = "multiple_choice"
    options: list[Option] = Field(min_length=2, max_length=MAX_OPTIONS)
    shuffle: bool = True

    @field_validator("options")
    @classmethod
    def _fractions(cls, options: list[Option]) -> list[Option]:
        problems = _option_text_problems(options)
        correct = [o for o in options if o.correct]
        if not correct:
            problems.append("multiple_choice needs at least one correct option")
        given = [o.fraction for o in correct if o.fraction is not None]
        if given:
            if len(given) != len(correct):
                problems.append("give a fraction for every correct option or for none")
            elif abs(sum(given) - 100) > 0.01:
                problems.append(
                    f"fractions of the correct options sum to {sum(given):g} %, not 100 %"
                )
            if any(f <= 0 for f in given):
                problems.append("a correct option must carry positive credit")
        if any(not o.correct and o.fraction is not None and o.fraction > 0 for o in options):
            problems.append("a wrong option cannot carry positive credit")
        _raise_all(problems)
        return options

    def fractions(self) -> list[float]:
        """Credit per option in percent, with equal shares where not given explicitly."""
        correct = [o for o in self.options if o.correct]
        share = 100.0 / len(correct)
        wrong_default = -share
        out: list[float] = []
        for o in self.options:
            if o.fraction is not None:
                out.append(o.fraction)
            else:
                out.append(share if o.correct else wrong_default)
        return out


class TrueFalseItem(ItemBase):
    type: Literal["true_false"] = "true_false"
    answer: TrueFalseAnswer
    feedback_true: str = ""
    feedback_false: str = ""


class NumericItem(ItemBase):
    type: Literal["numeric"] = "numeric"
    answer: NumericAnswer


class ShortAnswerItem(ItemBase):
    type: Literal["short_answer"] = "short_answer"
    answer: ShortAnswer


class MatchingItem(ItemBase):
    type: Literal["matching"] = "matching"
    answer: MatchingAnswer
    shuffle: bool = True


class EssayItem(ItemBase):
    type: Literal["essay"] = "essay"
    answer: EssayAnswer = EssayAnswer()


Item = Annotated[
    SingleChoiceItem
    | MultipleChoiceItem
    | TrueFalseItem
    | NumericItem
    | ShortAnswerItem
    | MatchingItem
    | EssayItem,
    Field(discriminator="type"),
]
ChoiceItem = SingleChoiceItem | MultipleChoiceItem

ITEM_ADAPTER: TypeAdapter[Item] = TypeAdapter(Item)
ITEM_LIST_ADAPTER: TypeAdapter[list[Item]] = TypeAdapter(list[Item])


def parse_item(data: Any, *, texts_certified: bool = False) -> Item:
    """Validate a plain mapping into an :data:`Item` (pydantic errors propagate).
    ``texts_certified``: the caller has proved every text of ``data`` storable
    (:func:`~quizgen.domain.limits.texts_storable`), so the models need not look again."""
    if texts_certified:
        return ITEM_ADAPTER.validate_python(data, context=_CERTIFIED)
    return ITEM_ADAPTER.validate_python(data)


_CERTIFIED = {TEXTS_CERTIFIED: True}


def parse_built_item(data: dict[str, Any]) -> Item:
    """:func:`parse_item` of a mapping an importer built: its texts are checked at once for
    the whole item (:func:`~quizgen.domain.limits.texts_storable`), not model by model; where
    that check cannot tell, the models look at their own, as ever."""
    return parse_item(data, texts_certified=texts_storable(data))


def item_to_json_dict(item: Item) -> dict[str, Any]:
    """The item as JSON-compatible data, default-valued fields omitted except ``id``/``type``.

    ``model_dump(mode="json", exclude_defaults=True)``'s own serializer call, without its
    wrapper (bulk loads prepare 100k rows this way). Writing JSON text and reading it back
    with orjson gave the same data in 1.7x the time (every model refuses NaN and the
    infinities, the only values the two write differently). A figure and a variant are
    dumped whole (their discriminators, ``kind``, are defaults but must stay), once: left out
    of the item's call and put back in their place among its fields.
    """
    serializer = item.__pydantic_serializer__
    figure, variant = item.figure, item.variant
    if figure is None and variant is None:
        data: dict[str, Any] = serializer.to_python(item, mode="json", exclude_defaults=True)
        return {"id": item.id, "type": item.type, **data}
    data = serializer.to_python(item, mode="json", exclude_defaults=True, exclude=_WHOLE)
    out: dict[str, Any] = {"id": item.id, "type": item.type}
    later = _after_whole(type(item))
    pending = True
    for key, value in data.items():
        if pending and key in later:
            _put_whole(out, figure, variant)
            pending = False
        out[key] = value
    if pending:
        _put_whole(out, figure, variant)
    return out


_WHOLE: set[str] = {"figure", "variant"}  # never changed
_AFTER_WHOLE: dict[type, frozenset[str]] = {}


def _after_whole(cls: type) -> frozenset[str]:
    """The fields an item class declares after ``figure`` and ``variant`` (its dump's order)."""
    found = _AFTER_WHOLE.get(cls)
    if found is None:
        names = list(cls.model_fields)  # type: ignore[attr-defined]
        last = max(names.index(n) for n in _WHOLE)
        found = _AFTER_WHOLE[cls] = frozenset(names[last + 1:])
    return found


def _put_whole(out: dict[str, Any], figure: Any, variant: Any) -> None:
    # model_dump(mode="json")'s serializer call, without its wrapper (as for the item).
    if figure is not None:
        out["figure"] = figure.__pydantic_serializer__.to_python(figure, mode="json")
    if variant is not None:
        out["variant"] = variant.__pydantic_serializer__.to_python(variant, mode="json")



"""The exam manifest: every copy of a paper, its questions in printed order, and their keys.

A build writes one ``manifest.json`` (:class:`ExamManifest`); the scanner finds a copy's answer
sheet layout from it and marking scores responses against it. It is instructor-only: it holds
keys, weights and variant seeds, so no student-facing view may serve it.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

MANIFEST_FORMAT: Literal["quizgen-exam/1"] = "quizgen-exam/1"

AnswerKind = Literal["single", "multiple", "numeric", "matching", "hand"]
"""How a question is answered on the sheet: one bubble, any bubbles, a digit grid, one bubble
per matching row, or marked by hand (essay, short answer) with score bubbles for the marker."""


class _Model(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class CopyOption(_Model):
    label: str = Field(description="Letter as this copy prints it (A, B, …).")
    option_id: str = Field(default="", description="The option's id or its position in the item.")
    fraction: float = Field(default=0.0, description="Share of the marks, in percent (item's own).")
    misconception: str | None = None
    text: str | None = Field(default=None, description="The option as printed (feedback PDF).")


class NumericKey(_Model):
    value: str = Field(description="The key as an exact decimal string.")
    lower: str = Field(description="Lowest accepted answer, exact decimal string.")
    upper: str = Field(description="Highest accepted answer, exact decimal string.")
    sign: bool = Field(description="Whether the sheet's digit grid has a sign row.")
    int_digits: int = Field(ge=0, description="Digit columns before the decimal point.")
    frac_digits: int = Field(ge=0, description="Digit columns after the decimal point.")


class MatchRow(_Model):
    prompt: str
    labels: tuple[str, ...] = Field(description="Answer letters offered on this row.")
    key: str = Field(description="The correct letter.")


class CopyQuestion(_Model):
    number: int = Field(ge=1, description="Question number as printed on this copy.")
    item_id: str
    bank: str | None = None
    version: str | None = Field(default=None, description="Content hash of the item version.")
    generator: str | None = None
    variant_seed: int | None = None
    variant_id: str | None = None
    variant_index: int | None = Field(default=None, description="Index of the variant drawn "
                                      "with variant_seed (with the generator, rebuilds it).")
    kind: AnswerKind
    marks: float
    penalty: float = Field(default=0.0, ge=0, description="Marks taken off for a wrong answer.")
    options: tuple[CopyOption, ...] = ()
    numeric: NumericKey | None = None
    matching: tuple[MatchRow, ...] = ()
    hand_max: int | None = Field(default=None, description="Highest score a marker can bubble.")
    stem: str | None = Field(default=None, description="The question as printed (feedback PDF).")
    answer_text: str | None = Field(default=None, description="The key in words, as printed.")
    solution: str | None = Field(default=None, description="Worked solution of this variant.")


class ExamCopy(_Model):
    copy_id: str
    student_id: str | None = None
    student_name: str | None = None
    extra: dict[str, str] = Field(default_factory=dict, description="Other roster columns.")
    set_letter: str | None = None
    seed: int = Field(description="Seed this copy was drawn with (from spec seed and student).")
    questions: tuple[CopyQuestion, ...]
    sheet_pages: int = Field(default=1, ge=1, description="Answer sheet pages of this copy.")
    paper_pages: int | None = Field(default=None, ge=1, description="Question paper pages "
                                    "of this copy (before any blank page added for duplex).")


class ExamManifest(_Model):
    format: Literal["quizgen-exam/1"] = MANIFEST_FORMAT
    paper_id: str = Field(description="Printed in every sheet's QR code.")
    title: str
    spec_seed: int
    spec: dict[str, Any] | None = Field(default=None, description="The spec the copies were "
                                        "built from (with its roster): rebuilds any copy.")
    copies: tuple[ExamCopy, ...]

    def copy_by_id(self, copy_id: str) -> ExamCopy:
        """The copy with this id; :class:`KeyError` when the paper has none."""
        for c in self.copies:
            if c.copy_id == copy_id:
                return c
        raise KeyError(copy_id)


__all__ = [
    "MANIFEST_FORMAT",
    "AnswerKind",
    "CopyOption",
    "CopyQuestion",
    "ExamCopy",
    "ExamManifest",
    "MatchRow",
    "NumericKey",
]

"""What students answered: one record per (copy, question), from a scan, a review or an LMS report.

A response is the set of labels marked (choice rows), a decimal string (digit grids), a score
(hand-marked questions), or one letter per row (matching). ``status`` says whether it can be
marked: ``review`` responses (ambiguous marks, unreadable rows) are never guessed.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

ResponseStatus = Literal["read", "blank", "review", "missing", "settled"]


class _Model(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class QuestionResponse(_Model):
    number: int = Field(ge=1, description="Question number as printed on the copy.")
    status: ResponseStatus
    labels: tuple[str, ...] = Field(default=(), description="Choice letters marked.")
    value: str | None = Field(default=None, description="Numeric answer, decimal string.")
    score: float | None = Field(default=None, description="Marker's score (hand-marked).")
    rows: tuple[str | None, ...] = Field(default=(), description="Matching: letter per row.")
    reason: str | None = Field(default=None, description="Why it needs review.")


class CopyResponses(_Model):
    copy_id: str
    student_id: str | None = None
    sources: tuple[str, ...] = Field(default=(), description="FILE:PAGE each sheet page came from.")
    questions: tuple[QuestionResponse, ...]


class ResponseSet(_Model):
    format: Literal["quizgen-responses/1"] = "quizgen-responses/1"
    paper_id: str
    copies: tuple[CopyResponses, ...]


__all__ = ["CopyResponses", "QuestionResponse", "ResponseSet", "ResponseStatus"]

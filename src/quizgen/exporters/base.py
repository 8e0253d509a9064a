"""Exporter protocol, capability table and loss warnings.

An exporter streams items to a binary file object and returns an :class:`ExportReport`.
Anything it cannot hold is reported as an :class:`ExportWarning` naming the item and the
feature — never dropped silently. ``strict=True`` turns warnings into an ``ExportError``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, BinaryIO, Protocol

from quizgen.domain import Item

ALL_TYPES = frozenset(
    {"single_choice", "multiple_choice", "true_false", "numeric", "short_answer", "matching", "essay"}
)


@dataclass(frozen=True)
class Capabilities:
    """What a format can hold. ``math`` is how formulas travel: tex, mathml, image or none."""

    types: frozenset[str]
    partial_credit: bool = False
    negative_marks: bool = False
    feedback: bool = False
    option_feedback: bool = False
    units: bool = False
    tolerance: bool = False
    math: str = "none"
    figures: bool = False
    metadata: bool = False
    categories: bool = False
    shuffle_control: bool = False
    container: str = "file"  # file | zip

    def as_dict(self) -> dict[str, Any]:
        return {
            "types": sorted(self.types),
            "partial_credit": self.partial_credit,
            "negative_marks": self.negative_marks,
            "feedback": self.feedback,
            "option_feedback": self.option_feedback,
            "units": self.units,
            "tolerance": self.tolerance,
            "math": self.math,
            "figures": self.figures,
            "metadata": self.metadata,
            "categories": self.categories,
            "shuffle_control": self.shuffle_control,
            "container": self.container,
        }


@dataclass(frozen=True)
class ExportWarning:
    item_id: str
    feature: str
    message: str

    def __str__(self) -> str:
        return f"{self.item_id}: {self.feature}: {self.message}"


@dataclass(frozen=True)
class ExportOptions:
    strict: bool = False
    category: str = ""  # root category / quiz title
    title: str = "quizgen export"
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass
class ExportReport:
    format: str
    items_written: int = 0
    items_skipped: int = 0
    warnings: list[ExportWarning] = field(default_factory=list)


class Exporter(Protocol):
    name: str
    description: str
    extension: str  # ".xml", ".gift", ".zip", ...
    media_type: str
    capabilities: Capabilities

    def export(self, items: Iterable[Item], out: BinaryIO, options: ExportOptions) -> ExportReport:
        """Write ``items`` to ``out``; raise ``ExportError`` in strict mode on any loss."""
        ...

"""Renderer-neutral figures: primitives in a y-up coordinate box that PDF, SVG and HTML draw.

Coordinates are in abstract units inside ``[0, width] × [0, height]``; renderers scale them.
Generators build these from a variant's parameters; no renderer computes physics.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from quizgen.domain.limits import MAX_COORDINATE, MAX_LIST_ENTRIES, check_model_texts

# NaN and ±Infinity are refused (JSON has no such numbers: they would be stored as null)
Coordinate = Annotated[float, Field(ge=-MAX_COORDINATE, le=MAX_COORDINATE)]
Point = tuple[Coordinate, Coordinate]
_CONFIG = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class _Prim(BaseModel):
    model_config = _CONFIG
    _texts_storable = model_validator(mode="before")(check_model_texts)
    stroke: str = "#000000"
    width: float = 1.0
    dashed: bool = False


class Line(_Prim):
    kind: Literal["line"] = "line"
    start: Point
    end: Point


class Polyline(_Prim):
    kind: Literal["polyline"] = "polyline"
    points: list[Point] = Field(min_length=2)
    closed: bool = False
    fill: str | None = None


class Arrow(_Prim):
    kind: Literal["arrow"] = "arrow"
    start: Point
    end: Point
    head: float = 0.3


class Circle(_Prim):
    kind: Literal["circle"] = "circle"
    center: Point
    radius: float = Field(gt=0, le=MAX_COORDINATE)
    fill: str | None = None


class Arc(_Prim):
    kind: Literal["arc"] = "arc"
    center: Point
    radius: float = Field(gt=0, le=MAX_COORDINATE)
    start_deg: float
    end_deg: float


class Rect(_Prim):
    kind: Literal["rect"] = "rect"
    corner: Point
    size: tuple[Coordinate, Coordinate]
    fill: str | None = None
    angle_deg: float = 0.0


class Spring(_Prim):
    kind: Literal["spring"] = "spring"
    start: Point
    end: Point
    coils: int = Field(default=8, ge=2, le=40)
    amplitude: float = 0.15


class Label(BaseModel):
    model_config = _CONFIG
    _texts_storable = model_validator(mode="before")(check_model_texts)
    kind: Literal["label"] = "label"
    at: Point
    text: str = Field(description="Markdown/LaTeX, usually a short `$m_1$`-style label.")
    anchor: Literal["center", "left", "right", "above", "below"] = "center"
    size: float = 1.0


Primitive = Annotated[
    Line | Polyline | Arrow | Circle | Arc | Rect | Spring | Label, Field(discriminator="kind")
]


class Figure(BaseModel):
    model_config = _CONFIG
    _texts_storable = model_validator(mode="before")(check_model_texts)
    width: float = Field(gt=0, le=MAX_COORDINATE)
    height: float = Field(gt=0, le=MAX_COORDINATE)
    elements: list[Primitive] = Field(default_factory=list, max_length=20 * MAX_LIST_ENTRIES)
    caption: str = ""
    alt: str = Field(default="", description="Text alternative for screen readers and LMS alt text.")

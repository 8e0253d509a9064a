"""The versioned schemas of a bank folder's files: ``bank.yaml`` and ``items/*.yaml``.

A bank is a folder::

    BANK/bank.yaml        BankMeta     (schema: quizgen-bank/1)
    BANK/items/*.yaml     ItemsFile    (schema: quizgen-items/1), loaded in sorted name order
    BANK/source/ papers/ generators/ assets/   not item files

``ItemsFile.defaults`` supplies item fields that an item leaves out (``source`` is merged
key by key), so a file about one topic need not repeat it on every item.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field
from pydantic.json_schema import models_json_schema

from quizgen.domain.items import ITEM_ADAPTER, Bloom, Item, Source

BANK_SCHEMA = "quizgen-bank/1"
ITEMS_SCHEMA = "quizgen-items/1"
NAME_PATTERN = r"^[a-z0-9][a-z0-9._-]{0,79}$"


class _FileModel(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", populate_by_name=True)


class SourceDocument(_FileModel):
    document: str = Field(description="File name, relative to the bank's source/ folder.")
    title: str = ""


class BankMeta(_FileModel):
    """Contents of ``bank.yaml``."""

    schema_: Literal["quizgen-bank/1"] = Field(alias="schema", description="File format version.")
    name: str = Field(pattern=NAME_PATTERN, description="Short name used on the command line.")
    title: str = Field(min_length=1)
    description: str = ""
    language: str = "en"
    licence: str = ""
    sources: list[SourceDocument] = Field(default_factory=list)


class ItemDefaults(_FileModel):
    """Item fields applied to every item of a file that does not set them."""

    topic: str | None = None
    tags: list[str] | None = None
    difficulty: int | None = Field(default=None, ge=1, le=5)
    bloom: Bloom | None = None
    outcomes: list[str] | None = None
    language: str | None = None
    licence: str | None = None
    marks: float | None = Field(default=None, ge=0)
    negative_marks: float | None = Field(default=None, ge=0)
    source: Source | None = None


class ItemsFileHeader(_FileModel):
    """An items file without its items (validated first, so item errors are reported apart)."""

    schema_: Literal["quizgen-items/1"] = Field(alias="schema", description="File format version.")
    defaults: ItemDefaults | None = None
    items: list[Any] = Field(default_factory=list)


class ItemsFile(_FileModel):
    """Contents of an ``items/*.yaml`` file."""

    schema_: Literal["quizgen-items/1"] = Field(alias="schema", description="File format version.")
    defaults: ItemDefaults | None = None
    items: list[Item] = Field(default_factory=list)


def apply_defaults(item: dict[str, Any], defaults: dict[str, Any]) -> dict[str, Any]:
    """``item`` with each absent field taken from ``defaults`` (``source`` merged per key)."""
    out = dict(item)
    for key, value in defaults.items():
        if value is None:
            continue
        if key not in out:
            out[key] = value
        elif key == "source" and isinstance(out[key], dict) and isinstance(value, dict):
            out[key] = {**value, **out[key]}
    return out


def bank_json_schema() -> dict[str, Any]:
    """JSON Schema for the files of a bank folder: ``bank.yaml`` or an items file."""
    _, defs = models_json_schema(
        [(BankMeta, "validation"), (ItemsFile, "validation")],
        by_alias=True,
        ref_template="#/$defs/{model}",
    )
    schema: dict[str, Any] = {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://quizgen.example/schemas/quizgen-bank-1.json",
        "title": "quizgen bank files",
        "description": (
            "A bank folder holds bank.yaml (schema quizgen-bank/1) and items/*.yaml "
            "(schema quizgen-items/1). Each file is one of the two shapes below."
        ),
        "oneOf": [{"$ref": "#/$defs/BankMeta"}, {"$ref": "#/$defs/ItemsFile"}],
        "$defs": defs.get("$defs", {}),
    }
    return schema


def item_json_schema() -> dict[str, Any]:
    """JSON Schema of one item in the native model (the discriminated union on ``type``)."""
    body = ITEM_ADAPTER.json_schema(ref_template="#/$defs/{model}")
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://quizgen.example/schemas/quizgen-item-1.json",
        "title": "quizgen item",
        **body,
    }

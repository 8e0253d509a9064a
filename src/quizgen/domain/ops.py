"""Small pure operations on items: id assignment, version hashing, copying with changes."""

from __future__ import annotations

from typing import Any

from quizgen.domain.identity import content_hash, derive_id
from quizgen.domain.items import Item, parse_item


def ensure_id(item: Item) -> Item:
    """Return ``item`` with its ``id`` derived from content if it has none."""
    if item.id:
        return item
    data = item.model_dump(mode="json", exclude_defaults=True)
    data["type"] = item.type
    return item.model_copy(update={"id": derive_id(data)})


def item_content_hash(item: Item) -> str:
    """Version hash: identifies this exact content (see :mod:`quizgen.domain.identity`)."""
    return content_hash(item.model_dump(mode="json", exclude_defaults=True))


def with_updates(item: Item, changes: dict[str, Any]) -> Item:
    """A validated copy of ``item`` with ``changes`` applied (``id`` is kept)."""
    data = item.model_dump(mode="json")
    data.update(changes)
    data["id"] = item.id
    return parse_item(data)

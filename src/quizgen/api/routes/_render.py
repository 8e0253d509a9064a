"""Responses of stored items (documents from :mod:`quizgen.bank.itemdoc`)."""

from __future__ import annotations

from collections.abc import Iterable

from fastapi.responses import Response

from quizgen.bank.itemdoc import stored_item_json as item_json
from quizgen.bank.repository import JsonPage, StoredItem
from quizgen.db import fastjson


def page_response(items: Iterable[StoredItem], next_cursor: str | None) -> Response:
    return json_page_response(JsonPage([item_json(s) for s in items], next_cursor))


def item_response(s: StoredItem, status_code: int = 200) -> Response:
    return Response(item_json(s), status_code=status_code, media_type="application/json")


def json_page_response(page: JsonPage) -> Response:
    body = (b'{"items":[' + b",".join(page.items) + b'],"next_cursor":'
            + fastjson.dumps(page.next_cursor) + b"}")
    return Response(body, media_type="application/json")

"""Fast JSON for stored items: the stored JSON text is spliced in, never re-validated."""

from __future__ import annotations

from collections.abc import Iterable

from fastapi.responses import Response

from quizgen.bank.repository import StoredItem
from quizgen.db import fastjson


def item_json(s: StoredItem) -> bytes:
    head = fastjson.dumps({
        "ref": s.ref, "bank": s.bank, "id": s.item_id, "version": s.version,
        "content_hash": s.content_hash, "updated": s.updated,
    })
    data = s.data.encode()
    return head[:-1] + b',"item":{"version":' + str(s.version).encode() + b"," + data[1:] + b"}"


def page_response(items: Iterable[StoredItem], next_cursor: str | None) -> Response:
    body = (b'{"items":[' + b",".join(item_json(s) for s in items) + b'],"next_cursor":'
            + fastjson.dumps(next_cursor) + b"}")
    return Response(body, media_type="application/json")


def item_response(s: StoredItem, status_code: int = 200) -> Response:
    return Response(item_json(s), status_code=status_code, media_type="application/json")

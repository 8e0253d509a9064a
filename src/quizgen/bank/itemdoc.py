"""The public JSON document of a stored item, as ``GET /v1/items`` and friends serve it.

``{"ref", "bank", "id", "version", "content_hash", "updated", "item": {"version", ...}}``
where ``item`` is the stored JSON text of that version, spliced in (never re-validated).

Two renderers of the one document: :func:`stored_item_json` in Python, and
:data:`SQLITE_ITEM_JSON`, the same document built by SQLite inside a search query, so a page
of results needs no Python work per row. ``tests/integration/test_item_documents.py`` and
``tests/integration/test_api_fastpath.py`` keep the two equal.
"""

from __future__ import annotations

from quizgen.bank.repository import StoredItem
from quizgen.db import fastjson


def stored_item_json(s: StoredItem) -> bytes:
    head = fastjson.dumps({
        "ref": s.ref, "bank": s.bank, "id": s.item_id, "version": s.version,
        "content_hash": s.content_hash, "updated": s.updated,
    })
    data = s.data.encode()
    return head[:-1] + b',"item":{"version":' + str(s.version).encode() + b"," + data[1:] + b"}"


# SQLite keeps datetimes as 'YYYY-MM-DD HH:MM:SS[.ffffff]'; the Python side writes ISO 8601
# with a 'T' and no fraction when it is zero. Names and ids go through json_quote (it escapes
# as JSON does); the hash (hex) and the timestamp (digits and separators) need no escaping.
# The stored JSON is cut as bytes (substr of a text counts characters: a scan of the whole
# document), and the CAST hands the driver bytes, so nothing is decoded or encoded on the way.
_SQLITE_UPDATED = (
    "replace(CASE WHEN substr(items.updated, 20) = '.000000' "
    "THEN substr(items.updated, 1, 19) ELSE items.updated END, ' ', 'T')"
)
SQLITE_ITEM_JSON = (
    "CAST('{\"ref\":' || json_quote(banks.name || ':' || items.item_id)"
    " || ',\"bank\":' || json_quote(banks.name)"
    " || ',\"id\":' || json_quote(items.item_id)"
    " || ',\"version\":' || items.version"
    " || ',\"content_hash\":\"' || items.content_hash"
    f" || '\",\"updated\":\"' || {_SQLITE_UPDATED}"
    " || '\",\"item\":{\"version\":' || items.version || ','"
    " || substr(CAST(item_versions.data AS BLOB), 2) || '}' AS BLOB)"
)

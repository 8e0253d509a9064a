"""``/v1/items``: search with keyset pages; one item, its edits (new versions) and history."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Query, Response
from starlette.concurrency import run_in_threadpool

from quizgen.api.deps import Caller, Repo, User
from quizgen.api.routes._render import item_response, page_response
from quizgen.api.schemas import (
    ItemCopy,
    ItemPage,
    ItemPatch,
    ItemPublic,
    VersionList,
    VersionPublic,
)
from quizgen.bank import service as svc
from quizgen.bank.repository import MAX_PAGE
from quizgen.domain.items import Bloom, ItemType

router = APIRouter(prefix="/v1/items", tags=["items"])


@router.get("", response_model=ItemPage)
async def search_items(
    repo: Repo,
    caller: Caller,
    q: Annotated[str, Query(max_length=500, description="Words in the text")] = "",
    bank: Annotated[str | None, Query(max_length=200)] = None,
    topic: Annotated[str, Query(max_length=300, description="Topic path prefix")] = "",
    tag: Annotated[list[str] | None, Query(max_length=20, description="All of these")] = None,
    type: Annotated[ItemType | None, Query()] = None,  # noqa: A002 - the API's field name
    difficulty: Annotated[int | None, Query(ge=1, le=5)] = None,
    bloom: Annotated[Bloom | None, Query()] = None,
    limit: Annotated[int, Query(ge=1, le=MAX_PAGE)] = 20,
    cursor: Annotated[str | None, Query(max_length=100)] = None,
    facility_min: Annotated[float | None, Query(ge=0, le=1, description=(
        "Measured facility at least this (latest sitting of the current version; "
        "unmeasured items are left out)"))] = None,
    facility_max: Annotated[float | None, Query(ge=0, le=1, description=(
        "Measured facility at most this"))] = None,
    flagged: Annotated[bool | None, Query(description=(
        "Flagged (true) or not flagged (false) in the latest sitting"))] = None,
) -> Response:
    """Items the caller can see, oldest first; pass ``next_cursor`` back as ``cursor``."""
    facility = None
    if facility_min is not None or facility_max is not None:
        facility = (0.0 if facility_min is None else facility_min,
                    1.0 if facility_max is None else facility_max)

    def run() -> Response:
        page = svc.search_items(repo, caller, bank=bank, q=q, topic=topic, tags=tag or (),
                                type=type or "", difficulty=difficulty, bloom=bloom or "",
                                limit=limit, cursor=cursor, facility=facility,
                                flagged=flagged)
        return page_response(page.items, page.next_cursor)

    # In a worker thread even for SQLite: sqlite3 releases the GIL while a query runs, and
    # measured with wrk this beats running the read on the event loop.
    return await run_in_threadpool(run)


@router.post("/{ref:path}/copy", response_model=ItemPublic, status_code=201)
def copy_item(ref: str, body: ItemCopy, repo: Repo, caller: User) -> Response:
    """Copy an item into another bank you may change, under the same id (``move``: and
    delete it here); the target bank having that id already is a 409."""
    return item_response(svc.copy_item(repo, caller, ref, body.bank, move=body.move), 201)


@router.get("/{ref:path}/versions", response_model=VersionList)
def item_versions(ref: str, repo: Repo, caller: Caller) -> VersionList:
    bank, stored = svc.item_for_read(repo, caller, ref)
    return VersionList(ref=ref, versions=[
        VersionPublic(version=v.version, content_hash=v.content_hash, created=v.created,
                      item=svc.item_of(v.data, v.version))
        for v in repo.versions(bank.id, stored.item_id)
    ])


@router.get("/{ref:path}", response_model=ItemPublic)
def get_item(ref: str, repo: Repo, caller: Caller) -> Response:
    """One item by ref ``BANK:ITEM`` (``BANK`` may be ``OWNER/NAME``), with the statistics of every administration it was in
    (newest first; they belong to the item's versions, never change it)."""
    import json

    bank, stored = svc.item_for_read(repo, caller, ref)
    response = item_response(stored)
    records = svc.item_statistics(repo, bank, stored)
    if records:
        extra = json.dumps([r.public() for r in records], ensure_ascii=False).encode()
        body = bytes(response.body)
        response = Response(body[:-1] + b',"statistics":' + extra + b"}",
                            media_type="application/json")
    return response


@router.patch("/{ref:path}", response_model=ItemPublic)
def update_item(ref: str, body: ItemPatch, repo: Repo, caller: User) -> Response:
    """Edit an item: a changed body becomes a new version (the old one is kept)."""
    return item_response(svc.edit_item(repo, caller, ref, body.changes,
                                       expected_version=body.expected_version))


@router.delete("/{ref:path}", status_code=204)
def delete_item(ref: str, repo: Repo, caller: User) -> Response:
    """Soft delete: gone from searches; its versions stay for the papers that pinned them."""
    svc.delete_item(repo, caller, ref)
    return Response(status_code=204)

"""Item pages: the item as a student and as an instructor sees it, its versions, the editor
(with a live preview), delete, copy and move, and a new item from scratch.

Every write goes through the service functions the API routes call (``add_item``,
``edit_item``, ``delete_item``, ``copy_item``): the same access rules, the same checks.
"""

from __future__ import annotations

from typing import Annotated, Any
from urllib.parse import quote

import pydantic
from fastapi import APIRouter, Form, Query, Request
from fastapi.responses import HTMLResponse, RedirectResponse, Response

from quizgen.bank import service as svc
from quizgen.bank.repository import BankRec
from quizgen.domain.items import Item, parse_item
from quizgen.errors import ConflictError, NotFoundError, ValidationError
from quizgen.web.forms import (
    BLOOM,
    CHOICE,
    ITEM_TYPES,
    FormErrors,
    ItemForm,
    changes_of,
    form_of,
    place_errors,
    place_problem_fields,
    read_form,
)
from quizgen.web.pages import PageUser, page_caller, render, repo_of
from quizgen.web.views import (
    TYPE_NAMES,
    instructor_view,
    student_view,
    version_diff,
)

router = APIRouter(include_in_schema=False)
WHERE = "item"


def item_url(ref: str, tail: str = "") -> str:
    return "/items/" + quote(ref, safe=":/") + tail


@router.get("/items/{ref:path}/student", response_class=HTMLResponse)
def student_page(request: Request, ref: str, user: PageUser) -> Response:
    """The item exactly as a student sees it, and nothing else."""
    _, stored = svc.item_for_read(repo_of(request), user, ref)
    item = svc.item_of(stored)
    return render(request, "student_item.html.j2", ref=ref, student=student_view(item),
                  item_url=item_url(ref))


@router.get("/items/{ref:path}/versions", response_class=HTMLResponse)
def versions_page(request: Request, ref: str, user: PageUser,
                  a: Annotated[int | None, Query(ge=1)] = None,
                  b: Annotated[int | None, Query(ge=1)] = None) -> Response:
    """Two versions side by side as a unified diff (default: the last two)."""
    repo = repo_of(request)
    bank, stored = svc.item_for_read(repo, user, ref)
    versions = repo.versions(bank.id, stored.item_id)
    by_number = {v.version: v for v in versions}
    newest = max(by_number)
    new_v = b if b is not None else newest
    old_v = a if a is not None else max((n for n in by_number if n < new_v), default=new_v)
    if old_v not in by_number or new_v not in by_number:
        raise NotFoundError(f"item {ref!r} has no version {old_v if old_v not in by_number else new_v}")
    diff = version_diff(by_number[old_v], by_number[new_v])
    return render(request, "versions.html.j2", ref=ref, versions=versions, a=old_v,
                  b=new_v, diff=diff, item_url=item_url(ref))


# ---------------------------------------------------------------- editor


def _posted(raw: Any) -> dict[str, Any]:
    return {k: v for k, v in raw.items() if isinstance(v, str)}


def _editor(request: Request, form: ItemForm, *, ref: str | None, bank: BankRec,
            status_code: int = 200, version: int | None = None) -> Response:
    bank_ref = svc.name_for(repo_of(request), page_caller(request), bank)
    action = item_url(ref, "/edit") if ref else f"/banks/{quote(bank_ref, safe='/')}/new"
    preview = item_url(ref, "/preview") if ref else f"/banks/{quote(bank_ref, safe='/')}/preview"
    return render(request, "editor.html.j2", status_code=status_code, form=form, ref=ref,
                  bank=bank, action=action, preview_url=preview, version=version,
                  types=TYPE_NAMES, blooms=BLOOM, choice=form.type in CHOICE,
                  cancel=item_url(ref) if ref else f"/banks/{quote(bank_ref, safe='/')}")


def _checked(form: ItemForm, build: Any) -> Item | None:
    """``build(changes)`` → the item; on failure the errors go to their fields."""
    try:
        changes = changes_of(form)
    except FormErrors as exc:
        form.errors.update(exc.errors)
        return None
    try:
        item: Item = build(changes)
        return item
    except pydantic.ValidationError as exc:
        place_errors(form, exc)
    except ValidationError as exc:
        if exc.problems:
            place_problem_fields(form, [p.message for p in exc.problems], WHERE)
        else:
            form.errors.setdefault("", []).append(exc.message)
    return None


def _grow(form: ItemForm, action: str) -> bool:
    """The editor's add-a-row buttons (they work without JavaScript)."""
    if action == "add-option" and form.type in CHOICE:
        form.options.append({"id": "", "text": "", "correct": False, "fraction": "",
                             "feedback": "", "misconception": "", "fixed_position": False})
        return True
    if action == "add-pair" and form.type == "matching":
        form.pairs.append({"prompt": "", "match": ""})
        return True
    return False


@router.get("/items/{ref:path}/edit", response_class=HTMLResponse)
def edit_page(request: Request, ref: str, user: PageUser) -> Response:
    repo = repo_of(request)
    bank, stored = svc.item_for_read(repo, user, ref)
    svc.bank_for_write(repo, user, bank.name)
    return _editor(request, form_of(svc.item_of(stored)), ref=ref, bank=bank,
                   version=stored.version)


@router.post("/items/{ref:path}/edit", response_class=HTMLResponse)
async def save_edit(request: Request, ref: str, user: PageUser) -> Response:
    raw = _posted(await request.form())
    return await _run(_save_edit, request, ref, user, raw)


def _save_edit(request: Request, ref: str, user: Any, raw: dict[str, Any]) -> Response:
    repo = repo_of(request)
    bank, stored = svc.item_for_read(repo, user, ref)
    form = read_form(raw, raw.get("type", ""))
    expected = raw.get("expected_version", "")
    if _grow(form, raw.get("action", "")):
        return _editor(request, form, ref=ref, bank=bank, version=stored.version)
    item = _checked(form, lambda changes: svc.edited_item(repo, user, ref, changes, WHERE)[2])
    if item is None:
        return _editor(request, form, ref=ref, bank=bank, status_code=422,
                       version=stored.version)
    try:
        svc.edit_item(repo, user, ref, changes_of(form), where=WHERE,
                      expected_version=int(expected) if expected.isdigit() else None)
    except ConflictError as exc:
        form.errors.setdefault("", []).append(
            f"{exc.message}: someone saved this item while you edited it; reload to see "
            "their version")
        return _editor(request, form, ref=ref, bank=bank, status_code=409,
                       version=stored.version)
    return RedirectResponse(item_url(ref), status_code=303)


@router.post("/items/{ref:path}/preview", response_class=HTMLResponse)
async def preview_edit(request: Request, ref: str, user: PageUser) -> Response:
    raw = _posted(await request.form())
    return await _run(_preview_edit, request, ref, user, raw)


def _preview_edit(request: Request, ref: str, user: Any, raw: dict[str, Any]) -> Response:
    repo = repo_of(request)
    form = read_form(raw, raw.get("type", ""))
    item = _checked(form, lambda changes: svc.edited_item(repo, user, ref, changes, WHERE)[2])
    return _preview(request, form, item)


def _preview(request: Request, form: ItemForm, item: Item | None) -> Response:
    return render(request, "_preview.html.j2", form=form, item=item,
                  student=student_view(item) if item else None,
                  instructor=instructor_view(item) if item else None,
                  names=form.names())


@router.get("/banks/{bank:path}/new", response_class=HTMLResponse)
def new_page(request: Request, bank: str, user: PageUser,
             type: Annotated[str, Query(max_length=30)] = "single_choice",  # noqa: A002
             ) -> Response:
    rec = svc.bank_for_write(repo_of(request), user, bank)
    if type not in ITEM_TYPES:
        raise ValidationError(f"unknown item type {type!r}")
    return _editor(request, form_of(None, type), ref=None, bank=rec)


def _new_item(changes: dict[str, Any], item_id: str) -> Item:
    data = {**changes}
    if item_id.strip():
        data["id"] = item_id.strip()
    return parse_item(data)


@router.post("/banks/{bank:path}/new", response_class=HTMLResponse)
async def create(request: Request, bank: str, user: PageUser) -> Response:
    raw = _posted(await request.form())
    return await _run(_create, request, bank, user, raw)


def _create(request: Request, bank: str, user: Any, raw: dict[str, Any]) -> Response:
    repo = repo_of(request)
    rec = svc.bank_for_write(repo, user, bank)
    form = read_form(raw, raw.get("type", ""))
    if raw.get("action") == "change-type":
        chosen = raw.get("new_type", "")
        return _editor(request, form_of(None, chosen if chosen in ITEM_TYPES else form.type),
                       ref=None, bank=rec)
    if _grow(form, raw.get("action", "")):
        return _editor(request, form, ref=None, bank=rec)
    item = _checked(form, lambda changes: _new_item(changes, form.values.get("id", "")))
    if item is None:
        return _editor(request, form, ref=None, bank=rec, status_code=422)
    try:
        stored = svc.add_item(repo, user, bank, item, where=WHERE)
    except ConflictError as exc:
        form.errors.setdefault("id", []).append(exc.message)
        return _editor(request, form, ref=None, bank=rec, status_code=409)
    except ValidationError as exc:
        if exc.problems:
            place_problem_fields(form, [p.message for p in exc.problems], WHERE)
        else:
            form.errors.setdefault("", []).append(exc.message)
        return _editor(request, form, ref=None, bank=rec, status_code=422)
    return RedirectResponse(item_url(f"{bank}:{stored.item_id}"), status_code=303)


@router.post("/banks/{bank:path}/preview", response_class=HTMLResponse)
async def preview_new(request: Request, bank: str, user: PageUser) -> Response:
    raw = _posted(await request.form())
    return await _run(_preview_new, request, bank, user, raw)


def _preview_new(request: Request, bank: str, user: Any, raw: dict[str, Any]) -> Response:
    from quizgen.bank.checks import require_typesettable

    svc.bank_for_write(repo_of(request), user, bank)
    form = read_form(raw, raw.get("type", ""))

    def build(changes: dict[str, Any]) -> Item:
        item = _new_item(changes, form.values.get("id", ""))
        require_typesettable(item, WHERE)
        return item

    return _preview(request, form, _checked(form, build))


# ---------------------------------------------------------------- delete, copy, move


@router.post("/items/{ref:path}/delete")
def delete(request: Request, ref: str, user: PageUser) -> Response:
    bank_name, _ = svc.split_ref(ref)
    svc.delete_item(repo_of(request), user, ref)
    return RedirectResponse(f"/banks/{quote(bank_name, safe='/')}", status_code=303)


@router.post("/items/{ref:path}/copy")
def copy(request: Request, ref: str, user: PageUser,
         target: Annotated[str, Form(max_length=301)],
         mode: Annotated[str, Form(pattern="^(copy|move)$")] = "copy") -> Response:
    stored = svc.copy_item(repo_of(request), user, ref, target, move=mode == "move")
    return RedirectResponse(item_url(f"{target}:{stored.item_id}"), status_code=303)


# registered last: its path would also match the pages above
@router.get("/items/{ref:path}", response_class=HTMLResponse)
def item_page(request: Request, ref: str, user: PageUser) -> Response:
    repo = repo_of(request)
    bank, stored = svc.item_for_read(repo, user, ref)
    item = svc.item_of(stored)
    versions = repo.versions(bank.id, stored.item_id)
    writable = svc.may_write(repo, user, bank)
    bank_ref = svc.name_for(repo, user, bank)
    targets = [svc.name_for(repo, user, b) for b in repo.list_banks(user.reader)
               if b.id != bank.id and svc.may_write(repo, user, b)]
    canonical = f"{bank_ref}:{stored.item_id}"
    return render(request, "item.html.j2", ref=canonical, bank=bank, bank_ref=bank_ref,
                  item=item,
                  type_name=TYPE_NAMES.get(item.type, item.type), version=stored.version,
                  student=student_view(item), instructor=instructor_view(item),
                  versions=versions, writable=writable, targets=targets,
                  item_url=item_url(canonical), updated=stored.updated,
                  statistics=svc.item_statistics(repo, bank, stored))



async def _run(fn: Any, *args: Any) -> Response:
    """A page's synchronous work (database, formula checks) off the event loop."""
    from starlette.concurrency import run_in_threadpool

    response: Response = await run_in_threadpool(fn, *args)
    return response

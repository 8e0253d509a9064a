"""``/v1/banks``: CRUD, shares, and adding items to a bank."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body, Response

from quizgen.api.deps import Caller, Repo, User
from quizgen.api.routes._render import item_response
from quizgen.api.schemas import (
    BankCreate,
    BankList,
    BankPublic,
    BankUpdate,
    ItemPublic,
    ShareCreate,
    ShareList,
    SharePublic,
)
from quizgen.bank import service as svc
from quizgen.bank.repository import BankRec, Repository
from quizgen.domain.items import Item
from quizgen.errors import NotFoundError, ValidationError

router = APIRouter(prefix="/v1/banks", tags=["banks"])

# ``{bank}`` is a bank name as everywhere (quizgen.bank.service.resolve_bank): ``NAME`` or
# ``OWNER/NAME``, which spans two path segments. The routes on a bank's parts (``…/shares``,
# ``…/items``) come first, so a bank's own routes take what they leave.


def _public(repo: Repository, b: BankRec) -> BankPublic:
    owner = repo.get_user(b.owner_id)
    return _summary_public(svc.BankSummary(b, owner.name if owner else "?",
                                           repo.count_items(b.id)))


def _summary_public(s: svc.BankSummary) -> BankPublic:
    b = s.bank
    return BankPublic(
        name=b.name, title=b.title, description=b.description, visibility=b.visibility,
        owner=s.owner, items=s.items, created=b.created, updated=b.updated,
    )


@router.get("", response_model=BankList)
def list_banks(repo: Repo, caller: Caller) -> BankList:
    """Banks the caller can see (anonymous: public banks only)."""
    return BankList(banks=[_summary_public(s) for s in svc.bank_summaries(repo, caller)])


@router.post("", response_model=BankPublic, status_code=201)
def create_bank(body: BankCreate, repo: Repo, user: User) -> BankPublic:
    """A bank of the caller's; names are per owner (409 only for a name the caller has)."""
    owner = svc.require_user(user)
    bank = repo.create_bank(body.name, body.title, owner, visibility=body.visibility,
                            description=body.description)
    return _public(repo, bank)


@router.get("/{bank:path}/shares", response_model=ShareList)
def list_shares(bank: str, repo: Repo, caller: User) -> ShareList:
    rec = svc.bank_for_owner(repo, caller, bank)
    return ShareList(shares=[SharePublic(user=s.user, role=s.role) for s in repo.shares(rec.id)])


@router.post("/{bank:path}/shares", response_model=SharePublic, status_code=201)
def add_share(bank: str, body: ShareCreate, repo: Repo, caller: User) -> SharePublic:
    rec = svc.bank_for_owner(repo, caller, bank)
    target = repo.user_by_name(body.user)
    if target is None:
        # answered as for a known user, so this route cannot be used to find out which
        # user names exist; nothing is granted (the listing shows real shares only)
        return SharePublic(user=body.user, role=body.role)
    if target.id == rec.owner_id:
        raise ValidationError("the owner needs no share")
    repo.set_share(rec.id, target.id, body.role)
    return SharePublic(user=target.name, role=body.role)


@router.delete("/{bank:path}/shares/{user}", status_code=204)
def remove_share(bank: str, user: str, repo: Repo, caller: User) -> Response:
    rec = svc.bank_for_owner(repo, caller, bank)
    target = repo.user_by_name(user)
    if target is None or not repo.remove_share(rec.id, target.id):
        raise NotFoundError(f"bank {bank!r} is not shared with {user!r}")
    return Response(status_code=204)


@router.post("/{bank:path}/items", response_model=ItemPublic, status_code=201)
def add_item(
    bank: str,
    item: Annotated[Item, Body(description="The item; its id is derived if omitted.")],
    repo: Repo,
    caller: User,
) -> Response:
    """Add an item (its id is derived from content if omitted); an existing id → 409."""
    return item_response(svc.add_item(repo, caller, bank, item), 201)


@router.get("/{bank:path}", response_model=BankPublic)
def get_bank(bank: str, repo: Repo, caller: Caller) -> BankPublic:
    return _public(repo, svc.bank_for_read(repo, caller, bank))


@router.patch("/{bank:path}", response_model=BankPublic)
def update_bank(bank: str, body: BankUpdate, repo: Repo, caller: User) -> BankPublic:
    rec = svc.bank_for_owner(repo, caller, bank)
    return _public(repo, repo.update_bank(rec.id, **body.model_dump(exclude_none=True)))


@router.delete("/{bank:path}", status_code=204)
def delete_bank(bank: str, repo: Repo, caller: User) -> Response:
    """Soft delete: the bank and its items disappear; pinned versions stay for papers."""
    rec = svc.bank_for_owner(repo, caller, bank)
    repo.delete_bank(rec.id)
    return Response(status_code=204)

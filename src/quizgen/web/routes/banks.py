"""The bank browser: a bank's topic tree and the item search (across banks or in one)."""

from __future__ import annotations

from typing import Annotated, Any
from urllib.parse import urlencode

from fastapi import APIRouter, Query, Request
from fastapi.responses import HTMLResponse, Response

from quizgen.bank import service as svc
from quizgen.bank.repository import BankRec, Repository
from quizgen.errors import ValidationError
from quizgen.web.forms import BLOOM, ITEM_TYPES
from quizgen.web.pages import PageUser, render
from quizgen.web.views import TYPE_NAMES, search_row, topic_tree

router = APIRouter(include_in_schema=False)


def linked_banks(repo: Repository, user: Any) -> list[tuple[svc.BankSummary, str]]:
    """The banks ``user`` can see, each with the name that links to it."""
    return [(s, svc.name_for(repo, user, s.bank)) for s in svc.bank_summaries(repo, user)]


def bank_links(repo: Repository, user: Any) -> list[tuple[BankRec, str]]:
    """:func:`linked_banks` without the summaries (their item counts read whole banks)."""
    return [(b, svc.name_for(repo, user, b)) for b in repo.list_banks(user.reader)]
PAGE_SIZE = 50
# The search form's "flagged" choice → the service's filter.
FLAGGED: dict[str, bool | None] = {"": None, "yes": True, "no": False}

Text = Annotated[str, Query(max_length=500)]


def _share(text: str, name: str) -> float | None:
    """A facility bound as typed (a share of the students, 0 to 1; empty: none)."""
    if not text.strip():
        return None
    try:
        value = float(text)
    except ValueError:
        raise ValidationError(f"{name} is a number from 0 to 1") from None
    if not 0 <= value <= 1:
        raise ValidationError(f"{name} is a number from 0 to 1")
    return value


def _filters(q: str, topic: str, tag: str, type_: str, difficulty: str, bloom: str,
             facility_min: str = "", facility_max: str = "", flagged: str = ""
             ) -> dict[str, Any]:
    """The search form's values, checked as the API checks its query parameters."""
    if type_ and type_ not in ITEM_TYPES:
        raise ValidationError(f"unknown item type {type_!r}")
    if bloom and bloom not in BLOOM:
        raise ValidationError(f"unknown Bloom level {bloom!r}")
    if flagged not in FLAGGED:
        raise ValidationError(f"flagged is one of {', '.join(repr(k) for k in FLAGGED)}")
    level = None
    if difficulty:
        if not (difficulty.isdigit() and 1 <= int(difficulty) <= 5):
            raise ValidationError("difficulty is 1 to 5")
        level = int(difficulty)
    lo, hi = _share(facility_min, "lowest facility"), _share(facility_max, "highest facility")
    facility = None
    if lo is not None or hi is not None:
        facility = (0.0 if lo is None else lo, 1.0 if hi is None else hi)
        if facility[0] > facility[1]:
            raise ValidationError("the lowest facility is above the highest")
    tags = [t.strip() for t in tag.split(",") if t.strip()][:20]
    return {"q": q.strip(), "topic": topic.strip(), "tags": tags, "type": type_,
            "difficulty": level, "bloom": bloom, "facility": facility,
            "flagged": FLAGGED[flagged]}


def _results(request: Request, user: Any, bank: str | None, form: dict[str, str],
             cursor: str | None) -> dict[str, Any]:
    repo: Repository = request.app.state.repo
    filters = _filters(form["q"], form["topic"], form["tag"], form["type"], form["difficulty"],
                       form["bloom"], form["facility_min"], form["facility_max"],
                       form["flagged"])
    page = svc.search_items(repo, user, bank=bank, limit=PAGE_SIZE, cursor=cursor or None,
                            **filters)
    names: dict[int, str] = {}

    def name_of(bank_id: int) -> str:
        if bank_id not in names:
            rec = repo.get_bank_by_id(bank_id)
            names[bank_id] = svc.name_for(repo, user, rec) if rec else "?"
        return names[bank_id]

    rows = [search_row(s, svc.item_of(s), name_of(s.bank_id)) for s in page.items]
    keep = {k: v for k, v in form.items() if v}
    next_url = None
    if page.next_cursor:
        next_url = request.url.path + "?" + urlencode({**keep, "cursor": page.next_cursor})
    return {"rows": rows, "next_url": next_url, "first_url": request.url.path + (
        "?" + urlencode(keep) if keep else ""), "form": form, "paged": bool(cursor),
        "types": TYPE_NAMES, "blooms": BLOOM}


@router.get("/items", response_class=HTMLResponse)
def search_all(request: Request, user: PageUser, q: Text = "", topic: Text = "",
               tag: Text = "", type: Text = "", difficulty: Text = "",  # noqa: A002
               bloom: Text = "", bank: Text = "", cursor: Text = "", facility_min: Text = "",
               facility_max: Text = "", flagged: Text = "") -> Response:
    """Items of every bank the user can see (or of the bank chosen in the form)."""
    form = {"q": q, "topic": topic, "tag": tag, "type": type, "difficulty": difficulty,
            "bloom": bloom, "bank": bank, "facility_min": facility_min,
            "facility_max": facility_max, "flagged": flagged}
    repo: Repository = request.app.state.repo
    results = _results(request, user, bank or None, form, cursor)
    return render(request, "search.html.j2", banks=bank_links(repo, user), bank=None,
                  **results)


@router.get("/banks/{bank:path}", response_class=HTMLResponse)
def bank_page(request: Request, bank: str, user: PageUser, q: Text = "", topic: Text = "",
              tag: Text = "", type: Text = "", difficulty: Text = "",  # noqa: A002
              bloom: Text = "", cursor: Text = "", facility_min: Text = "",
              facility_max: Text = "", flagged: Text = "") -> Response:
    """A bank: who owns and shares it, its topic tree, and a search within it."""
    repo: Repository = request.app.state.repo
    rec = svc.bank_for_read(repo, user, bank)
    topics = svc.topic_counts(repo, user, bank)
    summary = svc.bank_summary(repo, user, rec, items=sum(topics.values()))
    form = {"q": q, "topic": topic, "tag": tag, "type": type, "difficulty": difficulty,
            "bloom": bloom, "facility_min": facility_min, "facility_max": facility_max,
            "flagged": flagged}
    results = _results(request, user, bank, form, cursor)
    tree = topic_tree(topics)
    return render(request, "bank.html.j2", bank=summary, bank_ref=bank, tree=tree,
                  writable=svc.may_write(repo, user, rec), **results)

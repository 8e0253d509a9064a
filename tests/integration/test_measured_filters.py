"""Filters on item statistics, on SQLite and PostgreSQL (and the in-memory fake).

The paper builder's per-section counts come from the database and always equal what
assembly's own rule, ``matches_section`` over every item of the bank with the statistics
``statistics_for_spec`` reads, admits: one rule, two implementations, compared here over many
section specs so that they cannot drift apart. The item search (service, ``GET /v1/items``,
the bank browser) filters by measured facility and flags by the same reading."""

from __future__ import annotations

import random
import re
from typing import Any

import pytest

from quizgen.assemble import matches_section
from quizgen.bank import service as svc
from quizgen.bank.repository import Repository, UserRec
from quizgen.bank.statistics import Sitting, store_for
from quizgen.domain import Item, item_content_hash, with_updates
from quizgen.errors import ValidationError
from quizgen.exam.analysis import Analysis, UnitStat
from quizgen.papers.spec import PaperSpec, Section
from quizgen.services import papers as pp
from tests.exam_support import shipped_items
from tests.integration.conftest import Api

# Topics that a prefix rule gets wrong if it is a LIKE without escapes, a case-blind match,
# a plain string prefix ("ab" under "a") or a range that stops short.
TOPICS = ["a", "a/b", "a/b/c", "ab", "ab/c", "a_b", "a%/x", "A/b", "a/", "b", "b/a", "a0", ""]
TAGS = ["x", "y", "z", "x_", "X"]
BLOOMS = ["remember", "understand", "apply", "analyze"]


def _unit(it: Item, facility: float | None, flagged: bool, bank: str | None,
          version: str | None) -> UnitStat:
    return UnitStat(key=it.id, item_id=it.id, generator=None, version=version, kind="single",
                    label=it.id, n=40, max_marks=1.0, facility=facility, point_biserial=0.3,
                    discrimination_27=0.3, blank_rate=0.0, options=(), variant_test=None,
                    flags=("low discrimination",) if flagged else (), bank=bank)


def _analysis(units: list[UnitStat]) -> Analysis:
    return Analysis(students=40, units=tuple(units), mean=None, sd=None, highest=None,
                    alpha=None, alpha_units=0, kr20=None, histogram=((), ()))


def _user(repo: Repository, name: str) -> UserRec:
    found = repo.user_by_name(name)
    return found if found is not None else svc.create_user(repo, name, "instructor")[0]


def _bank(repo: Repository, rng: random.Random) -> tuple[svc.Principal, list[Item]]:
    """Alice's bank ``cnt`` of varied items, some deleted, some measured (in this bank, in
    another bank, for an old version, or by someone else), one edited after its sitting."""
    alice, bob = _user(repo, "alice"), _user(repo, "bob")
    caller = svc.Principal.of(alice)
    bank = repo.create_bank("cnt", "Counts", alice.id)
    repo.create_bank("cnt", "Bob's counts", bob.id, visibility="public")
    base = list(shipped_items())
    items: list[Item] = []
    for k in range(90):
        src = base[k % len(base)]
        changes: dict[str, Any] = {
            "topic": rng.choice(TOPICS),
            "tags": rng.sample(TAGS, rng.randint(0, 3)),
            "difficulty": rng.choice([None, 1, 2, 3, 4, 5]),
            "bloom": rng.choice([None, *BLOOMS]),
        }
        it = with_updates(src, changes)
        items.append(it)
    repo.add_items(bank.id, [svc.new_item(it) for it in items], author_id=alice.id)
    for it in items[::11]:
        repo.delete_item(bank.id, it.id)
    key = svc.statistics_key(repo, caller, "cnt")
    units = []
    for k, it in enumerate(items[:60]):
        which = k % 6
        fac = None if k % 13 == 0 else round(rng.random(), 2)
        flagged = rng.random() < 0.3
        if which == 0:
            units.append(_unit(it, fac, flagged, key, item_content_hash(it)))
        elif which == 1:  # no bank recorded, no owner: counts for every bank of that id
            units.append(_unit(it, fac, flagged, None, None))
        elif which == 2:  # another owner's bank of the same name: not this bank's
            units.append(_unit(it, fac, flagged, "bob/cnt", item_content_hash(it)))
        elif which == 3:  # an older version's statistics
            units.append(_unit(it, fac, flagged, key, "0" * 64))
        else:
            units.append(_unit(it, fac, flagged, key, item_content_hash(it)))
    store = store_for(repo)
    store.record(Sitting(paper_id="P1", owner_id=alice.id), _analysis(units))
    # a later sitting re-measures a few (the latest counts), one of them by bob, unowned bank
    later = [_unit(it, round(rng.random(), 2), not (k % 2), key, item_content_hash(it))
             for k, it in enumerate(items[:60:7])]
    store.record(Sitting(paper_id="P2", owner_id=alice.id), _analysis(later))
    store.record(Sitting(paper_id="P3", owner_id=bob.id),
                 _analysis([_unit(it, 0.5, True, None, None) for it in items[30:40]]))
    # an item edited after its sitting: its statistics belong to the old version
    edited = with_updates(items[4], {"stem": items[4].stem + " (edited)"})
    repo.update_item(bank.id, edited.id, svc.new_item(edited), author_id=alice.id)
    return caller, items


def _sections(rng: random.Random, n: int) -> list[Section]:
    out = [Section(bank="cnt", count=1)]
    for _ in range(n):
        data: dict[str, Any] = {"bank": "cnt", "count": 1}
        if rng.random() < 0.6:
            data["topic"] = rng.choice([*TOPICS, "/a/", "a/b/", "a%", "a_", "zz"])
        if rng.random() < 0.4:
            data["tags"] = rng.sample(TAGS, rng.randint(1, 2))
        if rng.random() < 0.4:
            data["difficulty"] = rng.sample([1, 2, 3, 4, 5], rng.randint(1, 3))
        if rng.random() < 0.3:
            data["bloom"] = rng.sample(BLOOMS, rng.randint(1, 2))
        if rng.random() < 0.3:
            data["types"] = rng.sample(["single_choice", "true_false", "numeric",
                                        "multiple_choice", "matching"], rng.randint(1, 2))
        if rng.random() < 0.35:
            lo = round(rng.random(), 2)
            data["facility"] = [lo, round(min(1.0, lo + rng.random()), 2)]
        if rng.random() < 0.35:
            data["avoid_flagged"] = True
        out.append(Section.model_validate(data))
    return out


def _python_rule(repo: Repository, caller: svc.Principal, sec: Section) -> int:
    """Assembly's rule: every item of the bank, the statistics the spec reads."""
    spec = PaperSpec(title="counts", sections=[sec])
    cands = pp.candidates(repo, caller, spec)
    stats = pp.statistics(repo, caller, spec, cands)
    return sum(1 for it in cands.items["cnt"] if matches_section(it, sec, stats))


def test_counts_equal_the_assembly_rule(repo: Repository) -> None:
    rng = random.Random(15)
    caller, _ = _bank(repo, rng)
    sections = _sections(rng, 160)
    counted = pp.section_counts(repo, caller, sections)
    expected = [_python_rule(repo, caller, sec) for sec in sections]
    mismatched = [(sec.model_dump(exclude_defaults=True), got, want)
                  for sec, got, want in zip(sections, counted, expected, strict=True)
                  if got != want]
    assert not mismatched, mismatched[:5]
    # the specs exercise the rule: many different answers, neither all nor none
    assert expected[0] == 90 - len(range(0, 90, 11))
    assert len(set(expected)) > 15
    measured = [want for sec, want in zip(sections, expected, strict=True) if sec.facility]
    assert measured and any(measured) and max(measured) < expected[0]
    flagged = [want for sec, want in zip(sections, expected, strict=True)
               if sec.avoid_flagged and not sec.facility and not (
                   sec.topic or sec.tags or sec.difficulty or sec.bloom or sec.types)]
    assert flagged and 0 < flagged[0] < expected[0]


def test_generator_sections_have_no_count_and_others_banks_are_not_counted(
        repo: Repository) -> None:
    rng = random.Random(3)
    caller, _ = _bank(repo, rng)
    counted = pp.section_counts(repo, caller, [
        Section(generator="atwood.acceleration", count=2),
        Section(bank="bob/cnt", count=1),
    ])
    assert counted == [None, 0]


# ---------------------------------------------------------------- search


def _reference(repo: Repository, caller: svc.Principal, facility: tuple[float, float] | None,
               flagged: bool | None, **filters: Any) -> list[str]:
    """The ids the search should find: the other filters by the unfiltered search, then the
    summaries the paper spec path reads for every item of the bank."""
    ids: list[str] = []
    cursor = None
    while True:
        page = svc.search_items(repo, caller, bank="cnt", limit=200, cursor=cursor, **filters)
        ids += [s.item_id for s in page.items]
        cursor = page.next_cursor
        if cursor is None:
            break
    sec = Section(bank="cnt", count=1, avoid_flagged=True)
    spec = PaperSpec(title="ref", sections=[sec])
    stats = pp.statistics(repo, caller, spec, pp.candidates(repo, caller, spec))
    out = []
    for i in ids:
        m = stats.get(i)
        if facility is not None and (m is None or m.facility is None
                                     or not facility[0] <= m.facility <= facility[1]):
            continue
        if flagged is not None and bool(m is not None and m.flagged) != flagged:
            continue
        out.append(i)
    return out


CASES: list[tuple[tuple[float, float] | None, bool | None, dict[str, Any]]] = [
    ((0.0, 1.0), None, {}),
    ((0.2, 0.6), None, {}),
    ((0.5, 0.5), None, {}),
    (None, True, {}),
    (None, False, {}),
    ((0.3, 0.9), False, {}),
    ((0.0, 0.7), True, {"topic": "a"}),
    (None, False, {"tags": ["x"]}),
    (None, True, {"q": "energy"}),
    ((0.1, 1.0), None, {"q": "the"}),
]


def test_search_filters_by_measured_facility_and_flags(repo: Repository) -> None:
    caller, items = _bank(repo, random.Random(15))
    sizes = []
    for facility, flagged, filters in CASES:
        want = _reference(repo, caller, facility, flagged, **filters)
        got: list[str] = []
        cursor = None
        for _ in range(100):  # small pages: the cursor carries on where the filter stopped
            page = svc.search_items(repo, caller, bank="cnt", limit=4, cursor=cursor,
                                    facility=facility, flagged=flagged, **filters)
            assert len(page.items) <= 4
            got += [s.item_id for s in page.items]
            cursor = page.next_cursor
            if cursor is None:
                break
        assert sorted(got) == sorted(want), (facility, flagged, filters)
        assert len(got) == len(set(got))
        sizes.append(len(want))
    live = 90 - len(range(0, 90, 11))
    assert all(0 < n < live for n in sizes[:6]), sizes  # neither none nor all
    assert sizes[3] + sizes[4] == live  # flagged and not flagged split the bank


def test_search_facility_range_is_checked(repo: Repository) -> None:
    caller, _ = _bank(repo, random.Random(2))
    with pytest.raises(ValidationError, match="facility"):
        svc.search_items(repo, caller, facility=(0.8, 0.2))


def test_api_and_bank_browser_filter_by_statistics(api: Api) -> None:
    caller, _ = _bank(api.repo, random.Random(15))
    want = _reference(api.repo, caller, (0.2, 0.6), False)
    assert want
    got: list[str] = []
    url = "/v1/items?bank=cnt&facility_min=0.2&facility_max=0.6&flagged=false&limit=3"
    cursor = ""
    for _ in range(100):
        r = api.client.get(url + cursor, headers=api.h("alice"))
        assert r.status_code == 200, r.text
        body = r.json()
        got += [it["id"] for it in body["items"]]
        if not body.get("next_cursor"):
            break
        cursor = "&cursor=" + body["next_cursor"]
    assert sorted(got) == sorted(want)
    bad = api.client.get("/v1/items?facility_min=2", headers=api.h("alice"))
    assert bad.status_code == 422
    flagged = _reference(api.repo, caller, None, True)
    r = api.client.get("/v1/items?bank=cnt&flagged=true&limit=200", headers=api.h("alice"))
    assert sorted(it["id"] for it in r.json()["items"]) == sorted(flagged)
    # the bank browser: the same filter through the page's form fields
    page = _signed_in(api, "alice").get(
        "/banks/cnt?facility_min=0.2&facility_max=0.6&flagged=no").text
    shown = re.findall(r"cnt:([\w.-]+)</a>", page)
    assert sorted(shown) == sorted(want)[:50] or (len(want) > 50 and len(shown) == 50)
    assert 'id="facility_min"' in page and 'value="0.2"' in page
    bad_page = _signed_in(api, "alice").get("/banks/cnt?facility_min=0.9&facility_max=0.1")
    assert bad_page.status_code == 422 and "lowest facility" in bad_page.text


def _signed_in(api: Api, who: str) -> Any:
    from fastapi.testclient import TestClient

    c = TestClient(api.app, headers={"Accept": "text/html,application/xhtml+xml,*/*;q=0.8"})
    page = c.get("/signin").text
    token = re.search(r'name="csrftoken" value="([^"]+)"', page)
    assert token
    r = c.post("/signin", data={"key": api.keys[who], "next": "/",
                                "csrftoken": token.group(1)}, follow_redirects=False)
    assert r.status_code == 303, r.text
    return c

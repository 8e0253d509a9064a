"""Bank names are per owner, and one rule turns a name into a bank for every route.

``OWNER/NAME`` names one bank; a bare ``NAME`` is the caller's own bank, else the shipped
one, else the only one the caller can see; several left is a 409 listing the qualified
names the caller may see. A bank the caller cannot see takes no part in any of it: every
answer about it is the answer about a name nobody uses.
"""

from __future__ import annotations

import io
from typing import Any

import httpx
import pytest

from quizgen.bank import service as svc
from quizgen.bank.memory import MemoryRepository
from quizgen.errors import AmbiguousName, NotFoundError
from tests.integration.conftest import Api

ESSAY = {"type": "essay", "stem": "Explain the pulley.", "id": "q1"}


def make(api: Api, who: str, name: str, **fields: Any) -> httpx.Response:
    return api.client.post("/v1/banks", json={"name": name, "title": f"{who}'s {name}",
                                              **fields}, headers=api.h(who))


def test_another_owners_private_name_is_free_and_each_owner_sees_their_own(api: Api) -> None:
    assert make(api, "alice", "x").status_code == 201
    r = make(api, "vic", "x")
    assert r.status_code == 201, r.text  # it was 409: the name was global
    assert make(api, "vic", "x").status_code == 409  # but unique per owner
    for who in ("alice", "vic"):
        assert api.client.post("/v1/banks/x/items", json={**ESSAY, "stem": f"{who}'s"},
                               headers=api.h(who)).status_code == 201
    for who in ("alice", "vic"):
        h = api.h(who)
        bank = api.client.get("/v1/banks/x", headers=h).json()
        assert (bank["owner"], bank["title"], bank["items"]) == (who, f"{who}'s x", 1)
        assert api.client.get("/v1/items/x:q1", headers=h).json()["item"]["stem"] == f"{who}'s"
        found = api.client.get("/v1/items", params={"bank": "x"}, headers=h).json()["items"]
        assert [i["item"]["stem"] for i in found] == [f"{who}'s"]
        assert api.client.patch("/v1/items/x:q1", json={"changes": {"stem": f"{who} 2"}},
                                headers=h).status_code == 200
        mine = [b for b in api.client.get("/v1/banks", headers=h).json()["banks"]
                if b["name"] == "x"]
        assert [b["owner"] for b in mine] == [who]
    for who in ("alice", "vic"):
        got = api.client.get(f"/v1/items/{who}/x:q1", headers=api.h("admin")).json()
        assert got["item"]["stem"] == f"{who} 2"
    # the other's private bank stays invisible, qualified or not
    assert api.client.get("/v1/banks/alice/x", headers=api.h("vic")).status_code == 404
    assert api.client.get("/v1/banks/vic/x", headers=api.h("vic")).status_code == 200


def test_a_bare_name_several_banks_fit_is_a_409_listing_what_the_caller_may_see(
        api: Api) -> None:
    assert make(api, "alice", "pool").status_code == 201
    assert make(api, "vic", "pool").status_code == 201
    assert make(api, "olga", "pool").status_code == 201  # private: olga's own
    # admin sees all three and owns none
    r = api.client.get("/v1/banks/pool", headers=api.h("admin"))
    assert r.status_code == 409, r.text
    body = r.json()
    assert body["type"].endswith("/ambiguous-bank-name")
    assert body["candidates"] == ["alice/pool", "olga/pool", "vic/pool"]
    assert all(c in body["detail"] for c in body["candidates"])
    # a shared bank and a public one: olga's own wins for olga; for another user the two
    # visible ones are listed, never olga's private one
    assert api.client.patch("/v1/banks/pool", json={"visibility": "public"},
                            headers=api.h("vic")).status_code == 200
    assert api.client.post("/v1/banks/pool/shares", json={"user": "admin"},
                           headers=api.h("alice")).status_code == 201
    assert api.client.get("/v1/banks/pool", headers=api.h("olga")).json()["owner"] == "olga"
    _, key = svc.create_user(api.repo, "pat", "instructor")
    pat = {"Authorization": f"Bearer {key}"}
    assert api.client.get("/v1/banks/pool", headers=pat).json()["owner"] == "vic"
    assert api.client.post("/v1/banks/pool/shares", json={"user": "pat"},
                           headers=api.h("alice")).status_code == 201
    r = api.client.get("/v1/banks/pool", headers=pat)
    assert r.status_code == 409 and r.json()["candidates"] == ["alice/pool", "vic/pool"]
    for path in ("/v1/items?bank=pool", "/v1/items/pool:q1"):
        assert api.client.get(path, headers=pat).status_code == 409
    assert api.client.get("/v1/banks/vic/pool", headers=pat).json()["owner"] == "vic"
    assert api.client.get("/v1/items", params={"bank": "alice/pool"},
                          headers=pat).status_code == 200
    # the shipped bank wins a bare name over a user's public bank of the same name
    assert make(api, "vic", "classical-mechanics", visibility="public").status_code == 201
    for who in ("alice", None):
        got = api.client.get("/v1/banks/classical-mechanics", headers=api.h(who)).json()
        assert got["owner"] == "system"
    assert api.client.get("/v1/banks/classical-mechanics",
                          headers=api.h("vic")).json()["owner"] == "vic"


def test_an_import_lands_in_the_bank_its_name_resolved_to(api: Api) -> None:
    """``alice/x`` for vic, who has an ``x`` of his own: the import job stores into
    alice's bank, not into the one a bare ``x`` means for vic."""
    assert make(api, "alice", "x").status_code == 201
    assert make(api, "vic", "x").status_code == 201
    assert api.client.post("/v1/banks/x/shares", json={"user": "vic", "role": "editor"},
                           headers=api.h("alice")).status_code == 201
    aiken = b"Which?\nA. a\nB. b\nANSWER: A\n"
    r = api.client.post("/v1/imports", data={"format": "aiken", "bank": "alice/x"},
                        files={"file": ("q.txt", io.BytesIO(aiken))}, headers=api.h("vic"))
    assert r.status_code == 201, r.text
    assert r.json()["added"] == 1
    owners = {b["owner"]: b["items"] for b in api.client.get(
        "/v1/banks", headers=api.h("admin")).json()["banks"] if b["name"] == "x"}
    assert owners == {"alice": 1, "vic": 0}


def _requests(name: str) -> list[tuple[str, str, dict[str, Any]]]:
    """Every route that takes a bank name, as (method, path, httpx arguments)."""
    paper = {"title": "T", "sections": [{"bank": name, "count": 1}]}
    return [
        ("GET", f"/v1/banks/{name}", {}),
        ("PATCH", f"/v1/banks/{name}", {"json": {"title": "mine now"}}),
        ("DELETE", f"/v1/banks/{name}", {}),
        ("GET", f"/v1/banks/{name}/shares", {}),
        ("POST", f"/v1/banks/{name}/shares", {"json": {"user": "vic"}}),
        ("DELETE", f"/v1/banks/{name}/shares/vic", {}),
        ("POST", f"/v1/banks/{name}/items", {"json": ESSAY}),
        ("GET", "/v1/items", {"params": {"bank": name}}),
        ("GET", "/v1/items", {"params": {"bank": name, "q": "pulley"}}),
        ("GET", f"/v1/items/{name}:q1", {}),
        ("PATCH", f"/v1/items/{name}:q1", {"json": {"changes": {"stem": "x"}}}),
        ("DELETE", f"/v1/items/{name}:q1", {}),
        ("GET", f"/v1/items/{name}:q1/versions", {}),
        ("POST", "/v1/exports", {"json": {"bank": name, "format": "gift"}}),
        ("POST", "/v1/exports", {"json": {"items": [f"{name}:q1"], "format": "gift"}}),
        ("POST", "/v1/papers", {"json": paper}),
        ("POST", "/v1/generators/atwood.acceleration/variants",
         {"json": {"seed": 1, "count": 1, "bank": name}}),
        ("POST", "/v1/imports", {"data": {"format": "aiken", "bank": name},
                                 "files": {"file": ("q.txt", io.BytesIO(b"Q?\nA. a\nB. b\n"
                                                                        b"ANSWER: A\n"))}}),
    ]


_VARYING = {"date", "content-length"}


def _seen(r: httpx.Response, name: str) -> tuple[int, str, dict[str, str]]:
    headers = {k: v for k, v in r.headers.items() if k.lower() not in _VARYING}
    return r.status_code, r.text.replace(name, "NAME"), headers


@pytest.mark.parametrize("who", ["vic", None])
def test_someone_elses_private_bank_answers_exactly_as_no_bank(api: Api,
                                                              who: str | None) -> None:
    """Status, body and headers alike, on every route that takes a bank name, bare or
    qualified; creating the name then succeeds the same way."""
    assert make(api, "alice", "hidden").status_code == 201
    assert api.client.post("/v1/banks/hidden/items", json=ESSAY,
                           headers=api.h("alice")).status_code == 201
    h = api.h(who)
    for hidden, absent in (("hidden", "absent"), ("alice/hidden", "alice/absent"),
                           ("nobody/hidden", "nobody/absent")):
        for (method, path, kw), (_, path2, kw2) in zip(_requests(hidden), _requests(absent),
                                                         strict=True):
            a = api.client.request(method, path, headers=h, **kw)
            b = api.client.request(method, path2, headers=h, **kw2)
            assert a.status_code < 500, (method, path, a.text)
            assert _seen(a, hidden) == _seen(b, absent), (method, path)
    if who is not None:
        created = [make(api, who, n) for n in ("hidden", "absent")]
        assert [r.status_code for r in created] == [201, 201]
        bodies = [{k: v for k, v in r.json().items() if k not in ("created", "updated")}
                  for r in created]
        assert bodies[0] == {**bodies[1], "name": "hidden", "title": f"{who}'s hidden"}
    # alice's bank is untouched
    assert api.client.get("/v1/banks/hidden", headers=api.h("alice")).json()["items"] == 1


def test_sharing_with_an_unknown_user_answers_as_with_a_known_one(api: Api) -> None:
    """Status, body (but for the name) and headers alike; nothing is granted."""
    assert make(api, "alice", "mine").status_code == 201
    for role in ("viewer", "editor"):
        known = api.client.post("/v1/banks/mine/shares", json={"user": "olga", "role": role},
                                headers=api.h("alice"))
        unknown = api.client.post("/v1/banks/mine/shares", json={"user": "ghst", "role": role},
                                  headers=api.h("alice"))
        assert known.status_code == 201
        assert _seen(known, "olga") == _seen(unknown, "ghst")
    shares = api.client.get("/v1/banks/mine/shares", headers=api.h("alice")).json()["shares"]
    assert [s["user"] for s in shares] == ["olga"]


# ---------------------------------------------------------------- the rule itself


def test_the_resolution_rule_on_the_fake_store() -> None:
    repo = MemoryRepository()
    system = svc.system_user(repo)
    alice, bob, carol = (repo.create_user(n, "instructor") for n in ("alice", "bob", "carol"))
    p = {u.name: svc.Principal.of(u) for u in (alice, bob, carol)}
    shipped = repo.create_bank("cm", "CM", system.id, visibility="public")
    bobs_cm = repo.create_bank("cm", "Bob's CM", bob.id, visibility="public")
    alices_cm = repo.create_bank("cm", "Alice's CM", alice.id)
    assert svc.resolve_bank(repo, p["alice"], "cm") == alices_cm  # own first
    assert svc.resolve_bank(repo, p["carol"], "cm") == shipped  # then shipped
    assert svc.resolve_bank(repo, p["carol"], "bob/cm") == bobs_cm
    assert svc.resolve_bank(repo, svc.ANONYMOUS, "system/cm") == shipped
    for name in ("alice/cm", "nobody/cm", "/cm", "cm/", "", "carol/cm", "x" * 400):
        with pytest.raises(NotFoundError):
            svc.resolve_bank(repo, p["carol"], name)
    only = repo.create_bank("solo", "Solo", bob.id, visibility="shared")
    assert svc.resolve_bank(repo, p["carol"], "solo") == only  # the only one carol sees
    repo.create_bank("solo", "Alice's solo", alice.id)
    assert svc.resolve_bank(repo, p["carol"], "solo") == only  # alice's is private
    repo.create_bank("solo", "Carl's", repo.create_user("carl", "instructor").id,
                     visibility="public")
    with pytest.raises(AmbiguousName) as exc:
        svc.resolve_bank(repo, p["carol"], "solo")
    assert exc.value.candidates == ["bob/solo", "carl/solo"]
    with pytest.raises(AmbiguousName) as exc:
        svc.resolve_bank(repo, svc.OPERATOR, "solo")  # the CLI sees every bank
    assert exc.value.candidates == ["alice/solo", "bob/solo", "carl/solo"]

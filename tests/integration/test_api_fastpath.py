"""The ``GET /v1/items`` fast path answers exactly like the FastAPI route it shortcuts.

An unknown query parameter (``zz=1``, ignored by FastAPI) sends a request down the normal
route, so each search is compared with its twin on the other path.
"""

from __future__ import annotations

import pytest

from quizgen.api.fastpath import _bearer, _parse
from tests.integration.conftest import Api

QUERIES = [
    "", "limit=3", "limit=200", "topic=classical-mechanics/lagrange", "topic=classical-mechanics/",
    "tag=fp-a", "tag=fp-a&tag=fp-b", "tag=fp-a&limit=1", "bank=mine", "bank=mine&tag=fp-b",
    "bank=no-such-bank", "q=pendulum", "q=fp%20essay&bank=mine", "difficulty=3",
    "cursor=not-a-cursor", "q=a%00b", "q=fp&limit=2", "q=fp%20essay*&limit=3",
    "q=%22NEAR%28fp%29%22%20-x%3A*&bank=mine", "q=%25", "tag=a%00b", "topic=%FF%FE", "tag=%27%3B%20DROP%20TABLE%3B--",
]


def _twin(api: Api, query: str, headers: dict[str, str]) -> None:
    fast = api.client.get(f"/v1/items?{query}", headers=headers)
    slow = api.client.get(f"/v1/items?{query}&zz=1", headers=headers)
    assert fast.status_code == slow.status_code, (query, fast.text[:300], slow.text[:300])
    assert fast.headers["content-type"] == slow.headers["content-type"]
    assert fast.headers.get("www-authenticate") == slow.headers.get("www-authenticate")
    assert fast.json() == slow.json(), query
    if fast.status_code == 200 and fast.json()["next_cursor"]:
        nxt = f"{query}&cursor={fast.json()['next_cursor']}".lstrip("&")
        assert api.client.get(f"/v1/items?{nxt}", headers=headers).json() == \
            api.client.get(f"/v1/items?{nxt}&zz=1", headers=headers).json()


def test_fast_path_matches_route(api: Api) -> None:
    r = api.client.post("/v1/banks", json={"name": "mine", "title": "Mine"},
                        headers=api.h("alice"))
    assert r.status_code == 201
    for k in range(5):
        r = api.client.post("/v1/banks/mine/items", headers=api.h("alice"), json={
            "id": f"fp-{k}", "type": "essay", "stem": f"fp essay {k}", "difficulty": 1 + k % 5,
            "topic": "classical-mechanics/lagrange/pendulum",
            "tags": ["fp-a"] + (["fp-b"] if k % 2 else []),
        })
        assert r.status_code == 201, r.text
    callers = [None, "alice", "olga", "admin"]
    for query in QUERIES:
        assert _parse(query.encode()) is not None, query  # really the fast path
        for who in callers:
            _twin(api, query, api.h(who))
        _twin(api, query, {"Authorization": "Bearer qz_not-a-real-key"})
    mine = api.client.get("/v1/items?bank=mine&tag=fp-a", headers=api.h("alice")).json()
    assert len(mine["items"]) == 5
    assert api.client.get("/v1/items?tag=fp-a", headers=api.h("olga")).json()["items"] == []


@pytest.mark.parametrize("query", [
    "limit=0", "limit=201", "limit=x", "difficulty=9", "type=essay", "bloom=apply", "tag=",
    "limit=2&limit=3", "q=" + "x" * 501, "tag=" + "t" * 21, "&".join(["tag=a"] * 21),
])
def test_unusual_queries_go_to_fastapi(api: Api, query: str) -> None:
    assert _parse(query.encode()) is None
    fast = api.client.get(f"/v1/items?{query}", headers=api.h("alice"))
    slow = api.client.get(f"/v1/items?{query}&zz=1", headers=api.h("alice"))
    assert (fast.status_code, fast.json()) == (slow.status_code, slow.json())


def test_bearer_parsing() -> None:
    assert _bearer({"headers": []}) == (False, None)
    assert _bearer({"headers": [(b"authorization", b"Bearer abc")]}) == (False, "abc")
    assert _bearer({"headers": [(b"authorization", b"bearer abc"), (b"origin", b"x")]}) \
        == (True, "abc")
    for odd in (b"Basic abc", b"Bearer", b"Bearer ", b"Bearer a b", b"Bearer  abc"):
        assert _bearer({"headers": [(b"authorization", odd)]}) is None, odd
    two = [(b"authorization", b"Bearer a"), (b"authorization", b"Bearer b")]
    assert _bearer({"headers": two}) is None


def test_browser_requests_stay_on_the_fast_path(api: Api) -> None:
    """With CORS configured, a search carrying an Origin header is answered by the fast path
    (the full stack is never called) with the headers the CORS middleware gives its twin."""
    from fastapi.testclient import TestClient

    from quizgen.api.app import QuizgenAPI, create_app

    settings = api.settings.model_copy(update={"cors_origins": ["https://quiz.example"]})
    app = create_app(settings, api.repo)
    assert isinstance(app, QuizgenAPI)
    full_stack = app.fast_search.app
    calls: list[str] = []

    async def counted(scope, receive, send):  # type: ignore[no-untyped-def]
        calls.append(scope["query_string"].decode())
        await full_stack(scope, receive, send)

    app.fast_search.app = counted
    client = TestClient(app)
    for origin in ("https://quiz.example", "https://elsewhere.example"):
        for query in ("q=pendulum&limit=2", "tag=atwood-machine", ""):
            headers = {**api.h("alice"), "Origin": origin}
            fast = client.get(f"/v1/items?{query}", headers=headers)
            slow = client.get(f"/v1/items?{query}&zz=1", headers=headers)
            assert fast.status_code == slow.status_code == 200
            assert fast.json() == slow.json()
            for name in ("access-control-allow-origin", "vary", "content-type",
                         "access-control-allow-credentials"):
                assert fast.headers.get(name) == slow.headers.get(name), (origin, name)
            allowed = fast.headers.get("access-control-allow-origin")
            assert allowed == (origin if origin == "https://quiz.example" else None)
    assert calls and all(c.endswith("zz=1") for c in calls)  # only the twins took the stack
    preflight = client.options("/v1/items", headers={
        "Origin": "https://quiz.example", "Access-Control-Request-Method": "GET",
        "Access-Control-Request-Headers": "authorization"})
    assert preflight.status_code == 200
    assert preflight.headers["access-control-allow-origin"] == "https://quiz.example"

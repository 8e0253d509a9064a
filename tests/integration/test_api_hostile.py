"""Hostile input: oversized bodies, deep JSON, bad UTF-8, SQL metacharacters, path traversal,
huge counts, NUL bytes → always a 4xx problem document, never a 5xx or a stack trace."""

from __future__ import annotations

from collections.abc import Iterator

import httpx
import pytest

from tests.integration.conftest import Api

PROBLEM = "application/problem+json"


def assert_4xx(r: httpx.Response, *allowed: int) -> None:
    assert 400 <= r.status_code < 500, (r.status_code, r.text[:300])
    if allowed:
        assert r.status_code in allowed, (r.status_code, r.text[:300])
    assert r.headers["content-type"].startswith(PROBLEM), r.headers["content-type"]
    body = r.json()
    assert body["status"] == r.status_code and body["type"].startswith("https://")
    assert "Traceback" not in r.text and 'File "' not in r.text


@pytest.fixture
def bank(api: Api) -> Iterator[str]:
    r = api.client.post("/v1/banks", json={"name": "mine", "title": "Mine"},
                        headers=api.h("alice"))
    assert r.status_code == 201
    yield "mine"


def test_oversized_bodies(api: Api, bank: str) -> None:
    h = {**api.h("alice"), "content-type": "application/json"}
    big = b'{"type": "essay", "stem": "' + b"x" * (2 * 1024 * 1024) + b'"}'
    assert_4xx(api.client.post(f"/v1/banks/{bank}/items", content=big, headers=h), 413)

    def chunks() -> Iterator[bytes]:  # no Content-Length: counted while streaming
        yield b'{"type": "essay", "stem": "'
        for _ in range(40):
            yield b"y" * 65536
        yield b'"}'

    r = api.client.post(f"/v1/banks/{bank}/items", content=chunks(), headers=h)
    assert_4xx(r, 413)
    files = {"file": ("big.xml", b"<quiz>" + b" " * (2 * 1024 * 1024) + b"</quiz>", "text/xml")}
    r = api.client.post("/v1/imports", data={"format": "moodle-xml", "bank": bank}, files=files,
                        headers=api.h("alice"))
    assert_4xx(r, 413)


def test_deep_json(api: Api, bank: str) -> None:
    h = {**api.h("alice"), "content-type": "application/json"}
    for depth in (200, 5000, 100_000):
        deep = b"[" * depth + b"]" * depth
        assert_4xx(api.client.post(f"/v1/banks/{bank}/items", content=deep, headers=h))
        obj = b'{"a":' * depth + b"1" + b"}" * depth
        assert_4xx(api.client.post("/v1/generators/atwood.acceleration/variants", content=obj,
                                   headers=h))
        nested = (b'{"changes": {"stem": ' + b"[" * depth + b"]" * depth + b"}}")
        assert_4xx(api.client.patch("/v1/items/classical-mechanics:cm-seed-01", content=nested,
                                    headers=h))


def test_bad_utf8_and_bad_json(api: Api, bank: str) -> None:
    h = {**api.h("alice"), "content-type": "application/json"}
    for body in (b'{"name": "\xff\xfe\xfd", "title": "x"}', b"\xc3\x28", b'{"name": ',
                 b"\x00\x00\x00", b'{"name": "ok", "title": "\\ud800"}', b"null", b"[]"):
        assert_4xx(api.client.post("/v1/banks", content=body, headers=h))
        assert_4xx(api.client.post(f"/v1/banks/{bank}/items", content=body, headers=h))
    r = api.client.post("/v1/imports", data={"format": "moodle-xml", "bank": bank},
                        files={"file": ("x.xml", b"\xff\xfe<quiz>\x00</quiz>", "text/xml")},
                        headers=api.h("alice"))
    assert r.status_code < 500, r.text


def test_nul_bytes_and_long_strings(api: Api, bank: str) -> None:
    h = api.h("alice")
    r = api.client.post("/v1/banks", json={"name": "nul", "title": "a\x00b"}, headers=h)
    assert r.status_code < 500, r.text
    item = {"type": "essay", "stem": "nul \x00 inside", "id": "n\x00ul"}
    assert api.client.post(f"/v1/banks/{bank}/items", json=item, headers=h).status_code < 500
    assert_4xx(api.client.post(f"/v1/banks/{bank}/items",
                               json={"type": "essay", "stem": "s", "id": "x" * 5000}, headers=h))
    assert_4xx(api.client.post(f"/v1/banks/{bank}/items",
                               json={"type": "essay", "stem": "s", "tags": ["t" * 5000]},
                               headers=h))
    assert api.client.get("/v1/items", params={"q": "a\x00b"}, headers=h).status_code < 500
    assert_4xx(api.client.get("/v1/banks/a%00b", headers=h), 404)


def test_sql_metacharacters(api: Api, bank: str) -> None:
    h = api.h("alice")
    for text in ("' OR '1'='1", "'; DROP TABLE items; --", '" OR ""="', "%", "_", "\\", "%_%"):
        r = api.client.get("/v1/items", params={"q": text, "topic": text, "tag": text,
                                                "bank": bank}, headers=h)
        assert r.status_code == 200 and r.json()["items"] == []
        assert_4xx(api.client.get(f"/v1/banks/{text}", headers=h), 404)
        assert_4xx(api.client.get("/v1/items", params={"bank": text}, headers=h), 404)
        assert_4xx(api.client.post("/v1/banks", json={"name": text, "title": "x"}, headers=h), 422)
    assert api.client.get("/v1/items", params={"limit": 200}).json()["items"]  # table intact


def test_path_traversal(api: Api, bank: str) -> None:
    h = api.h("alice")
    for name in ("../../etc/passwd", "..", "a/../../b", "/etc/passwd", "C:\\x", "..%2f..%2f"):
        assert_4xx(api.client.post("/v1/banks", json={"name": name, "title": "x"}, headers=h),
                   422)
    for path in ("/v1/papers/x/files/..%2F..%2Fetc%2Fpasswd", "/v1/papers/../../etc/passwd",
                 "/v1/exports/..%2F..%2Fetc/file", "/v1/items/..%2F..:x",
                 "/v1/public/papers/..%2F..%2Fetc%2Fpasswd", "/v1/banks/..%2F..%2Fetc"):
        r = api.client.get(path, headers=h)
        assert_4xx(r, 404)  # an API client keeps the problem document, also outside /v1
        assert "root:" not in r.text
        page = api.client.get(path, headers={**h, "Accept": "text/html"})
        assert page.status_code == 404 and "root:" not in page.text  # a browser: a 404 page
    r = api.client.post("/v1/imports", data={"format": "json", "bank": bank},
                        files={"file": ("../../../tmp/evil.json", b"[]", "application/json")},
                        headers=h)
    assert r.status_code == 201, r.text


def test_huge_counts_and_numbers(api: Api, bank: str) -> None:
    h = api.h("alice")
    gen = "/v1/generators/atwood.acceleration/variants"
    assert_4xx(api.client.post(gen, json={"seed": 1, "count": 10**9}, headers=h), 413)
    assert_4xx(api.client.post(gen, json={"seed": 1, "count": 501}, headers=h), 413)
    assert_4xx(api.client.post(gen, json={"seed": 2**80, "count": 1}, headers=h), 422)
    assert_4xx(api.client.post(gen, json={"seed": -1, "count": 1}, headers=h), 422)
    assert_4xx(api.client.post(gen, json={"seed": 1, "count": 1, "params": {"m1": 1e308}},
                               headers=h))
    for params in ({"limit": 10**12}, {"limit": 0}, {"difficulty": 2**70}, {"cursor": "A" * 99},
                   {"cursor": "\x00"}, {"type": "nope"}, {"bloom": "x" * 1000}):
        assert_4xx(api.client.get("/v1/items", params=params, headers=h), 422)
    spec = {"title": "Huge", "sets": 1,
            "sections": [{"bank": "classical-mechanics", "count": 200}] * 3}
    assert_4xx(api.client.post("/v1/papers", json=spec, headers=h))
    spec = {"title": "Many sets", "sets": 10**6,
            "sections": [{"bank": "classical-mechanics", "count": 1}]}
    assert_4xx(api.client.post("/v1/papers", json=spec, headers=h), 422)
    r = api.client.patch("/v1/items/classical-mechanics:cm-seed-01",
                         json={"changes": {"stem": "x"}, "expected_version": 2**70}, headers=h)
    assert_4xx(r)


def test_invalid_body_reports_field_path(api: Api, bank: str) -> None:
    r = api.client.post("/v1/banks", json={"name": "ok-name", "title": "", "visibility": "x"},
                        headers=api.h("alice"))
    assert_4xx(r, 422)
    fields = {e["field"] for e in r.json()["errors"]}
    assert {"body.title", "body.visibility"} <= fields
    assert r.json()["type"] == "https://quizgen.invalid/problems/validation-error"
    r = api.client.post(f"/v1/banks/{bank}/items",
                        json={"type": "numeric", "stem": "s", "answer": {"value": "x"}},
                        headers=api.h("alice"))
    assert_4xx(r, 422)
    assert any(e["field"].endswith("answer.value") for e in r.json()["errors"])


def test_rate_limit_per_key(api: Api) -> None:
    from quizgen.api.limits import TokenBucket

    api.app.state.bucket = TokenBucket(per_minute=60, burst=5)
    h = api.h("vic")
    codes = [api.client.get("/v1/formats", headers=h).status_code for _ in range(8)]
    assert codes[:5] == [200] * 5 and codes[-1] == 429
    r = api.client.get("/v1/formats", headers=h)
    assert_4xx(r, 429)
    assert int(r.headers["retry-after"]) >= 1
    assert api.client.get("/v1/formats", headers=api.h("olga")).status_code == 200  # per key


def test_unknown_routes_and_methods(api: Api) -> None:
    assert_4xx(api.client.get("/v1/nope"), 404)
    assert_4xx(api.client.put("/v1/banks", headers=api.h("alice")), 405)


def test_archive_member_limit(api: Api, bank: str) -> None:
    import io
    import zipfile

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        for k in range(30):
            zf.writestr(f"item-{k}.xml", "<x/>")
    api.settings.max_upload_members = 20
    r = api.client.post("/v1/imports", data={"format": "qti21", "bank": bank},
                        files={"file": ("many.zip", buf.getvalue(), "application/zip")},
                        headers=api.h("alice"))
    assert_4xx(r, 413)
    assert "20 members" in r.json()["detail"]


def test_paper_size_limit(api: Api) -> None:
    api.settings.max_paper_questions = 10
    spec = {"title": "Too long", "sections": [{"bank": "classical-mechanics", "count": 11}]}
    r = api.client.post("/v1/papers", json=spec, headers=api.h("alice"))
    assert_4xx(r, 413)


def test_expensive_calls_are_time_boxed(api: Api) -> None:
    import time

    from quizgen.api.limits import Timeout, time_boxed, time_boxed_async
    from tests.support import run_async

    with pytest.raises(Timeout):
        time_boxed(0.05, time.sleep, 2)
    assert time_boxed(5, sum, [1, 2]) == 3
    with pytest.raises(Timeout):
        run_async(time_boxed_async(0.05, time.sleep, 2))
    assert run_async(time_boxed_async(5, sum, [1, 2])) == 3
    api.settings.request_timeout_seconds = 1e-6
    r = api.client.post("/v1/generators/atwood.acceleration/variants",
                        json={"seed": 3, "count": 100}, headers=api.h("alice"))
    assert r.status_code == 503, r.text
    assert r.json()["type"].endswith("/timeout") and r.headers["content-type"].startswith(PROBLEM)

"""API details: /docs works offline, a share without a body, an export that matches nothing."""

from __future__ import annotations

import re
from datetime import UTC, datetime, timedelta
from urllib.parse import urljoin

from tests.integration.conftest import Api


def test_docs_reference_only_local_assets_that_are_served(api: Api) -> None:
    c = api.client
    r = c.get("/docs")
    assert r.status_code == 200 and "text/html" in r.headers["content-type"]
    html = r.text
    urls = re.findall(r"""(?:src|href)\s*=\s*["']([^"']+)["']""", html)
    urls += re.findall(r"""\burl:\s*["']([^"']+)["']""", html)  # the spec Swagger UI loads
    assert len(urls) >= 3, html
    for url in urls:
        assert not re.match(r"^(?:[a-z]+:)?//", url, re.I), f"/docs loads {url} from elsewhere"
        got = c.get(urljoin("/docs", url))
        assert got.status_code == 200, url
        assert got.content, url
    assert "swagger-ui-bundle.js" in html and "SwaggerUIBundle" in c.get(
        next(u for u in urls if u.endswith("swagger-ui-bundle.js"))).text
    assert c.get("/docs/oauth2-redirect").status_code == 200


def test_share_without_a_body_uses_the_default_validity(api: Api) -> None:
    c, alice = api.client, api.h("alice")
    spec = c.get("/v1/papers/example", headers=alice).json()
    spec["sets"] = 1
    r = c.post("/v1/papers", json=spec, headers=alice)
    assert r.status_code == 201, r.text
    paper = r.json()["id"]
    before = datetime.now(UTC)
    r = c.post(f"/v1/papers/{paper}/share", headers=alice)
    assert r.status_code == 201, r.text
    expires = datetime.fromisoformat(r.json()["expires"].replace("Z", "+00:00"))
    if expires.tzinfo is None:
        expires = expires.replace(tzinfo=UTC)
    assert abs(expires - (before + timedelta(hours=168))) < timedelta(minutes=5)
    assert c.get(r.json()["url"]).status_code == 200
    r = c.post(f"/v1/papers/{paper}/share", json={"hours": 2}, headers=alice)
    assert r.status_code == 201
    assert c.post(f"/v1/papers/{paper}/share", json={"hours": -1}, headers=alice).status_code == 422


def test_export_that_matches_nothing_is_refused(api: Api) -> None:
    c, alice = api.client, api.h("alice")
    assert c.post("/v1/banks", json={"name": "empty-one", "title": "Empty"},
                  headers=alice).status_code == 201
    r = c.post("/v1/exports", json={"bank": "empty-one", "format": "gift"}, headers=alice)
    assert r.status_code == 422, r.text
    assert "nothing to export" in r.text
    r = c.post("/v1/exports", json={"items": [], "format": "gift"}, headers=alice)
    assert r.status_code == 422, r.text

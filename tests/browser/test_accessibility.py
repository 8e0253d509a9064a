"""Every page of the app, found by following its links from the start page as a signed-in
instructor, and the sign-in page signed out: no serious or critical axe-core violation, and
screenshots at 1280 and 800 px (see :mod:`tests.browser.audit`)."""

from __future__ import annotations

import re
from typing import Any
from urllib.parse import urlsplit

from tests.browser.audit import audit
from tests.browser.conftest import Live, SignIn

MAX_PAGES = 40
SKIP = re.compile(r"^/(v1|docs|openapi\.json|static|healthz)(/|$)|/files/|/file$|^/signout")


def shape(path: str) -> str:
    """Pages of one kind share a shape (ids and names replaced), so each kind is seen once."""
    parts = urlsplit(path).path.strip("/").split("/")
    return "/" + "/".join(parts[:1] + ["*"] * (len(parts) - 1))


def test_every_page_is_accessible(page: Any, live: Live, sign_in: SignIn) -> None:
    page.goto("/signin")
    audit(page, "signin")
    sign_in(page, "alice")
    todo = ["/"]
    seen_shapes: set[str] = set()
    visited: list[str] = []
    while todo and len(visited) < MAX_PAGES:
        path = todo.pop(0)
        if shape(path) in seen_shapes:
            continue
        seen_shapes.add(shape(path))
        response = page.goto(path)
        assert response is not None and response.status != 500, path
        if response.status == 404:  # a link to a page not built yet: nothing to audit
            continue
        assert response.status < 400, (path, response.status)
        visited.append(path)
        audit(page, path)
        for href in page.eval_on_selector_all("a[href]", "els => els.map(a => a.getAttribute('href'))"):
            if href and href.startswith("/") and not href.startswith("//") \
                    and not SKIP.search(href.split("?")[0]):
                todo.append(href.split("#")[0])
    assert {"/", "/generators", "/papers", "/exports", "/imports"} <= set(visited), visited

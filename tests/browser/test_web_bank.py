"""The bank browser and the item editor in a real browser, on SQLite and PostgreSQL."""

from __future__ import annotations

import re
from typing import Any

from tests.browser.conftest import Live, SignIn


def test_search_open_edit_and_save_a_new_version(page: Any, live: Live, sign_in: SignIn
                                                 ) -> None:
    sign_in(page, "alice")
    page.get_by_role("link", name="alice-private").click()
    page.get_by_label("Text").fill("spring")
    page.get_by_role("button", name="Search").click()
    page.wait_for_url("**q=spring**")
    links = page.locator("a.item-link")
    assert links.all_inner_texts() == ["alice-private:drafts-spring"]
    assert page.locator(".results math").count() >= 1  # MathML from the server

    page.goto("/banks/alice-private")
    page.get_by_role("link", name="alice-private:drafts-energy").click()
    page.get_by_role("heading", name=re.compile("version 1")).wait_for()
    student = page.locator("section.student")
    assert "half-factor" not in student.inner_text()  # the key is in the other section
    assert "half-factor" in page.locator("section.instructor").inner_text()

    page.get_by_role("link", name="Edit").click()
    stem = page.get_by_label("Stem")
    stem.fill("A stone of mass $m$ falls a height $h$. Its kinetic energy is")
    preview = page.locator("#preview")
    preview.get_by_text("A stone of mass").wait_for()  # htmx's live preview
    assert preview.locator("math").count() >= 1
    page.get_by_role("button", name="Save as a new version").click()
    page.wait_for_url(live.url("/items/alice-private:drafts-energy"))
    assert page.get_by_role("heading", name=re.compile("version 2")).is_visible()
    assert "A stone of mass" in page.locator("section.student").inner_text()
    page.get_by_role("link", name="changes from version 1").click()
    page.wait_for_url("**/versions**")
    assert "A stone of mass" in page.locator(".diff .add").all_inner_texts()[0]

    page.goto("/items/alice-private:drafts-energy/edit")
    page.get_by_label("Marks", exact=True).fill("several")
    page.locator("#err-marks").get_by_text("enter a number").wait_for()  # at the field
    with page.expect_response(lambda r: r.request.method == "POST"
                              and r.url.endswith("/edit")) as saved:
        page.get_by_role("button", name="Save as a new version").click()
    assert saved.value.status == 422
    page.wait_for_load_state()
    assert page.locator("#err-marks").inner_text() == "enter a number"
    assert page.get_by_label("Marks", exact=True).get_attribute("aria-invalid") == "true"


def test_another_instructor_sees_404_for_a_private_bank(page: Any, live: Live,
                                                        sign_in: SignIn) -> None:
    sign_in(page, "bob")
    assert page.get_by_role("link", name="alice-private").count() == 0
    for path in ("/banks/alice-private", "/items/alice-private:drafts-energy"):
        response = page.goto(path)
        assert response is not None and response.status == 404
        assert page.get_by_role("heading", name="Not found").is_visible()
        assert "drafts-energy" not in page.content()


def test_a_form_without_its_csrf_token_is_refused(page: Any, live: Live,
                                                 sign_in: SignIn) -> None:
    sign_in(page, "alice")
    page.goto("/items/alice-private:drafts-momentum/edit")
    page.get_by_label("Stem").fill("Changed by a forged form")
    page.evaluate("document.querySelectorAll('input[name=csrftoken]').forEach(e => e.remove())")
    with page.expect_response(lambda r: r.request.method == "POST"
                              and r.url.endswith("/edit")) as posted:
        page.get_by_role("button", name="Save as a new version").click()
    assert posted.value.status == 403
    page.get_by_role("heading", name="Form refused").wait_for()
    status, doc = live.api("GET", "/v1/items/alice-private:drafts-momentum", "alice")
    assert status == 200 and doc["version"] == 1 and "forged" not in doc["item"]["stem"]

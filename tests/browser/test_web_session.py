"""Signing in and out in a real browser; every page carries the strict policy."""

from __future__ import annotations

from typing import Any

from tests.browser.conftest import Live, SignIn


def test_sign_in_shows_the_banks_and_sign_out_ends_the_session(
        page: Any, live: Live, sign_in: SignIn) -> None:
    response = page.goto("/")
    assert page.url.startswith(live.url("/signin"))  # sent to sign in first
    assert response is not None
    csp = response.headers["content-security-policy"]
    assert "script-src 'nonce-" in csp and "unsafe-inline" not in csp

    sign_in(page, "alice")
    rows = page.locator("table.list tbody tr")
    names = [rows.nth(i).locator("td").first.inner_text() for i in range(rows.count())]
    assert "alice-private" in names and "classical-mechanics" in names
    assert page.evaluate("typeof window.htmx") == "object"  # the nonce let the script run
    assert page.get_by_role("navigation", name="Main").is_visible()

    page.get_by_role("button", name="Sign out").click()
    page.wait_for_url(live.url("/signin"))
    page.goto("/")
    assert page.url.startswith(live.url("/signin"))


def test_sign_in_with_a_user_name_and_password(page: Any, live: Live, sign_in: SignIn
                                               ) -> None:
    sign_in(page, "bob", with_password=True)
    assert "bob" in page.locator(".who").inner_text()
    cookie = next(c for c in page.context.cookies() if c["name"] == "quizgen_session")
    assert cookie["httpOnly"] and cookie["sameSite"] == "Lax" and cookie["expires"] > 0
    page.get_by_role("button", name="Sign out").click()
    page.get_by_label("User name").fill("bob")
    page.get_by_label("Password").fill("not bob's password")
    page.get_by_role("button", name="Sign in").click()
    assert page.get_by_role("alert").inner_text() == "wrong user name or password"


def test_a_wrong_key_is_refused_at_the_form(page: Any, live: Live) -> None:
    page.goto("/signin")
    page.get_by_label("API key").fill("qz_not-a-real-key")
    page.get_by_role("button", name="Sign in").click()
    assert page.get_by_role("alert").inner_text().startswith("invalid")
    assert page.context.cookies() and not any(
        c["name"] == "quizgen_session" for c in page.context.cookies())

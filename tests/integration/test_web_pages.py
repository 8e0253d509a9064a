"""The web pages in process (TestClient, in-memory store): every page reached, forms posted
as a browser posts them (the form's own fields, parsed from the page), access rules as in
the API, the security headers, and no key on a student view. The real-browser tests are in
``tests/browser``."""

from __future__ import annotations

import html
import re
from html.parser import HTMLParser
from typing import Any

import pytest
from fastapi.testclient import TestClient

from quizgen.api.app import create_app
from quizgen.bank import service as svc
from quizgen.bank.memory import MemoryRepository
from quizgen.domain.items import parse_item
from quizgen.settings import Settings
from tests.browser.conftest import PRIVATE_ITEMS


class _Forms(HTMLParser):
    """The fields of each form on a page, as a browser would send them (no button)."""

    def __init__(self) -> None:
        super().__init__()
        self.forms: list[dict[str, Any]] = []
        self._form: dict[str, Any] | None = None
        self._textarea: str | None = None
        self._select: str | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = {k: v or "" for k, v in attrs}
        if tag == "form":
            self._form = {"action": a.get("action", ""), "fields": {}}
            self.forms.append(self._form)
        if self._form is None:
            return
        fields = self._form["fields"]
        if tag == "input" and "name" in a:
            kind = a.get("type", "text")
            if kind in ("checkbox", "radio") and "checked" not in a:
                return
            if kind not in ("submit", "button"):
                fields[a["name"]] = a.get("value", "1" if kind == "checkbox" else "")
        elif tag == "textarea":
            self._textarea = a["name"]
            fields[a["name"]] = ""
        elif tag == "select":
            self._select = a["name"]
            fields.setdefault(a["name"], "")
        elif tag == "option" and self._select and ("selected" in a):
            fields[self._select] = a.get("value", "")

    def handle_data(self, data: str) -> None:
        if self._textarea and self._form is not None:
            self._form["fields"][self._textarea] += data

    def handle_endtag(self, tag: str) -> None:
        if tag == "textarea":
            self._textarea = None
        elif tag == "select":
            self._select = None
        elif tag == "form":
            self._form = None


def form_on(page: str, action: str) -> dict[str, str]:
    parser = _Forms()
    parser.feed(page)
    for f in parser.forms:
        if html.unescape(f["action"]) == action:
            return dict(f["fields"])
    raise AssertionError(f"no form posting to {action}")


BROWSER_ACCEPT = "text/html,application/xhtml+xml,*/*;q=0.8"


@pytest.fixture
def site(tmp_path: Any) -> Any:
    repo = MemoryRepository()
    alice, alice_key = svc.create_user(repo, "alice", "instructor")
    _, bob_key = svc.create_user(repo, "bob", "instructor")
    pa = svc.Principal.of(alice)
    repo.create_bank("alice-private", "Alice's drafts", alice.id)
    repo.create_bank("alice-two", "Second bank", alice.id)
    for it in PRIVATE_ITEMS:
        svc.add_item(repo, pa, "alice-private", parse_item(it))
    app = create_app(Settings(data_dir=tmp_path), repo)
    return app, repo, {"alice": alice_key, "bob": bob_key}


def client(site: Any, user: str | None) -> TestClient:
    app, _, keys = site
    c = TestClient(app, headers={"Accept": BROWSER_ACCEPT})
    page = c.get("/signin").text
    if user is not None:
        fields = form_on(page, "/signin")
        fields["key"] = keys[user]
        r = c.post("/signin", data=fields, follow_redirects=False)
        assert r.status_code == 303, r.text
    return c


def test_pages_need_a_session_and_carry_the_strict_policy(site: Any) -> None:
    c = client(site, None)
    # a client that does not ask for HTML keeps the API's problem document everywhere
    plain = TestClient(site[0]).get("/no/such/page")
    assert plain.status_code == 404 and plain.headers["content-type"].startswith(
        "application/problem+json")
    r = c.get("/banks/alice-private", follow_redirects=False)
    assert r.status_code == 303 and r.headers["location"].startswith("/signin?next=")
    page = c.get("/signin")
    csp = page.headers["content-security-policy"]
    nonce = re.search(r"'nonce-([^']+)'", csp)
    assert nonce and f'nonce="{nonce.group(1)}"' in page.text
    assert "unsafe-inline" not in csp and "default-src 'none'" in csp
    # every <script> carries the nonce; no inline handlers anywhere
    assert page.text.count("<script") == page.text.count(f'nonce="{nonce.group(1)}"')
    assert not re.search(r"\son[a-z]+=", page.text)
    assert page.headers["cache-control"] == "no-store"
    htmx = c.get("/static/htmx.min.js")
    assert htmx.status_code == 200 and "no-store" not in htmx.headers.get("cache-control", "")
    licence = c.get("/static/htmx.LICENSE")
    assert licence.status_code == 200 and "Zero-Clause BSD" in licence.text
    # the API keeps its own answers (problem+json, no page policy)
    api = c.get("/v1/banks/alice-private")
    assert api.status_code == 404 and api.headers["content-type"].startswith(
        "application/problem+json") and "content-security-policy" not in api.headers


def test_session_cookie_is_signed_httponly_samesite_and_expires(site: Any) -> None:
    app, _, keys = site
    c = TestClient(app, headers={"Accept": BROWSER_ACCEPT})
    fields = form_on(c.get("/signin").text, "/signin")
    r = c.post("/signin", data={**fields, "key": keys["alice"]}, follow_redirects=False)
    cookie = r.headers["set-cookie"]
    assert "HttpOnly" in cookie and "SameSite=lax" in cookie and "Max-Age=" in cookie
    value = r.cookies["quizgen_session"]
    assert keys["alice"] not in cookie
    c.cookies.set("quizgen_session", value[:-2] + ("A" if value[-1] != "A" else "B") * 2)
    assert c.get("/", follow_redirects=False).status_code == 303  # forged: signed out


def test_password_sign_in_and_a_new_password_ends_the_session(site: Any) -> None:
    app, repo, _ = site
    svc.set_password(repo, "alice", "first password")
    c = TestClient(app, headers={"Accept": BROWSER_ACCEPT})
    fields = form_on(c.get("/signin").text, "/signin")
    wrong = c.post("/signin", data={**fields, "username": "alice", "password": "wrong one!"})
    assert wrong.status_code == 401 and "wrong user name or password" in wrong.text
    unknown = c.post("/signin", data={**fields, "username": "zed", "password": "wrong one!"})
    assert unknown.status_code == 401 and "wrong user name or password" in unknown.text
    r = c.post("/signin", data={**fields, "username": "alice", "password": "first password",
                                "next": "/items?q=spring"}, follow_redirects=False)
    assert r.status_code == 303 and r.headers["location"] == "/items?q=spring"
    assert c.get("/").status_code == 200
    svc.set_password(repo, "alice", "second password")
    assert c.get("/", follow_redirects=False).status_code == 303


def test_sign_in_goes_back_to_local_pages_only(site: Any) -> None:
    app, _, keys = site
    c = TestClient(app, headers={"Accept": BROWSER_ACCEPT})
    fields = form_on(c.get("/signin").text, "/signin")
    for target, expected in (("//evil.example/x", "/"), ("https://evil.example", "/"),
                             ("/\\evil.example", "/"), ("/banks/alice-two", "/banks/alice-two")):
        r = c.post("/signin", data={**fields, "key": keys["alice"], "next": target},
                   follow_redirects=False)
        assert r.headers["location"] == expected, target


def test_a_revoked_key_ends_the_session(site: Any) -> None:
    _, repo, _ = site
    c = client(site, "alice")
    assert c.get("/").status_code == 200
    alice = repo.user_by_name("alice")
    assert alice is not None
    for k in repo.list_keys(alice.id):
        repo.revoke_key(k.id)
    assert c.get("/", follow_redirects=False).status_code == 303


def test_forms_without_the_csrf_token_are_refused(site: Any) -> None:
    c = client(site, "alice")
    edit = c.get("/items/alice-private:drafts-energy/edit").text
    fields = form_on(edit, "/items/alice-private:drafts-energy/edit")
    fields["stem"] = "Changed without a token"
    del fields["csrftoken"]
    r = c.post("/items/alice-private:drafts-energy/edit", data=fields)
    assert r.status_code == 403
    r = c.post("/signin", data={"key": "x"})  # signing in needs the token too
    assert r.status_code == 403
    item = c.get("/v1/items/alice-private:drafts-energy",
                 headers={"Authorization": "Bearer " + site[2]["alice"]}).json()
    assert item["version"] == 1


def test_bank_browser_topic_tree_search_and_pages_of_fifty(site: Any) -> None:
    _, repo, _ = site
    alice = repo.user_by_name("alice")
    assert alice is not None
    pa = svc.Principal.of(alice)
    for k in range(60):
        svc.add_item(repo, pa, "alice-two", parse_item({
            "id": f"bulk-{k:03d}", "type": "true_false", "answer": {"value": k % 2 == 0},
            "stem": f"Statement {k} about $x^{k % 7}$", "topic": f"bulk/t{k % 3}",
            "tags": ["bulk"] + (["odd"] if k % 2 else [])}))
    c = client(site, "alice")
    page = c.get("/banks/alice-two").text
    assert page.count('class="item-link"') == 50 and "<math" in page
    for t in range(3):  # the tree counts every topic: 20 items each
        assert re.search(rf"t{t}</a> <small>\(20\)</small>", page)
    nxt = re.search(r'href="([^"]+)" rel="next"', page)
    assert nxt
    second = c.get(html.unescape(nxt.group(1))).text
    assert second.count('class="item-link"') == 10 and 'rel="next"' not in second
    ids = re.findall(r"alice-two:(bulk-\d+)</a>", page + second)
    assert sorted(ids) == [f"bulk-{k:03d}" for k in range(60)]  # each once, none lost
    tagged = c.get("/banks/alice-two?tag=odd&topic=bulk/t1").text
    expected = {f"bulk-{k:03d}" for k in range(60) if k % 2 and k % 3 == 1}
    assert set(re.findall(r"alice-two:(bulk-\d+)</a>", tagged)) == expected
    text = c.get("/items?q=spring").text
    assert re.findall(r"alice-private:([\w-]+)</a>", text) == ["drafts-spring"]
    typed = c.get("/items?type=numeric&bank=alice-private").text
    assert re.findall(r"alice-private:([\w-]+)</a>", typed) == ["drafts-spring"]
    assert c.get("/items?difficulty=9").status_code == 422


def test_another_instructors_private_bank_is_a_404_page(site: Any) -> None:
    c = client(site, "bob")
    for path in ("/banks/alice-private", "/items/alice-private:drafts-energy",
                 "/items/alice-private:drafts-energy/edit", "/banks/alice-private/new"):
        r = c.get(path)
        assert r.status_code == 404, path
        assert r.headers["content-type"].startswith("text/html")
        assert "drafts-energy" not in r.text and "Alice" not in r.text
    assert "alice-private" not in c.get("/").text


def test_student_view_has_no_key_feedback_or_solution(site: Any) -> None:
    c = client(site, "alice")
    page = c.get("/items/alice-private:drafts-energy/student").text
    student = page.split('class="student"', 1)[1]
    for secret in ("half-factor", "correct", "Energy is conserved", "✓", "key"):
        assert secret not in student
    full = c.get("/items/alice-private:drafts-energy").text
    assert "half-factor" in full and "Energy is conserved" in full and "<math" in full


def test_item_page_shows_recorded_statistics(site: Any) -> None:
    from datetime import datetime

    from quizgen.bank.statistics import StatRecord, store_for

    _, repo, _ = site
    c = client(site, "alice")
    assert "Statistics" not in c.get("/items/alice-private:drafts-energy").text
    store = store_for(repo)
    store.rows["adm-1"] = [StatRecord(  # type: ignore[attr-defined]
        administration_id="adm-1", paper_id="p1", title="Mid-term 2026", n=118,
        created=datetime(2026, 11, 3), subject="drafts-energy", bank="alice/alice-private",
        content_hash=None, facility=0.4237, point_biserial=0.31, discrimination_27=0.45,
        flagged=True, flags=("unchosen-distractor",))]
    page = c.get("/items/alice-private:drafts-energy").text
    row = page.split('id="stats-heading"', 1)[1]
    assert "Mid-term 2026" in row and ">118<" in row and ">0.42<" in row and ">0.31<" in row
    assert "unchosen-distractor" in row
    assert "Mid-term" not in c.get("/items/alice-private:drafts-energy/student").text


def test_edit_saves_a_new_version_with_a_diff(site: Any) -> None:
    c = client(site, "alice")
    url = "/items/alice-private:drafts-energy"
    fields = form_on(c.get(url + "/edit").text, url + "/edit")
    fields["stem"] = "A mass $m$ falls freely through a height $h$. Its kinetic energy is"
    fields["tags"] = "energy, reviewed"
    r = c.post(url + "/edit", data={**fields, "action": "save"}, follow_redirects=False)
    assert r.status_code == 303 and r.headers["location"] == url
    page = c.get(url).text
    assert "version 2" in page and "falls freely" in page and "reviewed" in page
    diff = c.get(url + "/versions").text
    assert re.search(r'class="del">.*falls a height', diff)
    assert re.search(r'class="add">.*falls freely', diff)
    doc = c.get("/v1/items/alice-private:drafts-energy",
                headers={"Authorization": "Bearer " + site[2]["alice"]}).json()
    item = doc["item"]
    assert doc["version"] == 2 and item["tags"] == ["energy", "reviewed"]
    assert item["options"][1]["misconception"] == "half-factor"  # untouched fields kept


def test_validation_errors_are_shown_at_their_field(site: Any) -> None:
    c = client(site, "alice")
    url = "/items/alice-private:drafts-energy"
    fields = form_on(c.get(url + "/edit").text, url + "/edit")
    fields["options-2-text"] = "$\\frac{$"  # cannot be typeset
    fields["marks"] = "lots"
    r = c.post(url + "/edit", data=fields)
    assert r.status_code == 422
    assert re.search(r'id="err-marks"[^>]*><p>enter a number</p>', r.text)
    fields["marks"] = "2"
    r = c.post(url + "/edit", data=fields)
    assert r.status_code == 422
    assert re.search(r'id="err-options-2-text"[^>]*><p>the formula', r.text)
    assert 'id="f-options-2-text" name="options-2-text" type="text" value="$\\frac{$" aria-invalid="true"' in r.text
    preview = c.post(url + "/preview", data=fields, headers={"HX-Request": "true"})
    assert preview.status_code == 200
    assert re.search(r'id="err-options-2-text"[^>]*hx-swap-oob="true"><p>the formula', preview.text)
    fields["options-2-text"] = "$mg/h$"
    preview = c.post(url + "/preview", data=fields)
    assert "As a student sees it" in preview.text and "<math" in preview.text
    assert c.get("/v1/items/alice-private:drafts-energy").status_code == 404  # no key: hidden


@pytest.mark.parametrize("type_", ["single_choice", "multiple_choice", "true_false", "numeric",
                                   "short_answer", "matching", "essay"])
def test_every_type_can_be_created_from_scratch(site: Any, type_: str) -> None:
    c = client(site, "alice")
    url = "/banks/alice-two/new"
    fields = form_on(c.get(url, params={"type": type_}).text, url)
    assert fields["type"] == type_
    fields.update({"id": f"new-{type_}", "stem": f"A new {type_} item with $E = mc^2$",
                   "topic": "new/things"})
    if type_ == "single_choice":
        fields.update({"options-0-text": "yes", "options-1-text": "no", "correct_option": "0"})
    elif type_ == "multiple_choice":
        fields.update({"options-0-text": "yes", "options-0-correct": "1",
                       "options-1-text": "also", "options-1-correct": "1",
                       "options-2-text": "no"})
    elif type_ == "numeric":
        fields.update({"answer-value": "3.5", "answer-tolerance_abs": "0.1",
                       "answer-unit": "m"})
    elif type_ == "short_answer":
        fields["answer-accepted"] = "joule\nJ"
    elif type_ == "matching":
        fields.update({"pairs-0-prompt": "force", "pairs-0-match": "N",
                       "pairs-1-prompt": "energy", "pairs-1-match": "J"})
    r = c.post(url, data=fields, follow_redirects=False)
    assert r.status_code == 303, re.findall(r'class="field-error"[^>]*>(<p>.*?</p>)', r.text)
    assert r.headers["location"] == f"/items/alice-two:new-{type_}"
    item = c.get(f"/v1/items/alice-two:new-{type_}",
                 headers={"Authorization": "Bearer " + site[2]["alice"]}).json()["item"]
    assert item["type"] == type_ and item["topic"] == "new/things"
    if type_ == "multiple_choice":
        assert [o.get("correct", False) for o in item["options"]] == [True, True, False]
    if type_ == "numeric":
        assert item["answer"] == {"value": 3.5, "tolerance_abs": 0.1, "unit": "m"}
    if type_ == "matching":
        assert [p["match"] for p in item["answer"]["pairs"]] == ["N", "J"]
    # the same form, submitted again, is a conflict at the id field, not an overwrite
    again = c.post(url, data=fields)
    assert again.status_code == 409 and 'id="err-id"' in again.text


def test_single_choice_without_a_key_is_refused_at_the_options(site: Any) -> None:
    c = client(site, "alice")
    url = "/banks/alice-two/new"
    fields = form_on(c.get(url).text, url)
    fields.update({"stem": "Which?", "options-0-text": "a", "options-1-text": "b"})
    r = c.post(url, data=fields)
    assert r.status_code == 422 and "correct" in r.text.split('id="err-', 1)[1]


def test_copy_move_and_soft_delete(site: Any) -> None:
    c = client(site, "alice")
    auth = {"Authorization": "Bearer " + site[2]["alice"]}
    url = "/items/alice-private:drafts-spring"
    fields = form_on(c.get(url).text, url + "/copy")
    r = c.post(url + "/copy", data={**fields, "target": "alice-two", "mode": "copy"},
               follow_redirects=False)
    assert r.headers["location"] == "/items/alice-two:drafts-spring"
    assert c.get("/v1/items/alice-private:drafts-spring", headers=auth).status_code == 200
    url = "/items/alice-private:drafts-momentum"
    fields = form_on(c.get(url).text, url + "/copy")
    c.post(url + "/copy", data={**fields, "target": "alice-two", "mode": "move"})
    assert c.get("/v1/items/alice-private:drafts-momentum", headers=auth).status_code == 404
    assert c.get("/v1/items/alice-two:drafts-momentum", headers=auth).status_code == 200
    url = "/items/alice-two:drafts-spring"
    fields = form_on(c.get(url).text, url + "/delete")
    r = c.post(url + "/delete", data=fields, follow_redirects=False)
    assert r.status_code == 303
    assert c.get(url).status_code == 404
    assert "drafts-spring" not in c.get("/banks/alice-two").text


def test_the_api_copies_and_moves_by_the_same_rule(site: Any) -> None:
    c = TestClient(site[0])
    alice = {"Authorization": "Bearer " + site[2]["alice"]}
    bob = {"Authorization": "Bearer " + site[2]["bob"]}
    r = c.post("/v1/items/alice-private:drafts-spring/copy", json={"bank": "alice-two"},
               headers=alice)
    assert r.status_code == 201 and r.json()["ref"] == "alice-two:drafts-spring"
    again = c.post("/v1/items/alice-private:drafts-spring/copy", json={"bank": "alice-two"},
                   headers=alice)
    assert again.status_code == 409
    same = c.post("/v1/items/alice-private:drafts-energy/copy",
                  json={"bank": "alice-private"}, headers=alice)
    assert same.status_code == 422
    hidden = c.post("/v1/items/alice-private:drafts-energy/copy", json={"bank": "alice-two"},
                    headers=bob)
    assert hidden.status_code == 404
    moved = c.post("/v1/items/alice-private:drafts-energy/copy",
                   json={"bank": "alice-two", "move": True}, headers=alice)
    assert moved.status_code == 201
    assert c.get("/v1/items/alice-private:drafts-energy", headers=alice).status_code == 404


def test_bob_cannot_edit_a_bank_he_may_only_read(site: Any) -> None:
    _, repo, _ = site
    alice = repo.user_by_name("alice")
    bob = repo.user_by_name("bob")
    assert alice is not None and bob is not None
    bank = repo.get_bank("alice-private", alice.id)
    assert bank is not None
    repo.set_share(bank.id, bob.id, "viewer")
    c = client(site, "bob")
    page = c.get("/items/alice-private:drafts-energy")
    assert page.status_code == 200 and "/edit" not in page.text
    fields = form_on(c.get("/signin").text, "/signin")
    r = c.post("/items/alice-private:drafts-energy/delete",
               data={"csrftoken": fields["csrftoken"]})
    assert r.status_code == 403
    assert ">alice-private</a>" in c.get("/").text  # a viewer sees the shared bank


def test_banks_of_the_same_name_are_linked_by_owner(site: Any) -> None:
    _, repo, _ = site
    bob = repo.user_by_name("bob")
    assert bob is not None
    repo.create_bank("alice-two", "Bob's public bank", bob.id, visibility="public")
    svc.add_item(repo, svc.Principal.of(bob), "alice-two", parse_item({
        "id": "bobs-item", "type": "true_false", "answer": {"value": True},
        "stem": "Bob's statement", "topic": "bob"}))
    c = client(site, "alice")
    home = c.get("/").text
    assert 'href="/banks/alice-two"' in home and 'href="/banks/bob/alice-two"' in home
    theirs = c.get("/banks/bob/alice-two").text
    assert "Bob&#39;s public bank" in theirs and "bob/alice-two:bobs-item" in theirs
    page = c.get("/items/bob/alice-two:bobs-item")
    assert page.status_code == 200 and "s statement" in page.text
    assert "/edit" not in page.text  # public to read, not hers to change
    found = c.get("/items?q=statement").text
    assert 'href="/items/bob/alice-two:bobs-item"' in found


def test_a_generated_item_shows_its_figure_inline_and_keeps_its_seed_from_students(
        site: Any) -> None:
    from quizgen.generators.registry import generate_variants

    _, repo, _ = site
    alice = repo.user_by_name("alice")
    assert alice is not None
    item = generate_variants("atwood.acceleration", seed=7, count=1)[0]
    assert item.figure is not None and item.variant is not None
    stored = svc.add_item(repo, svc.Principal.of(alice), "alice-two", item)
    c = client(site, "alice")
    full = c.get(f"/items/alice-two:{stored.item_id}").text
    student = c.get(f"/items/alice-two:{stored.item_id}/student").text
    for page in (full, student):
        assert "<svg" in page
        assert not re.search(r"\sstyle=", page)  # the policy allows no inline style
        assert not re.search(r"<script(?![^>]*nonce=)", page)
    assert f"seed {item.variant.seed}" in full and "atwood.acceleration" in full
    shown = student.split('class="student"', 1)[1]
    assert "seed" not in shown and "atwood.acceleration" not in shown
    assert not any(o.misconception and o.misconception in shown
                   for o in getattr(item, "options", []))


def test_item_text_is_escaped(site: Any) -> None:
    _, repo, _ = site
    alice = repo.user_by_name("alice")
    assert alice is not None
    svc.add_item(repo, svc.Principal.of(alice), "alice-two", parse_item({
        "id": "hostile", "type": "short_answer", "answer": {"accepted": ["x"]},
        "stem": "<script>alert(1)</script> <img src=x onerror=alert(2)> $\\text{<b>}$",
        "topic": "<i>t</i>", "tags": ["<u>"]}))
    c = client(site, "alice")
    for path in ("/items/alice-two:hostile", "/banks/alice-two", "/items/alice-two:hostile/edit"):
        page = c.get(path).text
        assert "<script>alert" not in page and "<img" not in page and "<b>" not in page
        assert "<i>t</i>" not in page and "<u>" not in page

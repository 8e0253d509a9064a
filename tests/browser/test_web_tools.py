"""The generator, paper, export and import pages in a real browser, on a real server: what an
instructor does with a mouse, checked against the API (another way to the same answer)."""

from __future__ import annotations

import io
import re
from pathlib import Path
from typing import Any

from tests.browser.audit import audit
from tests.browser.conftest import Live, SignIn

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures"


def test_preview_generator_variants_with_another_seed(page: Any, live: Live,
                                                      sign_in: SignIn) -> None:
    sign_in(page, "alice")
    page.goto("/generators")
    page.get_by_role("link", name="atwood.acceleration", exact=True).click()
    page.wait_for_url(re.compile(r"/generators/atwood\.acceleration"))
    audit(page, "generator")
    first = page.locator("article.variant h3 small").all_inner_texts()
    page.get_by_label("Seed", exact=True).fill("11")
    page.get_by_label("Fix m1 (kg)").fill("9.5")
    page.get_by_role("button", name="Show variants").click()
    page.get_by_role("heading", name="Variants for seed 11").wait_for()
    assert "seed=11" in page.url  # the address can be bookmarked and works without JS
    shown = [t.split(" · ")[0] for t in page.locator("article.variant h3 small").all_inner_texts()]
    status, body = live.api("POST", "/v1/generators/atwood.acceleration/variants", "alice",
                            {"seed": 11, "count": 5, "params": {"m1": 9.5}})
    assert status == 200
    assert shown == [it["id"] for it in body["items"]] and shown != first
    assert page.locator("article.variant .params").first.inner_text().count("m1 = 9.5") == 1
    names = page.locator(".misconception").all_inner_texts()
    assert names and set(names) <= {o.get("misconception") for it in body["items"]
                                    for o in it["options"]}


def test_upload_a_broken_generator_shows_line_and_message(page: Any, sign_in: SignIn) -> None:
    sign_in(page, "alice")
    page.goto("/generators")
    page.get_by_label("YAML text").fill((FIXTURES / "generators" / "bad-expression.yaml")
                                        .read_text())
    page.get_by_role("button", name="Upload").click()
    errors = page.locator("#gen-errors li").all_inner_texts()
    assert errors and re.match(r"^12: .*implicit multiplication", errors[0]), errors
    audit(page, "generator upload refused")


def test_build_the_example_paper_download_and_share(page: Any, live: Live, sign_in: SignIn,
                                                    browser: Any) -> None:
    from pypdf import PdfReader

    sign_in(page, "alice")
    page.goto("/papers/new")
    counts = page.locator("output.count").all_inner_texts()
    assert all(re.fullmatch(r"\d+ items? match", c) for c in counts), counts
    page.locator("#title").fill("Web Test Paper")
    page.get_by_role("button", name="Preview set A").click()
    page.locator("#preview .paper").wait_for()
    assert page.locator("#preview article.question").count() == 8
    audit(page, "paper builder with preview")
    page.get_by_role("button", name="Build", exact=True).click()
    page.wait_for_url(re.compile(r"/papers/[0-9a-f-]{8,}$"), timeout=240_000)
    audit(page, "built paper")
    with page.expect_download() as info:
        page.get_by_role("link", name="paper-A.pdf", exact=True).click()
    data = Path(info.value.path()).read_bytes()
    assert data.startswith(b"%PDF")
    text = "\n".join(p.extract_text() or "" for p in PdfReader(io.BytesIO(data)).pages)
    assert "Web Test Paper" in text
    paper_id = page.url.rsplit("/", 1)[-1]
    status, api_paper = live.api("GET", f"/v1/papers/{paper_id}", "alice")
    assert status == 200 and api_paper["title"] == "Web Test Paper"

    page.get_by_role("button", name="Make a student link").click()
    link = page.locator("#new-link a").get_attribute("href")
    assert link and link.startswith("/v1/public/papers/")
    student = browser.new_context(base_url=live.base)  # signed out: no session cookie
    try:
        spage = student.new_page()
        r = spage.goto(link)
        assert r is not None and r.status == 200
        body = spage.content()
        assert "Web Test Paper" in body and "SET A" in body
        manifest = live.api("GET", f"/v1/papers/{paper_id}/files/manifest.json", "alice")[1]
        for q in manifest["sets"][0]["questions"] if "sets" in manifest else []:
            assert q.get("item_id", "\x00") not in body
        lowered = body.lower().replace("has exactly one correct option", "")
        for secret in ("correct", "feedback", "misconception", "answer key", "seed"):
            assert secret not in lowered, secret
        assert not re.search(r"[0-9a-f]{64}", body)
        page.get_by_role("button", name=re.compile("^Revoke link")).first.click()
        page.get_by_text("No student links.").wait_for()
        assert spage.goto(link).status == 404  # type: ignore[union-attr]
    finally:
        student.close()


def test_export_moodle_xml_and_see_its_warnings(page: Any, live: Live, sign_in: SignIn) -> None:
    sign_in(page, "alice")
    page.goto("/exports")
    audit(page, "export form")
    page.get_by_label("Bank", exact=True).select_option("classical-mechanics")
    page.get_by_label("Format").select_option("moodle-xml")
    page.locator("#caps-moodle-xml.chosen").wait_for()  # the table follows the choice
    page.get_by_role("button", name="Write the file and show its warnings").click()
    page.wait_for_url(re.compile(r"/exports/[0-9a-f-]{8,}$"))
    shown = page.locator("#export-warnings li").all_inner_texts()
    status, api = live.api("POST", "/v1/exports", "alice",
                           {"bank": "classical-mechanics", "format": "moodle-xml"})
    assert status == 201 and shown == api["warnings"] and shown
    audit(page, "export warnings")
    with page.expect_download() as info:
        page.get_by_role("link", name=re.compile("^Download")).click()
    assert Path(info.value.path()).read_bytes().startswith(b"<?xml")


def test_import_a_gift_file_report_then_commit(page: Any, live: Live, sign_in: SignIn) -> None:
    status, _ = live.api("POST", "/v1/banks", "alice", {"name": "gift-in", "title": "From GIFT"})
    assert status in (201, 409)
    sign_in(page, "alice")
    page.goto("/imports")
    audit(page, "import form")
    page.get_by_label("File").set_input_files(str(FIXTURES / "web-quiz.gift"))
    page.get_by_label("Format").select_option("gift")
    page.get_by_label("Into bank").select_option("gift-in")
    page.get_by_role("button", name="Read the file").click()
    summary = page.locator("#import-summary").inner_text()
    assert summary.startswith("4 items to import (gift), 1 skipped"), summary
    assert "description" in page.locator("#import-warnings").inner_text()
    assert live.api("GET", "/v1/banks/gift-in", "alice")[1]["items"] == 0
    audit(page, "import report")
    page.get_by_role("button", name=re.compile(r"^Commit 4 items")).click()
    page.locator("#import-result").wait_for()
    assert page.locator("#import-result").inner_text().startswith("4 added")
    assert live.api("GET", "/v1/banks/gift-in", "alice")[1]["items"] == 4

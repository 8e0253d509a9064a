"""End to end over HTTP, on SQLite and PostgreSQL: create bank → add items → generate variants
→ build paper → download PDF → export Moodle XML → import it back → student link."""

from __future__ import annotations

import io
import re
from typing import Any

import pytest
from pypdf import PdfReader

from tests.integration.conftest import Api

ITEM: dict[str, Any] = {
    "id": "hand-1",
    "type": "single_choice",
    "stem": "A particle moves on a fixed sphere. Its constraint is ____.",
    "options": [
        {"text": "holonomic and scleronomous", "correct": True, "feedback": "FEEDBACK-SECRET-1"},
        {"text": "non-holonomic"},
        {"text": "rheonomous"},
    ],
    "explanation": "EXPLANATION-SECRET-1: the equation x^2+y^2+z^2=a^2 holds at all times.",
    "topic": "classical-mechanics/constraints/classification",
    "tags": ["mine", "constraints"],
    "difficulty": 2,
    "bloom": "understand",
}


def test_full_workflow(api: Api) -> None:
    c, alice = api.client, api.h("alice")
    r = c.post("/v1/banks", json={"name": "alice-cm", "title": "Alice's mechanics"},
               headers=alice)
    assert r.status_code == 201, r.text
    assert r.json()["visibility"] == "private" and r.json()["owner"] == "alice"

    r = c.post("/v1/banks/alice-cm/items", json=ITEM, headers=alice)
    assert r.status_code == 201, r.text
    assert r.json()["ref"] == "alice-cm:hand-1" and r.json()["version"] == 1
    assert c.post("/v1/banks/alice-cm/items", json=ITEM, headers=alice).status_code == 409

    # edit → version 2; history keeps version 1
    r = c.patch("/v1/items/alice-cm:hand-1", json={"changes": {"difficulty": 3}}, headers=alice)
    assert r.status_code == 200 and r.json()["version"] == 2, r.text
    hist = c.get("/v1/items/alice-cm:hand-1/versions", headers=alice).json()["versions"]
    assert [(v["version"], v["item"]["difficulty"]) for v in hist] == [(1, 2), (2, 3)]

    gens = c.get("/v1/generators", headers=alice).json()["generators"]
    gen = next(g for g in gens if "mcq" in g["forms"] and g["source"] == "builtin")
    assert isinstance(gen["params"], list)
    r = c.post(f"/v1/generators/{gen['id']}/variants",
               json={"seed": 7, "count": 4, "as": "mcq", "bank": "alice-cm"}, headers=alice)
    assert r.status_code == 200, r.text
    body = r.json()
    assert len(body["items"]) == 4 and len(body["stored"]) == 4
    assert all(it["variant"]["generator"] == gen["id"] for it in body["items"])
    assert [it["variant"]["index"] for it in body["items"]] == [0, 1, 2, 3]
    again = c.post(f"/v1/generators/{gen['id']}/variants", json={"seed": 7, "count": 2},
                   headers=alice).json()
    assert again["items"] == body["items"][:2]  # deterministic, count is a prefix

    page = c.get("/v1/items", params={"bank": "alice-cm", "limit": 2}, headers=alice).json()
    refs = [i["ref"] for i in page["items"]]
    while page["next_cursor"]:
        page = c.get("/v1/items", params={"bank": "alice-cm", "limit": 2,
                                          "cursor": page["next_cursor"]}, headers=alice).json()
        refs += [i["ref"] for i in page["items"]]
    assert sorted(refs) == sorted(["alice-cm:hand-1", *body["stored"]])
    assert c.get("/v1/items", params={"bank": "alice-cm", "tag": "mine"},
                 headers=alice).json()["items"][0]["ref"] == "alice-cm:hand-1"

    spec = c.get("/v1/papers/example", headers=alice).json()
    spec["sections"].append({"title": "Mine", "bank": "alice-cm", "ids": ["hand-1"], "count": 1})
    r = c.post("/v1/papers", json=spec, headers=alice)
    assert r.status_code == 201, r.text
    paper = r.json()
    assert paper["sets"] == ["A", "B"]
    for name in ("paper-A.pdf", "key-A.pdf", "keys.csv", "solutions.pdf", "paper-A.html",
                 "answer-sheet.pdf", "manifest.json"):
        assert name in paper["files"]
    pdf = c.get(f"/v1/papers/{paper['id']}/files/paper-A.pdf", headers=alice)
    assert pdf.status_code == 200 and pdf.headers["content-type"] == "application/pdf"
    assert len(PdfReader(io.BytesIO(pdf.content)).pages) >= 1
    assert c.get(f"/v1/papers/{paper['id']}/files/..%2Fmanifest.json",
                 headers=alice).status_code == 404

    # the paper pinned version 2 of hand-1: a later edit does not change its export
    c.patch("/v1/items/alice-cm:hand-1", json={"changes": {"stem": "Edited after the paper."}},
            headers=alice)
    r = c.post("/v1/exports", json={"paper": paper["id"], "format": "moodle_xml"}, headers=alice)
    assert r.status_code == 201, r.text
    xml = c.get(r.json()["download"], headers=alice).content
    assert b"Edited after the paper." not in xml and b"fixed sphere" in xml

    r = c.post("/v1/exports", json={"bank": "alice-cm", "format": "moodle-xml"}, headers=alice)
    assert r.status_code == 201, r.text
    export = r.json()
    assert export["items"] == 5 and export["download"] == f"/v1/exports/{export['id']}/file"
    xml = c.get(export["download"], headers=alice)
    assert xml.status_code == 200 and xml.content.startswith(b"<?xml")

    assert c.post("/v1/banks", json={"name": "alice-back", "title": "Round trip"},
                  headers=alice).status_code == 201
    r = c.post("/v1/imports", data={"format": "moodle-xml", "bank": "alice-back"},
               files={"file": ("bank.xml", xml.content, "application/xml")}, headers=alice)
    assert r.status_code == 201, r.text
    report = r.json()
    assert report["added"] == 5 and not [p for p in report["problems"]
                                         if p["severity"] == "error"]
    assert c.get(f"/v1/imports/{report['id']}", headers=alice).json() == report
    back = c.get("/v1/items", params={"bank": "alice-back", "q": "edited after"},
                 headers=alice).json()["items"]
    assert len(back) == 1 and back[0]["item"]["type"] == "single_choice"

    # student link: question paper only
    r = c.post(f"/v1/papers/{paper['id']}/share", json={"hours": 2}, headers=alice)
    assert r.status_code == 201, r.text
    link = r.json()["url"]
    assert len(r.json()["token"]) >= 43
    html = c.get(link)
    assert html.status_code == 200 and html.headers["content-type"].startswith("text/html")
    student_pdf = c.get(link, params={"format": "pdf", "set": "B"})
    assert student_pdf.status_code == 200
    pdf_text = "\n".join(p.extract_text() or "" for p in
                         PdfReader(io.BytesIO(student_pdf.content)).pages)
    manifest = c.get(f"/v1/papers/{paper['id']}/files/manifest.json", headers=alice).text
    for text in (html.text, pdf_text):
        assert_student_safe(text, spec, manifest)
    assert "fixed sphere" in html.text  # it is the question paper …
    assert c.get(link.replace(link[-5:], "xxxxx")).status_code == 404  # … at an exact token
    # revoked: the link answers 404 from then on, and revoking it again is a 404 too
    token = link.rsplit("/", 1)[-1]
    assert c.delete(f"/v1/papers/{paper['id']}/share/{token}", headers=alice).status_code == 204
    assert c.get(link).status_code == 404
    assert c.delete(f"/v1/papers/{paper['id']}/share/{token}", headers=alice).status_code == 404


def assert_student_safe(text: str, spec: dict[str, Any], manifest: str) -> None:
    lowered = text.lower()
    for secret in ("FEEDBACK-SECRET-1", "EXPLANATION-SECRET-1", "manifest", "seed",
                   str(spec["seed"]), "answer key", "content_hash"):
        assert secret.lower() not in lowered, secret
    hashes = re.findall(r"[0-9a-f]{64}", manifest)
    assert hashes and not any(h in text for h in hashes)
    without_instructions = lowered
    for line in spec["instructions"]:
        for word in line.lower().replace("*", "").split():
            if "correct" in word:
                without_instructions = without_instructions.replace(word, "", 1)
    assert "correct" not in without_instructions


@pytest.mark.parametrize("who", ["alice", None])
def test_seed_bank_is_public_on_first_start(api: Api, who: str | None) -> None:
    banks = api.client.get("/v1/banks", headers=api.h(who)).json()["banks"]
    seed = next(b for b in banks if b["name"] == "classical-mechanics")
    assert seed["visibility"] == "public" and seed["owner"] == "system" and seed["items"] > 20
    r = api.client.get("/v1/items", params={"topic": "classical-mechanics/lagrange",
                                            "limit": 5}, headers=api.h(who))
    assert r.status_code == 200 and len(r.json()["items"]) == 5
    assert all(i["item"]["topic"].startswith("classical-mechanics/lagrange")
               for i in r.json()["items"])

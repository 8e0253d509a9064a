"""The results API on SQLite and PostgreSQL: scans and responses in, review settled, key
fixes, marks as JSON/CSV, analysis recorded into the bank, and students' own results links —
the owner's only (404 for others), and a student sees nothing of another student."""

from __future__ import annotations

import csv
import io
import json

import cv2
import numpy as np
import pytest

from quizgen.exam.manifest import ExamManifest
from quizgen.exam.responses import CopyResponses, QuestionResponse, ResponseSet
from tests.exam_support import manifest_from_paper, mixed_paper
from tests.integration.conftest import Api


@pytest.fixture(scope="module")
def manifest() -> ExamManifest:
    return manifest_from_paper(mixed_paper(sets=2, seed=3), students=12, paper_id="P-API")


def _paper(api: Api, manifest: ExamManifest, who: str = "alice") -> str:
    owner = api.repo.user_by_name(who)
    assert owner is not None
    doc = api.repo.add_doc("paper", owner.id, "", {
        "title": manifest.title, "sets": [], "questions": len(manifest.copies[0].questions),
        "copies": len(manifest.copies), "manifest": manifest.model_dump(mode="json")})
    return doc.id


def _responses(manifest: ExamManifest, review_copy: str) -> ResponseSet:
    """Everyone answers the first option of choice rows, the key of numeric rows, 1 mark on
    essays; one copy has an ambiguous row for review."""
    copies = []
    for k, c in enumerate(manifest.copies[:-1]):  # the last student is absent
        qs = []
        for q in c.questions:
            if c.copy_id == review_copy and q.number == 1:
                qs.append(QuestionResponse(number=1, status="review", reason="two marks"))
            elif q.kind in ("single", "multiple"):
                qs.append(QuestionResponse(number=q.number, status="read",
                                           labels=(q.options[k % len(q.options)].label,)))
            elif q.kind == "numeric":
                assert q.numeric is not None
                qs.append(QuestionResponse(number=q.number, status="read",
                                           value=q.numeric.value if k % 2 else "1"))
            elif q.kind == "hand":
                qs.append(QuestionResponse(number=q.number, status="read", score=1))
            else:
                qs.append(QuestionResponse(number=q.number, status="blank"))
        copies.append(CopyResponses(copy_id=c.copy_id, student_id=c.student_id,
                                    questions=tuple(qs)))
    return ResponseSet(paper_id=manifest.paper_id, copies=tuple(copies))


def test_results_loop_and_authorization(api: Api, manifest: ExamManifest) -> None:
    pid = _paper(api, manifest)
    rs = _responses(manifest, review_copy=manifest.copies[0].copy_id)
    files = {"files": ("responses.json", rs.model_dump_json().encode(), "application/json")}
    # another instructor never learns the paper exists
    for method, path in (("post", "scans"), ("get", "results"), ("get", "analysis"),
                         ("post", "review"), ("post", "result-links"), ("get", "review")):
        kw = {"files": files} if path == "scans" else {"json": {"items": []}} \
            if path == "review" and method == "post" else {}
        r = getattr(api.client, method)(f"/v1/papers/{pid}/{path}", headers=api.h("vic"), **kw)
        assert r.status_code == 404, (path, r.status_code, r.text)
    assert api.client.get(f"/v1/papers/{pid}/results").status_code == 401
    r = api.client.post(f"/v1/papers/{pid}/scans", headers=api.h("alice"), files=files)
    assert r.status_code == 201, r.text
    review = r.json()["review"]
    first = manifest.copies[0]
    assert {(x["copy"], str(x["question"])) for x in review} == {(first.copy_id, "1")}
    # marks: the copy under review is provisional, the absent one absent
    got = api.client.get(f"/v1/papers/{pid}/results", headers=api.h("alice")).json()
    status = {r["copy_id"]: r["status"] for r in got["results"]}
    assert status[first.copy_id] == "provisional"
    assert status[manifest.copies[-1].copy_id] == "absent"
    # settle the review row: the first option
    label = first.questions[0].options[0].label
    r = api.client.post(f"/v1/papers/{pid}/review", headers=api.h("alice"),
                        json={"items": [{"copy": first.copy_id, "question": 1, "answer": label}]})
    assert r.status_code == 200, r.text
    assert r.json() == {"settled": 1, "review": []}
    bad = api.client.post(f"/v1/papers/{pid}/review", headers=api.h("alice"),
                          json={"items": [{"copy": first.copy_id, "question": 1, "answer": "Z"}]})
    assert bad.status_code == 422 and "no option Z" in bad.text
    got = api.client.get(f"/v1/papers/{pid}/results", headers=api.h("alice")).json()
    mine = next(r for r in got["results"] if r["copy_id"] == first.copy_id)
    assert mine["status"] == "complete"
    q1 = first.questions[0]
    want = q1.marks * q1.options[0].fraction / 100 if q1.options[0].fraction else -q1.penalty
    assert mine["questions"][0]["marks"] == pytest.approx(want)
    # CSV tables, totals agreeing with the JSON
    r = api.client.get(f"/v1/papers/{pid}/results?format=csv", headers=api.h("alice"))
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/csv")
    rows = list(csv.DictReader(io.StringIO(r.text)))
    assert float(rows[0]["total"]) == pytest.approx(mine["total"])
    r = api.client.get(f"/v1/papers/{pid}/results?format=csv&table=canvas", headers=api.h("alice"))
    assert r.text.splitlines()[0].startswith("Student,ID,SIS User ID,SIS Login ID,Section")
    # a key fix re-marks every copy
    q = next(q for q in first.questions if q.kind == "single" and q.generator is None
             and q.options[0].fraction == 0)
    r = api.client.put(f"/v1/papers/{pid}/key-fixes", headers=api.h("alice"),
                       json={"fixes": [{"item": q.item_id, "key": [q.options[0].option_id]}]})
    assert r.status_code == 200 and r.json()["fixes_applied"] == [q.item_id]
    fixed = api.client.get(f"/v1/papers/{pid}/results", headers=api.h("alice")).json()
    after = next(r for r in fixed["results"] if r["copy_id"] == first.copy_id)
    assert after["total"] == pytest.approx(mine["total"] + q.marks + q.penalty)
    # analysis, and recording it makes the items' statistics
    r = api.client.get(f"/v1/papers/{pid}/analysis", headers=api.h("alice"))
    assert r.status_code == 200 and r.json()["students"] == len(manifest.copies) - 1
    r = api.client.post(f"/v1/papers/{pid}/analysis", headers=api.h("alice"))
    assert r.status_code == 201 and r.json()["administration"].startswith("adm-")
    item = next(q for q in first.questions if q.bank and q.kind == "single")
    r = api.client.get(f"/v1/items/{item.bank}:{item.item_id}", headers=api.h("alice"))
    assert r.json()["statistics"][0]["paper_id"] == "P-API"


def test_student_links_show_one_student_and_no_keys(api: Api, manifest: ExamManifest) -> None:
    pid = _paper(api, manifest)
    rs = _responses(manifest, review_copy="none")
    api.client.post(f"/v1/papers/{pid}/scans", headers=api.h("alice"),
                    files={"files": ("r.json", rs.model_dump_json().encode(), "text/plain")})
    r = api.client.post(f"/v1/papers/{pid}/result-links", headers=api.h("alice"), json={})
    assert r.status_code == 201, r.text
    links = r.json()["links"]
    assert len(links) == len(manifest.copies) - 1 and len({x["token"] for x in links}) == len(links)
    one = links[1]
    view = api.client.get(one["url"])  # no API key: the student's own link
    assert view.status_code == 200 and view.headers["cache-control"] == "private, no-store"
    body = view.json()
    copy = manifest.copy_by_id(one["copy_id"])
    assert body["student_id"] == copy.student_id and body["name"] == copy.student_name
    text = view.text
    for other in manifest.copies:
        if other.copy_id != copy.copy_id:
            assert other.student_id not in text and other.student_name not in text
    for secret in ("fraction", "option_id", "seed", "penalty", "misconception", "answer_text",
                   "solution", "lower", "upper", '"key"', "variant"):
        assert secret not in text, secret
    assert body["feedback"] is None
    assert api.client.get(one["url"] + "?format=pdf").status_code == 404
    assert api.client.get("/v1/public/results/" + "x" * 43).status_code == 404
    # the paper link route does not serve a results token, nor the reverse
    assert api.client.get(f"/v1/public/papers/{one['token']}").status_code == 404
    # with feedback allowed: the student's own PDF, nobody else's name in it
    from pypdf import PdfReader

    r = api.client.post(f"/v1/papers/{pid}/result-links", headers=api.h("alice"),
                        json={"copies": [copy.copy_id], "feedback": True, "show_key": False})
    link = r.json()["links"][0]
    pdf = api.client.get(link["url"] + "?format=pdf")
    assert pdf.status_code == 200 and pdf.content[:5] == b"%PDF-"
    text = "".join(p.extract_text() for p in PdfReader(io.BytesIO(pdf.content)).pages)
    assert copy.student_name in text and "Key" not in text
    assert all(o.student_name not in text for o in manifest.copies
               if o.copy_id != copy.copy_id and o.student_name != copy.student_name
               and not (o.student_name or "").startswith(copy.student_name or "-"))
    # a set-lettered paper (no copies) cannot be scanned
    spec = api.client.get("/v1/papers/example", headers=api.h("alice")).json()
    made = api.client.post("/v1/papers", headers=api.h("alice"), json=spec)
    assert made.status_code == 201, made.text
    r = api.client.get(f"/v1/papers/{made.json()['id']}/results", headers=api.h("alice"))
    assert r.status_code == 422 and "roster or copies" in r.text


def test_scanned_images_go_through_the_scanner(api: Api) -> None:
    from quizgen.sheets.layout import layout_copy
    from tests.scan_sim import fill_page
    from tests.sheet_fixtures import sample_manifest

    m = sample_manifest(2)
    pid = _paper(api, m)
    c = m.copies[0]
    sheet = fill_page(layout_copy(m.paper_id, m.title, c), 1, 150, np.random.default_rng(4),
                      unclear_rate=0.2)
    png = cv2.imencode(".png", sheet.image)[1].tobytes()
    r = api.client.post(f"/v1/papers/{pid}/scans", headers=api.h("alice"),
                        files=[("files", ("sheet-1.png", png, "image/png"))])
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["copies"] == 1 and body["uploads"][0]["kind"] == "scans"
    assert body["uploads"][0]["pages_read"] == 1
    got = api.client.get(f"/v1/papers/{pid}/results", headers=api.h("alice")).json()
    status = {x["copy_id"]: x["status"] for x in got["results"]}
    assert status[c.copy_id] in ("complete", "provisional") and status[m.copies[1].copy_id] == \
        "absent"
    # every review row with an image serves it; nobody else sees it
    with_crop = [x for x in body["review"] if x.get("crop")]
    assert with_crop
    for x in with_crop:
        img = api.client.get(f"/v1/papers/{pid}/review/{x['crop']}", headers=api.h("alice"))
        assert img.status_code == 200 and img.content[:8] == b"\x89PNG\r\n\x1a\n"
        assert api.client.get(f"/v1/papers/{pid}/review/{x['crop']}",
                              headers=api.h("vic")).status_code == 404
    assert api.client.get(f"/v1/papers/{pid}/review/crops/none.png",
                          headers=api.h("alice")).status_code == 404
    bad = api.client.post(f"/v1/papers/{pid}/scans", headers=api.h("alice"),
                          files=[("files", ("notes.txt", b"hello", "text/plain"))])
    assert bad.status_code == 422
    assert json.loads(bad.text)["status"] == 422


def test_a_paper_built_with_an_inline_roster_is_marked(api: Api) -> None:
    """The whole loop through the API: build for a class, upload responses, read marks."""
    c, alice = api.client, api.h("alice")
    spec = c.get("/v1/papers/example", headers=alice).json()
    spec.update(sets=1, roster=[{"id": "R-1", "name": "Rosa Parks"},
                                {"id": "R-2", "name": "Ravi Shankar"}])
    made = c.post("/v1/papers", json=spec, headers=alice)
    assert made.status_code == 201, made.text
    paper = made.json()
    manifest = ExamManifest.model_validate(paper["manifest"])
    copies = []
    for c_ in manifest.copies:  # R-1 answers every key, R-2 the first option everywhere
        qs = []
        for q in c_.questions:
            best = max(q.options, key=lambda o: o.fraction) if c_.student_id == "R-1" \
                else q.options[0]
            qs.append(QuestionResponse(number=q.number, status="read", labels=(best.label,)))
        copies.append(CopyResponses(copy_id=c_.copy_id, questions=tuple(qs)))
    rs = ResponseSet(paper_id=manifest.paper_id, copies=tuple(copies))
    r = c.post(f"/v1/papers/{paper['id']}/scans", headers=alice,
               files={"files": ("responses.json", rs.model_dump_json().encode(), "text/plain")})
    assert r.status_code == 201, r.text
    got = c.get(f"/v1/papers/{paper['id']}/results", headers=alice).json()
    totals = {x["student_id"]: x["total"] for x in got["results"]}
    assert totals["R-1"] == pytest.approx(sum(q.marks for q in manifest.copies[0].questions))
    want = sum(q.marks if q.options[0].fraction == 100 else -q.penalty
               for q in manifest.copies[1].questions)
    assert totals["R-2"] == pytest.approx(want)

"""Scan marking as a job (``POST /v1/papers/{id}/scans``): on the embedded pool (SQLite and
PostgreSQL) and on real ``quizgen worker`` processes over Redis. The job's report, responses
and review list are checked against ``scan_batch`` run directly on the same files; unreadable
pages are settled through ``POST /v1/papers/{id}/review`` without rescanning."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest

from quizgen.exam.manifest import CopyQuestion, ExamManifest
from quizgen.sheets.layout import PAGE_H, SheetLayout, layout_copy
from tests.integration.test_jobs import JobsApi, _stop_workers, jobs_api  # noqa: F401
from tests.scan_sim import degrade, fill_page, jpeg
from tests.sheet_fixtures import sample_manifest

COMBOS = [("embedded", "sqlite"), ("embedded", "postgresql"), ("redis", "postgresql")]


@pytest.fixture(params=COMBOS, ids=[f"{r}-{d}" for r, d in COMBOS])
def sapi(request: pytest.FixtureRequest, tmp_path: Path,
         tmp_path_factory: pytest.TempPathFactory) -> Iterator[JobsApi]:
    yield from jobs_api(request, tmp_path, tmp_path_factory, max_body_bytes=16 * 1024 * 1024)


def without_qr(img: np.ndarray, layout: SheetLayout, dpi: int) -> np.ndarray:
    """The page with its QR code painted over (a torn corner, a coffee stain)."""
    qr = layout.pages[0].qr
    s = dpi / 72.0
    x0, x1 = int((qr.x - 4) * s), int((qr.x + qr.size + 4) * s)
    y0, y1 = int((PAGE_H - qr.y - qr.size - 4) * s), int((PAGE_H - qr.y + 4) * s)
    out = img.copy()
    out[max(0, y0):y1, max(0, x0):x1] = 250
    return out


def answer_for(q: CopyQuestion) -> str:
    """Some valid answer for the question, as the instructor would write it."""
    if q.kind in ("single", "multiple"):
        return q.options[-1].label
    if q.kind == "numeric":
        return "1.5"
    if q.kind == "matching":
        return ",".join(r.labels[0] for r in q.matching)
    return "0"


CLEAN: dict[str, bytes] = {}  # the page that lost its QR code, as printed (with its QR code)


@pytest.fixture(scope="module")
def uploads(tmp_path_factory: pytest.TempPathFactory
            ) -> tuple[ExamManifest, list[tuple[str, bytes]]]:
    """Two copies' filled sheets (one degraded like a phone photo), a page whose QR code is
    gone, and an image with no sheet on it."""
    m = sample_manifest(3)
    rng = np.random.default_rng(31)
    files = []
    for k, c in enumerate(m.copies[:2]):
        lay = layout_copy(m.paper_id, m.title, c)
        sheet = fill_page(lay, 1, 150, rng)
        img, _ = degrade(sheet.image, rng, phone=(k == 1), colour=(k == 1))
        files.append((f"{c.copy_id}.jpg", jpeg(img, 80)))
    lay = layout_copy(m.paper_id, m.title, m.copies[2])
    filled = fill_page(lay, 1, 150, rng).image
    CLEAN["lost-qr.png"] = cv2.imencode(".png", filled)[1].tobytes()
    lost = without_qr(filled, lay, 150)
    files.append(("lost-qr.png", cv2.imencode(".png", lost)[1].tobytes()))
    files.append(("blank.png", cv2.imencode(".png", np.full((700, 500), 245, np.uint8))[1]
                  .tobytes()))
    return m, files


def _paper(api: JobsApi, manifest: ExamManifest, who: str = "alice") -> str:
    owner = api.repo.user_by_name(who)
    assert owner is not None
    return api.repo.add_doc("paper", owner.id, "", {
        "title": manifest.title, "sets": [], "questions": len(manifest.copies[0].questions),
        "copies": len(manifest.copies), "manifest": manifest.model_dump(mode="json")}).id


def _direct(manifest: ExamManifest, files: list[tuple[str, bytes]], root: Path,
            monkeypatch: pytest.MonkeyPatch) -> tuple[dict[str, Any], Any, Any]:
    """``scan_batch`` on the same files, named as the job names them."""
    from quizgen.scan.batch import scan_batch

    (root / "in").mkdir(parents=True)
    (root / "manifest.json").write_text(manifest.model_dump_json(), encoding="utf-8")
    names = []
    for k, (name, data) in enumerate(files):
        names.append(Path(f"{k:04d}-{name}"))
        (root / "in" / names[-1]).write_bytes(data)
    monkeypatch.chdir(root / "in")
    report = scan_batch(names, root / "manifest.json", root / "out")
    summary = report.summary()
    summary.pop("out")
    return (summary, json.loads((root / "out" / "responses.json").read_text()),
            json.loads((root / "out" / "review.json").read_text()))


def test_scans_are_a_job_whose_report_is_a_direct_scan(
        sapi: JobsApi, uploads: tuple[ExamManifest, list[tuple[str, bytes]]],
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    manifest, files = uploads
    c, alice = sapi.client, sapi.h("alice")
    pid = _paper(sapi, manifest)
    multipart = [("files", (name, data, "application/octet-stream")) for name, data in files]
    # another instructor never learns the paper exists; no job is made for them
    r = c.post(f"/v1/papers/{pid}/scans", headers={**sapi.h("vic"), "Prefer": "respond-async"},
               files=multipart)
    assert r.status_code == 404, r.text
    r = c.post(f"/v1/papers/{pid}/scans", headers={**alice, "Prefer": "respond-async"},
               files=multipart)
    assert r.status_code == 202, r.text
    body = r.json()
    assert set(body) >= {"id", "kind", "state", "progress", "links"}
    assert body["kind"] == "scan" and body["state"] in ("queued", "running", "succeeded")
    assert r.headers["Location"] == f"/v1/jobs/{body['id']}"
    assert body["progress"]["total"] == len(files)  # one chunk per scan file
    assert c.get(f"/v1/jobs/{body['id']}", headers=sapi.h("vic")).status_code == 404
    done = sapi.until_finished("alice", body["id"])
    assert done["state"] == "succeeded", (done, sapi.workers.tail() if sapi.workers else "")
    assert done["links"]["review"] == f"/v1/papers/{pid}/review"
    job_files = {k.removeprefix("file:"): json.loads(c.get(v, headers=alice).content)
                 for k, v in done["links"].items()
                 if k.startswith("file:") and k.endswith(".json")}
    summary, responses, review = _direct(manifest, files, tmp_path / "direct", monkeypatch)
    got = dict(job_files["report.json"])
    got.pop("out")
    assert got == summary
    assert job_files["responses.json"] == responses
    assert job_files["review.json"] == review
    assert summary["pages_read"] == 2 and len(summary["unreadable"]) == 1
    assert summary["not_sheets"] == ["0003-blank.png:1"]
    # the sitting has the scanned copies, the review list every row of the direct scan
    r = c.get(f"/v1/papers/{pid}/review", headers=alice)
    open_rows = r.json()["review"]
    want = {(x["copy"], x["question"], x["source"]) for x in review["items"]}
    assert want <= {(x["copy"], x["question"], x.get("source", "")) for x in open_rows}
    got_results = c.get(f"/v1/papers/{pid}/results", headers=alice).json()
    status = {x["copy_id"]: x["status"] for x in got_results["results"]}
    assert status[manifest.copies[0].copy_id] != "absent"
    assert status[manifest.copies[2].copy_id] == "absent"
    # waited for (no preference): answered as before the job, with the same report
    r = c.post(f"/v1/papers/{pid}/scans", headers=alice, files=multipart[:1])
    assert r.status_code == 201, r.text
    again = r.json()
    assert again["paper_id"] == pid and again["uploads"][0]["kind"] == "scans"
    assert again["uploads"][0]["pages_read"] == 1 and again["copies"] == 2
    kinds = [j["kind"] for j in c.get("/v1/jobs", headers=alice).json()["jobs"]]
    assert kinds == ["scan", "scan"]


EMBEDDED = [c for c in COMBOS if c[0] == "embedded"]


# the review route runs no job: the embedded cases cover it on both databases
@pytest.mark.parametrize("sapi", EMBEDDED, ids=[f"{r}-{d}" for r, d in EMBEDDED], indirect=True)
def test_an_unreadable_page_is_settled_through_the_review_route(
        sapi: JobsApi, uploads: tuple[ExamManifest, list[tuple[str, bytes]]],
        tmp_path: Path) -> None:
    manifest, files = uploads
    c, alice = sapi.client, sapi.h("alice")
    pid = _paper(sapi, manifest)
    r = c.post(f"/v1/papers/{pid}/scans", headers=alice,
               files=[("files", ("lost-qr.png", files[2][1], "image/png"))])
    assert r.status_code == 201, r.text
    rows = r.json()["review"]
    page_rows = [x for x in rows if not x["question"]]
    assert [x["source"] for x in page_rows] == ["0000-lost-qr.png:1"], rows
    lost = manifest.copies[2]
    r = c.post(f"/v1/papers/{pid}/review", headers=alice, json={"items": [
        {"copy": lost.copy_id, "source": page_rows[0]["source"], "answer": "page 9"}]})
    assert r.status_code == 422 and "not page 9" in r.text
    # placed on its copy: read again from the upload kept in the file store
    r = c.post(f"/v1/papers/{pid}/review", headers=alice, json={"items": [
        {"copy": lost.copy_id, "source": page_rows[0]["source"], "answer": "page 1"}]})
    assert r.status_code == 200, r.text
    after = r.json()
    assert after["settled"] == 1
    assert not [x for x in after["review"] if not x["question"]]
    # what is left to review is what a scan of the page with its QR code leaves
    from quizgen.scan.batch import scan_batch

    (tmp_path / "clean.png").write_bytes(CLEAN["lost-qr.png"])
    (tmp_path / "manifest.json").write_text(manifest.model_dump_json(), encoding="utf-8")
    scan_batch([tmp_path / "clean.png"], tmp_path / "manifest.json", tmp_path / "out")
    direct = json.loads((tmp_path / "out" / "responses.json").read_text())
    want = next(x for x in direct["copies"] if x["copy_id"] == lost.copy_id)
    lay = layout_copy(manifest.paper_id, manifest.title, lost)
    on_page = {q.number for q in lost.questions if {p for p, _ in lay.blocks_of(q.number)}
               == {1}}
    listed = {int(x["question"]) for x in after["review"] if x["copy"] == lost.copy_id}
    assert listed & on_page == {q["number"] for q in want["questions"]
                                if q["status"] == "review"}
    results = c.get(f"/v1/papers/{pid}/results", headers=alice).json()
    mine = next(x for x in results["results"] if x["copy_id"] == lost.copy_id)
    direct_by_number = {q["number"]: q for q in want["questions"]}
    for got in mine["questions"]:
        q = direct_by_number[got["number"]]
        if got["number"] in on_page and q["status"] in ("read", "blank"):
            assert got["status"] != "pending", got
    read_back = sum(1 for n in on_page if direct_by_number[n]["status"] in ("read", "blank"))
    assert read_back > 5
    # the whole copy's answers in one row
    answers = "; ".join(f"{q.number}={answer_for(q)}" for q in lost.questions)
    r = c.post(f"/v1/papers/{pid}/review", headers=alice, json={"items": [
        {"copy": lost.copy_id, "question": "*", "answer": answers}]})
    assert r.status_code == 200, r.text
    assert r.json()["settled"] == len(lost.questions)
    assert [x for x in r.json()["review"] if x["copy"] == lost.copy_id] == []
    results = c.get(f"/v1/papers/{pid}/results", headers=alice).json()
    mine = next(x for x in results["results"] if x["copy_id"] == lost.copy_id)
    assert mine["status"] == "complete"
    for q, got in zip(lost.questions, mine["questions"], strict=True):
        if q.kind == "single":
            opt = q.options[-1]
            want = q.marks * opt.fraction / 100 if opt.fraction else -q.penalty
            assert got["marks"] == pytest.approx(want), q.number
    # a malformed many-answers row names its fault
    r = c.post(f"/v1/papers/{pid}/review", headers=alice, json={"items": [
        {"copy": lost.copy_id, "question": "*", "answer": "1 B"}]})
    assert r.status_code == 422 and "QUESTION=ANSWER" in r.text
    assert c.post(f"/v1/papers/{pid}/review", headers=sapi.h("vic"), json={"items": [
        {"copy": lost.copy_id, "question": "*", "answer": answers}]}).status_code == 404

"""``quizgen scan`` end to end on simulated scans: files in, responses and review list out."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from typer.testing import CliRunner

from quizgen.cli import app
from quizgen.exam.manifest import ExamManifest
from quizgen.sheets.layout import SheetLayout, layout_copy
from tests.scan_sim import Sheet, degrade, fill_page, jpeg
from tests.sheet_fixtures import sample_copy, sample_manifest


def run(*args: str) -> tuple[int, str, str]:
    r = CliRunner().invoke(app, list(args))
    return r.exit_code, r.stdout, r.stderr


def _expected_single(sheet: Sheet, key: str, labels: list[str]) -> str | None:
    """What a single-answer row must read as: its one filled letter, '' for blank, None when a
    person must look (an unclear mark or two fills)."""
    t = sheet.truth[key]
    if "unclear" in t or t.count("filled") > 1:
        return None
    return labels[t.index("filled")] if "filled" in t else ""


@pytest.fixture(scope="module")
def scans(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, ExamManifest, dict]:
    root = tmp_path_factory.mktemp("scan")
    m = sample_manifest(3)
    long_copy = sample_copy(9, n_questions=70, copy_id="long")
    layout_long = layout_copy(m.paper_id, m.title, long_copy)
    assert len(layout_long.pages) >= 2
    m = m.model_copy(update={"copies": (*m.copies, long_copy.model_copy(
        update={"sheet_pages": len(layout_long.pages)}))})
    (root / "manifest.json").write_text(m.model_dump_json(indent=1), encoding="utf-8")
    rng = np.random.default_rng(11)
    sheets: dict[str, tuple[SheetLayout, Sheet]] = {}
    files = []
    for k, c in enumerate(m.copies[:3]):
        lay = layout_copy(m.paper_id, m.title, c)
        sh = fill_page(lay, 1, 150, rng)
        img, _ = degrade(sh.image, rng, upside_down=(k == 1), colour=(k == 2), phone=(k == 2))
        path = root / f"{c.copy_id}.jpg"
        path.write_bytes(jpeg(img, 75))
        files.append(path)
        sheets[c.copy_id] = (lay, sh)
    # the long copy: page 1 only (page 2 missing), as a one-page PDF of a scan
    sh = fill_page(layout_long, 1, 150, rng)
    img, _ = degrade(sh.image, rng)
    from PIL import Image

    pdf = root / "long.pdf"
    Image.fromarray(img).save(pdf, "PDF", resolution=150)
    files.append(pdf)
    sheets["long"] = (layout_long, sh)
    # a duplicate of the first scan, a page of another paper, an image with no sheet
    (root / "again.jpg").write_bytes(files[0].read_bytes())
    other = layout_copy("another-paper", "Other", m.copies[0])
    (root / "other.png").write_bytes(cv2.imencode(".png", fill_page(other, 1, 150, rng)
                                                  .image)[1].tobytes())
    (root / "blank.png").write_bytes(cv2.imencode(".png", np.full((800, 600), 250,
                                                                  np.uint8))[1].tobytes())
    torn = fill_page(layout_copy(m.paper_id, m.title, m.copies[1]), 1, 150, rng).image
    (root / "torn.png").write_bytes(cv2.imencode(".png", torn[: torn.shape[0] // 2])[1]
                                    .tobytes())
    files += [root / "again.jpg", root / "other.png", root / "blank.png", root / "torn.png"]
    return root, m, {"files": files, "sheets": sheets}


def test_scan_reports_every_page_and_reads_the_marks(scans: tuple[Path, ExamManifest, dict]
                                                     ) -> None:
    root, manifest, data = scans
    out = root / "results"
    code, stdout, stderr = run("scan", *map(str, data["files"]), "--paper",
                               str(root / "manifest.json"), "--out", str(out), "--json")
    assert code == 0, stderr
    report = json.loads(stdout)
    assert report["pages"] == 8 and report["pages_read"] == 4
    assert [d["source"].endswith("again.jpg:1") and not d["differs"]
            for d in report["duplicates"]] == [True]
    assert [o["paper"] for o in report["other_paper"]] == ["another-paper"]
    assert [u["source"].endswith("torn.png:1") for u in report["unreadable"]] == [True]
    assert [s.endswith("blank.png:1") for s in report["not_sheets"]] == [True]
    assert {"copy": "long", "page": 2} in report["missing_pages"]
    assert "torn.png:1: error:" in stderr and "other.png:1: error:" in stderr

    responses = json.loads((out / "responses.json").read_text())
    review = list(csv.DictReader((out / "review.csv").open(encoding="utf-8")))
    flagged = {(r["copy"], r["question"]) for r in review}
    by_copy = {c["copy_id"]: c for c in responses["copies"]}
    assert set(by_copy) == {c.copy_id for c in manifest.copies}
    checked = 0
    for copy in manifest.copies:
        lay, sh = data["sheets"][copy.copy_id]
        got = {q["number"]: q for q in by_copy[copy.copy_id]["questions"]}
        for q in copy.questions:
            placed = lay.blocks_of(q.number)
            if any(p != 1 for p, _ in placed):
                assert got[q.number]["status"] == "missing"
                continue
            if q.kind != "single":
                continue
            row = placed[0][1].rows[0]
            want = _expected_single(sh, row.key, [b.label for b in row.bubbles])
            if want is None:
                assert got[q.number]["status"] == "review"
                assert (copy.copy_id, str(q.number)) in flagged
            else:
                assert got[q.number]["labels"] == ([want] if want else [])
                checked += 1
    assert checked > 30
    for r in review:
        assert (out / r["crop"]).is_file(), r
    assert [r["source"] for r in review if not r["question"]] == [report["unreadable"][0][
        "source"]]
    assert by_copy["c0000"]["student_id"] == "S1000"


def test_review_answers_settle_rows_without_rescanning(scans: tuple[Path, ExamManifest, dict]
                                                       ) -> None:
    root, manifest, data = scans
    out = root / "results2"
    assert run("scan", *map(str, data["files"][:3]), "--paper", str(root / "manifest.json"),
               "--out", str(out))[0] == 0
    rows = json.loads((out / "review.json").read_text())["items"]
    assert rows
    for r in rows:
        r["answer"] = "1234" if r["question"] == "roll" else "blank"
    settled = root / "settled.json"
    settled.write_text(json.dumps({"items": rows}))
    code, stdout, stderr = run("scan", "--paper", str(root / "manifest.json"), "--out",
                               str(out), "--review", str(settled), "--json")
    assert code == 0, stderr
    report = json.loads(stdout)
    assert report["pages_scanned"] == 0 and report["review"] == 0
    assert report["settled"] == len(rows)
    responses = json.loads((out / "responses.json").read_text())
    statuses = [q["status"] for c in responses["copies"] for q in c["questions"]]
    assert statuses.count("settled") == sum(1 for r in rows if r["question"] != "roll")
    assert "review" not in statuses
    # a wrong answer in the review file is reported at its line, nothing is written
    bad = root / "bad.csv"
    bad.write_text("copy,question,answer\nc0000,1,ZZZ\n")
    code, _, stderr = run("scan", "--paper", str(root / "manifest.json"), "--out", str(out),
                          "--review", str(bad))
    assert code != 0
    assert f"{bad}:2:" in stderr


def test_scan_needs_an_exam_manifest(tmp_path: Path) -> None:
    (tmp_path / "m.json").write_text('{"format": "something-else"}')
    code, _, stderr = run("scan", "--paper", str(tmp_path / "m.json"), "--out",
                          str(tmp_path / "r"))
    assert code == 1 and "not an exam manifest" in stderr and "Traceback" not in stderr


def test_unreadable_pages_are_placed_or_settled_from_the_review_file(tmp_path: Path) -> None:
    """A page whose QR code is gone is placed on its copy by the review file and read again;
    a torn page placed the same way lists its questions for review; a copy with no readable
    page at all is settled in one row — no rescanning."""
    from tests.integration.test_scan_jobs import answer_for, without_qr

    m = sample_manifest(3)
    manifest = tmp_path / "manifest.json"
    manifest.write_text(m.model_dump_json(), encoding="utf-8")
    rng = np.random.default_rng(5)
    lay0 = layout_copy(m.paper_id, m.title, m.copies[0])
    sheet = fill_page(lay0, 1, 150, rng)
    (tmp_path / "clean.png").write_bytes(cv2.imencode(".png", sheet.image)[1].tobytes())
    (tmp_path / "noqr.png").write_bytes(
        cv2.imencode(".png", without_qr(sheet.image, lay0, 150))[1].tobytes())
    torn = fill_page(layout_copy(m.paper_id, m.title, m.copies[1]), 1, 150, rng).image
    (tmp_path / "torn.png").write_bytes(cv2.imencode(".png", torn[: torn.shape[0] // 2])[1]
                                        .tobytes())
    out, ref = tmp_path / "out", tmp_path / "ref"
    scans = [str(tmp_path / "noqr.png"), str(tmp_path / "torn.png")]
    code, stdout, stderr = run("scan", *scans, "--paper", str(manifest), "--out", str(out),
                               "--json")
    assert code == 0, stderr
    assert sorted(u["source"] for u in json.loads(stdout)["unreadable"]) == sorted(
        f"{s}:1" for s in scans)
    rows = list(csv.DictReader((out / "review.csv").open(encoding="utf-8")))
    page_rows = {r["source"]: r for r in rows if not r["question"]}
    assert set(page_rows) == {f"{s}:1" for s in scans}
    # the instructor says whose pages they are, and answers the unscanned copy by hand
    page_rows[f"{scans[0]}:1"].update(copy="c0000", answer="page 1")
    page_rows[f"{scans[1]}:1"].update(copy="c0001", answer="page 1")
    absent = m.copies[2]
    by_hand = "; ".join(f"{q.number}={answer_for(q)}" for q in absent.questions)
    table = [*page_rows.values(), {"copy": absent.copy_id, "question": "*", "answer": by_hand}]
    review = tmp_path / "review.csv"

    def rescan_with(rows: list[dict[str, str]]) -> tuple[int, str, str]:
        with review.open("w", newline="", encoding="utf-8") as fh:
            w = csv.DictWriter(fh, fieldnames=["copy", "question", "source", "answer"],
                               extrasaction="ignore")
            w.writeheader()
            w.writerows(rows)
        return run("scan", "--paper", str(manifest), "--out", str(out), "--review", str(review),
                   "--json")

    code, stdout, stderr = rescan_with(table)
    assert code == 0, stderr
    report = json.loads(stdout)
    assert report["unreadable"] == [] and report["absent_copies"] == []
    got = {c["copy_id"]: c for c in json.loads((out / "responses.json").read_text())["copies"]}
    # the page without its QR code reads exactly as the same sheet scanned whole
    assert run("scan", str(tmp_path / "clean.png"), "--paper", str(manifest), "--out",
               str(ref))[0] == 0
    want = {c["copy_id"]: c for c in json.loads((ref / "responses.json").read_text())["copies"]}
    assert got["c0000"]["questions"] == want["c0000"]["questions"]
    # the torn page: its questions wait for the instructor, none is guessed
    lay1 = layout_copy(m.paper_id, m.title, m.copies[1])
    on_page = {q.number for q in m.copies[1].questions
               if {p for p, _ in lay1.blocks_of(q.number)} == {1}}
    torn_q = {q["number"]: q for q in got["c0001"]["questions"]}
    assert on_page and all(torn_q[n]["status"] == "review" for n in on_page)
    assert "could not be read" in torn_q[min(on_page)]["reason"]
    listed = {int(r["question"]) for r in csv.DictReader((out / "review.csv").open())
              if r["copy"] == "c0001"}
    assert on_page <= listed
    # the unscanned copy: every answer settled as written
    assert [q["status"] for q in got[absent.copy_id]["questions"]] == [
        "settled"] * len(absent.questions)
    first = absent.questions[0]
    if first.kind in ("single", "multiple"):
        assert got[absent.copy_id]["questions"][0]["labels"] == [first.options[-1].label]
    # and the torn copy settled in one row too: nothing left to review
    both = [*table, {"copy": "c0001", "question": "*", "answer": "; ".join(
        f"{q.number}={answer_for(q)}" for q in m.copies[1].questions if q.number in on_page)}]
    code, stdout, stderr = rescan_with(both)
    assert code == 0, stderr
    assert [r for r in csv.DictReader((out / "review.csv").open()) if r["copy"] == "c0001"
            and int(r["question"] or 0) in on_page] == []
    # a page placed on a sheet page the copy does not have is refused at its line
    bad = tmp_path / "bad.csv"
    bad.write_text(f"copy,question,source,answer\nc0000,,{scans[0]}:1,page 7\n")
    code, _, stderr = run("scan", "--paper", str(manifest), "--out", str(out), "--review",
                          str(bad))
    assert code != 0 and f"{bad}:2:" in stderr and "not page 7" in stderr

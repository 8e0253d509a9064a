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

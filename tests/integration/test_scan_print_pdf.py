"""The sheets in a real ``print.pdf`` (the shipped class-list spec, built by ``paper build``)
are found, filled, scanned and read back against the built manifest."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from quizgen.cli import app
from quizgen.exam.manifest import ExamManifest
from quizgen.scan.page import copy_layouts, read_page
from quizgen.scan.sources import pages
from tests.scan_sim import degrade, draw_mark, jpeg
from tests.support import REPO

SPEC = REPO / "banks" / "classical-mechanics" / "papers" / "class-individual.yaml"


def run(*args: str) -> tuple[int, str, str]:
    r = CliRunner().invoke(app, list(args))
    return r.exit_code, r.stdout, r.stderr


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("class")
    code, _, err = run("paper", "build", str(SPEC), "--out", str(out))
    assert code == 0, err
    return out


def test_sheets_in_print_pdf_are_read_back(built: Path, tmp_path: Path) -> None:
    manifest = ExamManifest.model_validate_json((built / "manifest.json").read_text())
    copies = {c.copy_id: c for c in manifest.copies}
    layout_of = copy_layouts(manifest.paper_id, manifest.title, copies)
    rng = np.random.default_rng(5)
    truth: dict[str, dict[int, str]] = {}
    scans: list[str] = []
    found = 0
    for page in pages(built / "print.pdf", dpi=150):
        assert page.image is not None
        read = read_page(page.source, page.image, manifest.paper_id, layout_of)
        if read.status == "not-a-sheet":
            continue
        assert read.status == "ok", read.reason
        found += 1
        assert read.copy_id is not None and read.page is not None
        layout = layout_of(read.copy_id)
        assert layout is not None
        assert len(layout.pages) == copies[read.copy_id].sheet_pages
        # the blank sheet reads as blank everywhere
        assert all(s == "empty" for row in read.states.values() for s in row)
        img = page.image.copy()
        picks = truth.setdefault(read.copy_id, {})
        for blk in layout.pages[read.page - 1].blocks:
            if blk.kind != "single":
                continue
            b = blk.rows[0].bubbles[int(rng.integers(len(blk.rows[0].bubbles)))]
            draw_mark(img, rng, b, 150, "fill", 0.85)
            picks[blk.number or 0] = b.value
        noisy, _ = degrade(img, rng, upside_down=found % 2 == 0)
        path = tmp_path / f"sheet-{found}.jpg"
        path.write_bytes(jpeg(noisy, 70))
        scans.append(str(path))
    assert found == sum(c.sheet_pages for c in manifest.copies) == len(manifest.copies)
    out = tmp_path / "results"
    code, stdout, err = run("scan", *scans, str(built / "print.pdf"), "--paper",
                            str(built / "manifest.json"), "--out", str(out), "--json")
    assert code == 0, err
    report = json.loads(stdout)
    # print.pdf's own sheet pages are duplicates of the filled scans (and differ from them)
    assert len(report["duplicates"]) == found and all(d["differs"] for d in report["duplicates"])
    assert report["not_sheets"] and not report["unreadable"]
    responses = json.loads((out / "responses.json").read_text())
    checked = 0
    for c in responses["copies"]:
        for q in c["questions"]:
            want = truth[c["copy_id"]].get(q["number"])
            if want is None:
                continue
            # the disagreeing blank duplicate sends the question to review, never a guess
            assert q["status"] == "review" or q["labels"] == [want]
            checked += 1
    assert checked >= 6 * len(manifest.copies)
    # scanned without the blank originals, every pick is read
    out2 = tmp_path / "results2"
    assert run("scan", *scans, "--paper", str(built / "manifest.json"), "--out", str(out2))[0] \
        == 0
    responses = json.loads((out2 / "responses.json").read_text())
    for c in responses["copies"]:
        for q in c["questions"]:
            if q["number"] in truth[c["copy_id"]]:
                assert q["status"] == "read" and q["labels"] == [truth[c["copy_id"]][q["number"]]]

"""A fixed set of real-looking scans, kept as files: what the reader makes of them is pinned.

``truth.json`` holds every bubble's state as the simulator drew it (filled, empty, unclear);
``responses.json`` and ``review.json`` are what ``quizgen scan`` wrote when the files were made,
checked against the truth then and now. Regenerate (new images, new truth) with
``QUIZGEN_UPDATE_GOLDENS=1 python -m pytest tests/golden/scans`` and review the diff.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from quizgen.cli import app

HERE = Path(__file__).parent
SCANS = ("straight-grey-150dpi.jpg", "phone-upside-down-colour.jpg", "anonymous-200dpi.jpg")


def _make() -> None:
    from tests.scan_sim import degrade, fill_page, jpeg
    from tests.sheet_fixtures import sample_manifest

    from quizgen.sheets.layout import layout_copy

    manifest = sample_manifest(3)
    (HERE / "manifest.json").write_text(manifest.model_dump_json(indent=1) + "\n")
    rng = np.random.default_rng(314)
    truth = {}
    settings = [(150, False, False, False, 50), (150, True, True, True, 40),
                (200, False, False, False, 40)]
    for name, copy, (dpi, upside, colour, phone, quality) in zip(SCANS, manifest.copies,
                                                                settings, strict=True):
        lay = layout_copy(manifest.paper_id, manifest.title, copy)
        sheet = fill_page(lay, 1, dpi, rng)
        img, _ = degrade(sheet.image, rng, upside_down=upside, colour=colour, phone=phone)
        (HERE / name).write_bytes(jpeg(img, quality))
        truth[name] = {"copy": copy.copy_id, "states": sheet.truth}
    (HERE / "truth.json").write_text(json.dumps(truth, indent=1) + "\n")


def _scan(out: Path) -> dict:
    r = CliRunner().invoke(app, ["scan", *(str(HERE / s) for s in SCANS), "--paper",
                                 str(HERE / "manifest.json"), "--out", str(out), "--json"])
    assert r.exit_code == 0, r.stderr
    return json.loads(r.stdout)


def test_golden_scans(tmp_path: Path) -> None:
    update = os.environ.get("QUIZGEN_UPDATE_GOLDENS") == "1"
    if update:
        _make()
    report = _scan(tmp_path)
    assert report["pages_read"] == len(SCANS) and not report["unreadable"]
    # every bubble as drawn (from the per-page cache the scan wrote)
    truth = json.loads((HERE / "truth.json").read_text())
    cache = json.loads((tmp_path / "cache" / "pages.json").read_text())
    for entry in cache["files"].values():
        page = entry["pages"][0]
        want = truth[Path(entry["name"]).name]
        assert page["copy_id"] == want["copy"]
        assert page["states"] == want["states"], entry["name"]
    responses = json.loads((tmp_path / "responses.json").read_text())
    review = json.loads((tmp_path / "review.json").read_text())
    for item in review["items"]:
        item["source"] = Path(item["source"].rsplit(":", 1)[0]).name
    for c in responses["copies"]:
        c["sources"] = [Path(s.rsplit(":", 1)[0]).name for s in c["sources"]]
    if update:
        (HERE / "responses.json").write_text(json.dumps(responses, indent=1) + "\n")
        (HERE / "review.json").write_text(json.dumps(review, indent=1) + "\n")
    assert responses == json.loads((HERE / "responses.json").read_text())
    assert review == json.loads((HERE / "review.json").read_text())

"""`quizgen import` writes imported media beside the items file and reads export folders."""

from __future__ import annotations

from pathlib import Path

import yaml
from typer.testing import CliRunner

from quizgen.cli import app
from tests.support import SHARED, require

CORPUS = SHARED / "corpus"


def test_media_are_written_beside_the_items_file(tmp_path: Path) -> None:
    src = CORPUS / "moodle-xml" / "multichoice-base64-media.xml"
    require(src.is_file(), f"corpus file missing: {src}")
    out = tmp_path / "bank" / "items" / "imported.yaml"
    result = CliRunner().invoke(app, ["import", "moodle-xml", str(src), "-o", str(out)])
    assert result.exit_code == 0, result.output
    data = yaml.safe_load(out.read_text(encoding="utf-8"))
    paths = [a["path"] for item in data["items"] for a in item.get("assets", [])]
    assert paths, "the corpus question carries embedded images"
    for rel in paths:
        assert (out.parent / rel).is_file() and (out.parent / rel).stat().st_size > 0


def test_a_canvas_export_folder_imports(tmp_path: Path) -> None:
    folder = CORPUS / "qti12" / "canvas-export-package"
    require(folder.is_dir(), f"corpus folder missing: {folder}")
    out = tmp_path / "items.yaml"
    result = CliRunner().invoke(app, ["import", "canvas-qti", str(folder), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert yaml.safe_load(out.read_text(encoding="utf-8"))["items"]


def test_a_folder_for_a_single_file_format_is_a_clear_error(tmp_path: Path) -> None:
    result = CliRunner().invoke(app, ["import", "gift", str(tmp_path)])
    assert result.exit_code != 0
    assert "Traceback" not in result.output

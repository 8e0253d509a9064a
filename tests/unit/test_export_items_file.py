"""An items file written by ``quizgen import -o`` exports as it is, with no bank folder around it."""

from __future__ import annotations

import zipfile
from pathlib import Path

from typer.testing import CliRunner

from quizgen.cli import app

runner = CliRunner()

QUIZ = """1. What is 2 + 2?
a) 3
*b) 4
c) 5

2. Which are even?
[*] 2
[ ] 3
[*] 4
"""


def test_import_to_a_file_then_export_that_file(tmp_path: Path) -> None:
    quiz = tmp_path / "quiz.txt"
    quiz.write_text(QUIZ, encoding="utf-8")
    items = tmp_path / "quiz.yaml"
    res = runner.invoke(app, ["import", "text", str(quiz), "-o", str(items)])
    assert res.exit_code == 0, res.output
    out = tmp_path / "quiz.zip"
    res = runner.invoke(app, ["export", "canvas-qti", "--bank", str(items), "-o", str(out)])
    assert res.exit_code == 0, res.output
    with zipfile.ZipFile(out) as zf:
        xml = "".join(zf.read(n).decode() for n in zf.namelist() if n.endswith(".xml"))
    assert "What is 2 + 2?" in xml and "Which are even?" in xml


def test_a_missing_items_file_is_a_clear_error(tmp_path: Path) -> None:
    res = runner.invoke(app, ["export", "gift", "--bank", str(tmp_path / "nope.yaml"),
                              "-o", str(tmp_path / "x.gift")])
    assert res.exit_code != 0
    assert "no bank named" in res.output
    assert not (tmp_path / "x.gift").exists()

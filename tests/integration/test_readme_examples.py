"""The README's CLI tour runs as written (each line exits 0 and --json lines print one document)."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from tests.support import REPO


def _tour_lines() -> list[str]:
    text = (REPO / "README.md").read_text(encoding="utf-8")
    section = text.split("## A tour of the CLI", 1)[1]
    block = re.search(r"```sh\n(.*?)```", section, re.S)
    assert block, "the CLI tour block is missing from README.md"
    lines = []
    for raw in block.group(1).splitlines():
        line = raw.split("  #", 1)[0].strip()
        if line:
            lines.append(line)
    return lines


def test_readme_tour_has_the_main_commands() -> None:
    joined = "\n".join(_tour_lines())
    for cmd in ("bank list", "import text", "generate ", "paper build", "export ", "formats"):
        assert f"quizgen {cmd}" in joined


@pytest.mark.slow
def test_readme_cli_tour_runs(tmp_path: Path) -> None:
    quizgen = shutil.which("quizgen")
    assert quizgen, "the quizgen console script is not installed"
    (tmp_path / "banks").symlink_to(REPO / "banks")
    env = {**os.environ, "QUIZGEN_DATA_DIR": str(tmp_path / "data")}
    for line in _tour_lines():
        proc = subprocess.run(
            ["bash", "-c", line], cwd=tmp_path, env=env, capture_output=True, text=True,
            timeout=600, check=False,
        )
        assert proc.returncode == 0, f"{line!r} exited {proc.returncode}:\n{proc.stderr[-2000:]}"
        assert "Traceback" not in proc.stderr, line
        if "--json" in line and ">" not in line:
            json.loads(proc.stdout)  # exactly one JSON document
    assert (tmp_path / "exam" / "paper-A.pdf").is_file()
    assert (tmp_path / "mechanics.xml").stat().st_size > 0

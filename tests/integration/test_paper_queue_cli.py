"""``quizgen paper build --queue``: the class built as a job (here on the embedded runner,
with no broker configured), its progress read from the job, and the same files as the
build without it."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

SPEC = Path(__file__).resolve().parents[2] / "banks/classical-mechanics/papers/class-individual.yaml"
CLI = [sys.executable, "-c", "from quizgen.cli import main; main()"]


def _quizgen(tmp_path: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("QUIZGEN_BROKER_URL", "QUIZGEN_DATABASE_URL", "QUIZGEN_FILE_STORE")}
    env["QUIZGEN_DATA_DIR"] = str(tmp_path / "data")
    return subprocess.run([*CLI, *args], env=env, capture_output=True, text=True, timeout=600,
                          check=False)


def _digests(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest()
            for p in folder.iterdir() if p.is_file()}


def test_a_queued_build_writes_the_files_of_a_build_here(tmp_path: Path) -> None:
    here = _quizgen(tmp_path, "paper", "build", str(SPEC), "--out", str(tmp_path / "here"))
    assert here.returncode == 0, here.stderr
    queued = _quizgen(tmp_path, "paper", "build", str(SPEC), "--out", str(tmp_path / "queued"),
                      "--queue")
    assert queued.returncode == 0, queued.stderr
    assert "on the embedded runner" in queued.stderr and "Traceback" not in queued.stderr
    assert "wrote 3 files" in queued.stderr
    got = _digests(tmp_path / "queued")
    assert sorted(got) == ["manifest.json", "print.pdf", "students.csv"]
    assert got == _digests(tmp_path / "here")


def test_a_reprint_is_not_queued_and_says_why(tmp_path: Path) -> None:
    r = _quizgen(tmp_path, "paper", "build", str(SPEC), "--out", str(tmp_path / "o"), "--queue",
                 "--student", "PHY23004")
    assert r.returncode != 0
    assert "without --queue" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "o" / "print.pdf").exists()

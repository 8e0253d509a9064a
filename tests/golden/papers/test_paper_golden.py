"""Golden text of one small paper (set A text layer, keys.csv).

The goldens change only on purpose: after a deliberate change to assembly or layout, run
``QUIZGEN_UPDATE_GOLDENS=1 python -m pytest tests/golden/papers`` and review the diff.
"""

from __future__ import annotations

import io
import os
from pathlib import Path

import pytest
from pypdf import PdfReader
from tests.golden.papers.paper_fixtures import (
    BANK,
    ITEMS,
    FakeGenerator,
    FakeRegistry,
    small_spec_data,
)

from quizgen.papers.build import build_paper
from quizgen.papers.spec import PaperSpec

HERE = Path(__file__).resolve().parent


def check_golden(name: str, actual: str) -> None:
    path = HERE / name
    if os.environ.get("QUIZGEN_UPDATE_GOLDENS") == "1":
        path.write_text(actual, encoding="utf-8")
    assert path.is_file(), f"golden {path} missing: run with QUIZGEN_UPDATE_GOLDENS=1"
    assert actual == path.read_text(encoding="utf-8"), f"{name} differs from its golden"


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("golden-paper")
    spec = PaperSpec.model_validate(small_spec_data())
    build_paper(spec, out, candidates={BANK: ITEMS}, generators=FakeRegistry(FakeGenerator()),
                html=False)
    return out


def _text(pdf: Path) -> str:
    pages = PdfReader(io.BytesIO(pdf.read_bytes())).pages
    lines = []
    for n, page in enumerate(pages, 1):
        lines.append(f"=== page {n} ===")
        lines.extend(line.rstrip() for line in (page.extract_text() or "").splitlines())
    return "\n".join(lines) + "\n"


def test_paper_text_matches_golden(built: Path) -> None:
    check_golden("small-paper-A.txt", _text(built / "paper-A.pdf"))


def test_keys_match_golden(built: Path) -> None:
    check_golden("small-paper-keys.csv", (built / "keys.csv").read_text(encoding="utf-8"))

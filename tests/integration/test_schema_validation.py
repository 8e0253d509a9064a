"""Every QTI package quizgen writes passes ``shared/schemas/validate.py`` (run as a program).

Items, assessments and manifests must be ``OK``; only Canvas's ``assessment_meta.xml`` (no
bundled schema) may be ``SKIP``. Content: the shared fixture items plus the shipped bank and
one variant of every generator and form, so real math, feedback and figures go through.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from quizgen.domain.items import Item
from tests.fixtures.export_items import ALL_ITEMS, export_bytes
from tests.qti_support import VALIDATE_PY, need_validator, v2_integrity

FORMATS = ["qti12", "canvas-qti", "qti21", "qti30"]
_LINE = re.compile(r"^(?P<name>.+?): (?P<status>OK|INVALID|SKIP)\b")


def content() -> list[Item]:
    from quizgen.bank.files import load_bank, shipped_banks
    from quizgen.generators.registry import generate_variants, list_generators

    items: list[Item] = list(ALL_ITEMS)
    for folder in shipped_banks():
        items.extend(load_bank(folder).items)
    for gen in list_generators():
        for form in gen.forms:
            items.extend(generate_variants(gen.id, 7, 1, form))
    seen: set[str] = set()
    return [i for i in items if not (i.id in seen or seen.add(i.id))]  # type: ignore[func-returns-value]


@pytest.fixture(scope="module")
def items() -> list[Item]:
    return content()


@pytest.mark.parametrize("fmt", FORMATS)
def test_validator_accepts_package(fmt: str, items: list[Item], tmp_path: Path) -> None:
    need_validator()
    data, _ = export_bytes(fmt, items)
    path = tmp_path / f"export-{fmt}.zip"
    path.write_bytes(data)
    proc = subprocess.run([sys.executable, str(VALIDATE_PY), str(path)], capture_output=True,
                          text=True, timeout=300, check=False)
    lines = [m for m in (_LINE.match(x) for x in proc.stdout.splitlines()) if m]
    assert lines, proc.stdout + proc.stderr
    bad = [m.group(0) for m in lines if m.group("status") == "INVALID" or (
        m.group("status") == "SKIP" and not m.group("name").endswith("assessment_meta.xml"))]
    assert not bad, proc.stdout[:3000]
    assert proc.returncode == 0
    ok = sum(m.group("status") == "OK" for m in lines)
    if fmt in ("qti21", "qti30"):
        assert ok == len(items) + 2  # every item + the test + the manifest
        assert v2_integrity(data) == []
    else:
        assert ok == 2  # the assessment + the manifest

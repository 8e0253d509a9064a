"""Adapter from the API to the papers package: database items in, rendered files out.

``build_paper`` is given the candidate items read from the database (so no bank folder is
read), and its assembled paper tells exactly which bank items were used, to pin their versions.
The question papers ``paper-X.pdf`` / ``paper-X.html`` are the papers package's student view
(no key, no correct flags, no feedback); student links serve only those.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from quizgen.domain.items import Item
from quizgen.papers.spec import PaperSpec


@dataclass
class BuiltPaper:
    files: dict[str, bytes] = field(default_factory=dict)
    manifest: dict[str, Any] = field(default_factory=dict)
    used: list[tuple[str, str]] = field(default_factory=list)  # (bank, item id)


def build(spec: PaperSpec, candidates: Mapping[str, Sequence[Item]], out_dir: Path,
          statistics: Mapping[str, Any] | None = None) -> BuiltPaper:
    from quizgen.papers.build import build_paper

    result = build_paper(spec, out_dir, answer_sheet=True, candidates=dict(candidates),
                         statistics=statistics)
    files = {Path(p).name: Path(p).read_bytes() for p in result.files}
    used: dict[tuple[str, str], None] = {}
    for pset in result.paper.sets:
        for q in pset.questions:
            bank = spec.sections[q.section].bank
            if bank is not None:
                used[(bank, q.source.id)] = None
    return BuiltPaper(files=files, manifest=dict(result.manifest), used=list(used))

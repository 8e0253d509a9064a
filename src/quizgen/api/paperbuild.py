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
    if spec.individual:
        return build_individual(spec, candidates, out_dir, statistics)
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


def build_individual(spec: PaperSpec, candidates: Mapping[str, Sequence[Item]],
                     out_dir: Path, statistics: Mapping[str, Any] | None = None) -> BuiltPaper:
    """One paper per student of the spec's inline roster (or per anonymous copy):
    ``print.pdf`` (``sheets.pdf``), ``students.csv`` and the exam manifest."""
    import json

    from quizgen.errors import ValidationError
    from quizgen.papers.individual import build_individual as build_copies_and_join

    if isinstance(spec.roster, str):
        raise ValidationError("the API takes the roster inline: 'roster' as a list of "
                              "{id, name, extra} (a file path is for the command line)")
    result = build_copies_and_join(spec, out_dir, candidates=dict(candidates), workers=1,
                                   statistics=statistics)
    files = {p.name: p.read_bytes() for p in result.files}
    manifest = json.loads(files["manifest.json"])
    used: dict[tuple[str, str], None] = {}
    for copy in manifest["copies"]:
        for q in copy["questions"]:
            if q.get("bank"):
                used[(q["bank"], q["item_id"])] = None
    return BuiltPaper(files=files, manifest=manifest, used=list(used))

"""The I/O edge of papers: resolve banks, assemble, and write every output file.

``build_paper(spec, out_dir)`` writes, for sets A, B, …::

    paper-A.pdf …   question papers (student view)      key-A.pdf …   answer keys
    paper-A.html …  self-contained HTML previews        keys.csv      every set's keys
    solutions.pdf   worked solutions                    manifest.json enough to rebuild exactly
    answer-sheet.pdf (with ``answer_sheet=True``)

Nothing here is random or time-dependent, so a rebuild gives identical files.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from quizgen.assemble import (
    GeneratorSource,
    Paper,
    PaperSet,
    Question,
    assemble,
    generator_seed,
)
from quizgen.csv_cells import csv_text
from quizgen.domain import Item, canonical_json, item_content_hash, item_to_json_dict
from quizgen.errors import BankError
from quizgen.papers.spec import PaperSpec

MANIFEST_SCHEMA = "quizgen-paper-manifest/1"
Progress = Callable[[str], None]


@dataclass
class PaperBuildResult:
    paper: Paper
    files: list[Path] = field(default_factory=list)
    manifest: dict[str, Any] = field(default_factory=dict)
    cache: dict[str, float] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)


def resolve_candidates(
    spec: PaperSpec, roots: Iterable[str | Path] = ()
) -> tuple[dict[str, list[Item]], dict[str, Path]]:
    """Load every bank the spec names from bank folders: ``roots`` first, then the shipped
    banks (the CLI adds the database: :mod:`quizgen.bank.catalog`): bank name → items, and
    item id → bank folder."""
    from quizgen.bank.catalog import BankCatalog
    from quizgen.bank.files import load_bank

    catalog = BankCatalog(None, paths=roots, folder_names=True)
    candidates: dict[str, list[Item]] = {}
    folders: dict[str, Path] = {}
    for sec in spec.sections:
        if sec.bank is None or sec.bank in candidates:
            continue
        folder = catalog.find(sec.bank).folder
        assert folder is not None  # no database here: every bank is a folder
        bank = _load_bank_cached(folder, load_bank)
        candidates[sec.bank] = list(bank.items)
        if bank.path is None:
            raise BankError(f"bank {sec.bank!r} has no folder")
        for item in bank.items:
            folders.setdefault(item.id, bank.path)
    return candidates, folders


_BANKS: dict[Path, tuple[tuple[tuple[str, int], ...], Any]] = {}


def _load_bank_cached(folder: Path, loader: Callable[[Path], Any]) -> Any:
    """A loaded bank, reused while none of its files changed (size + mtime of every file)."""
    folder = folder.resolve()
    stamp = tuple(
        sorted((str(p), p.stat().st_mtime_ns ^ p.stat().st_size) for p in folder.rglob("*.y*ml"))
    )
    hit = _BANKS.get(folder)
    if hit is not None and hit[0] == stamp:
        return hit[1]
    bank = loader(folder)
    _BANKS[folder] = (stamp, bank)
    return bank


def planned_files(spec: PaperSpec, *, answer_sheet: bool = False, html: bool = True) -> list[str]:
    """Names of the files a build writes, in the order it writes them (for progress bars)."""
    names: list[str] = []
    for letter in spec.set_letters:
        names.append(f"paper-{letter}.pdf")
        if html:
            names.append(f"paper-{letter}.html")
        names.append(f"key-{letter}.pdf")
    names.append("solutions.pdf")
    if answer_sheet:
        names.append("answer-sheet.pdf")
    names += ["keys.csv", "manifest.json"]
    return names


def _question_record(spec: PaperSpec, q: Question, bank_of: Mapping[str, str]) -> dict[str, Any]:
    src = q.source
    rec: dict[str, Any] = {
        "number": q.number,
        "section": q.section,
        "item_id": src.id,
        "version_hash": item_content_hash(src),
        "marks": q.marks,
        "negative_marks": q.negative_marks,
        "key": q.key,
        "key_value": q.key_value,
    }
    if src.variant is not None:
        v = src.variant
        rec["variant"] = {
            "generator": v.generator,
            "version": v.version,
            "seed": v.seed,
            "index": v.index,
            "form": v.form,
            "variant_id": v.variant_id,
            "params": dict(v.params),
        }
    elif src.id in bank_of:
        rec["bank"] = bank_of[src.id]
    if q.permutation:
        rec["permutation"] = list(q.permutation)
    if q.match_order:
        rec["match_order"] = list(q.match_order)
    rec["item"] = manifest_item(q.portable)  # exports resolve option references per format
    return rec


def manifest_item(item: Item) -> dict[str, Any]:
    """``item_to_json_dict`` with the figure in full: ``exclude_defaults`` would drop the
    figure elements' ``kind`` discriminators and make the JSON unparseable."""
    data = item_to_json_dict(item)
    if item.figure is not None:
        data["figure"] = item.figure.model_dump(mode="json")
    return data


def build_manifest(paper: Paper, bank_of: Mapping[str, str] | None = None) -> dict[str, Any]:
    """Per set, every question's identity (item id + version hash, or variant), marks and key."""
    from quizgen import __version__

    spec = paper.spec
    bank_of = bank_of or {}
    spec_data = spec.model_dump(mode="json")
    sets = []
    for s_index, pset in enumerate(paper.sets):
        sets.append({
            "letter": pset.letter,
            "total_marks": pset.total_marks,
            "question_count": len(pset.questions),
            "letter_counts": dict(sorted(pset.letter_counts().items())),
            "generator_seeds": {
                str(k): generator_seed(spec, k, s_index)
                for k, sec in enumerate(spec.sections) if sec.generator
            },
            "questions": [_question_record(spec, q, bank_of) for q in pset.questions],
        })
    return {
        "schema": MANIFEST_SCHEMA,
        "quizgen_version": __version__,
        "spec_hash": hashlib.sha256(canonical_json(spec_data).encode()).hexdigest(),
        "spec": spec_data,
        "sets": sets,
    }


def keys_csv(paper: Paper) -> str:
    """``set,question,key,answer,marks,negative_marks`` — one row per question per set."""
    from quizgen.render.texplain import markup_to_unicode

    rows: list[list[object]] = [["set", "question", "key", "answer", "marks", "negative_marks"]]
    for pset in paper.sets:
        for q in pset.questions:
            rows.append([pset.letter, q.number, q.key, markup_to_unicode(q.key_value),
                         f"{q.marks:g}", f"{q.negative_marks:g}"])
    return csv_text(rows)


def _write(path: Path, data: bytes | str, files: list[Path], progress: Progress | None) -> None:
    path.write_bytes(data if isinstance(data, bytes) else data.encode("utf-8"))
    files.append(path)
    if progress is not None:
        progress(path.name)


def render_set_files(paper: Paper, pset: PaperSet, roots: Mapping[str, Path] | None,
                     html: bool = True) -> dict[str, bytes]:
    """The per-set files of one set, as bytes (used by parallel batch builds)."""
    from quizgen.render import pdf
    from quizgen.render.html import build_student_html

    out = {f"paper-{pset.letter}.pdf": pdf.question_paper_pdf(paper, pset.letter, roots=roots)}
    if html:
        out[f"paper-{pset.letter}.html"] = build_student_html(paper, pset.letter).encode("utf-8")
    out[f"key-{pset.letter}.pdf"] = pdf.key_pdf(paper, pset.letter)
    return out


def paper_formulas(paper: Paper) -> list[str]:
    """Every formula the paper's documents typeset (for pre-warming the formula cache)."""
    from quizgen import markup
    from quizgen.render.mathtext import display_style, split_lines

    texts: list[str] = list(paper.spec.instructions)
    texts += [s.instructions for s in paper.spec.sections]
    for pset in paper.sets:
        for q in pset.questions:
            it = q.item
            texts += [it.stem, it.explanation, it.general_feedback, q.key_value]
            texts += [o.text for o in getattr(it, "options", None) or []]
            if it.figure is not None:
                texts.append(it.figure.caption)
                texts += [el.text for el in it.figure.elements if el.kind == "label"]
    out: list[str] = []
    for text in texts:
        if text and "$" in text:
            for block in markup.parse(text):
                if isinstance(block, markup.MathBlock):  # laid out in display style
                    out.extend(display_style(line) for line in split_lines(block.tex))
            for tex in markup.math_sources(text):
                out.extend(split_lines(tex) or [])
    return out


def build_paper(
    spec: PaperSpec,
    out_dir: Path,
    *,
    answer_sheet: bool = False,
    progress: Progress | None = None,
    candidates: Mapping[str, Sequence[Item]] | None = None,
    bank_roots: Iterable[str | Path] = (),
    html: bool = True,
    generators: GeneratorSource | None = None,
    asset_roots: Mapping[str, Path] | None = None,
    statistics: Mapping[str, Any] | None = None,
) -> PaperBuildResult:
    """Assemble ``spec`` and write all its files into ``out_dir`` (created if missing).

    ``candidates`` (bank name → items) replaces the look-up of the spec's banks; then
    ``asset_roots`` (item id → bank folder) says where the items' image files are."""
    from quizgen.papers.variant_cache import default_generators
    from quizgen.render import pdf
    from quizgen.render.formula_cache import default_cache, prewarm

    t_start = time.perf_counter()

    folders: dict[str, Path] = dict(asset_roots or {})
    if candidates is None:
        candidates, folders = resolve_candidates(spec, bank_roots)
    bank_of = {it.id: name for name, items in candidates.items() for it in items}
    t_load = time.perf_counter()
    cached = default_generators() if generators is None else None
    paper = assemble(spec, candidates, generators=generators or cached, statistics=statistics)
    if cached is not None:
        cached.flush()
    t_assemble = time.perf_counter()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []
    cache = default_cache()
    before = cache.stats.as_dict()
    prewarm(paper_formulas(paper))  # a cold cache is filled on every core at once
    for pset in paper.sets:
        for name, data in render_set_files(paper, pset, folders, html).items():
            _write(out_dir / name, data, files, progress)
    _write(out_dir / "solutions.pdf", pdf.solutions_pdf(paper), files, progress)
    if answer_sheet:
        _write(out_dir / "answer-sheet.pdf", pdf.answer_sheet_pdf(paper), files, progress)
    _write(out_dir / "keys.csv", keys_csv(paper), files, progress)
    manifest = build_manifest(paper, bank_of)
    manifest["files"] = [p.name for p in files] + ["manifest.json"]
    _write(out_dir / "manifest.json",
           json.dumps(manifest, ensure_ascii=False, indent=2, sort_keys=False) + "\n", files,
           progress)
    cache.flush()
    after = cache.stats.as_dict()
    delta = {k: after[k] - before[k] for k in ("memory_hits", "disk_hits", "misses")}
    looked = sum(delta.values())
    delta["hit_rate"] = round((delta["memory_hits"] + delta["disk_hits"]) / looked, 4) if looked else 0.0
    t_end = time.perf_counter()
    timings = {"load_s": round(t_load - t_start, 4), "assemble_s": round(t_assemble - t_load, 4),
               "render_s": round(t_end - t_assemble, 4), "total_s": round(t_end - t_start, 4)}
    return PaperBuildResult(paper=paper, files=files, manifest=manifest, cache=delta,
                            timings=timings)


def _build_job(job: tuple[PaperSpec, str, bool]) -> list[str]:
    spec, out, answer_sheet = job
    return [str(p) for p in build_paper(spec, Path(out), answer_sheet=answer_sheet).files]


def build_many(
    jobs: Sequence[tuple[PaperSpec, Path]],
    *,
    answer_sheet: bool = False,
    workers: int | None = None,
) -> list[list[Path]]:
    """Build many papers (e.g. one per class or per seed) on every core; files per job.

    Each worker process keeps its own memory caches and shares the on-disk formula and
    variant caches, so a batch warms up once per worker, not once per paper.
    """
    import os
    from concurrent.futures import ProcessPoolExecutor

    n = workers if workers is not None else min(os.cpu_count() or 1, len(jobs) or 1)
    payload = [(spec, str(out), answer_sheet) for spec, out in jobs]
    if n <= 1 or len(jobs) <= 1:
        return [[Path(p) for p in _build_job(j)] for j in payload]
    with ProcessPoolExecutor(max_workers=n) as pool:
        return [[Path(p) for p in files] for files in pool.map(_build_job, payload)]

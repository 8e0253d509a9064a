"""Individual papers: one copy per student (a roster) or per anonymous candidate (copies).

Two steps, so that a long build can be cut into chunks and spread over workers:

* :func:`build_copies` builds the files of some copies — ``<copy id>.paper.pdf``,
  ``<copy id>.sheet.pdf`` and ``<copy id>.json`` (the copy's manifest record) — into a parts
  folder. A copy's files depend only on the spec and the copy, never on which other copies
  are built with it, in which order, or in which process.
* :func:`join_copies` joins the parts of every copy, in roster order, into ``print.pdf``
  (each student's paper padded to an even page count for duplex printing, then their answer
  sheet, or every sheet in ``sheets.pdf`` with ``answer_sheets: separate``),
  ``students.csv`` and ``manifest.json``, streaming: one copy's files are in memory at a
  time.

So the chunks of a distributed build joined together give the same bytes as
:func:`build_individual`, which does both in one call (on every core). Parts may lie in
several folders (one per chunk); the first folder holding a copy's files is used. Every
chunk must be given the same spec, candidate items and (for sections that select by measured
facility) the same ``statistics`` as the others.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from quizgen.assemble import GeneratorSource, Paper, SharedSections, assemble_copy, select_shared
from quizgen.csv_cells import csv_text
from quizgen.db import fastjson
from quizgen.domain import Item
from quizgen.errors import AssemblyError, RenderError
from quizgen.exam.copies import CopyPlan, exam_copy, paper_id, plan_copies
from quizgen.exam.manifest import MANIFEST_FORMAT, ExamCopy
from quizgen.papers.parts import FolderParts, NamedParts, PartSource
from quizgen.papers.spec import PaperSpec

Progress = Callable[[str], None]
PARTS_DIR = ".parts"
OUTPUT_FILES = ("print.pdf", "sheets.pdf", "students.csv", "manifest.json")
RELEASE_EVERY = 25  # copies a process builds between emptying its layout caches
VARIANT_MEMORY = 1_000  # generated variants it keeps in memory


@dataclass
class IndividualBuildResult:
    files: list[Path] = field(default_factory=list)
    copies: int = 0
    pages: int = 0
    sheet_pages: int = 0
    used: list[tuple[str, str]] = field(default_factory=list)  # (bank, item id), first use order


@dataclass
class _Context:
    """What every copy of one paper shares: its spec, the shared questions, the banks."""

    spec: PaperSpec
    plans: dict[str, CopyPlan]
    shared: SharedSections
    generators: GeneratorSource | None
    bank_of: dict[str, str]
    asset_roots: Mapping[str, Path] | None
    pid: str
    built: int = 0


def _context(spec: PaperSpec, candidates: Mapping[str, Sequence[Item]] | None,
             bank_roots: Iterable[str | Path], generators: GeneratorSource | None,
             asset_roots: Mapping[str, Path] | None,
             statistics: Mapping[str, Any] | None = None,
             plans: Sequence[CopyPlan] | None = None) -> _Context:
    from quizgen.papers.build import resolve_candidates
    from quizgen.papers.variant_cache import default_generators

    if not spec.individual:
        raise AssemblyError("the spec names no roster and no number of copies")
    folders: dict[str, Path] = dict(asset_roots or {})
    if candidates is None:
        candidates, folders = resolve_candidates(spec, bank_roots)
    gens = generators if generators is not None else default_generators()
    shared = select_shared(spec, candidates, generators=gens, statistics=statistics)
    plans = plan_copies(spec) if plans is None else plans
    return _Context(spec=spec, plans={p.copy_id: p for p in plans}, shared=shared,
                    generators=gens, pid=paper_id(spec), asset_roots=folders,
                    bank_of={it.id: name for name, items in candidates.items() for it in items})


def part_names(copy_id: str) -> tuple[str, str, str]:
    """The parts a copy is built into: paper PDF, answer sheet PDF, and its manifest record
    as the line the class's ``manifest.json`` holds (:func:`manifest_line`)."""
    return f"{copy_id}.paper.pdf", f"{copy_id}.sheet.pdf", f"{copy_id}.line.json"


def _old_record_name(copy_id: str) -> str:
    """The record part of a copy built before records were kept as manifest lines (a job's
    chunk run by an older worker): read, checked and written out as a line by the join."""
    return f"{copy_id}.json"


def manifest_line(record: ExamCopy) -> str:
    """A copy's record as one line of the class's manifest: compact JSON (a class's manifest
    stays a few MB, and diffs read per copy). The build writes it, the join copies it."""
    return json.dumps(record.model_dump(mode="json"), ensure_ascii=False,
                      separators=(",", ":"))


PartSink = Callable[[str, bytes], None]


def _build_one(ctx: _Context, copy_id: str, parts: Path, sink: PartSink | None = None) -> None:
    from quizgen.render import pdf
    from quizgen.render.caches import release_layout_caches
    from quizgen.render.pdf_join import page_count
    from quizgen.sheets.layout import layout_copy
    from quizgen.sheets.pdf import sheets_pdf

    plan = ctx.plans.get(copy_id)
    if plan is None:
        raise AssemblyError(f"the paper has no copy {copy_id!r}")
    spec, pset = assemble_copy(ctx.spec, ctx.shared, plan.seed, plan.copy_id,
                               generators=ctx.generators)
    paper = Paper(spec=spec, sets=(pset,), sections=tuple(spec.sections))
    heading = pdf.CopyHeading(copy_id=plan.copy_id, paper_id=ctx.pid,
                              student_id=plan.student_id, student_name=plan.student_name)
    paper_pdf = pdf.question_paper_pdf(paper, pset.letter, roots=ctx.asset_roots, copy=heading)
    record = exam_copy(plan, pset, ctx.bank_of, paper_pages=page_count(paper_pdf))
    # the scannable sheet is laid out from the manifest record itself, as the scanner reads it
    layout = layout_copy(ctx.pid, spec.title, record)
    record = record.model_copy(update={"sheet_pages": len(layout.pages)})
    sheet_pdf = sheets_pdf([layout], title=f"Answer sheet \u2014 {spec.title}")
    # memory stays flat however large the class: new numbers on every paper make new
    # formulas, texts and variants, which are written to the disk caches instead of kept
    ctx.built += 1
    if ctx.built % RELEASE_EVERY == 0:
        release_layout_caches()
    trim = getattr(ctx.generators, "trim", None)
    if callable(trim):
        trim(VARIANT_MEMORY)
    names = part_names(copy_id)
    keep = sink if sink is not None else (lambda name, data: _atomic_write(parts / name, data))
    keep(names[0], paper_pdf)
    keep(names[1], sheet_pdf)
    keep(names[2], manifest_line(record).encode("utf-8"))


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def build_copies(
    spec: PaperSpec,
    copy_ids: Iterable[str],
    parts_dir: Path,
    *,
    candidates: Mapping[str, Sequence[Item]] | None = None,
    bank_roots: Iterable[str | Path] = (),
    generators: GeneratorSource | None = None,
    asset_roots: Mapping[str, Path] | None = None,
    progress: Progress | None = None,
    statistics: Mapping[str, Any] | None = None,
    plans: Sequence[CopyPlan] | None = None,
    sink: PartSink | None = None,
) -> list[str]:
    """Build the parts of the copies ``copy_ids`` (see :func:`copy_ids`) into ``parts_dir``
    (or hand each part's name and bytes to ``sink``); returns the ids built. Idempotent:
    building a copy again rewrites the same bytes.

    ``candidates`` (bank name → items) replaces the look-up of the spec's banks, and then
    ``asset_roots`` (item id → bank folder) says where the items' image files are;
    ``statistics`` serves sections that select by measured facility or flags; ``plans``
    (:func:`quizgen.exam.copies.plan_copies` of ``spec``) saves making them again."""
    ctx = _context(spec, candidates, bank_roots, generators, asset_roots, statistics, plans)
    parts_dir = Path(parts_dir)
    if sink is None:
        parts_dir.mkdir(parents=True, exist_ok=True)
    done: list[str] = []
    for cid in copy_ids:
        _build_one(ctx, cid, parts_dir, sink)
        done.append(cid)
        if progress is not None:
            progress(cid)
    _flush(ctx)
    return done


def _flush(ctx: _Context) -> None:
    flush = getattr(ctx.generators, "flush", None)
    if callable(flush):
        flush()
    from quizgen.render.formula_cache import default_cache

    default_cache().flush()


def copy_ids(spec: PaperSpec) -> list[str]:
    """Every copy id of an individual paper, in print (roster) order: the units to chunk."""
    return [p.copy_id for p in plan_copies(spec)]


def select_copies(spec: PaperSpec, names: Iterable[str]) -> list[str]:
    """Copy ids, in roster order, of the students (ids) or copies (copy ids) named."""
    plans = plan_copies(spec)
    keys = {p.student_id: p.copy_id for p in plans if p.student_id is not None}
    keys.update({p.copy_id: p.copy_id for p in plans})
    wanted: set[str] = set()
    for name in names:
        if name not in keys:
            raise AssemblyError(f"the roster has no student or copy {name!r}")
        wanted.add(keys[name])
    return [p.copy_id for p in plans if p.copy_id in wanted]


Parts = Path | Sequence[Path] | Mapping[str, Path] | PartSource


def part_source(parts: Parts) -> PartSource:
    """The parts as a :class:`~quizgen.papers.parts.PartSource`: a folder, folders, each
    part's path by its name, or a source already."""
    if isinstance(parts, str | Path):
        return FolderParts([Path(parts)])
    if isinstance(parts, Mapping):
        return NamedParts(parts)
    if isinstance(parts, Sequence):
        return FolderParts(parts)
    return parts


def _read(parts: PartSource, name: str) -> bytes:
    data = parts.read_part(name)
    if data is None:
        raise RenderError(f"no part {name} in {parts.describe()}: build that copy first")
    return data


def _record_line(parts: PartSource, copy_id: str, used: dict[tuple[str, str], None]) -> str:
    """The copy's manifest line, and the (bank, item id) of its questions added to ``used``:
    the line as the build wrote it, or one written from an older build's record."""
    name = part_names(copy_id)[2]
    raw = parts.read_part(name)
    if raw is None:  # built by an older worker: its record, checked and written as a line
        old = parts.read_part(_old_record_name(copy_id))
        if old is None:
            raise RenderError(f"no part {name} in {parts.describe()}: build that copy first")
        record = ExamCopy.model_validate_json(old)
        for q in record.questions:
            if q.bank:
                used[(q.bank, q.item_id)] = None
        return manifest_line(record)
    try:
        text = raw.decode("utf-8")
        questions = fastjson.loads(raw)["questions"]
        for q in questions:
            if q.get("bank"):
                used[(q["bank"], q["item_id"])] = None
    except (ValueError, KeyError, TypeError, AttributeError):
        raise RenderError(f"part {name} is not a copy's manifest record: build that copy "
                          "again") from None
    if "\n" in text:
        raise RenderError(f"part {name} is not a copy's manifest line: build that copy again")
    return text


def join_copies(
    spec: PaperSpec,
    parts_dirs: Parts,
    out_dir: Path,
    *,
    only: Iterable[str] | None = None,
    progress: Progress | None = None,
) -> IndividualBuildResult:
    """Join the parts of every copy into ``print.pdf`` (and ``sheets.pdf``), ``students.csv``
    and ``manifest.json`` in ``out_dir``; the same bytes however the copies were chunked.
    ``parts_dirs``: the folders holding the parts, each part's path by its name
    (:func:`part_names`), or a :class:`~quizgen.papers.parts.PartSource`. ``only`` (copy
    ids) joins just those copies, still in roster order: a reprint."""
    from quizgen.render.pdf_join import PdfJoiner

    source = part_source(parts_dirs)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    plans = plan_copies(spec)
    if only is not None:
        wanted = set(only)
        plans = [p for p in plans if p.copy_id in wanted]
    separate = spec.answer_sheets == "separate"
    result = IndividualBuildResult(copies=len(plans))
    extras: list[str] = []
    for p in plans:
        extras += [k for k, _ in p.extra if k not in extras]
    rows: list[list[str]] = []
    used: dict[tuple[str, str], None] = {}
    manifest_tmp = out_dir / "manifest.json.tmp"
    with open(out_dir / "print.pdf.tmp", "wb") as print_f, \
            open(out_dir / "sheets.pdf.tmp", "wb") if separate else _nothing() as sheets_f, \
            open(manifest_tmp, "w", encoding="utf-8", newline="\n") as man_f:
        printer = PdfJoiner(print_f, title=f"{spec.title} — print")
        sheets = PdfJoiner(sheets_f, title=f"{spec.title} — answer sheets") if sheets_f else None
        head = {"format": MANIFEST_FORMAT, "paper_id": paper_id(spec), "title": spec.title,
                "spec_seed": spec.seed, "spec": spec.model_dump(mode="json")}
        text = json.dumps(head, ensure_ascii=False, indent=2)
        man_f.write(text[: text.rstrip().rfind("}")].rstrip() + ',\n  "copies": [')
        for n, plan in enumerate(plans):
            paper_name, sheet_name, _ = part_names(plan.copy_id)
            copy_text = _record_line(source, plan.copy_id, used)
            first = printer.pages + 1
            _add_padded(printer, _read(source, paper_name), spec.duplex)
            target = sheets if sheets is not None else printer
            sheet_first = target.pages + 1
            _add_padded(target, _read(source, sheet_name), spec.duplex)
            row = [plan.student_id or "", plan.student_name or "", plan.copy_id, str(first),
                   str(printer.pages - first + 1)]
            if sheets is not None:
                row += [str(sheet_first), str(sheets.pages - sheet_first + 1)]
            extra = dict(plan.extra)
            rows.append(row + [extra.get(k, "") for k in extras])
            man_f.write(("," if n else "") + "\n    " + copy_text)
            if progress is not None:
                progress(plan.copy_id)
        man_f.write("\n  ]\n}\n")
        result.pages = printer.close()
        result.used = list(used)
        if sheets is not None:
            result.sheet_pages = sheets.close()
    header = ["student_id", "name", "copy_id", "first_page", "pages"]
    if separate:
        header += ["sheet_first_page", "sheet_pages"]
    (out_dir / "students.csv.tmp").write_text(csv_text([header + extras, *rows]),
                                              encoding="utf-8")
    names = ["print.pdf"] + (["sheets.pdf"] if separate else []) + ["students.csv",
                                                                     "manifest.json"]
    for name in names:
        os.replace(out_dir / (name + ".tmp"), out_dir / name)
        result.files.append(out_dir / name)
    if not separate and (out_dir / "sheets.pdf").exists():
        (out_dir / "sheets.pdf").unlink()  # from an earlier build with separate sheets
    return result


class _nothing:  # noqa: N801 - a context manager standing in for an unopened file
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> None:
        return None


def _add_padded(joiner: Any, data: bytes, duplex: bool) -> None:
    added = joiner.add_pdf(data)
    if duplex and added % 2:
        joiner.add_blank_page()


# --- one call: build every copy (on every core) and join --------------------------------------

_WORKER: dict[str, Any] = {}


def _worker_init(spec: PaperSpec, candidates: Mapping[str, Sequence[Item]] | None,
                 roots: list[str], asset_roots: Mapping[str, Path] | None,
                 statistics: Mapping[str, Any] | None = None) -> None:
    _WORKER["ctx"] = _context(spec, candidates, roots, None, asset_roots, statistics)


def _worker_build(job: tuple[list[str], str]) -> list[str]:
    ids, parts = job
    ctx: _Context = _WORKER["ctx"]
    for cid in ids:
        _build_one(ctx, cid, Path(parts))
    _flush(ctx)
    return ids


def build_individual(
    spec: PaperSpec,
    out_dir: Path,
    *,
    candidates: Mapping[str, Sequence[Item]] | None = None,
    bank_roots: Iterable[str | Path] = (),
    generators: GeneratorSource | None = None,
    asset_roots: Mapping[str, Path] | None = None,
    workers: int | None = None,
    chunk_size: int = 8,
    progress: Progress | None = None,
    keep_parts: bool = False,
    statistics: Mapping[str, Any] | None = None,
    only: Iterable[str] | None = None,
) -> IndividualBuildResult:
    """Build every copy and join them into ``out_dir`` (``print.pdf``, ``sheets.pdf`` with
    separate sheets, ``students.csv``, ``manifest.json``). With ``workers`` > 1 the copies
    are built by a process pool, ``chunk_size`` copies per task; the result is the same
    bytes as with one worker. ``progress`` is called once per copy built and once per copy
    joined. ``only`` (student ids or copy ids) builds just those students' papers, page for
    page as the whole class's print.pdf holds them."""
    out_dir = Path(out_dir)
    parts = out_dir / PARTS_DIR
    parts.mkdir(parents=True, exist_ok=True)
    ids = copy_ids(spec)
    if only is not None:
        ids = select_copies(spec, only)
    n = workers if workers is not None else min(os.cpu_count() or 1, 2)
    try:
        if n <= 1 or len(ids) <= chunk_size or generators is not None:
            build_copies(spec, ids, parts, candidates=candidates, bank_roots=bank_roots,
                         generators=generators, asset_roots=asset_roots, progress=progress,
                         statistics=statistics)
        else:
            if candidates is None:
                from quizgen.papers.build import resolve_candidates

                candidates, asset_roots = resolve_candidates(spec, bank_roots)
            jobs = [(ids[k : k + chunk_size], str(parts)) for k in range(0, len(ids), chunk_size)]
            with ProcessPoolExecutor(max_workers=n, initializer=_worker_init,
                                     initargs=(spec, dict(candidates), [], asset_roots,
                                               statistics)) as pool:
                for built in pool.map(_worker_build, jobs):
                    for cid in built:
                        if progress is not None:
                            progress(cid)
        return join_copies(spec, parts, out_dir, progress=progress,
                           only=ids if only is not None else None)
    finally:
        if not keep_parts:
            shutil.rmtree(parts, ignore_errors=True)

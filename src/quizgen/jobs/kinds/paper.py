"""Paper builds as jobs, split into chunks that run on any worker and are joined.

**Individual papers** (a spec with a ``roster`` or ``copies``): one chunk per few students
(``copies_per_chunk``), each building its students' parts with
``quizgen.papers.individual.build_copies``; the join streams every part, in roster order,
into ``print.pdf`` (``sheets.pdf``), ``students.csv`` and the exam manifest with
``join_copies`` — the same bytes however the class was chunked.

**Lettered sets**: one chunk per set, one for the files of the whole paper, joined.

Every chunk assembles the same paper from the same spec and items (assembly is
deterministic and cheap beside rendering) and renders its own part, so the joined files are
byte for byte those of ``quizgen.papers.build.build_paper``: per set ``paper-X.pdf``,
``paper-X.html``, ``key-X.pdf``; then ``solutions.pdf``, ``answer-sheet.pdf``, ``keys.csv``
and ``manifest.json``. Rendering runs in a limited child killed at the time box
(``request_timeout_seconds`` per chunk).

The input document: ``spec`` (the spec as JSON), ``candidates`` (bank → items as JSON, read
by the API from the database), ``versions`` ([bank, item id, version id], to pin what was
used), ``answer_sheet``, ``html``, ``asset_roots`` (item id → bank folder; the CLI),
``statistics`` (the measured statistics sections select by), ``copies_per_chunk`` (0: from
the class's size),
``time_limit`` (seconds per chunk) and ``record`` (store a paper record, as
``POST /v1/papers`` does).
"""

from __future__ import annotations

import dataclasses
import json
import mimetypes
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from quizgen import forksafe
from quizgen.domain.items import Item, item_to_json_dict, parse_item
from quizgen.filestore import FileStore
from quizgen.jobs.context import JobContext
from quizgen.jobs.registry import Doc, JobKind, register
from quizgen.jobs.store import JobRec
from quizgen.papers.parts import Bundle
from quizgen.papers.spec import PaperSpec

if TYPE_CHECKING:
    from quizgen.exam.copies import CopyPlan

KIND = "paper"
# Students per chunk, from the class's size: about CHUNKS_PER_CLASS chunks (two for each of
# four workers), never fewer than MIN_COPIES_PER_CHUNK students (a chunk's set-up — the
# worker's task, a limited child, the shared sections — costs as much as a paper or two) nor
# more than MAX_COPIES_PER_CHUNK (a chunk's time box, and what a killed worker's chunk costs
# to run again). The last two chunks' worth is cut smaller and smaller (a third of what is
# left each time), so that the workers run out of work together rather than one waiting for
# the other's last large chunk. 60 students: 6 chunks of 8, then 4, 4 and 4; 500: 6 of 63,
# then 41, 27, 18, 12, 8, 6, 4 and 6. Each chunk costs about 50 ms beside its papers (the
# task's rows, a forked child, its parts stored as one bundle): fewer, larger chunks keep
# that under 2 % of a class.
CHUNKS_PER_CLASS = 8
MIN_COPIES_PER_CHUNK = 4
MAX_COPIES_PER_CHUNK = 64


def copies_per_chunk(students: int) -> int:
    """Students per chunk for a class of ``students`` (see ``CHUNKS_PER_CLASS``)."""
    wanted = -(-students // CHUNKS_PER_CLASS)
    return min(MAX_COPIES_PER_CHUNK, max(MIN_COPIES_PER_CHUNK, wanted))


def input_document(spec: PaperSpec, candidates: Mapping[str, Sequence[Item]], *,
                   versions: Sequence[tuple[str, str, int]] = (), answer_sheet: bool = True,
                   html: bool = True, asset_roots: Mapping[str, Path] | None = None,
                   record: bool = True, time_limit: float | None = None,
                   statistics: Mapping[str, Any] | None = None,
                   copies_per_chunk: int = 0) -> Doc:
    """``time_limit``: seconds per chunk (default: the worker's ``request_timeout_seconds``);
    ``copies_per_chunk``: students per chunk (default: from the class's size)."""
    return {
        "spec": spec.model_dump(mode="json"),
        "candidates": {name: [item_to_json_dict(it) for it in items]
                       for name, items in candidates.items()},
        "versions": [list(v) for v in versions],
        "answer_sheet": answer_sheet, "html": html,
        "asset_roots": {k: str(v) for k, v in (asset_roots or {}).items()},
        "record": record, "time_limit": time_limit,
        "statistics": {k: dataclasses.asdict(v) for k, v in (statistics or {}).items()},
        "copies_per_chunk": max(0, copies_per_chunk),
    }


def _statistics(doc: Doc) -> dict[str, Any] | None:
    from quizgen.bank.statistics import StatSummary

    stats = doc.get("statistics") or {}
    return {k: StatSummary(**v) for k, v in stats.items()} or None


def chunk_sizes(students: int, size: int) -> list[int]:
    """Students per chunk: ``size`` each, the last ``2 * size`` students in ever smaller
    chunks (a third of those left, at least ``MIN_COPIES_PER_CHUNK``)."""
    sizes: list[int] = []
    left = students
    while left > 0:
        n = size if left > 2 * size else max(MIN_COPIES_PER_CHUNK, -(-left // 3))
        if left - n < MIN_COPIES_PER_CHUNK:
            n = left  # no chunk of one or two students at the end
        sizes.append(n)
        left -= n
    return sizes


def _copy_chunks(spec: PaperSpec, doc: Doc, ids: list[str] | None = None) -> list[list[str]]:
    from quizgen.papers.individual import copy_ids

    ids = copy_ids(spec) if ids is None else ids
    asked = int(doc.get("copies_per_chunk") or 0)
    if asked:  # as asked: every chunk that size
        return [ids[k:k + asked] for k in range(0, len(ids), asked)]
    chunks, at = [], 0
    for n in chunk_sizes(len(ids), copies_per_chunk(len(ids))):
        chunks.append(ids[at:at + n])
        at += n
    return chunks


def plan(doc: Doc) -> list[str]:
    spec = PaperSpec.model_validate(doc["spec"])
    if spec.individual:
        return [f"copies {c[0]}…{c[-1]}" if len(c) > 1 else f"copy {c[0]}"
                for c in _copy_chunks(spec, doc)]
    return [f"set {letter}" for letter in spec.set_letters] + ["solutions, keys and manifest"]


def build_copy_parts(spec: PaperSpec, candidates: Mapping[str, Sequence[Item]],
                     ids: list[str], out_dir: Path, roots: Mapping[str, Path],
                     statistics: Mapping[str, Any] | None, store: Path,
                     plans: Sequence[CopyPlan] | None = None) -> tuple[str, float]:
    """In the limited child: the parts (paper, sheet, manifest line) of copies ``ids``,
    packed into one bundle (:mod:`quizgen.papers.parts`) in the file store at ``store``:
    its digest, and the CPU seconds the copies took to build (what an in-process build
    spends on them; the rest of the job's time, storing the bundle included, is what
    running it as a job adds). ``plans``: every copy's plan, made once for all the job's
    chunks."""
    from quizgen.papers.individual import build_copies
    from quizgen.papers.parts import bundle

    parts: list[tuple[str, bytes]] = []
    start = time.process_time()
    build_copies(spec, ids, out_dir, candidates=candidates, asset_roots=roots or None,
                 statistics=statistics, plans=plans,
                 sink=lambda name, data: parts.append((name, data)))
    built = time.process_time() - start
    return FileStore(store).put(bundle(parts)), built


class StoredParts:
    """The parts of a job's chunks, read from the file store: each chunk's bundle (checked
    against its digest when read, one bundle in memory at a time: the join reads them in
    roster order), or, from a chunk run by an older worker, one stored file per part."""

    def __init__(self, store: FileStore, outputs: Sequence[Doc]) -> None:
        self.store = store
        self.where: dict[str, str] = {}  # part name → its bundle's digest
        self.files: dict[str, str] = {}  # part name → its own file's digest (older chunks)
        self._open: tuple[str, Bundle] | None = None
        for out in outputs:
            if "bundle" in out:
                for name in out["names"]:
                    self.where[name] = out["bundle"]
            else:
                self.files.update(out["parts"])

    def read_part(self, name: str) -> bytes | None:
        digest = self.where.get(name)
        if digest is None:
            own = self.files.get(name)
            return None if own is None else self.store.get(own)
        if self._open is None or self._open[0] != digest:
            self._open = None  # the last bundle's bytes go before the next one's are read
            self._open = (digest, Bundle(self.store.get(digest)))
        return self._open[1].read_part(name)

    def describe(self) -> str:
        return f"the parts of {len(set(self.where.values())) + len(self.files)} stored files"


def join_parts(spec: PaperSpec, outputs: Sequence[Doc], out_dir: Path, store: Path) -> Doc:
    """In the limited child: every copy's parts (from the chunks' ``outputs``, read from
    the file store at ``store``) joined into the class's files, which go straight into the
    store: their digests, the copies joined and the (bank, item id) pairs their questions
    came from."""
    from quizgen.papers.individual import join_copies

    files = FileStore(store)
    joined = join_copies(spec, StoredParts(files, outputs), out_dir)
    return {"files": {p.name: files.put_file(p) for p in joined.files},
            "copies": joined.copies, "used": [list(u) for u in joined.used]}


def build_part(spec: PaperSpec, candidates: Mapping[str, Sequence[Item]], part: int,
               out_dir: Path, answer_sheet: bool, html: bool, roots: Mapping[str, Path],
               statistics: Mapping[str, Any] | None = None,
               ) -> tuple[dict[str, bytes], list[tuple[str, str]]]:
    """In the limited child: set ``part``'s files, or (past the last set) the paper's own
    files and the (bank, item id) pairs it used."""
    from quizgen.assemble import assemble
    from quizgen.papers.build import build_manifest, keys_csv, planned_files, render_set_files
    from quizgen.papers.variant_cache import default_generators
    from quizgen.render import pdf
    from quizgen.render.formula_cache import default_cache

    out_dir.mkdir(parents=True, exist_ok=True)  # the child's scratch space (emptied by the caller)
    cached = default_generators()
    paper = assemble(spec, candidates, generators=cached, statistics=statistics)
    cached.flush()
    if part < len(paper.sets):
        files = render_set_files(paper, paper.sets[part], roots, html)
        default_cache().flush()  # the child ends with os._exit: no exit hook writes it
        return files, []
    files = {"solutions.pdf": pdf.solutions_pdf(paper)}
    if answer_sheet:
        files["answer-sheet.pdf"] = pdf.answer_sheet_pdf(paper)
    files["keys.csv"] = keys_csv(paper).encode("utf-8")
    bank_of = {it.id: name for name, items in candidates.items() for it in items}
    manifest = build_manifest(paper, bank_of)
    manifest["files"] = planned_files(spec, answer_sheet=answer_sheet, html=html)
    files["manifest.json"] = (json.dumps(manifest, ensure_ascii=False, indent=2,
                                         sort_keys=False) + "\n").encode("utf-8")
    used: dict[tuple[str, str], None] = {}
    for pset in paper.sets:
        for q in pset.questions:
            bank = spec.sections[q.section].bank
            if bank is not None:
                used[(bank, q.source.id)] = None
    default_cache().flush()
    return files, list(used)


def _chunk_seconds(ctx: JobContext, doc: Doc) -> float:
    return float(doc.get("time_limit") or ctx.settings.request_timeout_seconds)


_WARM_LOCK = forksafe.lock()
_warm = False
STORED_LAYOUTS = 10_000  # formula layouts a worker reads from the disk cache before its first chunk


def warm() -> None:
    """Once per worker process, before its first chunk forks: what every paper's rendering
    needs whatever its input — fonts registered, the formula parser and font set built, the
    digit metrics measured, the generators' cache keys, and the formula layouts stored on
    disk read into memory — so that each chunk's limited child inherits it instead of
    making it again. Nothing here reads a spec or an item."""
    global _warm
    with _WARM_LOCK:
        if _warm:
            return
        from quizgen.papers.variant_cache import default_generators
        from quizgen.render import pdf_text
        from quizgen.render.digit_slots import digit_metrics
        from quizgen.render.formula_cache import default_cache
        from quizgen.render.mathtext import (
            _LOCK,
            REFERENCE_SIZE,
            _fontset,
            _parser,
            layout_uncached,
        )

        pdf_text.register_fonts()
        with _LOCK:  # the parser and fonts are shared by threads (see layout_uncached)
            _parser()
            _fontset(REFERENCE_SIZE)
        digit_metrics()
        layout_uncached(r"\frac{x^2}{2}", REFERENCE_SIZE)
        default_generators()
        default_cache().load_stored(STORED_LAYOUTS)
        _warm = True


@dataclass
class _Job:
    """A job's input document as a worker reads it once for all the chunks it runs."""

    doc: Doc
    spec: PaperSpec
    candidates: dict[str, list[Item]]
    plans: list[CopyPlan] | None  # individual papers: every copy, in print order
    chunks: list[list[str]]  # individual papers: the copy ids of each chunk


_JOBS: list[_Job] = []  # the last two documents read


def _job(doc: Doc) -> _Job:
    """The spec, candidate items, copies and chunks of an input document, made once per
    worker (the chunks of one job share the document)."""
    from quizgen.exam.copies import plan_copies

    for known in list(_JOBS):
        if known.doc is doc:
            return known
    spec = PaperSpec.model_validate(doc["spec"])
    candidates = {name: [parse_item(d) for d in items]
                  for name, items in doc["candidates"].items()}
    plans = plan_copies(spec) if spec.individual else None
    chunks = _copy_chunks(spec, doc, [p.copy_id for p in plans]) if plans is not None else []
    job = _Job(doc, spec, candidates, plans, chunks)
    _JOBS[:] = [job, *_JOBS[:1]]
    return job


def run_chunk(ctx: JobContext, doc: Doc, seq: int) -> Doc:
    from quizgen.api.limits import run_stoppable, work_dir
    from quizgen.papers.individual import part_names

    warm()
    job = _job(doc)
    spec, candidates = job.spec, job.candidates
    roots = {k: Path(v) for k, v in doc.get("asset_roots", {}).items()}
    settings = ctx.settings
    with tempfile.TemporaryDirectory(prefix="paper-", dir=work_dir(settings)) as tmp:
        if spec.individual:
            ids = job.chunks[seq]
            digest, built = run_stoppable(
                _chunk_seconds(ctx, doc), build_copy_parts, spec, candidates, ids,
                Path(tmp), roots, _statistics(doc), ctx.files.root, job.plans,
                memory_mb=settings.worker_memory_mb)
            names = [name for cid in ids for name in part_names(cid)]
            return {"bundle": digest, "names": names, "build_cpu_s": round(built, 4)}
        files, used = run_stoppable(_chunk_seconds(ctx, doc), build_part, spec,
                                    candidates, seq, Path(tmp), bool(doc["answer_sheet"]),
                                    bool(doc["html"]), roots, _statistics(doc),
                                    memory_mb=settings.worker_memory_mb)
    return {"files": {name: ctx.files.put(data) for name, data in files.items()},
            "used": [list(u) for u in used]}


def _join_individual(ctx: JobContext, spec: PaperSpec, doc: Doc, outputs: list[Doc]) -> Doc:
    """The class's files joined from every chunk's parts, read where the file store keeps
    them and written back there by the joining child (the parts and the class's files never
    pass through this process): their digests, the copies and the items used."""
    from quizgen.api.limits import run_stoppable, work_dir

    with tempfile.TemporaryDirectory(prefix="join-", dir=work_dir(ctx.settings)) as tmp:
        joined: Doc = run_stoppable(_chunk_seconds(ctx, doc), join_parts, spec, outputs,
                                    Path(tmp), ctx.files.root,
                                    memory_mb=ctx.settings.worker_memory_mb)
    return joined


def join(ctx: JobContext, job: JobRec, doc: Doc, outputs: list[Doc]) -> Doc:
    """The job's result: the files' digests and (``record``) the paper record, whose files
    name those digests. An individual paper's manifest (megabytes for a class) stays in its
    ``manifest.json``; a paper in lettered sets keeps its small manifest in the record too."""
    from quizgen.bank.repository import FileRec

    spec = PaperSpec.model_validate(doc["spec"])
    used: list[tuple[str, str]] = []
    manifest: Doc | None = None
    copies = 0
    if spec.individual:
        joined = _join_individual(ctx, spec, doc, outputs)
        files: dict[str, str] = dict(joined["files"])
        used = [(b, i) for b, i in joined["used"]]
        copies = int(joined["copies"])
    else:
        files = {}
        for out in outputs:
            files.update(out["files"])
            used += [(b, i) for b, i in out.get("used", [])]
    result: Doc = {"files": files}
    if not doc.get("record", True):
        return result
    body: Doc = {"title": spec.title, "sets": [] if spec.individual else spec.set_letters,
                 "questions": spec.question_count, "copies": copies}
    if not spec.individual:
        manifest = json.loads(ctx.files.get(files["manifest.json"]))
        body["manifest"] = manifest
    body.update({"job": job.id, "spec": doc["spec"]})
    versions = {(b, i): vid for b, i, vid in doc.get("versions", [])}
    pins = [versions[key] for key in used if key in versions]
    recs = [FileRec(n, mimetypes.guess_type(n)[0] or "application/octet-stream", digest=d)
            for n, d in files.items()]
    paper = ctx.repo.add_doc(KIND, job.owner_id, "", body, pins=pins, files=recs)
    result["paper"] = paper.id
    return result


def undo(ctx: JobContext, result: Doc) -> None:
    if "paper" in result:
        ctx.repo.delete_doc(KIND, str(result["paper"]))


def links(result: Doc) -> dict[str, str]:
    return {"paper": f"/v1/papers/{result['paper']}"} if "paper" in result else {}


register(JobKind(KIND, plan, run_chunk, join, undo, links, warm=warm, preload=(
    "quizgen.assemble", "quizgen.papers.build", "quizgen.papers.variant_cache",
    "quizgen.papers.individual", "quizgen.render.pdf_join", "quizgen.sheets.layout",
    "quizgen.sheets.pdf", "quizgen.bank.statistics",
    "quizgen.render.pdf", "quizgen.render.html", "quizgen.render.formula_cache",
    "quizgen.render.caches", "quizgen.render.digit_slots", "quizgen.render.mathtext",
    "matplotlib._mathtext", "matplotlib.ft2font", "matplotlib.font_manager",
    "reportlab.lib.fonts", "encodings.mac_roman", "encodings.shift_jis")))

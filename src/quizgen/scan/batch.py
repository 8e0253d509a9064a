"""A batch of scans → responses for every copy, a review list, and the reports of what was off.

The file-writing edge of scanning. Per-page reads are cached in ``RESULTS/cache/pages.json``
(by the scan file's SHA-256), so a re-run with a ``--review`` file, or with more scans added,
reads no image twice. What it writes into RESULTS:

- ``responses.json``: a :class:`~quizgen.exam.responses.ResponseSet` (one record per copy with
  at least one scanned page; settled review rows have status ``settled``);
- ``review.csv`` and ``review.json``: every question that needs a person (unclear marks, two
  marks, differing duplicate scans), every unclear roll number and every unreadable page, each
  with a cropped PNG under ``crops/`` and an empty ``answer`` to fill in;
- ``report.json``: pages read, unreadable pages, pages of another paper, duplicates, missing
  pages, copies with no scan.
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, cast

import cv2

from quizgen.csv_cells import csv_text
from quizgen.errors import Location as Loc
from quizgen.errors import ParseError, ValidationError
from quizgen.exam.manifest import ExamCopy, ExamManifest
from quizgen.exam.responses import CopyResponses, QuestionResponse, ResponseSet
from quizgen.scan.answers import describe, read_question, roll_number
from quizgen.scan.locate import Gray
from quizgen.scan.measure import crop
from quizgen.scan.page import PageRead, copy_layouts, read_page
from quizgen.scan.settle import Settlements, review_settlements
from quizgen.scan.sources import DEFAULT_DPI, file_digest, page_count, pages
from quizgen.sheets.layout import SheetLayout, SheetPage

CACHE_FORMAT = "quizgen-scan-cache/1"
REVIEW_FORMAT = "quizgen-review/1"
REVIEW_COLUMNS = ("copy", "student", "question", "kind", "source", "reason", "seen", "crop",
                  "answer")


@dataclass
class ReviewRow:
    copy: str
    student: str
    question: str  # a question number, "roll", or "" for a whole page
    kind: str
    source: str
    reason: str
    seen: str = ""
    crop: str = ""
    answer: str = ""


@dataclass
class ScanReport:
    paper_id: str
    out: str
    files: int = 0
    pages: int = 0
    pages_scanned: int = 0  # read from images in this run (the rest came from the cache)
    pages_read: int = 0
    copies: int = 0
    review: list[ReviewRow] = field(default_factory=list)
    unreadable: list[dict[str, str]] = field(default_factory=list)
    not_sheets: list[str] = field(default_factory=list)  # pages with no sheet (question pages)
    other_paper: list[dict[str, str]] = field(default_factory=list)
    duplicates: list[dict[str, Any]] = field(default_factory=list)
    missing_pages: list[dict[str, Any]] = field(default_factory=list)
    absent_copies: list[str] = field(default_factory=list)
    settled: int = 0

    def summary(self) -> dict[str, Any]:
        d = asdict(self)
        d["review"] = len(self.review)
        return d


def load_manifest(path: Path) -> ExamManifest:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ValidationError(f"{path}: cannot read the manifest ({exc.strerror})") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ParseError(f"{path}:{exc.lineno}: not JSON: {exc.msg}", line=exc.lineno,
                         file=str(path)) from None
    if not isinstance(data, dict) or data.get("format") != "quizgen-exam/1":
        raise ValidationError(f"{path}: not an exam manifest (format quizgen-exam/1); build the "
                              "paper with a roster or copies to get one")
    try:
        return ExamManifest.model_validate(data)
    except Exception as exc:
        raise ValidationError(f"{path}: invalid exam manifest: {exc}") from None


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name)[:80] or "_"


def _crop_name(copy_id: str, page: int, what: str) -> str:
    return f"crops/{_safe(copy_id)}/p{page}-{what}.png"


def _write_png(path: Path, img: Gray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    ok, buf = cv2.imencode(".png", img)
    if ok:
        path.write_bytes(bytes(buf))


def _atomic_write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
        fh.write(text)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


class _Cropper:
    """Writes a crop of every block the page alone already shows needs review."""

    def __init__(self, out: Path, copies: dict[str, ExamCopy]) -> None:
        self.out, self.copies = out, copies

    def __call__(self, read: PageRead, canon: Gray, page: SheetPage) -> None:
        copy = self.copies[read.copy_id or ""]
        by_number = {q.number: q for q in copy.questions}
        for blk in page.blocks:
            if blk.number is None:
                _, reason = roll_number(blk, read.states)
                what = "roll"
            else:
                resp = read_question(by_number[blk.number], [blk], read.states)
                reason = resp.reason if resp.status == "review" else None
                what = f"q{blk.number}"
            if reason:
                _write_png(self.out / _crop_name(copy.copy_id, page.page, what),
                           crop(canon, blk.box))


def _load_cache(out: Path, paper_id: str) -> dict[str, dict[str, Any]]:
    path = out / "cache" / "pages.json"
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return {}
    if data.get("format") != CACHE_FORMAT or data.get("paper_id") != paper_id:
        return {}
    files = data.get("files", {})
    return files if isinstance(files, dict) else {}


def _read_review_file(path: Path) -> list[tuple[int, dict[str, str]]]:
    """(line, row) of every row with an answer in a review CSV or JSON file."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise ValidationError(f"{path}: cannot read the review file ({exc.strerror})") from None
    rows: list[tuple[int, dict[str, str]]] = []
    if path.suffix.lower() == ".json":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ParseError(f"{path}:{exc.lineno}: not JSON: {exc.msg}", line=exc.lineno,
                             file=str(path)) from None
        items = data.get("items", []) if isinstance(data, dict) else data
        if not isinstance(items, list):
            raise ParseError(f"{path}: expected a list of review items", file=str(path))
        for k, it in enumerate(items, start=1):
            if not isinstance(it, dict):
                raise ParseError(f"{path}: item {k} is not an object", file=str(path))
            rows.append((k, {str(a): "" if b is None else str(b) for a, b in it.items()}))
    else:
        reader = csv.DictReader(io.StringIO(text))
        missing = {"copy", "question", "answer"} - set(reader.fieldnames or ())
        if missing:
            raise ParseError(f"{path}:1: the review file needs columns copy, question and "
                             f"answer (missing {', '.join(sorted(missing))})", line=1,
                             file=str(path))
        for row in reader:
            rows.append((reader.line_num, {k: (v or "") for k, v in row.items() if k}))
    return [(line, r) for line, r in rows if r.get("answer", "").strip()]


def _settlements(path: Path, manifest: ExamManifest) -> Settlements:
    rows = [(Loc(str(path), line), row) for line, row in _read_review_file(path)]
    settled, problems = review_settlements(manifest, rows)
    if problems:
        raise ValidationError(f"{path}: {len(problems)} review answer(s) cannot be used",
                              problems=problems)
    return settled


def _assigned(f: FileReads, settlements: Settlements, manifest: ExamManifest, out: Path,
              dpi: float, layout_of: Callable[[str], SheetLayout | None]) -> list[PageRead]:
    """The file's reads with every unreadable page the review placed on a copy's sheet page
    read again as that page (when the scan is at hand and its corner marks are found), or
    else kept as the copy's page with its bubbles unknown (its questions go to review)."""
    placed = {k: settlements.pages[r.source] for k, r in enumerate(f.reads)
              if r.status == "unreadable" and r.source in settlements.pages}
    if not placed:
        return f.reads
    reads = list(f.reads)
    copies = {c.copy_id: c for c in manifest.copies}
    path = Path(f.name)
    again: dict[int, PageRead] = {}
    if path.is_file():
        cropper = _Cropper(out, copies)
        for img in pages(path, dpi=dpi, only=set(placed)):
            if img.image is not None and img.index in placed:
                again[img.index] = read_page(reads[img.index].source, img.image,
                                             manifest.paper_id, layout_of, cropper,
                                             assume=placed[img.index])
    for k, (cid, page) in placed.items():
        r = again.get(k)
        if r is None or r.status != "ok" or (r.copy_id, r.page) != (cid, page):
            layout = layout_of(cid)
            r = PageRead(reads[k].source, "ok", reads[k].reason, manifest.paper_id, cid, page,
                         len(layout.pages) if layout else None, placed="by hand, not read")
        reads[k] = r
    return reads


def read_scan_file(path: Path, manifest: ExamManifest, out: Path, *,
                   dpi: float = DEFAULT_DPI, name: str | None = None,
                   layout_of: Callable[[str], SheetLayout | None] | None = None,
                   progress: Callable[[str], None] | None = None) -> list[PageRead]:
    """Every page of one scan file read against the manifest (pages named ``NAME:PAGE``,
    ``NAME`` the path unless given); the crops of rows that need review, and a thumbnail of
    every unreadable page, are written under ``out/crops``. A job's chunk calls this."""
    copies = {c.copy_id: c for c in manifest.copies}
    if layout_of is None:
        layout_of = copy_layouts(manifest.paper_id, manifest.title, copies)
    cropper = _Cropper(out, copies)
    page_reads: list[PageRead] = []
    for img in pages(path, dpi=dpi, name=name):
        if img.image is None:
            r = PageRead(img.source, "unreadable", img.error)
        else:
            r = read_page(img.source, img.image, manifest.paper_id, layout_of, cropper)
            if r.status == "unreadable":
                _write_png(out / "crops" / "unreadable" / f"{_safe(img.source)}.png",
                           _thumbnail(img.image))
        page_reads.append(r)
        if progress:
            progress(r.source)
    return page_reads


@dataclass
class FileReads:
    """The page reads of one scan file: its name (as in the report) and SHA-256."""

    name: str
    digest: str
    reads: list[PageRead]
    scanned: int = 0  # pages read from the image in this run (the rest came from a cache)


def scan_batch(
    scans: Sequence[Path],
    manifest_path: Path,
    out: Path,
    *,
    review_file: Path | None = None,
    dpi: float = DEFAULT_DPI,
    progress: Callable[[str], None] | None = None,
    on_total: Callable[[int], None] | None = None,
) -> ScanReport:
    """Reads ``scans`` (or, with none, the cached reads in ``out``) against the manifest."""
    manifest = load_manifest(manifest_path)
    copies = {c.copy_id: c for c in manifest.copies}
    layout_of = copy_layouts(manifest.paper_id, manifest.title, copies)
    out.mkdir(parents=True, exist_ok=True)
    cache = _load_cache(out, manifest.paper_id)
    settlements = _settlements(review_file, manifest) if review_file else Settlements()

    if scans:
        digests = [(p, file_digest(p)) for p in scans]
    elif cache:
        digests = [(Path(v["name"]), k) for k, v in cache.items()]
    else:
        raise ValidationError(f"nothing to read: no scans given and no earlier scan in {out}")
    if on_total:
        on_total(sum(len(cache[d]["pages"]) if d in cache else page_count(p)
                     for p, d in digests))
    files: list[FileReads] = []
    for path, digest in digests:
        if digest in cache:
            page_reads = [PageRead.from_json(r) for r in cache[digest]["pages"]]
            for r in page_reads:
                if progress:
                    progress(r.source)
            files.append(FileReads(str(path), digest, page_reads))
        else:
            page_reads = read_scan_file(path, manifest, out, dpi=dpi, layout_of=layout_of,
                                        progress=progress)
            files.append(FileReads(str(path), digest, page_reads, scanned=len(page_reads)))
    return finish_batch(manifest, files, out, settlements, dpi=dpi, layout_of=layout_of)


def finish_batch(manifest: ExamManifest, files: Sequence[FileReads], out: Path,
                 settlements: Settlements | None = None, *, dpi: float = DEFAULT_DPI,
                 layout_of: Callable[[str], SheetLayout | None] | None = None) -> ScanReport:
    """The page reads of every file (in order) → ``responses.json``, the review list and
    ``report.json`` in ``out`` (and the reads cached there). The crops the reads made must
    already be under ``out/crops``."""
    if layout_of is None:
        layout_of = copy_layouts(manifest.paper_id, manifest.title,
                                 {c.copy_id: c for c in manifest.copies})
    settlements = settlements or Settlements()
    out.mkdir(parents=True, exist_ok=True)
    report = ScanReport(manifest.paper_id, str(out))
    cache: dict[str, dict[str, Any]] = {}
    reads: list[PageRead] = []
    for f in files:
        cache[f.digest] = {"name": f.name, "pages": [r.to_json() for r in f.reads]}
        reads.extend(_assigned(f, settlements, manifest, out, dpi, layout_of))
        report.pages_scanned += f.scanned
    report.files = len(cache)
    report.pages = len(reads)
    _atomic_write(out / "cache" / "pages.json",
                  json.dumps({"format": CACHE_FORMAT, "paper_id": manifest.paper_id,
                              "files": cache}, ensure_ascii=False))
    responses = _assemble(manifest, reads, report, layout_of, settlements, out)
    _atomic_write(out / "responses.json", responses.model_dump_json(indent=2) + "\n")
    _write_review(out, manifest.paper_id, report.review)
    _atomic_write(out / "report.json",
                  json.dumps(report.summary(), ensure_ascii=False, indent=2) + "\n")
    return report


def _thumbnail(img: Gray) -> Gray:
    h, w = img.shape[:2]
    f = min(1.0, 1000 / max(h, w))
    if f == 1.0:
        return img
    return cast(Gray, cv2.resize(img, None, fx=f, fy=f, interpolation=cv2.INTER_AREA))


def _assemble(manifest: ExamManifest, reads: list[PageRead], report: ScanReport,
              layout_of: Callable[[str], SheetLayout | None],
              settlements: Settlements, out: Path) -> ResponseSet:
    answers, rolls = settlements.answers, settlements.rolls
    primary: dict[tuple[str, int], PageRead] = {}
    conflicts: dict[tuple[str, int], set[str]] = {}
    for r in reads:
        if r.status == "ok":
            key = (r.copy_id or "", r.page or 0)
            first = primary.get(key)
            if first is None:
                primary[key] = r
                continue
            differ = sorted(k for k in r.states if r.states[k] != first.states.get(k))
            report.duplicates.append({"source": r.source, "duplicate_of": first.source,
                                      "copy": key[0], "page": key[1], "differs": bool(differ)})
            if differ:
                conflicts.setdefault(key, set()).update(differ)
        elif r.status == "not-a-sheet":
            report.not_sheets.append(r.source)
        elif r.status == "other-paper":
            report.other_paper.append({"source": r.source, "paper": r.paper_id or "",
                                       "reason": r.reason or ""})
        else:
            report.unreadable.append({"source": r.source, "reason": r.reason or ""})
            if r.source in settlements.closed:
                report.settled += 1
                continue
            report.review.append(ReviewRow("", "", "", "page", r.source, r.reason or "",
                                           crop=f"crops/unreadable/{_safe(r.source)}.png"
                                           if (out / "crops" / "unreadable" /
                                               f"{_safe(r.source)}.png").exists() else ""))
    report.pages_read = len(primary)
    copies_out: list[CopyResponses] = []
    for copy in manifest.copies:
        layout = layout_of(copy.copy_id)
        assert layout is not None
        seen = {p: primary[(copy.copy_id, p)] for p in range(1, len(layout.pages) + 1)
                if (copy.copy_id, p) in primary}
        settled_here = [n for (cid, n) in answers if cid == copy.copy_id]
        if not seen and not settled_here:
            report.absent_copies.append(copy.copy_id)
            continue
        if not seen:  # no page read, but answers settled from the paper
            report.settled += len(settled_here)
            copies_out.append(CopyResponses(
                copy_id=copy.copy_id, student_id=rolls.get(copy.copy_id, copy.student_id),
                questions=tuple(answers.get((copy.copy_id, q.number))
                                or read_question(q, [], {}, missing=True)
                                for q in copy.questions)))
            continue
        missing = [p for p in range(1, len(layout.pages) + 1) if p not in seen]
        for p in missing:
            report.missing_pages.append({"copy": copy.copy_id, "page": p})
        states: dict[str, Any] = {}
        for r in seen.values():
            states.update(r.states)
        source_of = {p: r.source for p, r in seen.items()}
        blind = {p for p, r in seen.items() if r.placed and not r.states}
        student = copy.student_id
        who = copy.student_name or copy.student_id or ""
        if layout.anonymous:
            roll_block = next(b for b in layout.pages[0].blocks if b.kind == "roll")
            if copy.copy_id in rolls:
                student = rolls[copy.copy_id]
                report.settled += 1
            elif 1 in seen:
                student, reason = roll_number(roll_block, states)
                if reason:
                    report.review.append(ReviewRow(
                        copy.copy_id, "", "roll", "roll", source_of[1], reason,
                        describe([roll_block], states), _existing(out, copy.copy_id, 1, "roll")))
            who = student or ""
        questions: list[QuestionResponse] = []
        for q in copy.questions:
            placed = layout.blocks_of(q.number)
            pages_of = sorted({p for p, _ in placed})
            blocks = [b for _, b in placed]
            absent = any(p not in seen for p in pages_of)
            unseen = [p for p in pages_of if p in blind]
            if unseen and not absent:
                resp = QuestionResponse(number=q.number, status="review", reason=(
                    f"sheet page {unseen[0]} ({source_of[unseen[0]]}) could not be read: "
                    "settle this answer from the paper"))
            else:
                resp = read_question(q, blocks, states, missing=absent)
            clash = [p for p in pages_of if any(r.key in conflicts.get((copy.copy_id, p), ())
                                               for b in blocks for r in b.rows)]
            if clash and resp.status != "missing":
                resp = QuestionResponse(number=q.number, status="review",
                                        reason="two scans of this page disagree here")
            if (copy.copy_id, q.number) in answers:
                resp = answers[(copy.copy_id, q.number)]
                report.settled += 1
            elif resp.status == "review":
                page = pages_of[0]
                report.review.append(ReviewRow(
                    copy.copy_id, who, str(q.number), q.kind,
                    ", ".join(source_of[p] for p in pages_of if p in source_of),
                    resp.reason or "", describe(blocks, states),
                    _existing(out, copy.copy_id, page, f"q{q.number}")))
            questions.append(resp)
        copies_out.append(CopyResponses(copy_id=copy.copy_id, student_id=student,
                                        sources=tuple(source_of[p] for p in sorted(seen)),
                                        questions=tuple(questions)))
    report.copies = len(copies_out)
    return ResponseSet(paper_id=manifest.paper_id, copies=tuple(copies_out))


def _existing(out: Path, copy_id: str, page: int, what: str) -> str:
    name = _crop_name(copy_id, page, what)
    return name if (out / name).exists() else ""


def _write_review(out: Path, paper_id: str, rows: list[ReviewRow]) -> None:
    table: list[Sequence[object]] = [REVIEW_COLUMNS]
    table += [[getattr(r, c) for c in REVIEW_COLUMNS] for r in rows]
    _atomic_write(out / "review.csv", csv_text(table))
    _atomic_write(out / "review.json", json.dumps(
        {"format": REVIEW_FORMAT, "paper_id": paper_id, "items": [asdict(r) for r in rows]},
        ensure_ascii=False, indent=2) + "\n")


__all__ = ["REVIEW_COLUMNS", "FileReads", "ReviewRow", "ScanReport", "finish_batch", "load_manifest",
           "read_scan_file", "scan_batch"]

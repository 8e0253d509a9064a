"""Scan marking as a job: one chunk per uploaded scan file reads its pages (in a limited
child); the join assembles every file's reads into responses, a review list and the scan
report (``quizgen.scan.batch.finish_batch``, exactly what ``quizgen scan`` does with the same
files) and writes them into the paper's sitting.

The input document: ``paper`` (the paper record's id), ``manifest`` (the exam manifest's
digest in the file store, as the API read it), ``scans`` ([name, digest] per scan file, the
name as the report shows its pages: ``NAME:PAGE``), ``responses`` ([name, digest] per
uploaded ``responses.json``, merged before the scans) and ``dpi``.

The join is safe to run twice: the sitting remembers the job among its uploads, and a second
join of the same job writes nothing.
"""

from __future__ import annotations

import tempfile
from dataclasses import asdict
from pathlib import Path
from typing import Any

from quizgen.jobs.context import JobContext
from quizgen.jobs.registry import Doc, JobKind, register
from quizgen.jobs.store import JobRec

KIND = "scan"
SCAN_SUFFIXES = (".pdf", ".png", ".jpg", ".jpeg", ".tif", ".tiff")
MAX_CROPS = 2_000


def input_document(paper_id: str, manifest_digest: str, scans: list[tuple[str, str]],
                   responses: list[tuple[str, str]], dpi: float = 150.0) -> Doc:
    return {"paper": paper_id, "manifest": manifest_digest,
            "scans": [list(s) for s in scans], "responses": [list(r) for r in responses],
            "dpi": dpi}


def plan(doc: Doc) -> list[str]:
    return [f"read {name}" for name, _ in doc["scans"]]


def read_file(manifest_json: str, name: str, data: bytes, dpi: float, tmp: str
              ) -> tuple[list[dict[str, Any]], dict[str, bytes]]:
    """In the limited child: one scan file's page reads, and the crops they made."""
    from quizgen.exam.manifest import ExamManifest
    from quizgen.scan.batch import read_scan_file

    manifest = ExamManifest.model_validate_json(manifest_json)
    root = Path(tmp)
    suffix = Path(name).suffix.lower()
    path = root / f"upload{suffix if suffix in SCAN_SUFFIXES else '.png'}"
    path.write_bytes(data)
    out = root / "out"
    reads = read_scan_file(path, manifest, out, dpi=dpi, name=name)
    crops = {p.relative_to(out).as_posix(): p.read_bytes()
             for p in sorted((out / "crops").rglob("*.png"))} if (out / "crops").is_dir() else {}
    return [r.to_json() for r in reads], crops


def run_chunk(ctx: JobContext, doc: Doc, seq: int) -> Doc:
    from quizgen.api.limits import run_stoppable, work_dir

    name, digest = doc["scans"][seq]
    manifest_json = ctx.files.get(doc["manifest"]).decode("utf-8")
    with tempfile.TemporaryDirectory(prefix="scan-", dir=work_dir(ctx.settings)) as tmp:
        reads, crops = run_stoppable(ctx.settings.request_timeout_seconds, read_file,
                                     manifest_json, str(name), ctx.files.get(digest),
                                     float(doc.get("dpi") or 150.0), tmp,
                                     memory_mb=ctx.settings.worker_memory_mb)
    return {"name": name, "digest": digest, "reads": ctx.put_json(reads),
            "crops": {k: ctx.files.put(v) for k, v in crops.items()}}


def assemble(ctx: JobContext, doc: Doc, outputs: list[Doc], out: Path) -> Any:
    """Every chunk's reads → the scan report, responses and review in ``out``."""
    from quizgen.exam.manifest import ExamManifest
    from quizgen.scan.batch import FileReads, finish_batch
    from quizgen.scan.page import PageRead

    manifest = ExamManifest.model_validate_json(ctx.files.get(doc["manifest"]))
    files = []
    for o in outputs:
        for rel, digest in o["crops"].items():
            target = out / rel
            if target.resolve().is_relative_to(out.resolve()):
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(ctx.files.get(digest))
        reads = [PageRead.from_json(r) for r in ctx.get_json(o["reads"])]
        files.append(FileReads(str(o["name"]), str(o["digest"]), reads, scanned=len(reads)))
    return finish_batch(manifest, files, out, dpi=float(doc.get("dpi") or 150.0))


def join(ctx: JobContext, job: JobRec, doc: Doc, outputs: list[Doc]) -> Doc:
    from quizgen.api.limits import work_dir
    from quizgen.bank import service as svc
    from quizgen.errors import NotFoundError
    from quizgen.exam.responses import ResponseSet
    from quizgen.results import sitting as st

    user = ctx.repo.get_user(job.owner_id)
    if user is None:
        raise NotFoundError("the job's owner no longer exists")
    paper = svc.doc_for_owner(ctx.repo, svc.Principal.of(user), "paper", str(doc["paper"]))
    manifest = st.exam_manifest(ctx.repo, paper)
    sitting = st.load(ctx.repo, paper, manifest)
    uploads: list[dict[str, Any]] = []
    for name, digest in doc["responses"]:
        rs = ResponseSet.model_validate_json(ctx.files.get(digest))
        sitting.responses = st.merge(sitting.responses, rs)
        uploads.append({"file": name, "kind": "responses", "copies": len(rs.copies)})
    review: list[dict[str, Any]] = []
    crops: dict[str, bytes] = {}
    files: dict[str, str] = {}
    if outputs:
        with tempfile.TemporaryDirectory(prefix="scan-join-", dir=work_dir(ctx.settings)) as tmp:
            out = Path(tmp)
            report = assemble(ctx, doc, outputs, out)
            for r in report.review[:MAX_CROPS]:
                if r.crop and (out / r.crop).is_file():
                    crops[r.crop] = (out / r.crop).read_bytes()
            for name in ("report.json", "responses.json", "review.json", "review.csv"):
                files[name] = ctx.files.put((out / name).read_bytes())
            scanned = ResponseSet.model_validate_json((out / "responses.json").read_bytes())
        sitting.responses = st.merge(sitting.responses, scanned)
        review = [{**asdict(r), "upload": _upload_of(doc, r.source)} for r in report.review]
        summary = report.summary()
        summary.pop("out", None)
        uploads.append({"kind": "scans", **summary})
    result: Doc = {"paper": paper.id, "uploads": uploads, "files": files}
    if any(s.get("job") == job.id for s in sitting.scans):
        return result  # a second run of this join: the sitting has it already
    new_keys = {st.review_key(r) for r in review}
    sitting.review = [r for r in sitting.review if st.review_key(r) not in new_keys] + review
    sitting.scans = (sitting.scans + [{**u, "job": job.id} for u in uploads])[-100:]
    st.save(ctx.repo, paper, sitting, crops)
    return result


def _upload_of(doc: Doc, source: str) -> str:
    """The digest of the scan file a page (``NAME:PAGE``) came from ('' if none)."""
    name = source.rsplit(":", 1)[0]
    return next((str(d) for n, d in doc["scans"] if n == name), "")


def links(result: Doc) -> dict[str, str]:
    paper = result["paper"]
    return {"paper": f"/v1/papers/{paper}", "results": f"/v1/papers/{paper}/results",
            "review": f"/v1/papers/{paper}/review"}


register(JobKind(KIND, plan, run_chunk, join, links=links, preload=(
    "cv2", "numpy", "pypdfium2", "quizgen.scan.batch", "quizgen.scan.page",
    "quizgen.scan.locate", "quizgen.scan.marks", "quizgen.sheets.layout",
    "quizgen.results.sitting", "quizgen.exam.marking")))

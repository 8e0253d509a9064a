"""Papers as the service sees them: build from a spec (banks read from the database), the
built files, saved specs, previews, per-section counts and student links.

A paper pins the exact versions of the bank items it used, and keeps every rendered file, so
a paper re-downloaded months later is byte-identical even after its items were edited.  The
spec is kept with the paper, so it can be reopened, copied and rebuilt.
"""

from __future__ import annotations

import json
import secrets
from dataclasses import dataclass
from datetime import timedelta
from typing import Any

from quizgen.api.limits import run_stoppable
from quizgen.bank import service as svc
from quizgen.bank.catalog import BankCatalog
from quizgen.bank.repository import (
    DocRec,
    FileRec,
    ItemFilter,
    LinkRec,
    Repository,
    utcnow,
)
from quizgen.domain.items import Item
from quizgen.errors import LimitExceeded, NotFoundError, ValidationError
from quizgen.jobs.service import JobService
from quizgen.jobs.store import JobRec
from quizgen.papers.spec import PaperSpec, Section
from quizgen.settings import Settings

KIND = "paper"
LINK_PATH = "/v1/public/papers/"


@dataclass(frozen=True)
class Candidates:
    items: dict[str, list[Item]]
    versions: dict[tuple[str, str], int]  # (bank, item id) -> version row


def check_size(cfg: Settings, spec: PaperSpec) -> None:
    """The server's limits on a spec: its size, and a roster given inline."""
    if spec.question_count > cfg.max_paper_questions:
        raise LimitExceeded(f"a paper may have at most {cfg.max_paper_questions} questions")
    if isinstance(spec.roster, str):  # never a path on the server's disk
        raise ValidationError("the API takes the roster inline: 'roster' as a list of "
                              "{id, name, extra} (a file path is for the command line)")


def candidates(repo: Repository, caller: svc.Principal, spec: PaperSpec) -> Candidates:
    """The items of every bank the spec names that the caller may read (else 404)."""
    banks = BankCatalog(repo, shipped=False, principal=caller).open_many(
        sec.bank for sec in spec.sections if sec.bank)
    return Candidates({name: b.items for name, b in banks.items()},
                      {(name, item_id): vid for name, b in banks.items()
                       for item_id, vid in b.version_ids().items()})


def submit_build(repo: Repository, caller: svc.Principal, cfg: Settings, jobs: JobService,
                 spec: PaperSpec) -> JobRec:
    """Start the build of every file of ``spec`` as a job; it stores the paper (with its
    spec, so that it can be reopened, copied and rebuilt) when it finishes."""
    from quizgen.jobs.kinds import paper as paper_job

    owner = svc.require_user(caller)
    check_size(cfg, spec)
    cands = candidates(repo, caller, spec)
    versions = [(bank, item_id, vid) for (bank, item_id), vid in cands.versions.items()]
    return jobs.submit(paper_job.KIND, owner, paper_job.input_document(
        spec, cands.items, versions=versions, answer_sheet=True, html=True,
        statistics=statistics(repo, caller, spec, cands)))


def built_paper(jobs: JobService, job: JobRec) -> str | None:
    """The paper id a finished build job stored (``None`` while it runs)."""
    if job.state != "succeeded" or not job.result:
        return None
    return str(job.result.get("paper")) if job.result.get("paper") else None


def statistics(repo: Repository, caller: svc.Principal, spec: PaperSpec,
               cands: Candidates) -> dict[str, Any]:
    """The measured statistics the spec's sections select by (facility, flags), of the
    banks the spec's names resolve to for ``caller``."""
    from quizgen.bank.statistics import statistics_for_spec, store_for

    return dict(statistics_for_spec(store_for(repo), spec, cands.items,
                                    lambda name: svc.statistics_key(repo, caller, name),
                                    caller.user_id))


def paper(repo: Repository, caller: svc.Principal, paper_id: str) -> DocRec:
    return svc.doc_for_read(repo, caller, KIND, paper_id)


def saved(repo: Repository, caller: svc.Principal) -> list[DocRec]:
    """The caller's own papers, newest first."""
    docs = [d for d in repo.list_docs(KIND, caller.reader) if d.owner_id == caller.user_id]
    return sorted(docs, key=lambda d: d.created, reverse=True)


def spec_of(doc: DocRec) -> PaperSpec | None:
    """The spec a paper was built from (papers built before specs were kept have none)."""
    data = doc.body.get("spec")
    return PaperSpec.model_validate(data) if isinstance(data, dict) else None


def manifest_of(repo: Repository, doc: DocRec) -> dict[str, Any]:
    """A paper's manifest: in its record (lettered sets, and individual papers built before
    their manifests stayed in the file), else its ``manifest.json``."""
    data = doc.body.get("manifest")
    if isinstance(data, dict):
        return data
    f = repo.doc_file(doc.id, "manifest.json")
    if f is None:
        raise NotFoundError(f"paper {doc.id} has no manifest")
    loaded: dict[str, Any] = json.loads(f.content)
    return loaded


def file_of(repo: Repository, caller: svc.Principal, paper_id: str, name: str) -> FileRec:
    """One rendered file, e.g. ``paper-A.pdf``, ``key-A.pdf``, ``keys.csv``, ``manifest.json``."""
    doc = paper(repo, caller, paper_id)
    f = repo.doc_file(doc.id, name)
    if f is None:
        if name == "manifest.json":
            return FileRec(name, "application/json",
                           json.dumps(doc.body["manifest"], indent=2).encode())
        raise NotFoundError(f"paper {paper_id} has no file {name!r}")
    return f


def _preview(spec: PaperSpec, cands: dict[str, list[Item]], letter: str,
             stats: dict[str, Any]) -> str:
    """In the worker: assemble ``spec`` and render set ``letter``'s question paper."""
    from quizgen.assemble import assemble
    from quizgen.papers.variant_cache import default_generators
    from quizgen.render.html import student_html_body

    gens = default_generators()
    built = assemble(spec, cands, generators=gens, statistics=stats)
    gens.flush()
    return student_html_body(built, letter)


def preview(repo: Repository, caller: svc.Principal, cfg: Settings, spec: PaperSpec,
            letter: str = "A") -> str:
    """Set ``letter`` of ``spec`` as the students' HTML (body only: no key, no feedback).

    Individual papers (a roster or copies) are previewed as the lettered paper of the same
    spec: each student's copy draws its own questions and order from it."""
    check_size(cfg, spec)
    if spec.individual:
        spec = spec.model_copy(update={"roster": None, "copies": None, "sets": 1})
    cands = candidates(repo, caller, spec)
    html: str = run_stoppable(cfg.request_timeout_seconds, _preview, spec, cands.items, letter,
                              statistics(repo, caller, spec, cands), memory_mb=cfg.worker_memory_mb)
    return html


def item_filter(sec: Section) -> ItemFilter:
    """A bank section's item filters, as the store counts them."""
    return ItemFilter(topic=sec.topic, tags=tuple(sec.tags), difficulty=tuple(sec.difficulty),
                      bloom=tuple(sec.bloom), types=tuple(sec.types))


def section_count(repo: Repository, caller: svc.Principal, sec: Section) -> int:
    """Items of a bank section's bank that :func:`quizgen.assemble.matches_section` admits,
    counted by the database: the item filters in SQL, and, when the section selects by
    measured facility or flags, the rule read from the statistics of only the matching items
    that have any (a facility range admits no unmeasured item; ``avoid_flagged`` leaves out
    only measured ones)."""
    from quizgen.assemble import matches_section

    assert sec.bank is not None
    entry = BankCatalog(repo, shipped=False, principal=caller).find(sec.bank)
    spec = PaperSpec(title="counts", sections=[sec])
    if entry.record is None:  # a bank folder: its items are in memory anyway
        cands = candidates(repo, caller, spec)
        stats = statistics(repo, caller, spec, cands)
        return sum(1 for it in cands.items[sec.bank] if matches_section(it, sec, stats))
    f = item_filter(sec)
    n = repo.count_matching(entry.record.id, f)
    if not (sec.facility or sec.avoid_flagged):
        return n
    measured = [svc.item_of(s) for s in repo.measured_matching(entry.record.id, f)]
    stats = statistics(repo, caller, spec, Candidates({sec.bank: measured}, {}))
    if sec.facility:
        return sum(1 for it in measured if matches_section(it, sec, stats))
    return n - sum(1 for it in measured if not matches_section(it, sec, stats))


def section_counts(repo: Repository, caller: svc.Principal,
                   sections: list[Section]) -> list[int | None]:
    """Items available to each section as it is filtered now (``None`` for a generator
    section: variants are drawn as needed). Earlier sections' picks are not subtracted."""
    return [None if sec.bank is None else section_count(repo, caller, sec) for sec in sections]


def share(repo: Repository, caller: svc.Principal, cfg: Settings, paper_id: str,
          hours: float) -> tuple[str, LinkRec]:
    """An unguessable, expiring student link (the plain token is returned once)."""
    doc = svc.doc_for_owner(repo, caller, KIND, paper_id)
    token = secrets.token_urlsafe(32)
    hours = min(hours, cfg.student_link_max_hours)
    return token, repo.add_link(svc.hash_key(token), doc.id, utcnow() + timedelta(hours=hours))


def links(repo: Repository, caller: svc.Principal, paper_id: str) -> list[LinkRec]:
    """The paper's student links (owner only; tokens are not kept, only their hashes)."""
    doc = svc.doc_for_owner(repo, caller, KIND, paper_id)
    return repo.doc_links(doc.id)


def revoke(repo: Repository, caller: svc.Principal, paper_id: str, link_id: str) -> None:
    """Revoke one student link, named by its hash (the id the owner's listings show)."""
    doc = svc.doc_for_owner(repo, caller, KIND, paper_id)
    link = repo.get_link(link_id) if len(link_id) <= 100 else None
    if link is None or link.doc_id != doc.id:
        raise NotFoundError("no such student link")
    repo.delete_link(link_id)


def student_file(repo: Repository, token: str, letter: str = "A",
                 fmt: str = "html") -> FileRec:
    """What a student link serves: the question paper only (no key, answers or seeds)."""
    link = repo.get_link(svc.hash_key(token)) if len(token) <= 100 else None
    if link is None or link.expires < utcnow():
        raise NotFoundError("no such paper link (or it has expired)")
    f = repo.doc_file(link.doc_id, f"paper-{letter}.{fmt}")
    if f is None:
        raise NotFoundError(f"the paper has no set {letter}")
    return f


def public_summary(doc: DocRec) -> dict[str, Any]:
    b = doc.body
    return {"id": doc.id, "title": str(b["title"]), "sets": list(b["sets"]),
            "questions": int(b["questions"]), "copies": int(b.get("copies", 0)),
            "created": doc.created}

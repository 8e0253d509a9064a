"""Exports as the service sees them: a bank, listed items or a paper → a file in some format,
with every loss warning kept beside the file; and the formats with what each can hold.

An export pins the exact item versions it was made from and keeps its file, so downloading
it later gives the same bytes even after the items are edited.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from quizgen.bank import service as svc
from quizgen.bank.catalog import BankCatalog
from quizgen.bank.repository import DocRec, FileRec, Repository
from quizgen.domain.items import Item
from quizgen.errors import LimitExceeded, NotFoundError, ValidationError
from quizgen.exporters.base import Exporter, ExportOptions
from quizgen.jobs.service import JobService
from quizgen.jobs.store import JobRec

KIND = "export"
MAX_EXPORT_ITEMS = 20_000


@dataclass(frozen=True)
class FormatRow:
    name: str
    description: str
    extension: str = ""
    capabilities: dict[str, Any] | None = None
    importable: bool = False


def exporter(name: str) -> Exporter:
    from quizgen.exporters.registry import get_exporter

    try:
        return get_exporter(name)
    except NotFoundError:
        return get_exporter(name.replace("_", "-"))  # moodle_xml = moodle-xml


def export_formats() -> list[FormatRow]:
    """Every export format with its capability table (read off the exporters themselves)."""
    from quizgen.exporters.registry import exporter_names, get_exporter
    from quizgen.importers.registry import importer_names

    importable = set(importer_names())
    rows = []
    for n in exporter_names():
        e = get_exporter(n)
        rows.append(FormatRow(n, e.description, e.extension, e.capabilities.as_dict(),
                              n in importable))
    return rows


def import_formats() -> list[FormatRow]:
    from quizgen.importers.registry import get_importer, importer_names

    return [FormatRow(n, get_importer(n).description, importable=True)
            for n in importer_names()]


def pinned(repo: Repository, caller: svc.Principal, *, bank: str | None = None,
           items: Sequence[str] | None = None, paper: str | None = None
           ) -> tuple[list[Item], list[int]]:
    """The items of exactly one selection, and the version rows they were read from."""
    chosen = [x for x in (bank, items, paper) if x is not None]
    if len(chosen) != 1:
        raise ValidationError("give exactly one of 'bank', 'items' or 'paper'")
    out: list[Item] = []
    pins: list[int] = []
    if bank is not None:
        opened = BankCatalog(repo, shipped=False, principal=caller).open(bank)
        out.extend(opened.items)
        pins.extend(s.version_id for s in opened.stored)
    elif items is not None:
        for ref in items:
            _, s = svc.item_for_read(repo, caller, ref)
            out.append(svc.item_of(s))
            pins.append(s.version_id)
    else:
        assert paper is not None
        doc = svc.doc_for_read(repo, caller, "paper", paper)
        for vid in repo.doc_pins(doc.id):
            v = repo.get_version(vid)
            if v is not None:
                out.append(svc.item_of(v.data, v.version))
                pins.append(vid)
    if not out:
        raise ValidationError("nothing to export: the selection matches no items")
    if len(out) > MAX_EXPORT_ITEMS:
        raise LimitExceeded(f"at most {MAX_EXPORT_ITEMS} items per export")
    return out, pins


def submit_export(repo: Repository, caller: svc.Principal, jobs: JobService,
                  format_name: str, opts: ExportOptions, *, bank: str | None = None,
                  items: Sequence[str] | None = None, paper: str | None = None) -> JobRec:
    """Start writing the selection in ``format_name`` as a job; it keeps the file with its
    warnings (``result["export"]`` names the export)."""
    from quizgen.domain.items import item_to_json_dict
    from quizgen.jobs.kinds import export as export_job

    exp = exporter(format_name)
    chosen, pins = pinned(repo, caller, bank=bank, items=items, paper=paper)
    return jobs.submit(export_job.KIND, svc.require_user(caller), {
        "format": exp.name, "items": [item_to_json_dict(it) for it in chosen],
        "pins": pins, "options": {"strict": opts.strict, "category": opts.category,
                                  "title": opts.title},
    })


def export_doc(repo: Repository, caller: svc.Principal, export_id: str) -> DocRec:
    return svc.doc_for_read(repo, caller, KIND, export_id)


def export_file(repo: Repository, caller: svc.Principal, export_id: str) -> FileRec:
    doc = export_doc(repo, caller, export_id)
    f = repo.doc_file(doc.id, str(doc.body["filename"]))
    if f is None:
        raise NotFoundError("the export has no file")
    return f

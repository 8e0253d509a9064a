"""Item and generator statistics per administration: stored beside the bank, never in it.

Recording an analysis adds one ``administrations`` row and a row per item version and per
generator; the item rows, their versions and content hashes are not touched, so statistics
never change an item's identity. Recording the same paper again (after a key fix, say)
replaces that paper's statistics. :class:`MemoryStatistics` is the fake the core tests use.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime
from typing import TYPE_CHECKING, Any, Protocol

from sqlalchemy import ColumnElement, delete, select
from sqlalchemy.engine import Engine
from sqlalchemy.orm import Session

from quizgen.bank.repository import utcnow
from quizgen.exam.analysis import Analysis, UnitStat

if TYPE_CHECKING:
    from quizgen.domain import Item
    from quizgen.papers.spec import PaperSpec


@dataclass(frozen=True)
class StatRecord:
    administration_id: str
    paper_id: str
    title: str
    created: datetime
    subject: str  # item id, or generator id
    bank: str | None
    content_hash: str | None
    n: int
    facility: float | None
    point_biserial: float | None
    discrimination_27: float | None
    flagged: bool
    flags: tuple[str, ...] = ()
    variants: int = 0
    variant_p: float | None = None
    options: tuple[dict[str, Any], ...] = ()

    def public(self) -> dict[str, Any]:
        return {
            "administration": self.administration_id, "paper_id": self.paper_id,
            "title": self.title, "recorded": self.created.isoformat(), "n": self.n,
            "facility": self.facility, "point_biserial": self.point_biserial,
            "discrimination_27": self.discrimination_27, "flags": list(self.flags),
            "content_hash": self.content_hash, "variants": self.variants,
            "variant_p": self.variant_p, "options": list(self.options),
        }


@dataclass(frozen=True)
class StatSummary:
    """What paper selection reads: the latest measured facility and whether it was flagged."""

    facility: float | None
    flagged: bool
    administrations: int


@dataclass(frozen=True)
class Sitting:
    paper_id: str
    title: str = ""
    source: str = "responses"
    owner_id: int | None = None
    label: str = ""  # distinguishes several sittings of one paper


def administration_id(s: Sitting) -> str:
    return "adm-" + hashlib.sha256(f"{s.paper_id}\x00{s.label}".encode()).hexdigest()[:24]


def _detail(u: UnitStat) -> str:
    return json.dumps({"flags": list(u.flags), "options": [
        {"option": o.option_id, "label": o.label, "correct": o.correct,
         "misconception": o.misconception, "chosen": o.chosen, "rate": o.rate}
        for o in u.options]}, ensure_ascii=False)


Qualify = Callable[[str], str]
"""Bank name as a manifest or spec writes it → the key statistics are filed under
(``OWNER/NAME`` of the bank it names; :func:`quizgen.bank.service.statistics_key`)."""


def _key(bank: str | None, qualify: Qualify | None) -> str | None:
    return qualify(bank) if (bank and qualify is not None) else bank


class StatisticsStore(Protocol):
    def record(self, sitting: Sitting, analysis: Analysis,
               qualify: Qualify | None = None) -> str: ...

    def for_item(self, item_id: str, bank: str | None = None,
                 owner_id: int | None = None) -> list[StatRecord]:
        """Newest first. With ``bank`` (a key): that bank's rows, and rows recorded without
        a bank by ``owner_id`` or by the machine's operator (no owner)."""

    def for_generator(self, generator: str) -> list[StatRecord]: ...

    def for_items(self, item_ids: Sequence[str], bank: str | None = None,
                  owner_id: int | None = None) -> dict[str, list[StatRecord]]:
        """:meth:`for_item` of many items at once (items without rows are left out)."""


IDS_PER_QUERY = 500


def summaries(store: StatisticsStore, current: Mapping[str, str | None],
              bank: str | None = None, owner_id: int | None = None,
              found: Mapping[str, Sequence[StatRecord]] | None = None) -> dict[str, StatSummary]:
    """Item id → summary of its latest administration, counting only statistics of the
    item's current version (``current``: item id → content hash; None accepts any)."""
    out: dict[str, StatSummary] = {}
    if found is None:
        found = store.for_items(list(current), bank, owner_id)
    for item_id, digest in current.items():
        rows = [r for r in found.get(item_id, ())
                if digest is None or r.content_hash in (None, digest)]
        if rows:
            last = rows[0]
            out[item_id] = StatSummary(last.facility, last.flagged, len(rows))
    return out


def generator_summaries(store: StatisticsStore, generators: Iterable[str]) -> dict[str,
                                                                                 StatSummary]:
    out: dict[str, StatSummary] = {}
    for g in generators:
        rows = store.for_generator(g)
        if rows:
            out[g] = StatSummary(rows[0].facility, rows[0].flagged, len(rows))
    return out


class SqlStatistics:
    """The store on the server's database (SQLite or PostgreSQL)."""

    def __init__(self, engine: Engine) -> None:
        self.engine = engine

    def record(self, sitting: Sitting, analysis: Analysis,
               qualify: Qualify | None = None) -> str:
        from quizgen.bank.models import Administration, GeneratorStatistic, ItemStatistic

        adm = administration_id(sitting)
        now = utcnow()
        with Session(self.engine) as s, s.begin():
            s.execute(delete(Administration).where(Administration.id == adm))
            s.execute(delete(ItemStatistic).where(ItemStatistic.administration_id == adm))
            s.execute(delete(GeneratorStatistic)
                      .where(GeneratorStatistic.administration_id == adm))
            s.add(Administration(id=adm, paper_id=sitting.paper_id, title=sitting.title,
                                 source=sitting.source, owner_id=sitting.owner_id,
                                 students=analysis.students, mean=analysis.mean,
                                 sd=analysis.sd, alpha=analysis.alpha, created=now))
            s.flush()
            for u in analysis.units:
                if u.generator is not None and u.item_id is None:
                    vt = u.variant_test
                    s.add(GeneratorStatistic(
                        administration_id=adm, generator=u.generator, n=u.n,
                        variants=vt.variants if vt else 0, facility=u.facility,
                        point_biserial=u.point_biserial, discrimination_27=u.discrimination_27,
                        variant_p=vt.p_value if vt else None, flagged=bool(u.flags),
                        detail=_detail(u), created=now))
                elif u.item_id is not None:
                    s.add(ItemStatistic(
                        administration_id=adm, bank=_key(u.bank, qualify), item_id=u.item_id,
                        content_hash=u.version, n=u.n, facility=u.facility,
                        point_biserial=u.point_biserial, discrimination_27=u.discrimination_27,
                        flagged=bool(u.flags), detail=_detail(u), created=now))
        return adm

    def for_item(self, item_id: str, bank: str | None = None,
                 owner_id: int | None = None) -> list[StatRecord]:
        return self.for_items([item_id], bank, owner_id).get(item_id, [])

    def for_items(self, item_ids: Sequence[str], bank: str | None = None,
                  owner_id: int | None = None) -> dict[str, list[StatRecord]]:
        from quizgen.bank.models import Administration, ItemStatistic

        out: dict[str, list[StatRecord]] = {}
        ids = list(dict.fromkeys(item_ids))
        if not ids:
            return out
        with Session(self.engine) as s:
            for k in range(0, len(ids), IDS_PER_QUERY):
                q = (select(ItemStatistic, Administration)
                     .join(Administration,
                           Administration.id == ItemStatistic.administration_id)
                     .where(ItemStatistic.item_id.in_(ids[k:k + IDS_PER_QUERY])))
                if bank is not None:
                    mine: ColumnElement[bool] = Administration.owner_id.is_(None)
                    if owner_id is not None:
                        mine = mine | (Administration.owner_id == owner_id)
                    q = q.where((ItemStatistic.bank == bank)
                                | (ItemStatistic.bank.is_(None) & mine))
                q = q.order_by(ItemStatistic.created.desc(), ItemStatistic.id.desc())
                for st, adm in s.execute(q).all():
                    out.setdefault(st.item_id, []).append(
                        _record(st, adm, st.item_id, st.bank, st.content_hash))
        return out

    def for_generator(self, generator: str) -> list[StatRecord]:
        from quizgen.bank.models import Administration, GeneratorStatistic

        q = (select(GeneratorStatistic, Administration)
             .join(Administration, Administration.id == GeneratorStatistic.administration_id)
             .where(GeneratorStatistic.generator == generator)
             .order_by(GeneratorStatistic.created.desc(), GeneratorStatistic.id.desc()))
        with Session(self.engine) as s:
            return [_record(st, adm, st.generator, None, None, st.variants, st.variant_p)
                    for st, adm in s.execute(q).all()]


def _record(st: Any, adm: Any, subject: str, bank: str | None, digest: str | None,
            variants: int = 0, variant_p: float | None = None) -> StatRecord:
    detail = json.loads(st.detail or "{}")
    return StatRecord(
        administration_id=adm.id, paper_id=adm.paper_id, title=adm.title, created=st.created,
        subject=subject, bank=bank, content_hash=digest, n=st.n, facility=st.facility,
        point_biserial=st.point_biserial, discrimination_27=st.discrimination_27,
        flagged=st.flagged, flags=tuple(detail.get("flags", ())), variants=variants,
        variant_p=variant_p, options=tuple(detail.get("options", ())))


@dataclass
class MemoryStatistics:
    """In-memory fake with the same behaviour (newest first, re-recording replaces)."""

    rows: dict[str, list[StatRecord]] = field(default_factory=dict)  # administration → rows
    gens: dict[str, list[StatRecord]] = field(default_factory=dict)
    owners: dict[str, int | None] = field(default_factory=dict)  # administration → owner
    clock: int = 0

    def record(self, sitting: Sitting, analysis: Analysis,
               qualify: Qualify | None = None) -> str:
        from datetime import timedelta

        adm = administration_id(sitting)
        self.clock += 1
        now = utcnow() + timedelta(microseconds=self.clock)
        items: list[StatRecord] = []
        gens: list[StatRecord] = []
        for u in analysis.units:
            detail = json.loads(_detail(u))
            rec = StatRecord(
                administration_id=adm, paper_id=sitting.paper_id, title=sitting.title,
                created=now, subject=u.generator if u.item_id is None and u.generator
                else (u.item_id or ""), bank=_key(u.bank, qualify), content_hash=u.version,
                n=u.n,
                facility=u.facility, point_biserial=u.point_biserial,
                discrimination_27=u.discrimination_27, flagged=bool(u.flags),
                flags=tuple(u.flags), options=tuple(detail["options"]),
                variants=u.variant_test.variants if u.variant_test else 0,
                variant_p=u.variant_test.p_value if u.variant_test else None)
            (gens if u.item_id is None and u.generator else items).append(rec)
        self.rows[adm] = items
        self.gens[adm] = gens
        self.owners[adm] = sitting.owner_id
        return adm

    def _newest(self, rows: Iterable[StatRecord]) -> list[StatRecord]:
        return sorted(rows, key=lambda r: r.created, reverse=True)

    def for_item(self, item_id: str, bank: str | None = None,
                 owner_id: int | None = None) -> list[StatRecord]:
        def fits(r: StatRecord) -> bool:
            if bank is None or r.bank == bank:
                return True
            return r.bank is None and self.owners.get(r.administration_id) in (None, owner_id)

        return self._newest(r for rows in self.rows.values() for r in rows
                            if r.subject == item_id and fits(r))

    def for_generator(self, generator: str) -> list[StatRecord]:
        return self._newest(r for rows in self.gens.values() for r in rows
                            if r.subject == generator)

    def for_items(self, item_ids: Sequence[str], bank: str | None = None,
                  owner_id: int | None = None) -> dict[str, list[StatRecord]]:
        out: dict[str, list[StatRecord]] = {}
        for item_id in dict.fromkeys(item_ids):
            rows = self.for_item(item_id, bank, owner_id)
            if rows:
                out[item_id] = rows
        return out


def statistics_for_spec(store: StatisticsStore | None, spec: PaperSpec,
                        candidates: Mapping[str, Sequence[Item]], qualify: Qualify | None = None,
                        owner_id: int | None = None) -> dict[str, StatSummary]:
    """The measured statistics a spec's ``facility``/``avoid_flagged`` sections read (none
    when no section asks, or there is no database); ``qualify`` files a section's bank name
    under its owner's key, as recording did."""
    from quizgen.domain import item_content_hash

    out: dict[str, StatSummary] = {}
    if store is None:
        return out
    for sec in spec.sections:
        if sec.bank is None or not (sec.facility or sec.avoid_flagged):
            continue
        current = {it.id: item_content_hash(it) for it in candidates.get(sec.bank, ())}
        out.update(summaries(store, current, _key(sec.bank, qualify), owner_id))
    return out


def store_for(repo: object) -> StatisticsStore:
    """The statistics store beside a bank repository (SQL engine, or an attached fake)."""
    engine = getattr(repo, "engine", None)
    if engine is not None:
        return SqlStatistics(engine)
    store = getattr(repo, "_statistics", None)
    if store is None:
        store = MemoryStatistics()
        repo._statistics = store  # type: ignore[attr-defined]
    return store


__all__ = ["MemoryStatistics", "Qualify", "Sitting", "SqlStatistics", "StatRecord", "StatSummary",
           "StatisticsStore", "administration_id", "generator_summaries", "statistics_for_spec",
           "store_for", "summaries"]

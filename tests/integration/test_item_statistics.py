"""Statistics per administration on SQLite and PostgreSQL (and the in-memory fake): recorded,
read back newest first, replaced on re-recording, shown by ``bank show`` and ``GET
/v1/items/{ref}``, used by paper specs — and never changing an item's identity or hash."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from quizgen.assemble import assemble
from quizgen.bank import service as svc
from quizgen.bank.sql import SqlRepository
from quizgen.bank.statistics import (
    MemoryStatistics,
    Sitting,
    SqlStatistics,
    StatisticsStore,
    statistics_for_spec,
    summaries,
)
from quizgen.cli import app
from quizgen.domain import Item, item_content_hash
from quizgen.errors import AssemblyError
from quizgen.exam.analysis import Analysis, OptionInfo, Responses, UnitInfo, analyse
from quizgen.papers.spec import PaperSpec
from quizgen.settings import get_settings
from tests.exam_support import shipped_items
from tests.integration.conftest import Api

BANK = "mini"


def _items() -> list[Item]:
    return [i for i in shipped_items() if i.type == "single_choice"][:8]


def _analysis(items: list[Item], seed: int, wrong_key: str | None = None) -> Analysis:
    """Students of rising ability; item k is easier for larger k; ``wrong_key`` flagged."""
    rng = np.random.default_rng(seed)
    n = 60
    ability = np.sort(rng.normal(size=n))
    units, cols, picks = [], [], []
    for k, it in enumerate(items):
        opts = tuple(OptionInfo(str(j + 1), "ABCD"[j], o.correct, o.misconception)
                     for j, o in enumerate(it.options))  # type: ignore[attr-defined]
        units.append(UnitInfo(key=it.id, item_id=it.id, generator=None, kind="single",
                              max_marks=1.0, options=opts, version=item_content_hash(it),
                              label=it.id, bank=BANK))
        easy = 0.3 + 0.3 * k
        right = rng.random(n) < 1 / (1 + np.exp(-(ability + easy)))
        key = next(str(j + 1) for j, o in enumerate(it.options) if o.correct)  # type: ignore[attr-defined]
        wrong = [str(j + 1) for j, o in enumerate(it.options) if not o.correct]  # type: ignore[attr-defined]
        if it.id == wrong_key:
            right = ability < 0  # the strong students choose another option
        cols.append(right.astype(float))
        other = rng.integers(len(wrong), size=n)
        picks.append([(key,) if r else (wrong[other[i]],) for i, r in enumerate(right)])
    scores = np.array(cols).T
    data = Responses(students=[f"S{i}" for i in range(n)], units=units, scores=scores,
                     totals=scores.sum(axis=1),
                     choices=[[picks[k][i] for k in range(len(items))] for i in range(n)])
    return analyse(data)


def _stores(repo: SqlRepository) -> list[StatisticsStore]:
    return [SqlStatistics(repo.engine), MemoryStatistics()]


def test_record_read_replace_and_keep_sittings_apart(sql_repo: SqlRepository) -> None:
    items = _items()
    first, second = _analysis(items, 1), _analysis(items, 2, wrong_key=items[0].id)
    for store in _stores(sql_repo):
        a1 = store.record(Sitting(paper_id="P1", title="Test 1"), first)
        rows = store.for_item(items[0].id, BANK)
        assert len(rows) == 1 and rows[0].administration_id == a1
        u = next(u for u in first.units if u.item_id == items[0].id)
        assert rows[0].facility == pytest.approx(u.facility)
        assert rows[0].point_biserial == pytest.approx(u.point_biserial)
        assert rows[0].content_hash == item_content_hash(items[0])
        assert [o["option"] for o in rows[0].options] == [o.option_id for o in u.options]
        # the same paper again (after a key fix, say): replaced, not added
        assert store.record(Sitting(paper_id="P1", title="Test 1"), second) == a1
        rows = store.for_item(items[0].id, BANK)
        assert len(rows) == 1 and rows[0].flagged
        # another sitting: kept, newest first
        a2 = store.record(Sitting(paper_id="P1", label="resit"), first)
        rows = store.for_item(items[0].id, BANK)
        assert [r.administration_id for r in rows] == [a2, a1]
        assert store.for_item(items[0].id, "other-bank") == []
        summary = summaries(store, {it.id: item_content_hash(it) for it in items}, BANK)
        assert summary[items[0].id].administrations == 2
        assert not summary[items[0].id].flagged  # the latest sitting did not flag it
        # statistics of another version of the item do not count for the current one
        assert summaries(store, {items[0].id: "0" * 64}, BANK) == {}


def test_statistics_never_change_an_items_identity(sql_repo: SqlRepository) -> None:
    items = _items()
    svc.import_into(BANK, items, repo=sql_repo)
    bank = svc.resolve_bank(sql_repo, svc.OPERATOR, BANK)
    before = {it.id: sql_repo.get_item(bank.id, it.id) for it in items}
    SqlStatistics(sql_repo.engine).record(Sitting(paper_id="P1"), _analysis(items, 3))
    for it in items:
        after = sql_repo.get_item(bank.id, it.id)
        assert after is not None and before[it.id] is not None
        assert after.content_hash == before[it.id].content_hash
        assert after.version == before[it.id].version
        assert after.data == before[it.id].data
        assert item_content_hash(svc.item_of(after)) == item_content_hash(it)


def _spec(**section: object) -> PaperSpec:
    return PaperSpec.model_validate({"title": "T", "seed": 3, "sections": [
        {"bank": BANK, "count": 2, **section}]})


def test_specs_select_by_measured_facility_and_avoid_flagged() -> None:
    items = _items()
    store = MemoryStatistics()
    analysis = _analysis(items, 4, wrong_key=items[5].id)
    store.record(Sitting(paper_id="P1"), analysis)
    fac = {u.item_id: u.facility for u in analysis.units}
    flagged = {u.item_id for u in analysis.units if u.flags}
    assert items[5].id in flagged
    lo, hi = sorted(fac.values())[2], sorted(fac.values())[5]
    spec = _spec(facility=[lo, hi], count=3)
    stats = statistics_for_spec(store, spec, {BANK: items})
    paper = assemble(spec, {BANK: items}, statistics=stats)
    chosen = {q.source.id for q in paper.sets[0].questions}
    assert chosen <= {i for i, f in fac.items() if f is not None and lo <= f <= hi}
    avoid = _spec(avoid_flagged=True, count=len(items) - len(flagged))
    paper = assemble(avoid, {BANK: items}, statistics=statistics_for_spec(store, avoid,
                                                                          {BANK: items}))
    assert {q.source.id for q in paper.sets[0].questions} == {i.id for i in items} - flagged
    with pytest.raises(AssemblyError, match="only 0 match"):
        assemble(_spec(facility=[0.0, 0.5]), {BANK: items}, statistics={})
    with pytest.raises(ValueError, match="range"):
        _spec(facility=[0.8, 0.2])


def test_api_item_shows_its_statistics_to_those_who_can_read_it(api: Api) -> None:
    items = [i for i in shipped_items() if i.type == "single_choice"][:8]
    analysis = _analysis(items, 5)
    adm = SqlStatistics(api.repo.engine).record(Sitting(paper_id="P9", title="Mid-term"),
                                                analysis)
    ref = f"classical-mechanics:{items[0].id}"
    r = api.client.get(f"/v1/items/{ref}", headers=api.h("alice"))
    assert r.status_code == 200, r.text
    body = before = r.json()
    # statistics recorded for bank "mini" are not this bank's
    assert "statistics" not in body
    SqlStatistics(api.repo.engine).record(
        Sitting(paper_id="P9", title="Mid-term"), _analysis_for_bank(items, "classical-mechanics"),
        lambda name: svc.statistics_key(api.repo, svc.OPERATOR, name))  # as analyse --record
    body = api.client.get(f"/v1/items/{ref}", headers=api.h("alice")).json()
    assert body["statistics"][0]["administration"] == adm
    assert body["statistics"][0]["content_hash"] == item_content_hash(items[0])
    assert body["content_hash"] == before["content_hash"] and body["item"] == before["item"]
    assert api.client.get("/v1/items/classical-mechanics:no-such", headers=api.h("alice")
                          ).status_code == 404


def _analysis_for_bank(items: list[Item], bank: str) -> Analysis:
    a = _analysis(items, 5)
    from dataclasses import replace

    return replace(a, units=tuple(replace(u, bank=bank) for u in a.units))


def test_cli_record_then_bank_show_and_paper_build(db_url: str, tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("QUIZGEN_DATABASE_URL", db_url)
    monkeypatch.setenv("QUIZGEN_DATA_DIR", str(tmp_path / "data"))
    get_settings.cache_clear()
    try:
        items = _items()
        repo = SqlRepository.from_url(db_url)
        svc.import_into(BANK, items, repo=repo)
        SqlStatistics(repo.engine).record(Sitting(paper_id="P1", title="Quiz"),
                                          _analysis(items, 6, wrong_key=items[2].id),
                                          lambda name: svc.statistics_key(repo, svc.OPERATOR,
                                                                          name))
        repo.engine.dispose()
        r = CliRunner().invoke(app, ["bank", "show", BANK])
        assert r.exit_code == 0, r.output
        assert r.stdout.count("statistics: p=") == len(items)
        assert "flagged: " in r.stdout and "(P1, " in r.stdout
        r = CliRunner().invoke(app, ["bank", "show", BANK, "--json", "--stats"])
        docs = json.loads(r.stdout)
        assert all(d["statistics"][0]["paper_id"] == "P1" for d in docs)
        r = CliRunner().invoke(app, ["bank", "show", BANK, "--json"])
        assert all("statistics" not in d for d in json.loads(r.stdout))
        spec = tmp_path / "spec.yaml"
        spec.write_text(f"title: T\nseed: 1\nsections:\n  - bank: {BANK}\n    count: "
                        f"{len(items) - 1}\n    avoid_flagged: true\n", encoding="utf-8")
        r = CliRunner().invoke(app, ["paper", "build", str(spec), "--out", str(tmp_path / "o"),
                                     "--no-html", "--json"])
        assert r.exit_code == 0, r.output
        manifest = json.loads((tmp_path / "o" / "manifest.json").read_text())
        used = {q["item_id"] for q in manifest["sets"][0]["questions"]}
        assert items[2].id not in used and len(used) == len(items) - 1
    finally:
        get_settings.cache_clear()


def test_two_owners_banks_of_one_name_keep_their_statistics_apart(api: Api) -> None:
    """Statistics are filed under OWNER/NAME: alice's class results never show on olga's
    item of the same id in her bank of the same name, nor steer her paper selection."""
    items = _items()
    for who in ("alice", "olga"):
        r = api.client.post("/v1/banks", json={"name": BANK, "title": f"{who}'s"},
                            headers=api.h(who))
        assert r.status_code == 201, r.text
        for it in items:
            r = api.client.post(f"/v1/banks/{BANK}/items", json=json.loads(it.model_dump_json()),
                                headers=api.h(who))
            assert r.status_code in (200, 201), r.text
    alice = svc.Principal.of(api.repo.user_by_name("alice"))  # type: ignore[arg-type]
    olga = svc.Principal.of(api.repo.user_by_name("olga"))  # type: ignore[arg-type]
    store = SqlStatistics(api.repo.engine)
    store.record(Sitting(paper_id="PA", title="Alice's test", owner_id=alice.user_id),
                 _analysis(items, 3, wrong_key=items[0].id),
                 lambda name: svc.statistics_key(api.repo, alice, name))
    ref = f"{BANK}:{items[0].id}"
    mine = api.client.get(f"/v1/items/{ref}", headers=api.h("alice")).json()
    assert mine["statistics"][0]["paper_id"] == "PA"
    theirs = api.client.get(f"/v1/items/{ref}", headers=api.h("olga")).json()
    assert "statistics" not in theirs
    spec = PaperSpec.model_validate({"title": "T", "sections": [
        {"bank": BANK, "count": 2, "avoid_flagged": True}]})
    cands = {BANK: items}
    assert items[0].id in statistics_for_spec(
        store, spec, cands, lambda name: svc.statistics_key(api.repo, alice, name),
        alice.user_id)
    assert statistics_for_spec(store, spec, cands,
                               lambda name: svc.statistics_key(api.repo, olga, name),
                               olga.user_id) == {}

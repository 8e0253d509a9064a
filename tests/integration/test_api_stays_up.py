"""The service stays up when one user sends something hostile: user expressions are evaluated
only in limited workers, work past its time box is stopped (not abandoned) and cleaned up,
stored poison cannot break listings, and concurrent edits of one item all land."""

from __future__ import annotations

import concurrent.futures
import os
import tempfile
import time
from pathlib import Path
from typing import Any

import pytest

from quizgen.bank import service as svc
from tests.integration.conftest import Api
from tests.integration.test_api_hostile import assert_4xx

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "generators"
SHIPPED_GEN = Path(svc.__file__).resolve().parent.parent / "generators" / "yaml"
SHO = (SHIPPED_GEN / "sho-period.yaml").read_text().replace(
    "id: oscillator.period-declarative", "id: yaml.sho-period").replace(
    "aliases: [yaml.sho-period]\n", "")  # an upload may not take a built-in's id or alias


def no_children_left() -> bool:
    """Every worker this process forked has been reaped."""
    try:
        os.waitpid(-1, os.WNOHANG)
    except ChildProcessError:
        return True
    return False


def forever(*args: Any) -> Any:
    """Work that never ends (what a hostile import or layout once did in a thread)."""
    out_dir = next((a for a in args if isinstance(a, Path)), None)
    if out_dir is not None:
        (out_dir / "half-written.pdf").write_bytes(b"%PDF-")
    while True:
        pass


def test_paper_build_past_its_time_box_is_killed_and_its_files_removed(
        api: Api, monkeypatch: pytest.MonkeyPatch) -> None:
    import quizgen.jobs.kinds.paper as papers

    monkeypatch.setattr(papers, "build_part", forever)
    api.settings.request_timeout_seconds = 1.0
    r = api.client.post("/v1/papers", json={"title": "t", "sections": [
        {"bank": "classical-mechanics", "count": 1}]}, headers=api.h("alice"))
    assert r.status_code == 503 and r.json()["type"].endswith("/timeout"), r.text
    assert "stopped" in r.json()["detail"]
    assert no_children_left()
    assert list((api.settings.data_dir / "tmp").iterdir()) == []


def test_import_and_export_past_their_time_box_are_killed(
        api: Api, monkeypatch: pytest.MonkeyPatch) -> None:
    import quizgen.jobs.kinds.export as exports
    import quizgen.jobs.kinds.imports as imports

    monkeypatch.setattr(imports, "read_import", forever)
    monkeypatch.setattr(exports, "write_export", forever)
    api.settings.request_timeout_seconds = 1.0
    assert api.client.post("/v1/banks", json={"name": "mine", "title": "M"},
                           headers=api.h("alice")).status_code == 201
    r = api.client.post("/v1/imports", data={"format": "json", "bank": "mine"},
                        files={"file": ("x.json", b"[]", "application/json")},
                        headers=api.h("alice"))
    assert r.status_code == 503, r.text
    r = api.client.post("/v1/exports", json={"bank": "classical-mechanics", "format": "gift"},
                        headers=api.h("alice"))
    assert r.status_code == 503, r.text
    assert no_children_left()


MARK = "quizgen-killed-worker-"


def forever_with_a_temp_file(*args: Any) -> Any:
    """Work that leaves a temporary file behind, then never ends."""
    fd, _ = tempfile.mkstemp(prefix=MARK)
    os.write(fd, b"half-written")
    os.close(fd)
    while True:
        pass


def _left_behind() -> list[Path]:
    return [p for p in Path(tempfile.gettempdir()).rglob(f"{MARK}*")]


def test_killed_import_and_export_workers_leave_no_temporary_files(
        api: Api, monkeypatch: pytest.MonkeyPatch) -> None:
    import quizgen.jobs.kinds.export as exports
    import quizgen.jobs.kinds.imports as imports

    monkeypatch.setattr(imports, "read_import", forever_with_a_temp_file)
    monkeypatch.setattr(exports, "write_export", forever_with_a_temp_file)
    api.settings.request_timeout_seconds = 1.5
    before = _left_behind()
    assert api.client.post("/v1/banks", json={"name": "mine", "title": "M"},
                           headers=api.h("alice")).status_code == 201
    r = api.client.post("/v1/imports", data={"format": "json", "bank": "mine"},
                        files={"file": ("x.json", b"[]", "application/json")},
                        headers=api.h("alice"))
    assert r.status_code == 503, r.text
    r = api.client.post("/v1/exports", json={"bank": "classical-mechanics", "format": "gift"},
                        headers=api.h("alice"))
    assert r.status_code == 503, r.text
    assert no_children_left()
    assert _left_behind() == before


def hog(*args: Any) -> Any:
    """Work that asks for more memory than the test lets a worker have, but less than the
    default cap (so the setting is what stops it). A hostile export once grew the server
    from 4.2 to 17.5 GB."""
    return len(bytearray(768 * 1024**2))


def test_import_and_export_past_their_memory_cap_are_stopped(
        api: Api, monkeypatch: pytest.MonkeyPatch) -> None:
    """``QUIZGEN_WORKER_MEMORY_MB`` caps the worker: a clear 413, nothing stored, no worker
    left, and the server process itself does not grow."""
    import resource

    import quizgen.jobs.kinds.export as exports
    import quizgen.jobs.kinds.imports as imports

    monkeypatch.setattr(imports, "read_import", hog)
    monkeypatch.setattr(exports, "write_export", hog)
    api.settings.worker_memory_mb = 64
    assert api.client.post("/v1/banks", json={"name": "mine", "title": "M"},
                           headers=api.h("alice")).status_code == 201
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    r = api.client.post("/v1/imports", data={"format": "json", "bank": "mine"},
                        files={"file": ("x.json", b"[]", "application/json")},
                        headers=api.h("alice"))
    assert_4xx(r, 413)
    assert "memory" in r.json()["detail"], r.json()
    r = api.client.post("/v1/exports", json={"bank": "classical-mechanics", "format": "gift"},
                        headers=api.h("alice"))
    assert_4xx(r, 413)
    assert "memory" in r.json()["detail"], r.json()
    assert api.client.get("/v1/banks/mine", headers=api.h("alice")).json()["items"] == 0
    assert no_children_left()
    grown_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - peak
    assert grown_kib < 256 * 1024  # the 768 MiB were asked for in the worker, not here


def test_hostile_generators_beside_ordinary_traffic(api: Api) -> None:
    """Bounded, untimed version of ``benchmarks/soak.py``: while hostile generators are
    evaluated (each until its worker is killed), every ordinary request succeeds and
    /healthz answers; afterwards no worker is left."""
    hostile = [(FIXTURES / "hostile-slow-solve.yaml").read_text(),
               SHO.replace("id: yaml.sho-period", "id: u.slow-distractor").replace(
                   "distractors:", "constraints: ['exp(exp(exp(exp(1000)))) > 0']\ndistractors:")]

    def upload(k: int) -> int:
        r = api.client.post("/v1/generators", json={"source": hostile[k % 2],
                                                    "filename": f"h{k}.yaml"},
                            headers=api.h("vic"))
        return r.status_code

    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        pending = [pool.submit(upload, k) for k in range(6)]
        ordinary = []
        while not all(f.done() for f in pending) or len(ordinary) < 30:
            h = api.h("alice")
            ordinary.append(api.client.get("/healthz").status_code)
            ordinary.append(api.client.get("/v1/items", params={
                "bank": "classical-mechanics", "limit": 5}, headers=h).status_code)
            ordinary.append(api.client.post("/v1/generators/atwood.acceleration/variants",
                                            json={"seed": len(ordinary), "count": 2},
                                            headers=h).status_code)
            assert len(ordinary) < 3000, "the hostile uploads never finished"
        codes = [f.result(timeout=60) for f in pending]
    assert set(ordinary) == {200}, ordinary
    assert all(400 <= c < 500 for c in codes), codes
    assert api.client.get("/healthz").status_code == 200
    assert no_children_left()


# ---------------------------------------------------------------- stored poison


def test_poisoned_generator_cannot_break_the_listing_and_can_be_deleted(api: Api) -> None:
    """A generator stored before its text was checked (a lone surrogate in its title):
    listing still answers 200 for everyone, after a restart too, and its owner deletes it."""
    alice = api.repo.user_by_name("alice")
    assert alice is not None
    poison = SHO.replace("id: yaml.sho-period", "id: u.poison").replace(
        "title: ", 'title: "\\ud800" #', 1)
    api.repo.add_doc("generator", alice.id, "u.poison", {"source": poison, "filename": "p.yaml"},
                     visibility="public")
    for who in ("alice", "vic", None):
        r = api.client.get("/v1/generators", headers=api.h(who))
        assert r.status_code == (401 if who is None else 200), r.text
    assert api.client.get("/v1/generators/u.poison", headers=api.h("vic")).status_code < 500

    from fastapi.testclient import TestClient

    from quizgen.api.app import create_app

    restarted = TestClient(create_app(api.settings, api.repo), raise_server_exceptions=False)
    assert restarted.get("/v1/generators", headers=api.h("vic")).status_code == 200
    assert_4xx(api.client.delete("/v1/generators/u.poison", headers=api.h("vic")), 404)
    assert api.client.delete("/v1/generators/u.poison", headers=api.h("alice")).status_code == 204
    assert api.repo.doc_by_name("generator", "u.poison") is None
    assert_4xx(api.client.delete("/v1/generators/u.poison", headers=api.h("alice")), 404)
    assert_4xx(api.client.delete("/v1/generators/atwood.acceleration",
                                 headers=api.h("admin")), 404)


def test_uploaded_generator_is_listed_from_its_description(api: Api) -> None:
    """Listing compiles nothing: what an upload showed is stored with it."""
    r = api.client.post("/v1/generators", json={"source": SHO.replace(
        "id: yaml.sho-period", "id: u.listed")}, headers=api.h("alice"))
    assert r.status_code == 201, r.text
    doc = api.repo.doc_by_name("generator", "u.listed")
    assert doc is not None and doc.body["described"]["title"] == r.json()["title"]
    listed = [g for g in api.client.get("/v1/generators", headers=api.h("alice")).json()[
        "generators"] if g["id"] == "u.listed"]
    assert listed == [r.json()]


# ---------------------------------------------------------------- concurrent edits


def test_concurrent_edits_of_one_item_all_land(api: Api) -> None:
    """Edits without ``expected_version`` queue on both databases (PostgreSQL once refused
    44 of 100 with 409 "conflicting write")."""
    h = api.h("alice")
    assert api.client.post("/v1/banks", json={"name": "busy", "title": "B"},
                           headers=h).status_code == 201
    assert api.client.post("/v1/banks/busy/items", json={"type": "essay", "stem": "v0",
                                                          "id": "hot"},
                           headers=h).status_code == 201

    def edit(k: int) -> int:
        r = api.client.patch("/v1/items/busy:hot", json={"changes": {"stem": f"edit {k}"}},
                             headers=h)
        return r.status_code

    with concurrent.futures.ThreadPoolExecutor(16) as pool:
        codes = list(pool.map(edit, range(100)))
    assert codes == [200] * 100, sorted(set(codes))
    item = api.client.get("/v1/items/busy:hot", headers=h).json()
    assert item["version"] == 101
    assert len(api.client.get("/v1/items/busy:hot/versions", headers=h).json()["versions"]) == 101


# ---------------------------------------------------------------- bank names


def test_sharing_answers_alike_for_known_and_unknown_users(api: Api) -> None:
    h = api.h("alice")
    assert api.client.post("/v1/banks", json={"name": "secretive", "title": "S"},
                           headers=h).status_code == 201
    known = api.client.post("/v1/banks/secretive/shares", json={"user": "vic"}, headers=h)
    unknown = api.client.post("/v1/banks/secretive/shares", json={"user": "nobody-here"},
                              headers=h)
    assert known.status_code == unknown.status_code == 201
    assert known.json().keys() == unknown.json().keys()
    shares = api.client.get("/v1/banks/secretive/shares", headers=h).json()["shares"]
    assert [s["user"] for s in shares] == ["vic"]  # nothing is granted to a name with no user


# ---------------------------------------------------------------- import --into


def test_import_into_a_new_bank_is_one_transaction(api: Api,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """Interrupted midway (here: the item insert fails), it leaves no empty bank."""
    from quizgen.bank.sql import SqlRepository
    from quizgen.domain import parse_item

    items = [parse_item({"type": "essay", "stem": f"q{k}"}) for k in range(50)]

    def broken(*args: Any, **kwargs: Any) -> int:
        raise RuntimeError("killed midway")

    monkeypatch.setattr(SqlRepository, "_add_items", broken)
    with pytest.raises(RuntimeError):
        svc.import_into("half-made", items, repo=api.repo)
    assert api.repo.banks_named("half-made") == []
    monkeypatch.undo()
    summary = svc.import_into("half-made", items, repo=api.repo)
    rec = svc.resolve_bank(api.repo, svc.OPERATOR, "half-made")
    assert summary.added == 50 and rec is not None and api.repo.count_items(rec.id) == 50


def test_workers_do_not_outlive_a_burst(api: Api) -> None:
    """Many time-boxed workers in a row: each is reaped (no zombies pile up)."""
    from quizgen.api.limits import Timeout, run_stoppable

    start = time.monotonic()
    for _ in range(5):
        with pytest.raises(Timeout):
            run_stoppable(0.2, forever)
    assert no_children_left()
    assert time.monotonic() - start < 60  # a guard against a hang, not a speed target

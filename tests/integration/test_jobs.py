"""The job contract, on every runner: the embedded pool, Celery on Redis, Celery on RabbitMQ.

The Celery cases start two real ``quizgen worker`` processes on a queue of their own (Redis:
a database number and queue name of this run; RabbitMQ: a queue name of this run), sharing
the test's database and file store. Brokers that cannot be reached skip with the reason, or
fail when ``CI=true``.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from quizgen.bank.sql import SqlRepository
from quizgen.jobs.store import JobRec
from tests.integration.conftest import _PG_REPO, Api, _truncate
from tests.integration.jobs_support import Workers, broker_settings

PROBLEM = "application/problem+json"
SMALL = {"title": "Jobs", "sets": 2, "seed": 11,
         "sections": [{"bank": "classical-mechanics", "count": 2}]}


class JobsApi(Api):
    """:class:`Api` whose jobs run on the given runner's broker (or the embedded pool)."""

    def __init__(self, url: str, tmp: Path, extra: dict[str, Any]) -> None:
        self._extra = extra
        self.workers: Workers | None = None
        super().__init__(url, tmp)

    def make_settings(self, **kw: Any) -> Any:
        return super().make_settings(**{**kw, **self._extra})

    def job(self, who: str, job_id: str) -> dict[str, Any]:
        r = self.client.get(f"/v1/jobs/{job_id}", headers=self.h(who))
        assert r.status_code == 200, r.text
        body: dict[str, Any] = r.json()
        return body

    def until_finished(self, who: str, job_id: str, seconds: float = 240) -> dict[str, Any]:
        deadline = time.monotonic() + seconds
        while True:
            body = self.job(who, job_id)
            if body["state"] in ("succeeded", "failed", "cancelled"):
                return body
            assert time.monotonic() < deadline, f"job still {body['state']}: {body}"
            time.sleep(0.1)


COMBOS = [("embedded", "sqlite"), ("embedded", "postgresql"), ("redis", "postgresql"),
          ("amqp", "postgresql")]  # workers on other machines share a server database
_WORKERS: dict[str, tuple[dict[str, Any], Workers]] = {}


@pytest.fixture(scope="module", autouse=True)
def _stop_workers() -> Iterator[None]:
    yield
    for _, workers in _WORKERS.values():
        workers.stop()
    _WORKERS.clear()


def _workers(name: str, store: Path) -> tuple[dict[str, Any], Workers]:
    if name not in _WORKERS:
        extra = broker_settings(name, store)
        _WORKERS[name] = (extra, Workers(extra))
    return _WORKERS[name]


def _url(request: pytest.FixtureRequest, db: str, tmp_path: Path) -> str:
    if db == "sqlite":
        from quizgen.db import upgrade

        url = f"sqlite:///{tmp_path / 'quizgen.sqlite3'}"
        upgrade(url)
        return url
    url = str(request.getfixturevalue("pg_session_url"))
    _truncate(_PG_REPO.setdefault(url, SqlRepository.from_url(url)))
    return url


def jobs_api(request: pytest.FixtureRequest, tmp_path: Path,
             tmp_path_factory: pytest.TempPathFactory, **settings: Any) -> Iterator[JobsApi]:
    """The app on ``request.param``'s (runner, database), two real workers for a broker."""
    name, db = request.param
    extra: dict[str, Any] = {}
    workers = None
    if name != "embedded":
        extra, workers = _workers(name, tmp_path_factory.mktemp(f"store-{name}"))
    url = _url(request, db, tmp_path)
    a = JobsApi(url, tmp_path, {**extra, **settings})
    a.workers = workers
    if workers is not None:
        workers.ensure(url, count=2)
    with a.client:
        yield a
    a.app.state.jobs.close()
    a.repo.engine.dispose()


@pytest.fixture(params=COMBOS, ids=[f"{r}-{d}" for r, d in COMBOS])
def japi(request: pytest.FixtureRequest, tmp_path: Path,
         tmp_path_factory: pytest.TempPathFactory) -> Iterator[JobsApi]:
    yield from jobs_api(request, tmp_path, tmp_path_factory)


def test_respond_async_then_follow_the_job_to_its_paper(japi: JobsApi) -> None:
    c, alice = japi.client, japi.h("alice")
    r = c.post("/v1/papers", json=SMALL, headers={**alice, "Prefer": "respond-async"})
    assert r.status_code == 202, r.text
    body = r.json()
    assert set(body) >= {"id", "kind", "state", "progress", "links"}
    assert body["kind"] == "paper" and body["state"] in ("queued", "running")
    assert r.headers["Location"] == f"/v1/jobs/{body['id']}" == body["links"]["self"]
    assert r.headers["Preference-Applied"] == "respond-async"
    assert body["progress"]["total"] == 3  # two sets and the paper's own files
    done = japi.until_finished("alice", body["id"])
    assert done["state"] == "succeeded", done
    assert done["progress"]["done"] == done["progress"]["total"] == 3
    assert done["started"] and done["finished"] and done["error"] is None
    paper = c.get(done["links"]["paper"], headers=alice)
    assert paper.status_code == 200 and paper.json()["sets"] == ["A", "B"]
    for name in paper.json()["files"]:
        via_job = c.get(f"/v1/jobs/{body['id']}/files/{name}", headers=alice)
        via_paper = c.get(f"/v1/papers/{paper.json()['id']}/files/{name}", headers=alice)
        assert via_job.status_code == 200 and via_job.content == via_paper.content, name
    listed = c.get("/v1/jobs", headers=alice).json()["jobs"]
    assert [j["id"] for j in listed] == [body["id"]]
    # owned: another instructor sees nothing, anonymous callers need a key
    vic = japi.h("vic")
    for method, path in (("GET", f"/v1/jobs/{body['id']}"),
                         ("DELETE", f"/v1/jobs/{body['id']}"),
                         ("GET", f"/v1/jobs/{body['id']}/files/key-A.pdf"),
                         ("POST", f"/v1/jobs/{body['id']}/retry")):
        r = c.request(method, path, headers=vic)
        assert r.status_code == 404 and r.headers["content-type"].startswith(PROBLEM), r.text
        assert c.request(method, path).status_code == 401
    assert c.get("/v1/jobs", headers=vic).json()["jobs"] == []
    assert body["id"] in [j["id"] for j in c.get("/v1/jobs", params={"everyone": True},
                                                  headers=japi.h("admin")).json()["jobs"]]
    # a finished job cannot be cancelled
    r = c.delete(f"/v1/jobs/{body['id']}", headers=alice)
    assert r.status_code == 409, r.text


def test_without_the_preference_the_request_waits_and_answers_as_before(
        japi: JobsApi) -> None:
    c, alice = japi.client, japi.h("alice")
    r = c.post("/v1/papers", json=SMALL, headers=alice)  # the fixture waits long enough
    assert r.status_code == 201, r.text
    assert r.json()["sets"] == ["A", "B"]
    japi.settings.job_wait_seconds = 0.0
    r = c.post("/v1/papers", json={**SMALL, "seed": 12}, headers=alice)
    assert r.status_code == 202 and "Preference-Applied" not in r.headers, r.text
    assert japi.until_finished("alice", r.json()["id"])["state"] == "succeeded"
    # an export and an import are jobs too, answered as before when they finish in time
    japi.settings.job_wait_seconds = 300.0
    refs = [f"classical-mechanics:cm-seed-0{k}" for k in (1, 2, 3)]
    r = c.post("/v1/exports", json={"items": refs, "format": "json"}, headers=alice)
    assert r.status_code == 201 and r.json()["items"] == 3, r.text
    data = c.get(r.json()["download"], headers=alice).content
    assert c.post("/v1/banks", json={"name": "mine", "title": "M"},
                  headers=alice).status_code == 201
    r = c.post("/v1/imports", data={"format": "json", "bank": "mine"},
               files={"file": ("x.json", data, "application/json")}, headers=alice)
    assert r.status_code == 201 and r.json()["added"] == 3, r.text
    kinds = [j["kind"] for j in c.get("/v1/jobs", headers=alice).json()["jobs"]]
    assert kinds == ["import", "export", "paper", "paper"]


def test_a_failing_task_reports_problem_details(japi: JobsApi) -> None:
    c, alice = japi.client, japi.h("alice")
    impossible = {"title": "Too many", "sets": 1, "seed": 1,
                  "sections": [{"bank": "classical-mechanics", "count": 5,
                                "topic": "classical-mechanics/no-such-topic"}]}
    r = c.post("/v1/papers", json=impossible, headers={**alice, "Prefer": "respond-async"})
    assert r.status_code == 202, r.text
    done = japi.until_finished("alice", r.json()["id"])
    assert done["state"] == "failed" and not done["retryable"], done
    err = done["error"]
    assert err["status"] == 422 and err["type"].startswith("https://quizgen.invalid/problems/")
    assert err["title"] and err["detail"]
    assert "paper" not in done["links"]
    # the same build, waited for: the problem itself, as before jobs
    r = c.post("/v1/papers", json=impossible, headers=alice)
    assert r.status_code == 422 and r.headers["content-type"].startswith(PROBLEM), r.text
    assert r.json()["type"] == err["type"]


def test_cancel_a_job(japi: JobsApi) -> None:
    c, alice = japi.client, japi.h("alice")
    spec = {**SMALL, "sets": 26}
    r = c.post("/v1/papers", json=spec, headers={**alice, "Prefer": "respond-async"})
    assert r.status_code == 202, r.text
    job_id = r.json()["id"]
    r = c.delete(f"/v1/jobs/{job_id}", headers=alice)
    assert r.status_code == 200 and r.json()["state"] == "cancelled", r.text
    assert c.delete(f"/v1/jobs/{job_id}", headers=alice).json()["state"] == "cancelled"
    # chunks already running are stopped, nothing more runs and no result is written
    time.sleep(3)
    after = japi.job("alice", job_id)
    assert after["state"] == "cancelled" and "paper" not in after["links"]
    assert after["progress"]["done"] < after["progress"]["total"]
    assert japi.repo.list_docs("paper", _admin()) == []


def _admin() -> Any:
    from quizgen.bank.repository import Reader

    return Reader(admin=True)


def test_a_restart_marks_interrupted_jobs_failed_and_retryable(db_url: str,
                                                              tmp_path: Path) -> None:
    """Embedded work dies with its process: the next start says so, and a retry finishes.
    (A broker keeps Celery jobs across restarts: nothing to mark there.)"""
    from quizgen.jobs.service import JobService

    class Lost:
        name = "embedded"

        def submit(self, job_id: str, chunks: int) -> None:
            return None  # the process "died" before running anything

        def close(self) -> None:
            return None

    a = JobsApi(db_url, tmp_path, {})
    with a.client:
        real = a.app.state.jobs
        a.app.state.jobs = JobService(real.ctx, Lost())
        r = a.client.post("/v1/papers", json=SMALL,
                          headers={**a.h("alice"), "Prefer": "respond-async"})
        job_id = r.json()["id"]
        assert a.job("alice", job_id)["state"] == "queued"
        assert JobService(real.ctx, Lost()).recover() == 1  # what `quizgen serve` runs first
        failed = a.job("alice", job_id)
        assert failed["state"] == "failed" and failed["retryable"], failed
        assert failed["error"]["status"] == 503 and "retry" in failed["error"]["detail"]
        a.app.state.jobs = real
        r = a.client.post(f"/v1/jobs/{job_id}/retry", headers=a.h("alice"))
        assert r.status_code == 202 and r.json()["attempts"] == 2, r.text
        done = a.until_finished("alice", job_id)
        assert done["state"] == "succeeded", done.get("error")
        r = a.client.post(f"/v1/jobs/{job_id}/retry", headers=a.h("alice"))
        assert r.status_code == 409
    real.close()
    a.repo.engine.dispose()


def test_chunks_finishing_together_make_exactly_one_ready_to_join(db_url: str) -> None:
    """Two chunks recording their outputs at the same moment: exactly one of them sees the
    job complete (and joins it), on SQLite and on PostgreSQL's READ COMMITTED."""
    import threading

    from quizgen.bank import service as svc
    from quizgen.jobs.store import JobStore

    repo = SqlRepository.from_url(db_url)
    owner, _ = svc.create_user(repo, "racer", "instructor")
    store = JobStore(repo.engine)
    for _ in range(25):
        job = store.create("ping", owner.id, "embedded", "0" * 64, 2)
        for seq in (0, 1):
            assert store.start_chunk(job.id, seq, "test")
        gate = threading.Barrier(2)
        ready: list[bool] = []

        def finish(seq: int, job_id: str = job.id, gate: threading.Barrier = gate,
                   ready: list[bool] = ready) -> None:
            gate.wait()
            ready.append(store.finish_chunk(job_id, seq, {"seq": seq}))

        threads = [threading.Thread(target=finish, args=(seq,)) for seq in (0, 1)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert sorted(ready) == [False, True], ready
        got = store.get(job.id)
        assert got is not None and got.done == 2
    repo.engine.dispose()


def test_a_chunk_that_cannot_record_its_outcome_leaves_the_job_failed_not_running(
        db_url: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A busy or vanished database while a chunk records its output: the job ends failed
    and retryable instead of showing as running forever, and a retry then finishes it."""
    from quizgen.jobs.store import JobStore

    real_finish = JobStore.finish_chunk
    calls = {"n": 0}

    def flaky(self: JobStore, *args: Any, **kw: Any) -> bool:
        calls["n"] += 1
        if calls["n"] == 1:
            raise RuntimeError("database is locked")
        return real_finish(self, *args, **kw)

    monkeypatch.setattr(JobStore, "finish_chunk", flaky)
    a = JobsApi(db_url, tmp_path, {})
    with a.client:
        r = a.client.post("/v1/papers", json={**SMALL, "sets": 1},
                          headers={**a.h("alice"), "Prefer": "respond-async"})
        assert r.status_code == 202, r.text
        job_id = r.json()["id"]
        done = a.until_finished("alice", job_id, seconds=120)
        assert done["state"] == "failed" and done["retryable"], done
        assert done["error"]["status"] == 503 and "retry" in done["error"]["detail"]
        r = a.client.post(f"/v1/jobs/{job_id}/retry", headers=a.h("alice"))
        assert r.status_code == 202, r.text
        assert a.until_finished("alice", job_id)["state"] == "succeeded"
    a.app.state.jobs.close()
    a.repo.engine.dispose()


def test_chunked_build_is_byte_identical_to_an_in_process_build(
        japi: JobsApi, tmp_path: Path) -> None:
    """Every set as its own chunk (on both workers, for Celery), joined: the same files,
    byte for byte, as ``build_paper`` writes in one process."""
    from quizgen.bank.catalog import BankCatalog
    from quizgen.papers.build import build_paper
    from quizgen.papers.spec import PaperSpec

    spec = {**SMALL, "sets": 6, "seed": 99}
    r = japi.client.post("/v1/papers", json=spec,
                         headers={**japi.h("alice"), "Prefer": "respond-async"})
    done = japi.until_finished("alice", r.json()["id"])
    assert done["state"] == "succeeded", done
    bank = BankCatalog(SqlRepository(japi.repo.engine), shipped=False).open(
        "classical-mechanics")
    local = build_paper(PaperSpec.model_validate(spec), tmp_path / "local", answer_sheet=True,
                        candidates={"classical-mechanics": bank.items})
    names = [p.name for p in local.files]
    files = {k.removeprefix("file:"): v for k, v in done["links"].items()
             if k.startswith("file:")}
    assert list(files) == names
    for p in local.files:
        got = japi.client.get(files[p.name], headers=japi.h("alice")).content
        assert hashlib.sha256(got).hexdigest() == hashlib.sha256(p.read_bytes()).hexdigest(), \
            p.name
    runs = japi.app.state.jobs.ctx.jobs.chunk_runs(done["id"])
    assert len(runs) == 7 and all(n >= 1 for _, _, n in runs)


def _job_rec(japi: JobsApi, job_id: str) -> JobRec:
    rec = japi.app.state.jobs.ctx.jobs.get(job_id)
    assert rec is not None
    return rec


@pytest.fixture(params=["redis", "amqp"])
def capi(request: pytest.FixtureRequest, tmp_path: Path,
         tmp_path_factory: pytest.TempPathFactory) -> Iterator[JobsApi]:
    """The API on Celery with two live workers (PostgreSQL)."""
    extra, workers = _workers(request.param, tmp_path_factory.mktemp(f"store-{request.param}"))
    url = _url(request, "postgresql", tmp_path)
    a = JobsApi(url, tmp_path, extra)
    a.workers = workers
    workers.ensure(url, count=2)
    with a.client:
        yield a
    a.repo.engine.dispose()


def _class(n: int, seed: int = 5) -> dict[str, Any]:
    return {"title": "Class", "seed": seed,
            "roster": [{"id": f"s{k:03d}", "name": f"Student {k}"} for k in range(1, n + 1)],
            "sections": [{"bank": "classical-mechanics", "count": 2}]}


def _digests(files: dict[str, bytes]) -> dict[str, str]:
    """Each file's SHA-256: compared instead of the bytes, a difference reads in one line
    (a diff of two PDFs' bytes took minutes to print)."""
    return {name: hashlib.sha256(data).hexdigest() for name, data in files.items()}


def _in_process(japi: JobsApi, spec: dict[str, Any], out: Path) -> dict[str, bytes]:
    """The same class built in this process, in one go: the reference bytes."""
    from quizgen.bank.catalog import BankCatalog
    from quizgen.papers.individual import build_individual
    from quizgen.papers.spec import PaperSpec

    bank = BankCatalog(SqlRepository(japi.repo.engine), shipped=False).open(
        "classical-mechanics")
    result = build_individual(PaperSpec.model_validate(spec), out, workers=1,
                              candidates={"classical-mechanics": bank.items})
    return {p.name: p.read_bytes() for p in result.files}


def _job_files(japi: JobsApi, done: dict[str, Any]) -> dict[str, bytes]:
    return {k.removeprefix("file:"): japi.client.get(v, headers=japi.h("alice")).content
            for k, v in done["links"].items() if k.startswith("file:")}


def _students_once(files: dict[str, bytes], n: int) -> None:
    """Every student's paper exactly once, in roster order, in the CSV and the manifest."""
    import csv
    import io
    import json

    rows = list(csv.DictReader(io.StringIO(files["students.csv"].decode())))
    assert [r["student_id"] for r in rows] == [f"s{k:03d}" for k in range(1, n + 1)]
    copies = json.loads(files["manifest.json"])["copies"]
    assert [c["student_id"] for c in copies] == [r["student_id"] for r in rows]
    assert len({c["copy_id"] for c in copies}) == n


def test_individual_papers_in_chunks_are_the_in_process_bytes(
        japi: JobsApi, tmp_path: Path) -> None:
    spec = _class(9, seed=8)
    r = japi.client.post("/v1/papers", json=spec,
                         headers={**japi.h("alice"), "Prefer": "respond-async"})
    assert r.status_code == 202 and r.json()["progress"]["total"] == 2, r.text  # 4 + 5
    done = japi.until_finished("alice", r.json()["id"])
    assert done["state"] == "succeeded", done
    files = _job_files(japi, done)
    assert _digests(files) == _digests(_in_process(japi, spec, tmp_path / "local"))
    _students_once(files, 9)
    paper = japi.client.get(done["links"]["paper"], headers=japi.h("alice")).json()
    assert paper["copies"] == 9 and paper["sets"] == []


def test_a_worker_killed_mid_build_leaves_its_chunks_to_the_other(
        capi: JobsApi, tmp_path: Path) -> None:
    """Individual papers for 60 students, split over two workers; one is SIGKILLed in the
    middle. The job completes, every student's paper is there exactly once (one paper
    record) and every file is byte-identical to an in-process build."""
    from quizgen.bank.repository import Reader

    workers = capi.workers
    assert workers is not None
    victim, survivor = workers.procs[0], workers.procs[1]
    spec = _class(60)
    r = capi.client.post("/v1/papers", json=spec,
                         headers={**capi.h("alice"), "Prefer": "respond-async"})
    assert r.status_code == 202 and r.json()["progress"]["total"] == 9, r.text
    job_id = r.json()["id"]
    store = capi.app.state.jobs.ctx.jobs
    deadline = time.monotonic() + 300
    while not any(w.endswith(f":{victim.pid}") for _, w, _ in store.chunk_runs(job_id)):
        assert time.monotonic() < deadline, workers.tail()
        time.sleep(0.05)
    workers.kill(victim)  # while it holds a chunk (started, not acknowledged)
    done = capi.until_finished("alice", job_id, seconds=900)
    assert done["state"] == "succeeded", (done, workers.tail())
    assert survivor.poll() is None
    runs = store.chunk_runs(job_id)
    ran_by = {w.rsplit(":", 1)[-1] for _, w, _ in runs}
    assert str(survivor.pid) in ran_by, runs
    files = _job_files(capi, done)
    _students_once(files, 60)
    assert _digests(files) == _digests(_in_process(capi, spec, tmp_path / "local"))
    assert len(capi.repo.list_docs("paper", Reader(admin=True))) == 1
    workers.ensure(workers.db_url, count=2)

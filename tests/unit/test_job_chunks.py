"""What keeps a job's chunks cheap: chunks sized from the class, and limited workers forked
from a threaded worker handing the formulas they laid out back to it (the next worker
inherits them), since such a worker cannot use the disk cache itself."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from pathlib import Path

import pytest

from quizgen.api.limits import _keep_layouts, run_stoppable
from quizgen.render import formula_cache
from quizgen.render.formula_cache import FormulaCache, FreshEntries
from quizgen.render.mathtext import REFERENCE_SIZE
from quizgen.symbolic.sandbox import run_limited

# formulas no other test lays out (and without digits: each is one layout of its own)
NEW = r"\frac{\alpha_{q}}{\beta^{r} + \sqrt{\gamma}}"
OTHER = r"\int_{a}^{\chi} \omega\, d\theta"
NUMBERED = "F = 12.5 + 3.75 + 9.81 + 1.01 + 2.22 + 4.44"  # a stand-in and a digit order


@pytest.fixture
def cache(tmp_path: Path) -> Iterator[FormulaCache]:
    fresh = FormulaCache(tmp_path / "formulas.sqlite3")
    formula_cache.set_default_cache(fresh)
    try:
        yield fresh
    finally:
        formula_cache.set_default_cache(None)


@pytest.fixture
def threaded() -> Iterator[None]:
    """Another thread alive, as in a server or a worker: limited children keep off SQLite."""
    stop = threading.Event()
    t = threading.Thread(target=stop.wait, daemon=True)
    t.start()
    try:
        yield
    finally:
        stop.set()
        t.join()


def _lay_out(tex: str) -> int:
    """In the child: lay ``tex`` out; how many formulas the child had to lay out itself."""
    c = formula_cache.default_cache()
    before = c.stats.misses
    c.get_or_layout(tex, REFERENCE_SIZE)
    return c.stats.misses - before


def _lay_out_and_flush(tex: str) -> int:
    misses = _lay_out(tex)
    formula_cache.default_cache().flush()  # as a build does: the child ends without exit hooks
    return misses


def _lay_out_release_and_again(tex: str) -> tuple[int, int]:
    from quizgen.render.caches import release_layout_caches

    first = _lay_out(tex)
    release_layout_caches()  # what a long build does every few copies
    return first, _lay_out(tex)


def _no_layouts(*args: object, **kwargs: object) -> None:
    raise AssertionError("laid out again")


def test_a_limited_worker_hands_its_layouts_to_the_threaded_parent(
        cache: FormulaCache, threaded: None, monkeypatch: pytest.MonkeyPatch,
        tmp_path: Path) -> None:
    assert run_stoppable(30, _lay_out, NEW) == 1  # a new formula: the child laid it out
    key = formula_cache._key(NEW)
    assert key in cache._memory  # ... and the parent kept it
    assert run_stoppable(30, _lay_out, NEW) == 0  # the next child inherits it
    assert run_stoppable(30, _lay_out, NUMBERED) >= 1
    assert cache._orders  # digit orders come back too
    assert run_stoppable(30, _lay_out, NUMBERED) == 0
    # the parent wrote it to the disk cache, for other processes
    assert FormulaCache(tmp_path / "formulas.sqlite3")._stored(key) is not None
    monkeypatch.setattr(formula_cache, "layout_uncached", _no_layouts)
    assert cache.get_or_layout(NEW, REFERENCE_SIZE).width > 0


def test_a_memory_only_worker_keeps_its_layouts_when_a_build_releases_its_caches(
        cache: FormulaCache, threaded: None) -> None:
    # without a disk behind it, emptying its memory would only lay the formula out again
    assert run_stoppable(30, _lay_out_release_and_again, OTHER) == (1, 0)
    assert run_stoppable(30, _lay_out_release_and_again, OTHER) == (0, 0)


def _as_an_unthreaded_parent() -> tuple[int, bool, bool]:
    """In a forked child, whose only thread is this one (the test process may run others):
    what a limited worker of an unthreaded parent leaves in memory and on disk."""
    assert threading.active_count() == 1
    cache = formula_cache.default_cache()
    misses = run_stoppable(30, _lay_out_and_flush, NEW, memory_mb=1024)
    key = formula_cache._key(NEW)
    return misses, key in cache._memory, cache._stored(key) is not None


def test_an_unthreaded_parent_gets_nothing_back_the_child_writes_the_disk_itself(
        cache: FormulaCache) -> None:
    misses, kept, stored = run_limited(_as_an_unthreaded_parent, timeout_s=60, memory_mb=4096)
    assert misses > 0
    assert not kept  # nothing handed back ...
    assert stored  # ... the child wrote the disk cache itself


def test_what_a_worker_hands_back_is_kept_only_if_it_is_layouts(cache: FormulaCache) -> None:
    from quizgen.render.mathtext import layout_uncached

    box = layout_uncached(NEW, REFERENCE_SIZE)
    good, bad = "a" * 64, "b" * 64
    _keep_layouts(FreshEntries({good: box, bad: "not a layout", "short": box},  # type: ignore[dict-item]
                               {"c" * 64: "not an order"}))  # type: ignore[dict-item]
    assert good in cache._memory
    assert bad not in cache._memory and "short" not in cache._memory
    assert "c" * 64 not in cache._orders
    _keep_layouts("anything")  # not entries at all: ignored


def test_stored_layouts_are_read_into_memory_before_the_first_fork(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "formulas.sqlite3"
    writer = FormulaCache(path)
    writer.get_or_layout(NEW, REFERENCE_SIZE)
    writer.get_or_layout(NUMBERED, REFERENCE_SIZE)
    writer.flush()
    reader = FormulaCache(path)
    assert reader.load_stored(1000) >= 2
    assert reader._memory and reader._orders
    monkeypatch.setattr(formula_cache, "layout_uncached", _no_layouts)
    monkeypatch.setattr(formula_cache, "emission_order", _no_layouts)
    assert reader.get_or_layout(NEW, REFERENCE_SIZE) == writer.get_or_layout(NEW,
                                                                             REFERENCE_SIZE)
    assert reader.get_or_layout(NUMBERED, REFERENCE_SIZE) == writer.get_or_layout(
        NUMBERED, REFERENCE_SIZE)
    assert FormulaCache(path).load_stored(1) == 1  # at most the limit


def test_absorbing_past_the_limit_starts_memory_over(cache: FormulaCache,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    from quizgen.render.mathtext import layout_uncached

    monkeypatch.setattr(formula_cache, "MAX_ABSORBED", 3)
    box = layout_uncached(NEW, REFERENCE_SIZE)
    cache.absorb(FreshEntries({f"{k:064x}": box for k in range(3)}, {}))
    assert len(cache._memory) == 3
    cache.absorb(FreshEntries({f"{k:064x}": box for k in range(3, 5)}, {}))
    assert sorted(cache._memory) == [f"{k:064x}" for k in range(3, 5)]


# --- chunk sizes -------------------------------------------------------------------------------


def _chunks(students: int, copies: int = 0) -> list[list[str]]:
    from quizgen.jobs.kinds import paper
    from quizgen.papers.spec import PaperSpec

    spec = PaperSpec.model_validate({
        "title": "Class", "seed": 3,
        "roster": [{"id": f"s{k:04d}", "name": f"S {k}"} for k in range(students)],
        "sections": [{"bank": "classical-mechanics", "count": 2}]})
    doc = paper.input_document(spec, {}, copies_per_chunk=copies)
    chunks = paper._copy_chunks(spec, doc)
    assert len(paper.plan(doc)) == len(chunks)
    return chunks


@pytest.mark.parametrize("students", [1, 9, 60, 100, 500, 2001])
def test_every_student_is_in_exactly_one_chunk_in_roster_order(students: int) -> None:
    from quizgen.jobs.kinds import paper

    chunks = _chunks(students)
    flat = [cid for chunk in chunks for cid in chunk]
    assert len(flat) == students == len(set(flat))
    sizes = [len(c) for c in chunks]
    size = sizes[0]
    assert size <= paper.MAX_COPIES_PER_CHUNK
    assert all(n >= paper.MIN_COPIES_PER_CHUNK for n in sizes) or len(chunks) == 1
    # full chunks, then the last two chunks' worth in smaller ones: the workers end together
    full = [n for n in sizes if n == size]
    assert sizes[:len(full)] == full
    assert sum(sizes[len(full):]) <= 2 * size
    assert all(a >= b for a, b in zip(sizes[len(full):], sizes[len(full) + 1:-1], strict=False))
    assert sizes[-1] < 2 * paper.MIN_COPIES_PER_CHUNK or len(chunks) == 1
    # about CHUNKS_PER_CLASS full chunks, unless the floor or the cap decides
    if paper.MIN_COPIES_PER_CHUNK < size < paper.MAX_COPIES_PER_CHUNK:
        assert len(full) <= paper.CHUNKS_PER_CLASS


def test_small_classes_still_spread_over_workers_and_large_ones_have_few_chunks() -> None:
    assert [len(c) for c in _chunks(9)] == [4, 5]
    assert len(_chunks(60)) == 9  # the SIGKILL test's class: chunks for both workers
    assert [len(c) for c in _chunks(500)] == [63] * 6 + [41, 27, 18, 12, 8, 6, 4, 6]
    assert len(_chunks(500, copies=4)) == 125  # asked for: as asked


# --- a worker whose stderr is not a file ------------------------------------------------------


def _answer() -> int:
    return 42


def test_a_limited_worker_runs_when_stderr_is_a_proxy_without_a_file(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """A Celery worker's ``sys.stderr`` is a logging proxy; the time box's traceback (asked
    for with QUIZGEN_WORKER_TRACEBACK) goes to the process's stderr instead of failing the
    child."""
    import io
    import sys

    from quizgen.symbolic.sandbox import run_limited

    monkeypatch.setenv("QUIZGEN_WORKER_TRACEBACK", "1")
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    assert run_limited(_answer, timeout_s=10) == 42


# --- a cancelled job's running chunk stops --------------------------------------------------


def _sleep_then_answer(seconds: float) -> int:
    import time

    time.sleep(seconds)
    return 42


def test_a_limited_worker_asked_to_stop_is_killed() -> None:
    import time

    from quizgen.symbolic.sandbox import WorkerStopped, run_limited

    t0 = time.monotonic()
    asked: list[float] = []

    def stop() -> bool:
        asked.append(time.monotonic() - t0)
        return len(asked) >= 2

    with pytest.raises(WorkerStopped):
        run_limited(_sleep_then_answer, 120, timeout_s=300, should_stop=stop)
    assert len(asked) == 2  # asked while the child worked, killed at the first yes
    # a question that fails counts as no; an answer that comes first is the result
    assert run_limited(_sleep_then_answer, 0, timeout_s=30,
                       should_stop=lambda: 1 // 0 == 0) == 42


def _sleepy_plan(doc: dict[str, object]) -> list[str]:
    return ["sleep"]


def _sleepy_chunk(ctx: object, doc: dict[str, object], seq: int) -> dict[str, object]:
    from quizgen.api.limits import run_stoppable

    return {"slept": run_stoppable(300, _sleep_then_answer, 120)}


def _sleepy_join(ctx: object, job: object, doc: dict[str, object],
                 outputs: list[dict[str, object]]) -> dict[str, object]:
    return {"files": {}}


def test_cancelling_a_job_stops_its_running_chunk(tmp_path: Path) -> None:
    """DELETE /v1/jobs/{id} (JobStore.cancel) kills the limited worker of a chunk that is
    running, instead of letting it run to its end."""
    import concurrent.futures
    import time

    from quizgen.bank import service as svc
    from quizgen.bank.sql import SqlRepository
    from quizgen.db import upgrade
    from quizgen.jobs.registry import JobKind, register
    from quizgen.jobs.runners import EmbeddedRunner
    from quizgen.jobs.service import JobService
    from quizgen.settings import Settings

    url = f"sqlite:///{tmp_path / 'quizgen.sqlite3'}"
    upgrade(url)
    repo = SqlRepository.from_url(url)
    register(JobKind("test-sleepy", _sleepy_plan, _sleepy_chunk, _sleepy_join))
    service = JobService.for_repo(Settings(database_url=url, data_dir=tmp_path / "data",
                                           file_store=tmp_path / "files"), repo)
    try:
        job = service.submit("test-sleepy", svc.system_user(repo).id, {})
        store = service.ctx.jobs
        deadline = time.monotonic() + 60
        while not store.chunk_runs(job.id)[0][2]:  # the chunk has started
            assert time.monotonic() < deadline
            time.sleep(0.05)
        time.sleep(0.5)  # its worker is forked and sleeping
        assert store.cancel(job.id)
        runner = service.runner
        assert isinstance(runner, EmbeddedRunner)
        futures = list(runner._running.get(job.id, []))
        done, running = concurrent.futures.wait(futures, timeout=60)  # far less than 120 s
        assert not running
        rec = store.get(job.id)
        assert rec is not None and rec.state == "cancelled" and rec.done == 0
    finally:
        service.close()
        repo.engine.dispose()


def test_a_worker_plans_a_jobs_copies_once_for_all_its_chunks(
        monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """The roster's copies are planned once per job in a worker (not once per chunk, nor
    again in every chunk's child): the child builds from the plans it is handed."""
    from quizgen.bank.files import load_bank, shipped_banks
    from quizgen.exam import copies
    from quizgen.filestore import FileStore
    from quizgen.jobs import execute
    from quizgen.jobs.kinds import paper
    from quizgen.jobs.registry import get_kind
    from quizgen.papers import individual
    from quizgen.papers.parts import Bundle
    from quizgen.papers.spec import PaperSpec

    real = copies.plan_copies
    calls: list[int] = []

    def counted(spec: PaperSpec) -> list[copies.CopyPlan]:
        calls.append(1)
        return real(spec)

    monkeypatch.setattr(copies, "plan_copies", counted)
    bank = load_bank(next(f for f in shipped_banks() if f.name == "classical-mechanics"))
    spec = PaperSpec.model_validate({
        "title": "Class", "seed": 5,
        "roster": [{"id": f"s{k:03d}", "name": f"S {k}"} for k in range(60)],
        "sections": [{"bank": "classical-mechanics", "count": 2}]})
    doc = paper.input_document(spec, {"classical-mechanics": list(bank.items)})
    job = paper._job(doc)
    assert paper._job(doc) is job and len(calls) == 1
    ids, at, want = [p.copy_id for p in real(spec)], 0, []
    for n in [8] * 6 + [4] * 3:
        want.append(ids[at:at + n])
        at += n
    assert job.chunks == want
    kind = get_kind("paper")
    assert execute._labels(kind, doc) is execute._labels(kind, doc)

    def refuse(spec: PaperSpec) -> None:
        raise AssertionError("planned again")

    monkeypatch.setattr(individual, "plan_copies", refuse)
    digest, cpu = paper.build_copy_parts(job.spec, job.candidates, job.chunks[3][:1],
                                         tmp_path / "out", {}, None, tmp_path / "store",
                                         job.plans)
    stored = Bundle(FileStore(tmp_path / "store").get(digest))
    assert stored.names == list(individual.part_names(job.chunks[3][0]))
    assert 0 < cpu < 60  # the copy's own build, in CPU seconds

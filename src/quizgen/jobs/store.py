"""Job state in the database: every change is one transaction, most of them conditional.

The conditions are what make chunks safe to run more than once: a chunk's output is
recorded only while the chunk is not done, a job's result only while the job is still
queued or running, so a second run of the same work (a redelivered task, a retry) never
writes a second result and a cancelled job never becomes succeeded.
"""

from __future__ import annotations

import json
import secrets
from dataclasses import dataclass
from datetime import datetime
from typing import Any, cast

from sqlalchemy import Connection, Engine, Table, func, select, update
from sqlalchemy.orm import Session

from quizgen.bank.repository import utcnow
from quizgen.jobs.models import JobChunkRow, JobRow

ACTIVE = ("queued", "running")
FINISHED = ("succeeded", "failed", "cancelled")
STATES = ACTIVE + FINISHED


@dataclass(frozen=True)
class JobRec:
    id: str
    kind: str
    owner_id: int
    runner: str
    state: str
    input_digest: str
    done: int
    total: int
    message: str
    result: dict[str, Any] | None
    error: dict[str, Any] | None
    retryable: bool
    attempts: int
    created: datetime
    started: datetime | None
    finished: datetime | None

    @property
    def active(self) -> bool:
        return self.state in ACTIVE


def _rec(r: Any) -> JobRec:
    """A job's record from its ORM row or a Core row (the same attribute names)."""
    return JobRec(
        id=r.id, kind=r.kind, owner_id=r.owner_id, runner=r.runner, state=r.state,
        input_digest=r.input_digest, done=r.done, total=r.total, message=r.message,
        result=json.loads(r.result) if r.result else None,
        error=json.loads(r.error) if r.error else None, retryable=r.retryable,
        attempts=r.attempts, created=r.created, started=r.started, finished=r.finished)


def _rows(s: Session | Connection, statement: Any) -> int:
    """Rows an UPDATE changed."""
    return int(cast(Any, s.execute(statement)).rowcount)


# The calls every chunk makes (its job's state, its start and finish) go straight to the
# tables, without an ORM session: a few milliseconds less per chunk and per poll.
_JOBS = cast(Table, JobRow.__table__)
_CHUNKS = cast(Table, JobChunkRow.__table__)
J, C = _JOBS.c, _CHUNKS.c


class JobStore:
    """Jobs and their chunks in the tables of :mod:`quizgen.jobs.models`."""

    def __init__(self, engine: Engine) -> None:
        self.engine = engine

    def _session(self) -> Session:
        return Session(self.engine, expire_on_commit=False)

    def create(self, kind: str, owner_id: int, runner: str, input_digest: str,
               chunks: int, message: str = "queued") -> JobRec:
        row = JobRow(id=secrets.token_hex(12), kind=kind, owner_id=owner_id, runner=runner,
                     state="queued", input_digest=input_digest, done=0, total=chunks,
                     message=message[:500], retryable=False, attempts=1, created=utcnow())
        with self._session() as s, s.begin():
            s.add(row)
            s.flush()  # the job row before its chunks (no ORM relationship orders them)
            s.add_all(JobChunkRow(job_id=row.id, seq=k, state="pending", worker="", runs=0)
                      for k in range(chunks))
        return _rec(row)

    def get(self, job_id: str) -> JobRec | None:
        with self.engine.connect() as c:
            row = c.execute(select(_JOBS).where(J.id == job_id)).first()
        return _rec(row) if row is not None else None

    def list_jobs(self, owner_id: int | None, limit: int = 100,
             state: str | None = None) -> list[JobRec]:
        """The newest jobs first (``owner_id`` None: everyone's)."""
        q = select(JobRow).order_by(JobRow.created.desc(), JobRow.id.desc()).limit(limit)
        if owner_id is not None:
            q = q.where(JobRow.owner_id == owner_id)
        if state is not None:
            q = q.where(JobRow.state == state)
        with self._session() as s:
            return [_rec(r) for r in s.scalars(q)]

    def start_chunk(self, job_id: str, seq: int, worker: str) -> bool:
        """Mark a chunk as running; False when the job is no longer active or the chunk is
        done already (the caller skips the work)."""
        now = utcnow()
        with self.engine.begin() as c:
            job = _rows(c, update(_JOBS).where(J.id == job_id, J.state.in_(ACTIVE))
                        .values(state="running", started=func.coalesce(J.started, now)))
            if not job:
                return False
            return bool(_rows(
                c, update(_CHUNKS).where(C.job_id == job_id, C.seq == seq, C.state != "done")
                .values(state="running", worker=worker[:200], runs=C.runs + 1, started=now)))

    def finish_chunk(self, job_id: str, seq: int, output: dict[str, Any],
                     message: str = "") -> bool:
        """Record a chunk's output (once: a later run of the same chunk changes nothing);
        True when every chunk of the job is done, i.e. the job is ready to be joined.

        The job's row is written first (a no-op update: PostgreSQL's row lock, SQLite's
        write lock), so chunks finishing at the same moment count in turn: each sees the
        others' committed rows, and exactly the last one reports ready. (Under READ
        COMMITTED two unlocked counts could each miss the other and leave the job unjoined.)"""
        with self.engine.begin() as c:
            c.execute(update(_JOBS).where(J.id == job_id).values(done=J.done))
            c.execute(update(_CHUNKS).where(
                C.job_id == job_id, C.seq == seq, C.state != "done").values(
                    state="done", output=json.dumps(output), finished=utcnow()))
            done = c.scalar(select(func.count()).select_from(_CHUNKS).where(
                C.job_id == job_id, C.state == "done")) or 0
            values: dict[str, Any] = {"done": done}
            if message:
                values["message"] = message[:500]
            c.execute(update(_JOBS).where(J.id == job_id, J.state.in_(ACTIVE)).values(**values))
            total = c.scalar(select(J.total).where(J.id == job_id)) or 0
        return done >= total

    def all_done(self, job_id: str) -> bool:
        with self.engine.connect() as c:
            pending = c.scalar(select(func.count()).select_from(_CHUNKS).where(
                C.job_id == job_id, C.state != "done")) or 0
        return pending == 0

    def outputs(self, job_id: str) -> list[dict[str, Any]]:
        """Every chunk's output, in chunk order (all chunks must be done)."""
        with self.engine.connect() as c:
            rows = c.execute(select(C.output).where(C.job_id == job_id).order_by(C.seq)).all()
        return [json.loads(r.output) if r.output else {} for r in rows]

    def chunk_runs(self, job_id: str) -> list[tuple[int, str, int]]:
        """(seq, worker, runs) per chunk: who ran each chunk last and how often."""
        with self._session() as s:
            return [(r.seq, r.worker, r.runs) for r in s.scalars(
                select(JobChunkRow).where(JobChunkRow.job_id == job_id)
                .order_by(JobChunkRow.seq))]

    def chunk_times(self, job_id: str) -> list[tuple[int, str, datetime | None, datetime | None]]:
        """(seq, worker, started, finished) per chunk, of each chunk's last run."""
        with self._session() as s:
            return [(r.seq, r.worker, r.started, r.finished) for r in s.scalars(
                select(JobChunkRow).where(JobChunkRow.job_id == job_id)
                .order_by(JobChunkRow.seq))]

    def set_message(self, job_id: str, message: str) -> None:
        with self.engine.begin() as c:
            c.execute(update(_JOBS).where(J.id == job_id, J.state.in_(ACTIVE))
                      .values(message=message[:500]))

    def _finish(self, job_id: str, **values: Any) -> bool:
        with self.engine.begin() as c:
            return bool(_rows(
                c, update(_JOBS).where(J.id == job_id, J.state.in_(ACTIVE))
                .values(finished=utcnow(), **values)))

    def succeed(self, job_id: str, result: dict[str, Any], message: str = "done") -> bool:
        """Write the job's result — once: False if it was finished (or cancelled) before."""
        return self._finish(job_id, state="succeeded", result=json.dumps(result),
                            message=message[:500])

    def fail(self, job_id: str, problem: dict[str, Any], *, retryable: bool) -> bool:
        return self._finish(job_id, state="failed", error=json.dumps(problem),
                            retryable=retryable, message=str(problem.get("detail", ""))[:500])

    def cancel(self, job_id: str) -> bool:
        return self._finish(job_id, state="cancelled", message="cancelled")

    def requeue(self, job_id: str) -> bool:
        """A failed, retryable job back to queued; its finished chunks are kept."""
        with self._session() as s, s.begin():
            return bool(_rows(
                s, update(JobRow).where(JobRow.id == job_id, JobRow.state == "failed",
                                     JobRow.retryable.is_(True))
                .values(state="queued", error=None, retryable=False, finished=None,
                        message="queued again", attempts=JobRow.attempts + 1)))

    def interrupted(self, runner: str, problem: dict[str, Any]) -> int:
        """Mark every active job of ``runner`` failed and retryable (a restart: the embedded
        pool's work died with its process); how many."""
        with self._session() as s, s.begin():
            return _rows(
                s, update(JobRow).where(JobRow.runner == runner, JobRow.state.in_(ACTIVE))
                .values(state="failed", error=json.dumps(problem), retryable=True,
                        finished=utcnow(), message=str(problem["detail"])[:500]))

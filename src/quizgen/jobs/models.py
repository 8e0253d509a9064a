"""Job tables: one row per job, one per chunk of it. The migration ``*_jobs`` creates them.

A job's state lives here, not in a worker's memory, so every API server and worker sees the
same state, a restart shows what finished, and a chunk's output is recorded once however
often the chunk runs (a conditional update: the first finisher wins).
"""

from __future__ import annotations

from datetime import datetime

from sqlalchemy import Boolean, DateTime, ForeignKey, Index, Integer, String, Text
from sqlalchemy.orm import Mapped, mapped_column

from quizgen.bank.models import Base
from quizgen.bank.repository import utcnow


class JobRow(Base):
    __tablename__ = "jobs"
    __table_args__ = (
        Index("ix_jobs_owner_created", "owner_id", "created"),
        Index("ix_jobs_state_runner", "state", "runner"),
    )
    id: Mapped[str] = mapped_column(String(40), primary_key=True)
    kind: Mapped[str] = mapped_column(String(40))
    owner_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"))
    runner: Mapped[str] = mapped_column(String(20))  # embedded | celery
    state: Mapped[str] = mapped_column(String(12))  # queued running succeeded failed cancelled
    input_digest: Mapped[str] = mapped_column(String(64))  # the input document, in the file store
    done: Mapped[int] = mapped_column(Integer, default=0)
    total: Mapped[int] = mapped_column(Integer, default=0)
    message: Mapped[str] = mapped_column(String(500), default="")
    result: Mapped[str | None] = mapped_column(Text, nullable=True)  # JSON
    error: Mapped[str | None] = mapped_column(Text, nullable=True)  # JSON problem details
    retryable: Mapped[bool] = mapped_column(Boolean, default=False)
    attempts: Mapped[int] = mapped_column(Integer, default=1)
    created: Mapped[datetime] = mapped_column(DateTime, default=utcnow)
    started: Mapped[datetime | None] = mapped_column(DateTime, nullable=True)
    finished: Mapped[datetime | None] = mapped_column(DateTime, nullable=True)


class JobChunkRow(Base):
    __tablename__ = "job_chunks"
    job_id: Mapped[str] = mapped_column(
        ForeignKey("jobs.id", ondelete="CASCADE"), primary_key=True)
    seq: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=False)
    state: Mapped[str] = mapped_column(String(12), default="pending")  # pending running done
    output: Mapped[str | None] = mapped_column(Text, nullable=True)  # JSON
    worker: Mapped[str] = mapped_column(String(200), default="")
    runs: Mapped[int] = mapped_column(Integer, default=0)
    started: Mapped[datetime | None] = mapped_column(DateTime, nullable=True)
    finished: Mapped[datetime | None] = mapped_column(DateTime, nullable=True)

"""What a chunk or a join may use: settings, the bank repository, job state, the file store."""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from quizgen.bank.repository import Repository
from quizgen.filestore import FileStore, file_store
from quizgen.jobs.store import JobStore
from quizgen.settings import Settings


@dataclass
class JobContext:
    settings: Settings
    repo: Repository
    jobs: JobStore
    files: FileStore

    def put_json(self, doc: Any) -> str:
        return self.files.put(json.dumps(doc, ensure_ascii=False, sort_keys=True).encode())

    def get_json(self, digest: str) -> Any:
        return json.loads(self.files.get(digest))


def job_store_for(repo: Repository, settings: Settings) -> JobStore:
    """Job state beside the repository's tables (an SQL repository), or in a SQLite file in
    the data dir (the in-memory fake: unit tests)."""
    engine = getattr(repo, "engine", None)
    if engine is not None:
        return JobStore(engine)
    return _private_store(str(settings.data_dir / "jobs.sqlite3"))


@lru_cache(maxsize=8)
def _private_store(path: str) -> JobStore:
    from quizgen.bank.models import Base
    from quizgen.bank.sql import make_engine
    from quizgen.jobs.models import JobChunkRow, JobRow

    engine = make_engine(f"sqlite:///{path}")
    Base.metadata.create_all(engine, tables=[JobRow.__table__, JobChunkRow.__table__])  # type: ignore[list-item]
    return JobStore(engine)


def context_for(settings: Settings, repo: Repository) -> JobContext:
    """The jobs' context; the repository reads the files that jobs store by digest (built
    papers, exports) from the same file store."""
    files = file_store(settings)
    repo.use_file_store(files)
    return JobContext(settings=settings, repo=repo, jobs=job_store_for(repo, settings),
                      files=files)


_WORKER: dict[tuple[str, str], JobContext] = {}


def worker_context(settings: Settings) -> JobContext:
    """The context of a worker process: its own connection pool to the shared database."""
    from quizgen.bank.sql import SqlRepository

    key = (settings.effective_database_url(), str(file_store(settings).root))
    ctx = _WORKER.get(key)
    if ctx is None:
        repo = SqlRepository.from_url(settings.effective_database_url())
        ctx = _WORKER[key] = context_for(settings, repo)
    return ctx

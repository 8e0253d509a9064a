"""Settings from the environment (``QUIZGEN_*``), via pydantic-settings."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict


def _default_data_dir() -> Path:
    return Path.home() / ".local" / "share" / "quizgen"


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="QUIZGEN_", extra="ignore")

    data_dir: Path = Field(default_factory=_default_data_dir)
    database_url: str = ""  # empty → sqlite file in data_dir
    cors_origins: list[str] = Field(default_factory=list)
    max_body_bytes: int = 10 * 1024 * 1024
    max_variants_per_request: int = 500
    max_paper_questions: int = 200
    max_upload_members: int = 2000
    rate_limit_per_minute: int = 6000  # per API key (or per client address when anonymous)
    rate_limit_burst: int = 200
    max_upload_bytes: int = 10 * 1024 * 1024
    max_import_items: int = 20_000  # questions per import (a 10 MB file is read in < 15 s)
    worker_memory_mb: int = 2048  # address space a stoppable worker may add (imports, builds)
    max_json_depth: int = 64
    request_timeout_seconds: float = 60.0  # time box of an expensive call (generate, build, …)
    header_timeout_seconds: float = 10.0  # a request's headers must arrive within this
    body_idle_timeout_seconds: float = 10.0  # longest pause while a body arrives
    body_timeout_seconds: float = 60.0  # a whole request body must arrive within this
    student_link_max_hours: float = 90 * 24
    max_page_size: int = 200
    session_hours: float = 12.0  # a web sign-in lasts this long
    session_secret: str = ""  # empty → a random secret kept in data_dir/web-secret
    session_cookie_secure: bool = False  # set when the pages are served over HTTPS
    signin_per_minute: int = 30  # sign-in attempts per client address (burst: the same)
    # jobs (quizgen.jobs): empty broker → the embedded pool; redis://… or amqp://… → Celery
    broker_url: str = ""
    queue: str = "quizgen"  # Celery queue (and key prefix) name; several deployments can share a broker
    file_store: Path | None = None  # shared path for built files; default DATA_DIR/files
    job_wait_seconds: float = 10.0  # a request without ``Prefer: respond-async`` waits this long
    job_workers: int = 0  # threads of the embedded pool, each running one limited process (0: cores)
    broker_visibility_timeout: float = 300.0  # Redis: an unacknowledged task is redelivered after

    def sqlite_path(self) -> Path:
        return self.data_dir / "quizgen.sqlite3"

    def effective_database_url(self) -> str:
        return self.database_url or f"sqlite:///{self.sqlite_path()}"

    def is_sqlite(self) -> bool:
        return self.effective_database_url().startswith("sqlite")

    def cache_dir(self) -> Path:
        return self.data_dir / "cache"


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    """The process's settings, read once from the environment (tests call ``cache_clear``)."""
    return Settings()

"""``quizgen worker``: run jobs from the broker (Celery) on this machine."""

from __future__ import annotations

import os
from typing import Annotated

import typer

from quizgen.cli._common import cli_errors, fail, info


@cli_errors
def worker(
    concurrency: Annotated[int, typer.Option(
        "--concurrency", "-c", min=1, max=256,
        help="Chunks run at once (default: the machine's cores).")] = 0,
    log_level: Annotated[str, typer.Option(help="Log level.")] = "INFO",
) -> None:
    """Take job chunks from QUIZGEN_BROKER_URL until stopped (Ctrl-C finishes running chunks).

    Start one on every machine that shares the database (QUIZGEN_DATABASE_URL) and the file
    store (QUIZGEN_FILE_STORE)."""
    from quizgen.api.limits import contain_temp_files
    from quizgen.db import upgrade
    from quizgen.settings import get_settings

    settings = get_settings()
    if not settings.broker_url.startswith(("redis://", "rediss://", "amqp://", "amqps://")):
        fail("set QUIZGEN_BROKER_URL to redis://… or amqp://… (without a broker, "
             "`quizgen serve` runs jobs itself)")
    contain_temp_files(settings)
    upgrade(settings.effective_database_url())
    from quizgen.jobs.celery_app import run_worker

    n = concurrency or os.cpu_count() or 1
    info(f"worker: {n} slots on queue {settings.queue!r}")
    run_worker(settings, n, log_level.upper())


def register(app: typer.Typer) -> None:
    app.command("worker")(worker)

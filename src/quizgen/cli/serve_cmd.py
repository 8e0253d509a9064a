"""``quizgen serve``: upgrade the database, load the shipped banks, serve the API (uvicorn)."""

from __future__ import annotations

from typing import Annotated

import typer

from quizgen.cli._common import cli_errors, info


def prepare() -> None:
    """Upgrade the schema, finish a text index left pending, and load the shipped banks
    (idempotent; safe on every start)."""
    from quizgen.bank.service import load_shipped_banks
    from quizgen.bank.sql import SqlRepository
    from quizgen.db import upgrade
    from quizgen.settings import get_settings

    url = get_settings().effective_database_url()
    upgrade(url)
    repo = SqlRepository.from_url(url)
    try:
        if repo.finish_search_index():
            info("built the text index of items an earlier import left unindexed")
        for s in load_shipped_banks(repo):
            info(f"shipped bank {s.bank}: {s}")
        from quizgen.jobs.service import JobService

        lost = JobService.for_repo(get_settings(), repo).recover()
        if lost:
            info(f"{lost} jobs of the previous run were interrupted: failed, retryable")
    finally:
        repo.engine.dispose()


@cli_errors
def serve(
    host: Annotated[str, typer.Option(help="Address to listen on.")] = "127.0.0.1",
    port: Annotated[int, typer.Option(help="TCP port.")] = 8000,
    workers: Annotated[int, typer.Option(min=1, max=64, help="Worker processes.")] = 1,
    log_level: Annotated[str, typer.Option(help="uvicorn log level.")] = "info",
) -> None:
    """Serve the REST API; the OpenAPI UI is at /docs."""
    from quizgen.api.limits import contain_temp_files
    from quizgen.settings import get_settings

    settings = get_settings()
    contain_temp_files(settings)  # first: before SQLite or matplotlib read their settings
    import uvicorn

    from quizgen.api.protocol import HTTP_PROTOCOL

    prepare()
    info(f"data dir {settings.data_dir}; API docs at http://{host}:{port}/docs")
    uvicorn.run("quizgen.api.app:create_app", factory=True, host=host, port=port,
                workers=workers, log_level=log_level, access_log=False, proxy_headers=False,
                http=HTTP_PROTOCOL)


def register(app: typer.Typer) -> None:
    app.command("serve")(serve)

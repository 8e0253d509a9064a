"""Property-based fuzzing of every operation in the app's own OpenAPI schema (schemathesis):
no generated request may produce a server error. Runs as the admin (so every route is
reached past authentication) against SQLite and PostgreSQL with the shipped bank loaded."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
import schemathesis
from hypothesis import HealthCheck, Phase, settings

from quizgen.api.app import create_app
from quizgen.bank import service as svc
from quizgen.bank.sql import SqlRepository
from quizgen.db import upgrade
from quizgen.settings import Settings
from tests.integration.conftest import drop_pg_schema, new_pg_schema, require_pg

MAX_EXAMPLES = 12  # × 32 operations × 2 databases ≈ 770 requests
MIN_CALLS_PER_DB = 250
CALLS: list[int] = []
STATE: dict[str, str] = {}


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def api_schema(request: pytest.FixtureRequest,
               tmp_path_factory: pytest.TempPathFactory) -> Iterator[object]:
    tmp: Path = tmp_path_factory.mktemp("fuzz")
    if request.param == "sqlite":
        url = f"sqlite:///{tmp / 'fuzz.sqlite3'}"
    else:
        require_pg()
        schema_name, url = new_pg_schema()
    upgrade(url)
    repo = SqlRepository.from_url(url)
    svc.load_shipped_banks(repo)
    _, STATE["key"] = svc.create_user(repo, "fuzzer", "admin")
    cfg = Settings(data_dir=tmp, rate_limit_per_minute=10**7, rate_limit_burst=10**6,
                   max_variants_per_request=10, max_paper_questions=20,
                   request_timeout_seconds=20)
    app = create_app(cfg, repo)
    before = len(CALLS)
    yield schemathesis.openapi.from_asgi("/openapi.json", app)
    repo.engine.dispose()
    made = len(CALLS) - before
    # ≥ 250 per database, so ≥ 500 in all; checked here, not in a later test, because
    # pytest-xdist may run a later test in another process.
    assert made >= MIN_CALLS_PER_DB, f"only {made} requests were generated"
    if request.param != "sqlite":
        drop_pg_schema(schema_name)


schema = schemathesis.pytest.from_fixture("api_schema")


@schema.parametrize()
@settings(max_examples=MAX_EXAMPLES, deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck),
          phases=[Phase.explicit, Phase.generate])
def test_no_server_errors(case: schemathesis.Case) -> None:  # type: ignore[type-arg]
    response = case.call(headers={"Authorization": f"Bearer {STATE['key']}"})
    CALLS.append(response.status_code)
    assert response.status_code < 500, (case.method, case.formatted_path, response.text[:500])
    assert "Traceback" not in response.text


"""``/healthz`` (anonymous; checks the database) and ``/v1/version``."""

from __future__ import annotations

from fastapi import APIRouter

from quizgen import __version__
from quizgen.api.deps import Repo, User
from quizgen.api.schemas import Health, VersionInfo
from quizgen.bank.repository import Reader

router = APIRouter(tags=["health"])


@router.get("/healthz", response_model=Health)
def healthz(repo: Repo) -> Health:
    repo.list_banks(Reader(user_id=None))
    return Health(status="ok", database="ok")


@router.get("/v1/version", response_model=VersionInfo)
def version(_: User) -> VersionInfo:
    return VersionInfo(version=__version__, api="v1")

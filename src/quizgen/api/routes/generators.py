"""``/v1/generators``: built-in and uploaded (declarative YAML) generators, and their variants.

The rules live in :mod:`quizgen.services.generators` (the web pages call the same functions).
"""

from __future__ import annotations

from fastapi import APIRouter, Response
from starlette.concurrency import run_in_threadpool

from quizgen.api.deps import Config, Repo, User
from quizgen.api.limits import time_boxed_async
from quizgen.api.schemas import (
    GeneratorList,
    GeneratorPublic,
    GeneratorUpload,
    VariantRequest,
    VariantResponse,
)
from quizgen.services import generators as gens
from quizgen.services.generators import Unavailable  # noqa: F401 - re-exported for callers

router = APIRouter(prefix="/v1/generators", tags=["generators"])
KIND = gens.KIND


def _public(info: gens.GeneratorInfo) -> GeneratorPublic:
    out = GeneratorPublic(**info.as_dict())
    out.model_dump_json()  # anything that cannot be sent fails here, before it is stored
    return out


@router.get("", response_model=GeneratorList)
def list_generators(repo: Repo, caller: User) -> GeneratorList:
    """Built-in generators (public) and the uploaded ones the caller can see."""
    return GeneratorList(generators=[_public(i) for i in gens.listing(repo, caller, _public)])


@router.post("", response_model=GeneratorPublic, status_code=201)
def upload_generator(body: GeneratorUpload, repo: Repo, user: User, cfg: Config) -> GeneratorPublic:
    """Upload a declarative YAML generator (validated and sandboxed before it is stored)."""
    return _public(gens.upload(repo, user, cfg, body.source, body.filename, body.visibility,
                               _public))


@router.get("/{gen_id}", response_model=GeneratorPublic)
def get_generator(gen_id: str, repo: Repo, caller: User) -> GeneratorPublic:
    gen, doc = gens.resolve(repo, caller, gen_id)
    return _public(gens.info_of(repo, gen, doc))


@router.delete("/{gen_id}", status_code=204)
def delete_generator(gen_id: str, repo: Repo, caller: User) -> Response:
    """Remove an uploaded generator (its owner or an admin; anyone else gets 404). Variants
    already stored in banks stay."""
    gens.delete(repo, caller, gen_id)
    return Response(status_code=204)


@router.post("/{gen_id}/variants", response_model=VariantResponse)
async def variants(gen_id: str, body: VariantRequest, repo: Repo, caller: User,
                   cfg: Config) -> VariantResponse:
    """``count`` variants for ``seed`` (variant k = generate(seed, k)); optionally stored."""
    gens.check_count(cfg, body.count)
    gen, items = await time_boxed_async(cfg.request_timeout_seconds, gens.generate, repo, caller,
                                        gen_id, body.seed, body.count, body.as_, body.params)
    stored: list[str] = []
    if body.bank is not None:
        stored = await run_in_threadpool(gens.store, repo, caller, body.bank, items)
    return VariantResponse(generator=gen.id, items=items, stored=stored)

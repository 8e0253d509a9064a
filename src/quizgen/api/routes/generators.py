"""``/v1/generators``: built-in and uploaded (declarative YAML) generators, and their variants.

Uploaded generators are validated and sandboxed by :mod:`quizgen.generators.declarative`;
they are owned like banks (private by default, ``shared`` or ``public``).  Variant requests
are bounded (``max_variants_per_request``) and time boxed.
"""

from __future__ import annotations

import functools
import importlib
from typing import Any

from fastapi import APIRouter, Response
from starlette.concurrency import run_in_threadpool

from quizgen.api.deps import Config, Repo, User
from quizgen.api.limits import time_boxed, time_boxed_async
from quizgen.api.schemas import (
    GeneratorList,
    GeneratorPublic,
    GeneratorUpload,
    VariantRequest,
    VariantResponse,
)
from quizgen.bank import service as svc
from quizgen.bank.repository import DocRec, Repository
from quizgen.domain.items import Item
from quizgen.errors import ConflictError, LimitExceeded, NotFoundError, QuizgenError
from quizgen.generators.base import Generator

router = APIRouter(prefix="/v1/generators", tags=["generators"])
KIND = "generator"


class Unavailable(QuizgenError):
    code = "unavailable"
    http_status = 503


def _load_yaml(source: str, filename: str) -> Generator:
    try:
        mod = importlib.import_module("quizgen.generators.declarative")
    except ModuleNotFoundError:
        raise Unavailable("declarative generators are not available in this build") from None
    gen: Generator = mod.load_yaml_generator(source, filename=filename)
    return gen


@functools.lru_cache(maxsize=256)
def _compiled(doc_id: str, source: str, filename: str) -> Generator:
    return _load_yaml(source, filename)


def _builtin(gen_id: str) -> Generator | None:
    from quizgen.generators.registry import get_generator

    try:
        return get_generator(gen_id)
    except NotFoundError:
        return None


def _described(gen: Generator) -> dict[str, Any]:
    """What listings show of a generator (kept with an upload, so listing compiles nothing)."""
    info: dict[str, Any] = gen.info()
    return {"id": gen.id, "version": str(gen.version), "title": gen.title, "topic": gen.topic,
            "forms": list(gen.forms), "params": list(info.get("params", []))}


def _public(gen: Generator | dict[str, Any], doc: DocRec | None = None,
            owner: str | None = None) -> GeneratorPublic:
    described = gen if isinstance(gen, dict) else _described(gen)
    out = GeneratorPublic(**described, source="uploaded" if doc else "builtin", owner=owner,
                          visibility=doc.visibility if doc else "public")
    out.model_dump_json()  # anything that cannot be sent fails here, before it is stored
    return out


def _from_doc(doc: DocRec) -> Generator:
    return _compiled(doc.id, str(doc.body["source"]), str(doc.body.get("filename", "")))


def _resolve(repo: Repository, caller: svc.Principal, gen_id: str) -> tuple[Generator, DocRec | None]:
    gen = _builtin(gen_id)
    if gen is not None:
        return gen, None
    doc = repo.doc_by_name(KIND, gen_id)
    if doc is None or not svc.can_see_doc(repo, caller, doc):
        raise NotFoundError(f"no generator {gen_id!r}")
    return _from_doc(doc), doc


@router.get("", response_model=GeneratorList)
def list_generators(repo: Repo, caller: User) -> GeneratorList:
    """Built-in generators (public) and the uploaded ones the caller can see."""
    from quizgen.generators.registry import list_generators as builtins

    out = [_public(g) for g in builtins()]
    for doc in repo.list_docs(KIND, caller.reader):
        owner = repo.get_user(doc.owner_id)
        described = doc.body.get("described")
        try:
            out.append(_public(described if isinstance(described, dict) else _from_doc(doc),
                               doc, owner.name if owner else None))
        except (QuizgenError, ValueError, TypeError):
            # a generator that no longer loads (or stored before its text was checked) is
            # not listed; its owner can still DELETE it
            continue
    return GeneratorList(generators=out)


@router.post("", response_model=GeneratorPublic, status_code=201)
def upload_generator(body: GeneratorUpload, repo: Repo, user: User, cfg: Config) -> GeneratorPublic:
    """Upload a declarative YAML generator (validated and sandboxed before it is stored)."""
    owner = svc.require_user(user)
    gen = time_boxed(cfg.request_timeout_seconds, _load_yaml, body.source, body.filename)
    for name in (gen.id, *gen.aliases):  # an alias would give the built-in's item ids
        if _builtin(name) is not None:
            raise ConflictError(f"generator id {name!r} is taken by a built-in generator")
    described = _described(gen)
    _public(described)  # validated whole before anything is stored
    doc = repo.add_doc(KIND, owner, gen.id, {"source": body.source, "filename": body.filename,
                                             "described": described},
                       visibility=body.visibility)
    return _public(described, doc, user.name)


@router.get("/{gen_id}", response_model=GeneratorPublic)
def get_generator(gen_id: str, repo: Repo, caller: User) -> GeneratorPublic:
    gen, doc = _resolve(repo, caller, gen_id)
    owner = repo.get_user(doc.owner_id) if doc else None
    return _public(gen, doc, owner.name if owner else None)


@router.delete("/{gen_id}", status_code=204)
def delete_generator(gen_id: str, repo: Repo, caller: User) -> Response:
    """Remove an uploaded generator (its owner or an admin; anyone else gets 404). Variants
    already stored in banks stay."""
    doc = repo.doc_by_name(KIND, gen_id) if _builtin(gen_id) is None else None
    if doc is None or not (caller.admin or doc.owner_id == caller.user_id):
        raise NotFoundError(f"no uploaded generator {gen_id!r} of yours")
    repo.delete_doc(KIND, doc.id)
    _compiled.cache_clear()
    return Response(status_code=204)


def _generate(repo: Repository, caller: svc.Principal, gen_id: str,
              body: VariantRequest) -> tuple[Generator, list[Item]]:
    gen, _ = _resolve(repo, caller, gen_id)  # an uploaded generator is compiled here
    # an uploaded generator evaluates all of them in one limited worker
    return gen, gen.generate_many(body.seed, range(body.count), body.as_, body.params)


def _store(repo: Repository, caller: svc.Principal, bank_name: str,
           items: list[Item]) -> list[str]:
    bank = svc.bank_for_write(repo, caller, bank_name)
    return [repo.put_item(bank.id, svc.new_item(item), author_id=caller.user_id).ref
            for item in items]


@router.post("/{gen_id}/variants", response_model=VariantResponse)
async def variants(gen_id: str, body: VariantRequest, repo: Repo, caller: User,
                   cfg: Config) -> VariantResponse:
    """``count`` variants for ``seed`` (variant k = generate(seed, k)); optionally stored."""
    if body.count > cfg.max_variants_per_request:
        raise LimitExceeded(f"at most {cfg.max_variants_per_request} variants per request")
    gen, items = await time_boxed_async(cfg.request_timeout_seconds, _generate, repo, caller,
                                        gen_id, body)
    stored: list[str] = []
    if body.bank is not None:
        stored = await run_in_threadpool(_store, repo, caller, body.bank, items)
    return VariantResponse(generator=gen.id, items=items, stored=stored)

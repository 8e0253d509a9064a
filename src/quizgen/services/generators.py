"""Generators as the service sees them: built-in ones and uploaded (declarative YAML) ones.

Uploaded generators are validated and sandboxed by :mod:`quizgen.generators.declarative`;
they are owned like banks (private by default, ``shared`` or ``public``).  Variant requests
are bounded (``max_variants_per_request``) and time boxed.
"""

from __future__ import annotations

import functools
import importlib
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from quizgen.api.limits import time_boxed
from quizgen.bank import service as svc
from quizgen.bank.repository import DocRec, Repository
from quizgen.domain.items import Item
from quizgen.errors import ConflictError, LimitExceeded, NotFoundError, QuizgenError
from quizgen.generators.base import Form, Generator
from quizgen.settings import Settings

KIND = "generator"


class Unavailable(QuizgenError):
    code = "unavailable"
    http_status = 503


@dataclass(frozen=True)
class GeneratorInfo:
    """What a listing shows of one generator (no evaluation needed)."""

    described: dict[str, Any]
    source: str = "builtin"  # builtin | uploaded
    owner: str | None = None
    visibility: str = "public"

    @property
    def id(self) -> str:
        return str(self.described["id"])

    def as_dict(self) -> dict[str, Any]:
        return {**self.described, "source": self.source, "owner": self.owner,
                "visibility": self.visibility}


def load_yaml(source: str, filename: str) -> Generator:
    try:
        mod = importlib.import_module("quizgen.generators.declarative")
    except ModuleNotFoundError:
        raise Unavailable("declarative generators are not available in this build") from None
    gen: Generator = mod.load_yaml_generator(source, filename=filename)
    return gen


@functools.lru_cache(maxsize=256)
def _compiled(doc_id: str, source: str, filename: str) -> Generator:
    return load_yaml(source, filename)


def builtin(gen_id: str) -> Generator | None:
    from quizgen.generators.registry import get_generator

    try:
        return get_generator(gen_id)
    except NotFoundError:
        return None


def described(gen: Generator) -> dict[str, Any]:
    """What listings show of a generator (kept with an upload, so listing compiles nothing)."""
    info: dict[str, Any] = gen.info()
    return {"id": gen.id, "version": str(gen.version), "title": gen.title, "topic": gen.topic,
            "forms": list(gen.forms), "params": list(info.get("params", []))}


def from_doc(doc: DocRec) -> Generator:
    return _compiled(doc.id, str(doc.body["source"]), str(doc.body.get("filename", "")))


def info_of(repo: Repository, gen: Generator | dict[str, Any],
            doc: DocRec | None = None) -> GeneratorInfo:
    owner = repo.get_user(doc.owner_id) if doc else None
    return GeneratorInfo(gen if isinstance(gen, dict) else described(gen),
                         "uploaded" if doc else "builtin", owner.name if owner else None,
                         doc.visibility if doc else "public")


def resolve(repo: Repository, caller: svc.Principal, gen_id: str) -> tuple[Generator, DocRec | None]:
    """The generator ``gen_id`` the caller may use (a built-in one first); else 404."""
    gen = builtin(gen_id)
    if gen is not None:
        return gen, None
    doc = _uploaded(repo, caller, gen_id)
    if doc is None:
        raise NotFoundError(f"no generator {gen_id!r}")
    return from_doc(doc), doc


def _uploaded(repo: Repository, caller: svc.Principal, gen_id: str) -> DocRec | None:
    """The bank names' rule for uploaded generator ids (unique per owner): among those the
    caller can see, the caller's own; else the only one; several is a 409. One
    the caller cannot see takes no part (it answers as an id nobody uses)."""
    seen = [d for d in repo.docs_named(KIND, gen_id) if svc.can_see_doc(repo, caller, d)]
    hits = [d for d in seen if d.owner_id == caller.user_id] or seen
    if len(hits) > 1:
        owners = sorted(u.name if (u := repo.get_user(d.owner_id)) else str(d.owner_id)
                        for d in hits)
        raise ConflictError(f"generator id {gen_id!r} is ambiguous: generators of "
                            + ", ".join(owners) + " are shared with you under it")
    return hits[0] if hits else None


def listing(repo: Repository, caller: svc.Principal,
            check: Any = None) -> list[GeneratorInfo]:
    """Built-in generators (public) and the uploaded ones the caller can see.

    ``check`` (the API's schema) validates each uploaded entry; one that fails is left out."""
    from quizgen.generators.registry import list_generators as builtins

    out = [GeneratorInfo(described(g)) for g in builtins()]
    for doc in repo.list_docs(KIND, caller.reader):
        body = doc.body.get("described")
        try:
            info = info_of(repo, body if isinstance(body, dict) else from_doc(doc), doc)
            if check is not None:
                check(info)
        except (QuizgenError, ValueError, TypeError):
            # a generator that no longer loads (or stored before its text was checked) is
            # not listed; its owner can still delete it
            continue
        out.append(info)
    return out


def upload(repo: Repository, caller: svc.Principal, cfg: Settings, source: str,
           filename: str, visibility: str = "private", check: Any = None) -> GeneratorInfo:
    """Validate and store a declarative YAML generator (compiled in the limited worker)."""
    owner = svc.require_user(caller)
    gen = time_boxed(cfg.request_timeout_seconds, load_yaml, source, filename)
    for name in (gen.id, *gen.aliases):  # an alias would give the built-in's item ids
        if builtin(name) is not None:
            raise ConflictError(f"generator id {name!r} is taken by a built-in generator")
    desc = described(gen)
    if check is not None:
        check(GeneratorInfo(desc))  # validated whole before anything is stored
    doc = repo.add_doc(KIND, owner, gen.id, {"source": source, "filename": filename,
                                             "described": desc},
                       visibility=visibility)
    return GeneratorInfo(desc, "uploaded", caller.name, doc.visibility)


def delete(repo: Repository, caller: svc.Principal, gen_id: str) -> None:
    """Remove an uploaded generator (its owner or an admin; anyone else gets 404)."""
    doc = _uploaded(repo, caller, gen_id) if builtin(gen_id) is None else None
    if doc is None or not (caller.admin or doc.owner_id == caller.user_id):
        raise NotFoundError(f"no uploaded generator {gen_id!r} of yours")
    repo.delete_doc(KIND, doc.id)
    _compiled.cache_clear()


def check_count(cfg: Settings, count: int) -> None:
    if count > cfg.max_variants_per_request:
        raise LimitExceeded(f"at most {cfg.max_variants_per_request} variants per request")


def generate(repo: Repository, caller: svc.Principal, gen_id: str, seed: int, count: int,
             form: Form = "mcq", params: Mapping[str, Any] | None = None
             ) -> tuple[Generator, list[Item]]:
    """Variants ``0 … count-1`` of ``seed`` (call it time boxed; see :func:`check_count`)."""
    gen, _ = resolve(repo, caller, gen_id)  # an uploaded generator is compiled here
    # an uploaded generator evaluates all of them in one limited worker
    return gen, gen.generate_many(seed, range(count), form, dict(params) if params else None)


def store(repo: Repository, caller: svc.Principal, bank_name: str,
          items: list[Item]) -> list[str]:
    bank = svc.bank_for_write(repo, caller, bank_name)
    return [repo.put_item(bank.id, svc.new_item(item), author_id=caller.user_id).ref
            for item in items]


_PREFIX = re.compile(r"^[^\n:]*:(\d+):\s*")


def error_lines(exc: QuizgenError) -> list[tuple[int, str]]:
    """``(line, message)`` for each problem of a refused upload (line 0 when unknown)."""
    out: list[tuple[int, str]] = []
    for p in exc.problems:
        out.append((p.location.line, _PREFIX.sub("", p.message)))
    if not out:
        m = _PREFIX.match(exc.message)
        line = int(m.group(1)) if m else int(getattr(exc, "line", 0) or 0)
        out.append((line, _PREFIX.sub("", exc.message)))
    return out

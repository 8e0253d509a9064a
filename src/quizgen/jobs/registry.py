"""Job kinds: what a job of each kind does, registered by name.

A kind is three functions over its *input document* (plain JSON, kept in the file store so
a worker on another machine reads exactly what the API saw):

* ``plan(doc)`` — the labels of its chunks (one chunk, or one per set / student / item batch);
* ``run_chunk(ctx, doc, seq)`` — one chunk's output (plain JSON, usually file digests). It
  runs any work on user input in a limited child (``quizgen.api.limits.run_stoppable``) and
  must be deterministic: a chunk run twice gives the same output;
* ``join(ctx, job, doc, outputs)`` — the result (plain JSON with ``files`` and the records
  it made), written once; ``undo(ctx, result)`` removes what a join made when another run of
  the same join won.

Adding a kind is one module in ``quizgen/jobs/kinds/`` that calls :func:`register`, and its
name in ``BUILTIN``.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from quizgen.errors import NotFoundError

if TYPE_CHECKING:
    from quizgen.jobs.context import JobContext
    from quizgen.jobs.store import JobRec

Doc = dict[str, Any]
BUILTIN = ("paper", "export", "imports", "scan", "ping")


def _no_undo(ctx: JobContext, result: Doc) -> None:
    return None


def _no_links(result: Doc) -> dict[str, str]:
    return {}


@dataclass(frozen=True)
class JobKind:
    name: str
    plan: Callable[[Doc], list[str]]
    run_chunk: Callable[[JobContext, Doc, int], Doc]
    join: Callable[[JobContext, JobRec, Doc, list[Doc]], Doc]
    undo: Callable[[JobContext, Doc], None] = _no_undo
    links: Callable[[Doc], dict[str, str]] = _no_links  # the records a result made, as URLs
    #: modules a worker imports before its first chunk: a forked child then starts warm,
    #: and no child forks while a thread of its parent is half-way through an import
    preload: tuple[str, ...] = ()
    #: what a worker process makes once, before it forks its chunks' children, for them to
    #: inherit (it must not read any job's input: that is worked on in the children only)
    warm: Callable[[], None] | None = None


_KINDS: dict[str, JobKind] = {}
_loaded = False


def register(kind: JobKind) -> JobKind:
    _KINDS[kind.name] = kind
    return kind


def _load() -> None:
    global _loaded
    if not _loaded:
        for name in BUILTIN:
            importlib.import_module(f"quizgen.jobs.kinds.{name}")
        _loaded = True


def get_kind(name: str) -> JobKind:
    _load()
    try:
        return _KINDS[name]
    except KeyError:
        raise NotFoundError(f"no job kind {name!r}") from None


def kind_names() -> list[str]:
    _load()
    return sorted(_KINDS)


_preloaded = False


def preload(warm: bool = False) -> None:
    """Import every kind and the modules its chunks use (once per process); with ``warm``,
    also make what the kinds' chunks share (a worker, before it takes its first task)."""
    global _preloaded
    if not _preloaded:
        for name in kind_names():
            for module in _KINDS[name].preload:
                importlib.import_module(module)
        from quizgen.exporters.registry import exporter_names
        from quizgen.generators.registry import list_generators
        from quizgen.importers.registry import importer_names

        list_generators()
        exporter_names()
        importer_names()
        _preloaded = True
    if warm:
        for name in kind_names():
            make = _KINDS[name].warm
            if make is not None:
                make()

"""Registry of import formats: each ``quizgen.importers.<module>`` registers its importers.

Modules are imported lazily on the first look-up, and a module that does not exist (yet)
is skipped, so a format becomes available just by adding its module to ``_MODULES``.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from quizgen import forksafe
from quizgen.domain.items import Item
from quizgen.errors import LimitExceeded, NotFoundError, Problem

_MODULES = (
    "text",
    "text2qti",
    "moodle_xml",
    "gift",
    "aiken",
    "qti12",
    "qti21",
    "qti30",
    "jsonfmt",
    "blackboard",
)
_REGISTRY: dict[str, Importer] = {}
_LOADED = False
_LOADING = False
_LOCK = forksafe.rlock()
_item_cap: int | None = None  # set by a server's import worker (a process of its own)


def cap_items(limit: int | None) -> None:
    """Refuse, with :class:`LimitExceeded`, any import that yields more than ``limit`` items
    (in this process; the server sets it in the worker that runs one import)."""
    global _item_cap
    _item_cap = limit


class ItemList(list[Item]):
    """An import's items: stops the import as soon as it passes the process's item cap, so
    a file of a million tiny questions is refused in seconds instead of read to its end."""

    def _check(self, extra: int) -> None:
        if _item_cap is not None and len(self) + extra > _item_cap:
            raise LimitExceeded(f"an import may hold at most {_item_cap} questions")

    def append(self, item: Item) -> None:
        self._check(1)
        super().append(item)

    def extend(self, items: Iterable[Item]) -> None:
        items = list(items)
        self._check(len(items))
        super().extend(items)


@dataclass
class ImportResult:
    """What an import produced: the good items, every problem (error|warning|info), skips."""

    items: list[Item] = field(default_factory=lambda: ItemList())
    problems: list[Problem] = field(default_factory=list)
    skipped: int = 0

    def media_files(self) -> dict[str, bytes]:
        """Bytes of imported media (images…), keyed by the asset path the items refer to."""
        return {}

    @property
    def errors(self) -> list[Problem]:
        return [p for p in self.problems if p.severity == "error"]

    @property
    def warnings(self) -> list[Problem]:
        return [p for p in self.problems if p.severity == "warning"]

    @property
    def ok(self) -> bool:
        return not self.errors


@runtime_checkable
class Importer(Protocol):
    """Reads one file format into items; raises ``ImportError_`` for input it refuses outright
    (binary junk, hostile XML, over-size), and reports recoverable trouble as problems."""

    name: str
    description: str

    def read(self, data: bytes, *, filename: str) -> ImportResult: ...


class _LetterCheck:
    """An importer whose results also warn about options named by letter in explanations and
    feedback: the text stays as imported, but a letter names another option once a paper or
    an LMS shuffles (write ``{{opt:N}}``; see :mod:`quizgen.domain.option_refs`)."""

    def __init__(self, inner: Importer) -> None:
        self._inner = inner
        self.name = inner.name
        self.description = inner.description

    def __getattr__(self, attr: str) -> Any:
        value = getattr(self._inner, attr)
        if attr == "read_path" and callable(value):  # folder import (QTI): checked the same way
            return lambda path: warn_letters(value(path), str(path))
        return value

    def read(self, data: bytes, *, filename: str) -> ImportResult:
        return warn_letters(self._inner.read(data, filename=filename), filename)


def warn_letters(result: ImportResult, filename: str) -> ImportResult:
    """Warn per option letter in an imported item's explanation or feedback.

    Where the item keeps its options in the order written (``shuffle`` off, as in a Moodle
    question with shuffled answers off), a letter names a position for good: it becomes the
    reference ``{{opt:N}}``, which prints that letter again, and needs no warning.
    """
    from quizgen.domain.option_refs import explained_by_letter, letters_as_refs
    from quizgen.errors import Location

    items = []
    for item in result.items:
        if getattr(item, "shuffle", True) is False and explained_by_letter(item):
            item = letters_as_refs(item)
        items.append(item)
        line = item.source.line if item.source is not None and item.source.line else 0
        for label, found, k in explained_by_letter(item):
            result.problems.append(Problem(
                f"item {item.id or '?'}: {label} names an option by its letter {found!r}; kept "
                f"as imported, but shuffled options move: write {{{{opt:{k + 1}}}}} instead",
                Location(filename, line), "warning"))
    result.items[:] = items
    return result


def register(importer: Importer) -> Importer:
    """Add ``importer`` under its ``name`` (a later registration of the same name wins)."""
    _REGISTRY[importer.name] = importer
    return importer


def _load() -> None:
    """Import the shipped modules once; other threads wait until the registry is complete."""
    global _LOADED, _LOADING
    if _LOADED:
        return
    with _LOCK:
        if _LOADED or _LOADING:  # _LOADING: a module being imported asked again (same thread)
            return
        _LOADING = True
        try:
            for mod in _MODULES:
                full = f"quizgen.importers.{mod}"
                try:
                    importlib.import_module(full)
                except ModuleNotFoundError as exc:
                    if exc.name != full:
                        raise
        finally:
            _LOADING = False
        _LOADED = True


def get_importer(name: str) -> Importer:
    """The importer called ``name`` (``-`` and ``_`` are interchangeable)."""
    _load()
    for candidate in (name, name.replace("_", "-"), name.replace("-", "_")):
        if candidate in _REGISTRY:
            found = _REGISTRY[candidate]
            return found if isinstance(found, _LetterCheck) else _LetterCheck(found)
    known = ", ".join(sorted(_REGISTRY)) or "none"
    raise NotFoundError(f"unknown import format {name!r}; known formats: {known}")


def importer_names() -> list[str]:
    _load()
    return sorted(_REGISTRY)

"""Registry of export formats: one module per format registers one exporter."""

from __future__ import annotations

import importlib

from quizgen import forksafe
from quizgen.errors import NotFoundError
from quizgen.exporters.base import Exporter

_REGISTRY: dict[str, Exporter] = {}
_MODULES = (
    "jsonfmt",
    "moodle_xml",
    "gift",
    "aiken",
    "blackboard",
    "qti12",
    "qti21",
    "qti30",
)
_LOADED = False
_LOADING = False
_LOCK = forksafe.rlock()


def register(exporter: Exporter) -> Exporter:
    _REGISTRY[exporter.name] = exporter
    return exporter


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
                try:
                    importlib.import_module(f"quizgen.exporters.{mod}")
                except ModuleNotFoundError as exc:
                    if exc.name != f"quizgen.exporters.{mod}":
                        raise
        finally:
            _LOADING = False
        _LOADED = True


def get_exporter(name: str) -> Exporter:
    _load()
    try:
        return _REGISTRY[name]
    except KeyError:
        known = ", ".join(sorted(_REGISTRY))
        raise NotFoundError(f"unknown format {name!r}; known formats: {known}") from None


def exporter_names() -> list[str]:
    _load()
    return sorted(_REGISTRY)

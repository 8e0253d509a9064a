"""Registry of export formats: one module per format registers one exporter."""

from __future__ import annotations

import importlib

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


def register(exporter: Exporter) -> Exporter:
    _REGISTRY[exporter.name] = exporter
    return exporter


def _load() -> None:
    global _LOADED
    if _LOADED:
        return
    _LOADED = True
    for mod in _MODULES:
        try:
            importlib.import_module(f"quizgen.exporters.{mod}")
        except ModuleNotFoundError as exc:
            if exc.name != f"quizgen.exporters.{mod}":
                raise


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

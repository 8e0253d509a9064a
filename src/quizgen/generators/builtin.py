"""Collects the shipped generators (Python family modules and YAML files) for the registry.

Each family module exposes ``GENERATORS``: a tuple of Generator subclasses. To add a
family, append its module name to :data:`FAMILY_MODULES`.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

from quizgen.generators.base import Generator

FAMILY_MODULES: tuple[str, ...] = (
    "momentum",
    "angular",
    "work_energy",
    "conservative",
    "com",
    "constraints",
    "virtual_work",
    "pendulum",
    "oscillator",
    "atwood",
    "lagrange",
    "bead",
    "charged",
    # written by a second engineer (G2) on the same kit pattern
    "generalised",
    "rotating_bead",
    "charged_particle",
)


def python_generators() -> list[Generator]:
    """One instance of every Python generator class, in module order."""
    out: list[Generator] = []
    for name in FAMILY_MODULES:
        module = importlib.import_module(f"quizgen.generators.{name}")
        out.extend(cls() for cls in module.GENERATORS)
    return out


def load_all(register: Callable[[Generator], Generator]) -> None:
    """Register every shipped generator: the Python families, then the declarative YAML ones."""
    for gen in python_generators():
        register(gen)
    try:
        from quizgen.generators import declarative
    except ModuleNotFoundError as exc:
        if exc.name != "quizgen.generators.declarative":
            raise
        return
    for gen in declarative.load_yaml_generators():
        register(gen)

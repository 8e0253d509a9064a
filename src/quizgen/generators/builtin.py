"""Collects the shipped generators (Python modules and YAML files) for the registry."""

from __future__ import annotations

from collections.abc import Callable

from quizgen.generators.base import Generator


def load_all(register: Callable[[Generator], Generator]) -> None:
    """Register every shipped generator."""

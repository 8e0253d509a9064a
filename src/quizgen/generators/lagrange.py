"""General Lagrangian generators (generalised force, D'Alembert, EOM of a generated system)."""

from __future__ import annotations

from quizgen.generators.base import Generator

GENERATORS: tuple[type[Generator], ...] = ()

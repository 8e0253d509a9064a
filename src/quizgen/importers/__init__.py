"""Importers: files in other formats (text, LMS exports) → items of the native model."""

from quizgen.importers.registry import (
    Importer,
    ImportResult,
    get_importer,
    importer_names,
    register,
)

__all__ = ["ImportResult", "Importer", "get_importer", "importer_names", "register"]

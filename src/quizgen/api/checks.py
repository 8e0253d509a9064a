"""The store's item checks, under the name the API modules import them by."""

from quizgen.bank.checks import FORMULA_CHECK_SECONDS, require_typesettable, typesettable

__all__ = ["FORMULA_CHECK_SECONDS", "require_typesettable", "typesettable"]

"""Checks an item passes before it is stored (API, pages, imports), beyond the model's own
validation."""

from __future__ import annotations

import time
from collections.abc import Sequence

from quizgen.domain.items import Item
from quizgen.errors import Problem, ValidationError

FORMULA_CHECK_SECONDS = 10.0  # time box for checking the formulas of one request's items


def require_typesettable(item: Item, where: str = "body") -> None:
    """422 naming each field whose formula the PDF could not typeset."""
    from quizgen.render.typeset_check import formula_problems

    problems = formula_problems(item, deadline=time.monotonic() + FORMULA_CHECK_SECONDS)
    if problems:
        raise ValidationError(
            f"{where}.{problems[0]}" + (f" (and {len(problems) - 1} more)" if len(problems) > 1
                                        else ""),
            problems=[Problem(f"{where}.{p}") for p in problems])


def typesettable(items: Sequence[Item], *, seconds: float = FORMULA_CHECK_SECONDS
                 ) -> tuple[list[Item], list[Problem]]:
    """The items whose every formula can be typeset, and a problem per item that cannot."""
    from quizgen.render.typeset_check import formula_problems

    deadline = time.monotonic() + seconds
    good: list[Item] = []
    bad: list[Problem] = []
    for item in items:
        problems = formula_problems(item, deadline=deadline)
        if problems:
            bad.append(Problem(f"item {item.id!r} not imported: {problems[0]}"))
        else:
            good.append(item)
    return good, bad

"""Worked-solution writer: the derivation's equations in LaTeX, then the numbers with units.

Generators describe a solution as steps; :meth:`Worked.render` turns them into the item's
Markdown ``explanation`` (display math in ``$$…$$``), so every renderer shows the same thing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache


@lru_cache(maxsize=65536)
def qty(value: float, unit: str, sig: int = 3) -> str:
    """A quantity as LaTeX (``9.81\\ \\mathrm{m/s^2}``), cached: values recur across variants."""
    from quizgen.symbolic.numeric import latex_quantity

    return str(latex_quantity(float(value), unit, sig))


@lru_cache(maxsize=65536)
def num(value: float, sig: int = 3) -> str:
    """A bare number as LaTeX."""
    from quizgen.symbolic.numeric import latex_number

    return str(latex_number(float(value), sig))


@dataclass
class Worked:
    """Collects the steps of a worked solution."""

    lines: list[str] = field(default_factory=list)

    def text(self, markdown: str) -> Worked:
        self.lines.append(markdown)
        return self

    def eq(self, tex: str) -> Worked:
        """A display equation of the derivation."""
        self.lines.append(f"$$\n{tex}\n$$")
        return self

    def sub(self, symbolic: str, numbers: str, result: str) -> Worked:
        """``symbolic = numbers = result`` as one display equation (the substitution step)."""
        self.lines.append(f"$$\n{symbolic} = {numbers} = {result}\n$$")
        return self

    def answer(self, symbol: str, result: str) -> Worked:
        self.lines.append(f"**Answer:** ${symbol} = {result}$")
        return self

    def render(self) -> str:
        return "\n\n".join(self.lines)

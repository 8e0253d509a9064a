"""LaTeX helpers for worked solutions: readable forms and substitution templates.

``readable_form`` picks, among a few equivalent rewrites, the one that prints with the fewest
minus signs and the shortest LaTeX (``√2·√g·√h`` → ``√(2gh)``, ``−m₁v₁/(m₁ − M)`` →
``m₁v₁/(M − m₁)``). ``placeholder`` names stand for values in a LaTeX template of an
expression, so that substituting numbers per variant is a string replacement, not sympy work.
"""

from __future__ import annotations

import sympy


def placeholder(rank: int) -> str:
    """A symbol name standing for a value in the substituted LaTeX.

    Fixed-width base-4 over ``J < Q < W < Z`` so placeholders sort like the names they stand
    for (sympy orders factors by name), and ending in ``X`` so that no LaTeX modifier suffix
    (``dot``, ``hat``, ``bar``, …) applies.
    """
    letters = "JQWZ"
    digits = ""
    n = rank
    for _ in range(4):
        digits = letters[n % 4] + digits
        n //= 4
    return "XQZJ" + digits + "X"


def _half_power_form(e: sympy.Expr) -> sympy.Expr | None:
    """``c·√a·√b/√d`` → ``c·√(ab/d)`` (unevaluated), or None when ``e`` has no such factors."""
    if not isinstance(e, sympy.Mul):
        return None
    half, other = [], []
    for f in e.args:
        if isinstance(f, sympy.Pow) and f.exp in (sympy.Rational(1, 2), sympy.Rational(-1, 2)):
            half.append(f)
        else:
            other.append(f)
    if len(half) < 2:
        return None
    inner = sympy.powsimp(sympy.Mul(*half) ** 2, force=True)
    root = sympy.Pow(inner, sympy.Rational(1, 2), evaluate=False)
    return sympy.Mul(*other, root, evaluate=False) if other else root


def readable_form(e: sympy.Expr) -> sympy.Expr:
    """A readable equivalent of ``e`` for the worked solution (fewest minus signs, shortest).

    Display only: symbols lose their assumptions so that ``√2·√g·√h`` can become ``√(2gh)``.
    """
    plain = e.xreplace({s: sympy.Symbol(s.name) for s in e.free_symbols})
    forms: list[sympy.Expr] = []
    try:  # factored first: it wins ties
        forms += [sympy.factor(plain), plain, sympy.powsimp(plain, force=True)]
    except Exception:  # factor/powsimp can fail on exotic input; the plain form still works
        forms = [plain]
    for c in list(forms):
        n, d = sympy.fraction(sympy.together(c))
        if d != 1:
            flipped = sympy.Mul(-n, sympy.Pow(sympy.expand(-d), -1, evaluate=False),
                                evaluate=False)
            forms.append(flipped)
        h = _half_power_form(c)
        if h is not None:
            forms.append(h)
    return min(forms, key=_score)


def _score(e: sympy.Expr) -> tuple[int, int]:
    text = sympy.latex(e).replace("\\left", "").replace("\\right", "")
    return (text.count("-"), len(text))


def substitution_template(
    expr: sympy.Expr, names: list[str]
) -> tuple[str, dict[str, str]]:
    """LaTeX of ``expr`` with each symbol in ``names`` replaced by a placeholder (× as ``\\cdot``).

    Returns the template and ``name → placeholder``; placeholders sort like the names, so the
    factor order matches the symbolic line.
    """
    marks = {n: placeholder(i) for i, n in enumerate(sorted(names))}
    by_name = {s.name: s for s in expr.free_symbols if isinstance(s, sympy.Symbol)}
    swap = {by_name[n]: sympy.Symbol(marks[n]) for n in names if n in by_name}
    text = sympy.latex(readable_form(expr.xreplace(swap)), mul_symbol="dot")
    return str(text), marks

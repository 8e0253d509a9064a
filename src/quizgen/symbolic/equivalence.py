"""Are two expressions (or equations) the same? Numeric sampling first, sympy only if needed.

Used to prove that no wrong symbolic option of an MCQ is equivalent to the key. Sampling
free symbols at random positive values in [0.3, 3] decides almost every case in
microseconds: one clearly different sample proves inequivalence; agreement everywhere is
taken as equivalence. Only when sampling cannot decide (non-finite values, or differences
close to the tolerance) is ``sympy.simplify(a − b) == 0`` consulted. Results are cached by
the ``srepr`` of the pair.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence

import numpy as np
import sympy
from sympy.core.function import AppliedUndef

from quizgen import forksafe

LOW, HIGH = 0.3, 3.0
_CACHE: dict[tuple[str, str, int, float, int, str], bool] = {}
_LOCK = forksafe.lock()
_CACHE_MAX = 20_000


def _stand_in(prefix: str, e: sympy.Basic) -> sympy.Symbol:
    digest = hashlib.sha1(sympy.srepr(e).encode()).hexdigest()[:12]
    return sympy.Symbol(f"{prefix}{digest}")


def _plain(expr: sympy.Basic) -> sympy.Basic:
    """Replace derivatives and applied undefined functions (``theta(t)``) by stand-in symbols."""
    derivs = {d: _stand_in("D", d) for d in expr.atoms(sympy.Derivative)}
    expr = expr.xreplace(derivs) if derivs else expr
    funcs = {f: _stand_in("F", f) for f in expr.atoms(AppliedUndef)}
    return expr.xreplace(funcs) if funcs else expr


def _as_expr(x: sympy.Basic | int | float) -> sympy.Expr:
    if isinstance(x, bool):
        raise TypeError("not an expression: bool")
    if isinstance(x, int):
        return sympy.Integer(x)
    if isinstance(x, float):
        return sympy.Float(x)
    if isinstance(x, sympy.Equality):
        diff: sympy.Expr = x.lhs - x.rhs
        return diff
    if not isinstance(x, sympy.Expr):
        raise TypeError(f"not an expression: {type(x).__name__}")
    return x


def _sample_values(
    a: sympy.Expr, b: sympy.Expr, samples: int, rng_seed: int
) -> tuple[np.ndarray, np.ndarray]:
    """Both expressions at the same random points (nan where a value is not real/finite)."""
    syms = sorted(a.free_symbols | b.free_symbols, key=lambda s: str(s))
    rng = np.random.default_rng(rng_seed)
    cols = [rng.uniform(LOW, HIGH, samples) for _ in syms]
    out: list[np.ndarray] = []
    for e in (a, b):
        try:
            f = sympy.lambdify(syms, e, modules="numpy")
            with np.errstate(all="ignore"):
                v = np.asarray(f(*cols), dtype=float)
            out.append(np.array(np.broadcast_to(v, (samples,)), dtype=float))
        except Exception:  # not evaluable numerically: leave it to sympy
            out.append(np.full(samples, np.nan))
    return out[0], out[1]


def _decide(va: np.ndarray, vb: np.ndarray, rtol: float) -> bool | None:
    """True/False when sampling decides, None when it cannot."""
    finite = np.isfinite(va) & np.isfinite(vb)
    if not finite.any():
        return None
    da, db = va[finite], vb[finite]
    scale = np.maximum(np.maximum(np.abs(da), np.abs(db)), 1e-300)
    rel = np.abs(da - db) / scale
    atol_hit = np.abs(da - db) <= 1e-12
    if np.any((rel > 1e-6) & ~atol_hit):
        return False
    if finite.sum() < max(2, len(va) // 2):
        return None
    if np.all((rel <= rtol) | atol_hit):
        return True
    return None  # near-equal but above rtol: let sympy decide


def _exact(a: sympy.Expr, b: sympy.Expr) -> bool:
    try:
        return bool(sympy.simplify(a - b) == 0)
    except Exception:  # sympy can fail on exotic input; then they are not provably equal
        return False


def equivalent(
    a: sympy.Basic | int | float,
    b: sympy.Basic | int | float,
    *,
    samples: int = 8,
    rtol: float = 1e-9,
    rng_seed: int = 0,
) -> bool:
    """True when ``a`` and ``b`` are the same function of their free symbols.

    Equations are compared as ``lhs − rhs`` (use :func:`equivalent_equations` when a
    rescaled equation should count as the same).
    """
    ea, eb = _plain(_as_expr(a)), _plain(_as_expr(b))
    assert isinstance(ea, sympy.Expr) and isinstance(eb, sympy.Expr)
    key = (sympy.srepr(ea), sympy.srepr(eb), samples, rtol, rng_seed, "expr")
    with _LOCK:
        if key in _CACHE:
            return _CACHE[key]
    if ea == eb:
        result = True
    else:
        va, vb = _sample_values(ea, eb, samples, rng_seed)
        decided = _decide(va, vb, rtol)
        result = _exact(ea, eb) if decided is None else decided
    with _LOCK:
        if len(_CACHE) >= _CACHE_MAX:
            _CACHE.clear()
        _CACHE[key] = result
    return result


def equivalent_equations(
    a: sympy.Basic,
    b: sympy.Basic,
    *,
    variables: Sequence[str] | None = None,
    groups: int = 4,
    points: int = 4,
    rng_seed: int = 0,
) -> bool:
    """True when ``a: f = 0`` and ``b: g = 0`` differ only by a non-zero factor.

    The factor ``f/g`` may depend on parameters but not on ``variables`` (e.g. the
    coordinates, velocities and accelerations): ``m l² θ̈ + m g l sin θ = 0`` and
    ``θ̈ + (g/l) sin θ = 0`` are the same equation of motion for ``variables=["theta",
    "thetadot", "thetaddot"]``. With ``variables=None`` the factor must be a pure constant.
    """
    fa, fb = _plain(_as_expr(a)), _plain(_as_expr(b))
    assert isinstance(fa, sympy.Expr) and isinstance(fb, sympy.Expr)
    var_set = None if variables is None else frozenset(variables)
    key = (sympy.srepr(fa), sympy.srepr(fb), groups, float(points), rng_seed, f"eq{var_set}")
    with _LOCK:
        if key in _CACHE:
            return _CACHE[key]
    syms = sorted(fa.free_symbols | fb.free_symbols, key=lambda s: str(s))
    rng = np.random.default_rng(rng_seed)
    n = groups * points
    cols = []
    for s_ in syms:
        if var_set is not None and str(s_) not in var_set:
            cols.append(np.repeat(rng.uniform(LOW, HIGH, groups), points))  # fixed per group
        else:
            cols.append(rng.uniform(LOW, HIGH, n))
    vals = []
    for e in (fa, fb):
        try:
            f = sympy.lambdify(syms, e, modules="numpy")
            with np.errstate(all="ignore"):
                v = np.asarray(f(*cols), dtype=float)
            vals.append(np.array(np.broadcast_to(v, (n,)), dtype=float))
        except Exception:
            vals.append(np.full(n, np.nan))
    va, vb = vals
    with np.errstate(all="ignore"):
        ratio = (va / vb).reshape(groups, points) if var_set is not None else va / vb
    ratio = np.atleast_2d(ratio)
    ok_groups = 0
    result = True
    for row in ratio:
        good = row[np.isfinite(row)]
        if len(good) < 2:
            continue
        ok_groups += 1
        if abs(good[0]) < 1e-12 or np.any(np.abs(good - good[0]) > 1e-7 * abs(good[0])):
            result = False
            break
    if ok_groups == 0:
        result = _exact(fa, fb)
    with _LOCK:
        _CACHE[key] = result
    return result


def all_inequivalent(key: sympy.Basic, options: Sequence[sympy.Basic]) -> bool:
    """No option is equivalent to the key nor to another option."""
    items = [key, *options]
    for i in range(len(items)):
        for j in range(i + 1, len(items)):
            if equivalent(items[i], items[j]):
                return False
    return True

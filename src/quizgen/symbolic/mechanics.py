"""Lagrangian mechanics on sympy: Euler–Lagrange equations, accelerations, energy, momenta.

Models are written in plain symbols: a coordinate ``theta``, its velocity ``thetadot`` and
acceleration ``thetaddot``. Internally each coordinate becomes a function of time so that
``d/dt`` is taken properly, and the result is translated back to plain symbols.

``L = T − V − U`` where ``U`` is an optional velocity-dependent (generalised) potential, e.g.
``U = q φ − q v·A`` for a charged particle. Non-conservative generalised forces ``Q_j`` appear
on the right: ``d/dt ∂L/∂q̇_j − ∂L/∂q_j = Q_j``.

A derivation is done once per model *structure* and cached (key: ``sympy.srepr`` of the
inputs); per-variant numbers come from :func:`compile_expr`, a lambdified function of our own
sympy objects that accepts scalars and numpy arrays alike.
"""

from __future__ import annotations

import math
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import sympy

from quizgen import forksafe
from quizgen.errors import GenerationError

CACHE_SIZE = 256
SIMPLIFY_MAX_OPS = 60  # full simplify() only on small expressions (keeps cold derivations fast)


def velocity_name(q: str) -> str:
    return q + "dot"


def acceleration_name(q: str) -> str:
    return q + "ddot"


def tidy(expr: sympy.Expr) -> sympy.Expr:
    """A cheap-but-good simplification: ``simplify`` on small expressions, ``cancel`` otherwise."""
    if sympy.count_ops(expr) <= SIMPLIFY_MAX_OPS:
        out: sympy.Expr = sympy.simplify(expr)
        return out
    cancelled: sympy.Expr = sympy.cancel(expr)
    return cancelled


@dataclass(frozen=True)
class Derivation:
    """Everything derived from one model structure (all in plain symbols)."""

    coords: tuple[str, ...]
    lagrangian: sympy.Expr
    equations: tuple[sympy.Eq, ...]
    accelerations: Mapping[str, sympy.Expr]
    energy: sympy.Expr
    momenta: Mapping[str, sympy.Expr]
    cyclic: tuple[str, ...]
    explicit_time: bool
    seconds: float = 0.0  # cold derivation time
    symbols: Mapping[str, sympy.Symbol] = field(default_factory=dict)


def _free_by_name(*exprs: sympy.Basic) -> dict[str, sympy.Symbol]:
    out: dict[str, sympy.Symbol] = {}
    for e in exprs:
        for s in e.free_symbols:
            if isinstance(s, sympy.Symbol):
                out.setdefault(s.name, s)
    return out


def _as_expr(e: Any, name: str) -> sympy.Expr:
    """Numbers and sympy objects only: text must go through quizgen.symbolic.parse first."""
    if isinstance(e, bool):
        raise GenerationError(f"{name} must be a sympy expression")
    if isinstance(e, int):
        return sympy.Integer(e)
    if isinstance(e, float):
        return sympy.Float(e)
    if not isinstance(e, sympy.Expr):
        raise GenerationError(f"{name} must be a sympy expression (parse text first)")
    return e


class LagrangianModel:
    """A mechanical system given by ``T`` and ``V`` (and optionally ``U`` and ``Q``)."""

    def __init__(
        self,
        coords: Sequence[str],
        T: sympy.Expr,  # noqa: N803 - physics names
        V: sympy.Expr,  # noqa: N803
        *,
        U: sympy.Expr | None = None,  # noqa: N803
        Q: Mapping[str, sympy.Expr] | None = None,  # noqa: N803
        time_symbol: str = "t",
    ) -> None:
        if not coords:
            raise GenerationError("a Lagrangian model needs at least one coordinate")
        if len(set(coords)) != len(coords):
            raise GenerationError("coordinates must be distinct")
        self.coords = tuple(coords)
        self.T = _as_expr(T, "T")
        self.V = _as_expr(V, "V")
        self.U = _as_expr(U, "U") if U is not None else sympy.S.Zero
        self.Q = dict(Q or {})
        unknown = set(self.Q) - set(self.coords)
        if unknown:
            raise GenerationError(f"generalised forces for unknown coordinates {sorted(unknown)}")
        self.time_symbol = time_symbol
        self._derivation: Derivation | None = None

    # -- derivation ---------------------------------------------------------------------------
    @property
    def derivation(self) -> Derivation:
        if self._derivation is None:
            self._derivation = derive(
                self.coords, self.T, self.V, self.U, self.Q, time_symbol=self.time_symbol
            )
        return self._derivation

    def lagrangian(self) -> sympy.Expr:
        return self.derivation.lagrangian

    def euler_lagrange(self) -> list[sympy.Eq]:
        """``d/dt ∂L/∂q̇ − ∂L/∂q = Q`` for each coordinate, in plain symbols."""
        return list(self.derivation.equations)

    def accelerations(self) -> dict[str, sympy.Expr]:
        """Each ``qddot`` solved from the Euler–Lagrange equations."""
        return dict(self.derivation.accelerations)

    def hamiltonian_energy(self) -> sympy.Expr:
        """Energy function ``h = Σ q̇ ∂L/∂q̇ − L`` (conserved when L has no explicit t and Q=0)."""
        return self.derivation.energy

    def energy_conserved(self) -> bool:
        return not self.derivation.explicit_time and all(
            sympy.simplify(q) == 0 for q in self.Q.values()
        )

    def conserved_momenta(self) -> dict[str, sympy.Expr]:
        """``p_j = ∂L/∂q̇_j`` for every cyclic coordinate (∂L/∂q_j = 0 and Q_j = 0)."""
        return {q: self.derivation.momenta[q] for q in self.derivation.cyclic}

    def generalised_momenta(self) -> dict[str, sympy.Expr]:
        return dict(self.derivation.momenta)

    def small_oscillation_omega2(self, equilibrium: Mapping[str, float | sympy.Expr]) -> sympy.Expr:
        """ω² of small oscillations about ``equilibrium`` (one degree of freedom).

        Linearises ``q̈ = f(q, q̇)`` at rest: ω² = −∂f/∂q. A negative value means the
        equilibrium is unstable. For several degrees of freedom use :meth:`normal_mode_omega2`.
        """
        if len(self.coords) != 1:
            raise GenerationError("small_oscillation_omega2 is for one degree of freedom")
        q = self.coords[0]
        syms = self.derivation.symbols
        f = self.derivation.accelerations[q]
        qs, qd = syms[q], syms[velocity_name(q)]
        point = {qs: sympy.nsimplify(equilibrium[q]) if isinstance(equilibrium[q], float)
                 else equilibrium[q], qd: 0}
        rest = f.subs(point)
        if sympy.simplify(rest) != 0:
            raise GenerationError(f"{q} = {equilibrium[q]} is not an equilibrium (q̈ = {rest})")
        omega2: sympy.Expr = tidy(-sympy.diff(f, qs).subs(point))
        return omega2

    def normal_mode_omega2(self, equilibrium: Mapping[str, float | sympy.Expr]) -> list[sympy.Expr]:
        """Eigenvalues of ``M⁻¹K`` at the equilibrium (M from T, K from V), any number of dof."""
        syms = self.derivation.symbols
        qs = [syms[q] for q in self.coords]
        vs = [syms[velocity_name(q)] for q in self.coords]
        point: dict[sympy.Symbol, Any] = {syms[q]: equilibrium[q] for q in self.coords}
        point.update({v: 0 for v in vs})
        M = sympy.Matrix(len(qs), len(qs), lambda i, j: sympy.diff(self.T, vs[i], vs[j]))  # noqa: N806
        K = sympy.Matrix(len(qs), len(qs), lambda i, j: sympy.diff(self.V, qs[i], qs[j]))  # noqa: N806
        A = (M.subs(point)).inv() * K.subs(point)  # noqa: N806
        return [tidy(ev) for ev in A.eigenvals(multiple=True)]


def _key(*parts: Any) -> tuple[Any, ...]:
    out: list[Any] = []
    for p in parts:
        if isinstance(p, sympy.Basic):
            out.append(sympy.srepr(p))
        elif isinstance(p, Mapping):
            out.append(tuple(sorted((k, sympy.srepr(v)) for k, v in p.items())))
        else:
            out.append(p)
    return tuple(out)


_DERIVE_CACHE: OrderedDict[tuple[Any, ...], Derivation] = OrderedDict()
_LOCK = forksafe.lock()


def derive(
    coords: Sequence[str],
    T: sympy.Expr,  # noqa: N803
    V: sympy.Expr,  # noqa: N803
    U: sympy.Expr | None = None,  # noqa: N803
    Q: Mapping[str, sympy.Expr] | None = None,  # noqa: N803
    *,
    time_symbol: str = "t",
) -> Derivation:
    """Derive (or fetch from the structure cache) everything about a model."""
    U = sympy.S.Zero if U is None else U  # noqa: N806
    Q = dict(Q or {})  # noqa: N806
    key = _key(tuple(coords), T, V, U, Q, time_symbol)
    with _LOCK:
        hit = _DERIVE_CACHE.get(key)
        if hit is not None:
            _DERIVE_CACHE.move_to_end(key)
            return hit
    result = _derive(tuple(coords), T, V, U, Q, time_symbol)
    with _LOCK:
        _DERIVE_CACHE[key] = result
        while len(_DERIVE_CACHE) > CACHE_SIZE:
            _DERIVE_CACHE.popitem(last=False)
    return result


def clear_cache() -> None:
    with _LOCK:
        _DERIVE_CACHE.clear()
    _COMPILE_CACHE.clear()


def _derive(
    coords: tuple[str, ...],
    T: sympy.Expr,  # noqa: N803
    V: sympy.Expr,  # noqa: N803
    U: sympy.Expr,  # noqa: N803
    Q: Mapping[str, sympy.Expr],  # noqa: N803
    time_symbol: str,
) -> Derivation:
    start = time.perf_counter()
    by_name = _free_by_name(T, V, U, *Q.values())
    t = by_name.get(time_symbol, sympy.Symbol(time_symbol, real=True))
    plain: dict[str, sympy.Symbol] = {}
    for q in coords:
        for name in (q, velocity_name(q), acceleration_name(q)):
            plain[name] = by_name.get(name, sympy.Symbol(name, real=True))
    funcs = {q: sympy.Function(q)(t) for q in coords}
    to_time: dict[sympy.Basic, sympy.Basic] = {}
    for q in coords:
        to_time[plain[q]] = funcs[q]
        to_time[plain[velocity_name(q)]] = funcs[q].diff(t)
        to_time[plain[acceleration_name(q)]] = funcs[q].diff(t, 2)
    back: list[tuple[sympy.Basic, sympy.Basic]] = []
    for q in coords:  # highest derivative first
        back.append((funcs[q].diff(t, 2), plain[acceleration_name(q)]))
    for q in coords:
        back.append((funcs[q].diff(t), plain[velocity_name(q)]))
    for q in coords:
        back.append((funcs[q], plain[q]))

    def to_plain(e: sympy.Expr) -> sympy.Expr:
        out: sympy.Expr = e.subs(back)
        return out

    L = T - V - U  # noqa: N806
    for q in coords:
        if L.has(plain[acceleration_name(q)]):
            raise GenerationError(f"the Lagrangian must not contain the acceleration of {q}")
    L_t = L.xreplace(to_time)  # noqa: N806
    equations: list[sympy.Eq] = []
    lhs_list: list[sympy.Expr] = []
    momenta: dict[str, sympy.Expr] = {}
    cyclic: list[str] = []
    for q in coords:
        dL_dqdot = sympy.diff(L, plain[velocity_name(q)])  # noqa: N806
        dL_dq = sympy.diff(L, plain[q])  # noqa: N806
        momenta[q] = tidy(dL_dqdot)
        Qj = Q.get(q, sympy.S.Zero)  # noqa: N806
        if sympy.simplify(dL_dq) == 0 and Qj == 0:
            cyclic.append(q)
        ddt = sympy.diff(dL_dqdot.xreplace(to_time), t)
        lhs = sympy.expand(to_plain(ddt) - dL_dq)
        lhs_list.append(lhs - Qj)
        equations.append(sympy.Eq(lhs, Qj))
    del L_t
    acc_syms = [plain[acceleration_name(q)] for q in coords]
    try:
        A, b = sympy.linear_eq_to_matrix(lhs_list, acc_syms)  # noqa: N806
    except sympy.matrices.common.NonLinearMatrixError:  # pragma: no cover - L is quadratic in q̇
        raise GenerationError("the equations of motion are not linear in the accelerations") from None
    if A.det() == 0:
        raise GenerationError("the mass matrix is singular: the coordinates are not independent")
    if len(coords) == 1:
        sol = [b[0] / A[0, 0]]
    else:
        sol = list(A.LUsolve(b))
    accelerations = {q: tidy(s) for q, s in zip(coords, sol, strict=True)}
    energy = sum(
        (plain[velocity_name(q)] * sympy.diff(L, plain[velocity_name(q)]) for q in coords),
        sympy.S.Zero,
    )
    energy = tidy(sympy.expand(energy - L))
    symbols = dict(plain)
    symbols[time_symbol] = t
    return Derivation(
        coords=coords,
        lagrangian=L,
        equations=tuple(equations),
        accelerations=accelerations,
        energy=energy,
        momenta=momenta,
        cyclic=tuple(cyclic),
        explicit_time=L.has(t),
        seconds=time.perf_counter() - start,
        symbols=symbols,
    )


def generalised_force(
    positions: Sequence[Sequence[sympy.Expr]],
    forces: Sequence[Sequence[sympy.Expr]],
    coord: sympy.Symbol,
) -> sympy.Expr:
    """``Q_j = Σ_i F_i · ∂r_i/∂q_j`` for point forces ``F_i`` applied at positions ``r_i``."""
    if len(positions) != len(forces):
        raise GenerationError("give one force per position")
    total: sympy.Expr = sympy.S.Zero
    for r, f in zip(positions, forces, strict=True):
        if len(r) != len(f):
            raise GenerationError("a force and its position need the same number of components")
        total += sum((fi * sympy.diff(ri, coord) for ri, fi in zip(r, f, strict=True)), sympy.S.Zero)
    return tidy(total)


# -- compiled evaluation ------------------------------------------------------------------------

_COMPILE_CACHE: dict[tuple[str, tuple[str, ...], str], Callable[..., Any]] = {}
_COMPILE_LOCK = forksafe.lock()


def compile_expr(
    expr: sympy.Expr, args: Sequence[str | sympy.Symbol], *, backend: str = "numpy"
) -> Callable[..., Any]:
    """A fast numeric function of ``expr`` with positional ``args`` (symbol names or symbols).

    ``backend="numpy"`` works on scalars and numpy arrays (the batched path); ``"math"`` is
    quicker for plain Python floats. Arguments are matched to the expression's free symbols
    by *name* (so assumptions such as ``positive=True`` do not matter). Cached by ``srepr``.
    The expression must be one of our own sympy objects (built by
    :mod:`quizgen.symbolic.parse` or by code), never text.
    """
    if backend not in ("numpy", "math"):
        raise ValueError("backend must be 'numpy' or 'math'")
    names = tuple(a if isinstance(a, str) else a.name for a in args)
    if isinstance(expr, int | float) and not isinstance(expr, bool):
        expr = sympy.Float(expr) if isinstance(expr, float) else sympy.Integer(expr)
    key = (sympy.srepr(expr), names, backend)
    fn = _COMPILE_CACHE.get(key)
    if fn is not None:
        return fn
    free = _free_by_name(expr)
    missing = sorted(set(free) - set(names))
    if missing:
        raise GenerationError(f"expression uses {missing} which are not among the arguments")
    if len(set(names)) != len(names):
        raise GenerationError("argument names must be distinct")
    syms = [free.get(name, sympy.Symbol(name)) for name in names]
    if expr.free_symbols:
        fn = sympy.lambdify(syms, expr, modules=backend, cse=True)
    else:
        constant = _constant_value(expr)

        def fn(*values: Any) -> Any:
            shapes = [np.shape(v) for v in values if np.ndim(v)]
            if shapes and backend == "numpy":
                return np.full(np.broadcast_shapes(*shapes), constant)
            return constant

    with _COMPILE_LOCK:
        if len(_COMPILE_CACHE) > 4096:
            _COMPILE_CACHE.clear()
        _COMPILE_CACHE[key] = fn
    return fn


def _constant_value(expr: sympy.Expr) -> complex | float:
    """A constant expression's value (``nan`` when it does not fit a float).

    Tried first as compiled complex float code: ``evalf`` works in arbitrary precision and
    takes hours on ``sin(exp(exp(exp(3))))`` (the sine's argument has 10^8 digits). When every
    step fits a float, ``evalf`` is quick and gives the machine-independent value.
    """
    try:
        probe = complex(sympy.lambdify([], expr, modules="cmath")())
    except (OverflowError, ValueError, ZeroDivisionError, TypeError):
        return math.nan
    if not (math.isfinite(probe.real) and math.isfinite(probe.imag)):
        return math.nan
    value = complex(expr.evalf())
    return value.real if value.imag == 0 else value


def evaluate(expr: sympy.Expr, values: Mapping[str, float]) -> float:
    """One float value of ``expr`` (compiled; math backend, falling back to numpy)."""
    names = tuple(sorted(_free_by_name(expr)))
    args = [values[n] for n in names]
    try:
        return float(compile_expr(expr, names, backend="math")(*args))
    except (ValueError, ZeroDivisionError, OverflowError, TypeError):
        with np.errstate(all="ignore"):
            out = compile_expr(expr, names)(*np.asarray(args, dtype=float))
        return float(out) if np.isreal(out) else math.nan


# -- user-authored models -----------------------------------------------------------------------


def _parse_and_derive(
    coords: tuple[str, ...],
    texts: tuple[str, str, str | None],
    names: tuple[str, ...],
    time_symbol: str,
) -> Derivation:
    from quizgen.symbolic.parse import parse_expression

    table = {n: sympy.Symbol(n, real=True) for n in names}
    T, V = (parse_expression(t, table) for t in texts[:2])  # noqa: N806
    U = parse_expression(texts[2], table) if texts[2] is not None else None  # noqa: N806
    return _derive(coords, T, V, U if U is not None else sympy.S.Zero, {}, time_symbol)


_WARMED = threading.Event()


def warm_up() -> None:
    """One derivation in this process, so forked workers inherit sympy's imports and caches.

    (sympy imports much of itself lazily on first use; a cold worker would spend a good
    part of its time limit on that.)
    """
    if _WARMED.is_set():
        return
    m, g, l, q, qd = sympy.symbols("m g l q qdot", positive=True)  # noqa: E741
    derive(["q"], m * l**2 * qd**2 / 2, -m * g * l * sympy.cos(q))
    _WARMED.set()


def derive_text(
    coords: Sequence[str],
    T: str,  # noqa: N803
    V: str,  # noqa: N803
    *,
    U: str | None = None,  # noqa: N803
    parameters: Sequence[str] = (),
    time_symbol: str = "t",
    timeout_s: float = 2.0,
    memory_mb: int = 512,
) -> Derivation:
    """Parse and derive a user-authored model (text) in a forked worker with limits.

    ``T``, ``V`` and ``U`` may use the coordinates, their ``…dot`` velocities, the
    ``parameters`` and ``time_symbol``. Parse errors come back as ParseError with a column;
    runaway algebra as LimitExceeded. The result enters the structure cache.
    """
    from quizgen.symbolic.sandbox import run_limited

    warm_up()
    coords = tuple(coords)
    names = tuple(
        dict.fromkeys([*coords, *(velocity_name(q) for q in coords), *parameters, time_symbol])
    )
    key = ("text", coords, T, V, U, names, time_symbol)
    with _LOCK:
        hit = _DERIVE_CACHE.get(key)
    if hit is not None:
        return hit
    result: Derivation = run_limited(
        _parse_and_derive, coords, (T, V, U), names, time_symbol,
        timeout_s=timeout_s, memory_mb=memory_mb,
    )
    with _LOCK:
        _DERIVE_CACHE[key] = result
        while len(_DERIVE_CACHE) > CACHE_SIZE:
            _DERIVE_CACHE.popitem(last=False)
    return result

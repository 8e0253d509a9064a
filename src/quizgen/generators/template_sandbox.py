"""Sandboxed jinja2 for generator templates (stems and worked solutions written in YAML).

Three layers, because the jinja2 sandbox alone blocks attribute tricks but not runaway work:

1. **A whitelist of template constructs**, checked on the parsed template before anything
   runs: text, variables, the formatting filters/functions below, ``if``/``elif``/``else``,
   comparisons and ``and``/``or``/``not``. No loops, macros, assignments, includes,
   attribute or item access, and no arithmetic — answers are never computed in templates,
   and without loops a render takes time proportional to the (capped) template size.
2. :class:`TemplateEnvironment` — ``ImmutableSandboxedEnvironment`` with no globals except
   our formatters, a few harmless filters, ``StrictUndefined``, intercepted binary
   operators and a call budget.
3. User-authored generators render inside :func:`quizgen.symbolic.sandbox.run_limited`
   (a forked child with time and memory limits) — see ``declarative.py``.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Mapping
from typing import Any

from jinja2 import StrictUndefined, TemplateSyntaxError, nodes
from jinja2.exceptions import SecurityError
from jinja2.sandbox import ImmutableSandboxedEnvironment

from quizgen.errors import GenerationError, LimitExceeded, ParseError
from quizgen.symbolic.numeric import (
    format_decimals,
    format_number,
    format_quantity,
    latex_number,
    latex_quantity,
)

MAX_TEMPLATE_CHARS = 20_000
MAX_OUTPUT_CHARS = 100_000
MAX_CALLS = 2_000


def _finite(x: Any) -> float:
    if isinstance(x, bool) or not isinstance(x, int | float):
        raise GenerationError(f"a formatter needs a number, got {type(x).__name__}")
    v = float(x)
    if not math.isfinite(v):
        raise GenerationError("a formatter got a non-finite number")
    return v


def _sig(sig: Any) -> int:
    if isinstance(sig, bool) or not isinstance(sig, int) or not 1 <= sig <= 15:
        raise GenerationError("significant figures must be an integer from 1 to 15")
    return sig


def f_q(value: Any, unit: str = "", sig: int = 3) -> str:
    """``q(m1, 'kg')`` → ``2.50 kg`` (Unicode text)."""
    return format_quantity(_finite(value), str(unit), _sig(sig))


def f_num(value: Any, sig: int = 3) -> str:
    """``num(x)`` → ``9.81`` / ``2.0 × 10⁻³``."""
    return format_number(_finite(value), _sig(sig))


def f_latex(value: Any, unit: str = "", sig: int = 3) -> str:
    """``latex(x, 'm/s^2')`` → ``9.81\\,\\mathrm{m/s^{2}}`` (put inside ``$…$``)."""
    v = _finite(value)
    return latex_quantity(v, str(unit), _sig(sig)) if unit else latex_number(v, _sig(sig))


def f_fixed(value: Any, decimals: int = 2) -> str:
    """``fixed(x, 1)`` → ``2.5`` (fixed decimals, as parameters are shown)."""
    if isinstance(decimals, bool) or not isinstance(decimals, int) or not 0 <= decimals <= 12:
        raise GenerationError("decimals must be an integer from 0 to 12")
    return format_decimals(_finite(value), decimals)


FORMATTERS: dict[str, Callable[..., str]] = {
    "q": f_q,
    "num": f_num,
    "latex": f_latex,
    "fixed": f_fixed,
}
_SAFE_BUILTIN_FILTERS = ("upper", "lower", "capitalize", "title", "trim", "default")

_ALLOWED_NODES: tuple[type[nodes.Node], ...] = (
    nodes.Template,
    nodes.Output,
    nodes.TemplateData,
    nodes.Name,
    nodes.Const,
    nodes.Filter,
    nodes.Call,
    nodes.Keyword,
    nodes.If,
    nodes.Compare,
    nodes.Operand,
    nodes.And,
    nodes.Or,
    nodes.Not,
    nodes.CondExpr,
    nodes.Concat,
    nodes.Test,
)


class TemplateEnvironment(ImmutableSandboxedEnvironment):
    """The sandbox with nothing in it but our formatters, and a budget on calls."""

    intercepted_binops = frozenset({"+", "-", "*", "/", "//", "%", "**"})
    intercepted_unops = frozenset({"-", "+"})

    def __init__(self) -> None:
        super().__init__(autoescape=False, undefined=StrictUndefined, keep_trailing_newline=False)
        self.globals.clear()
        self.globals.update(FORMATTERS)
        kept = {name: self.filters[name] for name in _SAFE_BUILTIN_FILTERS}
        self.filters.clear()
        self.filters.update(kept)
        self.filters.update(FORMATTERS)
        self.budget = threading.local()

    def call_binop(self, context: Any, operator: str, left: Any, right: Any) -> Any:
        raise SecurityError("arithmetic is not allowed in templates")

    def call_unop(self, context: Any, operator: str, arg: Any) -> Any:
        raise SecurityError("arithmetic is not allowed in templates")

    def call(__self, __context: Any, __obj: Any, *args: Any, **kwargs: Any) -> Any:  # noqa: N805
        calls = getattr(__self.budget, "calls", 0) + 1
        __self.budget.calls = calls
        if calls > MAX_CALLS:
            raise LimitExceeded(f"template made more than {MAX_CALLS} calls")
        return super().call(__context, __obj, *args, **kwargs)


ENV = TemplateEnvironment()


def check_template(source: str, *, names: set[str], what: str) -> None:
    """Refuse a template that uses anything outside the whitelist (ParseError with a line).

    ``line`` on the error is relative to the template (1-based); callers add the YAML offset.
    """
    if not isinstance(source, str):
        raise ParseError(f"{what} must be text")
    if len(source) > MAX_TEMPLATE_CHARS:
        raise ParseError(f"{what} is longer than {MAX_TEMPLATE_CHARS} characters", line=1)
    try:
        tree = ENV.parse(source)
    except TemplateSyntaxError as exc:
        raise ParseError(f"{what}: template syntax error: {exc.message}", line=exc.lineno) from None
    all_nodes = list(tree.find_all(nodes.Node))
    for node in all_nodes:  # forbidden constructs first: they are the most telling error
        line = getattr(node, "lineno", 0) or 0
        if not isinstance(node, _ALLOWED_NODES):
            kind = type(node).__name__
            hint = {
                "For": "loops",
                "Getattr": "attribute access",
                "Getitem": "item access",
                "Macro": "macros",
                "Assign": "assignments",
                "Include": "includes",
                "Import": "imports",
                "FromImport": "imports",
                "Extends": "template inheritance",
            }.get(kind, f"'{kind}' constructs")
            if isinstance(node, nodes.BinExpr | nodes.UnaryExpr):
                hint = "arithmetic (answers are computed by the model, not by templates)"
            raise ParseError(f"{what}: {hint} not allowed in templates", line=line)
    for node in all_nodes:
        line = getattr(node, "lineno", 0) or 0
        if isinstance(node, nodes.Name) and node.ctx == "load":
            if node.name not in names and node.name not in FORMATTERS:
                raise ParseError(f"{what}: unknown variable {node.name!r}", line=line)
        if isinstance(node, nodes.Filter) and node.name not in ENV.filters:
            raise ParseError(f"{what}: filter {node.name!r} is not allowed", line=line)
        if isinstance(node, nodes.Call):
            if not isinstance(node.node, nodes.Name) or node.node.name not in FORMATTERS:
                raise ParseError(
                    f"{what}: only the formatters {sorted(FORMATTERS)} can be called", line=line
                )
            if node.dyn_args is not None or node.dyn_kwargs is not None:
                raise ParseError(f"{what}: *args/**kwargs are not allowed", line=line)
        if isinstance(node, nodes.Test) and node.name not in ("defined", "number", "string"):
            raise ParseError(f"{what}: test {node.name!r} is not allowed", line=line)


class CompiledTemplate:
    """A checked template, ready to render with plain values."""

    def __init__(self, source: str, *, names: set[str], what: str) -> None:
        check_template(source, names=names, what=what)
        self.source = source
        self.what = what
        self._template = ENV.from_string(source)
        tree = ENV.parse(source)
        self.static = all(
            isinstance(n, nodes.Template | nodes.Output | nodes.TemplateData)
            for n in tree.find_all(nodes.Node)
        )
        self._static_text = self._template.render() if self.static else ""

    def render(self, context: Mapping[str, Any]) -> str:
        if self.static:  # plain text: nothing to evaluate
            return self._static_text
        ENV.budget.calls = 0
        try:
            out = self._template.render(**context)
        except SecurityError as exc:
            raise GenerationError(f"{self.what}: {exc}") from None
        except LimitExceeded:
            raise
        except GenerationError:
            raise
        except Exception as exc:  # undefined names, formatter misuse, …
            raise GenerationError(f"{self.what}: {type(exc).__name__}: {exc}") from None
        if len(out) > MAX_OUTPUT_CHARS:
            raise LimitExceeded(f"{self.what} renders to more than {MAX_OUTPUT_CHARS} characters")
        return out

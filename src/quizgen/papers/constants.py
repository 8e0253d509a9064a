"""Physical constants in a paper's instructions agree with the ones its questions use.

An instruction such as "Use $g = {{const:g}}\\ \\mathrm{m\\,s^{-2}}$ where needed" is filled
with the value the paper's generated questions compute with (each generator reports it:
:meth:`quizgen.generators.base.Generator.constants`). A value written out instead
("$g = 9.8$") must be that value, else assembly fails: a student would otherwise read one g
above the questions and another in them. Pure: no I/O.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Set

from quizgen.errors import AssemblyError
from quizgen.papers.spec import PaperSpec

CONST_REF = re.compile(r"\{\{\s*const:\s*([A-Za-z_]\w*)\s*\}\}")
# "g = 9.8", "$g=9.81\ \mathrm{m/s^2}$": a stated value of g (not "\log = 2", not "mg = 3")
_STATED = re.compile(r"(?<![\w\\])(g)\s*=\s*(\d+(?:\.\d+)?)")


def _texts(spec: PaperSpec) -> list[str]:
    return [*spec.instructions, *(s.instructions for s in spec.sections)]


def mentions_constants(spec: PaperSpec) -> bool:
    """Whether any instruction quotes a constant (so the questions' values are needed)."""
    return any(CONST_REF.search(t) or _STATED.search(t) for t in _texts(spec))


def format_value(value: float) -> str:
    return f"{value:g}"


def _only_value(name: str, used: Mapping[str, Set[float]]) -> float:
    values = sorted(used.get(name, ()))
    if not values:
        raise AssemblyError(
            f"the instructions quote {name}, but no generated question of the paper uses it"
        )
    if len(values) > 1:
        shown = " and ".join(f"{name} = {format_value(v)}" for v in values)
        raise AssemblyError(f"the paper's questions use {shown}: the instructions cannot quote one")
    return values[0]


def _resolve(text: str, used: Mapping[str, Set[float]]) -> str:
    out = CONST_REF.sub(lambda m: format_value(_only_value(m.group(1), used)), text)
    for m in _STATED.finditer(out):
        name, stated = m.group(1), float(m.group(2))
        if name in used and used[name] != {stated}:
            shown = ", ".join(format_value(v) for v in sorted(used[name]))
            raise AssemblyError(
                f"the instructions state {name} = {m.group(2)} but the questions use "
                f"{name} = {shown}; write {{{{const:{name}}}}} to quote the value they use"
            )
    return out


def resolve_constants(spec: PaperSpec, used: Mapping[str, Set[float]]) -> PaperSpec:
    """The spec with ``{{const:NAME}}`` filled in and stated values checked against ``used``
    (constant name → the values the paper's questions use)."""
    instructions = [_resolve(t, used) for t in spec.instructions]
    sections = [
        s.model_copy(update={"instructions": _resolve(s.instructions, used)}) if s.instructions else s
        for s in spec.sections
    ]
    return spec.model_copy(update={"instructions": instructions, "sections": sections})

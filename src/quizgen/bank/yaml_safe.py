"""Safe YAML for bank files: no tags, bounded size/aliases/nodes, and a line for every node.

PyYAML's ``safe_load`` still expands alias bombs and follows YAML 1.1 (``no`` → ``False``).
Here the composer refuses explicit tags and merge keys, counts aliases, depth and expanded
nodes while building plain Python data itself, and resolves scalars by the YAML 1.2 core
schema, so an option text ``No`` stays a string. Every mapping value and sequence entry gets
its source line recorded under its path, so a validation error can be reported as FILE:LINE.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from quizgen.errors import LimitExceeded, Location, ParseError, Problem

MAX_BYTES = 5 * 1024 * 1024
MAX_ALIASES = 100
MAX_NODES = 200_000
MAX_DEPTH = 64

PathKey = str | int
Path = tuple[PathKey, ...]

_STR = "tag:yaml.org,2002:str"
_NULL = "tag:yaml.org,2002:null"
_BOOL = "tag:yaml.org,2002:bool"
_INT = "tag:yaml.org,2002:int"
_FLOAT = "tag:yaml.org,2002:float"
_SEQ = "tag:yaml.org,2002:seq"
_MAP = "tag:yaml.org,2002:map"

_CORE_RESOLVERS: list[tuple[str, re.Pattern[str], str]] = [
    (_NULL, re.compile(r"^(?:~|null|Null|NULL|)$"), "~nN"),
    (_BOOL, re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), "tTfF"),
    (_INT, re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$"), "-+0123456789"),
    (
        _FLOAT,
        re.compile(
            r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
            r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"
        ),
        "-+.0123456789",
    ),
]


class CoreResolver(yaml.resolver.BaseResolver):
    """YAML 1.2 core-schema implicit typing (null, bool, int, float; everything else str)."""

    yaml_implicit_resolvers: dict[Any, Any] = {}


for _tag, _regexp, _first in _CORE_RESOLVERS:
    CoreResolver.add_implicit_resolver(_tag, _regexp, list(_first))


def resolve_plain(value: str) -> str:
    """The tag a plain (unquoted) scalar ``value`` gets under the core schema."""
    for tag, regexp, _ in _CORE_RESOLVERS:
        if regexp.match(value):
            return tag
    return _STR


def _scalar_value(node: ScalarNode) -> Any:
    value: str = node.value
    tag = node.tag
    if tag == _NULL:
        return None
    if tag == _BOOL:
        return value.lower() == "true"
    if tag == _INT:
        if value.startswith(("0x", "0o")):
            return int(value[2:], 16 if value[1] == "x" else 8)
        return int(value, 10)
    if tag == _FLOAT:
        low = value.lower()
        if low.endswith(".inf"):
            return -math.inf if low.startswith("-") else math.inf
        if low == ".nan":
            return math.nan
        return float(value)
    return value


def _limit(message: str, line0: int, file: str = "") -> LimitExceeded:
    return LimitExceeded(message, problems=[Problem(message, Location(file, line0 + 1))])


def _with_file(exc: LimitExceeded, file: str) -> LimitExceeded:
    problems = [Problem(p.message, Location(file, p.location.line)) for p in exc.problems]
    return LimitExceeded(f"{file or '<input>'}: {exc.message}", problems=problems)


class _LimitedComposer(yaml.composer.Composer, CoreResolver):
    """Composes nodes only (no constructor); refuses tags, counts aliases, bounds depth.

    The events come from libyaml's C parser where PyYAML was built with it (about 4× faster on
    bank files), else from PyYAML's pure-Python reader, scanner and parser; composing stays in
    Python either way, so the limits and line numbers are the same on both.
    """

    max_aliases: int
    alias_count: int
    depth: int

    def _init_limits(self, max_aliases: int) -> None:
        yaml.composer.Composer.__init__(self)
        CoreResolver.__init__(self)
        self.max_aliases = max_aliases
        self.alias_count = 0
        self.depth = 0

    def compose_node(self, parent: Node | None, index: Any) -> Node | None:
        event: Any = self.peek_event()  # type: ignore[attr-defined]
        line0 = event.start_mark.line if event.start_mark is not None else 0
        if isinstance(event, yaml.AliasEvent):
            self.alias_count += 1
            if self.alias_count > self.max_aliases:
                raise _limit(f"more than {self.max_aliases} YAML aliases", line0)
        elif getattr(event, "tag", None) not in (None, "!"):
            raise ParseError(f"YAML tags are not allowed (found {event.tag!r})", line=line0 + 1)
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise _limit(f"YAML nested deeper than {MAX_DEPTH} levels", line0)
        try:
            node: Node | None = yaml.composer.Composer.compose_node(self, parent, index)
        finally:
            self.depth -= 1
        return node


class _PyLoader(
    _LimitedComposer, yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser
):
    """Events from PyYAML's pure-Python parser."""

    def __init__(self, stream: str, max_aliases: int) -> None:
        yaml.reader.Reader.__init__(self, stream)
        yaml.scanner.Scanner.__init__(self)
        yaml.parser.Parser.__init__(self)
        self._init_limits(max_aliases)


_Loader: Any = _PyLoader
if getattr(yaml, "__with_libyaml__", False):
    from yaml._yaml import CParser

    class _CLoader(_LimitedComposer, CParser):
        """Events from libyaml's C parser (same composer and limits as the Python loader)."""

        def __init__(self, stream: str, max_aliases: int) -> None:
            CParser.__init__(self, stream)
            self._init_limits(max_aliases)

        def dispose(self) -> None:
            """CParser keeps no reference cycles to break."""

    _Loader = _CLoader


@dataclass(frozen=True)
class YamlDoc:
    """Plain data (dict/list/str/int/float/bool/None) and the line of every container entry."""

    data: Any
    lines: dict[Path, int] = field(default_factory=dict)
    file: str = ""

    def line_of(self, path: Path) -> int:
        """Line of ``path`` or of its nearest recorded ancestor (1-based; 0 if unknown)."""
        p = tuple(path)
        while p:
            if p in self.lines:
                return self.lines[p]
            p = p[:-1]
        return self.lines.get((), 0)


class _Builder:
    def __init__(self, max_nodes: int) -> None:
        self.max_nodes = max_nodes
        self.count = 0
        self.lines: dict[Path, int] = {}

    def build(self, node: Node, path: Path) -> Any:
        self.count += 1
        if self.count > self.max_nodes:
            raise _limit(
                f"YAML document expands to more than {self.max_nodes} nodes (alias bomb?)",
                node.start_mark.line,
            )
        self.lines.setdefault(path, node.start_mark.line + 1)
        if isinstance(node, ScalarNode):
            return _scalar_value(node)
        if isinstance(node, SequenceNode):
            return [self.build(child, (*path, i)) for i, child in enumerate(node.value)]
        if isinstance(node, MappingNode):
            out: dict[str, Any] = {}
            for key_node, value_node in node.value:
                line = key_node.start_mark.line + 1
                if not isinstance(key_node, ScalarNode):
                    raise ParseError("mapping keys must be plain strings", line=line)
                key = key_node.value
                if key in out:
                    raise ParseError(f"duplicate key {key!r}", line=line)
                self.lines[(*path, key)] = line
                out[key] = self.build(value_node, (*path, key))
            return out
        raise ParseError(f"unsupported YAML node {type(node).__name__}")  # pragma: no cover


def load_yaml(
    source: str | bytes,
    *,
    file: str = "",
    max_bytes: int = MAX_BYTES,
    max_aliases: int = MAX_ALIASES,
    max_nodes: int = MAX_NODES,
) -> YamlDoc:
    """Parse one YAML document safely. Raises ParseError / LimitExceeded with ``file`` and line."""
    size = len(source.encode("utf-8") if isinstance(source, str) else source)
    if size > max_bytes:
        raise _with_file(_limit(f"YAML file larger than {max_bytes} bytes", 0), file)
    if isinstance(source, bytes):
        try:
            text = source.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            raise ParseError(f"not UTF-8 text (byte {exc.start})", file=file, line=1) from None
    else:
        text = source
    loader = _Loader(text, max_aliases)
    try:
        try:
            node = loader.get_single_node()
        except yaml.MarkedYAMLError as exc:
            mark = exc.problem_mark or exc.context_mark
            line = mark.line + 1 if mark is not None else 0
            line = min(line, max(1, len(text.splitlines())))  # "<stream end>" is past the end
            what = " ".join(x for x in (exc.context, exc.problem) if x) or "YAML syntax error"
            if "expected a single document" in what:
                what = "expected a single YAML document"
            raise ParseError(f"YAML syntax error: {what}", file=file, line=line) from None
        except yaml.YAMLError as exc:
            raise ParseError(f"YAML error: {exc}", file=file) from None
        except ParseError as exc:
            raise ParseError(exc.message, file=file, line=exc.line) from None
        except LimitExceeded as exc:
            raise _with_file(exc, file) from None
        if node is None:
            return YamlDoc(None, {}, file)
        builder = _Builder(max_nodes)
        try:
            data = builder.build(node, ())
        except ParseError as exc:
            raise ParseError(exc.message, file=file, line=exc.line) from None
        except LimitExceeded as exc:
            raise _with_file(exc, file) from None
        return YamlDoc(data, builder.lines, file)
    finally:
        loader.dispose()


# ---------------------------------------------------------------- dumping


_DumperBase: Any = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


class _Dumper(_DumperBase):  # type: ignore[misc]
    """Block style, unicode, ``|`` for multi-line text, key order as given.

    libyaml's emitter where PyYAML was built with it (several times faster than the Python
    one); both write block sequences flush with their key (``key:\n- a``), which loads alike.
    """


_YAML_BREAKS = ("\x85", "\u2028", "\u2029", "\r")


def _represent_str(dumper: yaml.SafeDumper, data: str) -> yaml.ScalarNode:
    style: str | None = None
    if any(ch in data for ch in _YAML_BREAKS):
        style = '"'  # PyYAML mangles these line breaks in other styles; escape them
    elif "\n" in data:
        style = "|"
    elif resolve_plain(data) != _STR:
        style = "'"  # would load as a non-string under the core schema
    return dumper.represent_scalar(_STR, data, style=style)


def _represent_float(dumper: yaml.SafeDumper, data: float) -> yaml.ScalarNode:
    if math.isnan(data):
        text = ".nan"
    elif math.isinf(data):
        text = ".inf" if data > 0 else "-.inf"
    else:
        text = repr(data).lower()
        if "." not in text and "e" in text:
            text = text.replace("e", ".0e", 1)
        elif "." not in text:
            text += ".0"
    return dumper.represent_scalar(_FLOAT, text)


_Dumper.add_representer(str, _represent_str)
_Dumper.add_representer(float, _represent_float)


def dump_yaml(data: Any) -> str:
    """Deterministic YAML text for plain data (dicts keep their insertion order)."""
    text: str = yaml.dump(
        data,
        Dumper=_Dumper,
        sort_keys=False,
        allow_unicode=True,
        default_flow_style=False,
        width=100,
        indent=2,
    )
    return text

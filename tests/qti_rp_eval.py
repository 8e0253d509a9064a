"""A QTI 2.1 / 3.0 response-processing evaluator, written from the specification.

It scores one ``assessmentItem`` for a given candidate response the way a spec-following
delivery engine does, so tests check what an engine would award rather than how the XML
looks. Both vocabularies are read: QTI 3.0 ``qti-kebab-case`` names are mapped to the 2.1
camelCase ones (the two versions share one information model).

Semantics follow the QTI 2.1 information model (and the 3.0 text, which is the same):

* outcome variables start at their ``defaultValue``; a numeric outcome without one starts at
  0, any other at NULL;
* ``responseCondition``: the rules of the first ``responseIf``/``responseElseIf`` whose
  expression is *true* run (NULL counts as not true), else those of ``responseElse``;
* ``equal``: with ``toleranceMode`` absolute the result is true when the *second* value lies
  in ``[x - t0, x + t1]`` around the *first* value ``x``; relative: in
  ``[x (1 - t0/100), x (1 + t1/100)]``; ``includeLowerBound``/``includeUpperBound`` (default
  true) say whether the ends belong to the range;
* ``and`` is false if any operand is false, else NULL if any is NULL, else true; ``or`` is
  true if any operand is true, else NULL if any is NULL, else false; comparisons, ``match``,
  ``not``, ``sum`` … are NULL when an operand is NULL;
* ``mapResponse`` sums the mapped values of the *distinct* values of the response (the
  ``defaultValue`` for a value with no entry), then clamps to ``lowerBound``/``upperBound``;
  ``caseSensitive="false"`` entries match strings ignoring case;
* ``isNull`` is true for NULL, an empty container and an empty string.

Anything else (templates, other operators) raises :class:`Unsupported`, so a test fails loudly
when an exporter starts writing something this evaluator does not know.
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

from lxml import etree

NUMERIC = ("float", "integer")


class Unsupported(Exception):
    """The item uses a rule or expression this evaluator does not implement."""


class _Exit(Exception):
    """``exitResponse``: response processing stops here."""


def name(el: etree._Element) -> str:
    """2.1 camelCase name of an element (3.0 ``qti-response-if`` → ``responseIf``)."""
    local = etree.QName(el).localname
    if local.startswith("qti-"):
        head, *rest = local[4:].split("-")
        local = head + "".join(r.capitalize() for r in rest)
    return local


def attr(el: etree._Element, camel: str, default: str | None = None) -> str | None:
    kebab = re.sub(r"([A-Z])", r"-\1", camel).lower()
    value = el.get(camel)
    if value is None:
        value = el.get(kebab)
    return default if value is None else value


def _kids(el: etree._Element) -> list[etree._Element]:
    return [c for c in el if isinstance(c.tag, str)]


@dataclass
class Value:
    """A QTI value: cardinality, base type and the Python value (``None`` is NULL)."""

    cardinality: str
    base_type: str | None
    value: Any

    @property
    def null(self) -> bool:
        v = self.value
        return v is None or (self.cardinality in ("multiple", "ordered") and len(v) == 0) or (
            self.base_type == "string" and v == "")


NULL = Value("single", None, None)


def parse_value(text: str, base_type: str | None) -> Any:
    """A value of ``base_type`` from its XML text (as in ``baseValue`` or ``value``)."""
    t = text.strip()
    if base_type == "float":
        return float(t)
    if base_type == "integer":
        return int(t)
    if base_type == "boolean":
        if t not in ("true", "false", "1", "0"):
            raise Unsupported(f"boolean {t!r}")
        return t in ("true", "1")
    if base_type == "directedPair":
        a, b = t.split()
        return (a, b)
    if base_type == "pair":
        a, b = t.split()
        return frozenset((a, b))
    if base_type == "string":
        return text  # strings keep their spaces
    return t  # identifier, uri


@dataclass
class MapEntry:
    key: Any
    value: float
    case_sensitive: bool


@dataclass
class Mapping:
    default: float
    lower: float | None
    upper: float | None
    entries: list[MapEntry]


@dataclass
class Declaration:
    identifier: str
    cardinality: str
    base_type: str | None
    default: Any = None
    correct: Any = None
    mapping: Mapping | None = None


@dataclass
class Result:
    """Outcome values after response processing."""

    outcomes: dict[str, Value]

    @property
    def score(self) -> float:
        v = self.outcomes["SCORE"].value
        return 0.0 if v is None else float(v)

    def ids(self, outcome: str) -> list[Any]:
        v = self.outcomes[outcome]
        if v.value is None:
            return []
        return list(v.value) if v.cardinality in ("multiple", "ordered") else [v.value]


def _values_of(decl_el: etree._Element, holder: str, base_type: str | None,
               cardinality: str) -> Any:
    for child in _kids(decl_el):
        if name(child) == holder:
            values = [parse_value("".join(v.itertext()), base_type)
                      for v in _kids(child) if name(v) == "value"]
            if cardinality in ("multiple", "ordered"):
                return values
            return values[0] if values else None
    return None


def _declaration(el: etree._Element) -> Declaration:
    card = attr(el, "cardinality") or "single"
    base = attr(el, "baseType")
    d = Declaration(attr(el, "identifier") or "", card, base)
    d.default = _values_of(el, "defaultValue", base, card)
    d.correct = _values_of(el, "correctResponse", base, card)
    for child in _kids(el):
        if name(child) == "mapping":
            entries = [MapEntry(parse_value(attr(e, "mapKey") or "", base),
                                float(attr(e, "mappedValue") or "0"),
                                (attr(e, "caseSensitive") or "true") == "true")
                       for e in _kids(child) if name(e) == "mapEntry"]
            lower, upper = attr(child, "lowerBound"), attr(child, "upperBound")
            d.mapping = Mapping(float(attr(child, "defaultValue") or "0"),
                                None if lower is None else float(lower),
                                None if upper is None else float(upper), entries)
        elif name(child) in ("areaMapping",):
            raise Unsupported("areaMapping")
    return d


@dataclass
class QtiItem:
    """One parsed ``assessmentItem`` (2.1 or 3.0) ready to be scored."""

    root: etree._Element
    responses: dict[str, Declaration] = field(default_factory=dict)
    outcomes: dict[str, Declaration] = field(default_factory=dict)
    processing: etree._Element | None = None

    @classmethod
    def parse(cls, xml: bytes | etree._Element) -> QtiItem:
        root = etree.fromstring(xml) if isinstance(xml, bytes) else xml
        item = cls(root)
        for child in _kids(root):
            n = name(child)
            if n == "responseDeclaration":
                d = _declaration(child)
                item.responses[d.identifier] = d
            elif n == "outcomeDeclaration":
                d = _declaration(child)
                item.outcomes[d.identifier] = d
            elif n == "templateDeclaration":
                raise Unsupported("templated item")
            elif n == "responseProcessing":
                if attr(child, "template") or attr(child, "templateLocation"):
                    if not _kids(child):
                        raise Unsupported("response processing template")
                item.processing = child
        return item

    # --- running ----------------------------------------------------------------------------
    def run(self, responses: dict[str, Any]) -> Result:
        """Score the candidate's ``responses`` (identifier → Python value, None = no answer).

        A float response may be given as the text the candidate typed (``"15.84"``).
        """
        env: dict[str, Value] = {}
        for ident, d in self.responses.items():
            env[ident] = self._response(d, responses.get(ident))
        for ident, d in self.outcomes.items():
            default = d.default
            if default is None and d.cardinality == "single" and d.base_type in NUMERIC:
                default = 0.0 if d.base_type == "float" else 0
            env[ident] = Value(d.cardinality, d.base_type, default)
        self._env = env
        if self.processing is not None:
            try:
                self._rules(_kids(self.processing))
            except _Exit:
                pass
        return Result({k: env[k] for k in self.outcomes})

    def score(self, responses: dict[str, Any] | Any) -> float:
        """SCORE for ``responses``; a bare value is the response to ``RESPONSE``."""
        if not isinstance(responses, dict):
            responses = {"RESPONSE": responses}
        return self.run(responses).score

    @staticmethod
    def _response(d: Declaration, raw: Any) -> Value:
        if raw is None:
            return Value(d.cardinality, d.base_type, [] if d.cardinality != "single" else None)

        def one(x: Any) -> Any:
            if isinstance(x, str) and d.base_type != "string":
                return parse_value(x, d.base_type)
            if d.base_type == "float":
                return float(x)
            return x

        if d.cardinality == "single":
            return Value("single", d.base_type, one(raw))
        return Value(d.cardinality, d.base_type, [one(x) for x in raw])

    def _rules(self, rules: list[etree._Element]) -> None:
        for rule in rules:
            n = name(rule)
            if n == "responseCondition":
                self._condition(rule)
            elif n == "setOutcomeValue":
                self._set(rule)
            elif n == "exitResponse":
                raise _Exit
            else:
                raise Unsupported(f"response rule {n}")

    def _condition(self, cond: etree._Element) -> None:
        for branch in _kids(cond):
            n = name(branch)
            if n in ("responseIf", "responseElseIf"):
                expr, *rules = _kids(branch)
                v = self.eval(expr)
                if v.value is True:
                    self._rules(rules)
                    return
            elif n == "responseElse":
                self._rules(_kids(branch))
                return
            else:
                raise Unsupported(f"in responseCondition: {n}")

    def _set(self, rule: etree._Element) -> None:
        ident = attr(rule, "identifier") or ""
        if ident not in self.outcomes:
            raise Unsupported(f"setOutcomeValue of undeclared {ident!r}")
        d = self.outcomes[ident]
        (expr,) = _kids(rule)
        v = self.eval(expr)
        value = v.value
        if value is not None and d.cardinality == "single":
            if d.base_type == "float":
                value = float(value)
            elif d.base_type == "integer":
                value = int(value)
        self._env[ident] = Value(d.cardinality, d.base_type, value)

    # --- expressions ------------------------------------------------------------------------
    def eval(self, el: etree._Element) -> Value:  # noqa: C901 - one branch per operator
        n = name(el)
        ops = _kids(el)
        if n == "baseValue":
            bt = attr(el, "baseType")
            return Value("single", bt, parse_value(el.text or "", bt))
        if n == "variable":
            ident = attr(el, "identifier") or ""
            if ident not in self._env:
                raise Unsupported(f"variable {ident!r} not declared")
            return self._env[ident]
        if n == "correct":
            d = self.responses[attr(el, "identifier") or ""]
            return Value(d.cardinality, d.base_type, d.correct)
        if n == "mapResponse":
            return self._map_response(attr(el, "identifier") or "")
        if n == "isNull":
            return Value("single", "boolean", self.eval(ops[0]).null)
        if n == "not":
            v = self.eval(ops[0])
            return NULL if v.null else Value("single", "boolean", not v.value)
        if n in ("and", "or"):
            vals = [self.eval(o) for o in ops]
            if n == "and":
                if any(not v.null and v.value is False for v in vals):
                    return Value("single", "boolean", False)
                return NULL if any(v.null for v in vals) else Value("single", "boolean", True)
            if any(not v.null and v.value is True for v in vals):
                return Value("single", "boolean", True)
            return NULL if any(v.null for v in vals) else Value("single", "boolean", False)
        if n in ("gte", "lte", "gt", "lt"):
            a, b = (self.eval(o) for o in ops)
            if a.null or b.null:
                return NULL
            x, y = float(a.value), float(b.value)
            res = {"gte": x >= y, "lte": x <= y, "gt": x > y, "lt": x < y}[n]
            return Value("single", "boolean", res)
        if n == "equal":
            return self._equal(el, *(self.eval(o) for o in ops))
        if n == "match":
            a, b = (self.eval(o) for o in ops)
            if a.null or b.null:
                return NULL
            if a.cardinality != b.cardinality and "ordered" in (a.cardinality, b.cardinality):
                raise Unsupported("match of different cardinalities")
            if a.cardinality == "single":
                return Value("single", "boolean", a.value == b.value)
            if a.cardinality == "multiple":
                return Value("single", "boolean", Counter(a.value) == Counter(b.value))
            return Value("single", "boolean", list(a.value) == list(b.value))
        if n in ("sum", "product"):
            vals = [self.eval(o) for o in ops]
            if any(v.null for v in vals):
                return NULL
            total = 0.0 if n == "sum" else 1.0
            for v in vals:
                total = total + float(v.value) if n == "sum" else total * float(v.value)
            return Value("single", "float", total)
        if n == "subtract":
            a, b = (self.eval(o) for o in ops)
            return NULL if a.null or b.null else Value("single", "float",
                                                       float(a.value) - float(b.value))
        if n in ("multiple", "ordered"):
            items: list[Any] = []
            bt = None
            for o in ops:
                v = self.eval(o)
                if v.null:
                    continue
                bt = bt or v.base_type
                items.extend(v.value if v.cardinality != "single" else [v.value])
            return Value(n, bt, items) if items else NULL
        if n == "member":
            a, b = (self.eval(o) for o in ops)
            if a.null or b.null:
                return NULL
            return Value("single", "boolean", a.value in b.value)
        if n == "containerSize":
            v = self.eval(ops[0])
            return Value("single", "integer", 0 if v.null else len(v.value))
        if n == "contains":
            a, b = (self.eval(o) for o in ops)
            if a.null or b.null:
                return NULL
            have, want = Counter(a.value), Counter(b.value)
            return Value("single", "boolean", all(have[k] >= c for k, c in want.items()))
        raise Unsupported(f"expression {n}")

    @staticmethod
    def _equal(el: etree._Element, a: Value, b: Value) -> Value:
        if a.null or b.null:
            return NULL
        x, y = float(a.value), float(b.value)
        mode = attr(el, "toleranceMode") or "exact"
        if mode == "exact":
            return Value("single", "boolean", x == y)
        tol = [float(t) for t in (attr(el, "tolerance") or "").split()]
        if not tol:
            raise Unsupported("equal without tolerance")
        t0, t1 = tol[0], tol[-1]
        if mode == "absolute":
            lo, hi = x - t0, x + t1
        elif mode == "relative":
            lo, hi = x * (1 - t0 / 100), x * (1 + t1 / 100)
        else:
            raise Unsupported(f"toleranceMode {mode}")
        inc_lo = (attr(el, "includeLowerBound") or "true") == "true"
        inc_hi = (attr(el, "includeUpperBound") or "true") == "true"
        ok = (lo <= y if inc_lo else lo < y) and (y <= hi if inc_hi else y < hi)
        return Value("single", "boolean", ok)

    def _map_response(self, ident: str) -> Value:
        d = self.responses[ident]
        if d.mapping is None:
            raise Unsupported(f"mapResponse of {ident!r} without a mapping")
        v = self._env[ident]
        if v.value is None:
            raise Unsupported("mapResponse of a NULL response (not guarded by isNull)")
        values = [v.value] if v.cardinality == "single" else list(dict.fromkeys(v.value))
        m = d.mapping
        total = 0.0
        for x in values:
            for e in m.entries:
                same = (e.key == x) if e.case_sensitive or not isinstance(x, str) else (
                    e.key.lower() == x.lower())
                if same:
                    total += e.value
                    break
            else:
                total += m.default
        if m.lower is not None:
            total = max(total, m.lower)
        if m.upper is not None:
            total = min(total, m.upper)
        return Value("single", "float", total)

"""A QTI 1.2 ``resprocessing`` evaluator, written from the IMS QTI 1.2.1 ASI specification.

Scores one ``<item>`` for a candidate's responses the way a spec-following engine does:

* ``outcomes/decvar`` declares each variable (``varname`` default ``SCORE``) with its
  ``defaultval`` (0 for numbers); the final value is held to ``minvalue``/``maxvalue``;
* the ``respcondition`` elements are tried in order; when a ``conditionvar`` is true its
  ``setvar`` actions (``Set``, ``Add``, ``Subtract``, ``Multiply``, ``Divide``; default
  ``Set``) and ``displayfeedback`` apply, and processing stops there unless the condition says
  ``continue="Yes"`` (the DTD's default is ``No``);
* the tests side by side inside ``conditionvar`` (and inside ``not``) must all hold (an
  implicit *and*); ``and``, ``or``, ``not``, ``other`` (always true) and ``unanswered``
  combine them;
* ``varequal`` is true when a response to ``respident`` equals the value (``case`` default
  ``No``: ignoring case; numbers compared as numbers for numeric responses); ``vargte``,
  ``varlte``, ``vargt``, ``varlt`` compare numerically.

:func:`canvas_matching_pairs` reads a matching item as Canvas's converter does: every
condition with one ``varequal`` on a response and an ``Add`` to ``SCORE`` names that
response's right match, whatever ``continue`` says.

Anything else raises :class:`Unsupported`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from lxml import etree

NUMERIC_FIB = ("Decimal", "Integer", "Scientific")


class Unsupported(Exception):
    """The item uses something this evaluator does not implement."""


def _ln(el: etree._Element) -> str:
    return etree.QName(el).localname if isinstance(el.tag, str) else ""


def _kids(el: etree._Element) -> list[etree._Element]:
    return [c for c in el if isinstance(c.tag, str)]


def _find(el: etree._Element, local: str) -> etree._Element | None:
    for c in el.iter():
        if _ln(c) == local:
            return c
    return None


def _text(el: etree._Element) -> str:
    return (el.text or "").strip()


def _number(text: str) -> float | None:
    try:
        return float(text.strip())
    except ValueError:
        return None


@dataclass
class Outcome12:
    """What resprocessing produced: variable values and the feedback idents displayed."""

    variables: dict[str, float]
    feedback: list[str] = field(default_factory=list)

    @property
    def score(self) -> float:
        return self.variables.get("SCORE", 0.0)


@dataclass
class Qti12Item:
    item: etree._Element
    numeric: set[str] = field(default_factory=set)

    @classmethod
    def parse(cls, item: etree._Element) -> Qti12Item:
        out = cls(item)
        for resp in item.iter():
            if _ln(resp) == "response_num":
                out.numeric.add(resp.get("ident") or "")
            elif _ln(resp) == "response_str":
                fib = _find(resp, "render_fib")
                if fib is not None and (fib.get("fibtype") or "String") in NUMERIC_FIB:
                    out.numeric.add(resp.get("ident") or "")
        return out

    @property
    def ident(self) -> str:
        return self.item.get("ident") or ""

    def feedback_text(self, ident: str) -> str:
        for fb in self.item.iter():
            if _ln(fb) == "itemfeedback" and fb.get("ident") == ident:
                return " ".join(
                    "".join(m.itertext()) for m in fb.iter() if _ln(m) == "mattext")
        raise KeyError(ident)

    def run(self, responses: dict[str, Any]) -> Outcome12:
        """``responses``: respident → one value, a list of values, or None (unanswered)."""
        resp: dict[str, list[str]] = {}
        for k, v in responses.items():
            if v is None:
                continue
            resp[k] = [str(x) for x in v] if isinstance(v, list | tuple | set) else [str(v)]
        rp = _find(self.item, "resprocessing")
        if rp is None:
            return Outcome12({})
        variables: dict[str, float] = {}
        limits: dict[str, tuple[float | None, float | None]] = {}
        outcomes = _find(rp, "outcomes")
        for dv in _kids(outcomes) if outcomes is not None else []:
            if _ln(dv) != "decvar":
                continue
            var = dv.get("varname") or "SCORE"
            if (dv.get("vartype") or "Integer") not in ("Integer", "Decimal", "Scientific"):
                raise Unsupported(f"decvar vartype {dv.get('vartype')}")
            variables[var] = float(dv.get("defaultval") or 0)
            lo, hi = dv.get("minvalue"), dv.get("maxvalue")
            limits[var] = (None if lo is None else float(lo), None if hi is None else float(hi))
        shown: list[str] = []
        for rc in _kids(rp):
            if _ln(rc) != "respcondition":
                continue
            cv = _find(rc, "conditionvar")
            if cv is None or not self._all(_kids(cv), resp):
                continue
            for action in _kids(rc):
                if _ln(action) == "setvar":
                    var = action.get("varname") or "SCORE"
                    if var not in variables:
                        raise Unsupported(f"setvar of undeclared {var!r}")
                    x = float(_text(action))
                    how = action.get("action") or "Set"
                    cur = variables[var]
                    variables[var] = {"Set": x, "Add": cur + x, "Subtract": cur - x,
                                      "Multiply": cur * x,
                                      "Divide": cur / x if x else cur}[how]
                elif _ln(action) == "displayfeedback":
                    shown.append(action.get("linkrefid") or "")
            if (rc.get("continue") or "No") != "Yes":
                break
        for var, (lo, hi) in limits.items():
            if lo is not None:
                variables[var] = max(variables[var], lo)
            if hi is not None:
                variables[var] = min(variables[var], hi)
        return Outcome12(variables, shown)

    def score(self, responses: dict[str, Any]) -> float:
        return self.run(responses).score

    # --- conditions -------------------------------------------------------------------------
    def _all(self, tests: list[etree._Element], resp: dict[str, list[str]]) -> bool:
        if not tests:
            raise Unsupported("empty condition")
        return all(self._test(t, resp) for t in tests)

    def _test(self, t: etree._Element, resp: dict[str, list[str]]) -> bool:
        n = _ln(t)
        if n == "and":
            return self._all(_kids(t), resp)
        if n == "or":
            return any(self._test(k, resp) for k in _kids(t))
        if n == "not":
            return not self._all(_kids(t), resp)
        if n == "other":
            return True
        rid = t.get("respident") or ""
        given = resp.get(rid, [])
        if n == "unanswered":
            return not given
        value = _text(t)
        if n == "varequal":
            if rid in self.numeric:
                want = _number(value)
                return want is not None and any(_number(g) == want for g in given)
            if (t.get("case") or "No") == "Yes":
                return any(g == value for g in given)
            return any(g.lower() == value.lower() for g in given)
        if n in ("vargte", "varlte", "vargt", "varlt"):
            bound = _number(value)
            if bound is None:
                raise Unsupported(f"{n} with a non-number {value!r}")
            nums = [x for x in (_number(g) for g in given) if x is not None]
            cmp = {"vargte": lambda x: x >= bound, "varlte": lambda x: x <= bound,
                   "vargt": lambda x: x > bound, "varlt": lambda x: x < bound}[n]
            return any(cmp(x) for x in nums)
        raise Unsupported(f"condition {n}")


def canvas_matching_pairs(item: Qti12Item) -> dict[str, str]:
    """respident → right label, as Canvas's converter reads a matching question's scoring."""
    pairs: dict[str, str] = {}
    rp = _find(item.item, "resprocessing")
    for rc in rp.iter() if rp is not None else []:
        if _ln(rc) != "respcondition":
            continue
        tests = [t for t in rc.iter() if _ln(t) == "varequal"]
        adds = [s for s in rc.iter() if _ln(s) == "setvar" and (s.get("action") or "Set") == "Add"]
        if len(tests) == 1 and adds:
            pairs.setdefault(tests[0].get("respident") or "", _text(tests[0]))
    return pairs


def items_of(assessment: bytes) -> list[Qti12Item]:
    root = etree.fromstring(assessment)
    return [Qti12Item.parse(el) for el in root.iter() if _ln(el) == "item"]

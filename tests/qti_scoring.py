"""Drive exported QTI packages through the spec evaluators and compare with what the item means.

The expected score of every response comes from the item model (key, tolerance, fractions,
pairs), worked out here with exact fractions, never from the exported XML. Probes for a
numeric item: the key, both bounds, just inside and just outside each bound (a thousandth of
the tolerance away), as decimal strings the way a candidate types them.
"""

from __future__ import annotations

import io
import itertools
import zipfile
from collections.abc import Iterator
from dataclasses import dataclass
from decimal import Decimal, localcontext
from fractions import Fraction
from typing import Any

from lxml import etree

from quizgen.domain.items import (
    Item,
    MatchingItem,
    MultipleChoiceItem,
    NumericAnswer,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from tests.qti12_rp_eval import Qti12Item, canvas_matching_pairs, items_of
from tests.qti_rp_eval import QtiItem, attr, name


def _decimal_string(x: Fraction) -> str:
    with localcontext() as ctx:
        ctx.prec = 40
        d = Decimal(x.numerator) / Decimal(x.denominator)
    return format(d.normalize(), "f")


def accepted_interval(answer: NumericAnswer) -> tuple[Fraction, Fraction]:
    """The interval the author meant: key ± max(abs, rel·|key|), in the decimals written."""
    key = Fraction(repr(answer.value))
    tol = Fraction(0)
    if answer.tolerance_abs:
        tol = Fraction(repr(answer.tolerance_abs))
    if answer.tolerance_rel:
        tol = max(tol, Fraction(repr(answer.tolerance_rel)) * abs(key))
    return key - tol, key + tol


def numeric_probes(answer: NumericAnswer) -> list[tuple[str, bool]]:
    """(typed response, should it score) at the key, each bound, and just either side."""
    lo, hi = accepted_interval(answer)
    key = Fraction(repr(answer.value))
    points: list[Fraction] = [key]
    if hi > lo:
        eps = (hi - lo) / 2000
        assert eps > abs(key) * Fraction(1, 10**12), "tolerance too small to probe"
        points += [lo, hi, lo + eps, hi - eps, lo - eps, hi + eps]
    else:
        eps = abs(key) / 10**9 or Fraction(1, 10**9)
        points += [key - eps, key + eps]
    return [(_decimal_string(p), lo <= p <= hi) for p in points]


@dataclass
class Check:
    item: str
    response: Any
    expected: float
    got: float

    def __str__(self) -> str:
        return f"{self.item}: response {self.response!r} scored {self.got:g}, " \
               f"expected {self.expected:g}"


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-6 * max(1.0, abs(a), abs(b))


# --- QTI 2.1 / 3.0 -----------------------------------------------------------------------------


def v2_items(package: bytes) -> dict[str, QtiItem]:
    """identifier → parsed item, for every item file of a QTI 2.1/3.0 package."""
    out: dict[str, QtiItem] = {}
    with zipfile.ZipFile(io.BytesIO(package)) as zf:
        for n in zf.namelist():
            if n.startswith("items/") and n.endswith(".xml"):
                root = etree.fromstring(zf.read(n))
                out[root.get("identifier") or n] = QtiItem.parse(root)
    return out


def _children(root: etree._Element, local: str) -> list[etree._Element]:
    return [e for e in root.iter() if isinstance(e.tag, str) and name(e) == local]


def v2_cases(item: Item, q: QtiItem) -> Iterator[tuple[Any, float]]:
    """(response to RESPONSE, expected SCORE) pairs for one item."""
    m = item.marks
    if isinstance(item, NumericItem):
        for text, ok in numeric_probes(item.answer):
            yield text, m if ok else 0.0
        yield None, 0.0
    elif isinstance(item, SingleChoiceItem):
        ids = [attr(c, "identifier") for c in _children(q.root, "simpleChoice")]
        for ident, opt in zip(ids, item.options, strict=True):
            if opt.correct:
                want = m
            elif opt.fraction is not None:
                want = m * opt.fraction / 100
            else:
                want = -item.negative_marks
            yield ident, want
        yield None, 0.0
    elif isinstance(item, MultipleChoiceItem):
        ids = [attr(c, "identifier") for c in _children(q.root, "simpleChoice")]
        fr = item.fractions()
        for r in range(len(ids) + 1):
            for pick in itertools.combinations(range(len(ids)), r):
                want = min(m, max(0.0, sum(m * fr[k] / 100 for k in pick)))
                yield [ids[k] for k in pick] or None, want
    elif isinstance(item, TrueFalseItem):
        yield ("TRUE" if item.answer.value else "FALSE"), m
        yield ("FALSE" if item.answer.value else "TRUE"), 0.0
        yield None, 0.0
    elif isinstance(item, ShortAnswerItem):
        for acc in item.answer.accepted:
            yield acc, m
            variant = acc.swapcase()
            if variant != acc:
                yield variant, 0.0 if item.answer.case_sensitive else m
        yield "certainly not " + item.answer.accepted[0], 0.0
    elif isinstance(item, MatchingItem):
        sets = _children(q.root, "simpleMatchSet")
        src = [attr(c, "identifier") for c in _children(sets[0], "simpleAssociableChoice")]
        dst = [attr(c, "identifier") for c in _children(sets[1], "simpleAssociableChoice")]
        matches = list(dict.fromkeys([p.match for p in item.answer.pairs]
                                     + list(item.answer.distractors)))
        right = [(src[k], dst[matches.index(p.match)]) for k, p in enumerate(item.answer.pairs)]
        n = len(right)
        yield right, m
        for k in range(n):  # one pair wrong: every other one still earns its share
            wrong = list(right)
            wrong[k] = (right[k][0], next(d for d in dst if d != right[k][1]))
            yield wrong, m * (n - 1) / n
        yield None, 0.0


def check_v2(items: list[Item], package: bytes, ident_of: Any) -> tuple[int, list[Check]]:
    """Score every case of every item; returns (cases run, failures)."""
    parsed = v2_items(package)
    runs, bad = 0, []
    for item in items:
        q = parsed[ident_of(item)]
        for response, want in v2_cases(item, q):
            got = q.score(response)
            runs += 1
            if not _close(got, want):
                bad.append(Check(item.id, response, want, got))
    return runs, bad


# --- QTI 1.2 -----------------------------------------------------------------------------------


def qti12_items(package: bytes) -> list[Qti12Item]:
    with zipfile.ZipFile(io.BytesIO(package)) as zf:
        for n in zf.namelist():
            data = zf.read(n)
            if n.endswith(".xml") and b"questestinterop" in data[:400]:
                return items_of(data)
    raise AssertionError("no QTI 1.2 assessment in the package")


def _labels(el: etree._Element) -> list[str]:
    return [lab.get("ident") or "" for lab in el.iter()
            if isinstance(lab.tag, str) and etree.QName(lab).localname == "response_label"]


def _lids(q: Qti12Item) -> list[etree._Element]:
    return [e for e in q.item.iter()
            if isinstance(e.tag, str) and etree.QName(e).localname == "response_lid"]


def qti12_cases(item: Item, q: Qti12Item, *, canvas: bool) -> Iterator[tuple[dict[str, Any],
                                                                             float]]:
    """(responses, expected SCORE in percent) pairs for one item."""
    if isinstance(item, NumericItem):
        for text, ok in numeric_probes(item.answer):
            yield {"response1": text}, 100.0 if ok else 0.0
    elif isinstance(item, SingleChoiceItem):
        ids = _labels(_lids(q)[0])
        for ident, opt in zip(ids, item.options, strict=True):
            if opt.correct:
                want = 100.0
            elif canvas:
                want = 0.0
            elif opt.fraction is not None:
                want = opt.fraction
            else:
                want = -100.0 * item.negative_marks / item.marks if item.marks else 0.0
            yield {"response1": ident}, want
    elif isinstance(item, MultipleChoiceItem):
        ids = _labels(_lids(q)[0])
        fr = item.fractions()
        right = {k for k, o in enumerate(item.options) if o.correct}
        for r in range(len(ids) + 1):
            for pick in itertools.combinations(range(len(ids)), r):
                if canvas:  # all or nothing, the way Canvas's export scores it
                    want = 100.0 if set(pick) == right else 0.0
                else:
                    want = min(100.0, max(0.0, sum(fr[k] for k in pick)))
                yield {"response1": [ids[k] for k in pick]}, want
    elif isinstance(item, TrueFalseItem):
        yield {"response1": "1" if item.answer.value else "2"}, 100.0
        yield {"response1": "2" if item.answer.value else "1"}, 0.0
    elif isinstance(item, ShortAnswerItem):
        for acc in item.answer.accepted:
            yield {"response1": acc}, 100.0
            variant = acc.swapcase()
            if variant != acc:
                yield {"response1": variant}, 0.0 if item.answer.case_sensitive else 100.0
        yield {"response1": "certainly not " + item.answer.accepted[0]}, 0.0
    elif isinstance(item, MatchingItem):
        lids = _lids(q)
        matches = list(dict.fromkeys([p.match for p in item.answer.pairs]
                                     + list(item.answer.distractors)))
        right = {}
        for lid, p in zip(lids, item.answer.pairs, strict=True):
            right[lid.get("ident") or ""] = _labels(lid)[matches.index(p.match)]
        n = len(right)
        yield dict(right), 100.0
        for rid in right:
            wrong = dict(right)
            wrong[rid] = next(x for x in _labels(lids[0]) if x != right[rid])
            yield wrong, 100.0 * (n - 1) / n
        yield {}, 0.0


def check_qti12(items: list[Item], package: bytes, *, canvas: bool) -> tuple[int, list[Check]]:
    parsed = qti12_items(package)
    assert len(parsed) == len(items)
    runs, bad = 0, []
    for item, q in zip(items, parsed, strict=True):
        for responses, want in qti12_cases(item, q, canvas=canvas):
            got = q.score(responses)
            runs += 1
            if not _close(got, want):
                bad.append(Check(item.id, responses, want, got))
        if isinstance(item, MatchingItem):  # Canvas's reading finds every right pair
            want_pairs = dict(next(iter(qti12_cases(item, q, canvas=canvas)))[0])
            if canvas_matching_pairs(q) != want_pairs:
                bad.append(Check(item.id, "Canvas pair reading", 1, 0))
    return runs, bad

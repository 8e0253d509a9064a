"""QTI 2.1 / 2.2 / 3.0 import: single item files or content packages (zip or folder).

Supported interactions: ``choiceInteraction`` (single, multiple, true/false), ``textEntry``
(numeric with tolerance, short answer), ``inlineChoice``, ``extendedText`` (→ essay) and
``matchInteraction``. An item with several supported interactions (a sentence with two gaps)
becomes one item per gap, each showing the whole text with numbered blanks. Templated items,
MathAssess scripts, custom operators and every other interaction are skipped and reported
with member and line; the rest of the package still imports. QTI 3.0 ``qti-`` names are read
through :func:`localname`/:func:`attr`, so one reader serves both versions.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from decimal import Decimal, InvalidOperation, localcontext
from pathlib import Path
from typing import Any

from lxml import etree
from pydantic import ValidationError as PydanticValidationError

from quizgen.domain.items import (
    EssayAnswer,
    EssayItem,
    Item,
    MatchingAnswer,
    MatchingItem,
    MatchPair,
    MultipleChoiceItem,
    NumericAnswer,
    NumericItem,
    Option,
    ShortAnswer,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseAnswer,
    TrueFalseItem,
)
from quizgen.errors import ImportError_, Location, Problem
from quizgen.exporters.common import UsedIds
from quizgen.importers.qti_common import (
    MarkdownWriter,
    QtiImportResult,
    attr,
    collect_images,
    dedupe_id,
    join_blocks,
    line_of,
    localname,
    parse_float,
    tag_localname,
)
from quizgen.importers.registry import register
from quizgen.importers.safexml import parse_xml
from quizgen.importers.safezip import (
    DEFAULT_LIMITS,
    Archive,
    FolderArchive,
    SafeZip,
    is_junk,
    is_zip,
    join_member,
)

QTI2_NAMESPACES = {
    "http://www.imsglobal.org/xsd/imsqti_v2p1": "2.1",
    "http://www.imsglobal.org/xsd/imsqti_v2p2": "2.2",
    "http://www.imsglobal.org/xsd/imsqtiasi_v3p0": "3.0",
}
MEMBER_MAX = DEFAULT_LIMITS.max_member_bytes  # package members: the zip caps apply
UNIT_CLASS = "quizgen-unit"
SUPPORTED = {"choiceInteraction", "textEntryInteraction", "inlineChoiceInteraction",
             "extendedTextInteraction", "matchInteraction"}
_INTERACTION_SUFFIX = "Interaction"
_BLANK = r"\_\_\_\_\_"


class Skip(Exception):
    """This item cannot be imported; the message says why (reported, import goes on)."""

    def __init__(self, message: str, line: int = 0) -> None:
        super().__init__(message)
        self.line = line


@dataclass
class Decl:
    cardinality: str
    base_type: str
    correct: list[str] = field(default_factory=list)
    mapping: dict[str, float] = field(default_factory=dict)
    case_sensitive: dict[str, bool] = field(default_factory=dict)
    default: float = 0.0
    has_mapping: bool = False


def _kids(el: etree._Element, name: str | None = None) -> list[etree._Element]:
    return [c for c in el if isinstance(c.tag, str) and (name is None or localname(c) == name)]


def _walk(el: etree._Element) -> list[tuple[etree._Element, str]]:
    """``el`` and every element below it, in document order, each with its
    :func:`localname` (its tag read once: lxml makes a new string at each reading)."""
    return [(c, tag_localname(c.tag)) for c in el.iter(etree.Element)]


def _next_outside(el: etree._Element) -> etree._Element | None:
    """The first element after ``el`` and its descendants, in document order."""
    node: etree._Element | None = el
    while node is not None:
        sibling = node.getnext()
        while sibling is not None and not isinstance(sibling.tag, str):  # comments, PIs
            sibling = sibling.getnext()
        if sibling is not None:
            return sibling
        node = node.getparent()
    return None


def _find(el: etree._Element, name: str) -> etree._Element | None:
    for c in el.iter(etree.Element):
        if tag_localname(c.tag) == name:
            return c
    return None


def _findall(el: etree._Element, name: str) -> list[etree._Element]:
    return [c for c, n in _walk(el) if n == name]


def _alone(el: etree._Element) -> bool:
    """True if ``el`` is the only content of its paragraph (apart from a unit label)."""
    parent = el.getparent()
    if parent is None or localname(parent) != "p":
        return False
    if (parent.text or "").strip():
        return False
    for c in parent:
        if c is el or (isinstance(c.tag, str) and UNIT_CLASS in (c.get("class") or "").split()):
            if (c.tail or "").strip():
                return False
            continue
        return False
    return True


def _value_text(el: etree._Element) -> str:
    return " ".join("".join(str(t) for t in el.itertext()).split())


class ItemReader:
    """Reads one ``assessmentItem`` element into one or more items."""

    def __init__(self, root: etree._Element, *, where: str, member: str, archive: Archive | None,
                 result: QtiImportResult, used_ids: set[str]) -> None:
        self.root = root
        self.where = where
        self.member = member
        self.archive = archive
        self.result = result
        self.used = used_ids
        self.choice_ids: set[str] = set()
        self.writer = MarkdownWriter(skip=self._special)
        self.gap_no: dict[int, int] = {}  # id(interaction) -> blank number
        self.feedbacks: dict[str, str] = {}
        self.general: list[str] = []
        self._walks: dict[int, tuple[etree._Element, list[tuple[etree._Element, str]]]] = {}

    # --- helpers ----------------------------------------------------------------------------
    def walk(self, el: etree._Element) -> list[tuple[etree._Element, str]]:
        """:func:`_walk` of ``el``, once per element, and for an element inside the item
        the stretch of the item's own walk that ``el`` spans: an item's formulas make its
        tree large (MathML), and reading one looks for a dozen names in it."""
        known = self._walks.get(id(el))
        if known is not None and known[0] is el:  # the element is kept: its id stays its own
            return known[1]
        found = None if el is self.root else self._stretch(el)
        walk = found if found is not None else _walk(el)
        self._walks[id(el)] = (el, walk)
        return walk

    def _stretch(self, el: etree._Element) -> list[tuple[etree._Element, str]] | None:
        """``el``'s subtree as it lies in the item's walk (document order: from ``el`` to
        the first element after its last descendant), or None if ``el`` is not in it."""
        whole = self.walk(self.root)
        try:
            start = whole.index((el, tag_localname(el.tag)))
            after = _next_outside(el)
            end = len(whole) if after is None else whole.index(
                (after, tag_localname(after.tag)), start)
        except ValueError:
            return None
        return whole[start:end]

    def find(self, el: etree._Element, name: str) -> etree._Element | None:
        return next((c for c, n in self.walk(el) if n == name), None)

    def findall(self, el: etree._Element, name: str) -> list[etree._Element]:
        return [c for c, n in self.walk(el) if n == name]

    def _special(self, el: etree._Element) -> str | None:
        name = localname(el)
        if name in ("textEntryInteraction", "inlineChoiceInteraction"):
            n = self.gap_no.get(id(el))
            if n:
                return f"{_BLANK} ({n})"
            return "" if _alone(el) else _BLANK
        if name.endswith(_INTERACTION_SUFFIX) or name in ("rubricBlock", "feedbackBlock",
                                                           "modalFeedback", "prompt",
                                                           "templateBlock", "templateInline",
                                                           "printedVariable", "feedbackInline"):
            return ""
        if name == "span" and UNIT_CLASS in (el.get("class") or "").split():
            return ""
        return None

    def md(self, el: etree._Element | None) -> str:
        if el is None:
            return ""
        return join_blocks(self.writer.blocks(el))

    def md_inline(self, el: etree._Element) -> str:
        return join_blocks(self.writer.blocks(el)).replace("\n\n", " ")

    def decls(self) -> dict[str, Decl]:
        out: dict[str, Decl] = {}
        for rd in _kids(self.root, "responseDeclaration"):
            ident = attr(rd, "identifier") or ""
            d = Decl(attr(rd, "cardinality") or "single", attr(rd, "baseType") or "identifier")
            cr = _find(rd, "correctResponse")
            if cr is not None:
                d.correct = [_value_text(v) for v in _kids(cr, "value")]
            mp = _find(rd, "mapping")
            if mp is not None:
                d.has_mapping = True
                d.default = parse_float(attr(mp, "defaultValue")) or 0.0
                for me in _kids(mp, "mapEntry"):
                    key = (attr(me, "mapKey") or "").strip()
                    d.mapping[key] = parse_float(attr(me, "mappedValue")) or 0.0
                    d.case_sensitive[key] = (attr(me, "caseSensitive") or "true") == "true"
            out[ident] = d
        return out

    def marks(self, decl: Decl | None) -> float:
        for od in _kids(self.root, "outcomeDeclaration"):
            if attr(od, "identifier") == "MAXSCORE":
                dv = _find(od, "value")
                v = parse_float(dv.text if dv is not None else None)
                if v is not None and v > 0:
                    return v
        for od in _kids(self.root, "outcomeDeclaration"):
            if attr(od, "identifier") == "SCORE":
                v = parse_float(attr(od, "normalMaximum"))
                if v is not None and v > 0:
                    return v
        if decl is not None and decl.mapping:
            pos = [v for v in decl.mapping.values() if v > 0]
            if pos:
                return sum(pos) if decl.cardinality == "multiple" else max(pos)
        return 1.0

    # --- main -------------------------------------------------------------------------------
    def read(self) -> list[Item]:
        root = self.root
        for bad in ("templateDeclaration", "templateProcessing"):
            el = self.find(root, bad)
            if el is not None:
                raise Skip("templated item (template variables) is not supported",
                           line_of(el))
        el = self.find(root, "customOperator")
        if el is not None:
            raise Skip("custom operator (e.g. a MathAssess script) is not supported",
                       line_of(el))
        body = self.find(root, "itemBody")
        if body is None:
            raise Skip("item has no itemBody", line_of(root))
        interactions = [el for el, name in self.walk(body)
                        if name.endswith(_INTERACTION_SUFFIX)]
        for el in interactions:
            if localname(el) not in SUPPORTED:
                raise Skip(f"{etree.QName(el).localname} is not supported", line_of(el))
        if not interactions:
            raise Skip("item has no interaction (text only)", line_of(body))
        gaps = [el for el in interactions if localname(el) in ("textEntryInteraction",
                                                               "inlineChoiceInteraction")]
        split = len(interactions) > 1
        if split:
            for k, el in enumerate(gaps):
                self.gap_no[id(el)] = k + 1
            self.result.problems.append(Problem(
                f"item with {len(interactions)} interactions split into {len(interactions)} items",
                Location(self.where, line_of(root)), "warning"))
        decls = self.decls()
        stem = self.md(body)
        base_id = attr(root, "identifier") or Path(self.member).stem
        common = self.common(body)
        items: list[Item] = []
        for k, inter in enumerate(interactions):
            rid = attr(inter, "responseIdentifier") or ""
            decl = decls.get(rid)
            if decl is None:
                raise Skip(f"interaction refers to undeclared response {rid!r}",
                           line_of(inter))
            prompts = [self.md(p) for p in self.findall(body if not split else inter, "prompt")]
            parts = [stem, *prompts]
            if split and id(inter) in self.gap_no:
                parts.append(f"Fill in blank ({self.gap_no[id(inter)]}).")
            this_stem = join_blocks(parts)
            ident = base_id if not split else f"{base_id}-{k + 1}"
            kw = dict(common, id=dedupe_id(ident, self.used), stem=this_stem or "(no text)",
                      marks=self.marks(decl) / (len(interactions) if split else 1))
            items.append(self.build(inter, decl, kw))
        return items

    def common(self, body: etree._Element) -> dict[str, Any]:
        """Fields every item of this file shares: feedback, language, images."""
        general: list[str] = []
        solution = ""
        for mf in [*_kids(self.root, "modalFeedback"), *self.findall(body, "feedbackBlock")]:
            ident = attr(mf, "identifier") or ""
            outcome = attr(mf, "outcomeIdentifier") or ""
            content = _find(mf, "contentBody")
            text = self.md(content if content is not None else mf)
            if not text:
                continue
            if outcome == "FEEDBACK_GENERAL" and ident == "SOLUTION":
                solution = text
            elif outcome == "FEEDBACK_GENERAL" and ident == "GENERAL":
                general.append(text)
            elif outcome == "FEEDBACK" and ident:
                self.feedbacks[ident] = text
            elif text not in general:
                general.append(text)
        kw: dict[str, Any] = {}
        lang = self.root.get("{http://www.w3.org/XML/1998/namespace}lang")
        if lang:
            kw["language"] = lang
        self.general = general
        kw["explanation"] = solution
        images = collect_images(self.writer.images, base=self.member, archive=self.archive,
                                item_id=attr(self.root, "identifier") or "item",
                                result=self.result, where=self.where)
        if images:
            kw["assets"] = images
        return kw

    def general_feedback(self, used: set[str]) -> str:
        extra: list[str] = []
        for i, t in self.feedbacks.items():
            if i not in used and t not in extra and t not in self.general:
                extra.append(t)
        return join_blocks(self.general + extra)

    def build(self, inter: etree._Element, decl: Decl, kw: dict[str, Any]) -> Item:
        name = localname(inter)
        if name in ("choiceInteraction", "inlineChoiceInteraction"):
            return self.choice(inter, decl, kw)
        if name == "textEntryInteraction":
            return self.text_entry(inter, decl, kw)
        if name == "extendedTextInteraction":
            return self.essay(inter, kw)
        return self.match(inter, decl, kw)

    def choice(self, inter: etree._Element, decl: Decl, kw: dict[str, Any]) -> Item:
        tag = "inlineChoice" if localname(inter) == "inlineChoiceInteraction" else "simpleChoice"
        choices = _kids(inter, tag)
        ids = [attr(c, "identifier") or "" for c in choices]
        texts = [self.md_inline(c) for c in choices]
        shuffle = (attr(inter, "shuffle") or "false") == "true"
        marks = float(kw["marks"])
        lowered = [t.strip().lower() for t in texts]
        if len(ids) == 2 and decl.correct and decl.cardinality == "single" and (
                set(ids) == {"TRUE", "FALSE"} or set(lowered) == {"true", "false"}):
            true_id = ids[lowered.index("true")] if "true" in lowered else "TRUE"
            false_id = ids[1 - ids.index(true_id)]
            return TrueFalseItem(answer=TrueFalseAnswer(value=decl.correct[0] == true_id),
                                 feedback_true=self.feedbacks.get(true_id, ""),
                                 feedback_false=self.feedbacks.get(false_id, ""),
                                 general_feedback=self.general_feedback(set(ids)), **kw)
        multiple = decl.cardinality == "multiple" or attr(inter, "maxChoices") not in (None, "1")
        if decl.cardinality == "single":
            multiple = False
        if decl.has_mapping and multiple:
            correct = {k for k, v in decl.mapping.items() if v > 0}
        else:
            correct = set(decl.correct)
            if not correct and decl.mapping:
                best = max(decl.mapping.values())
                correct = {k for k, v in decl.mapping.items() if v == best and v > 0}
        if not correct:
            raise Skip("choice item without a correct response", line_of(inter))
        options: list[dict[str, Any]] = []
        for c, ident, text in zip(choices, ids, texts, strict=True):
            fraction: float | None = None
            if ident in decl.mapping and marks > 0:
                fraction = round(100.0 * decl.mapping[ident] / marks, 6)
            options.append(dict(text=text or "(empty)", correct=ident in correct,
                                fixed_position=(attr(c, "fixed") or "false") == "true",
                                feedback=self.feedbacks.get(ident, ""), fraction=fraction))
        fb = self.general_feedback(set(ids))
        if multiple:
            self._mc_fractions(options)
            return MultipleChoiceItem(options=[Option(**o) for o in options], shuffle=shuffle,
                                      general_feedback=fb, **kw)
        negative = 0.0
        if decl.has_mapping and decl.default < 0:
            negative = -decl.default
        for o in options:
            frac = o["fraction"]
            if o["correct"] or frac is None or frac >= 0:
                o["fraction"] = None
            else:
                o["fraction"] = max(-100.0, frac)
        if len([o for o in options if o["correct"]]) > 1:
            raise Skip("single-choice item with several correct responses", line_of(inter))
        return SingleChoiceItem(options=[Option(**o) for o in options], shuffle=shuffle,
                                general_feedback=fb, negative_marks=negative, **kw)

    @staticmethod
    def _mc_fractions(options: list[dict[str, Any]]) -> None:
        """Keep explicit fractions only where they differ from the equal-share default."""
        n = sum(1 for o in options if o["correct"])
        share = 100.0 / n
        given = [o["fraction"] for o in options]
        default = [share if o["correct"] else -share for o in options]
        if all(g is not None and abs(g - d) < 1e-4 for g, d in zip(given, default, strict=True)):
            for o in options:
                o["fraction"] = None
            return
        for o in options:
            if o["correct"]:
                if o["fraction"] is None or o["fraction"] <= 0:
                    o["fraction"] = share
            elif o["fraction"] is not None:
                o["fraction"] = max(-100.0, min(0.0, o["fraction"]))
            else:
                o["fraction"] = 0.0
        total = sum(o["fraction"] for o in options if o["correct"])
        if abs(total - 100) > 0.01:
            for o in options:
                if o["correct"]:
                    o["fraction"] = o["fraction"] * 100.0 / total

    def text_entry(self, inter: etree._Element, decl: Decl, kw: dict[str, Any]) -> Item:
        fb = self.general_feedback(set())
        if decl.base_type in ("float", "integer"):
            rid = attr(inter, "responseIdentifier") or ""
            rp = self.find(self.root, "responseProcessing")
            bounds = _bounds(rp, rid) if rp is not None else None
            if not decl.correct and bounds is not None:  # only a range: its midpoint is the key
                decl.correct = [str((bounds[0] + bounds[1]) / 2)]
            if not decl.correct:
                raise Skip("numeric entry without a correct response", line_of(inter))
            value = parse_float(decl.correct[0])
            if value is None:
                raise Skip(f"numeric answer {decl.correct[0]!r} is not a number",
                           line_of(inter))
            abs_tol, rel_tol = self._tolerance(rid, value)
            unit = ""
            parent = inter.getparent()
            if parent is not None:
                for span in parent:
                    if isinstance(span.tag, str) and UNIT_CLASS in (span.get("class") or "").split():
                        unit = _value_text(span)
            return NumericItem(answer=NumericAnswer(value=value, tolerance_abs=abs_tol,
                                                    tolerance_rel=rel_tol, unit=unit),
                               general_feedback=fb, **kw)
        accepted: list[str] = []
        for v in decl.correct + [k for k, v in decl.mapping.items() if v > 0]:
            v = v.strip()
            if v and v not in accepted:
                accepted.append(v)
        if not accepted:
            raise Skip("text entry without a correct response", line_of(inter))
        case = all(decl.case_sensitive.get(a, True) for a in accepted) if decl.mapping else True
        return ShortAnswerItem(answer=ShortAnswer(accepted=accepted, case_sensitive=case),
                               general_feedback=fb, **kw)

    def _tolerance(self, rid: str, key: float) -> tuple[float | None, float | None]:
        """(absolute, relative) tolerance of the numeric response ``rid`` with key ``key``.

        Reads explicit bounds (``gte``/``lte`` of the response against constants inside an
        ``and``, as quizgen writes them) or an ``equal`` with a tolerance mode.
        """
        rp = self.find(self.root, "responseProcessing")
        if rp is None:
            return None, None
        bounds = _bounds(rp, rid)
        if bounds is not None:
            with localcontext() as ctx:
                ctx.prec = 60
                centre = Decimal(repr(key))
                width = max(centre - bounds[0], bounds[1] - centre)
            return (float(width) or None), None
        for eq in _findall(rp, "equal"):
            mode = attr(eq, "toleranceMode") or "exact"
            tol = (attr(eq, "tolerance") or "").split()
            t = parse_float(tol[0]) if tol else None
            if mode == "absolute" and t:
                return abs(t), None
            if mode == "relative" and t:
                return None, abs(t) / 100.0
            return None, None
        return None, None

    def essay(self, inter: etree._Element, kw: dict[str, Any]) -> Item:
        grader = ""
        body = self.find(self.root, "itemBody")
        if body is not None:
            for rb in self.findall(body, "rubricBlock"):
                if "scorer" in (attr(rb, "view") or ""):
                    cb = _find(rb, "contentBody")
                    grader = join_blocks([grader, self.md(cb if cb is not None else rb)])
        answer = EssayAnswer(grader_info=grader,
                             response_template=attr(inter, "placeholderText") or "")
        return EssayItem(answer=answer, general_feedback=self.general_feedback(set()), **kw)

    def match(self, inter: etree._Element, decl: Decl, kw: dict[str, Any]) -> Item:
        sets = _kids(inter, "simpleMatchSet")
        if len(sets) != 2:
            raise Skip("match interaction without two match sets", line_of(inter))
        src = {attr(c, "identifier") or "": self.md_inline(c)
               for c in _kids(sets[0], "simpleAssociableChoice")}
        dst = {attr(c, "identifier") or "": self.md_inline(c)
               for c in _kids(sets[1], "simpleAssociableChoice")}
        pairs: list[MatchPair] = []
        used: set[str] = UsedIds()
        for value in decl.correct:
            a, _, b = value.partition(" ")
            if a in src and b in dst:
                pairs.append(MatchPair(prompt=src[a], match=dst[b]))
                used.add(b)
        if len(pairs) < 2:
            raise Skip("match interaction with fewer than two correct pairs",
                       line_of(inter))
        distractors = [t for i, t in dst.items() if i not in used]
        shuffle = (attr(inter, "shuffle") or "false") == "true"
        return MatchingItem(answer=MatchingAnswer(pairs=pairs, distractors=distractors),
                            shuffle=shuffle, general_feedback=self.general_feedback(set()), **kw)


_LOWER = {"gte": True, "gt": True, "lte": False, "lt": False}


def _bounds(rp: etree._Element, rid: str) -> tuple[Decimal, Decimal] | None:
    """``(lower, upper)`` from an ``and`` of ``variable rid`` compared with two constants."""
    for both in _findall(rp, "and"):
        lower: Decimal | None = None
        upper: Decimal | None = None
        for cmp in _kids(both):
            name = localname(cmp)
            ops = _kids(cmp)
            if name not in _LOWER or len(ops) != 2:
                continue
            var, const = ops
            if localname(var) != "variable" or attr(var, "identifier") != rid or \
                    localname(const) != "baseValue":
                continue
            try:
                value = Decimal((const.text or "").strip())
            except InvalidOperation:
                continue
            if not value.is_finite():
                continue
            if _LOWER[name]:
                lower = value
            else:
                upper = value
        if lower is not None and upper is not None and lower <= upper:
            return lower, upper
    return None


def _read_item_root(root: etree._Element, *, where: str, member: str, archive: Archive | None,
                    result: QtiImportResult, used: set[str]) -> None:
    reader = ItemReader(root, where=where, member=member, archive=archive, result=result,
                        used_ids=used)
    try:
        items = reader.read()
    except Skip as exc:
        result.skipped += 1
        result.problems.append(Problem(f"item skipped: {exc}", Location(where, exc.line),
                                       "warning"))
        return
    except PydanticValidationError as exc:
        result.skipped += 1
        err = exc.errors()[0] if exc.errors() else {"msg": "invalid", "loc": ()}
        where_in = ".".join(str(x) for x in err.get("loc", ()))
        result.problems.append(Problem(
            f"item skipped: not a valid item ({where_in + ': ' if where_in else ''}{err['msg']})",
            Location(where, line_of(root)), "warning"))
        return
    except ValueError as exc:
        result.skipped += 1
        first = str(exc).splitlines()
        msg = first[-1].strip() if first else "invalid"
        result.problems.append(Problem(f"item skipped: not a valid item ({msg})",
                                       Location(where, line_of(root)), "warning"))
        return
    result.items.extend(items)
    if reader.writer.approx_math:
        result.problems.append(Problem(
            f"{reader.writer.approx_math} formula(s) without TeX annotation converted from "
            "MathML approximately", Location(where, line_of(root)), "info"))


def _check_root(root: etree._Element, where: str) -> str:
    ns = etree.QName(root).namespace or ""
    if ns not in QTI2_NAMESPACES:
        raise ImportError_(f"{where}: not a QTI 2.x/3.0 document (root {root.tag!r})")
    return localname(root)


def _manifest_items(archive: Archive) -> list[str]:
    """Item hrefs in manifest order (or every .xml member when there is no manifest)."""
    names = archive.names()
    if "imsmanifest.xml" in archive:
        man = parse_xml(archive.read("imsmanifest.xml"), filename="imsmanifest.xml")
        hrefs: list[str] = []
        for res in man.iter():
            if not isinstance(res.tag, str) or etree.QName(res).localname != "resource":
                continue
            rtype = res.get("type") or ""
            if "imsqti_item" not in rtype and "imsqti_test" not in rtype and \
                    "imsqti_assessment" not in rtype:
                continue
            href = res.get("href")
            if href is None:
                for f in res:
                    if isinstance(f.tag, str) and etree.QName(f).localname == "file":
                        href = f.get("href")
                        break
            if href:
                member = join_member("", href)
                if member and member not in hrefs:
                    hrefs.append(member)
        if hrefs:
            return hrefs
    return [n for n in names if n.lower().endswith(".xml") and n != "imsmanifest.xml"]


class Qti2Importer:
    """Reads QTI 2.1/2.2/3.0 items and packages (``name`` picks only the registry label)."""

    def __init__(self, name: str, description: str) -> None:
        self.name = name
        self.description = description

    def read(self, data: bytes, *, filename: str) -> QtiImportResult:
        if is_zip(data):
            return self.read_archive(SafeZip(data, filename=filename))
        result = QtiImportResult()
        root = parse_xml(data, filename=filename)
        kind = _check_root(root, filename)
        if kind == "assessmentItem":
            _read_item_root(root, where=filename, member=Path(filename).name, archive=None,
                            result=result, used=UsedIds())
        else:
            raise ImportError_(f"{filename}: a QTI {kind} on its own holds no items; import the "
                               "whole package (zip or folder)")
        return result

    def read_path(self, path: Path) -> QtiImportResult:
        """A package folder or a single file."""
        if path.is_dir():
            return self.read_archive(FolderArchive(path))
        return self.read(path.read_bytes(), filename=str(path))

    def read_archive(self, archive: Archive) -> QtiImportResult:
        result = QtiImportResult()
        used: set[str] = UsedIds()
        seen = 0
        listed = _manifest_items(archive)
        listed_set = set(listed)
        for member in listed:
            if is_junk(member):
                continue
            where = f"{archive.label}!{member}"
            if member not in archive:
                result.problems.append(Problem(f"manifest names {member!r}, which is missing",
                                               Location(where), "error"))
                continue
            root = parse_xml(archive.read(member), filename=where, max_bytes=MEMBER_MAX)
            ns = etree.QName(root).namespace or ""
            if ns not in QTI2_NAMESPACES:
                continue
            kind = localname(root)
            if kind == "assessmentTest":
                for ref in _findall(root, "assessmentItemRef"):
                    href = attr(ref, "href")
                    target = join_member(member, href) if href else None
                    if target and target in archive and target not in listed_set:
                        listed_set.add(target)
                        iroot = parse_xml(archive.read(target), filename=target)
                        seen += 1
                        _read_item_root(iroot, where=f"{archive.label}!{target}", member=target,
                                        archive=archive, result=result, used=used)
                continue
            if kind != "assessmentItem":
                continue
            seen += 1
            _read_item_root(root, where=where, member=member, archive=archive, result=result,
                            used=used)
        if not seen:
            raise ImportError_(f"{archive.label}: no QTI 2.x/3.0 items found in the package")
        return result


IMPORTER = register(Qti2Importer("qti21", "IMS QTI 2.1/2.2 item or content package (zip/folder)"))

"""QTI 2.1 content package (and, via :class:`QtiV2Exporter` settings, QTI 3.0).

One ``assessmentItem`` per file under ``items/``, an ``assessment.xml`` test referencing them
and an ``imsmanifest.xml``; figures as SVG files under ``media/``. Math is MathML with the TeX
kept in an ``application/x-tex`` annotation so the importer recovers the source exactly.
Items are built in QTI 2.1 vocabulary; the 3.0 flavour renames elements to ``qti-…`` and
attributes to kebab-case (the two versions share one information model).

Scoring: choice credit travels as a ``mapping`` (fractions × marks); a single-choice penalty
(``negative_marks``) is the mapping's ``defaultValue``; a numeric answer is right between
explicit decimal bounds (``gte``/``lte``), which every engine reads alike for any key sign. Feedback is ``modalFeedback``: per
option on ``FEEDBACK``, general feedback and worked solution on ``FEEDBACK_GENERAL``.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import lru_cache
from typing import BinaryIO

from lxml import etree

from quizgen.domain.items import (
    ChoiceItem,
    EssayItem,
    Item,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.exporters.base import ALL_TYPES, Capabilities, ExportOptions, ExportReport
from quizgen.exporters.common import scoring, with_option_texts
from quizgen.exporters.qti_common import (
    Losses,
    ZipWriter,
    append_xhtml,
    check_common,
    choice_scores,
    figure_alt,
    figure_svg,
    fmt_num,
    html,
    item_key,
    ncname,
    numeric_bounds,
    plain_title,
    shuffle_plan,
    xml_bytes,
    xml_parser,
)
from quizgen.exporters.qti_common import nsmap_of as _ns
from quizgen.exporters.registry import register
from quizgen.gc_pause import gc_paused
from quizgen.render.mathml import convert_tex
from quizgen.symbolic.numeric import machine_text

XML_LANG = "{http://www.w3.org/XML/1998/namespace}lang"
XSI = "http://www.w3.org/2001/XMLSchema-instance"
UNIT_CLASS = "quizgen-unit"
HTML_TAGS = frozenset(
    "p div span em strong code pre br ul ol li table thead tbody tr th td h1 h2 h3 h4 h5 h6 "
    "img object b i sub sup blockquote caption col colgroup tfoot hr a abbr cite dfn kbd q samp "
    "var big small tt address dl dt dd".split()
)


@dataclass(frozen=True)
class V2Flavour:
    """What differs between QTI 2.1 and 3.0 output."""

    name: str
    ns: str
    schema_location: str
    manifest_ns: str
    item_type: str
    test_type: str
    schema_label: str
    v3: bool
    manifest_schema_location: str


QTI21 = V2Flavour(
    name="qti21",
    ns="http://www.imsglobal.org/xsd/imsqti_v2p1",
    schema_location="http://www.imsglobal.org/xsd/imsqti_v2p1 "
    "http://www.imsglobal.org/xsd/qti/qtiv2p1/imsqti_v2p1p2.xsd",
    manifest_ns="http://www.imsglobal.org/xsd/imscp_v1p1",
    item_type="imsqti_item_xmlv2p1",
    test_type="imsqti_test_xmlv2p1",
    schema_label="QTIv2.1 Package",
    v3=False,
    manifest_schema_location="http://www.imsglobal.org/xsd/imscp_v1p1 "
    "http://www.imsglobal.org/xsd/imscp_v1p1.xsd",
)

_KEBAB = re.compile(r"(?<!^)([A-Z])")
_MAX_SHARED = 256  # shared declarations kept per export (one per marks value, mostly)
# A formula's place in a built item (_Builder.item_bytes), and that element as lxml writes it.
_SLOT_NS = "urn:x-quizgen:math-slot"
_SLOT_PREFIX = "qzm"
_SLOT_TAG = f"{_SLOT_PREFIX}:m"
_SLOT_BYTES = re.compile(
    f'<{_SLOT_TAG} xmlns:{_SLOT_PREFIX}="{_SLOT_NS}" n="([0-9]+)"/>'.encode())


@lru_cache(maxsize=1024)
def _kebab(name: str) -> str:
    return _KEBAB.sub(r"-\1", name).lower()


class _Builder:
    """Builds one item in QTI 2.1 vocabulary; ``to_v3`` renames a finished tree."""

    def __init__(self, flavour: V2Flavour, losses: Losses) -> None:
        self.f = flavour
        self.losses = losses
        self.key = ""
        self._q = f"{{{flavour.ns}}}"
        self.slots: list[str] = []  # the MathML of the item being built, in slot order
        # Declarations and rules many items share, built once and copied (a copy is a
        # quarter of the time of building the same elements one by one).
        self._shared: dict[tuple[str, ...], etree._Element] = {}

    # --- small helpers ---------------------------------------------------------------------
    def t(self, tag: str) -> str:
        """Full element name in this flavour's vocabulary (3.0: ``qti-`` kebab-case)."""
        if self.f.v3 and tag not in HTML_TAGS:
            return self._q + "qti-" + _kebab(tag)
        return self._q + tag

    def put(self, el: etree._Element, name: str, value: str) -> None:
        el.set(_kebab(name) if self.f.v3 else name, value)

    def el(self, parent: etree._Element | None, tag: str, **attrs: str) -> etree._Element:
        if self.f.v3:
            attrs = {_kebab(k): v for k, v in attrs.items()}
        if parent is None:
            return etree.Element(self.t(tag), attrs, nsmap=_ns({None: self.f.ns, "xsi": XSI}))
        return etree.SubElement(parent, self.t(tag), attrs)

    def math(self, tex: str, display: bool) -> str:
        res = convert_tex(tex, display)
        if res.warning:
            self.losses.warn(self.key, "math", res.warning)
        return res.xml

    def slot(self, tex: str, display: bool) -> str:
        """:meth:`math` kept aside, a slot in its place (see :meth:`item_bytes`)."""
        self.slots.append(self.math(tex, display))
        return f'<{_SLOT_TAG} xmlns:{_SLOT_PREFIX}="{_SLOT_NS}" n="{len(self.slots) - 1}"/>'

    def flow(self, parent: etree._Element, text: str, *, inline: bool = False) -> None:
        append_xhtml(parent, html(text, self.slot, inline=inline), self.f.ns)

    def value(self, parent: etree._Element, text: str) -> None:
        self.el(parent, "value").text = text

    # --- declarations ----------------------------------------------------------------------
    def _copy_shared(self, parent: etree._Element, key: tuple[str, ...],
                     build: Callable[[etree._Element], None]) -> None:
        """Append to ``parent`` what ``build(holder)`` appends to an empty holder: built once
        per ``key`` (at most :data:`_MAX_SHARED` keys), then copied."""
        holder = self._shared.get(key)
        if holder is None:
            holder = self.el(None, "responseProcessing")  # any element of the namespace
            build(holder)
            if len(self._shared) >= _MAX_SHARED:
                for child in holder:
                    parent.append(child)
                return
            self._shared[key] = holder
        for child in holder:
            parent.append(copy.copy(child))  # lxml copies the whole subtree (no memo)

    def outcomes(self, root: etree._Element, item: Item, feedback_card: str | None) -> None:
        essay = self.f.v3 and isinstance(item, EssayItem)
        self._copy_shared(root, ("outcomes", fmt_num(item.marks), feedback_card or "",
                                 "human" if essay else ""),
                          lambda holder: self._outcomes(holder, item, feedback_card))

    def _outcomes(self, root: etree._Element, item: Item, feedback_card: str | None) -> None:
        score = self.el(root, "outcomeDeclaration", identifier="SCORE", cardinality="single",
                        baseType="float", normalMaximum=fmt_num(item.marks))
        if self.f.v3 and isinstance(item, EssayItem):
            self.put(score, "externalScored", "human")  # a marker scores it, not the engine
        self.value(self.el(score, "defaultValue"), "0")
        mx = self.el(root, "outcomeDeclaration", identifier="MAXSCORE", cardinality="single",
                     baseType="float")
        self.value(self.el(mx, "defaultValue"), fmt_num(item.marks))
        if feedback_card:
            self.el(root, "outcomeDeclaration", identifier="FEEDBACK", cardinality=feedback_card,
                    baseType="identifier")
        self.el(root, "outcomeDeclaration", identifier="FEEDBACK_GENERAL",
                cardinality="multiple", baseType="identifier")

    def set_outcome(self, parent: etree._Element, ident: str) -> etree._Element:
        return self.el(parent, "setOutcomeValue", identifier=ident)

    def score_by_mapping(self, rp: etree._Element) -> None:
        self._copy_shared(rp, ("score_by_mapping",), self._score_by_mapping)

    def _score_by_mapping(self, rp: etree._Element) -> None:
        cond = self.el(rp, "responseCondition")
        rif = self.el(cond, "responseIf")
        self.el(self.el(rif, "isNull"), "variable", identifier="RESPONSE")
        self.el(self.set_outcome(rif, "SCORE"), "baseValue", baseType="float").text = "0"
        rel = self.el(cond, "responseElse")
        self.el(self.set_outcome(rel, "SCORE"), "mapResponse", identifier="RESPONSE")

    def general_feedback(self, rp: etree._Element, root: etree._Element, item: Item) -> None:
        shown = [("GENERAL", item.general_feedback, "Feedback"),
                 ("SOLUTION", item.explanation, "Solution")]
        shown = [s for s in shown if s[1].strip()]
        if not shown:
            return
        mult = self.el(self.set_outcome(rp, "FEEDBACK_GENERAL"), "multiple")
        for ident, _, _ in shown:
            self.el(mult, "baseValue", baseType="identifier").text = ident
        for ident, text, title in shown:
            self.modal(root, "FEEDBACK_GENERAL", ident, text, title)

    def modal(self, root: etree._Element, outcome: str, ident: str, text: str,
              title: str = "") -> None:
        mf = self.el(root, "modalFeedback", outcomeIdentifier=outcome, identifier=ident,
                     showHide="show")
        if title:
            self.put(mf, "title", title)
        self.flow(self.el(mf, "contentBody") if self.f.v3 else mf, text)

    # --- item -------------------------------------------------------------------------------
    def item_bytes(self, item: Item, key: str, ident: str, media_href: str | None) -> bytes:
        """The item's file: :meth:`build`, serialised, each formula's MathML written into
        its slot.

        A formula's MathML (from :func:`convert_tex`, serialised by lxml) goes into the file
        as it is, instead of being parsed with the text around it and serialised again: it is
        most of an item's markup, and the bytes are the same. A slot is an element of a
        namespace of ours, serialised exactly as :data:`_SLOT_BYTES` reads it; user text can
        never spell one (its ``<`` is escaped). Should a slot not be found once, each is
        replaced in the tree by its parsed MathML, as the file would have been built."""
        self.slots = []
        root = self.build(item, key, media_href)
        root.set("identifier", ident)
        slots = self.slots
        data = xml_bytes(root)
        if not slots:
            return data
        pieces = _SLOT_BYTES.split(data)
        places = [int(n) for n in pieces[1::2]]
        if sorted(places) == list(range(len(slots))):  # each slot once
            pieces[1::2] = [slots[k].encode("utf-8") for k in places]
            return b"".join(pieces)
        for el in list(root.iter(f"{{{_SLOT_NS}}}m")):
            math = etree.fromstring(slots[int(el.get("n", "0"))], xml_parser())
            math.tail = el.tail
            parent = el.getparent()
            assert parent is not None
            parent.replace(el, math)
        return xml_bytes(root)

    def build(self, item: Item, key: str, media_href: str | None) -> etree._Element:
        self.key = key
        root = self.el(None, "assessmentItem", identifier=ncname(key),
                       title=plain_title(item), adaptive="false", timeDependent="false")
        root.set(XML_LANG, item.language or "en")
        root.set(f"{{{XSI}}}schemaLocation", self.f.schema_location)
        body_parts: list[etree._Element] = []
        feedback: list[tuple[str, str]] = []  # (choice identifier, feedback text)

        if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
            feedback = self.choice(root, item)
        elif isinstance(item, TrueFalseItem):
            feedback = self.true_false(root, item)
        elif isinstance(item, NumericItem):
            self.numeric(root, item)
        elif isinstance(item, ShortAnswerItem):
            self.short_answer(root, item)
        elif isinstance(item, MatchingItem):
            self.matching(root, item)
        elif isinstance(item, EssayItem):
            self.essay(root, item)
        del body_parts
        # the itemBody was appended last by the type method; move modal feedback after RP
        rp = self.el(root, "responseProcessing")
        if not isinstance(item, EssayItem):
            if isinstance(item, NumericItem):
                self.numeric_rp(rp, item)
            else:
                self.score_by_mapping(rp)
        if feedback:
            self.el(self.set_outcome(rp, "FEEDBACK"), "variable", identifier="RESPONSE")
        self.general_feedback(rp, root, item)
        for ident, text in feedback:
            self.modal(root, "FEEDBACK", ident, text)
        if not len(rp):
            root.remove(rp)
        body = root.find(self.t("itemBody"))
        if body is not None and media_href:
            p = etree.Element(self.t("p"))
            self.el(p, "img", src=media_href, alt=figure_alt(item))
            body.insert(_after_stem(body), p)
        return root

    def body(self, root: etree._Element, item: Item) -> etree._Element:
        body = self.el(root, "itemBody")
        self.flow(body, item.stem)
        return body

    def choice(self, root: etree._Element, item: ChoiceItem) -> list[tuple[str, str]]:
        multiple = isinstance(item, MultipleChoiceItem)
        ids = [f"choice_{k + 1}" for k in range(len(item.options))]
        rd = self.el(root, "responseDeclaration", identifier="RESPONSE",
                     cardinality="multiple" if multiple else "single", baseType="identifier")
        cr = self.el(rd, "correctResponse")
        for ident, opt in zip(ids, item.options, strict=True):
            if opt.correct:
                self.value(cr, ident)
        scores = choice_scores(item)
        mapping = self.el(rd, "mapping", defaultValue="0")
        if multiple:
            self.put(mapping, "lowerBound", "0")
            self.put(mapping, "upperBound", fmt_num(item.marks))
        elif item.negative_marks:
            self.put(mapping, "defaultValue", fmt_num(-item.negative_marks))
        for ident, opt, sc in zip(ids, item.options, scores, strict=True):
            if not multiple and not opt.correct and opt.fraction is None:
                continue  # falls to defaultValue (the penalty)
            self.el(mapping, "mapEntry", mapKey=ident,
                    mappedValue=fmt_num(round(sc * item.marks / 100.0, 10)))
        fb = any(o.feedback.strip() for o in item.options)
        self.outcomes(root, item, ("multiple" if multiple else "single") if fb else None)
        body = self.body(root, item)
        plan = shuffle_plan(item)
        ci = self.el(body, "choiceInteraction", responseIdentifier="RESPONSE",
                     shuffle="true" if plan.shuffle else "false",
                     maxChoices="0" if multiple else "1")
        for ident, opt, fixed in zip(ids, item.options, plan.fixed, strict=True):
            sc_el = self.el(ci, "simpleChoice", identifier=ident)
            if fixed:
                self.put(sc_el, "fixed", "true")
            self.flow(sc_el, opt.text, inline=True)
        return [(i, o.feedback) for i, o in zip(ids, item.options, strict=True) if o.feedback.strip()]

    def true_false(self, root: etree._Element, item: TrueFalseItem) -> list[tuple[str, str]]:
        rd = self.el(root, "responseDeclaration", identifier="RESPONSE", cardinality="single",
                     baseType="identifier")
        right = "TRUE" if item.answer.value else "FALSE"
        self.value(self.el(rd, "correctResponse"), right)
        mapping = self.el(rd, "mapping", defaultValue="0")
        self.el(mapping, "mapEntry", mapKey=right, mappedValue=fmt_num(item.marks))
        fb = [(i, t) for i, t in (("TRUE", item.feedback_true), ("FALSE", item.feedback_false))
              if t.strip()]
        self.outcomes(root, item, "single" if fb else None)
        body = self.body(root, item)
        ci = self.el(body, "choiceInteraction", responseIdentifier="RESPONSE", shuffle="false",
                     maxChoices="1")
        self.el(ci, "simpleChoice", identifier="TRUE").text = "True"
        self.el(ci, "simpleChoice", identifier="FALSE").text = "False"
        return fb

    def numeric(self, root: etree._Element, item: NumericItem) -> None:
        rd = self.el(root, "responseDeclaration", identifier="RESPONSE", cardinality="single",
                     baseType="float")
        key = machine_text(scoring(item).value)
        self.value(self.el(rd, "correctResponse"), key)
        self.outcomes(root, item, None)
        body = self.body(root, item)
        p = self.el(body, "p")
        self.el(p, "textEntryInteraction", responseIdentifier="RESPONSE",
                expectedLength=str(max(8, len(key) + 2)))
        if item.answer.unit:
            unit = self.el(p, "span")
            self.put(unit, "class", UNIT_CLASS)
            unit.text = item.answer.unit
            unit.getprevious().tail = " "  # type: ignore[union-attr]

    def numeric_rp(self, rp: etree._Element, item: NumericItem) -> None:
        """Full marks when ``lower <= RESPONSE <= upper`` (bounds from key and tolerance).

        Explicit bounds, not ``equal`` with a tolerance mode: the spec builds that window
        around the *first* operand, and a relative window around a negative key is empty.
        """
        bounds = numeric_bounds(item.answer)
        cond = self.el(rp, "responseCondition")
        rif = self.el(cond, "responseIf")
        if bounds is None:
            eq = self.el(rif, "equal", toleranceMode="exact")
            self.el(eq, "variable", identifier="RESPONSE")
            self.el(eq, "correct", identifier="RESPONSE")
        else:
            both = self.el(rif, "and")
            for op, bound in zip(("gte", "lte"), bounds, strict=True):
                cmp = self.el(both, op)
                self.el(cmp, "variable", identifier="RESPONSE")
                self.el(cmp, "baseValue", baseType="float").text = bound
        self.el(self.set_outcome(rif, "SCORE"), "baseValue", baseType="float").text = fmt_num(
            item.marks
        )
        rel = self.el(cond, "responseElse")
        self.el(self.set_outcome(rel, "SCORE"), "baseValue", baseType="float").text = "0"

    def short_answer(self, root: etree._Element, item: ShortAnswerItem) -> None:
        rd = self.el(root, "responseDeclaration", identifier="RESPONSE", cardinality="single",
                     baseType="string")
        self.value(self.el(rd, "correctResponse"), item.answer.accepted[0])
        mapping = self.el(rd, "mapping", defaultValue="0")
        for acc in item.answer.accepted:
            self.el(mapping, "mapEntry", mapKey=acc, mappedValue=fmt_num(item.marks),
                    caseSensitive="true" if item.answer.case_sensitive else "false")
        self.outcomes(root, item, None)
        body = self.body(root, item)
        longest = max(len(a) for a in item.answer.accepted)
        self.el(self.el(body, "p"), "textEntryInteraction", responseIdentifier="RESPONSE",
                expectedLength=str(max(10, longest + 2)))

    def matching(self, root: etree._Element, item: MatchingItem) -> None:
        pairs = item.answer.pairs
        matches: list[str] = []
        for m in [p.match for p in pairs] + list(item.answer.distractors):
            if m not in matches:
                matches.append(m)
        src = {p.prompt: f"prompt_{k + 1}" for k, p in enumerate(pairs)}
        dst = {m: f"match_{k + 1}" for k, m in enumerate(matches)}
        rd = self.el(root, "responseDeclaration", identifier="RESPONSE", cardinality="multiple",
                     baseType="directedPair")
        cr = self.el(rd, "correctResponse")
        for p in pairs:
            self.value(cr, f"{src[p.prompt]} {dst[p.match]}")
        mapping = self.el(rd, "mapping", defaultValue="0", lowerBound="0")
        share = round(item.marks / len(pairs), 10)
        for p in pairs:
            self.el(mapping, "mapEntry", mapKey=f"{src[p.prompt]} {dst[p.match]}",
                    mappedValue=fmt_num(share))
        self.outcomes(root, item, None)
        body = self.body(root, item)
        mi = self.el(body, "matchInteraction", responseIdentifier="RESPONSE",
                     shuffle="true" if item.shuffle else "false", maxAssociations=str(len(pairs)))
        s1 = self.el(mi, "simpleMatchSet")
        for p in pairs:
            c = self.el(s1, "simpleAssociableChoice", identifier=src[p.prompt], matchMax="1")
            self.flow(c, p.prompt, inline=True)
        s2 = self.el(mi, "simpleMatchSet")
        for m in matches:
            c = self.el(s2, "simpleAssociableChoice", identifier=dst[m], matchMax=str(len(pairs)))
            self.flow(c, m, inline=True)

    def essay(self, root: etree._Element, item: EssayItem) -> None:
        self.el(root, "responseDeclaration", identifier="RESPONSE", cardinality="single",
                baseType="string")
        self.outcomes(root, item, None)
        body = self.body(root, item)
        ext = self.el(body, "extendedTextInteraction", responseIdentifier="RESPONSE")
        if item.answer.response_template:
            self.put(ext, "placeholderText", item.answer.response_template)
        if item.answer.grader_info.strip():
            rb = self.el(body, "rubricBlock", view="scorer")
            if self.f.v3:
                self.put(rb, "use", "scoring")
                rb = self.el(rb, "contentBody")
            self.flow(rb, item.answer.grader_info)


def _is_interaction(tag: str) -> bool:
    return tag.endswith(("Interaction", "-interaction"))


def _after_stem(body: etree._Element) -> int:
    """Index just before the first interaction (or interaction paragraph) in the body."""
    for k, child in enumerate(body):
        tag = etree.QName(child).localname
        if _is_interaction(tag) or tag in ("rubricBlock", "qti-rubric-block"):
            return k
        if tag == "p" and any(_is_interaction(etree.QName(c).localname) for c in child):
            return k
    return len(body)


_V3_CONTENT_WRAP = frozenset({"modalFeedback", "rubricBlock"})


def to_v3(root: etree._Element, ns: str) -> None:
    """Rename a QTI 2.1-vocabulary tree to QTI 3.0 (``qti-`` elements, kebab attributes)."""
    q = f"{{{ns}}}"
    for el in list(root.iter(q + "*")):
        local = etree.QName(el).localname
        if local in HTML_TAGS:
            continue
        if local in _V3_CONTENT_WRAP:
            cb = etree.Element(q + "qti-content-body")
            cb.text, el.text = el.text, None
            for child in list(el):
                cb.append(child)
            el.append(cb)
        el.tag = q + "qti-" + _kebab(local)
        for raw in list(el.attrib):
            name = str(raw)
            if name.startswith("{"):
                continue
            new = _kebab(name)
            if new != name:
                el.attrib[new] = el.attrib.pop(name)
        if local == "rubricBlock":
            el.set("use", "scoring")


class QtiV2Exporter:
    """QTI 2.1 / 3.0 package writer; ``flavour`` picks the vocabulary and namespaces."""

    extension = ".zip"
    media_type = "application/zip"

    def __init__(self, flavour: V2Flavour, description: str) -> None:
        self.flavour = flavour
        self.name = flavour.name
        self.description = description
        self.capabilities = Capabilities(
            types=ALL_TYPES,
            partial_credit=True,
            negative_marks=True,
            feedback=True,
            option_feedback=True,
            units=True,
            tolerance=True,
            math="mathml",
            figures=True,
            metadata=False,
            categories=False,
            shuffle_control=True,
            container="zip",
        )

    @gc_paused()
    def export(self, items: Iterable[Item], out: BinaryIO, options: ExportOptions) -> ExportReport:
        report = ExportReport(format=self.name)
        losses = Losses(report, options)
        builder = _Builder(self.flavour, losses)
        zw = ZipWriter(out)
        refs: list[tuple[str, str, list[str]]] = []  # (identifier, href, extra files)
        used: set[str] = set()
        for index, item in enumerate(with_option_texts(items)):  # players show no letters
            key = item_key(item, index)
            ident = ncname(key)
            if ident in used:
                losses.warn(key, "id", "duplicate item id; item written with a numbered identifier")
                ident = ncname(f"{key}-{index + 1}")
            used.add(ident)
            check_common(item, key, losses, metadata=False)
            files: list[str] = []
            svg = figure_svg(item)
            media_href = None
            if svg is not None:
                media = f"media/{ident}.svg"
                zw.write(media, svg)
                files.append(media)
                media_href = f"../{media}"
            href = f"items/{ident}.xml"
            zw.write(href, builder.item_bytes(item, key, ident, media_href))
            refs.append((ident, href, files))
            report.items_written += 1
        zw.write("assessment.xml", xml_bytes(self._test(refs, options)))
        zw.write("imsmanifest.xml", xml_bytes(self._manifest(refs, options)))
        zw.close()
        return losses.finish()

    def _test(self, refs: list[tuple[str, str, list[str]]], options: ExportOptions) -> etree._Element:
        f = self.flavour
        q = f"{{{f.ns}}}"
        root = etree.Element(q + "assessmentTest", nsmap=_ns({None: f.ns, "xsi": XSI}))
        root.set("identifier", "quizgen-test")
        root.set("title", options.title)
        root.set(f"{{{XSI}}}schemaLocation", f.schema_location)
        part = etree.SubElement(root, q + "testPart", identifier="part_1",
                                navigationMode="nonlinear", submissionMode="individual")
        section = etree.SubElement(part, q + "assessmentSection", identifier="section_1",
                                   title=options.category or options.title, visible="true")
        for ident, href, _ in refs:
            etree.SubElement(section, q + "assessmentItemRef", identifier=ident, href=href)
        if f.v3:
            to_v3(root, f.ns)
        return root

    def _manifest(self, refs: list[tuple[str, str, list[str]]],
                  options: ExportOptions) -> etree._Element:
        f = self.flavour
        m = f"{{{f.manifest_ns}}}"
        root = etree.Element(m + "manifest", nsmap=_ns({None: f.manifest_ns, "xsi": XSI}))
        root.set("identifier", "quizgen-manifest")
        root.set(f"{{{XSI}}}schemaLocation", f.manifest_schema_location)
        meta = etree.SubElement(root, m + "metadata")
        etree.SubElement(meta, m + "schema").text = f.schema_label
        etree.SubElement(meta, m + "schemaversion").text = "3.0.0" if f.v3 else "2.1.0"
        etree.SubElement(root, m + "organizations")
        resources = etree.SubElement(root, m + "resources")
        test = etree.SubElement(resources, m + "resource", identifier="R_quizgen-test",
                                type=f.test_type, href="assessment.xml")
        etree.SubElement(test, m + "file", href="assessment.xml")
        for ident, _, _ in refs:
            etree.SubElement(test, m + "dependency", identifierref=f"R_{ident}")
        for ident, href, files in refs:
            res = etree.SubElement(resources, m + "resource", identifier=f"R_{ident}",
                                   type=f.item_type, href=href)
            etree.SubElement(res, m + "file", href=href)
            for extra in files:
                etree.SubElement(res, m + "file", href=extra)
        return root


EXPORTER = register(
    QtiV2Exporter(QTI21, "IMS QTI 2.1 content package: one item per file, MathML math")
)

"""QTI 1.2 packages: plain IMS QTI 1.2.1 and the Canvas preset (same writer, other settings).

Canvas reads QTI 1.2 with its own conventions, so the ``canvas-qti`` preset changes only
settings: a Common Cartridge manifest, ``assessment_meta.xml`` quiz settings, Canvas
``question_type``/``points_possible`` metadata, math as Canvas equation images
(``<img class="equation_image" data-equation-content="…">``), files under
``web_resources/`` referenced through ``$IMS-CC-FILEBASE$``, and warnings wherever Canvas
cannot hold what the item says (negative marks, case-sensitive answers, per-item shuffling…).
Scores use Canvas's convention: ``SCORE`` is a percentage of ``points_possible``; the
``resprocessing`` follows the QTI 1.2 rules (conditions side by side must all hold, processing
stops at the first true condition unless ``continue="Yes"``), which Canvas reads the same way.
The assessment file is streamed into the zip item by item.
"""

from __future__ import annotations

import hashlib
import html as htmlmod
from collections.abc import Iterable
from dataclasses import dataclass
from decimal import ROUND_DOWN, Decimal
from typing import BinaryIO
from urllib.parse import quote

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
    MathFn,
    ZipWriter,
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
)
from quizgen.exporters.qti_common import nsmap_of as _ns
from quizgen.exporters.registry import register
from quizgen.gc_pause import gc_paused
from quizgen.markup import has_math, to_plain
from quizgen.symbolic.numeric import machine_text

QTI12_NS = "http://www.imsglobal.org/xsd/ims_qtiasiv1p2"
XSI = "http://www.w3.org/2001/XMLSchema-instance"
CC_NS = "http://www.imsglobal.org/xsd/imsccv1p1/imscp_v1p1"
CP_NS = "http://www.imsglobal.org/xsd/imscp_v1p1"
CANVAS_NS = "http://canvas.instructure.com/xsd/cccv1p0"
UNIT_CLASS = "quizgen-unit"
SOLUTION_LABEL = "solution"  # material label of the worked solution inside general_fb
CANVAS_TYPES = {
    "single_choice": "multiple_choice_question",
    "multiple_choice": "multiple_answers_question",
    "true_false": "true_false_question",
    "numeric": "numerical_question",
    "short_answer": "short_answer_question",
    "matching": "matching_question",
    "essay": "essay_question",
}


@dataclass(frozen=True)
class Qti12Settings:
    name: str
    canvas: bool
    description: str


def canvas_equation(tex: str, display: bool) -> str:
    """Canvas's own editor markup for a formula (its src is URL-escaped twice, as Canvas does)."""
    esc = htmlmod.escape(tex, quote=True)
    src = "/equation_images/" + quote(quote(tex, safe=""), safe="") + "?scale=1"
    img = (f'<img class="equation_image" title="{esc}" src="{src}" alt="LaTeX: {esc}" '
           f'data-equation-content="{esc}" />')
    return img


class _Writer:
    def __init__(self, settings: Qti12Settings, losses: Losses) -> None:
        self.s = settings
        self.losses = losses
        self.key = ""
        self.math: MathFn | None = canvas_equation if settings.canvas else None

    def el(self, parent: etree._Element | None, tag: str, **attrs: str) -> etree._Element:
        q = f"{{{QTI12_NS}}}{tag}"
        e = etree.Element(q) if parent is None else etree.SubElement(parent, q)
        for k, v in attrs.items():
            e.set(k, v)
        return e

    def html(self, text: str, *, inline: bool = False) -> str:
        return html(text, self.math, inline=inline)

    def mattext(self, parent: etree._Element, text: str, *, inline: bool = False,
                extra: str = "") -> None:
        mat = self.el(parent, "material")
        body = self.html(text, inline=inline) + extra
        if self.s.canvas and not inline:
            body = f"<div>{body}</div>"
        self.el(mat, "mattext", texttype="text/html").text = body

    def plain_mattext(self, parent: etree._Element, text: str, what: str) -> None:
        """Canvas matching sides are plain text: markup and math stay as source, with a warning."""
        mat = self.el(parent, "material")
        if self.s.canvas:
            plain = to_plain(text)
            if has_math(text) or plain != text:
                self.losses.warn(self.key, "math", f"Canvas shows {what} as plain text; "
                                 "formatting and formulas appear as source")
            self.el(mat, "mattext", texttype="text/plain").text = plain
        else:
            self.el(mat, "mattext", texttype="text/html").text = self.html(text, inline=True)

    def meta(self, item_el: etree._Element, item: Item, answer_ids: list[str]) -> None:
        qm = self.el(self.el(item_el, "itemmetadata"), "qtimetadata")
        fields = [("question_type", CANVAS_TYPES[item.type]),
                  ("points_possible", fmt_num(item.marks))]
        if answer_ids:
            fields.append(("original_answer_ids", ",".join(answer_ids)))
        for label, entry in fields:
            f = self.el(qm, "qtimetadatafield")
            self.el(f, "fieldlabel").text = label
            self.el(f, "fieldentry").text = entry

    def stem(self, pres: etree._Element, item: Item, media: str | None,
             unit: str = "") -> None:
        extra = ""
        if media:
            extra += (f'<p><img src="{htmlmod.escape(media, quote=True)}" '
                      f'alt="{htmlmod.escape(figure_alt(item), quote=True)}" /></p>')
        if unit:
            extra += f'<p class="{UNIT_CLASS}">Unit: {htmlmod.escape(unit, quote=False)}</p>'
        self.mattext(pres, item.stem, extra=extra)

    def resprocessing(self, item_el: etree._Element, *, min_value: float = 0) -> etree._Element:
        rp = self.el(item_el, "resprocessing")
        self.el(self.el(rp, "outcomes"), "decvar", maxvalue="100", minvalue=fmt_num(min_value),
                varname="SCORE", vartype="Decimal")
        return rp

    def condition(self, rp: etree._Element, *, cont: bool) -> tuple[etree._Element, etree._Element]:
        rc = self.el(rp, "respcondition", **{"continue": "Yes" if cont else "No"})
        return rc, self.el(rc, "conditionvar")

    def show(self, rc: etree._Element, ident: str) -> None:
        self.el(rc, "displayfeedback", feedbacktype="Response", linkrefid=ident)

    def setvar(self, rc: etree._Element, value: float, action: str = "Set") -> None:
        self.el(rc, "setvar", action=action, varname="SCORE").text = fmt_num(round(value, 6))

    def feedback(self, item_el: etree._Element, ident: str, text: str) -> None:
        fb = self.el(item_el, "itemfeedback", ident=ident)
        self.mattext(self.el(fb, "flow_mat"), text)

    # --- general feedback & solution -------------------------------------------------------
    def general_parts(self, item: Item) -> list[tuple[str, str]]:
        """The general feedback's materials as ``(text, label)``.

        QTI 1.2 consumers show ``general_fb`` (displayed on every response) as the general
        comment; a ``<solution>`` element is only an "example solution" to Canvas. So the worked
        solution joins the general feedback as a second material labelled ``solution``, which
        quizgen's importer reads back as the solution. Canvas keeps one merged comment.
        """
        gen, sol = item.general_feedback.strip(), item.explanation.strip()
        if not self.s.canvas:
            return [(t, label) for t, label in ((gen, ""), (sol, SOLUTION_LABEL)) if t]
        if gen and sol:
            self.losses.warn(self.key, "feedback", "Canvas has one general comment: general "
                             "feedback and worked solution are merged into it")
            return [(gen + "\n\n" + sol, "")]
        return [(gen or sol, "")] if gen or sol else []

    def general_feedback(self, item_el: etree._Element, parts: list[tuple[str, str]]) -> None:
        flow = self.el(self.el(item_el, "itemfeedback", ident="general_fb"), "flow_mat")
        for text, label in parts:
            self.mattext(flow, text)
            if label:
                flow[-1].set("label", label)

    # --- items ------------------------------------------------------------------------------
    def item(self, item: Item, key: str, media: str | None) -> etree._Element:
        self.key = key
        ident = ncname(key)
        item_el = self.el(None, "item", ident=ident, title=plain_title(item))
        parts = self.general_parts(item)
        gen = "\n\n".join(t for t, _ in parts)
        if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
            self.choice(item_el, item, media, gen)
        elif isinstance(item, TrueFalseItem):
            self.true_false(item_el, item, media, gen)
        elif isinstance(item, NumericItem):
            self.numeric(item_el, item, media, gen)
        elif isinstance(item, ShortAnswerItem):
            self.short_answer(item_el, item, media, gen)
        elif isinstance(item, MatchingItem):
            self.matching(item_el, item, media, gen)
        elif isinstance(item, EssayItem):
            self.essay(item_el, item, media, gen)
        if parts:
            self.general_feedback(item_el, parts)
        return item_el

    def general_cond(self, rp: etree._Element, gen: str) -> None:
        if gen:
            rc, cv = self.condition(rp, cont=True)
            self.el(cv, "other")
            self.show(rc, "general_fb")

    def choice(self, item_el: etree._Element, item: ChoiceItem, media: str | None,
               gen: str) -> None:
        multiple = isinstance(item, MultipleChoiceItem)
        ids = [str(k + 1) for k in range(len(item.options))]
        self.meta(item_el, item, ids)
        pres = self.el(item_el, "presentation")
        self.stem(pres, item, media)
        plan = shuffle_plan(item)
        lid = self.el(pres, "response_lid", ident="response1",
                      rcardinality="Multiple" if multiple else "Single")
        rc_el = self.el(lid, "render_choice", shuffle="Yes" if plan.shuffle else "No")
        for ident, opt, fixed in zip(ids, item.options, plan.fixed, strict=True):
            label = self.el(rc_el, "response_label", ident=ident)
            if fixed:
                label.set("rshuffle", "No")
            self.mattext(label, opt.text, inline=True)
        scores = choice_scores(item)
        penalty = -100.0 * item.negative_marks / item.marks if item.marks else 0.0
        wrong = [(i, sc if o.fraction is not None else penalty)
                 for i, o, sc in zip(ids, item.options, scores, strict=True) if not o.correct]
        negative = any(v < 0 for _, v in wrong)
        if self.s.canvas and negative:
            self.losses.warn(self.key, "negative_marks", "Canvas quizzes cannot deduct points "
                             "for a wrong choice; penalties are dropped")
        # a single choice may cost marks; a multiple-answer total stays within 0..100 (as in
        # QTI 2.1's mapping bounds and Moodle)
        penalised = negative and not multiple and not self.s.canvas
        rp = self.resprocessing(item_el, min_value=-100 if penalised else 0)
        self.general_cond(rp, gen)
        for ident, opt in zip(ids, item.options, strict=True):
            if opt.feedback.strip():
                rc, cv = self.condition(rp, cont=True)
                self.el(cv, "varequal", respident="response1").text = ident
                self.show(rc, f"{ident}_fb")
        if isinstance(item, SingleChoiceItem):
            right = ids[item.correct_index()]
            rc, cv = self.condition(rp, cont=False)
            self.el(cv, "varequal", respident="response1").text = right
            self.setvar(rc, 100)
            if not self.s.canvas:
                for ident, value in wrong:
                    if value:
                        rc, cv = self.condition(rp, cont=False)
                        self.el(cv, "varequal", respident="response1").text = ident
                        self.setvar(rc, value)
        elif self.s.canvas:
            assert isinstance(item, MultipleChoiceItem)
            n = sum(o.correct for o in item.options)
            default = [100.0 / n if o.correct else -100.0 / n for o in item.options]
            if any(abs(a - b) > 1e-6 for a, b in zip(scores, default, strict=True)):
                self.losses.warn(self.key, "partial_credit", "Canvas scores multiple-answer "
                                 "questions by its own rule; the option weights are not kept")
            rc, cv = self.condition(rp, cont=False)
            both = self.el(cv, "and")
            for ident, opt in zip(ids, item.options, strict=True):
                if opt.correct:
                    self.el(both, "varequal", respident="response1").text = ident
                else:
                    self.el(self.el(both, "not"), "varequal", respident="response1").text = ident
            self.setvar(rc, 100)
        else:
            for ident, sc in zip(ids, scores, strict=True):
                if sc:
                    rc, cv = self.condition(rp, cont=True)
                    self.el(cv, "varequal", respident="response1").text = ident
                    self.setvar(rc, sc, "Add")
        for ident, opt in zip(ids, item.options, strict=True):
            if opt.feedback.strip():
                self.feedback(item_el, f"{ident}_fb", opt.feedback)

    def true_false(self, item_el: etree._Element, item: TrueFalseItem, media: str | None,
                   gen: str) -> None:
        self.meta(item_el, item, ["1", "2"])
        pres = self.el(item_el, "presentation")
        self.stem(pres, item, media)
        lid = self.el(pres, "response_lid", ident="response1", rcardinality="Single")
        rc_el = self.el(lid, "render_choice", shuffle="No")
        for ident, text in (("1", "True"), ("2", "False")):
            label = self.el(rc_el, "response_label", ident=ident)
            self.el(self.el(label, "material"), "mattext", texttype="text/plain").text = text
        rp = self.resprocessing(item_el)
        self.general_cond(rp, gen)
        fbs = [("1", item.feedback_true), ("2", item.feedback_false)]
        for ident, text in fbs:
            if text.strip():
                rc, cv = self.condition(rp, cont=True)
                self.el(cv, "varequal", respident="response1").text = ident
                self.show(rc, f"{ident}_fb")
        rc, cv = self.condition(rp, cont=False)
        self.el(cv, "varequal", respident="response1").text = "1" if item.answer.value else "2"
        self.setvar(rc, 100)
        for ident, text in fbs:
            if text.strip():
                self.feedback(item_el, f"{ident}_fb", text)

    def numeric(self, item_el: etree._Element, item: NumericItem, media: str | None,
                gen: str) -> None:
        self.meta(item_el, item, ["1"])
        pres = self.el(item_el, "presentation")
        self.stem(pres, item, media, unit=item.answer.unit)
        rs = self.el(pres, "response_str", ident="response1", rcardinality="Single")
        self.el(self.el(rs, "render_fib", fibtype="Decimal"), "response_label", ident="answer1")
        rp = self.resprocessing(item_el)
        self.general_cond(rp, gen)
        rc, cv = self.condition(rp, cont=False)
        bounds, key = numeric_bounds(item.answer), machine_text(scoring(item).value)
        if bounds:
            alt = self.el(cv, "or")
            self.el(alt, "varequal", respident="response1").text = key
            both = self.el(alt, "and")
            self.el(both, "vargte", respident="response1").text = bounds[0]
            self.el(both, "varlte", respident="response1").text = bounds[1]
        else:
            self.el(cv, "varequal", respident="response1").text = key
        self.setvar(rc, 100)

    def short_answer(self, item_el: etree._Element, item: ShortAnswerItem, media: str | None,
                     gen: str) -> None:
        if self.s.canvas and item.answer.case_sensitive:
            self.losses.warn(self.key, "case_sensitive", "Canvas compares short answers "
                             "ignoring case")
        self.meta(item_el, item, [str(k + 1) for k in range(len(item.answer.accepted))])
        pres = self.el(item_el, "presentation")
        self.stem(pres, item, media)
        rs = self.el(pres, "response_str", ident="response1", rcardinality="Single")
        self.el(self.el(rs, "render_fib"), "response_label", ident="answer1", rshuffle="No")
        rp = self.resprocessing(item_el)
        self.general_cond(rp, gen)
        rc, cv = self.condition(rp, cont=False)
        case = "Yes" if item.answer.case_sensitive else "No"
        # tests side by side in a conditionvar must all hold; any accepted answer is right
        alt = self.el(cv, "or") if len(item.answer.accepted) > 1 else cv
        for acc in item.answer.accepted:
            self.el(alt, "varequal", respident="response1", case=case).text = acc
        self.setvar(rc, 100)

    def matching(self, item_el: etree._Element, item: MatchingItem, media: str | None,
                 gen: str) -> None:
        pairs = item.answer.pairs
        matches: list[str] = []
        for m in [p.match for p in pairs] + list(item.answer.distractors):
            if m not in matches:
                matches.append(m)
        mids = {m: str(1001 + k) for k, m in enumerate(matches)}
        self.meta(item_el, item, [str(k + 1) for k in range(len(pairs))])
        pres = self.el(item_el, "presentation")
        self.stem(pres, item, media)
        for k, p in enumerate(pairs):
            lid = self.el(pres, "response_lid", ident=f"response_{k + 1}")
            self.plain_mattext(lid, p.prompt, "matching prompts")
            rc_el = self.el(lid, "render_choice", shuffle="Yes" if item.shuffle else "No")
            for m in matches:
                self.plain_mattext(self.el(rc_el, "response_label", ident=mids[m]), m,
                                   "matching answers")
        rp = self.resprocessing(item_el)
        self.general_cond(rp, gen)
        shares = _shares(len(pairs))
        for k, (p, share) in enumerate(zip(pairs, shares, strict=True)):
            # every right pair adds its share, so processing must go on after each one
            rc, cv = self.condition(rp, cont=True)
            self.el(cv, "varequal", respident=f"response_{k + 1}").text = mids[p.match]
            self.el(rc, "setvar", action="Add", varname="SCORE").text = share

    def essay(self, item_el: etree._Element, item: EssayItem, media: str | None,
              gen: str) -> None:
        for name, what in (("grader_info", "marker notes"), ("response_template", "template")):
            if getattr(item.answer, name):
                self.losses.warn(self.key, name, f"QTI 1.2 has no place for the essay {what}")
        self.meta(item_el, item, [])
        pres = self.el(item_el, "presentation")
        self.stem(pres, item, media)
        rs = self.el(pres, "response_str", ident="response1", rcardinality="Single")
        self.el(self.el(rs, "render_fib"), "response_label", ident="answer1", rshuffle="No")
        rp = self.resprocessing(item_el)
        self.general_cond(rp, gen)
        _, cv = self.condition(rp, cont=False)
        self.el(cv, "other")


def _shares(n: int) -> list[str]:
    """``n`` decimal shares of 100 that add up to exactly 100 (the last takes the rest)."""
    share = (Decimal(100) / n).quantize(Decimal("0.000001"), rounding=ROUND_DOWN)
    last = Decimal(100) - share * (n - 1)
    return [format(share.normalize(), "f")] * (n - 1) + [format(last.normalize(), "f")]


class Qti12Exporter:
    extension = ".zip"
    media_type = "application/zip"

    def __init__(self, settings: Qti12Settings) -> None:
        self.settings = settings
        self.name = settings.name
        self.description = settings.description
        self.capabilities = Capabilities(
            types=ALL_TYPES,
            partial_credit=not settings.canvas,
            negative_marks=not settings.canvas,
            feedback=True,
            option_feedback=True,
            units=True,
            tolerance=True,
            math="image" if settings.canvas else "tex",
            figures=True,
            metadata=False,
            categories=False,
            shuffle_control=not settings.canvas,
            container="zip",
        )

    @gc_paused()
    def export(self, items: Iterable[Item], out: BinaryIO, options: ExportOptions) -> ExportReport:
        report = ExportReport(format=self.name)
        losses = Losses(report, options)
        writer = _Writer(self.settings, losses)
        canvas = self.settings.canvas
        quiz_id = "i" + hashlib.sha256((options.category or options.title).encode()).hexdigest()[:32]
        folder = f"{quiz_id}/" if canvas else ""
        assessment = f"{folder}{quiz_id}.xml" if canvas else "assessment.xml"
        zw = ZipWriter(out)
        media_files: list[str] = []
        pending: list[tuple[str, bytes]] = []
        shuffle_wanted: list[str] = []
        shuffle_blocked = False
        total_points = 0.0
        with zw.open(assessment) as fh, etree.xmlfile(fh, encoding="UTF-8") as xf:
            xf.write_declaration()
            nsmap = {None: QTI12_NS, "xsi": XSI}
            with xf.element(f"{{{QTI12_NS}}}questestinterop", nsmap=nsmap, attrib={
                f"{{{XSI}}}schemaLocation": f"{QTI12_NS} "
                "http://www.imsglobal.org/xsd/ims_qtiasiv1p2p1.xsd"
            }):
                with xf.element(f"{{{QTI12_NS}}}assessment", ident=quiz_id, title=options.title):
                    qm = etree.Element(f"{{{QTI12_NS}}}qtimetadata")
                    f = etree.SubElement(qm, f"{{{QTI12_NS}}}qtimetadatafield")
                    etree.SubElement(f, f"{{{QTI12_NS}}}fieldlabel").text = "cc_maxattempts"
                    etree.SubElement(f, f"{{{QTI12_NS}}}fieldentry").text = "1"
                    xf.write(qm)
                    with xf.element(f"{{{QTI12_NS}}}section", ident="root_section"):
                        for index, item in enumerate(with_option_texts(items)):
                            key = item_key(item, index)
                            check_common(item, key, losses, metadata=False)
                            media = None
                            svg = figure_svg(item)
                            if svg is not None:
                                if canvas:
                                    name = f"web_resources/quizgen/{ncname(key)}.svg"
                                    media = "$IMS-CC-FILEBASE$/quizgen/" + f"{ncname(key)}.svg"
                                else:
                                    name = f"media/{ncname(key)}.svg"
                                    media = name
                                zw_pending = (name, svg)
                                media_files.append(name)
                            else:
                                zw_pending = None
                            xf.write(writer.item(item, key, media))
                            if zw_pending is not None:
                                pending.append(zw_pending)
                            if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
                                plan = shuffle_plan(item)
                                if plan.shuffle and not any(plan.fixed):
                                    shuffle_wanted.append(key)
                                else:
                                    shuffle_blocked = True
                            total_points += item.marks
                            report.items_written += 1
        for name, data in pending:  # zip members cannot interleave with the open assessment
            zw.write(name, data)
        if canvas:
            shuffle = bool(shuffle_wanted) and not shuffle_blocked
            if shuffle_blocked:
                for key in shuffle_wanted:
                    losses.warn(key, "shuffle", "Canvas shuffles answers per quiz; shuffling is "
                                "off because other items need a fixed option order")
            meta = f"{folder}assessment_meta.xml"
            zw.write(meta, xml_bytes(_canvas_meta(quiz_id, options, shuffle, total_points)))
            zw.write("imsmanifest.xml", xml_bytes(
                _manifest(CC_NS, quiz_id, assessment, meta, media_files, options)))
        else:
            zw.write("imsmanifest.xml", xml_bytes(
                _manifest(CP_NS, quiz_id, assessment, None, media_files, options)))
        zw.close()
        return losses.finish()


def _canvas_meta(quiz_id: str, options: ExportOptions, shuffle: bool,
                 points: float) -> etree._Element:
    c = f"{{{CANVAS_NS}}}"
    root = etree.Element(c + "quiz", nsmap=_ns({None: CANVAS_NS, "xsi": XSI}))
    root.set("identifier", quiz_id)
    root.set(f"{{{XSI}}}schemaLocation", f"{CANVAS_NS} http://canvas.instructure.com/xsd/cccv1p0.xsd")
    for tag, text in (
        ("title", options.title),
        ("description", ""),
        ("shuffle_answers", "true" if shuffle else "false"),
        ("scoring_policy", "keep_highest"),
        ("quiz_type", "assignment"),
        ("points_possible", fmt_num(points)),
        ("show_correct_answers", "true"),
        ("anonymous_submissions", "false"),
        ("allowed_attempts", "1"),
        ("one_question_at_a_time", "false"),
        ("cant_go_back", "false"),
        ("available", "false"),
    ):
        etree.SubElement(root, c + tag).text = text
    return root


def _manifest(ns: str, quiz_id: str, assessment: str, meta: str | None, media: list[str],
              options: ExportOptions) -> etree._Element:
    m = f"{{{ns}}}"
    root = etree.Element(m + "manifest", nsmap=_ns({None: ns}))
    root.set("identifier", f"{quiz_id}_manifest")
    md = etree.SubElement(root, m + "metadata")
    etree.SubElement(md, m + "schema").text = "IMS Content"
    etree.SubElement(md, m + "schemaversion").text = "1.1.3"
    etree.SubElement(root, m + "organizations")
    resources = etree.SubElement(root, m + "resources")
    res = etree.SubElement(resources, m + "resource", identifier=quiz_id, type="imsqti_xmlv1p2")
    if meta is None:
        res.set("href", assessment)
    etree.SubElement(res, m + "file", href=assessment)
    if meta is not None:
        etree.SubElement(res, m + "dependency", identifierref=f"{quiz_id}_meta")
    for k in range(len(media)):
        etree.SubElement(res, m + "dependency", identifierref=f"{quiz_id}_media_{k + 1}")
    if meta is not None:
        mres = etree.SubElement(resources, m + "resource", identifier=f"{quiz_id}_meta",
                                type="associatedcontent/imscc_xmlv1p1/learning-application-resource",
                                href=meta)
        etree.SubElement(mres, m + "file", href=meta)
    for k, name in enumerate(media):
        r = etree.SubElement(resources, m + "resource", identifier=f"{quiz_id}_media_{k + 1}",
                             type="webcontent", href=name)
        etree.SubElement(r, m + "file", href=name)
    return root


QTI12 = register(Qti12Exporter(Qti12Settings(
    name="qti12", canvas=False,
    description="IMS QTI 1.2.1 package (assessment + manifest), TeX math",
)))
CANVAS = register(Qti12Exporter(Qti12Settings(
    name="canvas-qti", canvas=True,
    description="Canvas quiz export (QTI 1.2 .zip for Settings → Import course content)",
)))

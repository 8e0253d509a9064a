"""Moodle XML (Question bank → Import → "Moodle XML format").

One ``<question>`` per item, streamed; a ``category`` question before each change of topic
(``$course$/<root>/<topic>[/gen:<generator>]``) so generator variants sit in a category of their
own, ready for a "random question" slot. Text is HTML in CDATA with math as ``\\( … \\)`` for
Moodle's TeX filter/MathJax; figures are embedded SVG files (``@@PLUGINFILE@@``). Grades are
snapped to Moodle's list (33.33333, not 33.33); a grade Moodle cannot hold is warned about.
"""

from __future__ import annotations

import base64
import re
from collections.abc import Iterable
from pathlib import Path
from typing import BinaryIO

from quizgen import markup
from quizgen.domain import (
    EssayItem,
    Item,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.domain.option_refs import with_letters, with_quoted_texts
from quizgen.exporters.base import ALL_TYPES, Capabilities, ExportOptions, ExportReport
from quizgen.exporters.common import (
    LossLog,
    category_path,
    check_metadata,
    figure_svg,
    fmt_number,
    keep_order,
    media_type_of,
    scoring,
    snap_fraction,
    to_html,
)
from quizgen.exporters.registry import register
from quizgen.gc_pause import gc_paused
from quizgen.symbolic.numeric import machine_text

_INVALID_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")
META_TAG_PREFIXES = ("quizgen-difficulty:", "quizgen-bloom:")


def xml_escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")


def cdata(text: str) -> str:
    """CDATA section; a ``]]>`` inside is split across two sections."""
    return "<![CDATA[" + text.replace("]]>", "]]]]><![CDATA[>") + "]]>"


class _Writer:
    def __init__(self, item: Item, log: LossLog) -> None:
        self.item = item
        self.log = log
        self.files: list[str] = []

    def clean(self, text: str) -> str:
        if _INVALID_XML.search(text):
            self.log.warn(self.item, "text", "control characters XML cannot hold were removed")
            text = _INVALID_XML.sub("", text)
        return text

    def html(self, text: str, *, inline: bool = False) -> str:
        return self.clean(to_html(text, inline=inline))

    def text_el(self, tag: str, text: str, *, inline: bool = False, extra: str = "") -> str:
        body = self.html(text, inline=inline) if text else ""
        return f'<{tag} format="html"><text>{cdata(body) if body else ""}</text>{extra}</{tag}>'

    def plain(self, text: str) -> str:
        return xml_escape(self.clean(text))


def _general_feedback(item: Item, w: _Writer) -> str:
    """Worked solution in ``generalfeedback``; a separate general remark is kept in its own div."""
    if item.general_feedback:
        body = (
            f'<div class="quizgen-feedback">{w.html(item.general_feedback)}</div>'
            + (f'<div class="quizgen-solution">{w.html(item.explanation)}</div>' if item.explanation else "")
        )
        return f'<generalfeedback format="html"><text>{cdata(body)}</text></generalfeedback>'
    return w.text_el("generalfeedback", item.explanation)


def _question_text(item: Item, w: _Writer, options: ExportOptions) -> str:
    html = w.html(item.stem)
    files: list[str] = []
    svg = figure_svg(item)
    if svg is not None and item.figure is not None:
        name = f"{_file_stem(item.id)}-figure.svg"
        alt = xml_escape(item.figure.alt or item.figure.caption or "figure")
        html += f'<p><img src="@@PLUGINFILE@@/{name}" alt="{alt}"/></p>'
        if item.figure.caption:
            html += f"<p>{w.html(item.figure.caption, inline=True)}</p>"
        files.append(_file_el(name, svg.encode("utf-8")))
    root = options.extra.get("asset_root")
    for asset in item.assets:
        data = _read_asset(root, asset.path)
        name = asset.path.rsplit("/", 1)[-1]
        if data is None:
            w.log.warn(item, "assets", f"asset {asset.path!r} not found; not embedded")
            continue
        mt = asset.media_type or media_type_of(name)
        alt = xml_escape(asset.alt)
        if mt.startswith("image/"):
            html += f'<p><img src="@@PLUGINFILE@@/{xml_escape(name)}" alt="{alt}"/></p>'
        else:
            html += f'<p><a href="@@PLUGINFILE@@/{xml_escape(name)}">{alt or xml_escape(name)}</a></p>'
        files.append(_file_el(name, data))
    return f'<questiontext format="html"><text>{cdata(html)}</text>{"".join(files)}</questiontext>'


def _file_stem(item_id: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", item_id) or "item"


def _file_el(name: str, data: bytes) -> str:
    b64 = base64.b64encode(data).decode("ascii")
    return f'<file name="{xml_escape(name)}" path="/" encoding="base64">{b64}</file>'


def _read_asset(root: object, path: str) -> bytes | None:
    if not root:
        return None
    base = Path(str(root)).resolve()
    target = (base / path).resolve()
    if base not in target.parents or not target.is_file():
        return None
    return target.read_bytes()


def _head(item: Item, qtype: str, w: _Writer, options: ExportOptions) -> list[str]:
    name = " ".join(markup.to_plain(item.stem).split())
    name = name[:60].rstrip() + ("…" if len(name) > 60 else "")
    parts = [
        f'<question type="{qtype}">',
        f"<name><text>{w.plain(name or item.id)}</text></name>",
        _question_text(item, w, options),
        _general_feedback(item, w),
        f"<defaultgrade>{fmt_number(item.marks)}</defaultgrade>",
        "<penalty>0</penalty>",
        "<hidden>0</hidden>",
        f"<idnumber>{w.plain(item.id)}</idnumber>",
    ]
    return parts


def _tags(item: Item, w: _Writer) -> str:
    tags = list(item.tags)
    if item.difficulty is not None:
        tags.append(f"quizgen-difficulty:{item.difficulty}")
    if item.bloom is not None:
        tags.append(f"quizgen-bloom:{item.bloom}")
    if not tags:
        return ""
    return "<tags>" + "".join(f"<tag><text>{w.plain(t)}</text></tag>" for t in tags) + "</tags>"


def _fraction(item: Item, pct: float, w: _Writer, what: str) -> str:
    snapped, exact = snap_fraction(pct)
    if not exact:
        w.log.warn(item, "partial_credit", f"{what}: grade {pct:g} % is not a Moodle grade; "
                   f"written as {snapped:g} %")
    return fmt_number(snapped) if snapped == int(snapped) else f"{snapped:.5f}"


def _choice(item: SingleChoiceItem | MultipleChoiceItem, w: _Writer, opts: ExportOptions) -> str:
    single = isinstance(item, SingleChoiceItem)
    parts = _head(item, "multichoice", w, opts)
    if single:
        assert isinstance(item, SingleChoiceItem)
        penalty = item.negative_marks / item.marks * 100 if item.marks and item.negative_marks else 0.0
        fracs = [
            100.0 if o.correct else (o.fraction if o.fraction is not None else -penalty)
            for o in item.options
        ]
    else:
        assert isinstance(item, MultipleChoiceItem)
        fracs = item.fractions()
        if item.negative_marks:
            w.log.warn(item, "negative_marks", "Moodle has no item-level negative marks for "
                       "multiple answers; the wrong options' negative grades apply instead")
    shuffle = not keep_order(item)
    parts += [
        f"<single>{'true' if single else 'false'}</single>",
        f"<shuffleanswers>{'true' if shuffle else 'false'}</shuffleanswers>",
        "<answernumbering>abc</answernumbering>",
        "<showstandardinstruction>0</showstandardinstruction>",
        '<correctfeedback format="html"><text></text></correctfeedback>',
        '<partiallycorrectfeedback format="html"><text></text></partiallycorrectfeedback>',
        '<incorrectfeedback format="html"><text></text></incorrectfeedback>',
    ]
    for k, (o, pct) in enumerate(zip(item.options, fracs, strict=True)):
        frac = _fraction(item, pct, w, f"option {chr(97 + k)}")
        fb = w.text_el("feedback", o.feedback)
        parts.append(
            f'<answer fraction="{frac}" format="html"><text>{cdata(w.html(o.text, inline=True))}'
            f"</text>{fb}</answer>"
        )
    return "".join(parts)


def _truefalse(item: TrueFalseItem, w: _Writer, opts: ExportOptions) -> str:
    parts = _head(item, "truefalse", w, opts)
    for value, fb in ((True, item.feedback_true), (False, item.feedback_false)):
        frac = "100" if item.answer.value == value else "0"
        parts.append(
            f'<answer fraction="{frac}" format="moodle_auto_format"><text>{str(value).lower()}</text>'
            f"{w.text_el('feedback', fb)}</answer>"
        )
    if item.negative_marks:
        w.log.warn(item, "negative_marks", "Moodle true/false questions cannot deduct marks")
    return "".join(parts)


def _numerical(item: NumericItem, w: _Writer, opts: ExportOptions) -> str:
    a = item.answer
    parts = _head(item, "numerical", w, opts)
    tol = a.tolerance()
    if a.tolerance_rel and a.tolerance_abs and a.tolerance_abs != tol:
        w.log.warn(item, "tolerance", "absolute and relative tolerance combined into one "
                   f"absolute tolerance {tol:g}")
    if a.sig_figs:
        w.log.warn(item, "sig_figs", "Moodle does not grade significant figures")
    win = scoring(item)
    parts.append(
        f'<answer fraction="100" format="moodle_auto_format"><text>{machine_text(win.value)}'
        '</text><feedback format="html"><text></text></feedback>'
        f"<tolerance>{machine_text(win.halfwidth)}</tolerance></answer>"
    )
    if a.unit:
        parts.append(
            "<units><unit><multiplier>1</multiplier>"
            f"<unit_name>{w.plain(a.unit)}</unit_name></unit></units>"
            "<unitgradingtype>0</unitgradingtype><unitpenalty>0.1000000</unitpenalty>"
            "<showunits>0</showunits><unitsleft>0</unitsleft>"
        )
    else:
        parts.append("<unitgradingtype>0</unitgradingtype><unitpenalty>0.1000000</unitpenalty>"
                     "<showunits>3</showunits><unitsleft>0</unitsleft>")
    if item.negative_marks:
        w.log.warn(item, "negative_marks", "Moodle numerical questions cannot deduct marks")
    return "".join(parts)


def _shortanswer(item: ShortAnswerItem, w: _Writer, opts: ExportOptions) -> str:
    parts = _head(item, "shortanswer", w, opts)
    parts.append(f"<usecase>{1 if item.answer.case_sensitive else 0}</usecase>")
    for acc in item.answer.accepted:
        text = acc.replace("*", "\\*")  # Moodle: a bare * is a wildcard
        parts.append(
            f'<answer fraction="100" format="moodle_auto_format"><text>{w.plain(text)}</text>'
            '<feedback format="html"><text></text></feedback></answer>'
        )
    if item.negative_marks:
        w.log.warn(item, "negative_marks", "Moodle short-answer questions cannot deduct marks")
    return "".join(parts)


def _matching(item: MatchingItem, w: _Writer, opts: ExportOptions) -> str:
    parts = _head(item, "matching", w, opts)
    parts += [
        f"<shuffleanswers>{'true' if item.shuffle else 'false'}</shuffleanswers>",
        '<correctfeedback format="html"><text></text></correctfeedback>',
        '<partiallycorrectfeedback format="html"><text></text></partiallycorrectfeedback>',
        '<incorrectfeedback format="html"><text></text></incorrectfeedback>',
    ]
    for pair in item.answer.pairs:
        if markup.has_math(pair.match) or markup.parse(pair.match) != markup.parse(
            markup.to_plain(pair.match)
        ):
            w.log.warn(item, "math", "matching answers are plain text in Moodle: "
                       f"{pair.match!r} shown without formatting")
        parts.append(
            f'<subquestion format="html"><text>{cdata(w.html(pair.prompt, inline=True))}</text>'
            f"<answer><text>{w.plain(markup.to_plain(pair.match))}</text></answer></subquestion>"
        )
    for d in item.answer.distractors:
        parts.append(
            '<subquestion format="html"><text></text>'
            f"<answer><text>{w.plain(markup.to_plain(d))}</text></answer></subquestion>"
        )
    if len({*(p.match for p in item.answer.pairs), *item.answer.distractors}) < 3:
        w.log.warn(item, "answers", "Moodle wants at least 3 answers in a matching question")
    if item.negative_marks:
        w.log.warn(item, "negative_marks", "Moodle matching questions cannot deduct marks")
    return "".join(parts)


def _essay(item: EssayItem, w: _Writer, opts: ExportOptions) -> str:
    a = item.answer
    parts = _head(item, "essay", w, opts)
    parts += [
        "<responseformat>editor</responseformat>",
        "<responserequired>1</responserequired>",
        "<responsefieldlines>15</responsefieldlines>",
        f"<minwordlimit>{a.min_words if a.min_words is not None else ''}</minwordlimit>",
        f"<maxwordlimit>{a.max_words if a.max_words is not None else ''}</maxwordlimit>",
        "<attachments>0</attachments>",
        "<attachmentsrequired>0</attachmentsrequired>",
        "<maxbytes>0</maxbytes>",
        "<filetypeslist></filetypeslist>",
        w.text_el("graderinfo", a.grader_info),
        w.text_el("responsetemplate", a.response_template),
    ]
    return "".join(parts)


def with_option_refs(item: Item) -> Item:
    """Symbolic option references as letters where Moodle keeps the order and numbers the
    options a, b, c (``answernumbering``); as the option's text in quotes where it shuffles."""
    return with_letters(item) if keep_order(item) else with_quoted_texts(item)


def question_xml(item: Item, log: LossLog, options: ExportOptions) -> str:
    """The ``<question>`` element for one item (no category)."""
    w = _Writer(item, log)
    if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
        body = _choice(item, w, options)
    elif isinstance(item, TrueFalseItem):
        body = _truefalse(item, w, options)
    elif isinstance(item, NumericItem):
        body = _numerical(item, w, options)
    elif isinstance(item, ShortAnswerItem):
        body = _shortanswer(item, w, options)
    elif isinstance(item, MatchingItem):
        body = _matching(item, w, options)
    else:
        body = _essay(item, w, options)
    check_metadata(item, log, CAPABILITIES, kept=("tags", "topic", "difficulty", "bloom"))
    return body + _tags(item, w) + "</question>\n"


def category_xml(segments: list[str]) -> str:
    path = "/".join(["$course$", *segments])
    return (
        f'<question type="category"><category><text>{xml_escape(path)}</text></category>'
        '<info format="html"><text></text></info></question>\n'
    )


CAPABILITIES = Capabilities(
    types=ALL_TYPES,
    partial_credit=True,
    negative_marks=True,
    feedback=True,
    option_feedback=True,
    units=True,
    tolerance=True,
    math="tex",
    figures=True,
    metadata=True,
    categories=True,
    shuffle_control=True,
)


class MoodleXmlExporter:
    name = "moodle-xml"
    description = "Moodle XML question bank (Question bank → Import → Moodle XML format)"
    extension = ".xml"
    media_type = "application/xml"
    capabilities = CAPABILITIES

    @gc_paused()
    def export(self, items: Iterable[Item], out: BinaryIO, options: ExportOptions) -> ExportReport:
        log = LossLog(self.name, options)
        out.write(b'<?xml version="1.0" encoding="UTF-8"?>\n<quiz>\n')
        current: list[str] | None = None
        buf: list[str] = []
        for item in items:
            cat = category_path(item, options.category)
            if cat != current and (cat or current is not None):
                buf.append(category_xml(cat or ["top"]))
            current = cat
            buf.append(question_xml(with_option_refs(item), log, options))
            log.written()
            if len(buf) >= 256:
                out.write("".join(buf).encode("utf-8"))
                buf.clear()
        buf.append("</quiz>\n")
        out.write("".join(buf).encode("utf-8"))
        return log.finish()


register(MoodleXmlExporter())
